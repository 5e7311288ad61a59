#pragma once

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/calibration/calibration_model.h"
#include "core/fitting/skeleton_fitter.h"
#include "core/identification/marker_discovery.h"
#include "core/identification/marker_inventory.h"
#include "core/identification/visibility.h"
#include "core/io/capture.h"
#include "core/io/markerset.h"
#include "core/io/track_result.h"
#include "core/io/truth.h"
#include "core/pipeline/gap_fill.h"
#include "core/reconstruction/static_reflections.h"
#include "core/skeleton/body_solids.h"
#include "core/skeleton/skeleton.h"
#include "core/tracking/track_controller.h"
#include "core/tracking/track_report.h"
#include "core/util/option_registry.h"

namespace skeltrack {

// Options of the skeleton-based tracking loop (Herda et al. 2.2.3 and 2.4):
// the baseline loop's, the visibility tests', the inventory's and the fit's.
struct SkeletonTrackerOptions {
  TrackControllerOptions controller;
  VisibilityOptions visibility;
  InventoryOptions inventory;
  DiscoveryOptions discovery;
  StaticReflectionOptions static_reflections;
  GapFillOptions gap_fill;
  // The per-frame fit projects steps on the joint limits and skips the step
  // that only confirms convergence (the fast path).
  FitterOptions fitter{.project_joint_limits = true,
                       .stop_on_small_predicted_step = true};
  BodySolidsOptions body_solids;
  // A marker's local offset is reliable (it places the marker; the fit uses
  // it) when the norm of its per-axis spreads is at most this. mm, >= 0.
  double reliable_offset_spread_mm = 8.0;
  // Weight in the skeleton fit of a marker not reliably reconstructed (two
  // cameras, monocular, closest limb, bound), (0, 1].
  double unreliable_fit_weight = 0.5;
  // A monocular marker with a local offset enters the fit as its camera ray
  // (MarkerObservation::ray_direction_in_world) rather than its joint-sphere
  // point. Off by default: CMU 135_02 and 85_02 at 6 cameras tracked worse
  // with it (95.56 -> 95.26 %, 96.62 -> 95.86 %; tests/bench/RESULTS.md).
  bool fit_monocular_rays = false;
  // Beyond the paper (Herda 2.4 step 1 runs binocular reconstruction only
  // while trinocular points are fewer than the markers worn): also while a
  // label was not measured by stereo in f-1. Ghosts and static reflections
  // triangulate too and make up the count while a marker two cameras see is
  // missing (HDM05 bd: LSHO, seen by two cameras for 50 frames). Labels never
  // measured (not in the seed) do not count.
  bool binocular_for_missing = true;
  // The fit may take a DOF past its limits by its tracking margin
  // (DofDefinition::tracking_margin_rad). Switchable.
  bool tracking_margins = true;
  // Fewer identified markers than this: no fit, the posture is extrapolated.
  int min_fit_markers = 6;
  // Fit at least every this many frames; a frame where a marker was not
  // reliably found (or had to be placed) is always fitted. frames, >= 1.
  int fit_interval_frames = 1;
  // Share of the step between the last two fits the next fit starts from,
  // [0, 1]. Below 1 so that DOF no marker constrains (a hand whose only
  // marker is lost) come to rest instead of keeping their velocity.
  double warm_start_gain = 0.3;
  // The visibility tests and the off-body guard judge points by the posture
  // only while the last fit's RMS marker residual is at most this. mm, >= 0.
  double max_trusted_fit_rms_mm = 8.0;

  // "" when valid, else a readable message naming the first bad field.
  std::string Check() const;
  // This struct's own numeric fields (the sub-structs have their registries).
  static const OptionRegistry<SkeletonTrackerOptions>& Registry();
};

// Stereo matches scored against truth/centroids.csv (Herda et al. Fig. 8):
// a point is a correct match when all its centroids come from one marker.
struct StereoMatchCounts {
  int64_t points = 0;
  int64_t correct = 0;
};

// What the static-reflection mask did over a run (StaticReflections).
struct ReflectionMaskCounts {
  int64_t images_held = 0;     // centroid-frames on a static reflection, held
  int64_t points_dropped = 0;  // two-camera points made with one
  // Scored against truth when given: held images that were a marker's
  // (the mask's mistakes).
  int64_t marker_images_held = 0;
};

// What a skeleton-based run measured beyond the baseline report.
struct SkeletonTrackStats {
  VisibilityStats visibility;       // Fig. 7
  bool stereo_scored = false;       // truth centroids were given
  StereoMatchCounts without_tests;  // Fig. 8, before the visibility tests
  StereoMatchCounts with_tests;     // Fig. 8, after them
  ReflectionMaskCounts reflections;
  InventoryStepStats inventory;  // totals of the inventory's decisions
  GapFillStats gap_fill;         // what the fill of placed runs changed
  std::vector<std::string> dof_names;
  // Per frame: the skeleton's DOF (fitted, or extrapolated when no fit ran;
  // empty before the first fit) and whether a fit ran, with its RMS residual.
  std::vector<Eigen::VectorXd> dofs;
  std::vector<uint8_t> fitted;
  std::vector<double> fit_rms_mm;  // NaN when no fit ran
  int num_labels = 0;
  std::vector<uint32_t> flags;  // [frame * num_labels + label], LabelFlag bits
  double fit_seconds = 0.0;     // wall time in the skeleton fit
  // Markers no seed labelled and calibration never measured, found by
  // MarkerDiscovery: the frame, and the sphere they kept; the frames of the
  // run before it (from first_frame) are labelled after the fact.
  struct Discovered {
    int label = -1;
    int frame = -1;
    int first_frame = -1;
    double distance_mm = 0.0;
    double spread_mm = 0.0;
  };
  std::vector<Discovered> discovered;
};

// The skeleton-based tracking loop: the baseline steps of core/tracking
// (2-D tracking, points from links and predictions, trinocular and
// binocular matching, merging, seeding, identification by 3-D tracking in
// two passes) with the visibility and occlusion tests after matching, then
// the inventory of core/identification (off-body guard, monocular, closest
// limb, binding, prediction), the skeleton fit (core/fitting) and model
// placement, every frame (Herda et al. 2.4). Every label gets a position in
// every frame once the skeleton has been fitted, with its source and flags.
class SkeletonTracker {
 public:
  // Labels: the model's markers, in its order. `skeleton` and `model` must
  // outlive the tracker.
  SkeletonTracker(const Capture& capture, const SkeletonDefinition& skeleton,
                  const CalibrationModel& model, const SkeletonTrackerOptions& options);
  ~SkeletonTracker();

  const std::vector<std::string>& labels() const { return labels_; }
  // Truth centroids (a simulator's) for the Fig. 8 statistics; optional.
  void SetTruthCentroids(const TruthCentroids& truth);

  // Runs the trial; `seed` labels frame 0; `stop` may be null (Ctrl-C, cancel).
  TrackResult Run(const std::vector<SeedMarker>& seed,
                  const TrackProgressCallback& progress = {},
                  const std::atomic<bool>* stop = nullptr);

  const TrackReport& report() const { return report_; }
  const SkeletonTrackStats& stats() const;

  // The run's shared state (defined in the .cc; its steps use it).
  struct Loop;

 private:
  const Capture& capture_;
  std::vector<std::string> labels_;
  SkeletonTrackerOptions options_;
  std::unique_ptr<Loop> loop_;
  TrackReport report_;
};

// report.json of a skeleton-based run: the baseline report (per-step counts
// per frame: Herda et al. Fig. 11) plus a "skeleton" object with the
// visibility statistics (Fig. 7), stereo-match scores (Fig. 8), inventory
// totals, per-frame DOF curves (Fig. 12), fit residuals and flagged labels.
void WriteSkeletonTrackReportJson(const std::filesystem::path& path,
                                  const TrackReport& report,
                                  const SkeletonTrackStats& stats,
                                  const std::vector<std::string>& labels);

}  // namespace skeltrack
