#include "core/identification/inventory_geometry.h"

#include <cmath>

#include "core/geometry/intersection.h"

namespace skeltrack {

MonocularHit MonocularOnSphere(const Ray3& ray, const Eigen::Vector3d& joint_in_world_mm,
                               double distance_mm,
                               const Eigen::Vector3d& reference_in_world_mm,
                               double near_miss_tolerance_mm) {
  MonocularHit hit;
  const RaySphereHits hits = IntersectRaySphere(ray, joint_in_world_mm, distance_mm);
  hit.num_intersections = hits.count;
  if (hits.count == 0) {
    // The ray misses the sphere: accept its point nearest the joint when the
    // miss is within the model's spread (in front of the camera only).
    const double s =
        (joint_in_world_mm - ray.origin_in_world).dot(ray.direction_in_world);
    if (s <= 0.0) return hit;
    const Eigen::Vector3d closest = ray.origin_in_world + s * ray.direction_in_world;
    if ((closest - joint_in_world_mm).norm() > distance_mm + near_miss_tolerance_mm) {
      return hit;
    }
    hit.ok = true;
    hit.point_in_world_mm = closest;
    hit.distance_to_reference_mm = (closest - reference_in_world_mm).norm();
    return hit;
  }
  for (int k = 0; k < hits.count; ++k) {
    const double d = (hits.points_in_world_mm[k] - reference_in_world_mm).norm();
    if (d < hit.distance_to_reference_mm) {
      hit.other_distance_to_reference_mm = hit.distance_to_reference_mm;
      hit.ok = true;
      hit.point_in_world_mm = hits.points_in_world_mm[k];
      hit.distance_to_reference_mm = d;
    } else {
      hit.other_distance_to_reference_mm = d;
    }
  }
  return hit;
}

bool SegmentRigidityHolds(const Eigen::Vector3d& marker_a_in_world_mm,
                          double distance_a_mm,
                          const Eigen::Vector3d& marker_b_in_world_mm,
                          double distance_b_mm, double joint_distance_mm,
                          double tolerance_mm) {
  const double d = (marker_a_in_world_mm - marker_b_in_world_mm).norm();
  const double reach = distance_a_mm + distance_b_mm;
  const double lower = std::max(0.0, joint_distance_mm - reach) - tolerance_mm;
  const double upper = joint_distance_mm + reach + tolerance_mm;
  return d >= lower && d <= upper;
}

BindResult BindToJointSphere(const Eigen::Vector3d& marker_in_world_mm,
                             const Eigen::Vector3d& joint_in_world_mm, double distance_mm,
                             double tolerance_mm) {
  BindResult result;
  result.position_in_world_mm = marker_in_world_mm;
  const Eigen::Vector3d offset = marker_in_world_mm - joint_in_world_mm;
  const double r = offset.norm();
  if (r <= distance_mm + tolerance_mm || r <= 0.0) return result;
  result.moved = true;
  result.excess_mm = r - distance_mm - tolerance_mm;
  result.position_in_world_mm = joint_in_world_mm + offset * (distance_mm / r);
  return result;
}

Eigen::Vector3d PredictConstantAcceleration(const Eigen::Vector3d& f_minus_3,
                                            const Eigen::Vector3d& f_minus_2,
                                            const Eigen::Vector3d& f_minus_1) {
  return 3.0 * f_minus_1 - 3.0 * f_minus_2 + f_minus_3;
}

Eigen::Vector3d ClampToJointDistance(const Eigen::Vector3d& point_in_world_mm,
                                     const Eigen::Vector3d& joint_in_world_mm,
                                     double max_distance_mm) {
  const Eigen::Vector3d offset = point_in_world_mm - joint_in_world_mm;
  const double r = offset.norm();
  if (r <= max_distance_mm || r <= 0.0) return point_in_world_mm;
  return joint_in_world_mm + offset * (max_distance_mm / r);
}

}  // namespace skeltrack
