#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "core/io/marker_trajectories.h"

namespace skeltrack {

// The reference shape of a rigid marker set: each marker's position in the
// set's own frame (origin at the centroid, axes of the world in the frame the
// reference was taken from), refined as a Procrustes mean over the motion.
struct RigidBodyReference {
  std::vector<int> markers;                     // indices into the trajectories
  std::vector<Eigen::Vector3d> points_in_body;  // same order, mm
};

// Builds the reference of `markers` (at least 3): starts from the frame where
// most of them are valid, then averages each marker in the body frame over
// every `frame_stride`-th frame (two Procrustes passes, Gower 1975).
std::optional<RigidBodyReference> BuildRigidBodyReference(
    const MarkerTrajectories& trajectories, const std::vector<int>& markers,
    int frame_stride = 1);

// world_from_body in every frame (Kabsch fit of the reference to the markers
// valid in that frame, at least 3); nullopt where fewer are valid.
std::vector<std::optional<Eigen::Isometry3d>> TrackRigidBody(
    const MarkerTrajectories& trajectories, const RigidBodyReference& reference);

// Options of the centre-of-rotation estimation.
struct CentreOfRotationOptions {
  // Use every n-th frame of the motion, [1, 1000].
  int frame_stride = 1;
  // At most this many frames go into one sphere fit (evenly subsampled), [10, 1e6].
  int max_frames = 3000;
  // Fewer frames than this with parent and child seen: no functional estimate, [3, 1e6].
  int min_frames = 30;
  // A direction of the centre whose information is below this fraction of the
  // best-determined direction's is ill-posed (a hinge's axis); its component
  // is taken from the prior point instead, (0, 1).
  double weak_direction_ratio = 0.005;
  // Gauss-Newton iterations of the geometric refinement, [0, 100].
  int refine_iterations = 10;
  // Samples farther off their sphere than this many robust sigmas (1.4826 x
  // the median absolute residual) are dropped and the centre refitted once;
  // 0 disables, [0, 100].
  double outlier_mad_factor = 4.0;
  // ... but never those within this distance, mm, [0, 1000].
  double outlier_min_mm = 2.0;
  // Each child marker's samples in the parent frame are merged per cubic
  // cell of this size (one sample at their mean) before the fit, so that a
  // pose held through most of the motion weighs as one sample, not as
  // thousands: such a cluster's spread is the parent frame's noise, which is
  // anisotropic, and the fit turns the marker's direction from the centre
  // toward the cluster's thin axis (the procedural subject's ankles, moved
  // 2 s of 35: 11-16 mm off along the dorsiflexion axis, 1.7-2 mm with
  // 1 mm cells); 0 keeps every sample, mm, [0, 100].
  double sample_cell_mm = 1.0;
  // Returns "" when valid, else a readable message.
  std::string Check() const;
};

// Result of a common-centre sphere fit.
struct SphereFit {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // frame of the points, mm
  std::vector<double> radii_mm;                      // one per point set
  double rms_residual_mm = 0.0;  // RMS of |p - centre| - radius over all points
  // Smallest / largest eigenvalue of the (geometric) information about the centre.
  double conditioning = 0.0;
  bool has_weak_direction = false;  // some direction is ill-posed (conditioning)
  Eigen::Vector3d weak_axis = Eigen::Vector3d::Zero();  // unit, when has_weak_direction
  int num_points = 0;
};

// Fits one centre shared by several point sets, each on its own sphere: the
// algebraic least squares of Gamage & Lasenby 2002 (the "Halvorsen" method,
// Halvorsen 2003, cited by Herda et al. 3.2), refined by Gauss-Newton on the
// geometric distances (removing the algebraic fit's bias, Halvorsen 2005).
// Along an ill-posed direction (weak_direction_ratio) the centre takes
// `prior`'s component; without a prior, the points' centroid's.
// nullopt when there are fewer than 4 points in total.
std::optional<SphereFit> FitSphereCentre(
    const std::vector<std::vector<Eigen::Vector3d>>& point_sets,
    const CentreOfRotationOptions& options,
    const std::optional<Eigen::Vector3d>& prior = std::nullopt);

// The centre of rotation between a parent and a child marker set.
struct CentreOfRotation {
  Eigen::Vector3d centre_in_parent = Eigen::Vector3d::Zero();  // parent body frame, mm
  SphereFit fit;
  int frames_used = 0;
  // Range of motion of the child about the centre, in the parent's frame: the
  // angular extent of a child marker's direction from the centre (the 99th
  // percentile of its angle to the direction farthest from the mean; largest
  // over the child markers), degrees.
  double coverage_deg = 0.0;
};

// Expresses the child markers in the parent's frame frame by frame
// (`world_from_parent`, from TrackRigidBody), merges each marker's samples per
// cell (options.sample_cell_mm) and fits their common sphere centre (Herda
// et al. 3.2). `prior_in_world[f]` (may be empty or hold nullopt) is a per-frame guess of
// the centre; its median in the parent frame resolves ill-posed directions.
// nullopt when fewer than options.min_frames frames are usable.
std::optional<CentreOfRotation> EstimateCentreOfRotation(
    const MarkerTrajectories& trajectories,
    const std::vector<std::optional<Eigen::Isometry3d>>& world_from_parent,
    const std::vector<int>& child_markers, const CentreOfRotationOptions& options,
    const std::vector<std::optional<Eigen::Vector3d>>& prior_in_world = {});

// How well one marker stays on a sphere about `centre_in_parent` (parent
// frame): the RMS of |p - centre| - mean |p - centre| over the frames where
// the parent is tracked and the marker seen (every `frame_stride`-th), mm;
// +inf when fewer than `min_frames` frames. Used to decide whether a marker
// of a child's child segment still moves with the child (Herda et al. 3.2).
double MarkerSphereResidual(
    const MarkerTrajectories& trajectories,
    const std::vector<std::optional<Eigen::Isometry3d>>& world_from_parent, int marker,
    const Eigen::Vector3d& centre_in_parent, int frame_stride = 1, int min_frames = 30);

// The `quantile` (0, 1] of |d - median d| over the same frames, where d =
// |p - centre| (mm, +inf when fewer than `min_frames`): unlike the RMS, it
// catches a marker that leaves the sphere in only a short phase of the motion.
double MarkerSphereDeviation(
    const MarkerTrajectories& trajectories,
    const std::vector<std::optional<Eigen::Isometry3d>>& world_from_parent, int marker,
    const Eigen::Vector3d& centre_in_parent, double quantile, int frame_stride = 1,
    int min_frames = 30);

}  // namespace skeltrack
