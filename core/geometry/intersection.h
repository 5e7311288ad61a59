#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "core/geometry/camera.h"

namespace skeltrack {

// Intersections of a ray with a sphere surface, sorted by ray parameter.
// Only parameters s >= 0 (the ray, not the line) count; a tangent ray gives
// one point. Ray parameters are in mm when the ray direction is unit.
struct RaySphereHits {
  int count = 0;  // 0, 1 or 2
  std::array<double, 2> ray_parameters = {0.0, 0.0};
  std::array<Eigen::Vector3d, 2> points_in_world_mm = {Eigen::Vector3d::Zero(),
                                                       Eigen::Vector3d::Zero()};
};

// Ray / sphere surface intersection: solves |o + s d - c|^2 = r^2 (Ericson,
// Real-Time Collision Detection 5.3.2). `tangent_tolerance_mm` merges the two
// roots when the ray passes within that distance of tangency.
RaySphereHits IntersectRaySphere(const Ray3& ray,
                                 const Eigen::Vector3d& center_in_world_mm,
                                 double radius_mm, double tangent_tolerance_mm = 1e-9);

// The part of segment a + t (b - a), t in [0, 1], that touches a solid (or,
// for CylinderCaps::kNone, crosses a surface): `hit`, and the first and last
// segment parameters t_enter <= t_exit.
struct SegmentHit {
  bool hit = false;
  double t_enter = 0.0;
  double t_exit = 0.0;
};

// Segment / solid ball (Ericson 5.3.2 restricted to t in [0, 1]).
SegmentHit IntersectSegmentSphere(const Eigen::Vector3d& segment_a_mm,
                                  const Eigen::Vector3d& segment_b_mm,
                                  const Eigen::Vector3d& center_mm, double radius_mm);

// Ends of a cylinder around the axis segment p .. q.
enum class CylinderCaps {
  kFlat,   // solid finite cylinder closed by flat discs at p and q
  kRound,  // capsule: the cylinder closed by half-balls at p and q
  kNone,   // open tube: only the lateral surface between p and q
};
// Stable name of a cap style ("flat", "round", "none").
const char* ToString(CylinderCaps caps);

// Segment / cylinder of `radius_mm` around axis segment p .. q (Ericson
// 5.3.7 for kFlat and kNone; closest segment points for kRound). For kNone,
// t_enter and t_exit are the first and last crossings of the lateral surface
// (equal when it crosses once); a segment wholly inside the tube misses.
SegmentHit IntersectSegmentCylinder(const Eigen::Vector3d& segment_a_mm,
                                    const Eigen::Vector3d& segment_b_mm,
                                    const Eigen::Vector3d& axis_p_mm,
                                    const Eigen::Vector3d& axis_q_mm, double radius_mm,
                                    CylinderCaps caps = CylinderCaps::kFlat);

// Closest points of two rays or lines: parameters along each, the points,
// their midpoint (the two-ray triangulation) and distance, mm.
struct ClosestPoints {
  double s_a = 0.0;
  double s_b = 0.0;
  Eigen::Vector3d point_on_a = Eigen::Vector3d::Zero();
  Eigen::Vector3d point_on_b = Eigen::Vector3d::Zero();
  Eigen::Vector3d midpoint = Eigen::Vector3d::Zero();
  double distance_mm = 0.0;
  bool parallel = false;  // directions (nearly) parallel: s_a chosen as 0 / clamped
};

// Closest points of two infinite lines o + s d (Ericson 5.1.8).
ClosestPoints ClosestPointsBetweenLines(const Ray3& a, const Ray3& b);
// Closest points of two rays, s >= 0 on both (Ericson 5.1.9 with one-sided clamps).
ClosestPoints ClosestPointsBetweenRays(const Ray3& a, const Ray3& b);
// Closest points of two segments, parameters in [0, 1] (Ericson 5.1.9);
// ClosestPoints::s_a/s_b are the segment parameters.
ClosestPoints ClosestPointsBetweenSegments(const Eigen::Vector3d& a0,
                                           const Eigen::Vector3d& a1,
                                           const Eigen::Vector3d& b0,
                                           const Eigen::Vector3d& b1);

// Parameter t in [0, 1] of the point of segment a .. b closest to `point`
// (Ericson 5.1.2); a degenerate segment gives 0.
double ClosestSegmentParameter(const Eigen::Vector3d& point, const Eigen::Vector3d& a,
                               const Eigen::Vector3d& b);
// Distance, mm, from a point to segment a .. b.
double PointSegmentDistanceMm(const Eigen::Vector3d& point, const Eigen::Vector3d& a,
                              const Eigen::Vector3d& b);

// Distance, mm, from a point to the line of a ray (unit direction).
double PointLineDistanceMm(const Eigen::Vector3d& point, const Ray3& ray);

// The point nearest (least squares) the lines of `rays`, pulled to `prior`
// with `prior_weight` (> 0): along a single ray the prior fixes the depth,
// a faint weight (1e-6) leaving the point on the ray at the prior's foot.
Eigen::Vector3d NearestPointToLines(const std::vector<Ray3>& rays,
                                    const Eigen::Vector3d& prior, double prior_weight);

// The length in pixels of the image of a step of `step_mm` across the line
// of sight from `camera` to `point` (horizontal where it can be): a 3-D gate
// around the point in the image, at its depth. nullopt when the step ends
// behind the camera.
std::optional<double> PixelsAcrossSight(const Camera& camera,
                                        const Eigen::Vector3d& point,
                                        const Eigen::Vector2d& pixel, double step_mm);

}  // namespace skeltrack
