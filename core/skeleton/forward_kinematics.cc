#include "core/skeleton/forward_kinematics.h"

#include <glog/logging.h>

#include <Eigen/Geometry>
#include <array>

namespace skeltrack {

Pose ComputePose(const SkeletonDefinition& skeleton, const Eigen::VectorXd& dofs,
                 const Eigen::VectorXd& bone_lengths_mm) {
  CHECK_EQ(dofs.size(), skeleton.NumDofs());
  CHECK_EQ(bone_lengths_mm.size(), skeleton.NumBones());
  const int n = skeleton.NumJoints();
  std::array<double, 3 * kMaxJoints> positions;
  std::array<double, 9 * kMaxJoints> rotations;
  ForwardKinematics<double>(skeleton, dofs.data(), bone_lengths_mm.data(),
                            positions.data(), rotations.data());
  Pose pose;
  pose.joint_in_world_mm.resize(n);
  pose.world_from_joint.resize(n);
  for (int j = 0; j < n; ++j) {
    pose.joint_in_world_mm[j] =
        Eigen::Map<const Eigen::Vector3d>(positions.data() + 3 * j);
    pose.world_from_joint[j] =
        Eigen::Map<const Eigen::Matrix3d>(rotations.data() + 9 * j);
  }
  pose.end_site_in_world_mm.resize(skeleton.NumEndSites());
  for (int e = 0; e < skeleton.NumEndSites(); ++e) {
    const EndSiteDefinition& end = skeleton.end_sites()[e];
    pose.end_site_in_world_mm[e] = pose.joint_in_world_mm[end.joint] +
                                   pose.world_from_joint[end.joint] *
                                       end.direction_in_joint * bone_lengths_mm[end.bone];
  }
  return pose;
}

Eigen::Vector3d RotationVectorFromRotation(const Eigen::Matrix3d& rotation) {
  const Eigen::AngleAxisd angle_axis(rotation);
  return angle_axis.axis() * angle_axis.angle();
}

}  // namespace skeltrack
