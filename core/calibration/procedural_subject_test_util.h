#pragma once

// Test helper: a procedural subject (skeleton, rigid markers, calibration
// motion) with known truth, shared by the calibration tests.

#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "core/io/marker_trajectories.h"
#include "core/io/markerset.h"
#include "core/skeleton/forward_kinematics.h"
#include "core/skeleton/skeleton.h"

namespace skeltrack::testing {

// A procedural subject: the default skeleton at 1.80 m with 41 markers placed
// like the CMU set, each rigid on its segment (offsets in the segment frame,
// origin at the segment's joint), performing a calibration motion (each joint
// in turn through its range, Herda et al. 3.1) with a slowly turning root.
struct TruthMarker {
  std::string label;
  std::string joint;
  std::string segment;
  Eigen::Vector3d offset_mm;
};

struct Subject {
  Eigen::VectorXd bone_lengths_mm;
  std::vector<TruthMarker> markers;
  std::vector<Eigen::VectorXd> dofs;  // per frame
};

inline double Bone(const SkeletonDefinition& s, const Eigen::VectorXd& lengths,
                   const char* joint) {
  return lengths(s.joint(s.FindJoint(joint)).bone);
}

inline Subject MakeSubject(const SkeletonDefinition& s, int frames_per_phase) {
  Subject subject;
  subject.bone_lengths_mm = s.DefaultBoneLengths(1800.0);
  // Not exactly anthropometric: calibration has to measure them.
  subject.bone_lengths_mm(s.joint(s.FindJoint("l_knee")).bone) += 12.0;
  subject.bone_lengths_mm(s.joint(s.FindJoint("r_elbow")).bone) -= 9.0;
  const Eigen::VectorXd& L = subject.bone_lengths_mm;
  const double thigh = Bone(s, L, "l_knee");
  const double shank = Bone(s, L, "l_ankle");
  const double upper = Bone(s, L, "l_elbow");
  const double fore = Bone(s, L, "l_wrist");
  const Eigen::Vector3d shoulder_in_torso =
      s.joint(s.FindJoint("l_shoulder")).direction_in_parent * Bone(s, L, "l_shoulder");
  auto& m = subject.markers;
  m = {{"LFWT", "pelvis", "pelvis", {80, 115, 55}},
       {"RFWT", "pelvis", "pelvis", {80, -115, 55}},
       {"LBWT", "pelvis", "pelvis", {-95, 65, 75}},
       {"RBWT", "pelvis", "pelvis", {-95, -65, 75}},
       {"C7", "neck", "torso", {-70, 0, 345}},
       {"CLAV", "neck", "torso", {70, 0, 325}},
       {"STRN", "lumbar", "torso", {100, 0, 190}},
       {"T10", "lumbar", "torso", {-95, 0, 110}},
       {"RBAC", "lumbar", "torso", {-90, -80, 250}},
       {"LFHD", "neck", "head", {85, 65, 150}},
       {"RFHD", "neck", "head", {85, -65, 150}},
       {"LBHD", "neck", "head", {-85, 65, 135}},
       {"RBHD", "neck", "head", {-85, -65, 135}}};
  for (int side = 0; side < 2; ++side) {
    const double y = side == 0 ? 1.0 : -1.0;
    const std::string p = side == 0 ? "L" : "R";
    const std::string j = side == 0 ? "l_" : "r_";
    const Eigen::Vector3d sho(shoulder_in_torso.x(), y * shoulder_in_torso.y(),
                              shoulder_in_torso.z());
    m.push_back(
        {p + "SHO", j + "shoulder", "torso", sho + Eigen::Vector3d(-5, y * 15, 50)});
    m.push_back({p + "UPA", j + "shoulder", j + "upperarm", {-35, y * 50, -150}});
    m.push_back({p + "ELB", j + "elbow", j + "upperarm", {-25, y * 40, -upper + 10}});
    m.push_back({p + "FRM", j + "elbow", j + "forearm", {20, y * 40, -130}});
    m.push_back({p + "WRA", j + "wrist", j + "forearm", {0, y * 32, -fore + 8}});
    m.push_back({p + "WRB", j + "wrist", j + "forearm", {0, -y * 30, -fore + 8}});
    m.push_back({p + "FIN", j + "wrist", j + "hand", {25, y * 10, -85}});
    m.push_back({p + "THI", j + "hip", j + "thigh", {35, y * 75, -210}});
    m.push_back({p + "KNE", j + "knee", j + "thigh", {0, y * 55, -thigh}});
    m.push_back({p + "SHN", j + "knee", j + "shank", {55, y * 30, -170}});
    m.push_back({p + "ANK", j + "ankle", j + "shank", {0, y * 40, -shank}});
    m.push_back({p + "HEE", j + "ankle", j + "foot", {-60, 0, -45}});
    m.push_back({p + "TOE", j + "ankle", j + "foot", {140, y * 5, -40}});
    m.push_back({p + "MT5", j + "ankle", j + "foot", {95, y * 40, -35}});
  }

  // The calibration motion: each joint group in turn, both sides together.
  const std::vector<std::vector<std::string>> phases = {{"l_hip", "r_hip"},
                                                        {"l_knee", "r_knee"},
                                                        {"l_ankle", "r_ankle"},
                                                        {"l_shoulder", "r_shoulder"},
                                                        {"l_elbow", "r_elbow"},
                                                        {"l_wrist", "r_wrist"},
                                                        {"lumbar"},
                                                        {"neck"}};
  const double deg = std::numbers::pi / 180.0;
  const int total = frames_per_phase * static_cast<int>(phases.size());
  for (int f = 0; f < total; ++f) {
    Eigen::VectorXd d = RestDofs(s);
    const double t = f / 100.0;
    d.head<3>() = Eigen::Vector3d(300.0 * std::sin(0.2 * t), 150.0 * t / 10.0, 980.0);
    d.segment<3>(3) = Eigen::Vector3d(0.0, 0.0, 0.5 * t);  // turning slowly
    const int phase = f / frames_per_phase;
    const double u = static_cast<double>(f % frames_per_phase) / frames_per_phase;
    const double envelope = std::sin(std::numbers::pi * u);
    for (const std::string& name : phases[phase]) {
      const JointDefinition& joint = s.joint(s.FindJoint(name));
      for (size_t k = 0; k < joint.dofs.size(); ++k) {
        const DofDefinition& dof = joint.dofs[k];
        const double wave = std::sin(2.0 * std::numbers::pi * (2.0 + 1.3 * k) * u + k);
        const double hi = std::min(dof.max_rad, 75.0 * deg);
        const double lo = std::max(dof.min_rad, -75.0 * deg);
        d(joint.first_dof + k) = envelope * (wave > 0 ? hi * wave : -lo * wave);
      }
    }
    subject.dofs.push_back(d);
  }
  return subject;
}

// Marker trajectories of the subject with Gaussian noise and random gaps.
inline MarkerTrajectories Observe(const SkeletonDefinition& s, const Subject& subject,
                                  double noise_mm, double gap_fraction, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_mm);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  MarkerTrajectories t;
  for (const TruthMarker& m : subject.markers) t.labels.push_back("sim:" + m.label);
  t.descriptions.resize(t.labels.size());
  t.frame_rate_hz = 100.0;
  t.num_frames = static_cast<int>(subject.dofs.size());
  t.positions_mm.resize(t.num_frames * t.labels.size());
  t.valid.assign(t.positions_mm.size(), 1);
  for (int f = 0; f < t.num_frames; ++f) {
    const Pose pose = ComputePose(s, subject.dofs[f], subject.bone_lengths_mm);
    for (size_t i = 0; i < subject.markers.size(); ++i) {
      const TruthMarker& m = subject.markers[i];
      const int j = s.segments()[s.FindSegment(m.segment)].joint;
      t.positions_mm[t.Index(f, i)] = pose.joint_in_world_mm[j] +
                                      pose.world_from_joint[j] * m.offset_mm +
                                      Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      if (uniform(rng) < gap_fraction) t.valid[t.Index(f, i)] = 0;
    }
  }
  return t;
}

inline MarkerSet MarkerSetOf(const Subject& subject) {
  MarkerSet set;
  for (const TruthMarker& m : subject.markers)
    set.markers.push_back({m.label, m.joint, m.segment});
  return set;
}

}  // namespace skeltrack::testing
