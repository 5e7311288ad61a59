#pragma once

#include <Eigen/Core>
#include <limits>

#include "core/geometry/camera.h"

namespace skeltrack {

// The geometric primitives of the marker inventory (Herda et al. 2.4), each a
// pure function on world points in mm.

// Result of monocular reconstruction of one marker from one camera ray.
struct MonocularHit {
  bool ok = false;
  Eigen::Vector3d point_in_world_mm = Eigen::Vector3d::Zero();
  int num_intersections = 0;  // 0 (near miss within tolerance), 1 or 2
  double distance_to_reference_mm = std::numeric_limits<double>::infinity();
  // The other intersection's distance to the reference (infinity when one).
  double other_distance_to_reference_mm = std::numeric_limits<double>::infinity();
};

// Herda et al. 2.4 step 3: the camera ray through a centroid against the
// sphere of the marker-to-joint distance around the joint. Of the (one or
// two) intersections the one closest to `reference_in_world_mm` (the marker's
// previous or predicted position) is kept. A ray that misses the sphere by at
// most `near_miss_tolerance_mm` (the model distance has a spread) gives the
// ray's point closest to the joint instead (num_intersections = 0, ok).
MonocularHit MonocularOnSphere(const Ray3& ray, const Eigen::Vector3d& joint_in_world_mm,
                               double distance_mm,
                               const Eigen::Vector3d& reference_in_world_mm,
                               double near_miss_tolerance_mm = 0.0);

// Herda et al. 2.4 step 4, the segment rigidity test: two markers of one
// segment, attached to joints `joint_distance_mm` apart (a bone length, or 0
// for one joint) at distances d_a and d_b, are between
// joint_distance - d_a - d_b and joint_distance + d_a + d_b apart (triangle
// inequality), widened by `tolerance_mm`.
bool SegmentRigidityHolds(const Eigen::Vector3d& marker_a_in_world_mm,
                          double distance_a_mm,
                          const Eigen::Vector3d& marker_b_in_world_mm,
                          double distance_b_mm, double joint_distance_mm,
                          double tolerance_mm);

// Result of binding a marker to its joint sphere.
struct BindResult {
  bool moved = false;
  Eigen::Vector3d position_in_world_mm = Eigen::Vector3d::Zero();
  double excess_mm = 0.0;  // how far beyond distance + tolerance it was, mm (>= 0)
};

// Herda et al. 2.4 step 5, position correction: a marker farther than
// distance_mm + tolerance_mm from its joint is moved along the line to the
// joint onto the sphere of radius distance_mm; nearer markers stay.
BindResult BindToJointSphere(const Eigen::Vector3d& marker_in_world_mm,
                             const Eigen::Vector3d& joint_in_world_mm, double distance_mm,
                             double tolerance_mm);

// Herda et al. 2.4 step 6: constant-acceleration prediction of frame f from
// f-3, f-2, f-1: x_f = 3 x_{f-1} - 3 x_{f-2} + x_{f-3}.
Eigen::Vector3d PredictConstantAcceleration(const Eigen::Vector3d& f_minus_3,
                                            const Eigen::Vector3d& f_minus_2,
                                            const Eigen::Vector3d& f_minus_1);

// Keeps a point within max_distance_mm of a joint (moving it along the line
// to the joint when it is farther): the bound of a prediction, Herda 2.4 step 6.
Eigen::Vector3d ClampToJointDistance(const Eigen::Vector3d& point_in_world_mm,
                                     const Eigen::Vector3d& joint_in_world_mm,
                                     double max_distance_mm);

}  // namespace skeltrack
