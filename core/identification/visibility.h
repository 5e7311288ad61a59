#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "core/geometry/camera.h"
#include "core/reconstruction/frame_observations.h"
#include "core/reconstruction/reconstructed_point.h"
#include "core/reconstruction/reconstructor.h"
#include "core/util/option_registry.h"

namespace skeltrack {

// Thresholds of the visibility and occlusion tests of reconstruction
// (Herda et al. 2.2.3, Fig. 7).
struct VisibilityOptions {
  // Run the tests at all (the baseline reconstruction does not).
  bool enabled = true;
  // Visibility: a camera sees a marker when the angle between the marker's
  // skin normal and its line of sight to the camera is below this (90 = the
  // paper's "acute"; more absorbs the error of a normal estimated from the
  // previous posture and the marker model: a marker near its segment's axis,
  // as toe markers are on the foot's, has an uncertain normal; at 100 deg the
  // README session's RTOE, seen by three cameras, was rejected and
  // reconstructed from one camera, 56 frames wrong). deg, (0, 180].
  double max_view_angle_deg = 115.0;
  // Occlusion: the line from the marker to the camera centre must not cross
  // a body solid; its first part, this long, is skipped (the marker sits on
  // the skin of its own and the neighbouring solids). mm, >= 0.
  double occlusion_clearance_mm = 15.0;
  // Run the occlusion test (the visibility test alone otherwise).
  bool occlusion = true;
  // A 3-D point is tested as the expected marker nearest to it, when one lies
  // within this distance; farther points are left untested. mm, > 0.
  double association_radius_mm = 40.0;

  // "" when valid, else a readable message naming the first bad field.
  std::string Check() const;
  // The numeric fields, for the CLI and the option panels.
  static const OptionRegistry<VisibilityOptions>& Registry();
};

// A marker where the previous posture expects it: position for this frame,
// skin normal and the body segment it sits on.
struct ExpectedMarker {
  int label = -1;
  Eigen::Vector3d position_in_world_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_in_world = Eigen::Vector3d::UnitZ();  // unit
  int segment = -1;
  int joint = -1;  // the joint the marker is attached to
};

// True when the straight line from `from` to `to` crosses a body solid other
// than those of the marker's own segment and joint (core/skeleton's
// Occludes() on the body solids of the previous posture answers it).
using OcclusionQuery = std::function<bool(const Eigen::Vector3d& from_in_world_mm,
                                          const Eigen::Vector3d& to_in_world_mm,
                                          int marker_segment, int marker_joint)>;

// The statistics of Herda et al. Fig. 7: candidate points and their views
// (a view = one centroid of one camera; a stereo pair is two views) accepted
// or rejected by each test.
struct VisibilityStats {
  int points_tested = 0;    // points associated with an expected marker
  int points_untested = 0;  // no expected marker near: kept as they are
  int points_accepted = 0;  // every view passed
  int points_replaced = 0;  // failing views dropped, re-triangulated from the others
  int points_rejected = 0;  // fewer than two views passed: the point is dropped
  int views_tested = 0;
  int views_accepted = 0;
  int views_rejected_visibility = 0;  // marker faces away from the camera
  int views_rejected_occlusion = 0;   // a body solid lies between marker and camera

  VisibilityStats& operator+=(const VisibilityStats& other);
};

// The visibility and occlusion tests of reconstruction (Herda et al. 2.2.3):
// with the previous frame's posture, every candidate 3-D point and the
// centroids that made it are tested; a view that fails is removed and the
// point rebuilt from its remaining views (the paper replaces a failing pair
// by another pair from the centroids the point re-projected onto) and
// re-tested; a point left with fewer than two views is dropped and its
// centroids freed for the later inventory steps.
class VisibilityTester {
 public:
  VisibilityTester(const std::vector<Camera>& cameras, const VisibilityOptions& options);

  const VisibilityOptions& options() const { return options_; }

  // Visibility test: the marker's normal and its line of sight to the
  // camera centre make an angle below max_view_angle_deg.
  bool FacesCamera(const Eigen::Vector3d& marker_in_world_mm,
                   const Eigen::Vector3d& normal_in_world, int camera) const;
  // Occlusion test: the line from the marker (past the clearance) to the
  // camera centre crosses a body solid other than the marker's own segment.
  bool Occluded(const Eigen::Vector3d& marker_in_world_mm, int camera, int own_segment,
                int own_joint, const OcclusionQuery& occlusion) const;

  // Index into `expected` of the marker nearest `point_in_world_mm` within
  // the association radius, or -1.
  int Associate(const Eigen::Vector3d& point_in_world_mm,
                const std::vector<ExpectedMarker>& expected) const;

  // Tests every point of `points` (in place) as described above; dropped
  // points are erased and `owners` rewritten to the new point indices.
  // `occlusion` may be empty (no occlusion test). `old_to_new` (optional)
  // receives, per old point index, its new index or -1 when dropped.
  VisibilityStats FilterPoints(const Reconstructor& reconstructor,
                               const FrameObservations& obs,
                               const std::vector<ExpectedMarker>& expected,
                               const OcclusionQuery& occlusion,
                               std::vector<ReconstructedPoint>* points,
                               CentroidOwners* owners,
                               std::vector<int>* old_to_new = nullptr) const;

 private:
  std::vector<Eigen::Vector3d> camera_centers_in_world_mm_;
  VisibilityOptions options_;
  double min_cos_ = 0.0;
};

}  // namespace skeltrack
