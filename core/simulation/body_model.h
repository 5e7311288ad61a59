#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/io/marker_trajectories.h"
#include "core/io/markerset.h"

namespace skeltrack {

// The 15 joints of the default skeleton (capture-format.md section 2), in the
// order the simulator's joint streams use.
inline constexpr int kNumBodyJoints = 15;
extern const std::array<const char*, kNumBodyJoints> kBodyJointNames;
// Index of a default-skeleton joint name, or -1.
int BodyJointIndex(const std::string& name);

// Joint centres per frame (mm, world), plus a head centre, for building the
// body's solids. [frame * kNumBodyJoints + joint].
struct JointStream {
  int num_frames = 0;
  std::vector<Eigen::Vector3d> joints_mm;
  std::vector<uint8_t> joint_valid;
  std::vector<Eigen::Vector3d> head_center_mm;  // one per frame
  std::vector<uint8_t> head_valid;

  void Resize(int frames);
  const Eigen::Vector3d& Joint(int frame, int joint) const {
    return joints_mm[static_cast<size_t>(frame) * kNumBodyJoints + joint];
  }
  bool Valid(int frame, int joint) const {
    return joint_valid[static_cast<size_t>(frame) * kNumBodyJoints + joint] != 0;
  }
};

// Estimates joint centres of a real trial from its markers and the marker
// set's joint assignments: a joint centre is the mean of its markers, moved
// medially (towards the opposite side's joint) for knees, ankles, elbows and
// wrists, whose markers sit laterally on the skin, and down for shoulders
// (acromion markers sit on top of the joint); joints without markers are
// interpolated from their neighbours (lumbar between pelvis and neck, hips
// below the pelvis towards the knees, ...). The head centre is the mean of
// markers on segment "head" (or named *HD/HEAD), else above the neck.
// `up_in_world` is the trial's vertical axis.
JointStream EstimateJointStream(const MarkerTrajectories& trajectories,
                                const MarkerSet& marker_set,
                                const Eigen::Vector3d& up_in_world);

// A body part: a capsule (the points within radius_mm of the bone a..b), a
// sphere when a == b.
struct OccluderPart {
  std::string name;  // the default skeleton's segment names: "l_thigh", "torso", ...
  int joint_a = -1;  // default-skeleton joint indices; -1 for the head centre
  int joint_b = -1;
  double radius_mm = 0.0;
};

// The default body, named as the default skeleton's segments where one
// exists: pelvis (pelvis-lumbar), torso (lumbar-neck), two flanks (hip to
// shoulder), head sphere, upper arms, forearms, thighs, shanks, with radii of
// an average adult (mm), scaled by `radius_scale`.
std::vector<OccluderPart> DefaultOccluderParts(double radius_scale = 1.0);

// One frame's solids, ready for ray tests.
struct OccluderCapsule {
  Eigen::Vector3d a_mm;
  Eigen::Vector3d b_mm;
  double radius_mm = 0.0;
  int part = 0;  // index into the body part list
};

// Builds the solids of one frame; parts whose joints are invalid are left out.
void BuildOccluders(const std::vector<OccluderPart>& parts, const JointStream& joints,
                    int frame, std::vector<OccluderCapsule>* solids);

}  // namespace skeltrack
