#include "core/skeleton/bvh.h"

#include <fmt/format.h>
#include <glog/logging.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>
#include <sstream>

#include "core/skeleton/forward_kinematics.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace skeltrack {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr const char* kAxisNames[3] = {"X", "Y", "Z"};

// Rotation axes of a joint's three channels: its DOF axes, then the others.
std::vector<int> ChannelAxes(const JointDefinition& joint) {
  std::vector<int> axes;
  for (const DofDefinition& dof : joint.dofs) axes.push_back(dof.axis);
  for (int a = 0; a < 3; ++a) {
    if (std::find(axes.begin(), axes.end(), a) == axes.end()) axes.push_back(a);
  }
  return axes;
}

// R = Rz(a) * Rx(b) * Ry(c): returns (a, b, c) in radians, b in [-pi/2, pi/2].
Eigen::Vector3d DecomposeZxy(const Eigen::Matrix3d& r) {
  const double b = std::asin(std::clamp(r(2, 1), -1.0, 1.0));
  double a = 0.0;
  double c = 0.0;
  if (std::abs(r(2, 1)) < 1.0 - 1e-12) {
    a = std::atan2(-r(0, 1), r(1, 1));
    c = std::atan2(-r(2, 0), r(2, 2));
  } else {
    // Gimbal lock: only a + c (or a - c) is defined; put it all in a.
    a = std::atan2(r(1, 0), r(0, 0));
  }
  return Eigen::Vector3d(a, b, c);
}

void WriteOffset(std::ostream& out, const std::string& indent,
                 const Eigen::Vector3d& offset) {
  out << fmt::format("{}OFFSET {:.6f} {:.6f} {:.6f}\n", indent, offset.x(), offset.y(),
                     offset.z());
}

void WriteJoint(std::ostream& out, const SkeletonDefinition& skeleton,
                const Eigen::VectorXd& bone_lengths_mm, int j, int depth) {
  const std::string indent(2 * depth, ' ');
  const JointDefinition& joint = skeleton.joint(j);
  out << indent << (joint.parent < 0 ? "ROOT " : "JOINT ") << joint.name << "\n";
  out << indent << "{\n";
  const std::string inner = indent + "  ";
  if (joint.parent < 0) {
    WriteOffset(out, inner, Eigen::Vector3d::Zero());
    out << inner
        << "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
  } else {
    WriteOffset(out, inner, joint.direction_in_parent * bone_lengths_mm[joint.bone]);
    out << inner << "CHANNELS 3";
    for (const int axis : ChannelAxes(joint))
      out << " " << kAxisNames[axis] << "rotation";
    out << "\n";
  }
  bool has_child = false;
  for (const int child : skeleton.Children(j)) {
    WriteJoint(out, skeleton, bone_lengths_mm, child, depth + 1);
    has_child = true;
  }
  for (const EndSiteDefinition& end : skeleton.end_sites()) {
    if (end.joint != j) continue;
    out << inner << "End Site\n" << inner << "{\n";
    WriteOffset(out, inner + "  ", end.direction_in_joint * bone_lengths_mm[end.bone]);
    out << inner << "}\n";
    has_child = true;
  }
  if (!has_child) {
    out << inner << "End Site\n" << inner << "{\n";
    WriteOffset(out, inner + "  ", Eigen::Vector3d::Zero());
    out << inner << "}\n";
  }
  out << indent << "}\n";
}

// Channel values of one joint in one frame, in the order WriteJoint declares.
void AppendJointValues(const SkeletonDefinition& skeleton, int j,
                       const Eigen::VectorXd& dofs, std::vector<double>* values) {
  const JointDefinition& joint = skeleton.joint(j);
  if (joint.parent < 0) {
    for (int c = 0; c < 3; ++c) values->push_back(dofs[c]);
    const Eigen::Vector3d w = dofs.segment<3>(3);
    const Eigen::Matrix3d root =
        RotationFromRotationVector<double>(w.data()) *
        JointLocalRotation<double>(joint, dofs.data() + joint.first_dof);
    const Eigen::Vector3d zxy = DecomposeZxy(root) * kRadToDeg;
    for (int c = 0; c < 3; ++c) values->push_back(zxy[c]);
  } else {
    for (size_t k = 0; k < 3; ++k) {
      values->push_back(k < joint.dofs.size()
                            ? joint.dofs[k].sign * dofs[joint.first_dof + k] * kRadToDeg
                            : 0.0);
    }
  }
  for (const int child : skeleton.Children(j))
    AppendJointValues(skeleton, child, dofs, values);
}

// A whitespace tokenizer that knows the line of each token.
class Tokens {
 public:
  Tokens(const std::string& text, std::string source)
      : text_(text), source_(std::move(source)) {}

  bool AtEnd() {
    SkipSpace();
    return pos_ >= text_.size();
  }
  std::string Next(const std::string& what) {
    SkipSpace();
    if (pos_ >= text_.size()) Fail(what, "unexpected end of file");
    const size_t start = pos_;
    while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_])))
      ++pos_;
    return text_.substr(start, pos_ - start);
  }
  void Expect(const std::string& token) {
    const std::string got = Next(token);
    if (got != token) Fail(token, fmt::format("expected \"{}\", got \"{}\"", token, got));
  }
  double Number(const std::string& what) {
    const std::string token = Next(what);
    try {
      size_t used = 0;
      const double value = std::stod(token, &used);
      if (used != token.size() || !std::isfinite(value))
        throw std::invalid_argument(token);
      return value;
    } catch (const std::exception&) {
      Fail(what, fmt::format("\"{}\" is not a number", token));
    }
  }
  int Integer(const std::string& what) {
    const double value = Number(what);
    if (value != std::floor(value) || value < 0 || value > 1e9) {
      Fail(what, "must be a non-negative integer");
    }
    return static_cast<int>(value);
  }
  [[noreturn]] void Fail(const std::string& field, const std::string& what) const {
    throw InputError(source_, line_, field, what);
  }

 private:
  void SkipSpace() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }
  const std::string& text_;
  std::string source_;
  size_t pos_ = 0;
  int line_ = 1;
};

void ParseNode(Tokens& tokens, BvhMotion* motion, int parent, bool end_site,
               const std::string& name, int* next_channel) {
  BvhNode node;
  node.name = name;
  node.parent = parent;
  node.end_site = end_site;
  tokens.Expect("{");
  tokens.Expect("OFFSET");
  for (int c = 0; c < 3; ++c) node.offset[c] = tokens.Number("OFFSET");
  const int index = static_cast<int>(motion->nodes.size());
  if (!end_site) {
    tokens.Expect("CHANNELS");
    const int count = tokens.Integer("CHANNELS");
    if (count > 6) tokens.Fail("CHANNELS", "at most 6 channels per joint");
    for (int c = 0; c < count; ++c) {
      const std::string channel = tokens.Next("CHANNELS");
      static const char* const kValid[] = {"Xposition", "Yposition", "Zposition",
                                           "Xrotation", "Yrotation", "Zrotation"};
      if (std::find(std::begin(kValid), std::end(kValid), channel) == std::end(kValid)) {
        tokens.Fail("CHANNELS", fmt::format("unknown channel \"{}\"", channel));
      }
      node.channels.push_back(channel);
    }
    node.first_channel = *next_channel;
    *next_channel += count;
  }
  motion->nodes.push_back(node);
  while (true) {
    const std::string token = tokens.Next("}");
    if (token == "}") break;
    if (end_site) tokens.Fail("End Site", "an End Site has no children");
    if (token == "JOINT") {
      const std::string child = tokens.Next("JOINT name");
      ParseNode(tokens, motion, index, false, child, next_channel);
    } else if (token == "End") {
      tokens.Expect("Site");
      ParseNode(tokens, motion, index, true, "", next_channel);
    } else {
      tokens.Fail("HIERARCHY",
                  fmt::format("expected JOINT, End Site or }}, got \"{}\"", token));
    }
  }
}

Eigen::Matrix3d AxisRotation(char axis, double degrees) {
  const double rad = degrees / kRadToDeg;
  const int index = axis - 'X';
  return PrincipalAxisRotation<double>(index, rad);
}

}  // namespace

std::string BvhToString(const SkeletonDefinition& skeleton,
                        const Eigen::VectorXd& bone_lengths_mm,
                        const std::vector<Eigen::VectorXd>& frames_dofs,
                        double frame_time_s) {
  CHECK_EQ(bone_lengths_mm.size(), skeleton.NumBones());
  CHECK_GT(frame_time_s, 0.0);
  std::ostringstream out;
  out << "HIERARCHY\n";
  WriteJoint(out, skeleton, bone_lengths_mm, 0, 0);
  out << "MOTION\n";
  out << "Frames: " << frames_dofs.size() << "\n";
  out << fmt::format("Frame Time: {:.8f}\n", frame_time_s);
  std::vector<double> values;
  for (const Eigen::VectorXd& dofs : frames_dofs) {
    CHECK_EQ(dofs.size(), skeleton.NumDofs());
    values.clear();
    AppendJointValues(skeleton, 0, dofs, &values);
    for (size_t v = 0; v < values.size(); ++v) {
      out << (v == 0 ? "" : " ") << fmt::format("{:.6f}", values[v]);
    }
    out << "\n";
  }
  return out.str();
}

void WriteBvh(const std::filesystem::path& path, const SkeletonDefinition& skeleton,
              const Eigen::VectorXd& bone_lengths_mm,
              const std::vector<Eigen::VectorXd>& frames_dofs, double frame_time_s) {
  WriteFileAtomically(path,
                      BvhToString(skeleton, bone_lengths_mm, frames_dofs, frame_time_s));
}

int BvhMotion::NumChannels() const {
  int n = 0;
  for (const BvhNode& node : nodes) n += static_cast<int>(node.channels.size());
  return n;
}

int BvhMotion::Find(const std::string& name) const {
  for (int i = 0; i < static_cast<int>(nodes.size()); ++i) {
    if (!nodes[i].end_site && nodes[i].name == name) return i;
  }
  return -1;
}

BvhMotion ParseBvh(const std::string& text, const std::string& source) {
  Tokens tokens(text, source);
  BvhMotion motion;
  tokens.Expect("HIERARCHY");
  tokens.Expect("ROOT");
  const std::string root = tokens.Next("ROOT name");
  int next_channel = 0;
  ParseNode(tokens, &motion, -1, false, root, &next_channel);
  tokens.Expect("MOTION");
  tokens.Expect("Frames:");
  const int frames = tokens.Integer("Frames");
  tokens.Expect("Frame");
  tokens.Expect("Time:");
  motion.frame_time_s = tokens.Number("Frame Time");
  if (!(motion.frame_time_s > 0.0)) tokens.Fail("Frame Time", "must be positive");
  const int channels = motion.NumChannels();
  motion.frames.assign(frames, std::vector<double>(channels));
  for (int f = 0; f < frames; ++f) {
    for (int c = 0; c < channels; ++c) {
      motion.frames[f][c] = tokens.Number(fmt::format("frame {} channel {}", f, c));
    }
  }
  if (!tokens.AtEnd()) tokens.Fail("MOTION", "more values than Frames x channels");
  return motion;
}

BvhMotion ReadBvh(const std::filesystem::path& path) {
  return ParseBvh(ReadFileToString(path), path.string());
}

std::vector<Eigen::Vector3d> BvhNodePositions(const BvhMotion& motion, int frame) {
  CHECK_GE(frame, 0);
  CHECK_LT(frame, motion.NumFrames());
  const std::vector<double>& values = motion.frames[frame];
  std::vector<Eigen::Vector3d> positions(motion.nodes.size());
  std::vector<Eigen::Matrix3d> rotations(motion.nodes.size());
  for (size_t i = 0; i < motion.nodes.size(); ++i) {
    const BvhNode& node = motion.nodes[i];
    Eigen::Vector3d translation = node.offset;
    Eigen::Matrix3d local = Eigen::Matrix3d::Identity();
    for (size_t c = 0; c < node.channels.size(); ++c) {
      const std::string& channel = node.channels[c];
      const double value = values[node.first_channel + c];
      if (channel.substr(1) == "position") {
        translation[channel[0] - 'X'] += value;
      } else {
        local = local * AxisRotation(channel[0], value);
      }
    }
    if (node.parent < 0) {
      positions[i] = translation;
      rotations[i] = local;
    } else {
      positions[i] = positions[node.parent] + rotations[node.parent] * translation;
      rotations[i] = rotations[node.parent] * local;
    }
  }
  return positions;
}

}  // namespace skeltrack
