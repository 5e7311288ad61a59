#include "core/calibration/missing_joint_bones.h"

#include <glog/logging.h>
#include <algorithm>

namespace skeltrack {
namespace {

double Median(std::vector<double> values) {
  CHECK(!values.empty());
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  return values[mid];
}

// Frames below this count give no estimate.
constexpr size_t kMinFrames = 10;

}  // namespace

Eigen::VectorXd BonesThroughMissingJoints(
    const SkeletonDefinition& skeleton,
    const std::vector<const JointCentreEstimate*>& centre_of, int num_frames,
    const Eigen::VectorXd& measured_mm, const Eigen::VectorXd& prior_mm,
    const std::vector<bool>& skip_joints) {
  CHECK_EQ(static_cast<int>(centre_of.size()), skeleton.NumJoints());
  CHECK_EQ(measured_mm.size(), skeleton.NumBones());
  CHECK_EQ(prior_mm.size(), skeleton.NumBones());
  Eigen::VectorXd out = Eigen::VectorXd::Constant(skeleton.NumBones(), -1.0);
  for (int j = 0; j < skeleton.NumJoints(); ++j) {
    const JointDefinition& joint = skeleton.joint(j);
    if (centre_of[j] != nullptr || joint.parent < 0 || joint.bone < 0) continue;
    if (!skip_joints.empty() && skip_joints[j]) continue;
    if (centre_of[joint.parent] == nullptr || measured_mm(joint.bone) > 0.0) continue;
    std::vector<int> children;
    for (int c : skeleton.Children(j)) {
      const int b = skeleton.joint(c).bone;
      if (centre_of[c] != nullptr && b >= 0 && measured_mm(b) <= 0.0 && prior_mm(b) > 0.0)
        children.push_back(c);
    }
    if (children.size() < 2) continue;
    const int c1 = children[0];
    const int c2 = children[1];
    const int b1 = skeleton.joint(c1).bone;
    const int b2 = skeleton.joint(c2).bone;
    const Eigen::Vector3d rest1_in_joint =
        prior_mm(b1) * skeleton.joint(c1).direction_in_parent;
    const Eigen::Vector3d rest2_in_joint =
        prior_mm(b2) * skeleton.joint(c2).direction_in_parent;
    const double rest_width_mm = (rest1_in_joint - rest2_in_joint).norm();
    if (rest_width_mm < 1e-6) continue;
    std::vector<double> widths_mm;
    for (int f = 0; f < num_frames; ++f) {
      const auto& p1 = centre_of[c1]->position_in_world[f];
      const auto& p2 = centre_of[c2]->position_in_world[f];
      if (p1 && p2) widths_mm.push_back((*p1 - *p2).norm());
    }
    if (widths_mm.size() < kMinFrames) continue;
    const double scale = Median(widths_mm) / rest_width_mm;
    // The joint seen from the children's midpoint: `along_mm` on their line,
    // `across_mm` perpendicular to it (the rest geometry, scaled).
    const Eigen::Vector3d mid_in_joint = 0.5 * scale * (rest1_in_joint + rest2_in_joint);
    const Eigen::Vector3d line_in_joint = (rest1_in_joint - rest2_in_joint).normalized();
    const double along_mm = -mid_in_joint.dot(line_in_joint);
    const double across_mm =
        (mid_in_joint - mid_in_joint.dot(line_in_joint) * line_in_joint).norm();
    std::vector<double> lengths_mm;
    for (int f = 0; f < num_frames; ++f) {
      const auto& p1 = centre_of[c1]->position_in_world[f];
      const auto& p2 = centre_of[c2]->position_in_world[f];
      const auto& parent = centre_of[joint.parent]->position_in_world[f];
      if (!p1 || !p2 || !parent) continue;
      const Eigen::Vector3d line = (*p1 - *p2).normalized();
      const Eigen::Vector3d mid = 0.5 * (*p1 + *p2);
      // Of the circle of joint positions the two bones allow, the point
      // nearest the parent.
      Eigen::Vector3d toward_mid = mid - *parent;
      toward_mid -= toward_mid.dot(line) * line;
      if (toward_mid.norm() < 1e-6) continue;
      const Eigen::Vector3d joint_in_world =
          mid + along_mm * line - across_mm * toward_mid.normalized();
      lengths_mm.push_back((joint_in_world - *parent).norm());
    }
    if (lengths_mm.size() < kMinFrames) continue;
    const double length_mm = Median(lengths_mm);
    // A joint behind the parent (a folded torso) is no estimate.
    if (!(length_mm > 0.2 * prior_mm(joint.bone))) continue;
    out(joint.bone) = length_mm;
    out(b1) = scale * prior_mm(b1);
    out(b2) = scale * prior_mm(b2);
  }
  return out;
}

}  // namespace skeltrack
