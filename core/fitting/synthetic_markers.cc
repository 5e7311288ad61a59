#include "core/fitting/synthetic_markers.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <numbers>
#include <random>

#include "core/skeleton/forward_kinematics.h"

namespace skeltrack {

MarkerModel SyntheticMarkerModel(const SkeletonDefinition& skeleton,
                                 const Eigen::VectorXd& bone_lengths_mm, int num_markers,
                                 uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Pose rest = ComputePose(skeleton, RestDofs(skeleton), bone_lengths_mm);
  std::vector<int> segments;
  for (int s = 0; s < skeleton.NumSegments(); ++s) {
    if (skeleton.segments()[s].solid != SolidType::kNone) segments.push_back(s);
  }
  MarkerModel model;
  for (int m = 0; m < num_markers; ++m) {
    const int s = segments[m % segments.size()];
    const SegmentDefinition& segment = skeleton.segments()[s];
    MarkerAttachment marker;
    marker.label = fmt::format("M{:02d}_{}", m, segment.name);
    marker.segment = s;
    marker.joint = segment.joint;
    // Along the segment's axis (rest pose, frame = world) and around it.
    const Eigen::Vector3d from = rest.Point(segment.from_point);
    const Eigen::Vector3d to = rest.Point(segment.to_point);
    const Eigen::Vector3d origin = rest.joint_in_world_mm[segment.joint];
    const Eigen::Vector3d along = from + unit(rng) * (to - from);
    const double angle = 2.0 * std::numbers::pi * unit(rng);
    Eigen::Vector3d axis = to - from;
    axis = axis.norm() > 1e-9 ? axis.normalized() : Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d ortho = axis.unitOrthogonal();
    const Eigen::Vector3d radial = Eigen::AngleAxisd(angle, axis) * ortho;
    const double radius = 40.0 + 50.0 * unit(rng);
    marker.offset_in_segment_mm = along + radius * radial - origin;
    marker.has_offset = true;
    marker.distance_to_joint_mm = marker.offset_in_segment_mm.norm();
    marker.has_distance = true;
    marker.num_samples = 1;
    model.markers.push_back(marker);
  }
  return model;
}

Eigen::VectorXd RandomPosture(const SkeletonDefinition& skeleton,
                              const Eigen::Vector3d& root_in_world_mm, double fraction,
                              uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::VectorXd dofs = RestDofs(skeleton);
  dofs.head<3>() = root_in_world_mm;
  const double heading = 2.0 * std::numbers::pi * (unit(rng) - 0.5);
  const Eigen::Matrix3d root =
      (Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(0.3 * (unit(rng) - 0.5), Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(0.3 * (unit(rng) - 0.5), Eigen::Vector3d::UnitX()))
          .matrix();
  dofs.segment<3>(3) = RotationVectorFromRotation(root);
  for (int d = kNumRootDofs; d < skeleton.NumDofs(); ++d) {
    const double lo = fraction * skeleton.DofLowerBounds()[d];
    const double hi = fraction * skeleton.DofUpperBounds()[d];
    dofs[d] = lo + (hi - lo) * unit(rng);
  }
  return dofs;
}

}  // namespace skeltrack
