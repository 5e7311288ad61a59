#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace skeltrack {

// The six global DOF lead the DOF vector: root translation in world (mm,
// indices 0..2) and root rotation world_from_root as a rotation vector
// (axis * angle, rad, indices 3..5). Joint DOF follow (Herda et al. 2.1).
inline constexpr int kNumRootDofs = 6;
// Upper bound on joints per skeleton, so kinematics templates can use stack
// buffers inside Ceres autodiff.
inline constexpr int kMaxJoints = 64;

// One rotational degree of freedom of a joint: a rotation by `sign * value`
// about the principal axis `axis` (0 = x, 1 = y, 2 = z) of the joint frame.
struct DofDefinition {
  std::string name;      // anatomical name, e.g. "flexion"
  int axis = 0;          // 0, 1, 2 for x, y, z
  double sign = 1.0;     // +1 or -1: a positive value is the named motion
  double min_rad = 0.0;  // joint limit, rad
  double max_rad = 0.0;  // joint limit, rad
  // How far past its limits the per-frame tracking fit may take this DOF
  // (rad, >= 0; SkeletonDefinition::WithTrackingMargins). An Euler angle
  // near its sequence's singularity is not the anatomical motion it names:
  // with the arm abducted to the horizontal, the shoulder's third angle also
  // carries what the first would, and a real posture needs more of it than
  // the anatomical range. Calibration keeps the limits themselves, which
  // rule out the mirrored solutions of an unconstrained posture.
  double tracking_margin_rad = 0.0;
};

// A joint of the kinematic tree. Its rest offset from the parent joint is
// `direction_in_parent * length`, expressed in the parent joint's frame.
struct JointDefinition {
  std::string name;
  int parent = -1;  // index of the parent joint, -1 for the root
  Eigen::Vector3d direction_in_parent = Eigen::Vector3d::Zero();  // unit vector
  std::vector<DofDefinition> dofs;                                // applied in this order
  int first_dof = 0;  // index of dofs[0] in the full DOF vector
  int bone = -1;      // index of the bone ending at this joint, -1 for the root
  int segment = -1;   // the segment that moves with this joint's frame
};

// A terminal point without DOF (head top, hand tip, toe), offset from its
// joint by direction_in_joint * length in the joint's frame (BVH "End Site").
struct EndSiteDefinition {
  std::string name;
  int joint = -1;
  Eigen::Vector3d direction_in_joint = Eigen::Vector3d::UnitZ();
  int bone = -1;
};

// A bone: the rest offset ending at a joint (child_joint >= 0) or at an end
// site (end_site >= 0). Its default length is height_ratio * height.
struct BoneDefinition {
  std::string name;           // "<parent>-><child>"
  int parent_joint = -1;      // the joint the bone starts at
  int child_joint = -1;       // -1 when it ends at an end site
  int end_site = -1;          // -1 when it ends at a joint
  std::string ratio_key;      // key in the anthropometry table
  double height_ratio = 0.0;  // length / standing height
  std::string ratio_source;   // where the ratio comes from
};

enum class SolidType { kNone, kCylinder, kSphere };
std::string ToString(SolidType type);

// A rigid body segment that moves with one joint's frame; markers sit on
// segments. Its body solid runs between two points (joint or end site).
struct SegmentDefinition {
  std::string name;  // e.g. "l_forearm"
  int joint = -1;    // the joint whose frame the segment moves with
  SolidType solid = SolidType::kNone;
  // Axis end points: a joint index (>= 0) or an end site (-1 - end_site index).
  int from_point = 0;
  int to_point = 0;
  double center_fraction = 0.5;       // sphere centre along from -> to
  double default_radius_ratio = 0.0;  // solid radius / height when no markers
};

// A skeleton model loaded from a TOML file (resources/skeleton/*.toml):
// joints in topological order (parents first), DOF with limits, bones with
// anthropometric default lengths, end sites and segments. Immutable after
// loading. Herda et al. 2001, section 2.1.
class SkeletonDefinition {
 public:
  const std::string& name() const { return name_; }
  const std::vector<JointDefinition>& joints() const { return joints_; }
  const std::vector<EndSiteDefinition>& end_sites() const { return end_sites_; }
  const std::vector<BoneDefinition>& bones() const { return bones_; }
  const std::vector<SegmentDefinition>& segments() const { return segments_; }
  const JointDefinition& joint(int index) const { return joints_[index]; }

  int NumJoints() const { return static_cast<int>(joints_.size()); }
  int NumEndSites() const { return static_cast<int>(end_sites_.size()); }
  int NumBones() const { return static_cast<int>(bones_.size()); }
  int NumSegments() const { return static_cast<int>(segments_.size()); }
  // All DOF including the 6 global ones (38 for the default skeleton).
  int NumDofs() const { return num_dofs_; }
  // DOF of the joints only (32 for the default skeleton).
  int NumJointDofs() const { return num_dofs_ - kNumRootDofs; }

  // Index by name, or -1.
  int FindJoint(const std::string& name) const;
  int FindSegment(const std::string& name) const;
  int FindEndSite(const std::string& name) const;
  int FindBone(const std::string& name) const;
  // Index of the DOF "joint.dof" (e.g. "l_knee.flexion"), or -1. Global DOF
  // are "root.tx", "root.ty", "root.tz", "root.rx", "root.ry", "root.rz".
  int FindDof(const std::string& qualified_name) const;
  // Name of DOF `index` as FindDof accepts it.
  std::string DofName(int index) const;

  // Children of a joint (joint indices).
  const std::vector<int>& Children(int joint) const { return children_[joint]; }
  // True when `ancestor` is `joint` or one of its ancestors.
  bool IsAncestorOrSelf(int ancestor, int joint) const;

  // Lower/upper limit of every DOF (rad; global DOF unbounded: +-infinity).
  const Eigen::VectorXd& DofLowerBounds() const { return dof_lower_; }
  const Eigen::VectorXd& DofUpperBounds() const { return dof_upper_; }

  // Anthropometric bone lengths for a subject of this height (mm).
  Eigen::VectorXd DefaultBoneLengths(double height_mm) const;
  double default_height_mm() const { return default_height_mm_; }
  // Joints left free when few observations exist (Herda et al. 3.3: 10 joints).
  const std::vector<int>& few_observation_active_joints() const {
    return few_observation_active_joints_;
  }
  // The segment a marker attached to `joint` sits on when its marker set does
  // not say: the segment moving with that joint.
  int DefaultSegmentOfJoint(int joint) const { return joints_[joint].segment; }

  // A copy whose DOF limits are widened by their tracking margins.
  SkeletonDefinition WithTrackingMargins() const;

  // Builds from a TOML file; throws InputError naming file, line and field.
  static SkeletonDefinition Load(const std::filesystem::path& path);

 private:
  std::string name_;
  std::vector<JointDefinition> joints_;
  std::vector<EndSiteDefinition> end_sites_;
  std::vector<BoneDefinition> bones_;
  std::vector<SegmentDefinition> segments_;
  std::vector<std::vector<int>> children_;
  std::vector<int> few_observation_active_joints_;
  Eigen::VectorXd dof_lower_;
  Eigen::VectorXd dof_upper_;
  int num_dofs_ = kNumRootDofs;
  double default_height_mm_ = 1750.0;
};

// Loads a skeleton TOML file (see resources/skeleton/default_skeleton.toml for
// the format); throws InputError on a bad file.
SkeletonDefinition LoadSkeleton(const std::filesystem::path& path);

// The default 15-joint, 38-DOF skeleton, resources/skeleton/default_skeleton.toml
// found through ResourceDir() (core/util/resources.h); loaded once, thread-safe.
const SkeletonDefinition& DefaultSkeleton();

// A DOF vector of zeros (the rest pose at the origin), size NumDofs().
Eigen::VectorXd RestDofs(const SkeletonDefinition& skeleton);

// Clamps joint DOF into their limits (global DOF untouched).
Eigen::VectorXd ClampToLimits(const SkeletonDefinition& skeleton,
                              const Eigen::VectorXd& dofs);

}  // namespace skeltrack
