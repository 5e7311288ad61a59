#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/calibration/joint_centres.h"
#include "core/skeleton/skeleton.h"

namespace skeltrack {

// Cross-check of the bone lengths joint centres measure against the
// anthropometric prior (Herda et al. 3.3 take the measured lengths as they
// are; a fallback centre or a sphere fit over a small range of motion can be
// 100 mm off: HDM05 bd_05-01's first 2400 frames, whose legs hardly move,
// gave a 610 mm thigh). A bone whose length leaves the prior, scaled to the
// height the other bones imply, by more than a tolerance is left to the
// prior (and refined by the global fit), and the weak centre at its end is
// distrusted.
struct BonePlausibilityOptions {
  // A sphere-fit centre whose coverage is below this is weak, deg, [0, 180].
  double weak_coverage_deg = 40.0;
  // A bone with a weak or fallback (marker-midpoint, hip-midpoint) centre at
  // an end is rejected beyond this fraction of its prior, (0, 10].
  double weak_tolerance = 0.15;
  // Any other measured bone beyond this fraction, (0, 10].
  double tolerance = 0.35;
  // Returns "" when valid, else a readable message.
  std::string Check() const;
};

// What the check found.
struct BonePlausibility {
  Eigen::VectorXd measured_mm;  // the input with rejected bones set to -1
  std::vector<int> rejected_bones;
  std::vector<bool> distrusted_joints;  // per joint: a weak end of a rejected bone
  // Median measured / unit prior over the bones kept (1 when none).
  double height_ratio = 1.0;
};

// Checks `measured_mm` (per bone, <= 0: not measured) against `unit_prior_mm`
// (the anthropometric lengths at the skeleton's default height); `centre_of`
// per joint its estimate or nullptr. The pelvis as the hips' midpoint is
// distrusted with a distrusted hip.
BonePlausibility CheckBonePlausibility(
    const SkeletonDefinition& skeleton,
    const std::vector<const JointCentreEstimate*>& centre_of,
    const Eigen::VectorXd& measured_mm, const Eigen::VectorXd& unit_prior_mm,
    const BonePlausibilityOptions& options);

}  // namespace skeltrack
