#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "core/skeleton/skeleton.h"

namespace skeltrack {

// BVH export of a fitted skeleton motion (Biovision hierarchy, as Blender and
// MotionBuilder read it). Conventions: millimetres, Z up, the subject facing
// +x at rest (import in Blender with scale 0.001 and "Z up"). Every joint has
// three rotation channels: its DOF axes in the skeleton's order, then the
// unused axes (always zero), so the channel order equals the rotation order
// of the forward kinematics and a channel value is sign * DOF in degrees. The
// root has Xposition Yposition Zposition Zrotation Xrotation Yrotation (its
// rotation decomposed as Rz * Rx * Ry). OFFSETs are the rest offsets
// (direction * bone length); each end site of the skeleton is an End Site.

// Renders a motion as BVH text. frames_dofs: one NumDofs() vector per frame
// (CHECKed); frame_time_s > 0.
std::string BvhToString(const SkeletonDefinition& skeleton,
                        const Eigen::VectorXd& bone_lengths_mm,
                        const std::vector<Eigen::VectorXd>& frames_dofs,
                        double frame_time_s);

// Writes BvhToString atomically (temp file + rename); throws InputError when
// the file cannot be written.
void WriteBvh(const std::filesystem::path& path, const SkeletonDefinition& skeleton,
              const Eigen::VectorXd& bone_lengths_mm,
              const std::vector<Eigen::VectorXd>& frames_dofs, double frame_time_s);

// One node of a parsed BVH hierarchy (a joint or an end site).
struct BvhNode {
  std::string name;  // "" for an end site
  int parent = -1;
  bool end_site = false;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::vector<std::string> channels;  // e.g. "Xposition", "Zrotation"
  int first_channel = 0;              // index of channels[0] in a frame's values
};

// A parsed BVH file: hierarchy in file order (parents first) and motion.
struct BvhMotion {
  std::vector<BvhNode> nodes;
  double frame_time_s = 0.0;
  std::vector<std::vector<double>> frames;  // NumChannels() values per frame

  int NumChannels() const;
  int NumFrames() const { return static_cast<int>(frames.size()); }
  // Index of the joint named `name`, or -1.
  int Find(const std::string& name) const;
};

// Parses BVH text; throws InputError naming `source`, the line and what was
// expected.
BvhMotion ParseBvh(const std::string& text, const std::string& source = "bvh");
// Reads and parses a BVH file.
BvhMotion ReadBvh(const std::filesystem::path& path);

// World positions of every node (joints and end sites) in a frame, by the
// BVH rules: node_in_world = parent_in_world + world_from_parent * offset
// (+ position channels), world_from_node = world_from_parent * R(channels in
// order). Independent of SkeletonDefinition, so it checks the export.
std::vector<Eigen::Vector3d> BvhNodePositions(const BvhMotion& motion, int frame);

}  // namespace skeltrack
