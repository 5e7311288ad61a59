#include "core/calibration/missing_joint_bones.h"

#include <gtest/gtest.h>

#include <random>

#include "core/skeleton/forward_kinematics.h"

namespace skeltrack {
namespace {

// Centres of pelvis and shoulders from a straight torso (lumbar DOF zero)
// in random root postures: the lumbar and shoulder bones come back from them.
TEST(MissingJointBonesTest, TorsoBonesFromPelvisAndShoulderCentres) {
  const SkeletonDefinition& s = DefaultSkeleton();
  const int lumbar = s.FindJoint("lumbar");
  const int l_shoulder = s.FindJoint("l_shoulder");
  const int r_shoulder = s.FindJoint("r_shoulder");
  const int pelvis = s.FindJoint("pelvis");
  ASSERT_GE(lumbar, 0);
  const Eigen::VectorXd prior = s.DefaultBoneLengths(1750.0);
  Eigen::VectorXd truth = prior;
  truth(s.joint(lumbar).bone) = 320.0;  // a lumbar joint at chest height
  truth(s.joint(l_shoulder).bone) = 240.0;
  truth(s.joint(r_shoulder).bone) = 240.0;

  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int num_frames = 40;
  std::vector<JointCentreEstimate> estimates(3);
  for (JointCentreEstimate& e : estimates) e.position_in_world.resize(num_frames);
  for (int f = 0; f < num_frames; ++f) {
    Eigen::VectorXd dofs = RestDofs(s);
    dofs.head<3>() = Eigen::Vector3d(500 * u(rng), 500 * u(rng), 900 + 50 * u(rng));
    dofs.segment<3>(3) = Eigen::Vector3d(0.3 * u(rng), 0.3 * u(rng), 3.0 * u(rng));
    const Pose pose = ComputePose(s, dofs, truth);
    estimates[0].position_in_world[f] = pose.joint_in_world_mm[pelvis];
    estimates[1].position_in_world[f] = pose.joint_in_world_mm[l_shoulder];
    estimates[2].position_in_world[f] = pose.joint_in_world_mm[r_shoulder];
  }
  std::vector<const JointCentreEstimate*> centre_of(s.NumJoints(), nullptr);
  centre_of[pelvis] = &estimates[0];
  centre_of[l_shoulder] = &estimates[1];
  centre_of[r_shoulder] = &estimates[2];
  const Eigen::VectorXd measured = Eigen::VectorXd::Constant(s.NumBones(), -1.0);

  const Eigen::VectorXd found =
      BonesThroughMissingJoints(s, centre_of, num_frames, measured, prior);
  EXPECT_NEAR(found(s.joint(lumbar).bone), 320.0, 1e-6);
  EXPECT_NEAR(found(s.joint(l_shoulder).bone), 240.0, 1e-6);
  EXPECT_NEAR(found(s.joint(r_shoulder).bone), 240.0, 1e-6);
  // Every other bone is left alone.
  for (int b = 0; b < s.NumBones(); ++b) {
    if (b == s.joint(lumbar).bone || b == s.joint(l_shoulder).bone ||
        b == s.joint(r_shoulder).bone)
      continue;
    EXPECT_EQ(found(b), -1.0) << s.bones()[b].name;
  }

  // A skipped joint, a measured lumbar or too few frames give nothing.
  std::vector<bool> skip(s.NumJoints(), false);
  skip[lumbar] = true;
  EXPECT_EQ(BonesThroughMissingJoints(s, centre_of, num_frames, measured, prior, skip)
                .maxCoeff(),
            -1.0);
  EXPECT_EQ(BonesThroughMissingJoints(s, centre_of, 5, measured, prior).maxCoeff(), -1.0);
  centre_of[lumbar] = &estimates[0];
  EXPECT_EQ(
      BonesThroughMissingJoints(s, centre_of, num_frames, measured, prior).maxCoeff(),
      -1.0);
}

}  // namespace
}  // namespace skeltrack
