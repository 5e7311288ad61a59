#pragma once

#include <Eigen/Core>
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "core/calibration/bone_plausibility.h"
#include "core/calibration/calibration_model.h"
#include "core/calibration/joint_centres.h"
#include "core/calibration/joint_review.h"
#include "core/calibration/posture_restarts.h"
#include "core/calibration/skeleton_fit.h"
#include "core/fitting/skeleton_fitter.h"
#include "core/io/marker_trajectories.h"
#include "core/io/markerset.h"
#include "core/skeleton/skeleton.h"

namespace skeltrack {

// Options of the whole calibration (Herda et al. 3.1-3.3).
struct CalibrationOptions {
  JointCentreOptions joint_centres;
  // Step 3 and the per-frame rounds: the per-frame fitter (core/fitting).
  FitterOptions per_frame_fit;
  // The joint-centre fit tracks at most this many frames of the motion
  // (evenly strided), [10, 1e6].
  int max_tracked_frames = 2000;
  // Step 4: the global fit of bone lengths, marker offsets and DOF to the markers.
  SkeletonFitOptions global_fit;
  // Rounds of (per-frame marker fit, marker offsets re-estimated) before the
  // global fit, [0, 10].
  int offset_rounds = 2;
  // A fit frame whose marker RMS exceeds max(this x the median frame's, the
  // median + outlier_frame_margin_mm) is left out of the global fit, [1, 1000].
  double outlier_frame_factor = 3.0;
  // ... and the median + this margin, mm, [0, 1000].
  double outlier_frame_margin_mm = 3.0;
  // Frames of the motion used in the global fit (evenly spread), [5, 100000].
  int max_fit_frames = 150;
  // A frame enters the fit only if this fraction of the markers is valid, [0, 1].
  double min_marker_fraction = 0.8;
  // Fallback joint centres (marker midpoints) count with this times the
  // joint-centre sigma in the fits, [1, 1000].
  double fallback_sigma_factor = 3.0;
  // A marker seen in fewer frames is left out of the model, [1, 1e9].
  int min_marker_frames = 20;
  // Bins of each marker's distance histogram in MODEL.json, [1, 1000].
  int histogram_bins = 24;
  // Step 1: a marker sample whose distances to two or more markers of its
  // segment (which agree among themselves) all leave their median by more
  // than max(rigidity_filter_min_mm, this x the pair's robust sigma) is a
  // wrong label and left out; 0 disables, [0, 100].
  double rigidity_filter_mad_factor = 6.0;
  // ... mm, [0, 1000].
  double rigidity_filter_min_mm = 15.0;
  // Limbs that a per-frame fit leaves in a wrong posture are refitted from a
  // grid of starts (posture_restarts.h): in FitMotion (pass these), and
  PostureRestartOptions restarts;
  // ... in the per-frame fit to the joint centres (3d). Off by default:
  // the centres leave a straight arm's twist free, and a restart picks any
  // twist, which the marker offsets then follow (the procedural subject's
  // upper arms came out twisted by 60 deg, beyond their limits in karate).
  bool restart_centre_fit = false;
  // ... and in the last of the offset rounds (4a). Off by default: a
  // restart there fits a limb twisted to offsets that are not settled yet
  // (the procedural subject's upper arms came out 5-60 deg twisted, their
  // marker distances 4 mm off); on, the tennis serve's whole-motion RMS is
  // 16 instead of 21 mm.
  bool restart_offset_rounds = false;
  // Step 3b: measured bones far from the anthropometric prior are left to it
  // (bone_plausibility.h), and the weak centres at their ends count with
  // this times their sigma in the fits, [1, 1000].
  BonePlausibilityOptions bone_checks;
  double distrusted_sigma_factor = 10.0;
  // ... and those bones' prior in the global fit, as a fraction of their
  // length (global_fit.bone_prior_fraction for the others), (0, 10].
  double rejected_bone_prior_fraction = 0.05;
  // A reviewer's verdicts per key joint (the studio's calibration inspection,
  // `calibrate --review`): re-run joints are estimated with their own
  // options, rejected ones take their fallback; the model records them.
  JointCentreReviews joint_reviews;
  CalibrationOptions();
  // Returns "" when valid, else a readable message.
  std::string Check() const;
};

// Everything calibration produced: the model and the intermediate results the
// report and the BVH export use.
struct CalibrationResult {
  CalibrationModel model;
  std::vector<JointCentreEstimate> joint_centres;
  std::vector<int> fit_frames;            // trajectory frames of the global fit
  std::vector<Eigen::VectorXd> fit_dofs;  // DOF of those frames after the fit
  Eigen::VectorXd bone_lengths_mm;        // skeleton.NumBones(), the model's
  // Per marker of model.marker_model: its segment frame and offset in the fit,
  // and its trajectory column (-1 when the calibration could not use it).
  std::vector<FitMarker> fit_markers;
  std::vector<int> marker_columns;
  // Samples left out by the rigidity filter (CalibrationOptions).
  int dropped_samples = 0;
  // The stop flag ended the calibration early: the result is incomplete and
  // must not be saved.
  bool stopped = false;
};

// How far a calibration is: the phase running ("rigidity filter", "joint
// centres", "per-frame fit", "marker offsets", "global fit", "statistics")
// and its steps done of the total (joints, frames, solver iterations).
struct CalibrationProgress {
  std::string phase;
  int done = 0;
  int total = 0;
};
using CalibrationProgressCallback = std::function<void(const CalibrationProgress&)>;

// Calibrates the skeleton-and-marker model from labelled trajectories of a
// calibration motion: rigid marker sets, functional joint centres
// (EstimateJointCentres), bone lengths from their median distances (the rest
// from the anthropometric table), per-frame fit to the joint centres, then
// the global fit of bone lengths, marker offsets and DOF to the markers
// (Herda et al. 3.2-3.3). `source` is recorded in the model. Throws InputError
// (naming `marker_set_file`) when the marker set names an unknown joint or segment.
// `progress` (may be empty) is called from the calling thread after every
// joint, frame and solver iteration; `stop` (may be null: Ctrl-C, a cancel
// button) is checked as often, and when set Calibrate returns at once with
// `stopped` (the global fit is aborted through a ceres::IterationCallback).
CalibrationResult Calibrate(const MarkerTrajectories& trajectories,
                            const MarkerSet& marker_set,
                            const SkeletonDefinition& skeleton,
                            const CalibrationOptions& options,
                            const std::string& source = "",
                            const std::string& marker_set_file = "markerset.toml",
                            const CalibrationProgressCallback& progress = {},
                            const std::atomic<bool>* stop = nullptr);

// Residuals of a model fitted frame by frame to a motion.
struct MotionFit {
  std::vector<int> frames;            // trajectory frames fitted
  std::vector<Eigen::VectorXd> dofs;  // per fitted frame
  double marker_rms_mm = 0.0;         // over all marker observations
  double marker_median_mm = 0.0;
  double marker_p95_mm = 0.0;
  std::vector<double> per_marker_rms_mm;  // per model marker (0 when unused)
  bool stopped = false;  // the stop flag ended the fit: frames hold those done
};

// Fits the calibrated model (bone lengths and marker offsets fixed) to every
// `frame_stride`-th frame, warm-starting each from the previous one (after a
// gap: the nearest calibrated frame's posture, its root moved onto the
// markers); limbs left in a wrong posture are refitted from a grid of starts
// (`restarts`). `stop` (may be null) is checked between frames.
MotionFit FitMotion(const MarkerTrajectories& trajectories,
                    const SkeletonDefinition& skeleton,
                    const CalibrationResult& calibration, const FitterOptions& options,
                    int frame_stride = 1, const std::atomic<bool>* stop = nullptr,
                    const PostureRestartOptions& restarts = PostureRestartOptions());

}  // namespace skeltrack
