#include "core/calibration/bone_plausibility.h"

#include <gtest/gtest.h>

namespace skeltrack {
namespace {

JointCentreEstimate Estimate(JointCentreMethod method, double coverage_deg) {
  JointCentreEstimate e;
  e.method = method;
  e.coverage_deg = coverage_deg;
  return e;
}

// The legs of HDM05 bd_05-01's first frames: hips from marker midpoints, a
// knee sphere fit over 23 deg; a thigh 35 % too long is left to the prior,
// a weak shank within 10 % and a strong arm 30 % off are kept.
TEST(BonePlausibilityTest, ImplausibleBonesOfWeakCentresAreRejected) {
  const SkeletonDefinition& s = DefaultSkeleton();
  const Eigen::VectorXd unit_prior = s.DefaultBoneLengths(s.default_height_mm());
  std::vector<JointCentreEstimate> e(s.NumJoints());
  std::vector<const JointCentreEstimate*> centre_of(s.NumJoints(), nullptr);
  auto set = [&](const std::string& joint, JointCentreMethod method, double coverage) {
    const int j = s.FindJoint(joint);
    e[j] = Estimate(method, coverage);
    centre_of[j] = &e[j];
  };
  set("pelvis", JointCentreMethod::kHipMidpoint, 0.0);
  set("r_hip", JointCentreMethod::kMarkerMidpoint, 12.0);
  set("l_hip", JointCentreMethod::kSphereFit, 100.0);
  set("r_knee", JointCentreMethod::kSphereFit, 23.0);
  set("r_ankle", JointCentreMethod::kSphereFit, 60.0);
  set("l_shoulder", JointCentreMethod::kSphereFit, 100.0);
  set("l_elbow", JointCentreMethod::kSphereFit, 100.0);
  const double ratio = 1.1;  // a tall subject
  Eigen::VectorXd measured = Eigen::VectorXd::Constant(s.NumBones(), -1.0);
  auto bone = [&](const std::string& child) { return s.joint(s.FindJoint(child)).bone; };
  measured(bone("r_hip")) = ratio * unit_prior(bone("r_hip"));
  measured(bone("l_hip")) = ratio * unit_prior(bone("l_hip"));
  measured(bone("r_knee")) = 1.35 * ratio * unit_prior(bone("r_knee"));
  measured(bone("r_ankle")) = 0.9 * ratio * unit_prior(bone("r_ankle"));
  measured(bone("l_elbow")) = 1.3 * ratio * unit_prior(bone("l_elbow"));

  const BonePlausibility p = CheckBonePlausibility(s, centre_of, measured, unit_prior,
                                                   BonePlausibilityOptions());
  EXPECT_EQ(p.rejected_bones, std::vector<int>{bone("r_knee")});
  EXPECT_EQ(p.measured_mm(bone("r_knee")), -1.0);
  EXPECT_EQ(p.measured_mm(bone("r_ankle")), measured(bone("r_ankle")));
  EXPECT_EQ(p.measured_mm(bone("l_elbow")), measured(bone("l_elbow")));
  EXPECT_TRUE(p.distrusted_joints[s.FindJoint("r_hip")]);
  EXPECT_TRUE(p.distrusted_joints[s.FindJoint("r_knee")]);
  EXPECT_TRUE(
      p.distrusted_joints[s.FindJoint("pelvis")]);  // the midpoint of a distrusted hip
  EXPECT_FALSE(p.distrusted_joints[s.FindJoint("l_hip")]);
  EXPECT_FALSE(p.distrusted_joints[s.FindJoint("r_ankle")]);
  EXPECT_NEAR(p.height_ratio, ratio, 1e-9);

  // Nothing measured: nothing rejected.
  const BonePlausibility none =
      CheckBonePlausibility(s, centre_of, Eigen::VectorXd::Constant(s.NumBones(), -1.0),
                            unit_prior, BonePlausibilityOptions());
  EXPECT_TRUE(none.rejected_bones.empty());
  EXPECT_EQ(none.height_ratio, 1.0);
  BonePlausibilityOptions bad;
  bad.weak_tolerance = 0.0;
  EXPECT_NE(bad.Check(), "");
}

}  // namespace
}  // namespace skeltrack
