#include "core/geometry/intersection.h"

#include <gtest/gtest.h>

#include <random>

namespace skeltrack {
namespace {

Ray3 MakeRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) {
  Ray3 ray;
  ray.origin_in_world = origin;
  ray.direction_in_world = direction.normalized();
  return ray;
}

TEST(RaySphereTest, AnalyticCases) {
  const Eigen::Vector3d center(0, 0, 100);
  // Through the centre: two hits at 90 and 110.
  RaySphereHits hits = IntersectRaySphere(MakeRay({0, 0, 0}, {0, 0, 1}), center, 10.0);
  ASSERT_EQ(hits.count, 2);
  EXPECT_NEAR(hits.ray_parameters[0], 90.0, 1e-12);
  EXPECT_NEAR(hits.ray_parameters[1], 110.0, 1e-12);
  EXPECT_LT((hits.points_in_world_mm[0] - Eigen::Vector3d(0, 0, 90)).norm(), 1e-12);
  // Offset by 6: chord half-length 8.
  hits = IntersectRaySphere(MakeRay({6, 0, 0}, {0, 0, 1}), center, 10.0);
  ASSERT_EQ(hits.count, 2);
  EXPECT_NEAR(hits.ray_parameters[0], 92.0, 1e-12);
  EXPECT_NEAR(hits.ray_parameters[1], 108.0, 1e-12);
  // Tangent: one hit.
  hits = IntersectRaySphere(MakeRay({10, 0, 0}, {0, 0, 1}), center, 10.0);
  ASSERT_EQ(hits.count, 1);
  EXPECT_NEAR(hits.ray_parameters[0], 100.0, 1e-9);
  // Miss.
  EXPECT_EQ(IntersectRaySphere(MakeRay({10.5, 0, 0}, {0, 0, 1}), center, 10.0).count, 0);
  // Sphere behind the ray: nothing.
  EXPECT_EQ(IntersectRaySphere(MakeRay({0, 0, 0}, {0, 0, -1}), center, 10.0).count, 0);
  // Origin inside: one hit, going out.
  hits = IntersectRaySphere(MakeRay({0, 0, 95}, {0, 0, 1}), center, 10.0);
  ASSERT_EQ(hits.count, 1);
  EXPECT_NEAR(hits.ray_parameters[0], 15.0, 1e-12);
  // A wider tangency tolerance merges a near-tangent chord into one point.
  hits = IntersectRaySphere(MakeRay({9.9999, 0, 0}, {0, 0, 1}), center, 10.0, 1e-3);
  EXPECT_EQ(hits.count, 1);
}

TEST(RaySphereTest, RandomHitsLieOnTheSphere) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int two = 0, zero = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d center(unit(rng) * 100, unit(rng) * 100, unit(rng) * 100);
    const double radius = 5.0 + 50.0 * std::abs(unit(rng));
    // Aim near the sphere (within 1.5 radii) from anywhere, so all cases occur.
    const Eigen::Vector3d origin =
        Eigen::Vector3d(unit(rng), unit(rng), unit(rng)) * 300.0;
    const Eigen::Vector3d target =
        center + Eigen::Vector3d(unit(rng), unit(rng), unit(rng)) * 1.5 * radius;
    const Ray3 ray = MakeRay(origin, (i % 4 == 0 ? -1.0 : 1.0) * (target - origin));
    const RaySphereHits hits = IntersectRaySphere(ray, center, radius);
    for (int k = 0; k < hits.count; ++k) {
      EXPECT_GE(hits.ray_parameters[k], 0.0);
      EXPECT_NEAR((hits.points_in_world_mm[k] - center).norm(), radius, 1e-9);
    }
    if (hits.count == 2) {
      EXPECT_LT(hits.ray_parameters[0], hits.ray_parameters[1]);
    }
    // Cross-check the count with the line distance and the origin's side.
    const Eigen::Vector3d to_center = center - ray.origin_in_world;
    const double along = to_center.dot(ray.direction_in_world);
    const double line_distance = (to_center - along * ray.direction_in_world).norm();
    const bool inside = to_center.norm() < radius;
    const int expected = line_distance > radius ? 0 : inside ? 1 : along > 0 ? 2 : 0;
    EXPECT_EQ(hits.count, expected);
    two += hits.count == 2;
    zero += hits.count == 0;
  }
  EXPECT_GT(two, 100);
  EXPECT_GT(zero, 100);
}

TEST(SegmentSphereTest, AnalyticCases) {
  const Eigen::Vector3d center(0, 0, 0);
  SegmentHit hit = IntersectSegmentSphere({-20, 0, 0}, {20, 0, 0}, center, 10.0);
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.t_enter, 0.25, 1e-12);
  EXPECT_NEAR(hit.t_exit, 0.75, 1e-12);
  // Ends before reaching the ball.
  EXPECT_FALSE(IntersectSegmentSphere({-30, 0, 0}, {-11, 0, 0}, center, 10.0).hit);
  // Wholly inside.
  hit = IntersectSegmentSphere({-1, 0, 0}, {1, 2, 0}, center, 10.0);
  ASSERT_TRUE(hit.hit);
  EXPECT_EQ(hit.t_enter, 0.0);
  EXPECT_EQ(hit.t_exit, 1.0);
  // Starts inside, leaves.
  hit = IntersectSegmentSphere({0, 0, 0}, {0, 0, 20}, center, 10.0);
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.t_exit, 0.5, 1e-12);
  // Passes by.
  EXPECT_FALSE(IntersectSegmentSphere({-20, 11, 0}, {20, 11, 0}, center, 10.0).hit);
  // A degenerate (point) segment.
  EXPECT_TRUE(IntersectSegmentSphere({3, 0, 0}, {3, 0, 0}, center, 10.0).hit);
  EXPECT_FALSE(IntersectSegmentSphere({30, 0, 0}, {30, 0, 0}, center, 10.0).hit);
}

TEST(SegmentCylinderTest, FlatCaps) {
  const Eigen::Vector3d p(0, 0, 0), q(0, 0, 100);
  // Across the middle, perpendicular: enters at x = -10, leaves at x = 10.
  SegmentHit hit = IntersectSegmentCylinder({-20, 0, 50}, {20, 0, 50}, p, q, 10.0);
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.t_enter, 0.25, 1e-12);
  EXPECT_NEAR(hit.t_exit, 0.75, 1e-12);
  // Beyond the q cap: misses the flat cylinder, hits the capsule.
  EXPECT_FALSE(IntersectSegmentCylinder({-20, 0, 105}, {20, 0, 105}, p, q, 10.0).hit);
  hit = IntersectSegmentCylinder({-20, 0, 105}, {20, 0, 105}, p, q, 10.0,
                                 CylinderCaps::kRound);
  ASSERT_TRUE(hit.hit);
  const double half_chord = std::sqrt(100.0 - 25.0);
  EXPECT_NEAR(hit.t_enter, (20.0 - half_chord) / 40.0, 1e-12);
  EXPECT_NEAR(hit.t_exit, (20.0 + half_chord) / 40.0, 1e-12);
  // Along the axis through the caps: inside from z = 0 to z = 100.
  hit = IntersectSegmentCylinder({0, 5, -50}, {0, 5, 150}, p, q, 10.0);
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.t_enter, 0.25, 1e-12);
  EXPECT_NEAR(hit.t_exit, 0.75, 1e-12);
  // Same for the capsule, which reaches 10 mm further at each end on the axis.
  hit = IntersectSegmentCylinder({0, 0, -50}, {0, 0, 150}, p, q, 10.0,
                                 CylinderCaps::kRound);
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.t_enter, 0.2, 1e-12);
  EXPECT_NEAR(hit.t_exit, 0.8, 1e-12);
  // Parallel to the axis, outside.
  EXPECT_FALSE(IntersectSegmentCylinder({0, 15, -50}, {0, 15, 150}, p, q, 10.0).hit);
  // Wholly inside.
  hit = IntersectSegmentCylinder({1, 1, 10}, {-1, 2, 90}, p, q, 10.0);
  ASSERT_TRUE(hit.hit);
  EXPECT_EQ(hit.t_enter, 0.0);
  EXPECT_EQ(hit.t_exit, 1.0);
  // Too short to reach.
  EXPECT_FALSE(IntersectSegmentCylinder({-30, 0, 50}, {-11, 0, 50}, p, q, 10.0).hit);
}

TEST(SegmentCylinderTest, OpenTube) {
  const Eigen::Vector3d p(0, 0, 0), q(0, 0, 100);
  // Across: two surface crossings.
  SegmentHit hit = IntersectSegmentCylinder({-20, 0, 50}, {20, 0, 50}, p, q, 10.0,
                                            CylinderCaps::kNone);
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.t_enter, 0.25, 1e-12);
  EXPECT_NEAR(hit.t_exit, 0.75, 1e-12);
  // Through the open ends along the axis: no wall crossed.
  EXPECT_FALSE(
      IntersectSegmentCylinder({0, 0, -50}, {0, 0, 150}, p, q, 10.0, CylinderCaps::kNone)
          .hit);
  // From inside out through the wall: one crossing.
  hit =
      IntersectSegmentCylinder({0, 0, 50}, {20, 0, 50}, p, q, 10.0, CylinderCaps::kNone);
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.t_enter, 0.5, 1e-12);
  EXPECT_NEAR(hit.t_exit, 0.5, 1e-12);
  // Wholly inside: misses the wall.
  EXPECT_FALSE(
      IntersectSegmentCylinder({1, 1, 10}, {-1, 2, 90}, p, q, 10.0, CylinderCaps::kNone)
          .hit);
  EXPECT_STREQ(ToString(CylinderCaps::kNone), "none");
}

// Brute force: sample the segment densely and test membership of each point.
bool InsideCylinder(const Eigen::Vector3d& x, const Eigen::Vector3d& p,
                    const Eigen::Vector3d& q, double radius, CylinderCaps caps) {
  const double t = (x - p).dot(q - p) / (q - p).squaredNorm();
  if (caps == CylinderCaps::kRound) return PointSegmentDistanceMm(x, p, q) <= radius;
  if (t < 0.0 || t > 1.0) return false;
  return (x - (p + t * (q - p))).norm() <= radius;
}

TEST(SegmentCylinderTest, RandomScenesAgreeWithSampling) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int hits = 0;
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d p = Eigen::Vector3d(unit(rng), unit(rng), unit(rng)) * 50.0;
    const Eigen::Vector3d q = p + Eigen::Vector3d(unit(rng), unit(rng), unit(rng)) * 80.0;
    const double radius = 5.0 + 20.0 * std::abs(unit(rng));
    // Segments aimed near the axis (within 1.5 radii), of random length.
    const Eigen::Vector3d a = Eigen::Vector3d(unit(rng), unit(rng), unit(rng)) * 120.0;
    const Eigen::Vector3d target =
        p + std::abs(unit(rng)) * 1.4 * (q - p) - 0.2 * (q - p) +
        Eigen::Vector3d(unit(rng), unit(rng), unit(rng)) * radius;
    const Eigen::Vector3d b = a + 2.0 * std::abs(unit(rng)) * (target - a);
    for (CylinderCaps caps : {CylinderCaps::kFlat, CylinderCaps::kRound}) {
      const SegmentHit hit = IntersectSegmentCylinder(a, b, p, q, radius, caps);
      constexpr int kSamples = 4000;
      double first = -1.0, last = -1.0;
      for (int s = 0; s <= kSamples; ++s) {
        const double t = static_cast<double>(s) / kSamples;
        if (InsideCylinder(a + t * (b - a), p, q, radius, caps)) {
          if (first < 0.0) first = t;
          last = t;
        }
      }
      if (first >= 0.0) {
        ASSERT_TRUE(hit.hit) << "case " << i << " caps " << ToString(caps);
        EXPECT_NEAR(hit.t_enter, first, 1.0 / kSamples + 1e-9);
        EXPECT_NEAR(hit.t_exit, last, 1.0 / kSamples + 1e-9);
        ++hits;
      } else if (hit.hit) {
        // Sampling can only miss a sliver narrower than one sample step.
        EXPECT_LT(hit.t_exit - hit.t_enter, 1.0 / kSamples);
      }
      if (hit.hit) {
        const double mid = 0.5 * (hit.t_enter + hit.t_exit);
        EXPECT_TRUE(InsideCylinder(a + mid * (b - a), p, q, radius * (1 + 1e-9), caps));
      }
    }
  }
  EXPECT_GT(hits, 600);
}

TEST(ClosestPointsTest, SkewLines) {
  // Line a along x at z = 0, line b along y at z = 10: closest at the origin
  // and (0, 0, 10).
  const Ray3 a = MakeRay({-5, 0, 0}, {1, 0, 0});
  const Ray3 b = MakeRay({0, -7, 10}, {0, 1, 0});
  const ClosestPoints lines = ClosestPointsBetweenLines(a, b);
  EXPECT_FALSE(lines.parallel);
  EXPECT_NEAR(lines.s_a, 5.0, 1e-12);
  EXPECT_NEAR(lines.s_b, 7.0, 1e-12);
  EXPECT_NEAR(lines.distance_mm, 10.0, 1e-12);
  EXPECT_LT((lines.midpoint - Eigen::Vector3d(0, 0, 5)).norm(), 1e-12);
  // As rays, the same (both parameters positive).
  const ClosestPoints rays = ClosestPointsBetweenRays(a, b);
  EXPECT_NEAR(rays.distance_mm, 10.0, 1e-12);
  // Reverse ray b: its closest point is clamped to its origin.
  const Ray3 b_reversed = MakeRay({0, -7, 10}, {0, -1, 0});
  const ClosestPoints clamped = ClosestPointsBetweenRays(a, b_reversed);
  EXPECT_EQ(clamped.s_b, 0.0);
  EXPECT_NEAR(clamped.s_a, 5.0, 1e-12);
  EXPECT_NEAR(clamped.distance_mm, std::sqrt(49.0 + 100.0), 1e-12);
}

TEST(ClosestPointsTest, ParallelLinesAndRays) {
  const Ray3 a = MakeRay({0, 0, 0}, {1, 0, 0});
  const Ray3 b = MakeRay({3, 4, 0}, {1, 0, 0});
  const ClosestPoints lines = ClosestPointsBetweenLines(a, b);
  EXPECT_TRUE(lines.parallel);
  EXPECT_NEAR(lines.distance_mm, 4.0, 1e-12);
  // Anti-parallel rays pointing away from each other: the origins are closest.
  const Ray3 away = MakeRay({-3, 4, 0}, {-1, 0, 0});
  const ClosestPoints rays = ClosestPointsBetweenRays(a, away);
  EXPECT_NEAR(rays.distance_mm, 5.0, 1e-12);
  EXPECT_EQ(rays.s_a, 0.0);
  EXPECT_EQ(rays.s_b, 0.0);
}

TEST(ClosestPointsTest, RandomRaysAreLocalMinima) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int i = 0; i < 1000; ++i) {
    const Ray3 a = MakeRay(Eigen::Vector3d(unit(rng), unit(rng), unit(rng)) * 100,
                           Eigen::Vector3d(unit(rng), unit(rng), unit(rng)));
    const Ray3 b = MakeRay(Eigen::Vector3d(unit(rng), unit(rng), unit(rng)) * 100,
                           Eigen::Vector3d(unit(rng), unit(rng), unit(rng)));
    const ClosestPoints lines = ClosestPointsBetweenLines(a, b);
    // The connecting vector is perpendicular to both lines.
    const Eigen::Vector3d between = lines.point_on_b - lines.point_on_a;
    EXPECT_NEAR(between.dot(a.direction_in_world), 0.0, 1e-9);
    EXPECT_NEAR(between.dot(b.direction_in_world), 0.0, 1e-9);
    const ClosestPoints rays = ClosestPointsBetweenRays(a, b);
    EXPECT_GE(rays.s_a, 0.0);
    EXPECT_GE(rays.s_b, 0.0);
    EXPECT_GE(rays.distance_mm, lines.distance_mm - 1e-9);
    // No nearby pair of ray points is closer.
    for (double ds : {-0.5, 0.0, 0.5}) {
      for (double dt : {-0.5, 0.0, 0.5}) {
        const double s = std::max(0.0, rays.s_a + ds), t = std::max(0.0, rays.s_b + dt);
        const double d = ((a.origin_in_world + s * a.direction_in_world) -
                          (b.origin_in_world + t * b.direction_in_world))
                             .norm();
        EXPECT_GE(d, rays.distance_mm - 1e-9);
      }
    }
  }
}

TEST(ClosestPointsTest, Segments) {
  // Crossing segments: distance 10 at the middles.
  ClosestPoints c =
      ClosestPointsBetweenSegments({-5, 0, 0}, {5, 0, 0}, {0, -5, 10}, {0, 5, 10});
  EXPECT_NEAR(c.s_a, 0.5, 1e-12);
  EXPECT_NEAR(c.s_b, 0.5, 1e-12);
  EXPECT_NEAR(c.distance_mm, 10.0, 1e-12);
  // Clamped at ends.
  c = ClosestPointsBetweenSegments({0, 0, 0}, {1, 0, 0}, {3, -1, 0}, {3, 1, 0});
  EXPECT_NEAR(c.s_a, 1.0, 1e-12);
  EXPECT_NEAR(c.distance_mm, 2.0, 1e-12);
  // Collinear, disjoint.
  c = ClosestPointsBetweenSegments({0, 0, 0}, {1, 0, 0}, {4, 0, 0}, {6, 0, 0});
  EXPECT_NEAR(c.distance_mm, 3.0, 1e-12);
  // Degenerate (point) segments.
  c = ClosestPointsBetweenSegments({0, 0, 0}, {0, 0, 0}, {0, 3, 4}, {0, 3, 4});
  EXPECT_NEAR(c.distance_mm, 5.0, 1e-12);
}

TEST(PointSegmentTest, DistanceAndParameter) {
  const Eigen::Vector3d a(0, 0, 0), b(10, 0, 0);
  EXPECT_NEAR(PointSegmentDistanceMm({5, 3, 4}, a, b), 5.0, 1e-12);
  EXPECT_NEAR(ClosestSegmentParameter({5, 3, 4}, a, b), 0.5, 1e-12);
  EXPECT_NEAR(PointSegmentDistanceMm({-3, 4, 0}, a, b), 5.0, 1e-12);
  EXPECT_EQ(ClosestSegmentParameter({-3, 4, 0}, a, b), 0.0);
  EXPECT_NEAR(PointSegmentDistanceMm({13, 0, 4}, a, b), 5.0, 1e-12);
  EXPECT_EQ(ClosestSegmentParameter({13, 0, 4}, a, b), 1.0);
  EXPECT_NEAR(PointSegmentDistanceMm({3, 4, 0}, a, a), 5.0, 1e-12);
}

TEST(RayLinesTest, DistanceAndNearestPoint) {
  const Ray3 x_axis = MakeRay({0, 0, 0}, {1, 0, 0});
  EXPECT_NEAR(PointLineDistanceMm({5, 3, 4}, x_axis), 5.0, 1e-12);
  EXPECT_NEAR(PointLineDistanceMm({-7, 0, 2}, x_axis), 2.0,
              1e-12);  // the line, not the ray
  // One ray: the prior's foot on it.
  const Eigen::Vector3d on_one = NearestPointToLines({x_axis}, {40, 3, -4}, 1e-6);
  EXPECT_LT((on_one - Eigen::Vector3d(40, 0, 0)).norm(), 1e-3);
  // Two crossing rays: their crossing, whatever the faint prior.
  const Ray3 up = MakeRay({10, 0, -50}, {0, 0, 1});
  const Eigen::Vector3d crossing = NearestPointToLines({x_axis, up}, {300, 80, 90}, 1e-6);
  EXPECT_LT((crossing - Eigen::Vector3d(10, 0, 0)).norm(), 1e-3);
  // A strong prior wins.
  EXPECT_LT((NearestPointToLines({x_axis}, {40, 3, -4}, 1e6) - Eigen::Vector3d(40, 3, -4))
                .norm(),
            1e-3);
}

TEST(RayLinesTest, PixelsAcrossTheLineOfSight) {
  Camera camera;
  camera.width_px = 1000;
  camera.height_px = 1000;
  camera.K << 1000.0, 0.0, 500.0, 0.0, 1000.0, 500.0, 0.0, 0.0, 1.0;
  // Looking along +z from the origin: a 20 mm step across at 2 m is 10 px.
  const Eigen::Vector3d point(0, 0, 2000);
  const Eigen::Vector2d pixel = *camera.Project(point);
  const std::optional<double> px = PixelsAcrossSight(camera, point, pixel, 20.0);
  ASSERT_TRUE(px.has_value());
  EXPECT_NEAR(*px, 10.0, 1e-3);
  EXPECT_NEAR(
      *PixelsAcrossSight(camera, {0, 0, 4000}, *camera.Project({0, 0, 4000}), 20.0), 5.0,
      1e-3);
}

}  // namespace
}  // namespace skeltrack
