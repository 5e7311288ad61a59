#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "core/fitting/skeleton_fitter.h"
#include "core/skeleton/marker_model.h"
#include "core/skeleton/skeleton.h"

namespace skeltrack {

// Multi-start per-frame fits for calibration: a warm-started fit of a fast
// motion can leave a limb in a wrong posture (an arm turned over, a foot
// behind), a local minimum the solver does not leave. Each limb whose
// residual is an outlier is refitted from a grid of starts of its root
// joint's DOF over their range, and the best start per limb is kept (limbs
// are independent given the torso: one fit per start serves every bad limb,
// as in the multi-start initialisation of inverse kinematics, e.g. OpenSim's
// IK restarts and Herda et al. 2.4's "several initial postures").

// Options of the restarts.
struct PostureRestartOptions {
  // A limb whose observations' RMS residual exceeds this is refitted from
  // the starts, mm, (0, 1000].
  double limb_residual_mm = 30.0;
  // Start values of each DOF of a limb's root joint, as fractions of its
  // range (0: lower limit, 1: upper), each in [0, 1], 1 to 5 of them.
  std::vector<double> range_fractions = {1.0 / 6.0, 0.5, 5.0 / 6.0};
  // Returns "" when valid, else a readable message.
  std::string Check() const;
};

// The limbs of a skeleton: maximal unbranched chains of joints whose first
// joint's parent has several children (default skeleton: the arms from the
// shoulders, the legs from the hips, the head from the neck); per limb its
// joints, root first.
std::vector<std::vector<int>> SkeletonLimbs(const SkeletonDefinition& skeleton);

// What a restarted fit did.
struct PostureRestartSummary {
  FitSummary fit;              // the fit kept
  int restarted_limbs = 0;     // limbs refitted from the starts
  int improved_limbs = 0;      // ... whose best start beat the warm start
  bool restarts_kept = false;  // the composed posture replaced the warm-started fit
};

// Fits one frame with `fit` (a SkeletonFitter call on fixed observations,
// writing its result into the state), then restarts the limbs whose RMS
// residual exceeds options.limb_residual_mm. `observation_joints` gives,
// per observation in the order of FitSummary::residuals_mm, the joint whose
// frame moves it (a joint centre's joint; a marker's segment joint). The
// state keeps the lowest-cost fit.
PostureRestartSummary FitWithPostureRestarts(
    const SkeletonDefinition& skeleton,
    const std::function<FitSummary(SkeletonState*)>& fit,
    const std::vector<int>& observation_joints, const PostureRestartOptions& options,
    SkeletonState* state);

// Per marker observation, the joint whose frame moves it (for
// FitWithPostureRestarts).
std::vector<int> MarkerObservationJoints(
    const SkeletonDefinition& skeleton, const MarkerModel& model,
    const std::vector<MarkerObservation>& observations);

// Moves the root (6 global DOF of `dofs`) by the rigid transform that best
// maps the markers the posture predicts onto the observed ones (Kabsch), so
// a posture from another time starts where the subject is. Returns false
// (dofs unchanged) with fewer than 3 non-collinear markers.
bool AlignRootToMarkers(const SkeletonDefinition& skeleton, const MarkerModel& model,
                        const std::vector<MarkerObservation>& observations,
                        const Eigen::VectorXd& bone_lengths_mm, Eigen::VectorXd* dofs);

}  // namespace skeltrack
