#include "core/skeleton/marker_model.h"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "core/util/error.h"

namespace skeltrack {
namespace {

MarkerSet TwoMarkers() {
  MarkerSet set;
  set.markers.push_back({"LELB", "l_elbow", "l_upperarm"});
  set.markers.push_back({"LWRA", "l_wrist", ""});
  return set;
}

TEST(MarkerModelTest, FromMarkerSetResolvesJointsAndSegments) {
  const SkeletonDefinition& s = DefaultSkeleton();
  const MarkerModel model = MarkerModelFromMarkerSet(s, TwoMarkers());
  ASSERT_EQ(model.NumMarkers(), 2);
  EXPECT_EQ(model.markers[0].joint, s.FindJoint("l_elbow"));
  EXPECT_EQ(model.markers[0].segment, s.FindSegment("l_upperarm"));
  EXPECT_EQ(model.markers[1].segment,
            s.FindSegment("l_hand"));  // default: joint's segment
  EXPECT_FALSE(model.markers[0].has_offset);
  EXPECT_EQ(model.Find("subject:LWRA"), 1);
  EXPECT_EQ(model.Find("RWRA"), -1);

  MarkerSet bad = TwoMarkers();
  bad.markers[1].joint = "l_paw";
  try {
    MarkerModelFromMarkerSet(s, bad, "set.toml");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "markers.LWRA.joint");
    EXPECT_EQ(e.file(), "set.toml");
  }
  bad = TwoMarkers();
  bad.markers[0].segment = "wing";
  EXPECT_THROW(MarkerModelFromMarkerSet(s, bad), InputError);
  bad = TwoMarkers();
  bad.markers[1].label = "LELB";
  EXPECT_THROW(MarkerModelFromMarkerSet(s, bad), InputError);
}

// Markers rigidly attached to their segment: the estimated offsets are exact,
// the distance is constant (zero spread) and the prediction reproduces them.
TEST(MarkerModelTest, EstimatesOffsetsAndDistancesOfRigidMarkers) {
  const SkeletonDefinition& s = DefaultSkeleton();
  MarkerModel model = MarkerModelFromMarkerSet(s, TwoMarkers());
  const Eigen::VectorXd lengths = s.DefaultBoneLengths(1700.0);
  const Eigen::Vector3d offset_elbow(10.0, 45.0, -300.0);  // in l_upperarm frame
  const Eigen::Vector3d offset_wrist(0.0, 30.0, 20.0);     // in l_hand frame
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<Pose> poses;
  std::vector<Eigen::Vector3d> elbow_obs;
  std::vector<Eigen::Vector3d> wrist_obs;
  for (int f = 0; f < 50; ++f) {
    Eigen::VectorXd dofs = RestDofs(s);
    for (int d = 0; d < s.NumDofs(); ++d) dofs[d] = 0.3 * noise(rng);
    dofs.head<3>() *= 1000.0;
    dofs = ClampToLimits(s, dofs);
    const Pose pose = ComputePose(s, dofs, lengths);
    poses.push_back(pose);
    const int upper = s.FindJoint("l_shoulder");
    const int wrist = s.FindJoint("l_wrist");
    elbow_obs.push_back(pose.joint_in_world_mm[upper] +
                        pose.world_from_joint[upper] * offset_elbow);
    wrist_obs.push_back(pose.joint_in_world_mm[wrist] +
                        pose.world_from_joint[wrist] * offset_wrist);
  }
  EstimateAttachmentStatistics(s, poses, elbow_obs, &model.markers[0]);
  EstimateAttachmentStatistics(s, poses, wrist_obs, &model.markers[1]);
  const MarkerAttachment& wrist = model.markers[1];
  EXPECT_TRUE(wrist.has_offset);
  EXPECT_TRUE(wrist.offset_in_segment_mm.isApprox(offset_wrist, 1e-9));
  EXPECT_NEAR(wrist.offset_spread_mm.norm(), 0.0, 1e-9);
  EXPECT_NEAR(wrist.distance_to_joint_mm, offset_wrist.norm(), 1e-9);
  EXPECT_NEAR(wrist.distance_spread_mm, 0.0, 1e-9);
  EXPECT_EQ(wrist.num_samples, 50);
  // The elbow marker sits on the upper arm; its distance to the elbow joint
  // is constant too, since both move with the upper arm.
  const MarkerAttachment& elbow = model.markers[0];
  const double upper_arm = lengths[s.FindBone("l_shoulder->l_elbow")];
  EXPECT_NEAR(elbow.distance_to_joint_mm,
              (offset_elbow - Eigen::Vector3d(0, 0, -upper_arm)).norm(), 1e-9);
  for (size_t f = 0; f < poses.size(); ++f) {
    EXPECT_TRUE(PredictMarker(s, poses[f], elbow).isApprox(elbow_obs[f], 1e-9));
    EXPECT_TRUE(PassesDistanceTest(poses[f], elbow, elbow_obs[f]));
    // 25 mm further out fails the test (3 x 0 spread, 10 mm minimum).
    const Eigen::Vector3d joint = poses[f].joint_in_world_mm[elbow.joint];
    const Eigen::Vector3d out = elbow_obs[f] + 25.0 * (elbow_obs[f] - joint).normalized();
    EXPECT_FALSE(PassesDistanceTest(poses[f], elbow, out));
    EXPECT_NEAR(DistanceToJointMm(poses[f], elbow, out),
                elbow.distance_to_joint_mm + 25.0, 1e-9);
  }
}

TEST(MarkerModelTest, RobustStatisticsIgnoreAnOutlierFrame) {
  const SkeletonDefinition& s = DefaultSkeleton();
  MarkerModel model = MarkerModelFromMarkerSet(s, TwoMarkers());
  const Eigen::VectorXd lengths = s.DefaultBoneLengths(1700.0);
  const Pose pose = ComputePose(s, RestDofs(s), lengths);
  const int wrist = s.FindJoint("l_wrist");
  std::vector<Pose> poses(9, pose);
  std::vector<Eigen::Vector3d> obs;
  for (int f = 0; f < 9; ++f) {
    obs.push_back(pose.joint_in_world_mm[wrist] + Eigen::Vector3d(0, 40.0 + (f % 3), 0));
  }
  obs[4] += Eigen::Vector3d(0, 500.0, 0);  // one wrong frame
  EstimateAttachmentStatistics(s, poses, obs, &model.markers[1]);
  EXPECT_NEAR(model.markers[1].distance_to_joint_mm, 41.0, 1e-9);
  EXPECT_NEAR(model.markers[1].distance_spread_mm, 1.4826, 1e-9);
  EXPECT_NEAR(model.markers[1].offset_in_segment_mm.y(), 41.0, 1e-9);
}

TEST(MarkerModelTest, JsonRoundTrip) {
  const SkeletonDefinition& s = DefaultSkeleton();
  MarkerModel model = MarkerModelFromMarkerSet(s, TwoMarkers());
  model.markers[0].has_offset = true;
  model.markers[0].offset_in_segment_mm = Eigen::Vector3d(1.5, -2.0, 3.25);
  model.markers[0].offset_spread_mm = Eigen::Vector3d(0.5, 0.25, 0.125);
  model.markers[0].has_distance = true;
  model.markers[0].distance_to_joint_mm = 61.0;
  model.markers[0].distance_spread_mm = 2.5;
  model.markers[0].num_samples = 17;
  const nlohmann::json json = MarkerModelToJson(s, model);
  const MarkerModel back = MarkerModelFromJson(s, nlohmann::json::parse(json.dump()));
  ASSERT_EQ(back.NumMarkers(), 2);
  EXPECT_EQ(back.markers[0].label, "LELB");
  EXPECT_EQ(back.markers[0].segment, s.FindSegment("l_upperarm"));
  EXPECT_TRUE(
      back.markers[0].offset_in_segment_mm.isApprox(Eigen::Vector3d(1.5, -2.0, 3.25)));
  EXPECT_DOUBLE_EQ(back.markers[0].distance_spread_mm, 2.5);
  EXPECT_EQ(back.markers[0].num_samples, 17);
  EXPECT_FALSE(back.markers[1].has_offset);
  nlohmann::json bad = json;
  bad[1]["joint"] = "tail";
  EXPECT_THROW(MarkerModelFromJson(s, bad), InputError);
  bad = json;
  bad[0].erase("label");
  EXPECT_THROW(MarkerModelFromJson(s, bad), InputError);
}

}  // namespace
}  // namespace skeltrack
