#include "core/identification/inventory_geometry.h"

#include <gtest/gtest.h>

namespace skeltrack {
namespace {

TEST(MonocularOnSphereTest, PicksTheIntersectionNearestTheReference) {
  Ray3 ray;
  ray.origin_in_world = Eigen::Vector3d(-1000.0, 0.0, 0.0);
  ray.direction_in_world = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d joint(0.0, 30.0, 0.0);
  // Sphere radius 50 around (0, 30, 0): the ray y = 0 crosses it at x = -40, 40.
  MonocularHit hit = MonocularOnSphere(ray, joint, 50.0, Eigen::Vector3d(35.0, 0.0, 0.0));
  ASSERT_TRUE(hit.ok);
  EXPECT_EQ(hit.num_intersections, 2);
  EXPECT_NEAR(hit.point_in_world_mm.x(), 40.0, 1e-9);
  EXPECT_NEAR(hit.distance_to_reference_mm, 5.0, 1e-9);
  EXPECT_NEAR(hit.other_distance_to_reference_mm, 75.0, 1e-9);
  hit = MonocularOnSphere(ray, joint, 50.0, Eigen::Vector3d(-30.0, 5.0, 0.0));
  ASSERT_TRUE(hit.ok);
  EXPECT_NEAR(hit.point_in_world_mm.x(), -40.0, 1e-9);
}

TEST(MonocularOnSphereTest, NearMissWithinToleranceGivesTheClosestRayPoint) {
  Ray3 ray;
  ray.origin_in_world = Eigen::Vector3d(-1000.0, 52.0, 0.0);
  ray.direction_in_world = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d joint = Eigen::Vector3d::Zero();
  EXPECT_FALSE(MonocularOnSphere(ray, joint, 50.0, Eigen::Vector3d(0, 50, 0), 1.0).ok);
  const MonocularHit hit =
      MonocularOnSphere(ray, joint, 50.0, Eigen::Vector3d(0, 50, 0), 3.0);
  ASSERT_TRUE(hit.ok);
  EXPECT_EQ(hit.num_intersections, 0);
  EXPECT_NEAR((hit.point_in_world_mm - Eigen::Vector3d(0, 52, 0)).norm(), 0.0, 1e-9);
  // A sphere behind the camera is never hit.
  ray.direction_in_world = -Eigen::Vector3d::UnitX();
  ray.origin_in_world = Eigen::Vector3d(-1000.0, 0.0, 0.0);
  EXPECT_FALSE(MonocularOnSphere(ray, joint, 50.0, Eigen::Vector3d::Zero(), 3.0).ok);
}

TEST(SegmentRigidityTest, AcceptsTheTriangleInequalityAndRejectsOutside) {
  // Bone 300 mm, markers 50 and 40 mm from their joints: 210 .. 390 mm apart.
  const Eigen::Vector3d a(0, 0, 0);
  EXPECT_TRUE(
      SegmentRigidityHolds(a, 50.0, Eigen::Vector3d(300, 0, 0), 40.0, 300.0, 0.0));
  EXPECT_TRUE(
      SegmentRigidityHolds(a, 50.0, Eigen::Vector3d(215, 0, 0), 40.0, 300.0, 0.0));
  EXPECT_FALSE(
      SegmentRigidityHolds(a, 50.0, Eigen::Vector3d(200, 0, 0), 40.0, 300.0, 0.0));
  EXPECT_TRUE(
      SegmentRigidityHolds(a, 50.0, Eigen::Vector3d(200, 0, 0), 40.0, 300.0, 10.0));
  EXPECT_FALSE(
      SegmentRigidityHolds(a, 50.0, Eigen::Vector3d(400, 0, 0), 40.0, 300.0, 5.0));
  // Same joint: at most d_a + d_b apart.
  EXPECT_TRUE(SegmentRigidityHolds(a, 50.0, Eigen::Vector3d(0, 85, 0), 40.0, 0.0, 0.0));
  EXPECT_FALSE(SegmentRigidityHolds(a, 50.0, Eigen::Vector3d(0, 95, 0), 40.0, 0.0, 0.0));
}

TEST(BindToJointSphereTest, PullsAStrayMarkerOntoTheSphere) {
  const Eigen::Vector3d joint(100, 200, 300);
  const BindResult stay =
      BindToJointSphere(joint + Eigen::Vector3d(0, 0, 65), joint, 60.0, 10.0);
  EXPECT_FALSE(stay.moved);
  EXPECT_NEAR((stay.position_in_world_mm - joint).norm(), 65.0, 1e-12);
  const BindResult pulled =
      BindToJointSphere(joint + Eigen::Vector3d(0, 90, 0), joint, 60.0, 10.0);
  ASSERT_TRUE(pulled.moved);
  EXPECT_NEAR(pulled.excess_mm, 20.0, 1e-12);
  EXPECT_NEAR((pulled.position_in_world_mm - (joint + Eigen::Vector3d(0, 60, 0))).norm(),
              0.0, 1e-12);
}

TEST(PredictionTest, ConstantAccelerationIsExactOnAParabola) {
  auto x = [](double t) {
    return Eigen::Vector3d(1.0 + 2.0 * t + 0.5 * t * t, -3.0 * t, 7.0 - 0.25 * t * t);
  };
  const Eigen::Vector3d predicted = PredictConstantAcceleration(x(0), x(1), x(2));
  EXPECT_NEAR((predicted - x(3)).norm(), 0.0, 1e-12);
  const Eigen::Vector3d clamped =
      ClampToJointDistance(Eigen::Vector3d(0, 0, 200), Eigen::Vector3d(0, 0, 100), 60.0);
  EXPECT_NEAR(clamped.z(), 160.0, 1e-12);
  EXPECT_NEAR(
      ClampToJointDistance(Eigen::Vector3d(0, 0, 150), Eigen::Vector3d(0, 0, 100), 60.0)
          .z(),
      150.0, 1e-12);
}

}  // namespace
}  // namespace skeltrack
