#include "core/identification/body_state_builder.h"

#include "core/geometry/intersection.h"

namespace skeltrack {

Eigen::Vector3d SkinNormal(const SkeletonDefinition& skeleton, const Pose& pose,
                           int segment, int joint,
                           const Eigen::Vector3d& marker_in_world_mm) {
  Eigen::Vector3d base = joint >= 0 ? pose.joint_in_world_mm[joint] : marker_in_world_mm;
  if (segment >= 0 && segment < skeleton.NumSegments()) {
    const SegmentDefinition& s = skeleton.segments()[segment];
    const Eigen::Vector3d& a = pose.Point(s.from_point);
    const Eigen::Vector3d& b = pose.Point(s.to_point);
    if (s.solid == SolidType::kSphere) {
      base = a + s.center_fraction * (b - a);
    } else if (s.solid == SolidType::kCylinder) {
      base = a + ClosestSegmentParameter(marker_in_world_mm, a, b) * (b - a);
    }
  }
  const Eigen::Vector3d n = marker_in_world_mm - base;
  const double length = n.norm();
  if (length < 1e-9) return Eigen::Vector3d::UnitZ();
  return n / length;
}

BodyState MakeBodyState(const SkeletonDefinition& skeleton, const Pose& pose,
                        const MarkerModel& marker_model,
                        const std::vector<int>& model_of_label,
                        double reliable_offset_spread_mm) {
  BodyState body;
  body.valid = true;
  body.joint_in_world_mm = pose.joint_in_world_mm;
  body.joint_parent.resize(skeleton.NumJoints());
  for (int j = 0; j < skeleton.NumJoints(); ++j)
    body.joint_parent[j] = skeleton.joint(j).parent;
  body.anchors.resize(model_of_label.size());
  for (size_t l = 0; l < model_of_label.size(); ++l) {
    const int m = model_of_label[l];
    if (m < 0 || m >= marker_model.NumMarkers()) continue;
    const MarkerAttachment& attachment = marker_model.markers[m];
    if (attachment.joint < 0 || !attachment.has_distance) continue;
    MarkerAnchor& anchor = body.anchors[l];
    anchor.joint = attachment.joint;
    anchor.segment = attachment.segment;
    anchor.joint_in_world_mm = pose.joint_in_world_mm[attachment.joint];
    anchor.distance_mm = attachment.distance_to_joint_mm;
    anchor.distance_spread_mm = attachment.distance_spread_mm;
    if (attachment.segment >= 0) {
      anchor.has_segment_frame = true;
      anchor.world_from_segment = SegmentRotation(skeleton, pose, attachment);
      anchor.segment_origin_in_world_mm = SegmentOrigin(skeleton, pose, attachment);
    }
    if (attachment.has_offset && attachment.segment >= 0) {
      anchor.offset_spread_mm = attachment.offset_spread_mm.norm();
      anchor.offset_reliable = anchor.offset_spread_mm <= reliable_offset_spread_mm;
      anchor.model_in_world_mm = PredictMarker(skeleton, pose, attachment);
      anchor.normal_in_world = SkinNormal(skeleton, pose, attachment.segment,
                                          attachment.joint, anchor.model_in_world_mm);
    }
  }
  return body;
}

}  // namespace skeltrack
