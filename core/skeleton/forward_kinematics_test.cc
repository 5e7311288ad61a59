#include "core/skeleton/forward_kinematics.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <numbers>
#include <random>

namespace skeltrack {
namespace {

constexpr double kPi = std::numbers::pi;

Eigen::VectorXd RandomDofs(const SkeletonDefinition& s, std::mt19937* rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::VectorXd dofs(s.NumDofs());
  for (int d = 0; d < s.NumDofs(); ++d) {
    if (d < 3) {
      dofs[d] = 1000.0 * (unit(*rng) - 0.5);
    } else if (d < kNumRootDofs) {
      dofs[d] = 2.0 * (unit(*rng) - 0.5);
    } else {
      const double lo = s.DofLowerBounds()[d];
      const double hi = s.DofUpperBounds()[d];
      dofs[d] = lo + (hi - lo) * unit(*rng);
    }
  }
  return dofs;
}

TEST(ForwardKinematicsTest, RestPoseIsAnatomicalPosition) {
  const SkeletonDefinition& s = DefaultSkeleton();
  const Eigen::VectorXd lengths = s.DefaultBoneLengths(1750.0);
  Eigen::VectorXd dofs = RestDofs(s);
  dofs.head<3>() = Eigen::Vector3d(100.0, 200.0, 930.0);
  const Pose pose = ComputePose(s, dofs, lengths);
  const Eigen::Vector3d pelvis = pose.joint_in_world_mm[s.FindJoint("pelvis")];
  EXPECT_TRUE(pelvis.isApprox(Eigen::Vector3d(100.0, 200.0, 930.0)));
  const Eigen::Vector3d l_hip = pose.joint_in_world_mm[s.FindJoint("l_hip")];
  EXPECT_NEAR(l_hip.y() - pelvis.y(), 0.05 * 1750.0, 1e-9);  // left is +y
  const Eigen::Vector3d l_ankle = pose.joint_in_world_mm[s.FindJoint("l_ankle")];
  EXPECT_NEAR(l_hip.z() - l_ankle.z(), (0.245 + 0.246) * 1750.0, 1e-9);
  const Eigen::Vector3d l_shoulder = pose.joint_in_world_mm[s.FindJoint("l_shoulder")];
  const Eigen::Vector3d l_wrist = pose.joint_in_world_mm[s.FindJoint("l_wrist")];
  EXPECT_NEAR((l_shoulder - l_wrist).norm(), (0.186 + 0.146) * 1750.0, 1e-9);
  EXPECT_NEAR(l_shoulder.x(), l_wrist.x(), 1e-9);  // arms hang straight down
  const Eigen::Vector3d head_top = pose.end_site_in_world_mm[s.FindEndSite("head_top")];
  // Head top at about standing height above the ankles' level minus ankle height.
  EXPECT_NEAR(head_top.z() - l_ankle.z(), (1.0 - 0.039) * 1750.0, 0.02 * 1750.0);
  for (const Eigen::Matrix3d& r : pose.world_from_joint) {
    EXPECT_TRUE(r.isApprox(Eigen::Matrix3d::Identity()));
  }
}

TEST(ForwardKinematicsTest, AnatomicalSignConventions) {
  const SkeletonDefinition& s = DefaultSkeleton();
  const Eigen::VectorXd lengths = s.DefaultBoneLengths(1750.0);
  Eigen::VectorXd dofs = RestDofs(s);
  dofs[s.FindDof("l_knee.flexion")] = kPi / 2.0;
  dofs[s.FindDof("r_hip.flexion")] = kPi / 2.0;
  dofs[s.FindDof("l_shoulder.abduction")] = kPi / 2.0;
  dofs[s.FindDof("r_elbow.flexion")] = kPi / 2.0;
  const Pose pose = ComputePose(s, dofs, lengths);
  auto joint = [&](const char* name) {
    return pose.joint_in_world_mm[s.FindJoint(name)];
  };
  const double shank = lengths[s.FindBone("l_knee->l_ankle")];
  // Knee flexion moves the ankle behind the knee (-x).
  EXPECT_TRUE(
      (joint("l_ankle") - joint("l_knee")).isApprox(Eigen::Vector3d(-shank, 0, 0)));
  // Hip flexion moves the knee forward (+x).
  const double thigh = lengths[s.FindBone("r_hip->r_knee")];
  EXPECT_TRUE((joint("r_knee") - joint("r_hip")).isApprox(Eigen::Vector3d(thigh, 0, 0)));
  // Left shoulder abduction lifts the arm sideways to the left (+y).
  const double upper = lengths[s.FindBone("l_shoulder->l_elbow")];
  EXPECT_TRUE(
      (joint("l_elbow") - joint("l_shoulder")).isApprox(Eigen::Vector3d(0, upper, 0)));
  // Right elbow flexion brings the wrist forward.
  const double forearm = lengths[s.FindBone("r_elbow->r_wrist")];
  EXPECT_TRUE(
      (joint("r_wrist") - joint("r_elbow")).isApprox(Eigen::Vector3d(forearm, 0, 0)));
}

TEST(ForwardKinematicsTest, RootRotationAndBoneLengthsAreRigid) {
  const SkeletonDefinition& s = DefaultSkeleton();
  const Eigen::VectorXd lengths = s.DefaultBoneLengths(1650.0);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd dofs = RandomDofs(s, &rng);
    const Pose pose = ComputePose(s, dofs, lengths);
    for (int j = 1; j < s.NumJoints(); ++j) {
      const int parent = s.joint(j).parent;
      EXPECT_NEAR((pose.joint_in_world_mm[j] - pose.joint_in_world_mm[parent]).norm(),
                  lengths[s.joint(j).bone], 1e-9);
      EXPECT_NEAR((pose.world_from_joint[j].transpose() * pose.world_from_joint[j] -
                   Eigen::Matrix3d::Identity())
                      .norm(),
                  0.0, 1e-12);
    }
    // The root frame is the rotation vector's rotation.
    const Eigen::Vector3d w = dofs.segment<3>(3);
    const Eigen::Matrix3d expected = Eigen::AngleAxisd(w.norm(), w.normalized()).matrix();
    EXPECT_TRUE(pose.world_from_joint[0].isApprox(expected, 1e-12));
    EXPECT_TRUE(RotationVectorFromRotation(expected).isApprox(w, 1e-9));
  }
}

TEST(ForwardKinematicsTest, RotationVectorNearZeroIsFirstOrder) {
  const double w[3] = {1e-10, -2e-10, 3e-10};
  const Eigen::Matrix3d r = RotationFromRotationVector<double>(w);
  EXPECT_NEAR(r(1, 0), 3e-10, 1e-20);
  EXPECT_NEAR(r(0, 2), -2e-10, 1e-20);
  EXPECT_NEAR(r(0, 0), 1.0, 1e-15);
}

// Derivatives through ceres::Jet agree with central finite differences.
TEST(ForwardKinematicsTest, JetDerivativesMatchFiniteDifferences) {
  const SkeletonDefinition& s = DefaultSkeleton();
  const Eigen::VectorXd lengths = s.DefaultBoneLengths(1750.0);
  std::mt19937 rng(11);
  const Eigen::VectorXd dofs = RandomDofs(s, &rng);
  const int n = s.NumDofs();
  using Jet = ceres::Jet<double, 1>;
  std::vector<Jet> length_jets(lengths.size());
  for (int b = 0; b < lengths.size(); ++b) length_jets[b] = Jet(lengths[b]);
  const int wrist = s.FindJoint("r_wrist");
  std::vector<Jet> positions(3 * s.NumJoints());
  std::vector<Jet> rotations(9 * s.NumJoints());
  for (int d = 0; d < n; ++d) {
    std::vector<Jet> dof_jets(n);
    for (int k = 0; k < n; ++k) dof_jets[k] = Jet(dofs[k]);
    dof_jets[d].v[0] = 1.0;
    ForwardKinematics<Jet>(s, dof_jets.data(), length_jets.data(), positions.data(),
                           rotations.data());
    const double h = d < 3 ? 1e-3 : 1e-6;
    Eigen::VectorXd plus = dofs;
    Eigen::VectorXd minus = dofs;
    plus[d] += h;
    minus[d] -= h;
    const Eigen::Vector3d numeric =
        (ComputePose(s, plus, lengths).joint_in_world_mm[wrist] -
         ComputePose(s, minus, lengths).joint_in_world_mm[wrist]) /
        (2.0 * h);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(positions[3 * wrist + c].v[0], numeric[c], 1e-4) << s.DofName(d);
    }
  }
}

}  // namespace
}  // namespace skeltrack
