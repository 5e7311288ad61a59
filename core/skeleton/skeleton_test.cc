#include "core/skeleton/skeleton.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "core/util/error.h"
#include "core/util/resources.h"
#include "tests/support/scratch_dir.h"

namespace skeltrack {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(SkeletonTest, DefaultSkeletonHasPaperStructure) {
  const SkeletonDefinition& s = DefaultSkeleton();
  EXPECT_EQ(s.NumJoints(), 15);
  EXPECT_EQ(s.NumDofs(), 38);
  EXPECT_EQ(s.NumJointDofs(), 32);
  EXPECT_EQ(s.NumBones(), 14 + 5);
  EXPECT_EQ(s.NumEndSites(), 5);
  for (const char* name : {"pelvis", "lumbar", "neck", "l_shoulder", "r_shoulder",
                           "l_elbow", "r_elbow", "l_wrist", "r_wrist", "l_hip", "r_hip",
                           "l_knee", "r_knee", "l_ankle", "r_ankle"}) {
    EXPECT_GE(s.FindJoint(name), 0) << name;
  }
  EXPECT_EQ(s.FindJoint("pelvis"), 0);
  EXPECT_EQ(s.joint(0).parent, -1);
  EXPECT_EQ(s.joint(s.FindJoint("l_elbow")).parent, s.FindJoint("l_shoulder"));
  EXPECT_EQ(s.joint(s.FindJoint("l_knee")).dofs.size(), 1u);
  EXPECT_EQ(s.joint(s.FindJoint("l_elbow")).dofs.size(), 2u);
  EXPECT_EQ(s.few_observation_active_joints().size(), 10u);
  // Parents come before children.
  for (int j = 1; j < s.NumJoints(); ++j) EXPECT_LT(s.joint(j).parent, j);
  // Every joint has a segment; the documented names exist.
  for (const char* name : {"pelvis", "torso", "head", "l_upperarm", "l_forearm", "l_hand",
                           "l_thigh", "l_shank", "l_foot", "r_foot"}) {
    EXPECT_GE(s.FindSegment(name), 0) << name;
  }
  EXPECT_EQ(s.segments()[s.FindSegment("head")].solid, SolidType::kSphere);
  EXPECT_EQ(s.segments()[s.FindSegment("l_thigh")].solid, SolidType::kCylinder);
  EXPECT_EQ(s.DefaultSegmentOfJoint(s.FindJoint("l_elbow")), s.FindSegment("l_forearm"));
}

TEST(SkeletonTest, DofNamesAndLimitsInRadians) {
  const SkeletonDefinition& s = DefaultSkeleton();
  const int knee = s.FindDof("l_knee.flexion");
  ASSERT_GE(knee, 0);
  EXPECT_EQ(s.DofName(knee), "l_knee.flexion");
  EXPECT_NEAR(s.DofLowerBounds()[knee], -15.0 * kDeg, 1e-12);
  EXPECT_NEAR(s.DofUpperBounds()[knee], 165.0 * kDeg, 1e-12);
  EXPECT_EQ(s.FindDof("root.rz"), 5);
  EXPECT_TRUE(std::isinf(s.DofLowerBounds()[0]));
  for (int d = 0; d < s.NumDofs(); ++d) {
    EXPECT_EQ(s.FindDof(s.DofName(d)), d);
    EXPECT_LT(s.DofLowerBounds()[d], s.DofUpperBounds()[d]);
  }
  Eigen::VectorXd dofs = Eigen::VectorXd::Constant(s.NumDofs(), 10.0);
  const Eigen::VectorXd clamped = ClampToLimits(s, dofs);
  EXPECT_DOUBLE_EQ(clamped[0], 10.0);
  EXPECT_DOUBLE_EQ(clamped[knee], 165.0 * kDeg);
}

// The tracking fit's copy: the shoulders' internal rotation 25 degrees past
// its limits each way, every other limit as loaded.
TEST(SkeletonTest, TrackingMarginsWidenOnlyTheirDofs) {
  const SkeletonDefinition& s = DefaultSkeleton();
  const SkeletonDefinition widened = s.WithTrackingMargins();
  const int twist = s.FindDof("r_shoulder.internal_rotation");
  ASSERT_GE(twist, 0);
  EXPECT_NEAR(s.DofUpperBounds()[twist], 110.0 * kDeg, 1e-12);
  EXPECT_NEAR(widened.DofLowerBounds()[twist], -135.0 * kDeg, 1e-12);
  EXPECT_NEAR(widened.DofUpperBounds()[twist], 135.0 * kDeg, 1e-12);
  const JointDefinition& shoulder = widened.joint(widened.FindJoint("r_shoulder"));
  EXPECT_NEAR(shoulder.dofs[2].max_rad, 135.0 * kDeg, 1e-12);
  int widened_dofs = 0;
  for (int d = 0; d < s.NumDofs(); ++d) {
    if (d < kNumRootDofs) continue;
    widened_dofs += widened.DofUpperBounds()[d] != s.DofUpperBounds()[d];
    EXPECT_NEAR(widened.DofUpperBounds()[d] - s.DofUpperBounds()[d],
                s.DofLowerBounds()[d] - widened.DofLowerBounds()[d], 1e-12);
  }
  EXPECT_EQ(widened_dofs, 2);
  // Applied once: the copy has no margins left.
  EXPECT_EQ(widened.WithTrackingMargins().DofUpperBounds(), widened.DofUpperBounds());
}

TEST(SkeletonTest, AnthropometricBoneLengths) {
  const SkeletonDefinition& s = DefaultSkeleton();
  const Eigen::VectorXd lengths = s.DefaultBoneLengths(1800.0);
  const int upper_arm = s.FindBone("l_shoulder->l_elbow");
  ASSERT_GE(upper_arm, 0);
  EXPECT_NEAR(lengths[upper_arm], 0.186 * 1800.0, 1e-9);
  EXPECT_NEAR(lengths[s.FindBone("l_hip->l_knee")], 0.245 * 1800.0, 1e-9);
  EXPECT_NEAR(lengths[s.FindBone("neck->head_top")], 0.182 * 1800.0, 1e-9);
  EXPECT_FALSE(s.bones()[upper_arm].ratio_source.empty());
  EXPECT_NEAR(s.default_height_mm(), 1750.0, 1e-9);
}

std::filesystem::path WriteScratch(const std::string& name, const std::string& text) {
  const std::filesystem::path dir = testing_support::TestScratchDir("skeleton");
  std::ofstream(dir / "ratios.toml")
      << "[ratios]\nbone = { ratio = 0.2, source = \"t\" }\n";
  const std::filesystem::path path = dir / name;
  std::ofstream(path) << text;
  return path;
}

TEST(SkeletonTest, LoadsACustomSkeleton) {
  const auto path = WriteScratch("arm.toml", R"(anthropometry = "ratios.toml"
[[joints]]
name = "base"
[[joints]]
name = "tip"
parent = "base"
direction = [0.0, 0.0, 2.0]
length = "bone"
dofs = [{ name = "bend", axis = "-y", min_deg = -10, max_deg = 90 }]
)");
  const SkeletonDefinition s = LoadSkeleton(path);
  EXPECT_EQ(s.NumJoints(), 2);
  EXPECT_EQ(s.NumDofs(), 7);
  EXPECT_EQ(s.NumBones(), 1);
  EXPECT_NEAR(s.joint(1).direction_in_parent.z(), 1.0, 1e-12);
  EXPECT_EQ(s.joint(1).dofs[0].axis, 1);
  EXPECT_EQ(s.joint(1).dofs[0].sign, -1.0);
  EXPECT_EQ(s.NumSegments(), 2);  // implicit segments named after the joints
  EXPECT_GE(s.FindSegment("tip"), 0);
}

TEST(SkeletonTest, BadFilesNameFileLineAndField) {
  const auto unknown_parent =
      WriteScratch("bad_parent.toml", R"(anthropometry = "ratios.toml"
[[joints]]
name = "base"
[[joints]]
name = "tip"
parent = "nowhere"
direction = [0.0, 0.0, 1.0]
length = "bone"
)");
  try {
    LoadSkeleton(unknown_parent);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 6);
    EXPECT_EQ(e.field(), "joints[1].parent");
    EXPECT_NE(std::string(e.what()).find("bad_parent.toml"), std::string::npos);
  }
  const auto bad_axis = WriteScratch("bad_axis.toml", R"(anthropometry = "ratios.toml"
[[joints]]
name = "base"
dofs = [{ name = "a", axis = "w", min_deg = -10, max_deg = 10 }]
)");
  EXPECT_THROW(LoadSkeleton(bad_axis), InputError);
  const auto bad_margin = WriteScratch("bad_margin.toml", R"(anthropometry = "ratios.toml"
[[joints]]
name = "base"
dofs = [{ name = "a", axis = "x", min_deg = -10, max_deg = 10, tracking_margin_deg = -5 }]
)");
  try {
    LoadSkeleton(bad_margin);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 4);
    EXPECT_EQ(e.field(), "joints[0].dofs[0].tracking_margin_deg");
  }
  const auto bad_ratio = WriteScratch("bad_ratio.toml", R"(anthropometry = "ratios.toml"
[[joints]]
name = "base"
[[joints]]
name = "tip"
parent = "base"
direction = [0.0, 0.0, 1.0]
length = "no_such_ratio"
)");
  EXPECT_THROW(LoadSkeleton(bad_ratio), InputError);
  const auto syntax = WriteScratch("syntax.toml", "anthropometry = \n");
  try {
    LoadSkeleton(syntax);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 1);
  }
  EXPECT_THROW(LoadSkeleton("/nonexistent/skeleton.toml"), InputError);
}

}  // namespace
}  // namespace skeltrack
