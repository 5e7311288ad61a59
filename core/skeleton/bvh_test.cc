#include "core/skeleton/bvh.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <random>

#include "core/skeleton/forward_kinematics.h"
#include "core/util/error.h"

namespace skeltrack {
namespace {

std::vector<Eigen::VectorXd> RandomMotion(const SkeletonDefinition& s, int frames,
                                          uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Eigen::VectorXd> motion;
  for (int f = 0; f < frames; ++f) {
    Eigen::VectorXd dofs(s.NumDofs());
    for (int d = 0; d < s.NumDofs(); ++d) {
      if (d < 3) {
        dofs[d] = 2000.0 * (unit(rng) - 0.5);
      } else if (d < kNumRootDofs) {
        dofs[d] = 3.0 * (unit(rng) - 0.5);
      } else {
        dofs[d] = s.DofLowerBounds()[d] +
                  (s.DofUpperBounds()[d] - s.DofLowerBounds()[d]) * unit(rng);
      }
    }
    motion.push_back(dofs);
  }
  return motion;
}

TEST(BvhTest, HierarchyChannelsAndFrameTime) {
  const SkeletonDefinition& s = DefaultSkeleton();
  const Eigen::VectorXd lengths = s.DefaultBoneLengths(1800.0);
  const std::vector<Eigen::VectorXd> frames = RandomMotion(s, 4, 1);
  const std::string text = BvhToString(s, lengths, frames, 0.01);
  const BvhMotion motion = ParseBvh(text);
  EXPECT_EQ(motion.nodes.size(), 15u + 5u);
  EXPECT_EQ(motion.NumChannels(), 6 + 14 * 3);
  EXPECT_EQ(motion.NumFrames(), 4);
  EXPECT_DOUBLE_EQ(motion.frame_time_s, 0.01);
  ASSERT_EQ(motion.nodes[0].name, "pelvis");
  EXPECT_EQ(motion.nodes[0].channels,
            (std::vector<std::string>{"Xposition", "Yposition", "Zposition", "Zrotation",
                                      "Xrotation", "Yrotation"}));
  for (int j = 0; j < s.NumJoints(); ++j) {
    const int node = motion.Find(s.joint(j).name);
    ASSERT_GE(node, 0) << s.joint(j).name;
    if (j == 0) continue;
    EXPECT_EQ(motion.nodes[motion.nodes[node].parent].name,
              s.joint(s.joint(j).parent).name);
    EXPECT_TRUE(motion.nodes[node].offset.isApprox(
        s.joint(j).direction_in_parent * lengths[s.joint(j).bone], 1e-6));
  }
  // Knee: its flexion about y is the first channel, then the unused axes.
  const int knee = motion.Find("l_knee");
  EXPECT_EQ(motion.nodes[knee].channels,
            (std::vector<std::string>{"Yrotation", "Xrotation", "Zrotation"}));
  // The head top end site hangs from the neck.
  int end_sites = 0;
  for (const BvhNode& node : motion.nodes) {
    if (!node.end_site) continue;
    ++end_sites;
    EXPECT_TRUE(node.channels.empty());
  }
  EXPECT_EQ(end_sites, 5);
  EXPECT_NE(text.find("Frame Time: 0.01"), std::string::npos);
}

// The parsed file, evaluated by the BVH rules alone, reproduces the
// skeleton's forward kinematics (joints and end sites) in every frame.
TEST(BvhTest, ParsedMotionReproducesForwardKinematics) {
  const SkeletonDefinition& s = DefaultSkeleton();
  const Eigen::VectorXd lengths = s.DefaultBoneLengths(1650.0);
  const std::vector<Eigen::VectorXd> frames = RandomMotion(s, 25, 2);
  const std::filesystem::path path =
      std::filesystem::path(SKELTRACK_TEST_TMP_DIR) / "bvh" / "skeleton.bvh";
  std::filesystem::create_directories(path.parent_path());
  WriteBvh(path, s, lengths, frames, 1.0 / 120.0);
  const BvhMotion motion = ReadBvh(path);
  ASSERT_EQ(motion.NumFrames(), 25);
  for (int f = 0; f < motion.NumFrames(); ++f) {
    const Pose pose = ComputePose(s, frames[f], lengths);
    const std::vector<Eigen::Vector3d> positions = BvhNodePositions(motion, f);
    for (int j = 0; j < s.NumJoints(); ++j) {
      const int node = motion.Find(s.joint(j).name);
      EXPECT_LT((positions[node] - pose.joint_in_world_mm[j]).norm(), 1e-3)
          << "frame " << f << " " << s.joint(j).name;
    }
    for (int e = 0; e < s.NumEndSites(); ++e) {
      const int parent = motion.Find(s.joint(s.end_sites()[e].joint).name);
      for (size_t n = 0; n < motion.nodes.size(); ++n) {
        if (motion.nodes[n].end_site && motion.nodes[n].parent == parent) {
          EXPECT_LT((positions[n] - pose.end_site_in_world_mm[e]).norm(), 1e-3);
        }
      }
    }
  }
}

TEST(BvhTest, GimbalLockedRootStillReproduced) {
  const SkeletonDefinition& s = DefaultSkeleton();
  const Eigen::VectorXd lengths = s.DefaultBoneLengths(1700.0);
  Eigen::VectorXd dofs = RestDofs(s);
  // Pitch of exactly 90 degrees about x (the Zrotation Xrotation Yrotation lock).
  dofs.segment<3>(3) = Eigen::Vector3d(std::numbers::pi / 2.0, 0.0, 0.0);
  dofs[s.FindDof("l_elbow.flexion")] = 1.0;
  const BvhMotion motion = ParseBvh(BvhToString(s, lengths, {dofs}, 0.01));
  const Pose pose = ComputePose(s, dofs, lengths);
  const std::vector<Eigen::Vector3d> positions = BvhNodePositions(motion, 0);
  for (int j = 0; j < s.NumJoints(); ++j) {
    EXPECT_LT(
        (positions[motion.Find(s.joint(j).name)] - pose.joint_in_world_mm[j]).norm(),
        1e-3);
  }
}

TEST(BvhTest, BadFilesNameTheLine) {
  EXPECT_THROW(ParseBvh("HIERARCHY\nROOT a\n{\n OFFSET 0 0\n}"), InputError);
  try {
    ParseBvh("HIERARCHY\nROOT a\n{\n  OFFSET 0 0 0\n  CHANNELS 1 Wrotation\n}\n",
             "x.bvh");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "x.bvh");
    EXPECT_EQ(e.line(), 5);
  }
  EXPECT_THROW(ParseBvh("HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 1 Xposition\n}\n"
                        "MOTION\nFrames: 2\nFrame Time: 0.01\n1.0\n"),
               InputError);
  const BvhMotion ok = ParseBvh(
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 1 Xposition\n End Site\n {\n  "
      "OFFSET 0 0 "
      "1\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.01\n1.0\n2.5\n");
  EXPECT_EQ(ok.NumFrames(), 2);
  EXPECT_DOUBLE_EQ(BvhNodePositions(ok, 1)[0].x(), 2.5);
  EXPECT_DOUBLE_EQ(BvhNodePositions(ok, 1)[1].z(), 1.0);
  EXPECT_THROW(ReadBvh("/nonexistent/file.bvh"), InputError);
}

}  // namespace
}  // namespace skeltrack
