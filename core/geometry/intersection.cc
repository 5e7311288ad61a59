#include "core/geometry/intersection.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace skeltrack {
namespace {

// A closed parameter interval [lo, hi]; empty when lo > hi.
struct Interval {
  double lo = 0.0;
  double hi = 0.0;
  bool Empty() const { return lo > hi; }
};

constexpr Interval kEmpty{1.0, 0.0};
constexpr Interval kAll{-std::numeric_limits<double>::infinity(),
                        std::numeric_limits<double>::infinity()};

Interval Intersect(const Interval& a, const Interval& b) {
  return {std::max(a.lo, b.lo), std::min(a.hi, b.hi)};
}

// The t where a t^2 + 2 b t + c <= 0, for a >= 0 (a quadratic form).
Interval QuadraticNonPositive(double a, double b, double c, double scale) {
  if (a <= 1e-24 * scale) return c <= 0.0 ? kAll : kEmpty;
  const double discriminant = b * b - a * c;
  if (discriminant < 0.0) return kEmpty;
  const double root = std::sqrt(discriminant);
  return {(-b - root) / a, (-b + root) / a};
}

// Parameters t of the segment a + t d inside the solid ball (c, r).
Interval BallInterval(const Eigen::Vector3d& a, const Eigen::Vector3d& d,
                      const Eigen::Vector3d& center, double radius) {
  const Eigen::Vector3d m = a - center;
  return QuadraticNonPositive(d.squaredNorm(), m.dot(d),
                              m.squaredNorm() - radius * radius,
                              d.squaredNorm() + m.squaredNorm() + 1e-300);
}

// Axial slab 0 <= (x - p).w <= |w|^2 along x = a + t d.
Interval SlabInterval(const Eigen::Vector3d& m, const Eigen::Vector3d& d,
                      const Eigen::Vector3d& w) {
  const double length2 = w.squaredNorm();
  const double start = m.dot(w), rate = d.dot(w);
  if (rate == 0.0) return (start >= 0.0 && start <= length2) ? kAll : kEmpty;
  const double t0 = -start / rate, t1 = (length2 - start) / rate;
  return {std::min(t0, t1), std::max(t0, t1)};
}

ClosestPoints MakeClosestPoints(const Eigen::Vector3d& origin_a,
                                const Eigen::Vector3d& dir_a,
                                const Eigen::Vector3d& origin_b,
                                const Eigen::Vector3d& dir_b, double s, double t,
                                bool parallel) {
  ClosestPoints result;
  result.s_a = s;
  result.s_b = t;
  result.point_on_a = origin_a + s * dir_a;
  result.point_on_b = origin_b + t * dir_b;
  result.midpoint = 0.5 * (result.point_on_a + result.point_on_b);
  result.distance_mm = (result.point_on_a - result.point_on_b).norm();
  result.parallel = parallel;
  return result;
}

// Relative tolerance on a e - b^2 under which two directions count as parallel.
constexpr double kParallelTolerance = 1e-14;

}  // namespace

RaySphereHits IntersectRaySphere(const Ray3& ray,
                                 const Eigen::Vector3d& center_in_world_mm,
                                 double radius_mm, double tangent_tolerance_mm) {
  RaySphereHits hits;
  const Eigen::Vector3d& d = ray.direction_in_world;
  const double a = d.squaredNorm();
  if (!(a > 0.0) || !(radius_mm >= 0.0)) return hits;
  const Eigen::Vector3d m = ray.origin_in_world - center_in_world_mm;
  const double b = m.dot(d);
  const double c = m.squaredNorm() - radius_mm * radius_mm;
  const double closest_s = -b / a;
  const double line_distance2 = std::max(0.0, m.squaredNorm() - b * b / a);
  const double line_distance = std::sqrt(line_distance2);
  auto add = [&](double s) {
    if (s < 0.0) return;
    hits.ray_parameters[hits.count] = s;
    hits.points_in_world_mm[hits.count] = ray.origin_in_world + s * d;
    ++hits.count;
  };
  if (std::abs(line_distance - radius_mm) <= tangent_tolerance_mm) {
    add(closest_s);
    return hits;
  }
  if (line_distance > radius_mm) return hits;
  // Roots without cancellation: one from the quadratic formula, the other
  // from the product of the roots c / a (Numerical Recipes 5.6).
  const double root = std::sqrt(std::max(0.0, b * b - a * c));
  double s_near, s_far;
  if (b > 0.0) {
    s_near = (-b - root) / a;
    s_far = c / (a * s_near);
  } else {
    s_far = (-b + root) / a;
    s_near = c / (a * s_far);
  }
  add(s_near);
  add(s_far);
  return hits;
}

SegmentHit IntersectSegmentSphere(const Eigen::Vector3d& segment_a_mm,
                                  const Eigen::Vector3d& segment_b_mm,
                                  const Eigen::Vector3d& center_mm, double radius_mm) {
  SegmentHit hit;
  const Interval inside = Intersect(
      BallInterval(segment_a_mm, segment_b_mm - segment_a_mm, center_mm, radius_mm),
      {0.0, 1.0});
  if (inside.Empty()) return hit;
  hit.hit = true;
  hit.t_enter = inside.lo;
  hit.t_exit = inside.hi;
  return hit;
}

const char* ToString(CylinderCaps caps) {
  switch (caps) {
    case CylinderCaps::kFlat:
      return "flat";
    case CylinderCaps::kRound:
      return "round";
    case CylinderCaps::kNone:
      return "none";
  }
  return "unknown";
}

SegmentHit IntersectSegmentCylinder(const Eigen::Vector3d& segment_a_mm,
                                    const Eigen::Vector3d& segment_b_mm,
                                    const Eigen::Vector3d& axis_p_mm,
                                    const Eigen::Vector3d& axis_q_mm, double radius_mm,
                                    CylinderCaps caps) {
  SegmentHit hit;
  const Interval unit{0.0, 1.0};
  const Eigen::Vector3d d = segment_b_mm - segment_a_mm;
  const Eigen::Vector3d w = axis_q_mm - axis_p_mm;
  const double length2 = w.squaredNorm();
  if (length2 == 0.0) {
    // A zero-length axis: the capsule is a ball, the other two are empty.
    if (caps == CylinderCaps::kRound) {
      return IntersectSegmentSphere(segment_a_mm, segment_b_mm, axis_p_mm, radius_mm);
    }
    return hit;
  }
  const Eigen::Vector3d m = segment_a_mm - axis_p_mm;
  // Components perpendicular to the axis: |m_perp + t d_perp|^2 vs r^2.
  const Eigen::Vector3d m_perp = m - (m.dot(w) / length2) * w;
  const Eigen::Vector3d d_perp = d - (d.dot(w) / length2) * w;
  const double qa = d_perp.squaredNorm(), qb = m_perp.dot(d_perp),
               qc = m_perp.squaredNorm() - radius_mm * radius_mm;
  const double scale = d.squaredNorm() + m.squaredNorm() + 1e-300;
  const Interval slab = SlabInterval(m, d, w);

  if (caps == CylinderCaps::kNone) {
    // Crossings of the lateral surface inside the slab.
    if (qa <= 1e-24 * scale) {
      // Parallel to the axis: the segment lies on the surface or never meets it.
      if (std::abs(qc) > 1e-12 * radius_mm * radius_mm) return hit;
      const Interval on = Intersect(slab, unit);
      if (on.Empty()) return hit;
      hit = {true, on.lo, on.hi};
      return hit;
    }
    const double discriminant = qb * qb - qa * qc;
    if (discriminant < 0.0) return hit;
    const double root = std::sqrt(discriminant);
    for (double t : {(-qb - root) / qa, (-qb + root) / qa}) {
      if (t < 0.0 || t > 1.0 || t < slab.lo || t > slab.hi) continue;
      if (!hit.hit) {
        hit = {true, t, t};
      } else {
        hit.t_exit = t;
      }
    }
    return hit;
  }

  const Interval tube = QuadraticNonPositive(qa, qb, qc, scale);
  Interval inside = Intersect(Intersect(tube, slab), unit);
  if (caps == CylinderCaps::kRound) {
    // A capsule is convex, so the union of the tube part and the two end
    // balls along the segment is one interval.
    for (const Eigen::Vector3d* end : {&axis_p_mm, &axis_q_mm}) {
      const Interval ball =
          Intersect(BallInterval(segment_a_mm, d, *end, radius_mm), unit);
      if (ball.Empty()) continue;
      if (inside.Empty()) {
        inside = ball;
      } else {
        inside = {std::min(inside.lo, ball.lo), std::max(inside.hi, ball.hi)};
      }
    }
  }
  if (inside.Empty()) return hit;
  hit = {true, inside.lo, inside.hi};
  return hit;
}

ClosestPoints ClosestPointsBetweenLines(const Ray3& a, const Ray3& b) {
  const Eigen::Vector3d& da = a.direction_in_world;
  const Eigen::Vector3d& db = b.direction_in_world;
  const Eigen::Vector3d r = a.origin_in_world - b.origin_in_world;
  const double aa = da.squaredNorm(), ee = db.squaredNorm(), bb = da.dot(db);
  const double c = da.dot(r), f = db.dot(r);
  const double denominator = aa * ee - bb * bb;
  if (denominator <= kParallelTolerance * aa * ee) {
    return MakeClosestPoints(a.origin_in_world, da, b.origin_in_world, db, 0.0,
                             ee > 0.0 ? f / ee : 0.0, true);
  }
  return MakeClosestPoints(a.origin_in_world, da, b.origin_in_world, db,
                           (bb * f - c * ee) / denominator,
                           (aa * f - bb * c) / denominator, false);
}

ClosestPoints ClosestPointsBetweenRays(const Ray3& a, const Ray3& b) {
  const ClosestPoints lines = ClosestPointsBetweenLines(a, b);
  if (!lines.parallel && lines.s_a >= 0.0 && lines.s_b >= 0.0) return lines;
  // The squared distance is a convex quadratic in (s, t); off the interior
  // the minimum over the quadrant lies on the edge s = 0 or t = 0.
  const Eigen::Vector3d& da = a.direction_in_world;
  const Eigen::Vector3d& db = b.direction_in_world;
  const Eigen::Vector3d r = a.origin_in_world - b.origin_in_world;
  const double aa = da.squaredNorm(), ee = db.squaredNorm();
  const double t_on_edge = ee > 0.0 ? std::max(0.0, db.dot(r) / ee) : 0.0;
  const double s_on_edge = aa > 0.0 ? std::max(0.0, -da.dot(r) / aa) : 0.0;
  const ClosestPoints edge_s = MakeClosestPoints(a.origin_in_world, da, b.origin_in_world,
                                                 db, 0.0, t_on_edge, lines.parallel);
  const ClosestPoints edge_t = MakeClosestPoints(a.origin_in_world, da, b.origin_in_world,
                                                 db, s_on_edge, 0.0, lines.parallel);
  return edge_t.distance_mm < edge_s.distance_mm ? edge_t : edge_s;
}

ClosestPoints ClosestPointsBetweenSegments(const Eigen::Vector3d& a0,
                                           const Eigen::Vector3d& a1,
                                           const Eigen::Vector3d& b0,
                                           const Eigen::Vector3d& b1) {
  // Ericson, Real-Time Collision Detection 5.1.9 (ClosestPtSegmentSegment).
  const Eigen::Vector3d d1 = a1 - a0, d2 = b1 - b0, r = a0 - b0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  const double kEpsilon = 1e-300;
  double s = 0.0, t = 0.0;
  bool parallel = false;
  if (a <= kEpsilon && e <= kEpsilon) {
    parallel = true;
  } else if (a <= kEpsilon) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kEpsilon) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2);
      const double denominator = a * e - b * b;
      if (denominator > kParallelTolerance * a * e) {
        s = std::clamp((b * f - c * e) / denominator, 0.0, 1.0);
      } else {
        parallel = true;
      }
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return MakeClosestPoints(a0, d1, b0, d2, s, t, parallel);
}

double ClosestSegmentParameter(const Eigen::Vector3d& point, const Eigen::Vector3d& a,
                               const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double length2 = ab.squaredNorm();
  if (!(length2 > 0.0)) return 0.0;
  return std::clamp((point - a).dot(ab) / length2, 0.0, 1.0);
}

double PointSegmentDistanceMm(const Eigen::Vector3d& point, const Eigen::Vector3d& a,
                              const Eigen::Vector3d& b) {
  const double t = ClosestSegmentParameter(point, a, b);
  return (point - (a + t * (b - a))).norm();
}

double PointLineDistanceMm(const Eigen::Vector3d& point, const Ray3& ray) {
  const Eigen::Vector3d d = point - ray.origin_in_world;
  return (d - ray.direction_in_world * ray.direction_in_world.dot(d)).norm();
}

Eigen::Vector3d NearestPointToLines(const std::vector<Ray3>& rays,
                                    const Eigen::Vector3d& prior, double prior_weight) {
  Eigen::Matrix3d a = prior_weight * Eigen::Matrix3d::Identity();
  Eigen::Vector3d b = prior_weight * prior;
  for (const Ray3& ray : rays) {
    const Eigen::Matrix3d across =
        Eigen::Matrix3d::Identity() -
        ray.direction_in_world * ray.direction_in_world.transpose();
    a += across;
    b += across * ray.origin_in_world;
  }
  return a.ldlt().solve(b);
}

std::optional<double> PixelsAcrossSight(const Camera& camera,
                                        const Eigen::Vector3d& point,
                                        const Eigen::Vector2d& pixel, double step_mm) {
  const Eigen::Vector3d sight = (point - camera.CenterInWorld()).normalized();
  Eigen::Vector3d across = sight.cross(Eigen::Vector3d::UnitZ());
  if (across.norm() < 1e-6) across = sight.cross(Eigen::Vector3d::UnitX());
  const std::optional<Eigen::Vector2d> edge =
      camera.Project(point + step_mm * across.normalized());
  if (!edge) return std::nullopt;
  return (*edge - pixel).norm();
}

}  // namespace skeltrack
