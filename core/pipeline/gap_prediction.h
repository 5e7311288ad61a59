#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/calibration/calibration_model.h"
#include "core/fitting/skeleton_fitter.h"
#include "core/io/track_result.h"
#include "core/skeleton/skeleton.h"

namespace skeltrack {

// Options of re-running the skeleton prediction over a gap of one label.
struct GapPredictionOptions {
  // The per-frame fit (core/fitting), as the skeleton tracker fits.
  FitterOptions fitter{.project_joint_limits = true};
  // Fewer other markers found in a frame than this: no fit, no position, >= 1.
  int min_fit_markers = 6;
  // Weight in the fit of a marker not reliably reconstructed (monocular,
  // closest limb, bound), (0, 1].
  double unreliable_fit_weight = 0.5;
  // "" when valid, else a readable message naming the field.
  std::string Check() const;
};

// The label's positions over the gap and how they were found.
struct GapPrediction {
  int first_frame = 0;
  int last_frame = -1;
  // One per frame of [first_frame, last_frame], mm; nullopt where no fit ran.
  std::vector<std::optional<Eigen::Vector3d>> positions_mm;
  int frames_fitted = 0;
  double fit_rms_mm = 0.0;  // RMS marker residual over the fitted gap frames
  // Frames next to the gap where the label was measured and its local offset
  // was taken from (-1: none, the model's offset was used on that side).
  int offset_frame_before = -1;
  int offset_frame_after = -1;
  std::string summary;  // one line for the edit log
};

// Re-runs the skeleton tracker's "fit first, then place" step (Herda et al.
// 2.4 step 6) over the frames first_frame..last_frame of `label` in
// `result`: in each frame the skeleton (the model's bone lengths and marker
// offsets) is fitted to the markers of the other labels found there
// (core/fitting SkeletonFitter, warm-started from the previous frame), and
// the label is placed on the fitted posture by its local offset in its
// segment frame. The offset is the one measured in the frame before and the
// frame after the gap (the fitted posture of each, the label measured there;
// linearly blended across the gap), else the model's. `warm_start_dofs`
// (per result frame, may be null or hold empty vectors: the run's fitted
// postures) start the fits; without one for the frame before the gap, the
// skeleton is tracked to it from frame 0 (fitted to all markers found, frame
// by frame, from a rough root as the tracker starts). Throws InputError (field "label")
// for a label the model has no local offset for, or a range outside the result.
GapPrediction PredictGapFromSkeleton(
    const TrackResult& result, int label, int first_frame, int last_frame,
    const SkeletonDefinition& skeleton, const CalibrationModel& model,
    const GapPredictionOptions& options = {},
    const std::vector<Eigen::VectorXd>* warm_start_dofs = nullptr);

}  // namespace skeltrack
