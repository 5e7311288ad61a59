#include "core/calibration/bone_plausibility.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>

namespace skeltrack {
namespace {

double Median(std::vector<double> values) {
  CHECK(!values.empty());
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  return values[mid];
}

}  // namespace

std::string BonePlausibilityOptions::Check() const {
  if (!(weak_coverage_deg >= 0.0 && weak_coverage_deg <= 180.0)) {
    return "weak_coverage_deg must be in [0, 180]";
  }
  if (!(weak_tolerance > 0.0 && weak_tolerance <= 10.0)) {
    return "weak_tolerance must be in (0, 10]";
  }
  if (!(tolerance > 0.0 && tolerance <= 10.0)) return "tolerance must be in (0, 10]";
  return "";
}

BonePlausibility CheckBonePlausibility(
    const SkeletonDefinition& skeleton,
    const std::vector<const JointCentreEstimate*>& centre_of,
    const Eigen::VectorXd& measured_mm, const Eigen::VectorXd& unit_prior_mm,
    const BonePlausibilityOptions& options) {
  CHECK_EQ(options.Check(), "");
  CHECK_EQ(static_cast<int>(centre_of.size()), skeleton.NumJoints());
  CHECK_EQ(measured_mm.size(), skeleton.NumBones());
  CHECK_EQ(unit_prior_mm.size(), skeleton.NumBones());
  BonePlausibility out;
  out.measured_mm = measured_mm;
  out.distrusted_joints.assign(skeleton.NumJoints(), false);
  // A fallback centre, a sphere fit over a small range, or a midpoint of
  // such centres (the pelvis of weak hips).
  auto weak_centre = [&](int joint) {
    const JointCentreEstimate* e = centre_of[joint];
    if (e == nullptr || e->method == JointCentreMethod::kHipMidpoint) return false;
    if (e->method == JointCentreMethod::kSphereFit)
      return e->coverage_deg < options.weak_coverage_deg;
    return true;
  };
  auto weak = [&](int joint) {
    const JointCentreEstimate* e = centre_of[joint];
    if (e == nullptr || e->method != JointCentreMethod::kHipMidpoint)
      return weak_centre(joint);
    for (int c : skeleton.Children(joint)) {
      if (weak_centre(c)) return true;
    }
    return false;
  };
  auto ratios_of = [&](const Eigen::VectorXd& lengths) {
    std::vector<double> r;
    for (int b = 0; b < skeleton.NumBones(); ++b) {
      if (lengths(b) > 0.0 && unit_prior_mm(b) > 0.0)
        r.push_back(lengths(b) / unit_prior_mm(b));
    }
    return r;
  };
  const std::vector<double> all = ratios_of(measured_mm);
  if (all.empty()) return out;
  const double scale = Median(all);
  for (int b = 0; b < skeleton.NumBones(); ++b) {
    if (measured_mm(b) <= 0.0 || unit_prior_mm(b) <= 0.0) continue;
    const BoneDefinition& bone = skeleton.bones()[b];
    const bool weak_parent = weak(bone.parent_joint);
    const bool weak_child = bone.child_joint >= 0 && weak(bone.child_joint);
    const double tolerance =
        weak_parent || weak_child ? options.weak_tolerance : options.tolerance;
    const double deviation = measured_mm(b) / (scale * unit_prior_mm(b)) - 1.0;
    if (std::abs(deviation) <= tolerance) continue;
    out.measured_mm(b) = -1.0;
    out.rejected_bones.push_back(b);
    if (weak_parent) out.distrusted_joints[bone.parent_joint] = true;
    if (weak_child) out.distrusted_joints[bone.child_joint] = true;
    if (!weak_parent && !weak_child) {
      out.distrusted_joints[bone.parent_joint] = true;
      if (bone.child_joint >= 0) out.distrusted_joints[bone.child_joint] = true;
    }
  }
  for (int j = 0; j < skeleton.NumJoints(); ++j) {
    const JointCentreEstimate* e = centre_of[j];
    if (e == nullptr || e->method != JointCentreMethod::kHipMidpoint) continue;
    for (int c : skeleton.Children(j)) {
      if (out.distrusted_joints[c]) out.distrusted_joints[j] = true;
    }
  }
  const std::vector<double> kept = ratios_of(out.measured_mm);
  out.height_ratio = kept.empty() ? scale : Median(kept);
  return out;
}

}  // namespace skeltrack
