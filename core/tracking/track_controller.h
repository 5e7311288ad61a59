#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/io/capture.h"
#include "core/io/markerset.h"
#include "core/io/track_result.h"
#include "core/reconstruction/camera_refinement.h"
#include "core/reconstruction/frame_observations.h"
#include "core/reconstruction/reconstructor.h"
#include "core/tracking/track_report.h"
#include "core/tracking/tracker_2d.h"
#include "core/tracking/tracker_3d.h"
#include "core/util/option_registry.h"

namespace skeltrack {

// Options of the per-frame tracking loop, beyond those of its algorithms.
struct TrackControllerOptions {
  ReconstructionOptions reconstruction;
  Tracking2dOptions tracking_2d;
  Tracking3dOptions tracking_3d;
  // A seed marker attaches to the nearest reconstructed point within this
  // distance in frame 0 (capture-format.md 2). mm, > 0.
  double seed_tolerance_mm = 30.0;
  // Build points directly from 2-D links into the frame (Herda 2.3).
  bool use_2d_links = true;
  // Build points near the 3-D tracking prediction before global matching.
  bool use_prediction = true;
  // Binocular reconstruction when the points are fewer than the markers worn.
  bool binocular_fallback = true;
  // Before tracking, the cameras' poses refined from the capture's markers
  // when their images lie off (RefineCaptureCameras).
  CameraRefinementOptions camera_refinement;

  // Readable message naming the first bad field (here or in a sub-struct).
  std::string Check() const;
  // The controller's own fields (sub-structs have their own registries).
  static const OptionRegistry<TrackControllerOptions>& Registry();
};

// Everything known about one frame while the loop runs: its observations,
// the 3-D points made from them (with the centroids each owns), the labels
// given to them, and the 2-D links into the frame before. The steps of the
// loop read and extend it; the skeleton inventory (issue 6) adds steps that
// fill the labels still missing.
struct FrameState {
  int frame = -1;
  FrameObservations observations;
  CentroidOwners owners;                   // [camera][centroid] -> point or -1
  std::vector<ReconstructedPoint> points;  // this frame's 3-D points
  std::vector<int> hint_label;             // per point: label it was built for, or -1
  std::vector<int> label_of_point;         // per point: label, or -1 (anonymous)
  std::vector<int> point_of_label;         // per label: point, or -1 (missing)
  std::vector<bool> flagged;               // per label: something doubtful happened
  Links2d links_to_previous;               // 2-D links of this frame into f-1
  // [camera][centroid] -> frames its 2-D track has lasted, this one included.
  std::vector<std::vector<int>> track_frames;

  // Appends a point (owning its centroids) and returns its index.
  int AddPoint(ReconstructedPoint point, int hint);
  // Sizes the per-point vectors after points were appended directly (-1).
  void SyncSizes();
  // Applies an old-to-new point index map (after merging duplicates; -1 for
  // a point removed).
  void RemapPoints(const std::vector<int>& old_to_new);
};

struct TrackContext;

// One step of the per-frame loop (Herda et al.'s inventory is a sequence of
// them). Plain objects: no threads, no state the loop does not see.
class TrackStep {
 public:
  virtual ~TrackStep() = default;
  // Short snake_case name, used as the key in report.json.
  virtual std::string_view Name() const = 0;
  // Runs on context.current; returns the count the report keeps for this
  // step in this frame (points made, markers identified, ...).
  virtual int Run(TrackContext& context) = 0;
};

// What a step sees: the rig, the algorithms, the window of frames.
struct TrackContext {
  const Reconstructor& reconstructor;
  const Tracker2d& tracker_2d;
  Tracker3d& tracker_3d;
  const TrackControllerOptions& options;
  int num_labels = 0;
  const std::vector<std::string>& labels;
  const std::vector<SeedMarker>& seed;
  const FrameState* before_previous = nullptr;  // f-2, nullptr at the start
  const FrameState* previous = nullptr;         // f-1, nullptr in frame 0
  FrameState& current;                          // f
  const FrameObservations* next = nullptr;      // f+1 look-ahead, nullptr at the end
  TrackReport& report;
};

// The baseline steps, in the paper's order (Herda 2.2, 2.3, 2.4 steps 1-2):
// 2-D tracking, points from 2-D links, points near the 3-D prediction,
// trinocular matching, binocular fallback, duplicate merging, seed attachment
// (frame 0), identification by 3-D tracking in two passes.
std::vector<std::unique_ptr<TrackStep>> MakeBaselineSteps();

// Called after each frame with the frames done and the total.
using TrackProgressCallback = std::function<void(int frames_done, int num_frames)>;

// Owns the per-frame loop over a capture: prepares the frame window, runs the
// steps, records the 3-D tracks, writes every label of every frame into a
// TrackResult and the counts and timings into a TrackReport. Checks a stop
// flag between frames (Ctrl-C, a GUI cancel button) and then returns what was
// done (the result holds the frames processed).
class TrackController {
 public:
  TrackController(const Capture& capture, std::vector<std::string> labels,
                  const TrackControllerOptions& options);

  // Replaces the steps (default: MakeBaselineSteps()).
  void SetSteps(std::vector<std::unique_ptr<TrackStep>> steps);

  // The shiny floor the last Run found (TrackReport::floor_frame), or nullopt.
  const std::optional<FloorPlane>& floor() const { return reconstructor_.floor(); }
  // Runs the trial; `seed` labels frame 0. `stop` may be null.
  TrackResult Run(const std::vector<SeedMarker>& seed,
                  const TrackProgressCallback& progress = {},
                  const std::atomic<bool>* stop = nullptr);

  const TrackReport& report() const { return report_; }

 private:
  FrameState MakeFrameState(int frame, FrameObservations observations) const;
  void WriteFrame(const FrameState& state, TrackResult* result) const;
  // Appends to samples[camera] the reprojection distances (px) of the
  // frame's labelled points of three or more cameras (TrackReport::
  // camera_residuals): of each camera's image from the point the others
  // make, and of the nearest image of a camera the point does not use; at
  // most kMaxResidualSamples per camera.
  void SampleResiduals(const FrameState& state,
                       std::vector<std::vector<float>>* samples) const;
  static constexpr int kResidualSampleFrames = 20;
  static constexpr size_t kMaxResidualSamples = 2000;
  // ... and, for a camera the point does not use, its nearest image within
  // this of the point's projection. px.
  static constexpr double kUnusedImagePx = 6.0;

  const Capture& capture_;
  std::vector<std::string> labels_;
  TrackControllerOptions options_;
  Reconstructor reconstructor_;
  Tracker2d tracker_2d_;
  std::vector<std::unique_ptr<TrackStep>> steps_;
  TrackReport report_;
};

// Before tracking: refines the poses of `capture`'s cameras from its markers
// (RefineCameraPoses with options.camera_refinement); when the refined poses
// are kept they replace the capture's. Returns what was found (for
// TrackReport::camera_refinement and the user's notes).
CameraRefinement RefineCaptureCameras(const TrackControllerOptions& options,
                                      Capture* capture);

// Attaches each seed marker to the nearest free point within tolerance_mm,
// greedily by distance, one point per seed (capture-format.md 2). Returns the
// labels of seeds that found nothing. Labels are indices into `labels`; seed
// entries with an unknown label are returned too.
std::vector<std::string> AttachSeed(const std::vector<SeedMarker>& seed,
                                    const std::vector<std::string>& labels,
                                    double tolerance_mm, FrameState* state);

}  // namespace skeltrack
