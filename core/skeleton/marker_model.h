#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/io/markerset.h"
#include "core/skeleton/forward_kinematics.h"
#include "core/skeleton/skeleton.h"

namespace skeltrack {

// How one marker is attached to the skeleton (Herda et al. 2.1 and 3.3 step 4):
// it is kept on a sphere of radius distance_to_joint_mm around its joint, and,
// beyond the paper (whose 4.3.4 names the sphere's weakness), it also has an
// offset in its segment's local frame, as Vicon VSK markers have.
struct MarkerAttachment {
  std::string label;
  int joint = -1;    // joint index: centre of the marker's sphere
  int segment = -1;  // segment index: frame of the local offset
  // Median marker-to-joint distance (mm) and its robust spread (1.4826 x MAD, mm).
  double distance_to_joint_mm = 0.0;
  double distance_spread_mm = 0.0;
  // Marker in the frame of skeleton.segments()[segment].joint, origin at that
  // joint (mm), and its per-axis robust spread (mm).
  Eigen::Vector3d offset_in_segment_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d offset_spread_mm = Eigen::Vector3d::Zero();
  bool has_distance = false;  // distance_to_joint_mm was estimated
  bool has_offset = false;    // offset_in_segment_mm was estimated
  int num_samples = 0;        // frames the statistics came from
};

// The marker model of one subject: every marker of its marker set.
struct MarkerModel {
  std::vector<MarkerAttachment> markers;

  int NumMarkers() const { return static_cast<int>(markers.size()); }
  // Index by label (exact, then ignoring a "subject:" prefix on either side), or -1.
  int Find(const std::string& label) const;
};

// A model from a marker set (capture-format.md 2): joint and segment names
// resolved against the skeleton; statistics not yet estimated. A marker
// without a segment gets skeleton.DefaultSegmentOfJoint(joint); one with only
// a segment is attached to the segment's joint. Throws
// InputError naming `source` (the marker set's file) and the marker.
MarkerModel MarkerModelFromMarkerSet(const SkeletonDefinition& skeleton,
                                     const MarkerSet& marker_set,
                                     const std::string& source = "markerset.toml");

// Segment frame of an attachment in a pose: the rotation and origin of the
// joint the segment moves with.
const Eigen::Matrix3d& SegmentRotation(const SkeletonDefinition& skeleton,
                                       const Pose& pose, const MarkerAttachment& marker);
const Eigen::Vector3d& SegmentOrigin(const SkeletonDefinition& skeleton, const Pose& pose,
                                     const MarkerAttachment& marker);

// Marker position in world predicted from a posture by its local offset
// (VSK-style placement), mm. CHECKs that the offset was estimated.
Eigen::Vector3d PredictMarker(const SkeletonDefinition& skeleton, const Pose& pose,
                              const MarkerAttachment& marker);

// Distance, mm, of an observed marker position from the marker's joint.
double DistanceToJointMm(const Pose& pose, const MarkerAttachment& marker,
                         const Eigen::Vector3d& marker_in_world_mm);

// The paper's distance test (Herda et al. 2.4): true when the observed
// position lies within max(num_spreads * spread, min_tolerance_mm) of the
// marker's sphere around its joint. CHECKs has_distance.
bool PassesDistanceTest(const Pose& pose, const MarkerAttachment& marker,
                        const Eigen::Vector3d& marker_in_world_mm,
                        double num_spreads = 3.0, double min_tolerance_mm = 10.0);

// Estimates an attachment's statistics (Herda et al. 3.3 step 4) from frames
// where both the posture and the marker are known: median distance to the
// joint and its robust spread, median local offset and per-axis robust
// spread. poses and marker_in_world_mm are parallel. Sets has_distance and
// has_offset (when at least one sample).
void EstimateAttachmentStatistics(const SkeletonDefinition& skeleton,
                                  const std::vector<Pose>& poses,
                                  const std::vector<Eigen::Vector3d>& marker_in_world_mm,
                                  MarkerAttachment* marker);

// JSON form for MODEL.json: [{label, joint, segment, distance_to_joint_mm, ...}].
nlohmann::json MarkerModelToJson(const SkeletonDefinition& skeleton,
                                 const MarkerModel& model);
// Inverse of MarkerModelToJson; throws InputError naming `source` and the field.
MarkerModel MarkerModelFromJson(const SkeletonDefinition& skeleton,
                                const nlohmann::json& json,
                                const std::string& source = "MODEL.json");

}  // namespace skeltrack
