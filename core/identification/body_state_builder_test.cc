#include "core/identification/body_state_builder.h"

#include <gtest/gtest.h>

namespace skeltrack {
namespace {

TEST(BodyStateBuilderTest, AnchorsFollowThePostureAndTheMarkerModel) {
  const SkeletonDefinition& s = DefaultSkeleton();
  MarkerSet set;
  set.markers.push_back({"LELB", "l_elbow", "l_upperarm"});
  set.markers.push_back({"LWRA", "l_wrist", ""});
  MarkerModel model = MarkerModelFromMarkerSet(s, set);
  // LELB: a reliable offset; LWRA: a distance only.
  model.markers[0].has_distance = true;
  model.markers[0].distance_to_joint_mm = 45.0;
  model.markers[0].distance_spread_mm = 1.0;
  model.markers[0].has_offset = true;
  model.markers[0].offset_in_segment_mm = Eigen::Vector3d(0.0, 45.0, -300.0);
  model.markers[0].offset_spread_mm = Eigen::Vector3d(1.0, 1.0, 1.0);
  model.markers[1].has_distance = true;
  model.markers[1].distance_to_joint_mm = 30.0;
  model.markers[1].distance_spread_mm = 2.0;

  Eigen::VectorXd dofs = RestDofs(s);
  dofs.head<3>() = Eigen::Vector3d(100.0, 200.0, 1000.0);
  dofs[s.FindDof("l_elbow.flexion")] = 0.8;
  const Pose pose = ComputePose(s, dofs, s.DefaultBoneLengths(1750.0));
  // Labels: LWRA, an unknown label, LELB.
  const BodyState body = MakeBodyState(s, pose, model, {1, -1, 0}, 5.0);
  ASSERT_TRUE(body.valid);
  ASSERT_EQ(body.NumLabels(), 3);
  EXPECT_EQ(body.anchors[0].joint, s.FindJoint("l_wrist"));
  EXPECT_NEAR(
      (body.anchors[0].joint_in_world_mm - pose.joint_in_world_mm[s.FindJoint("l_wrist")])
          .norm(),
      0.0, 1e-12);
  EXPECT_DOUBLE_EQ(body.anchors[0].distance_mm, 30.0);
  EXPECT_FALSE(body.anchors[0].offset_reliable);
  EXPECT_EQ(body.anchors[1].joint, -1);
  EXPECT_TRUE(body.anchors[2].offset_reliable);
  EXPECT_NEAR(
      (body.anchors[2].model_in_world_mm - PredictMarker(s, pose, model.markers[0]))
          .norm(),
      0.0, 1e-12);
  // The normal of LELB points away from the upper arm's axis, unit length.
  const Eigen::Vector3d& n = body.anchors[2].normal_in_world;
  EXPECT_NEAR(n.norm(), 1.0, 1e-12);
  const Eigen::Vector3d shoulder = pose.joint_in_world_mm[s.FindJoint("l_shoulder")];
  const Eigen::Vector3d elbow = pose.joint_in_world_mm[s.FindJoint("l_elbow")];
  EXPECT_NEAR(n.dot((elbow - shoulder).normalized()), 0.0, 1e-9);
  // Rigidity relations: LWRA (wrist) and LELB (elbow) ride the forearm bone.
  EXPECT_TRUE(body.Related(0, 2));
  EXPECT_NEAR(body.JointDistanceMm(0, 2),
              (pose.joint_in_world_mm[s.FindJoint("l_wrist")] - elbow).norm(), 1e-12);
  // With a strict reliability threshold the offset is not used.
  EXPECT_FALSE(MakeBodyState(s, pose, model, {1, -1, 0}, 1.0).anchors[2].offset_reliable);
}

}  // namespace
}  // namespace skeltrack
