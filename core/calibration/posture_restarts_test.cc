#include "core/calibration/posture_restarts.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/skeleton/forward_kinematics.h"

namespace skeltrack {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(PostureRestartsTest, LimbsOfTheDefaultSkeleton) {
  const SkeletonDefinition& s = DefaultSkeleton();
  const std::vector<std::vector<int>> limbs = SkeletonLimbs(s);
  ASSERT_EQ(limbs.size(), 5u);
  for (const std::vector<int>& limb : limbs) {
    const std::string root = s.joint(limb.front()).name;
    if (root == "l_shoulder") {
      EXPECT_EQ(limb, (std::vector<int>{s.FindJoint("l_shoulder"), s.FindJoint("l_elbow"),
                                        s.FindJoint("l_wrist")}));
    } else if (root == "r_hip") {
      EXPECT_EQ(limb, (std::vector<int>{s.FindJoint("r_hip"), s.FindJoint("r_knee"),
                                        s.FindJoint("r_ankle")}));
    } else {
      EXPECT_TRUE(root == "neck" || root == "r_shoulder" || root == "l_hip") << root;
    }
  }
  PostureRestartOptions bad;
  bad.range_fractions = {1.5};
  EXPECT_NE(bad.Check(), "");
  bad.range_fractions = {};
  EXPECT_NE(bad.Check(), "");
  bad = PostureRestartOptions();
  bad.limb_residual_mm = 0.0;
  EXPECT_NE(bad.Check(), "");
  EXPECT_EQ(PostureRestartOptions().Check(), "");
}

// A frame warm-started with the left arm hanging and the right leg back,
// fitted to the joint centres of a posture with the left arm raised overhead
// and the right leg forward: the plain fit stays in a wrong posture, the
// restarts recover it.
TEST(PostureRestartsTest, WrongPostureFrameIsRecovered) {
  const SkeletonDefinition& s = DefaultSkeleton();
  const Eigen::VectorXd bones = s.DefaultBoneLengths(1750.0);
  Eigen::VectorXd truth = RestDofs(s);
  truth.head<3>() = Eigen::Vector3d(100.0, -200.0, 950.0);
  auto set = [&](Eigen::VectorXd* d, const std::string& dof, double deg) {
    const int k = s.FindDof(dof);
    ASSERT_GE(k, 0) << dof;
    (*d)(k) = deg * kDeg;
  };
  set(&truth, "l_shoulder.flexion", 170.0);
  set(&truth, "l_shoulder.abduction", 20.0);
  set(&truth, "l_elbow.flexion", 60.0);
  set(&truth, "r_hip.flexion", 100.0);
  set(&truth, "r_knee.flexion", 90.0);
  const Pose pose = ComputePose(s, truth, bones);
  std::vector<JointObservation> centres;
  std::vector<int> joints;
  for (int j = 0; j < s.NumJoints(); ++j) {
    centres.push_back(JointObservation{j, pose.joint_in_world_mm[j], 1.0});
    joints.push_back(j);
  }
  Eigen::VectorXd start = truth;
  set(&start, "l_shoulder.flexion", -70.0);
  set(&start, "l_shoulder.abduction", -50.0);
  set(&start, "l_shoulder.internal_rotation", 100.0);
  set(&start, "l_elbow.flexion", 150.0);
  set(&start, "r_hip.flexion", -40.0);
  set(&start, "r_hip.internal_rotation", 80.0);
  set(&start, "r_knee.flexion", 5.0);

  FitterOptions options;
  const SkeletonFitter fitter(s, options);
  auto fit = [&](SkeletonState* state) { return fitter.FitJoints(centres, state); };
  SkeletonState plain{start, bones};
  const FitSummary plain_fit = fit(&plain);
  ASSERT_TRUE(plain_fit.usable);

  SkeletonState restarted{start, bones};
  const PostureRestartSummary summary =
      FitWithPostureRestarts(s, fit, joints, PostureRestartOptions(), &restarted);
  ASSERT_TRUE(summary.fit.usable);
  EXPECT_GT(plain_fit.rms_residual_mm, 20.0);
  EXPECT_GE(summary.restarted_limbs, 1);
  EXPECT_GE(summary.improved_limbs, 1);
  EXPECT_TRUE(summary.restarts_kept);
  EXPECT_LT(summary.fit.rms_residual_mm, 0.5);
  const Pose fitted = ComputePose(s, restarted.dofs, bones);
  for (int j = 0; j < s.NumJoints(); ++j) {
    EXPECT_LT((fitted.joint_in_world_mm[j] - pose.joint_in_world_mm[j]).norm(), 1.0)
        << s.joint(j).name;
  }

  // A frame the warm start fits is left as the plain fit leaves it.
  SkeletonState good{truth, bones};
  const PostureRestartSummary none =
      FitWithPostureRestarts(s, fit, joints, PostureRestartOptions(), &good);
  EXPECT_EQ(none.restarted_limbs, 0);
  EXPECT_FALSE(none.restarts_kept);
  EXPECT_LT(none.fit.rms_residual_mm, 1e-3);
}

// The root of a posture moved elsewhere comes back onto its markers.
TEST(PostureRestartsTest, AlignRootToMarkersMovesThePostureOntoTheMarkers) {
  const SkeletonDefinition& s = DefaultSkeleton();
  const Eigen::VectorXd bones = s.DefaultBoneLengths(1750.0);
  MarkerModel model;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-80.0, 80.0);
  for (int seg = 0; seg < s.NumSegments(); ++seg) {
    MarkerAttachment a;
    a.label = "M" + std::to_string(seg);
    a.segment = seg;
    a.joint = s.segments()[seg].joint;
    a.has_offset = true;
    a.offset_in_segment_mm = Eigen::Vector3d(u(rng), u(rng), u(rng));
    model.markers.push_back(a);
  }
  Eigen::VectorXd truth = RestDofs(s);
  truth.head<3>() = Eigen::Vector3d(-300.0, 400.0, 900.0);
  truth.segment<3>(3) = Eigen::Vector3d(0.1, -0.2, 2.5);
  truth(s.FindDof("l_knee.flexion")) = 0.7;
  const Pose pose = ComputePose(s, truth, bones);
  std::vector<MarkerObservation> observations;
  for (int m = 0; m < static_cast<int>(model.markers.size()); ++m) {
    observations.push_back(
        MarkerObservation{m, PredictMarker(s, pose, model.markers[m]), 1.0});
  }
  Eigen::VectorXd moved = truth;
  moved.head<3>() = Eigen::Vector3d(1500.0, -700.0, 800.0);
  moved.segment<3>(3) = Eigen::Vector3d(0.0, 0.0, -1.0);
  ASSERT_TRUE(AlignRootToMarkers(s, model, observations, bones, &moved));
  EXPECT_LT((moved.head<3>() - truth.head<3>()).norm(), 1e-6);
  EXPECT_LT((ComputePose(s, moved, bones).world_from_joint[0] - pose.world_from_joint[0])
                .norm(),
            1e-9);
  std::vector<int> joints = MarkerObservationJoints(s, model, observations);
  for (size_t i = 0; i < joints.size(); ++i) {
    EXPECT_EQ(joints[i], s.segments()[model.markers[i].segment].joint);
  }
  // Two markers are not enough.
  observations.resize(2);
  EXPECT_FALSE(AlignRootToMarkers(s, model, observations, bones, &moved));
}

}  // namespace
}  // namespace skeltrack
