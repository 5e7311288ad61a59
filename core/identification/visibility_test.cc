#include "core/identification/visibility.h"

#include <gtest/gtest.h>

#include "core/geometry/intersection.h"
#include "core/identification/test_rig.h"

namespace skeltrack {
namespace {

// A marker on segment 1 facing +y at (0, 60, 1000); four cameras on a ring
// (cam_0 +x, cam_1 +y, cam_2 -x, cam_3 -y); a limb (segment 5) lies across
// the line from the marker to cam_1.
class VisibilityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cameras_ = testing::RingRig(4);
    marker_ = Eigen::Vector3d(0.0, 60.0, 1000.0);
    limb_p_ = Eigen::Vector3d(-300.0, 1000.0, 1119.0);
    limb_q_ = Eigen::Vector3d(300.0, 1000.0, 1119.0);
    occlusion_ = [this](const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                        int exclude_segment, int) {
      if (exclude_segment == kLimbSegment) return false;
      return IntersectSegmentCylinder(from, to, limb_p_, limb_q_, 60.0,
                                      CylinderCaps::kRound)
          .hit;
    };
    expected_.push_back({0, marker_, Eigen::Vector3d::UnitY(), 1, 1});
  }

  static constexpr int kLimbSegment = 5;
  std::vector<Camera> cameras_;
  Eigen::Vector3d marker_;
  Eigen::Vector3d limb_p_;
  Eigen::Vector3d limb_q_;
  OcclusionQuery occlusion_;
  std::vector<ExpectedMarker> expected_;
};

TEST_F(VisibilityTest, NormalAgainstLineOfSight) {
  const VisibilityTester tester(cameras_, VisibilityOptions{});
  EXPECT_TRUE(tester.FacesCamera(marker_, Eigen::Vector3d::UnitY(), 1));
  EXPECT_TRUE(tester.FacesCamera(marker_, Eigen::Vector3d::UnitY(), 0));  // ~91 deg
  EXPECT_FALSE(tester.FacesCamera(marker_, Eigen::Vector3d::UnitY(), 3));
  VisibilityOptions strict;
  strict.max_view_angle_deg = 90.0;  // the paper's "acute"
  const VisibilityTester acute(cameras_, strict);
  EXPECT_FALSE(acute.FacesCamera(marker_, Eigen::Vector3d::UnitY(), 0));
  EXPECT_TRUE(acute.FacesCamera(marker_, Eigen::Vector3d::UnitY(), 1));
}

TEST_F(VisibilityTest, OcclusionTestRejectsAViewThroughALimbCylinder) {
  const VisibilityTester tester(cameras_, VisibilityOptions{});
  EXPECT_TRUE(tester.Occluded(marker_, 1, 1, 1, occlusion_));
  EXPECT_FALSE(tester.Occluded(marker_, 0, 1, 1, occlusion_));
  EXPECT_FALSE(tester.Occluded(marker_, 2, 1, 1, occlusion_));
  // The marker's own segment is excluded.
  EXPECT_FALSE(tester.Occluded(marker_, 1, kLimbSegment, 1, occlusion_));
  VisibilityOptions off;
  off.occlusion = false;
  EXPECT_FALSE(VisibilityTester(cameras_, off).Occluded(marker_, 1, 1, 1, occlusion_));
}

TEST_F(VisibilityTest, FailingViewIsReplacedAndAFailingPairDropped) {
  // Centroids of the marker in all four cameras, of a second marker 25 mm
  // above it in cam_1 (occluded by the limb) and cam_3 (facing away), and of
  // a far point (a reflection on the floor) in cameras 0 and 1.
  const Eigen::Vector3d second = marker_ + Eigen::Vector3d(0.0, 0.0, 25.0);
  const Eigen::Vector3d far_point(1500.0, 1500.0, 20.0);
  const auto frame = testing::Centroids(cameras_, {marker_, second, far_point},
                                        {{0, 1, 2, 3}, {1, 3}, {0, 1}});
  const FrameObservations obs = MakeFrameObservations(cameras_, frame, 0);
  const Reconstructor reconstructor(cameras_, ReconstructionOptions{});
  std::vector<ReconstructedPoint> points;
  CentroidOwners owners = obs.EmptyOwners();
  auto a = reconstructor.Triangulate(obs, {{0, 0}, {1, 0}, {2, 0}});
  auto b = reconstructor.Triangulate(obs, {{1, 1}, {3, 1}});
  auto c = reconstructor.Triangulate(obs, {{0, 1}, {1, 2}});
  ASSERT_TRUE(a && b && c);
  Reconstructor::AddPoint(*a, &points, &owners);
  Reconstructor::AddPoint(*b, &points, &owners);
  Reconstructor::AddPoint(*c, &points, &owners);

  const VisibilityTester tester(cameras_, VisibilityOptions{});
  std::vector<int> old_to_new;
  const VisibilityStats stats = tester.FilterPoints(
      reconstructor, obs, expected_, occlusion_, &points, &owners, &old_to_new);
  EXPECT_EQ(old_to_new, (std::vector<int>{0, -1, 1}));
  EXPECT_EQ(stats.points_tested, 2);
  EXPECT_EQ(stats.points_untested, 1);
  EXPECT_EQ(stats.points_replaced, 1);
  EXPECT_EQ(stats.points_rejected, 1);
  EXPECT_EQ(stats.points_accepted, 0);
  // Views: a: 3 then 2 after the rebuild; b: 2.
  EXPECT_EQ(stats.views_tested, 7);
  EXPECT_EQ(stats.views_rejected_occlusion, 2);
  EXPECT_EQ(stats.views_rejected_visibility, 1);
  EXPECT_EQ(stats.views_accepted, 4);

  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0].NumCameras(), 2);
  EXPECT_EQ(points[0].centroids[0].camera, 0);
  EXPECT_EQ(points[0].centroids[1].camera, 2);
  EXPECT_NEAR((points[0].position_in_world_mm - marker_).norm(), 0.0, 1e-3);
  EXPECT_EQ(points[0].origin, PointOrigin::kBinocular);
  // Owners rewritten: the freed centroids are free, the kept ones point to
  // the new indices.
  EXPECT_EQ(owners[0][0], 0);
  EXPECT_EQ(owners[2][0], 0);
  EXPECT_EQ(owners[1][0], -1);
  EXPECT_EQ(owners[1][1], -1);
  EXPECT_EQ(owners[3][1], -1);
  EXPECT_EQ(owners[0][1], 1);
  EXPECT_EQ(owners[1][2], 1);
}

TEST_F(VisibilityTest, DisabledTestsKeepEveryPoint) {
  const auto frame = testing::Centroids(cameras_, {marker_}, {{1, 3}});
  const FrameObservations obs = MakeFrameObservations(cameras_, frame, 0);
  const Reconstructor reconstructor(cameras_, ReconstructionOptions{});
  std::vector<ReconstructedPoint> points;
  CentroidOwners owners = obs.EmptyOwners();
  Reconstructor::AddPoint(*reconstructor.Triangulate(obs, {{1, 0}, {3, 0}}), &points,
                          &owners);
  VisibilityOptions off;
  off.enabled = false;
  const VisibilityStats stats =
      VisibilityTester(cameras_, off)
          .FilterPoints(reconstructor, obs, expected_, occlusion_, &points, &owners);
  EXPECT_EQ(points.size(), 1u);
  EXPECT_EQ(stats.points_untested, 1);
  EXPECT_EQ(owners[1][0], 0);
}

TEST(VisibilityOptionsTest, CheckNamesTheBadField) {
  VisibilityOptions options;
  EXPECT_EQ(options.Check(), "");
  options.max_view_angle_deg = 200.0;
  EXPECT_NE(options.Check().find("max-view-angle"), std::string::npos);
}

}  // namespace
}  // namespace skeltrack
