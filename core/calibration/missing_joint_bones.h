#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/calibration/joint_centres.h"
#include "core/skeleton/skeleton.h"

namespace skeltrack {

// Bone lengths through a joint whose centre calibration could not measure
// (the lumbar joint of a spine that bends, Herda et al. 3.2's one-rigid-torso
// weakness) between a measured parent and two measured children (the hip
// midpoint and the two shoulders): the children's bones are their
// anthropometric prior scaled so that their rest distance is the children's
// median distance, and the joint's own bone puts the joint where those two
// bones meet nearest the parent (a straight torso), median over frames. The
// anthropometric torso of a narrow-shouldered subject otherwise holds the
// shoulders 100-150 mm too far apart, and the per-frame fit to the centres
// twists the torso to its limit to reach one shoulder (CMU 135_02).
//   centre_of:  per skeleton joint, its estimate or nullptr (not measured);
//   measured_mm / prior_mm: per bone, the length the centres measure (<= 0:
//               none) and the anthropometric one;
//   skip_joints: per joint, true to leave it out (empty: none).
// Returns per bone the length so found, -1 where this does not apply.
Eigen::VectorXd BonesThroughMissingJoints(
    const SkeletonDefinition& skeleton,
    const std::vector<const JointCentreEstimate*>& centre_of, int num_frames,
    const Eigen::VectorXd& measured_mm, const Eigen::VectorXd& prior_mm,
    const std::vector<bool>& skip_joints = {});

}  // namespace skeltrack
