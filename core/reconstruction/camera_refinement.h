#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/geometry/camera.h"
#include "core/reconstruction/reconstructor.h"
#include "core/util/option_registry.h"

namespace skeltrack {

// Options of refining the cameras' poses from the capture's own markers,
// before tracking (a camera bumped or a rig drifted since the calibration was
// made: its images lie pixels off the points the others reconstruct, and the
// pixel tolerances, set for a few tenths of a pixel, lose its matches).
struct CameraRefinementOptions {
  // Refine when the rig's images lie off: "auto" behaviour, switchable.
  bool enabled = true;
  // A camera whose median reprojection distance (its images against the
  // points the other cameras make) passes this is refined; below it the
  // calibration is left as it is. px, > 0.
  double trigger_px = 0.6;
  // Frames sampled evenly across the capture for the markers' points. >= 1.
  int frames = 150;
  // The refined poses are kept when the rig's median distance falls by at
  // least this fraction (else the calibration is left as it is). (0, 1).
  double min_gain = 0.25;

  std::string Check() const;
  static const OptionRegistry<CameraRefinementOptions>& Registry();
};

// What a refinement found and did.
struct CameraRefinement {
  bool looked = false;   // enough points to judge the rig
  bool applied = false;  // the refined poses replaced the calibration's
  std::vector<double> before_px, after_px;  // per camera: median distance
  std::vector<int> images;                  // per camera: images judged
  std::vector<double> moved_deg, moved_mm;  // per camera: rotation, centre shift
  int points = 0;                           // marker points used
  std::vector<Camera> cameras;              // the refined cameras (when applied)
};

// Beyond the paper: the cameras' poses (not their lenses) refined against
// the capture's markers. Points of three or more cameras are matched with
// widened tolerances in `options.frames` frames; each camera's pose is then
// fitted, a few rounds, to the points the other cameras make (a robust
// resection: no camera explains its own images), with a weak prior holding
// it near the calibration. Nothing is done when no camera's median distance
// passes trigger_px; the refined poses are kept when the rig's median falls
// by min_gain. `frames` are the capture's centroids (frames[f][c], px).
CameraRefinement RefineCameraPoses(
    const std::vector<Camera>& cameras,
    const std::vector<std::vector<std::vector<Eigen::Vector2d>>>& frames,
    const ReconstructionOptions& reconstruction, const CameraRefinementOptions& options);

// One line per camera for the user and the report ("cam_2: 2.41 -> 0.52 px,
// moved 0.15 deg, 1.2 mm").
std::vector<std::string> CameraRefinementNotes(const CameraRefinement& refinement,
                                               const std::vector<Camera>& cameras);

}  // namespace skeltrack
