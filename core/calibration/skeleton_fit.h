#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/skeleton/skeleton.h"

namespace skeltrack {

// The least-squares problems of calibration (Herda et al. 3.3) over a set of
// frames: per-frame DOF, bone lengths and marker offsets, fitted to joint
// centres and to markers through the marker model
//   marker_in_world = joint_in_world[s] + world_from_joint[s] * offset,
// s the joint the marker's segment moves with (as core/skeleton/marker_model.h),
// with Ceres (dynamic autodiff over the kinematic chain of each observation,
// joint limits as bounds, Huber loss).

// One observed point in one frame of the fit.
struct FitObservation {
  int frame = 0;   // index into the fit's frames
  int target = 0;  // marker index (marker observation) or joint index (joint centre)
  Eigen::Vector3d position_in_world_mm = Eigen::Vector3d::Zero();
  double sigma_scale = 1.0;  // multiplies the options' sigma for this observation
};

// A marker of the model as the fit sees it.
struct FitMarker {
  int segment_joint = -1;  // the joint whose frame (origin and axes) holds the offset
  Eigen::Vector3d offset_in_segment_mm = Eigen::Vector3d::Zero();
};

// Options of one fit.
struct SkeletonFitOptions {
  double marker_sigma_mm = 5.0;         // marker residual scale, (0, 1000]
  double joint_centre_sigma_mm = 10.0;  // joint-centre residual scale, (0, 1000]
  // Huber loss threshold, in sigmas, (0, 1000]: beyond it a residual counts linearly.
  double huber_sigmas = 3.0;
  // Bone length prior scale as a fraction of the prior length, (0, 10].
  double bone_prior_fraction = 0.25;
  // Per bone (NumBones()), overriding bone_prior_fraction; empty: none.
  // Each in (0, 10].
  std::vector<double> bone_prior_fractions;
  int max_iterations = 50;  // Ceres iterations, [1, 10000]
  // Ceres' initial trust-region radius (Solver::Options), (0, 1e16]: a
  // solve restarted near its optimum (the calibration's second global pass)
  // starts from the first's final radius instead of wasting its iterations
  // on rejected steps, each a projected line search along the joint limits.
  double initial_trust_region_radius = 1e4;
  bool fit_bone_lengths = false;
  bool fit_marker_offsets = false;
  // Joints whose DOF are free (others stay at their value); empty: all. The
  // six global DOF are always free.
  std::vector<int> active_joints;
  // Returns "" when valid, else a readable message.
  std::string Check() const;
};

// Summary of a solve.
struct SkeletonFitSummary {
  bool usable = false;  // Ceres reported a usable solution
  int iterations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  bool aborted = false;                    // the iteration callback stopped the solve
  double final_trust_region_radius = 0.0;  // of the last iteration (0: none)
  std::string message;
};

// Called after every Ceres iteration of FitSkeleton with the iteration's
// number (0 before the first step); returning false aborts the solve
// (ceres::IterationCallback returning SOLVER_ABORT: a cancel button).
using FitIterationCallback = std::function<bool(int iteration)>;

// Fits `frame_dofs` (per frame, NumDofs() each, updated in place), and when
// the options say so `bone_lengths_mm` (NumBones()) and the markers' offsets,
// to the marker and joint-centre observations. `bone_prior_mm` (NumBones(),
// or empty) pulls bone lengths weakly toward the anthropometric prior.
// `on_iteration` (may be empty) can abort the solve: the summary then says
// `aborted` and the values are not a solution.
SkeletonFitSummary FitSkeleton(const SkeletonDefinition& skeleton,
                               const std::vector<FitObservation>& marker_observations,
                               const std::vector<FitObservation>& joint_observations,
                               const SkeletonFitOptions& options,
                               std::vector<Eigen::VectorXd>* frame_dofs,
                               Eigen::VectorXd* bone_lengths_mm,
                               std::vector<FitMarker>* markers,
                               const Eigen::VectorXd& bone_prior_mm = Eigen::VectorXd(),
                               const FitIterationCallback& on_iteration = {});

// A first guess of the root DOF (translation and rotation vector) from the
// pelvis centre, the left and right hip centres and a point above the pelvis
// (the shoulders' midpoint): y from right to left hip, z up toward `above`.
Eigen::VectorXd InitialRootDofs(const SkeletonDefinition& skeleton,
                                const Eigen::Vector3d& pelvis_mm,
                                const Eigen::Vector3d& l_hip_mm,
                                const Eigen::Vector3d& r_hip_mm,
                                const Eigen::Vector3d& above_mm);

}  // namespace skeltrack
