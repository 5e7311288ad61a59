#include "core/skeleton/body_solids.h"

#include <fmt/format.h>
#include <glog/logging.h>

#include <algorithm>
#include <cmath>

#include "core/geometry/intersection.h"

namespace skeltrack {
namespace {

double Median(std::vector<double> values) {
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  return values[mid];
}

// Segments adjacent to `segment`: those moving with the parent joint or a
// child joint of the segment's joint.
bool Adjacent(const SkeletonDefinition& skeleton, int segment, int other) {
  const int joint = skeleton.segments()[segment].joint;
  const int other_joint = skeleton.segments()[other].joint;
  return skeleton.joint(joint).parent == other_joint ||
         skeleton.joint(other_joint).parent == joint;
}

}  // namespace

std::string BodySolidsOptions::Check() const {
  if (!(radius_scale > 0.0 && radius_scale <= 2.0)) {
    return fmt::format("radius_scale = {} is outside (0, 2]", radius_scale);
  }
  if (!(min_radius_mm >= 0.0 && min_radius_mm <= 500.0)) {
    return fmt::format("min_radius_mm = {} is outside [0, 500] mm", min_radius_mm);
  }
  if (!(marker_clearance_mm >= 0.0 && marker_clearance_mm <= 200.0)) {
    return fmt::format("marker_clearance_mm = {} is outside [0, 200] mm",
                       marker_clearance_mm);
  }
  return "";
}

double EstimateHeightMm(const SkeletonDefinition& skeleton,
                        const Eigen::VectorXd& bone_lengths_mm) {
  CHECK_EQ(bone_lengths_mm.size(), skeleton.NumBones());
  std::vector<double> heights;
  for (int b = 0; b < skeleton.NumBones(); ++b) {
    if (skeleton.bones()[b].height_ratio > 0.0 && bone_lengths_mm[b] > 0.0) {
      heights.push_back(bone_lengths_mm[b] / skeleton.bones()[b].height_ratio);
    }
  }
  return heights.empty() ? skeleton.default_height_mm() : Median(heights);
}

BodySolids BuildBodySolids(const SkeletonDefinition& skeleton, const Pose& pose,
                           const MarkerModel& marker_model,
                           const BodySolidsOptions& options) {
  CHECK_EQ(options.Check(), "");
  // The pose's own bone lengths give the subject's height for default radii.
  Eigen::VectorXd lengths(skeleton.NumBones());
  for (int b = 0; b < skeleton.NumBones(); ++b) {
    const BoneDefinition& bone = skeleton.bones()[b];
    const Eigen::Vector3d& start = pose.joint_in_world_mm[bone.parent_joint];
    const Eigen::Vector3d& end = bone.child_joint >= 0
                                     ? pose.joint_in_world_mm[bone.child_joint]
                                     : pose.end_site_in_world_mm[bone.end_site];
    lengths[b] = (end - start).norm();
  }
  const double height_mm = EstimateHeightMm(skeleton, lengths);

  BodySolids out;
  out.options = options;
  for (int s = 0; s < skeleton.NumSegments(); ++s) {
    const SegmentDefinition& segment = skeleton.segments()[s];
    if (segment.solid == SolidType::kNone) continue;
    BodySolid solid;
    solid.segment = s;
    solid.type = segment.solid;
    const Eigen::Vector3d& from = pose.Point(segment.from_point);
    const Eigen::Vector3d& to = pose.Point(segment.to_point);
    if (segment.solid == SolidType::kSphere) {
      solid.a_in_world_mm = from + segment.center_fraction * (to - from);
      solid.b_in_world_mm = solid.a_in_world_mm;
    } else {
      solid.a_in_world_mm = from;
      solid.b_in_world_mm = to;
    }
    // Radius from the segment's markers: distance of their local-offset
    // placement to the axis (or centre); else their marker-to-joint distance.
    double sum = 0.0;
    int count = 0;
    for (const MarkerAttachment& marker : marker_model.markers) {
      if (marker.segment != s) continue;
      if (marker.has_offset) {
        const Eigen::Vector3d p = PredictMarker(skeleton, pose, marker);
        sum += segment.solid == SolidType::kSphere
                   ? (p - solid.a_in_world_mm).norm()
                   : PointSegmentDistanceMm(p, solid.a_in_world_mm, solid.b_in_world_mm);
        ++count;
      } else if (marker.has_distance) {
        sum += marker.distance_to_joint_mm;
        ++count;
      }
    }
    if (count > 0) {
      solid.radius_mm = sum / count;
      solid.radius_from_markers = true;
    } else {
      solid.radius_mm = segment.default_radius_ratio * height_mm;
    }
    solid.radius_mm =
        std::max(options.radius_scale * solid.radius_mm, options.min_radius_mm);
    solid.bound_center_in_world_mm = 0.5 * (solid.a_in_world_mm + solid.b_in_world_mm);
    solid.bound_radius_mm =
        0.5 * (solid.b_in_world_mm - solid.a_in_world_mm).norm() + solid.radius_mm;
    out.solids.push_back(solid);
  }
  return out;
}

namespace {

// The solids the line of sight from a marker to a camera centre crosses
// (FindOcclusion's rules); the first one along the line, or with
// `first_found`, the first one tested (enough to know it is occluded).
OcclusionResult TraceOcclusion(const SkeletonDefinition& skeleton,
                               const BodySolids& solids,
                               const Eigen::Vector3d& marker_in_world_mm,
                               const Eigen::Vector3d& camera_center_in_world_mm,
                               int marker_segment, int marker_joint, bool first_found) {
  OcclusionResult result;
  const Eigen::Vector3d to_camera = camera_center_in_world_mm - marker_in_world_mm;
  const double length = to_camera.norm();
  if (length <= solids.options.marker_clearance_mm) return result;
  // Start the line of sight just off the marker's own skin patch.
  const double t0 = solids.options.marker_clearance_mm / length;
  const Eigen::Vector3d start = marker_in_world_mm + t0 * to_camera;
  const Eigen::Vector3d sight = camera_center_in_world_mm - start;
  const double inverse_sight_sq = 1.0 / sight.squaredNorm();
  const int joint_segment =
      marker_joint >= 0 ? skeleton.DefaultSegmentOfJoint(marker_joint) : -1;
  for (const BodySolid& solid : solids.solids) {
    if (solid.segment == marker_segment || solid.segment == joint_segment) continue;
    if (solids.options.exclude_adjacent_segments && marker_segment >= 0 &&
        Adjacent(skeleton, marker_segment, solid.segment)) {
      continue;
    }
    if (solid.type != SolidType::kSphere && std::isfinite(solid.bound_radius_mm)) {
      // A line of sight missing the solid's bounding ball misses the solid
      // (a cheap exact rejection before the capsule test).
      const Eigen::Vector3d to_middle = solid.bound_center_in_world_mm - start;
      const double t = std::clamp(to_middle.dot(sight) * inverse_sight_sq, 0.0, 1.0);
      const double bound_mm = solid.bound_radius_mm * (1.0 + 1e-9) + 1e-9;
      if ((t * sight - to_middle).squaredNorm() > bound_mm * bound_mm) continue;
    }
    SegmentHit hit;
    if (solid.type == SolidType::kSphere) {
      hit = IntersectSegmentSphere(start, camera_center_in_world_mm, solid.a_in_world_mm,
                                   solid.radius_mm);
    } else {
      hit = IntersectSegmentCylinder(start, camera_center_in_world_mm,
                                     solid.a_in_world_mm, solid.b_in_world_mm,
                                     solid.radius_mm, CylinderCaps::kRound);
    }
    if (!hit.hit) continue;
    const double t = t0 + (1.0 - t0) * hit.t_enter;
    if (!result.occluded || t < result.t) {
      result.occluded = true;
      result.segment = solid.segment;
      result.t = t;
    }
    if (first_found) break;
  }
  return result;
}

}  // namespace

OcclusionResult FindOcclusion(const SkeletonDefinition& skeleton,
                              const BodySolids& solids,
                              const Eigen::Vector3d& marker_in_world_mm,
                              const Eigen::Vector3d& camera_center_in_world_mm,
                              int marker_segment, int marker_joint) {
  return TraceOcclusion(skeleton, solids, marker_in_world_mm, camera_center_in_world_mm,
                        marker_segment, marker_joint, /*first_found=*/false);
}

bool Occludes(const SkeletonDefinition& skeleton, const BodySolids& solids,
              const Eigen::Vector3d& marker_in_world_mm,
              const Eigen::Vector3d& camera_center_in_world_mm, int marker_segment,
              int marker_joint) {
  return TraceOcclusion(skeleton, solids, marker_in_world_mm, camera_center_in_world_mm,
                        marker_segment, marker_joint, /*first_found=*/true)
      .occluded;
}

}  // namespace skeltrack
