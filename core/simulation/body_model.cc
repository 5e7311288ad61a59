#include "core/simulation/body_model.h"

#include <algorithm>
#include <cctype>

namespace skeltrack {
namespace {

enum Joint {
  kPelvis,
  kLumbar,
  kNeck,
  kLShoulder,
  kRShoulder,
  kLElbow,
  kRElbow,
  kLWrist,
  kRWrist,
  kLHip,
  kRHip,
  kLKnee,
  kRKnee,
  kLAnkle,
  kRAnkle,
};

bool IsHeadMarker(const MarkerDefinition& def, const std::string& label) {
  if (def.segment == "head") return true;
  std::string upper = StripSubjectPrefix(label);
  for (char& c : upper)
    c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (upper.find("HEAD") != std::string::npos) return true;
  return upper.size() >= 3 && upper.size() <= 5 && upper.substr(upper.size() - 2) == "HD";
}

}  // namespace

const std::array<const char*, kNumBodyJoints> kBodyJointNames = {
    "pelvis",  "lumbar",  "neck",    "l_shoulder", "r_shoulder",
    "l_elbow", "r_elbow", "l_wrist", "r_wrist",    "l_hip",
    "r_hip",   "l_knee",  "r_knee",  "l_ankle",    "r_ankle"};

int BodyJointIndex(const std::string& name) {
  for (int j = 0; j < kNumBodyJoints; ++j) {
    if (name == kBodyJointNames[j]) return j;
  }
  return -1;
}

void JointStream::Resize(int frames) {
  num_frames = frames;
  joints_mm.assign(static_cast<size_t>(frames) * kNumBodyJoints, Eigen::Vector3d::Zero());
  joint_valid.assign(static_cast<size_t>(frames) * kNumBodyJoints, 0);
  head_center_mm.assign(frames, Eigen::Vector3d::Zero());
  head_valid.assign(frames, 0);
}

JointStream EstimateJointStream(const MarkerTrajectories& trajectories,
                                const MarkerSet& marker_set,
                                const Eigen::Vector3d& up_in_world) {
  const Eigen::Vector3d up = up_in_world.normalized();
  const int num_markers = trajectories.NumMarkers();
  std::vector<int> joint_of(num_markers, -1);
  std::vector<uint8_t> head_of(num_markers, 0);
  for (int m = 0; m < num_markers; ++m) {
    const int d = marker_set.Find(trajectories.labels[m]);
    if (d < 0) continue;
    joint_of[m] = BodyJointIndex(marker_set.markers[d].joint);
    head_of[m] = IsHeadMarker(marker_set.markers[d], trajectories.labels[m]) ? 1 : 0;
  }
  JointStream stream;
  stream.Resize(trajectories.num_frames);
  struct Pair {
    int left, right;
    double medial_mm;
  };
  // Typical distance from a lateral skin marker to the joint centre (mm).
  const Pair pairs[] = {{kLKnee, kRKnee, 45.0},
                        {kLAnkle, kRAnkle, 35.0},
                        {kLElbow, kRElbow, 30.0},
                        {kLWrist, kRWrist, 20.0}};
  for (int f = 0; f < trajectories.num_frames; ++f) {
    std::array<Eigen::Vector3d, kNumBodyJoints> sum;
    std::array<int, kNumBodyJoints> count{};
    std::array<Eigen::Vector3d, kNumBodyJoints> head_sum;
    std::array<int, kNumBodyJoints> head_count{};
    sum.fill(Eigen::Vector3d::Zero());
    head_sum.fill(Eigen::Vector3d::Zero());
    Eigen::Vector3d head = Eigen::Vector3d::Zero();
    int num_head = 0;
    for (int m = 0; m < num_markers; ++m) {
      if (!trajectories.Valid(f, m)) continue;
      const Eigen::Vector3d& p = trajectories.Position(f, m);
      if (head_of[m]) {
        head += p;
        ++num_head;
        if (joint_of[m] >= 0) {
          head_sum[joint_of[m]] += p;
          ++head_count[joint_of[m]];
        }
      } else if (joint_of[m] >= 0) {
        sum[joint_of[m]] += p;
        ++count[joint_of[m]];
      }
    }
    std::array<Eigen::Vector3d, kNumBodyJoints> j;
    std::array<bool, kNumBodyJoints> ok{};
    for (int k = 0; k < kNumBodyJoints; ++k) {
      if (count[k] > 0) {
        j[k] = sum[k] / count[k];
        ok[k] = true;
      } else if (head_count[k] > 0) {
        // Head markers stand in for their joint only when nothing else does.
        j[k] = head_sum[k] / head_count[k] - 120.0 * up;
        ok[k] = true;
      }
    }
    for (const Pair& pair : pairs) {
      if (!ok[pair.left] || !ok[pair.right]) continue;
      const Eigen::Vector3d d = j[pair.right] - j[pair.left];
      const double dist = d.norm();
      if (dist < 1e-6) continue;
      const double shift = std::min(pair.medial_mm, 0.3 * dist);
      j[pair.left] += shift * d / dist;
      j[pair.right] -= shift * d / dist;
    }
    for (int k : {kLShoulder, kRShoulder}) {
      if (ok[k]) j[k] -= 40.0 * up;
    }
    // Joints without markers, from their neighbours.
    if (!ok[kPelvis] && ok[kLHip] && ok[kRHip]) {
      j[kPelvis] = 0.5 * (j[kLHip] + j[kRHip]) + 60.0 * up;
      ok[kPelvis] = true;
    }
    if (!ok[kNeck] && ok[kLShoulder] && ok[kRShoulder]) {
      j[kNeck] = 0.5 * (j[kLShoulder] + j[kRShoulder]) + 40.0 * up;
      ok[kNeck] = true;
    }
    if (!ok[kLumbar] && ok[kPelvis] && ok[kNeck]) {
      j[kLumbar] = j[kPelvis] + 0.4 * (j[kNeck] - j[kPelvis]);
      ok[kLumbar] = true;
    }
    for (auto [hip, other, knee] : {std::array<int, 3>{kLHip, kRHip, kLKnee},
                                    std::array<int, 3>{kRHip, kLHip, kRKnee}}) {
      if (ok[hip] || !ok[kPelvis]) continue;
      if (ok[knee]) {
        j[hip] = j[kPelvis] + 0.22 * (j[knee] - j[kPelvis]);
        ok[hip] = true;
      } else if (ok[other]) {
        j[hip] = 2.0 * j[kPelvis] - j[other];
        ok[hip] = true;
      }
    }
    for (auto [shoulder, other, elbow] :
         {std::array<int, 3>{kLShoulder, kRShoulder, kLElbow},
          std::array<int, 3>{kRShoulder, kLShoulder, kRElbow}}) {
      if (ok[shoulder] || !ok[kNeck]) continue;
      if (ok[other]) {
        j[shoulder] = 2.0 * j[kNeck] - j[other] - 80.0 * up;
        ok[shoulder] = true;
      } else if (ok[elbow]) {
        j[shoulder] = j[kNeck] + 0.35 * (j[elbow] - j[kNeck]);
        ok[shoulder] = true;
      }
    }
    for (int k = 0; k < kNumBodyJoints; ++k) {
      const size_t i = static_cast<size_t>(f) * kNumBodyJoints + k;
      stream.joints_mm[i] = ok[k] ? j[k] : Eigen::Vector3d::Zero();
      stream.joint_valid[i] = ok[k] ? 1 : 0;
    }
    if (num_head > 0) {
      stream.head_center_mm[f] = head / num_head;
      stream.head_valid[f] = 1;
    } else if (ok[kNeck]) {
      const Eigen::Vector3d spine =
          ok[kLumbar] ? (j[kNeck] - j[kLumbar]).normalized() : up;
      stream.head_center_mm[f] = j[kNeck] + 150.0 * spine;
      stream.head_valid[f] = 1;
    }
  }
  return stream;
}

std::vector<OccluderPart> DefaultOccluderParts(double radius_scale) {
  // Radii of an average adult's body parts around their bones (mm): torso
  // half-depth, flank, head, limb girths / 2pi, slightly inside the skin so
  // that a marker on the skin lies outside its own part.
  std::vector<OccluderPart> parts = {
      {"pelvis", kPelvis, kLumbar, 115.0},
      {"torso", kLumbar, kNeck, 115.0},
      {"l_flank", kLHip, kLShoulder, 60.0},
      {"r_flank", kRHip, kRShoulder, 60.0},
      {"head", -1, -1, 90.0},
      {"l_upperarm", kLShoulder, kLElbow, 42.0},
      {"r_upperarm", kRShoulder, kRElbow, 42.0},
      {"l_forearm", kLElbow, kLWrist, 33.0},
      {"r_forearm", kRElbow, kRWrist, 33.0},
      {"l_thigh", kLHip, kLKnee, 68.0},
      {"r_thigh", kRHip, kRKnee, 68.0},
      {"l_shank", kLKnee, kLAnkle, 47.0},
      {"r_shank", kRKnee, kRAnkle, 47.0},
  };
  for (OccluderPart& part : parts) part.radius_mm *= radius_scale;
  return parts;
}

void BuildOccluders(const std::vector<OccluderPart>& parts, const JointStream& joints,
                    int frame, std::vector<OccluderCapsule>* solids) {
  solids->clear();
  for (size_t i = 0; i < parts.size(); ++i) {
    const OccluderPart& part = parts[i];
    OccluderCapsule solid;
    solid.radius_mm = part.radius_mm;
    solid.part = static_cast<int>(i);
    if (part.joint_a < 0) {
      if (!joints.head_valid[frame]) continue;
      solid.a_mm = solid.b_mm = joints.head_center_mm[frame];
    } else {
      if (!joints.Valid(frame, part.joint_a) || !joints.Valid(frame, part.joint_b))
        continue;
      solid.a_mm = joints.Joint(frame, part.joint_a);
      solid.b_mm = joints.Joint(frame, part.joint_b);
    }
    solids->push_back(solid);
  }
}

}  // namespace skeltrack
