#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <vector>

#include "core/skeleton/skeleton.h"

namespace skeltrack {

// Forward kinematics of a SkeletonDefinition (Herda et al. 2.1): joint
// positions and frames in world from the DOF vector and the bone lengths.
// The templates take any scalar T (double or ceres::Jet) so Ceres autodiff can
// differentiate them; they use fixed-size Eigen types only (no allocation).
//
// Conventions: world_from_joint[j] = world_from_joint[parent] * R(dof_1) *
// R(dof_2) * ..., R(dof) = rotation by sign * value about the joint frame's
// principal axis; joint_in_world[j] = joint_in_world[parent] +
// world_from_joint[parent] * direction_in_parent * length. The root frame is
// world_from_root (from the rotation vector DOF 3..5) times the root joint's
// own DOF (none in the default skeleton).

// Rotation matrix of a rotation vector (axis * angle, rad), Rodrigues' formula
// with a first-order expansion near zero (as ceres::AngleAxisToRotationMatrix).
template <typename T>
Eigen::Matrix<T, 3, 3> RotationFromRotationVector(const T* rotation_vector_rad) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T& wx = rotation_vector_rad[0];
  const T& wy = rotation_vector_rad[1];
  const T& wz = rotation_vector_rad[2];
  const T theta2 = wx * wx + wy * wy + wz * wz;
  Eigen::Matrix<T, 3, 3> r;
  if (theta2 > T(std::numeric_limits<double>::epsilon())) {
    const T theta = sqrt(theta2);
    const T kx = wx / theta;
    const T ky = wy / theta;
    const T kz = wz / theta;
    const T c = cos(theta);
    const T s = sin(theta);
    const T v = T(1.0) - c;
    r(0, 0) = c + kx * kx * v;
    r(0, 1) = kx * ky * v - kz * s;
    r(0, 2) = kx * kz * v + ky * s;
    r(1, 0) = ky * kx * v + kz * s;
    r(1, 1) = c + ky * ky * v;
    r(1, 2) = ky * kz * v - kx * s;
    r(2, 0) = kz * kx * v - ky * s;
    r(2, 1) = kz * ky * v + kx * s;
    r(2, 2) = c + kz * kz * v;
  } else {
    r(0, 0) = T(1.0);
    r(0, 1) = -wz;
    r(0, 2) = wy;
    r(1, 0) = wz;
    r(1, 1) = T(1.0);
    r(1, 2) = -wx;
    r(2, 0) = -wy;
    r(2, 1) = wx;
    r(2, 2) = T(1.0);
  }
  return r;
}

// Rotation by angle_rad about principal axis 0 (x), 1 (y) or 2 (z).
template <typename T>
Eigen::Matrix<T, 3, 3> PrincipalAxisRotation(int axis, const T& angle_rad) {
  using std::cos;
  using std::sin;
  const T c = cos(angle_rad);
  const T s = sin(angle_rad);
  Eigen::Matrix<T, 3, 3> r = Eigen::Matrix<T, 3, 3>::Identity();
  const int a = (axis + 1) % 3;
  const int b = (axis + 2) % 3;
  r(a, a) = c;
  r(a, b) = -s;
  r(b, a) = s;
  r(b, b) = c;
  return r;
}

// parent_from_joint rotation of one joint from its own DOF values (rad),
// `joint_dofs_rad` pointing at this joint's first DOF.
template <typename T>
Eigen::Matrix<T, 3, 3> JointLocalRotation(const JointDefinition& joint,
                                          const T* joint_dofs_rad) {
  Eigen::Matrix<T, 3, 3> r = Eigen::Matrix<T, 3, 3>::Identity();
  for (size_t k = 0; k < joint.dofs.size(); ++k) {
    const DofDefinition& dof = joint.dofs[k];
    r = r * PrincipalAxisRotation<T>(dof.axis, T(dof.sign) * joint_dofs_rad[k]);
  }
  return r;
}

// Forward kinematics with the root frame given directly (used by fitters that
// parameterise the root rotation on a manifold).
//   world_from_root:  root rotation (before the root joint's own DOF)
//   root_in_world_mm: root joint position
//   joint_dofs_rad:   the NumJointDofs() joint DOF (DOF vector from index 6)
//   bone_lengths_mm:  NumBones() lengths
//   joint_in_world_mm (out): 3 * NumJoints()
//   world_from_joint (out):  9 * NumJoints(), column-major 3x3 per joint
template <typename T>
void ForwardKinematicsFromRoot(const SkeletonDefinition& skeleton,
                               const Eigen::Matrix<T, 3, 3>& world_from_root,
                               const Eigen::Matrix<T, 3, 1>& root_in_world_mm,
                               const T* joint_dofs_rad, const T* bone_lengths_mm,
                               T* joint_in_world_mm, T* world_from_joint) {
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  using Mat3 = Eigen::Matrix<T, 3, 3>;
  for (int j = 0; j < skeleton.NumJoints(); ++j) {
    const JointDefinition& joint = skeleton.joint(j);
    const T* dofs = joint_dofs_rad + (joint.first_dof - kNumRootDofs);
    Eigen::Map<Vec3> position(joint_in_world_mm + 3 * j);
    Eigen::Map<Mat3> rotation(world_from_joint + 9 * j);
    if (joint.parent < 0) {
      position = root_in_world_mm;
      rotation = world_from_root * JointLocalRotation<T>(joint, dofs);
    } else {
      const Eigen::Map<const Vec3> parent_position(joint_in_world_mm + 3 * joint.parent);
      const Eigen::Map<const Mat3> parent_rotation(world_from_joint + 9 * joint.parent);
      position = parent_position +
                 parent_rotation *
                     (joint.direction_in_parent.cast<T>() * bone_lengths_mm[joint.bone]);
      rotation = parent_rotation * JointLocalRotation<T>(joint, dofs);
    }
  }
}

// Forward kinematics from the full DOF vector (NumDofs(): root translation mm,
// root rotation vector rad, joint DOF rad). Outputs as ForwardKinematicsFromRoot.
template <typename T>
void ForwardKinematics(const SkeletonDefinition& skeleton, const T* dofs,
                       const T* bone_lengths_mm, T* joint_in_world_mm,
                       T* world_from_joint) {
  const Eigen::Matrix<T, 3, 3> world_from_root = RotationFromRotationVector<T>(dofs + 3);
  const Eigen::Matrix<T, 3, 1> root_in_world_mm(dofs[0], dofs[1], dofs[2]);
  ForwardKinematicsFromRoot<T>(skeleton, world_from_root, root_in_world_mm,
                               dofs + kNumRootDofs, bone_lengths_mm, joint_in_world_mm,
                               world_from_joint);
}

// A posture evaluated in world coordinates (mm).
struct Pose {
  std::vector<Eigen::Vector3d> joint_in_world_mm;     // per joint
  std::vector<Eigen::Matrix3d> world_from_joint;      // per joint frame rotation
  std::vector<Eigen::Vector3d> end_site_in_world_mm;  // per end site

  // A joint (point >= 0) or end site (point = -1 - index) position, as
  // SegmentDefinition::from_point encodes it.
  const Eigen::Vector3d& Point(int point) const {
    return point >= 0 ? joint_in_world_mm[point] : end_site_in_world_mm[-1 - point];
  }
};

// Double-precision forward kinematics returning a Pose. dofs: NumDofs(),
// bone_lengths_mm: NumBones() (CHECKed).
Pose ComputePose(const SkeletonDefinition& skeleton, const Eigen::VectorXd& dofs,
                 const Eigen::VectorXd& bone_lengths_mm);

// Rotation vector (axis * angle, rad, angle in [0, pi]) of a rotation matrix.
Eigen::Vector3d RotationVectorFromRotation(const Eigen::Matrix3d& rotation);

}  // namespace skeltrack
