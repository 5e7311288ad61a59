#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/identification/body_state.h"
#include "core/skeleton/forward_kinematics.h"
#include "core/skeleton/marker_model.h"
#include "core/skeleton/skeleton.h"

namespace skeltrack {

// Unit skin normal of a marker at `marker_in_world_mm` on segment `segment`
// in a posture: away from the axis of the segment's body solid (from the
// sphere centre for a sphere; from the joint when the segment has no solid).
Eigen::Vector3d SkinNormal(const SkeletonDefinition& skeleton, const Pose& pose,
                           int segment, int joint,
                           const Eigen::Vector3d& marker_in_world_mm);

// The inventory's view of a posture (Herda et al. 2.4): per label the
// attachment of marker_model.markers[model_of_label[l]] (-1: the label has
// none and gets no anchor), its joint sphere in `pose`, and, when the local
// offset's spread (norm of the per-axis spreads) is at most
// reliable_offset_spread_mm, the model position and normal from it.
BodyState MakeBodyState(const SkeletonDefinition& skeleton, const Pose& pose,
                        const MarkerModel& marker_model,
                        const std::vector<int>& model_of_label,
                        double reliable_offset_spread_mm);

}  // namespace skeltrack
