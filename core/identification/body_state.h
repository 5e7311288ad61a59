#pragma once

#include <Eigen/Core>
#include <limits>
#include <vector>

namespace skeltrack {

// What the marker inventory knows about one marker of the skeleton-and-marker
// model at one posture (Herda et al. 2.4; the marker model of 2.1 with the
// local offsets of 4.3.4): the joint it is attached to, the sphere of its
// marker-to-joint distance around that joint, and, where calibration
// estimated it reliably, the position its local offset gives at this posture.
struct MarkerAnchor {
  int joint = -1;    // skeleton joint index the marker is attached to
  int segment = -1;  // skeleton segment the marker sits on (occlusion exclusion)
  Eigen::Vector3d joint_in_world_mm = Eigen::Vector3d::Zero();
  double distance_mm = 0.0;         // model marker-to-joint distance, mm
  double distance_spread_mm = 0.0;  // its spread (standard deviation), mm
  // True when the local offset is reliable (calibration's spread is small);
  // then model_in_world_mm and normal_in_world come from it.
  bool offset_reliable = false;
  Eigen::Vector3d model_in_world_mm = Eigen::Vector3d::Zero();  // mm
  double offset_spread_mm = std::numeric_limits<double>::infinity();
  // Unit skin normal at the marker (away from its segment's axis), world.
  Eigen::Vector3d normal_in_world = Eigen::Vector3d::UnitZ();
  // The frame of the segment the marker sits on, at this posture (when known).
  bool has_segment_frame = false;
  Eigen::Matrix3d world_from_segment = Eigen::Matrix3d::Identity();
  Eigen::Vector3d segment_origin_in_world_mm = Eigen::Vector3d::Zero();
};

// One posture of the skeleton as the inventory sees it: per label an anchor,
// per joint its position and parent (for the segment rigidity test).
struct BodyState {
  bool valid = false;  // false before the first fit: skeleton-based steps idle
  std::vector<MarkerAnchor> anchors;               // per label
  std::vector<Eigen::Vector3d> joint_in_world_mm;  // per joint
  std::vector<int> joint_parent;                   // per joint, -1 for the root

  int NumLabels() const { return static_cast<int>(anchors.size()); }
  // True when labels a and b ride one rigid segment as the rigidity test
  // means it: attached to the same joint, or to the two ends of one bone.
  bool Related(int label_a, int label_b) const;
  // Distance between the joints of labels a and b at this posture (the bone
  // length for the two ends of one bone, 0 for one joint), mm.
  double JointDistanceMm(int label_a, int label_b) const;
};

}  // namespace skeltrack
