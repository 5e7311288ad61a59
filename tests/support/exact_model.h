#pragma once

// The procedural subject's exact skeleton-and-marker model: what calibration
// would estimate with perfect data. Tests and fixtures use it where the model
// itself is not what they test.

#include <Eigen/Core>

#include "core/calibration/calibration_model.h"
#include "core/simulation/procedural_subject.h"

namespace skeltrack::testing_support {

inline CalibrationModel ExactModel(const ProceduralSubject& subject) {
  const SkeletonDefinition& skeleton = *subject.skeleton;
  CalibrationModel model;
  model.skeleton_name = skeleton.name();
  model.height_mm = subject.options.height_mm;
  for (int b = 0; b < skeleton.NumBones(); ++b) {
    model.bone_names.push_back(skeleton.bones()[b].name);
    model.bone_lengths_mm.push_back(subject.bone_lengths_mm[b]);
  }
  for (const SubjectMarker& m : subject.markers) {
    // The offset from the segment's origin, as the marker model keeps it.
    Eigen::Vector3d offset = m.offset_mm;
    if (m.joint_index != skeleton.segments()[m.segment_index].joint) {
      const JointDefinition& joint = skeleton.joint(m.joint_index);
      offset += joint.direction_in_parent * subject.bone_lengths_mm[joint.bone];
    }
    MarkerAttachment a;
    a.label = m.label;
    a.joint = m.joint_index;
    a.segment = m.segment_index;
    a.distance_to_joint_mm = m.offset_mm.norm();
    a.distance_spread_mm = 1.0;
    a.offset_in_segment_mm = offset;
    a.offset_spread_mm = Eigen::Vector3d::Constant(1.0);
    a.has_distance = true;
    a.has_offset = true;
    a.num_samples = 100;
    model.marker_model.markers.push_back(a);
  }
  model.source = "procedural subject (exact)";
  return model;
}

}  // namespace skeltrack::testing_support
