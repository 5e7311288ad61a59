#pragma once

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <vector>

#include "core/skeleton/skeleton.h"

namespace skeltrack {

// The parameter blocks a chain cost reads, in this order:
//   0: root translation in world (3, mm)
//   1: world_from_root rotation as a unit quaternion (4, w x y z, on
//      ceres::QuaternionManifold)
//   then the DOF block (rad) of every chain joint that has DOF, root first,
//   then, when bone lengths are fitted, one block (1, mm) per chain bone.
// A chain runs from the root to `joints.back()`; an observation depends only
// on the DOF and bones along it, which keeps Jacobians sparse and autodiff cheap.
struct ChainLayout {
  std::vector<int> joints;             // root .. last joint
  std::vector<int> dof_block;          // per chain joint: block index, -1 without DOF
  std::vector<int> bone_block;         // per chain joint: block of the bone ending
                                       // there, -1 when constant (and for the root)
  std::vector<double> bone_length_mm;  // per chain joint: the constant length
  std::vector<int> block_sizes;
};

// Layout of the chain root .. last_joint. `last_joint_rotates`: whether the
// last joint's own DOF matter (a marker offset in its frame) or not (its
// position only).
ChainLayout MakeChainLayout(const SkeletonDefinition& skeleton, int last_joint,
                            bool last_joint_rotates, bool fit_bone_lengths,
                            const Eigen::VectorXd& bone_lengths_mm);

// The parameter block pointers of a layout, into the fitter's storage:
// root_translation (3), root_quaternion (4), joint_dofs (NumJointDofs(), the
// DOF vector from index kNumRootDofs), bone_lengths (NumBones()).
std::vector<double*> ChainBlocks(const SkeletonDefinition& skeleton,
                                 const ChainLayout& layout, double* root_translation,
                                 double* root_quaternion, double* joint_dofs,
                                 double* bone_lengths);

// Residual scale * (joint_in_world - observed), 3-D, mm (Herda et al. 3.3
// step 3: the skeleton fitted to the estimated joint centres).
struct JointCentreCost {
  static ceres::CostFunction* Create(const SkeletonDefinition& skeleton,
                                     const ChainLayout& layout,
                                     const Eigen::Vector3d& observed_in_world_mm,
                                     double scale);
  template <typename T>
  bool operator()(T const* const* parameters, T* residuals) const;

  const SkeletonDefinition* skeleton = nullptr;
  ChainLayout layout;
  Eigen::Vector3d observed_in_world_mm;
  double scale = 1.0;
};

// Residual scale * (segment origin + world_from_segment * offset - observed),
// 3-D, mm: a marker placed by its local offset (VSK-style). The layout's last
// joint is the joint the marker's segment moves with.
struct MarkerOffsetCost {
  static ceres::CostFunction* Create(const SkeletonDefinition& skeleton,
                                     const ChainLayout& layout,
                                     const Eigen::Vector3d& offset_in_segment_mm,
                                     const Eigen::Vector3d& observed_in_world_mm,
                                     double scale);
  template <typename T>
  bool operator()(T const* const* parameters, T* residuals) const;

  const SkeletonDefinition* skeleton = nullptr;
  ChainLayout layout;
  Eigen::Vector3d offset_in_segment_mm;
  Eigen::Vector3d observed_in_world_mm;
  double scale = 1.0;
};

// Residual scale * (|observed - joint| - distance), 1-D, mm: the paper's
// sphere of marker-to-joint distance (Herda et al. 2.1, 3.3 step 4). The
// layout's last joint is the marker's joint.
struct MarkerSphereCost {
  static ceres::CostFunction* Create(const SkeletonDefinition& skeleton,
                                     const ChainLayout& layout,
                                     double distance_to_joint_mm,
                                     const Eigen::Vector3d& observed_in_world_mm,
                                     double scale);
  template <typename T>
  bool operator()(T const* const* parameters, T* residuals) const;

  const SkeletonDefinition* skeleton = nullptr;
  ChainLayout layout;
  double distance_to_joint_mm = 0.0;
  Eigen::Vector3d observed_in_world_mm;
  double scale = 1.0;
};

// Residual scale * (I - d d^T) (marker - origin), 3-D (rank 2), mm: a marker
// one camera sees, whose depth along the ray (origin, unit direction d) the
// camera does not measure; the marker placed by its local offset, as in
// MarkerOffsetCost, is pulled onto the ray only across it.
struct MarkerRayCost {
  static ceres::CostFunction* Create(const SkeletonDefinition& skeleton,
                                     const ChainLayout& layout,
                                     const Eigen::Vector3d& offset_in_segment_mm,
                                     const Eigen::Vector3d& ray_origin_in_world_mm,
                                     const Eigen::Vector3d& ray_direction_in_world,
                                     double scale);
  template <typename T>
  bool operator()(T const* const* parameters, T* residuals) const;

  const SkeletonDefinition* skeleton = nullptr;
  ChainLayout layout;
  Eigen::Vector3d offset_in_segment_mm;
  Eigen::Vector3d ray_origin_in_world_mm;
  Eigen::Vector3d ray_direction_in_world;
  double scale = 1.0;
};

// The four residuals above with analytic Jacobians (the fitter's default;
// the autodiff functors are the reference the tests compare them with). The
// derivative of a chain point p by a joint DOF is sign * axis_in_world x
// (p - joint), by a bone length the bone's direction in world, by the root
// translation the identity. The quaternion block's Jacobian is valid only
// with ceres::QuaternionManifold (Ceres multiplies it by PlusJacobian): it is
// the tangent Jacobian -2 [p - root]x times PlusJacobian^T (whose columns are
// orthonormal for a unit quaternion).
class AnalyticChainCost : public ceres::CostFunction {
 public:
  enum class Kind { kJointCentre, kMarkerOffset, kMarkerSphere, kMarkerRay };

  static AnalyticChainCost* CreateJointCentre(const SkeletonDefinition& skeleton,
                                              const ChainLayout& layout,
                                              const Eigen::Vector3d& observed_in_world_mm,
                                              double scale);
  static AnalyticChainCost* CreateMarkerOffset(
      const SkeletonDefinition& skeleton, const ChainLayout& layout,
      const Eigen::Vector3d& offset_in_segment_mm,
      const Eigen::Vector3d& observed_in_world_mm, double scale);
  static AnalyticChainCost* CreateMarkerSphere(
      const SkeletonDefinition& skeleton, const ChainLayout& layout,
      double distance_to_joint_mm, const Eigen::Vector3d& observed_in_world_mm,
      double scale);
  static AnalyticChainCost* CreateMarkerRay(const SkeletonDefinition& skeleton,
                                            const ChainLayout& layout,
                                            const Eigen::Vector3d& offset_in_segment_mm,
                                            const Eigen::Vector3d& ray_origin_in_world_mm,
                                            const Eigen::Vector3d& ray_direction_in_world,
                                            double scale);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  AnalyticChainCost(const SkeletonDefinition& skeleton, const ChainLayout& layout,
                    Kind kind);

  const SkeletonDefinition* skeleton_;
  ChainLayout layout_;
  Kind kind_;
  Eigen::Vector3d offset_in_segment_mm_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d observed_in_world_mm_ = Eigen::Vector3d::Zero();
  double distance_to_joint_mm_ = 0.0;
  Eigen::Matrix3d across_ray_ = Eigen::Matrix3d::Identity();  // kMarkerRay: I - d d^T
  double scale_ = 1.0;
};

}  // namespace skeltrack
