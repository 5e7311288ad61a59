#include "core/skeleton/body_solids.h"

#include <gtest/gtest.h>

#include <numbers>

namespace skeltrack {
namespace {

class BodySolidsTest : public ::testing::Test {
 protected:
  BodySolidsTest()
      : s_(DefaultSkeleton()),
        lengths_(s_.DefaultBoneLengths(1750.0)),
        dofs_(RestDofs(s_)) {
    dofs_[2] = 1000.0;
    pose_ = ComputePose(s_, dofs_, lengths_);
  }
  const BodySolid& SolidOf(const BodySolids& solids, const char* segment) {
    for (const BodySolid& solid : solids.solids) {
      if (solid.segment == s_.FindSegment(segment)) return solid;
    }
    ADD_FAILURE() << segment;
    return solids.solids.front();
  }
  const SkeletonDefinition& s_;
  Eigen::VectorXd lengths_;
  Eigen::VectorXd dofs_;
  Pose pose_;
};

TEST_F(BodySolidsTest, HeightEstimateAndDefaultRadii) {
  EXPECT_NEAR(EstimateHeightMm(s_, lengths_), 1750.0, 1e-6);
  const BodySolids solids = BuildBodySolids(s_, pose_, MarkerModel{});
  EXPECT_EQ(solids.solids.size(), 15u);
  const BodySolid& head = SolidOf(solids, "head");
  EXPECT_EQ(head.type, SolidType::kSphere);
  EXPECT_FALSE(head.radius_from_markers);
  EXPECT_NEAR(head.radius_mm, 0.85 * 0.057 * 1750.0, 1e-6);
  const Eigen::Vector3d neck = pose_.joint_in_world_mm[s_.FindJoint("neck")];
  EXPECT_NEAR(head.a_in_world_mm.z() - neck.z(), 0.64 * 0.182 * 1750.0, 1e-6);
  const BodySolid& thigh = SolidOf(solids, "l_thigh");
  EXPECT_EQ(thigh.type, SolidType::kCylinder);
  EXPECT_TRUE(
      thigh.a_in_world_mm.isApprox(pose_.joint_in_world_mm[s_.FindJoint("l_hip")]));
  EXPECT_TRUE(
      thigh.b_in_world_mm.isApprox(pose_.joint_in_world_mm[s_.FindJoint("l_knee")]));
  EXPECT_NEAR(thigh.radius_mm, 0.85 * 0.045 * 1750.0, 1e-6);
}

TEST_F(BodySolidsTest, RadiusFromMarkers) {
  MarkerModel model;
  MarkerAttachment a;
  a.label = "LTHI";
  a.joint = s_.FindJoint("l_knee");
  a.segment = s_.FindSegment("l_thigh");
  a.has_offset = true;
  a.offset_in_segment_mm = Eigen::Vector3d(0.0, 80.0, -200.0);  // 80 mm off the axis
  model.markers.push_back(a);
  MarkerAttachment b = a;
  b.label = "LKNE";
  b.offset_in_segment_mm = Eigen::Vector3d(60.0, 0.0, -300.0);  // 60 mm
  model.markers.push_back(b);
  MarkerAttachment c;  // sphere-only marker on the shank: its joint distance
  c.label = "LTIB";
  c.joint = s_.FindJoint("l_ankle");
  c.segment = s_.FindSegment("l_shank");
  c.has_distance = true;
  c.distance_to_joint_mm = 50.0;
  model.markers.push_back(c);
  BodySolidsOptions options;
  options.radius_scale = 1.0;
  const BodySolids solids = BuildBodySolids(s_, pose_, model, options);
  EXPECT_NEAR(SolidOf(solids, "l_thigh").radius_mm, 70.0, 1e-9);
  EXPECT_TRUE(SolidOf(solids, "l_thigh").radius_from_markers);
  EXPECT_NEAR(SolidOf(solids, "l_shank").radius_mm, 50.0, 1e-9);
  EXPECT_FALSE(SolidOf(solids, "r_shank").radius_from_markers);
  EXPECT_EQ(BodySolidsOptions{}.Check(), "");
  options.radius_scale = 0.0;
  EXPECT_NE(options.Check(), "");
}

TEST_F(BodySolidsTest, OcclusionByTheOtherLegAndTheHead) {
  const BodySolids solids = BuildBodySolids(s_, pose_, MarkerModel{});
  const int l_shank = s_.FindSegment("l_shank");
  // A marker on the inside of the left shank, camera far to the subject's right.
  const Eigen::Vector3d l_knee = pose_.joint_in_world_mm[s_.FindJoint("l_knee")];
  const Eigen::Vector3d marker = l_knee + Eigen::Vector3d(0.0, -45.0, -150.0);
  const Eigen::Vector3d camera_right = marker + Eigen::Vector3d(0.0, -4000.0, 0.0);
  const OcclusionResult hit =
      FindOcclusion(s_, solids, marker, camera_right, l_shank, s_.FindJoint("l_ankle"));
  EXPECT_TRUE(hit.occluded);
  EXPECT_EQ(hit.segment, s_.FindSegment("r_shank"));
  EXPECT_GT(hit.t, 0.0);
  EXPECT_LT(hit.t, 0.1);
  // The same marker seen from the left or the front is not occluded.
  EXPECT_FALSE(
      Occludes(s_, solids, marker, marker + Eigen::Vector3d(0, 4000.0, 0), l_shank));
  EXPECT_FALSE(
      Occludes(s_, solids, marker, marker + Eigen::Vector3d(4000.0, 0, 0), l_shank));
  // A point behind the torso seen from the front: hidden by the torso unless
  // the torso is the marker's own segment.
  const Eigen::Vector3d lumbar = pose_.joint_in_world_mm[s_.FindJoint("lumbar")];
  const Eigen::Vector3d back = lumbar + Eigen::Vector3d(-150.0, 0.0, 100.0);
  const Eigen::Vector3d front_camera = back + Eigen::Vector3d(4000.0, 0.0, 0.0);
  EXPECT_TRUE(Occludes(s_, solids, back, front_camera, s_.FindSegment("pelvis")));
  EXPECT_FALSE(Occludes(s_, solids, back, front_camera, s_.FindSegment("torso")));
  // Head sphere: a marker behind the head top, camera in front at eye level.
  const Eigen::Vector3d head_center = SolidOf(solids, "head").a_in_world_mm;
  const Eigen::Vector3d behind = head_center + Eigen::Vector3d(-120.0, 0.0, 0.0);
  const OcclusionResult by_head =
      FindOcclusion(s_, solids, behind, behind + Eigen::Vector3d(3000.0, 0, 0),
                    s_.FindSegment("torso"));
  EXPECT_TRUE(by_head.occluded);
  EXPECT_EQ(by_head.segment, s_.FindSegment("head"));
}

}  // namespace
}  // namespace skeltrack
