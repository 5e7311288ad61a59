#include "core/fitting/cost_functions.h"

#include <ceres/dynamic_autodiff_cost_function.h>
#include <ceres/rotation.h>
#include <glog/logging.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

#include "core/skeleton/forward_kinematics.h"

namespace skeltrack {
namespace {

// Derivative passes of DynamicAutoDiffCostFunction: a wrist chain has ~17
// parameters, so 8 keeps it to three passes.
constexpr int kStride = 8;

// Position and frame of the chain's last joint (Herda et al. 2.1 forward
// kinematics, restricted to one chain).
template <typename T>
void EvaluateChain(const SkeletonDefinition& skeleton, const ChainLayout& layout,
                   T const* const* parameters, bool with_last_rotation,
                   Eigen::Matrix<T, 3, 1>* joint_in_world_mm,
                   Eigen::Matrix<T, 3, 3>* world_from_joint) {
  Eigen::Matrix<T, 3, 3> rotation;
  ceres::QuaternionToRotation(parameters[1],
                              ceres::ColumnMajorAdapter3x3(rotation.data()));
  Eigen::Matrix<T, 3, 1> position(parameters[0][0], parameters[0][1], parameters[0][2]);
  const size_t n = layout.joints.size();
  for (size_t i = 0; i < n; ++i) {
    const JointDefinition& joint = skeleton.joint(layout.joints[i]);
    if (i > 0) {
      const T length = layout.bone_block[i] >= 0 ? parameters[layout.bone_block[i]][0]
                                                 : T(layout.bone_length_mm[i]);
      position += rotation * (joint.direction_in_parent.cast<T>() * length);
    }
    if ((i + 1 < n || with_last_rotation) && layout.dof_block[i] >= 0) {
      rotation = rotation * JointLocalRotation<T>(joint, parameters[layout.dof_block[i]]);
    }
  }
  *joint_in_world_mm = position;
  *world_from_joint = rotation;
}

template <typename Functor>
ceres::CostFunction* MakeDynamic(Functor* functor, int num_residuals) {
  auto* cost = new ceres::DynamicAutoDiffCostFunction<Functor, kStride>(functor);
  for (const int size : functor->layout.block_sizes) cost->AddParameterBlock(size);
  cost->SetNumResiduals(num_residuals);
  return cost;
}

}  // namespace

ChainLayout MakeChainLayout(const SkeletonDefinition& skeleton, int last_joint,
                            bool last_joint_rotates, bool fit_bone_lengths,
                            const Eigen::VectorXd& bone_lengths_mm) {
  CHECK_GE(last_joint, 0);
  CHECK_LT(last_joint, skeleton.NumJoints());
  CHECK_EQ(bone_lengths_mm.size(), skeleton.NumBones());
  ChainLayout layout;
  for (int j = last_joint; j >= 0; j = skeleton.joint(j).parent)
    layout.joints.push_back(j);
  std::reverse(layout.joints.begin(), layout.joints.end());
  const size_t n = layout.joints.size();
  layout.block_sizes = {3, 4};
  layout.dof_block.assign(n, -1);
  layout.bone_block.assign(n, -1);
  layout.bone_length_mm.assign(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const JointDefinition& joint = skeleton.joint(layout.joints[i]);
    const bool matters = i + 1 < n || last_joint_rotates;
    if (!joint.dofs.empty() && matters) {
      layout.dof_block[i] = static_cast<int>(layout.block_sizes.size());
      layout.block_sizes.push_back(static_cast<int>(joint.dofs.size()));
    }
    if (joint.bone >= 0) layout.bone_length_mm[i] = bone_lengths_mm[joint.bone];
  }
  if (fit_bone_lengths) {
    for (size_t i = 1; i < n; ++i) {
      layout.bone_block[i] = static_cast<int>(layout.block_sizes.size());
      layout.block_sizes.push_back(1);
    }
  }
  return layout;
}

std::vector<double*> ChainBlocks(const SkeletonDefinition& skeleton,
                                 const ChainLayout& layout, double* root_translation,
                                 double* root_quaternion, double* joint_dofs,
                                 double* bone_lengths) {
  std::vector<double*> blocks(layout.block_sizes.size(), nullptr);
  blocks[0] = root_translation;
  blocks[1] = root_quaternion;
  for (size_t i = 0; i < layout.joints.size(); ++i) {
    const JointDefinition& joint = skeleton.joint(layout.joints[i]);
    if (layout.dof_block[i] >= 0) {
      blocks[layout.dof_block[i]] = joint_dofs + (joint.first_dof - kNumRootDofs);
    }
    if (layout.bone_block[i] >= 0)
      blocks[layout.bone_block[i]] = bone_lengths + joint.bone;
  }
  return blocks;
}

template <typename T>
bool JointCentreCost::operator()(T const* const* parameters, T* residuals) const {
  Eigen::Matrix<T, 3, 1> position;
  Eigen::Matrix<T, 3, 3> rotation;
  EvaluateChain<T>(*skeleton, layout, parameters, false, &position, &rotation);
  for (int c = 0; c < 3; ++c) {
    residuals[c] = T(scale) * (position[c] - T(observed_in_world_mm[c]));
  }
  return true;
}

ceres::CostFunction* JointCentreCost::Create(const SkeletonDefinition& skeleton,
                                             const ChainLayout& layout,
                                             const Eigen::Vector3d& observed_in_world_mm,
                                             double scale) {
  auto* functor = new JointCentreCost;
  functor->skeleton = &skeleton;
  functor->layout = layout;
  functor->observed_in_world_mm = observed_in_world_mm;
  functor->scale = scale;
  return MakeDynamic(functor, 3);
}

template <typename T>
bool MarkerOffsetCost::operator()(T const* const* parameters, T* residuals) const {
  Eigen::Matrix<T, 3, 1> position;
  Eigen::Matrix<T, 3, 3> rotation;
  EvaluateChain<T>(*skeleton, layout, parameters, true, &position, &rotation);
  const Eigen::Matrix<T, 3, 1> marker =
      position + rotation * offset_in_segment_mm.cast<T>();
  for (int c = 0; c < 3; ++c) {
    residuals[c] = T(scale) * (marker[c] - T(observed_in_world_mm[c]));
  }
  return true;
}

ceres::CostFunction* MarkerOffsetCost::Create(const SkeletonDefinition& skeleton,
                                              const ChainLayout& layout,
                                              const Eigen::Vector3d& offset_in_segment_mm,
                                              const Eigen::Vector3d& observed_in_world_mm,
                                              double scale) {
  auto* functor = new MarkerOffsetCost;
  functor->skeleton = &skeleton;
  functor->layout = layout;
  functor->offset_in_segment_mm = offset_in_segment_mm;
  functor->observed_in_world_mm = observed_in_world_mm;
  functor->scale = scale;
  return MakeDynamic(functor, 3);
}

template <typename T>
bool MarkerSphereCost::operator()(T const* const* parameters, T* residuals) const {
  using std::sqrt;
  Eigen::Matrix<T, 3, 1> position;
  Eigen::Matrix<T, 3, 3> rotation;
  EvaluateChain<T>(*skeleton, layout, parameters, false, &position, &rotation);
  const Eigen::Matrix<T, 3, 1> d = observed_in_world_mm.cast<T>() - position;
  // The small constant keeps the derivative finite when a marker sits on its
  // joint (1e-6 mm^2 changes the distance by < 1e-6 mm at 1 mm).
  const T distance = sqrt(d.squaredNorm() + T(1e-6));
  residuals[0] = T(scale) * (distance - T(distance_to_joint_mm));
  return true;
}

ceres::CostFunction* MarkerSphereCost::Create(const SkeletonDefinition& skeleton,
                                              const ChainLayout& layout,
                                              double distance_to_joint_mm,
                                              const Eigen::Vector3d& observed_in_world_mm,
                                              double scale) {
  auto* functor = new MarkerSphereCost;
  functor->skeleton = &skeleton;
  functor->layout = layout;
  functor->distance_to_joint_mm = distance_to_joint_mm;
  functor->observed_in_world_mm = observed_in_world_mm;
  functor->scale = scale;
  return MakeDynamic(functor, 1);
}

template <typename T>
bool MarkerRayCost::operator()(T const* const* parameters, T* residuals) const {
  Eigen::Matrix<T, 3, 1> position;
  Eigen::Matrix<T, 3, 3> rotation;
  EvaluateChain<T>(*skeleton, layout, parameters, true, &position, &rotation);
  const Eigen::Matrix<T, 3, 1> d = position + rotation * offset_in_segment_mm.cast<T>() -
                                   ray_origin_in_world_mm.cast<T>();
  const Eigen::Matrix<T, 3, 1> direction = ray_direction_in_world.cast<T>();
  const Eigen::Matrix<T, 3, 1> across = d - direction * direction.dot(d);
  for (int c = 0; c < 3; ++c) residuals[c] = T(scale) * across[c];
  return true;
}

ceres::CostFunction* MarkerRayCost::Create(const SkeletonDefinition& skeleton,
                                           const ChainLayout& layout,
                                           const Eigen::Vector3d& offset_in_segment_mm,
                                           const Eigen::Vector3d& ray_origin_in_world_mm,
                                           const Eigen::Vector3d& ray_direction_in_world,
                                           double scale) {
  auto* functor = new MarkerRayCost;
  functor->skeleton = &skeleton;
  functor->layout = layout;
  functor->offset_in_segment_mm = offset_in_segment_mm;
  functor->ray_origin_in_world_mm = ray_origin_in_world_mm;
  functor->ray_direction_in_world = ray_direction_in_world.normalized();
  functor->scale = scale;
  return MakeDynamic(functor, 3);
}

}  // namespace skeltrack

namespace skeltrack {

AnalyticChainCost::AnalyticChainCost(const SkeletonDefinition& skeleton,
                                     const ChainLayout& layout, Kind kind)
    : skeleton_(&skeleton), layout_(layout), kind_(kind) {
  for (const int size : layout_.block_sizes)
    mutable_parameter_block_sizes()->push_back(size);
  set_num_residuals(kind == Kind::kMarkerSphere ? 1 : 3);
}

AnalyticChainCost* AnalyticChainCost::CreateJointCentre(
    const SkeletonDefinition& skeleton, const ChainLayout& layout,
    const Eigen::Vector3d& observed_in_world_mm, double scale) {
  auto* cost = new AnalyticChainCost(skeleton, layout, Kind::kJointCentre);
  cost->observed_in_world_mm_ = observed_in_world_mm;
  cost->scale_ = scale;
  return cost;
}

AnalyticChainCost* AnalyticChainCost::CreateMarkerOffset(
    const SkeletonDefinition& skeleton, const ChainLayout& layout,
    const Eigen::Vector3d& offset_in_segment_mm,
    const Eigen::Vector3d& observed_in_world_mm, double scale) {
  auto* cost = new AnalyticChainCost(skeleton, layout, Kind::kMarkerOffset);
  cost->offset_in_segment_mm_ = offset_in_segment_mm;
  cost->observed_in_world_mm_ = observed_in_world_mm;
  cost->scale_ = scale;
  return cost;
}

AnalyticChainCost* AnalyticChainCost::CreateMarkerSphere(
    const SkeletonDefinition& skeleton, const ChainLayout& layout,
    double distance_to_joint_mm, const Eigen::Vector3d& observed_in_world_mm,
    double scale) {
  auto* cost = new AnalyticChainCost(skeleton, layout, Kind::kMarkerSphere);
  cost->distance_to_joint_mm_ = distance_to_joint_mm;
  cost->observed_in_world_mm_ = observed_in_world_mm;
  cost->scale_ = scale;
  return cost;
}

AnalyticChainCost* AnalyticChainCost::CreateMarkerRay(
    const SkeletonDefinition& skeleton, const ChainLayout& layout,
    const Eigen::Vector3d& offset_in_segment_mm,
    const Eigen::Vector3d& ray_origin_in_world_mm,
    const Eigen::Vector3d& ray_direction_in_world, double scale) {
  auto* cost = new AnalyticChainCost(skeleton, layout, Kind::kMarkerRay);
  const Eigen::Vector3d d = ray_direction_in_world.normalized();
  cost->offset_in_segment_mm_ = offset_in_segment_mm;
  cost->observed_in_world_mm_ = ray_origin_in_world_mm;
  cost->across_ray_ = Eigen::Matrix3d::Identity() - d * d.transpose();
  cost->scale_ = scale;
  return cost;
}

bool AnalyticChainCost::Evaluate(double const* const* parameters, double* residuals,
                                 double** jacobians) const {
  const size_t n = layout_.joints.size();
  const bool rotates_last = kind_ == Kind::kMarkerOffset || kind_ == Kind::kMarkerRay;
  // Forward pass: joint positions, and for each DOF its world axis.
  constexpr int kMaxChainDofs = 3 * kMaxJoints;
  std::array<Eigen::Vector3d, kMaxJoints> joint_in_world;
  std::array<Eigen::Vector3d, kMaxJoints> bone_direction_in_world;
  std::array<Eigen::Vector3d, kMaxChainDofs> axis_in_world;
  Eigen::Matrix3d rotation;
  ceres::QuaternionToRotation(parameters[1],
                              ceres::ColumnMajorAdapter3x3(rotation.data()));
  const Eigen::Vector3d root(parameters[0][0], parameters[0][1], parameters[0][2]);
  Eigen::Vector3d position = root;
  int dof_count = 0;
  for (size_t i = 0; i < n; ++i) {
    const JointDefinition& joint = skeleton_->joint(layout_.joints[i]);
    if (i > 0) {
      const double length = layout_.bone_block[i] >= 0
                                ? parameters[layout_.bone_block[i]][0]
                                : layout_.bone_length_mm[i];
      bone_direction_in_world[i] = rotation * joint.direction_in_parent;
      position += bone_direction_in_world[i] * length;
    }
    joint_in_world[i] = position;
    if ((i + 1 < n || rotates_last) && layout_.dof_block[i] >= 0) {
      const double* dofs = parameters[layout_.dof_block[i]];
      for (size_t k = 0; k < joint.dofs.size(); ++k) {
        const DofDefinition& dof = joint.dofs[k];
        axis_in_world[dof_count++] = dof.sign * rotation.col(dof.axis);
        rotation = rotation * PrincipalAxisRotation<double>(dof.axis, dof.sign * dofs[k]);
      }
    }
  }
  Eigen::Vector3d point = position;
  if (rotates_last) point += rotation * offset_in_segment_mm_;

  // Residual and d residual / d point (1x3 or 3x3, times scale).
  Eigen::Matrix3d d_residual = scale_ * Eigen::Matrix3d::Identity();
  if (kind_ == Kind::kMarkerSphere) {
    const Eigen::Vector3d d = observed_in_world_mm_ - point;
    const double distance = std::sqrt(d.squaredNorm() + 1e-6);
    residuals[0] = scale_ * (distance - distance_to_joint_mm_);
    d_residual.setZero();
    d_residual.row(0) = -scale_ * d.transpose() / distance;
  } else if (kind_ == Kind::kMarkerRay) {
    d_residual = scale_ * across_ray_;
    const Eigen::Vector3d r = d_residual * (point - observed_in_world_mm_);
    for (int c = 0; c < 3; ++c) residuals[c] = r[c];
  } else {
    for (int c = 0; c < 3; ++c)
      residuals[c] = scale_ * (point[c] - observed_in_world_mm_[c]);
  }
  if (jacobians == nullptr) return true;
  const int rows = num_residuals();
  auto block = [&](int b) {
    return Eigen::Map<
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        jacobians[b], rows, layout_.block_sizes[b]);
  };
  const auto dr = d_residual.topRows(rows);
  if (jacobians[0] != nullptr) block(0) = dr;
  if (jacobians[1] != nullptr) {
    // Tangent Jacobian of a left update Exp(delta) * q (rotation by 2 delta).
    const Eigen::Vector3d arm = point - root;
    Eigen::Matrix3d tangent;
    tangent << 0.0, 2.0 * arm.z(), -2.0 * arm.y(), -2.0 * arm.z(), 0.0, 2.0 * arm.x(),
        2.0 * arm.y(), -2.0 * arm.x(), 0.0;
    const double* q = parameters[1];
    Eigen::Matrix<double, 4, 3, Eigen::RowMajor> plus;
    plus << -q[1], -q[2], -q[3], q[0], q[3], -q[2], -q[3], q[0], q[1], q[2], -q[1], q[0];
    const double norm2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
    block(1) = dr * tangent * plus.transpose() / norm2;
  }
  dof_count = 0;
  for (size_t i = 0; i < n; ++i) {
    const JointDefinition& joint = skeleton_->joint(layout_.joints[i]);
    if (layout_.dof_block[i] >= 0) {
      const int b = layout_.dof_block[i];
      for (size_t k = 0; k < joint.dofs.size(); ++k) {
        const Eigen::Vector3d d_point =
            axis_in_world[dof_count++].cross(point - joint_in_world[i]);
        if (jacobians[b] != nullptr) block(b).col(static_cast<int>(k)) = dr * d_point;
      }
    }
    if (layout_.bone_block[i] >= 0 && jacobians[layout_.bone_block[i]] != nullptr) {
      block(layout_.bone_block[i]).col(0) = dr * bone_direction_in_world[i];
    }
  }
  return true;
}

}  // namespace skeltrack
