#include "core/simulation/procedural_subject.h"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "core/simulation/random.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "core/util/resources.h"

namespace skeltrack {
namespace {

// The default skeleton's height, for which the marker offsets are written.
constexpr double kTemplateHeightMm = 1750.0;

}  // namespace

std::vector<SubjectMarker> LoadSubjectMarkers(const std::filesystem::path& path,
                                              const SkeletonDefinition& skeleton) {
  const std::string file = path.string();
  toml::table root;
  try {
    root = toml::parse(ReadFileToString(path), file);
  } catch (const toml::parse_error& e) {
    throw InputError(file, static_cast<int>(e.source().begin.line), "",
                     std::string(e.description()));
  }
  const toml::table* markers = root["markers"].as_table();
  if (markers == nullptr) throw InputError(file, 0, "markers", "missing [markers] table");
  struct Entry {
    int line;
    SubjectMarker marker;
  };
  std::vector<Entry> entries;
  for (const auto& [key, node] : *markers) {
    const int line = static_cast<int>(node.source().begin.line);
    const std::string label(key.str());
    const toml::table* t = node.as_table();
    if (t == nullptr) {
      throw InputError(file, line, label, "expected { joint, segment, offset }");
    }
    SubjectMarker m;
    m.label = label;
    const std::optional<std::string> joint = (*t)["joint"].value<std::string>();
    const std::optional<std::string> segment = (*t)["segment"].value<std::string>();
    if (!joint) throw InputError(file, line, label + ".joint", "missing joint");
    if (!segment) throw InputError(file, line, label + ".segment", "missing segment");
    m.joint = *joint;
    m.segment = *segment;
    m.joint_index = skeleton.FindJoint(m.joint);
    m.segment_index = skeleton.FindSegment(m.segment);
    if (m.joint_index < 0) {
      throw InputError(file, line, label + ".joint",
                       fmt::format("unknown joint '{}'", m.joint));
    }
    if (m.segment_index < 0) {
      throw InputError(file, line, label + ".segment",
                       fmt::format("unknown segment '{}'", m.segment));
    }
    const int segment_joint = skeleton.segments()[m.segment_index].joint;
    if (m.joint_index != segment_joint &&
        skeleton.joint(m.joint_index).parent != segment_joint) {
      throw InputError(file, line, label + ".segment",
                       fmt::format("joint '{}' does not move rigidly with segment '{}'",
                                   m.joint, m.segment));
    }
    const toml::array* offset = (*t)["offset"].as_array();
    if (offset == nullptr || offset->size() != 3) {
      throw InputError(file, line, label + ".offset",
                       "expected offset = [x, y, z] in mm");
    }
    for (int a = 0; a < 3; ++a) {
      const std::optional<double> v = (*offset)[a].value<double>();
      if (!v || !std::isfinite(*v)) {
        throw InputError(file, line, label + ".offset", "offset entries must be numbers");
      }
      m.offset_mm[a] = *v;
    }
    entries.push_back({line, m});
  }
  std::stable_sort(entries.begin(), entries.end(),
                   [](const Entry& a, const Entry& b) { return a.line < b.line; });
  std::vector<SubjectMarker> out;
  for (Entry& e : entries) out.push_back(std::move(e.marker));
  if (out.empty()) throw InputError(file, 0, "markers", "no markers");
  return out;
}

const OptionRegistry<SubjectOptions>& SubjectOptions::Registry() {
  using O = SubjectOptions;
  static const OptionRegistry<SubjectOptions> registry{{
      {"subject-height", "standing height of the procedural subject", "mm", &O::height_mm,
       1000.0, 2500.0},
      {"bone-length-variation", "relative per-bone length variation (std. deviation)", "",
       &O::bone_length_variation, 0.0, 0.2},
      {"marker-placement-noise", "marker placement noise around the template (std.)",
       "mm", &O::marker_placement_noise_mm, 0.0, 50.0},
      {"skin-wobble", "amplitude of skin-motion wobble of markers", "mm",
       &O::skin_wobble_mm, 0.0, 50.0},
      {"subject-seed", "seed of the subject's variation", "", &O::seed, 0, 2147483647.0},
  }};
  return registry;
}

std::string SubjectOptions::Check() const { return Registry().Check(*this); }

MarkerSet ProceduralSubject::ToMarkerSet() const {
  MarkerSet set;
  for (const SubjectMarker& m : markers)
    set.markers.push_back({m.label, m.joint, m.segment});
  return set;
}

ProceduralSubject MakeProceduralSubject(const SubjectOptions& options,
                                        const SkeletonDefinition& skeleton,
                                        const std::vector<SubjectMarker>& markers) {
  const std::string error = options.Check();
  if (!error.empty()) throw std::invalid_argument("subject options: " + error);
  ProceduralSubject subject;
  subject.skeleton = &skeleton;
  subject.options = options;
  SimRandom random(static_cast<uint64_t>(options.seed), 0x5b);
  subject.bone_lengths_mm = skeleton.DefaultBoneLengths(options.height_mm);
  // Left and right bones share one variation, as people are near-symmetric.
  std::vector<double> factor(skeleton.NumBones(), 1.0);
  for (int b = 0; b < skeleton.NumBones(); ++b) {
    const std::string& key = skeleton.bones()[b].ratio_key;
    int same = -1;
    for (int k = 0; k < b; ++k) {
      if (skeleton.bones()[k].ratio_key == key) same = k;
    }
    factor[b] = same >= 0 ? factor[same]
                          : 1.0 + options.bone_length_variation *
                                      std::clamp(random.Normal(), -2.5, 2.5);
    subject.bone_lengths_mm[b] *= factor[b];
  }
  const double scale = options.height_mm / kTemplateHeightMm;
  for (SubjectMarker m : markers) {
    m.offset_mm *= scale;
    for (int a = 0; a < 3; ++a)
      m.offset_mm[a] += random.Normal(0.0, options.marker_placement_noise_mm);
    subject.markers.push_back(m);
  }
  return subject;
}

ProceduralSubject MakeDefaultSubject(const SubjectOptions& options) {
  const SkeletonDefinition& skeleton = DefaultSkeleton();
  static const std::vector<SubjectMarker> markers =
      LoadSubjectMarkers(ResourcePath("subject/default_markerset.toml"), skeleton);
  return MakeProceduralSubject(options, skeleton, markers);
}

SubjectMotion AnimateSubject(const ProceduralSubject& subject,
                             const std::vector<Eigen::VectorXd>& dofs_per_frame,
                             double frame_rate_hz) {
  const SkeletonDefinition& skeleton = *subject.skeleton;
  const int num_frames = static_cast<int>(dofs_per_frame.size());
  const int num_markers = static_cast<int>(subject.markers.size());
  SubjectMotion motion;
  MarkerTrajectories& out = motion.markers;
  for (const SubjectMarker& m : subject.markers) {
    out.labels.push_back(m.label);
    out.descriptions.emplace_back();
  }
  out.frame_rate_hz = frame_rate_hz;
  out.first_frame = 0;
  out.num_frames = num_frames;
  const size_t n = static_cast<size_t>(num_frames) * num_markers;
  out.positions_mm.assign(n, Eigen::Vector3d::Zero());
  out.valid.assign(n, 1);
  out.residuals.assign(n, 0.0f);
  out.camera_masks.assign(n, 0);
  motion.joints.Resize(num_frames);
  motion.poses.reserve(num_frames);

  // Wobble: per marker and axis a sum of two sines at 1-3 Hz, random phases.
  struct Wobble {
    double frequency_hz[3][2];
    double phase[3][2];
  };
  std::vector<Wobble> wobble(num_markers);
  SimRandom random(static_cast<uint64_t>(subject.options.seed), 0x3b);
  for (Wobble& w : wobble) {
    for (int a = 0; a < 3; ++a) {
      for (int k = 0; k < 2; ++k) {
        w.frequency_hz[a][k] = random.Uniform(1.0, 3.0);
        w.phase[a][k] = random.Uniform(0.0, 2.0 * M_PI);
      }
    }
  }
  const double amplitude = subject.options.skin_wobble_mm / std::sqrt(2.0);
  std::array<int, kNumBodyJoints> body_joint;
  for (int j = 0; j < kNumBodyJoints; ++j)
    body_joint[j] = skeleton.FindJoint(kBodyJointNames[j]);
  const int head = skeleton.FindSegment("head");

  for (int f = 0; f < num_frames; ++f) {
    Pose pose = ComputePose(skeleton, dofs_per_frame[f], subject.bone_lengths_mm);
    const double t = f / frame_rate_hz;
    for (int m = 0; m < num_markers; ++m) {
      const SubjectMarker& marker = subject.markers[m];
      const int segment_joint = skeleton.segments()[marker.segment_index].joint;
      Eigen::Vector3d offset = marker.offset_mm;
      if (amplitude > 0.0) {
        for (int a = 0; a < 3; ++a) {
          for (int k = 0; k < 2; ++k) {
            offset[a] +=
                amplitude * std::sin(2.0 * M_PI * wobble[m].frequency_hz[a][k] * t +
                                     wobble[m].phase[a][k]);
          }
        }
      }
      out.positions_mm[out.Index(f, m)] = pose.joint_in_world_mm[marker.joint_index] +
                                          pose.world_from_joint[segment_joint] * offset;
    }
    for (int j = 0; j < kNumBodyJoints; ++j) {
      const size_t i = static_cast<size_t>(f) * kNumBodyJoints + j;
      if (body_joint[j] < 0) continue;
      motion.joints.joints_mm[i] = pose.joint_in_world_mm[body_joint[j]];
      motion.joints.joint_valid[i] = 1;
    }
    if (head >= 0) {
      const SegmentDefinition& s = skeleton.segments()[head];
      motion.joints.head_center_mm[f] =
          pose.Point(s.from_point) +
          s.center_fraction * (pose.Point(s.to_point) - pose.Point(s.from_point));
      motion.joints.head_valid[f] = 1;
    }
    motion.poses.push_back(std::move(pose));
  }
  return motion;
}

void WriteSubjectTruth(const std::filesystem::path& truth_dir,
                       const ProceduralSubject& subject, const SubjectMotion& motion,
                       const std::string& motion_name) {
  const SkeletonDefinition& skeleton = *subject.skeleton;
  nlohmann::json json;
  json["format"] = "skeltrack-subject-truth";
  json["version"] = 1;
  json["skeleton"] = skeleton.name();
  json["motion"] = motion_name;
  json["height_mm"] = subject.options.height_mm;
  json["frame_rate_hz"] = motion.markers.frame_rate_hz;
  json["num_frames"] = motion.markers.num_frames;
  json["joint_centres_file"] = "joints.csv";
  nlohmann::json bones = nlohmann::json::array();
  for (int b = 0; b < skeleton.NumBones(); ++b) {
    const BoneDefinition& bone = skeleton.bones()[b];
    nlohmann::json entry;
    entry["name"] = bone.name;
    entry["parent_joint"] = skeleton.joint(bone.parent_joint).name;
    if (bone.child_joint >= 0) {
      entry["child_joint"] = skeleton.joint(bone.child_joint).name;
    } else {
      entry["end_site"] = skeleton.end_sites()[bone.end_site].name;
    }
    entry["length_mm"] = subject.bone_lengths_mm[b];
    bones.push_back(entry);
  }
  json["bones"] = bones;
  nlohmann::json joints = nlohmann::json::array();
  for (int j = 0; j < skeleton.NumJoints(); ++j) {
    const JointDefinition& joint = skeleton.joint(j);
    nlohmann::json entry;
    entry["name"] = joint.name;
    entry["parent"] = joint.parent >= 0 ? skeleton.joint(joint.parent).name : "";
    if (joint.bone >= 0) {
      const Eigen::Vector3d offset =
          joint.direction_in_parent * subject.bone_lengths_mm[joint.bone];
      entry["offset_in_parent_mm"] = {offset.x(), offset.y(), offset.z()};
    }
    joints.push_back(entry);
  }
  json["joints"] = joints;
  nlohmann::json markers = nlohmann::json::array();
  for (const SubjectMarker& m : subject.markers) {
    const int segment_joint = skeleton.segments()[m.segment_index].joint;
    // The marker in its segment's frame, from the segment's origin (the joint
    // it moves with): rest offset of the attachment joint plus the offset.
    Eigen::Vector3d from_segment_origin = m.offset_mm;
    if (m.joint_index != segment_joint) {
      const JointDefinition& joint = skeleton.joint(m.joint_index);
      from_segment_origin +=
          joint.direction_in_parent * subject.bone_lengths_mm[joint.bone];
    }
    nlohmann::json entry;
    entry["label"] = m.label;
    entry["joint"] = m.joint;
    entry["segment"] = m.segment;
    entry["offset_from_joint_in_segment_mm"] = {m.offset_mm.x(), m.offset_mm.y(),
                                                m.offset_mm.z()};
    entry["offset_from_segment_origin_mm"] = {
        from_segment_origin.x(), from_segment_origin.y(), from_segment_origin.z()};
    entry["distance_to_joint_mm"] = m.offset_mm.norm();
    markers.push_back(entry);
  }
  json["markers"] = markers;
  json["skin_wobble_mm"] = subject.options.skin_wobble_mm;
  json["marker_placement_noise_mm"] = subject.options.marker_placement_noise_mm;
  WriteFileAtomically(truth_dir / "subject.json", json.dump(2) + "\n");
  WriteFileAtomically(truth_dir / "joints.csv", [&](std::ostream& os) {
    os << "frame,joint,x,y,z\n";
    std::string line;
    for (size_t f = 0; f < motion.poses.size(); ++f) {
      for (int j = 0; j < skeleton.NumJoints(); ++j) {
        const Eigen::Vector3d& p = motion.poses[f].joint_in_world_mm[j];
        line.clear();
        fmt::format_to(std::back_inserter(line), "{},{},{:.3f},{:.3f},{:.3f}\n", f,
                       skeleton.joint(j).name, p.x(), p.y(), p.z());
        os << line;
      }
    }
  });
}

}  // namespace skeltrack
