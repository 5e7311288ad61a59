#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "core/skeleton/marker_model.h"
#include "core/skeleton/skeleton.h"

namespace skeltrack {

// A marker model of `num_markers` markers spread round-robin over the
// segments that have solids, each with a random local offset (40 .. 90 mm off
// the segment's joint, along the bone and around it) and exact statistics.
// Deterministic in `seed`. For tests and benchmarks of the fitter.
MarkerModel SyntheticMarkerModel(const SkeletonDefinition& skeleton,
                                 const Eigen::VectorXd& bone_lengths_mm, int num_markers,
                                 uint32_t seed);

// A random posture: root at `root_in_world_mm`, random heading, joint DOF
// drawn uniformly from the middle `fraction` of each joint's range around 0
// (fraction in [0, 1]). Deterministic in `seed`.
Eigen::VectorXd RandomPosture(const SkeletonDefinition& skeleton,
                              const Eigen::Vector3d& root_in_world_mm, double fraction,
                              uint32_t seed);

}  // namespace skeltrack
