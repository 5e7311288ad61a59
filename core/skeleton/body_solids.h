#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "core/skeleton/forward_kinematics.h"
#include "core/skeleton/marker_model.h"
#include "core/skeleton/skeleton.h"

namespace skeltrack {

// Options of the body solids built from a posture (Herda et al. 2.2.3).
struct BodySolidsOptions {
  // Scale applied to every radius (the markers sit on the skin plus their own
  // radius, so the body is slightly thinner than the marker distances), (0, 2].
  double radius_scale = 0.85;
  // Smallest radius of any solid, mm, [0, 500].
  double min_radius_mm = 15.0;
  // Occlusion: hits closer than this to the marker are ignored (the marker's
  // own skin patch), mm, [0, 200].
  double marker_clearance_mm = 15.0;
  // Occlusion: also ignore every segment adjacent to the marker's own (parent
  // or child joint's segment). The marker's own segment and the segment of the
  // joint it is attached to (an elbow marker sits between upper arm and
  // forearm) are always ignored.
  bool exclude_adjacent_segments = false;

  // "" when valid, else a readable message.
  std::string Check() const;
};

// One solid in world coordinates: a capsule-like cylinder around axis a .. b
// (kCylinder) or a ball centred at a (kSphere).
struct BodySolid {
  int segment = -1;
  SolidType type = SolidType::kNone;
  Eigen::Vector3d a_in_world_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_in_world_mm = Eigen::Vector3d::Zero();
  double radius_mm = 0.0;
  bool radius_from_markers = false;  // false: anthropometric default
  // A ball holding the solid (for a cylinder: around the axis midpoint, radius
  // half the axis + radius_mm), the occlusion test's cheap exact rejection;
  // BuildBodySolids sets it. An infinite radius never rejects.
  Eigen::Vector3d bound_center_in_world_mm = Eigen::Vector3d::Zero();
  double bound_radius_mm = std::numeric_limits<double>::infinity();
};

// The solids of one posture, one per segment that declares a solid.
struct BodySolids {
  std::vector<BodySolid> solids;
  BodySolidsOptions options;
};

// Estimated standing height (mm) from bone lengths: median of length / ratio.
double EstimateHeightMm(const SkeletonDefinition& skeleton,
                        const Eigen::VectorXd& bone_lengths_mm);

// Body solids of a posture (Herda et al. 2.2.3): a cylinder per limb around
// its bone, radius the mean distance of its markers to the bone axis (their
// local offsets when estimated, else their marker-to-joint distances, as the
// paper), a sphere for the head; segments without markers get the
// anthropometric default radius (segment_ratios.toml x estimated height).
BodySolids BuildBodySolids(const SkeletonDefinition& skeleton, const Pose& pose,
                           const MarkerModel& marker_model,
                           const BodySolidsOptions& options = {});

// First solid hit by the line of sight from a marker to a camera centre.
struct OcclusionResult {
  bool occluded = false;
  int segment = -1;  // the segment whose solid blocks the view
  double t = 1.0;    // where along marker -> camera (0 .. 1) it enters
};

// Occlusion test (Herda et al. 2.2.3): the segment from marker to camera
// centre against all solids except the marker's own segment, the segment of
// its joint (and, with exclude_adjacent_segments, its neighbours).
// `marker_segment` / `marker_joint` < 0 skip the corresponding rule.
OcclusionResult FindOcclusion(const SkeletonDefinition& skeleton,
                              const BodySolids& solids,
                              const Eigen::Vector3d& marker_in_world_mm,
                              const Eigen::Vector3d& camera_center_in_world_mm,
                              int marker_segment, int marker_joint = -1);

// True when FindOcclusion finds a blocking solid (stops at the first one).
bool Occludes(const SkeletonDefinition& skeleton, const BodySolids& solids,
              const Eigen::Vector3d& marker_in_world_mm,
              const Eigen::Vector3d& camera_center_in_world_mm, int marker_segment,
              int marker_joint = -1);

}  // namespace skeltrack
