#include "core/fitting/skeleton_fitter.h"

#include <ceres/ceres.h>
#include <ceres/normal_prior.h>
#include <ceres/rotation.h>
#include <fmt/format.h>
#include <glog/logging.h>

#include <cmath>

#include "core/fitting/cost_functions.h"

namespace skeltrack {
namespace {

// The fitter's parameter storage for one solve.
struct Parameters {
  double root_translation[3];
  double root_quaternion[4];
  std::vector<double> joint_dofs;
  std::vector<double> bone_lengths;
};

Parameters ToParameters(const SkeletonDefinition& skeleton, const SkeletonState& state) {
  Parameters p;
  for (int c = 0; c < 3; ++c) p.root_translation[c] = state.dofs[c];
  ceres::AngleAxisToQuaternion(state.dofs.data() + 3, p.root_quaternion);
  p.joint_dofs.assign(state.dofs.data() + kNumRootDofs,
                      state.dofs.data() + skeleton.NumDofs());
  p.bone_lengths.assign(state.bone_lengths_mm.data(),
                        state.bone_lengths_mm.data() + skeleton.NumBones());
  return p;
}

void FromParameters(const SkeletonDefinition& skeleton, const Parameters& p,
                    SkeletonState* state) {
  for (int c = 0; c < 3; ++c) state->dofs[c] = p.root_translation[c];
  double q[4];
  const double norm = std::sqrt(p.root_quaternion[0] * p.root_quaternion[0] +
                                p.root_quaternion[1] * p.root_quaternion[1] +
                                p.root_quaternion[2] * p.root_quaternion[2] +
                                p.root_quaternion[3] * p.root_quaternion[3]);
  for (int c = 0; c < 4; ++c) q[c] = p.root_quaternion[c] / norm;
  ceres::QuaternionToAngleAxis(q, state->dofs.data() + 3);
  for (int d = 0; d < skeleton.NumJointDofs(); ++d) {
    state->dofs[kNumRootDofs + d] = p.joint_dofs[d];
  }
  for (int b = 0; b < skeleton.NumBones(); ++b)
    state->bone_lengths_mm[b] = p.bone_lengths[b];
}

ceres::LossFunction* MakeLoss(const FitterOptions& options) {
  const double scale = options.loss_scale_mm / options.observation_sigma_mm;
  switch (options.loss) {
    case RobustLoss::kNone:
      return nullptr;
    case RobustLoss::kHuber:
      return new ceres::HuberLoss(scale);
    case RobustLoss::kCauchy:
      return new ceres::CauchyLoss(scale);
  }
  return nullptr;
}

// One residual block to add: the cost, its chain, and how to score it after.
struct Observation {
  ceres::CostFunction* cost = nullptr;
  ChainLayout layout;
};

}  // namespace

std::string_view ToString(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kNone:
      return "none";
    case RobustLoss::kHuber:
      return "huber";
    case RobustLoss::kCauchy:
      return "cauchy";
  }
  return "none";
}

std::optional<RobustLoss> RobustLossFromString(std::string_view text) {
  for (const RobustLoss loss :
       {RobustLoss::kNone, RobustLoss::kHuber, RobustLoss::kCauchy}) {
    if (ToString(loss) == text) return loss;
  }
  return std::nullopt;
}

const OptionRegistry<FitterOptions>& FitterOptions::Registry() {
  static const OptionRegistry<FitterOptions> registry{{
      {"fit-loss-scale", "robust loss scale of an observation residual", "mm",
       &FitterOptions::loss_scale_mm, 1e-3, 1000.0},
      {"fit-max-iterations", "solver iterations per frame", "",
       &FitterOptions::max_iterations, 1, 1000},
      {"fit-function-tolerance", "relative cost decrease that ends a frame's solve", "",
       &FitterOptions::function_tolerance, 1e-16, 0.999},
      {"fit-bone-lengths", "also fit bone lengths (calibration)", "",
       &FitterOptions::fit_bone_lengths, 0, 1},
      {"fit-bone-prior-sigma", "sigma of the pull of fitted bone lengths to their prior",
       "mm", &FitterOptions::bone_length_prior_sigma_mm, 1e-3, 1e6},
      {"fit-bone-relative-bound",
       "fitted bone lengths stay within this fraction of the prior", "",
       &FitterOptions::bone_length_relative_bound, 1e-3, 0.999},
      {"fit-dof-prior-sigma", "sigma of the weak pull of each DOF to its warm start",
       "rad", &FitterOptions::dof_prior_sigma_rad, 1e-3, 1e6},
      {"fit-use-marker-offsets", "place markers by their local offsets where estimated",
       "", &FitterOptions::use_marker_offsets, 0, 1},
      {"fit-observation-sigma", "noise of an observed marker or joint centre", "mm",
       &FitterOptions::observation_sigma_mm, 1e-3, 1000.0},
      {"fit-analytic-jacobians", "analytic Jacobians (else Ceres autodiff)", "",
       &FitterOptions::analytic_jacobians, 0, 1},
  }};
  return registry;
}

std::string FitterOptions::Check() const { return Registry().Check(*this); }

SkeletonFitter::SkeletonFitter(const SkeletonDefinition& skeleton,
                               const FitterOptions& options)
    : skeleton_(skeleton), options_(options), active_(skeleton.NumJoints(), true) {
  const std::string problem = options_.Check();
  CHECK(problem.empty()) << problem;
}

void SkeletonFitter::SetActiveJoints(const std::vector<int>& joints) {
  if (joints.empty()) {
    active_.assign(skeleton_.NumJoints(), true);
    return;
  }
  active_.assign(skeleton_.NumJoints(), false);
  for (const int j : joints) {
    CHECK_GE(j, 0);
    CHECK_LT(j, skeleton_.NumJoints());
    active_[j] = true;
  }
}

void SkeletonFitter::UseFewObservationActiveJoints() {
  SetActiveJoints(skeleton_.few_observation_active_joints());
}

namespace {

// Adds residual blocks, priors, bounds and manifolds, solves, scores.
FitSummary Solve(const SkeletonDefinition& skeleton, const FitterOptions& options,
                 const std::vector<bool>& active, std::vector<Observation> observations,
                 Parameters* p, const SkeletonState& initial) {
  FitSummary summary;
  summary.num_observations = static_cast<int>(observations.size());
  ceres::Problem::Options problem_options;
  // The blocks are built here, consistently; skip Ceres' per-block validation.
  problem_options.disable_all_safety_checks = true;
  ceres::Problem problem(problem_options);
  // A loss object per residual block: the problem owns each.
  for (Observation& o : observations) {
    const std::vector<double*> blocks =
        ChainBlocks(skeleton, o.layout, p->root_translation, p->root_quaternion,
                    p->joint_dofs.data(), p->bone_lengths.data());
    problem.AddResidualBlock(o.cost, MakeLoss(options), blocks);
  }
  // Weak prior on every active joint's DOF (decides directions the
  // observations leave free, e.g. forearm twist from joint centres alone).
  for (int j = 0; j < skeleton.NumJoints(); ++j) {
    const JointDefinition& joint = skeleton.joint(j);
    const int n = static_cast<int>(joint.dofs.size());
    if (n == 0 || !active[j]) continue;
    double* block = p->joint_dofs.data() + (joint.first_dof - kNumRootDofs);
    const Eigen::Map<const Eigen::VectorXd> start(initial.dofs.data() + joint.first_dof,
                                                  n);
    const ceres::Matrix a = ceres::Matrix::Identity(n, n) / options.dof_prior_sigma_rad;
    problem.AddResidualBlock(new ceres::NormalPrior(a, start), nullptr, block);
  }
  if (options.fit_bone_lengths) {
    for (int b = 0; b < skeleton.NumBones(); ++b) {
      if (!problem.HasParameterBlock(&p->bone_lengths[b])) continue;
      const ceres::Matrix a =
          ceres::Matrix::Identity(1, 1) / options.bone_length_prior_sigma_mm;
      const ceres::Vector prior = ceres::Vector::Constant(1, initial.bone_lengths_mm[b]);
      problem.AddResidualBlock(new ceres::NormalPrior(a, prior), nullptr,
                               &p->bone_lengths[b]);
      const double bound =
          options.bone_length_relative_bound * initial.bone_lengths_mm[b];
      problem.SetParameterLowerBound(&p->bone_lengths[b], 0,
                                     initial.bone_lengths_mm[b] - bound);
      problem.SetParameterUpperBound(&p->bone_lengths[b], 0,
                                     initial.bone_lengths_mm[b] + bound);
    }
  }
  if (problem.HasParameterBlock(p->root_quaternion)) {
    problem.SetManifold(p->root_quaternion, new ceres::QuaternionManifold);
    if (!active[0]) {
      problem.SetParameterBlockConstant(p->root_quaternion);
      problem.SetParameterBlockConstant(p->root_translation);
    }
  }
  for (int j = 0; j < skeleton.NumJoints(); ++j) {
    const JointDefinition& joint = skeleton.joint(j);
    if (joint.dofs.empty()) continue;
    double* block = p->joint_dofs.data() + (joint.first_dof - kNumRootDofs);
    if (!problem.HasParameterBlock(block)) continue;
    if (!active[j]) {
      problem.SetParameterBlockConstant(block);
      continue;
    }
    for (size_t k = 0; k < joint.dofs.size(); ++k) {
      problem.SetParameterLowerBound(block, static_cast<int>(k), joint.dofs[k].min_rad);
      problem.SetParameterUpperBound(block, static_cast<int>(k), joint.dofs[k].max_rad);
    }
  }

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.gradient_tolerance = 1e-12;
  solver_options.parameter_tolerance = 1e-10;
  solver_options.num_threads = 1;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(solver_options, &problem, &ceres_summary);
  summary.converged = ceres_summary.termination_type == ceres::CONVERGENCE;
  summary.iterations = static_cast<int>(ceres_summary.iterations.size());
  summary.initial_cost = ceres_summary.initial_cost;
  summary.final_cost = ceres_summary.final_cost;
  summary.message = ceres_summary.message;
  summary.usable =
      ceres_summary.IsSolutionUsable() && std::isfinite(ceres_summary.final_cost);
  return summary;
}

void CheckState(const SkeletonDefinition& skeleton, const SkeletonState& state) {
  CHECK_EQ(state.dofs.size(), skeleton.NumDofs());
  CHECK_EQ(state.bone_lengths_mm.size(), skeleton.NumBones());
}

}  // namespace

FitSummary SkeletonFitter::FitJoints(const std::vector<JointObservation>& observations,
                                     SkeletonState* state) const {
  CheckState(skeleton_, *state);
  state->dofs = ClampToLimits(skeleton_, state->dofs);
  if (observations.empty()) {
    FitSummary summary;
    summary.message = "no observations";
    return summary;
  }
  const double inv_sigma = 1.0 / options_.observation_sigma_mm;
  std::vector<Observation> costs;
  for (const JointObservation& o : observations) {
    CHECK_GE(o.joint, 0);
    CHECK_LT(o.joint, skeleton_.NumJoints());
    Observation c;
    c.layout = MakeChainLayout(skeleton_, o.joint, false, options_.fit_bone_lengths,
                               state->bone_lengths_mm);
    c.cost = options_.analytic_jacobians
                 ? AnalyticChainCost::CreateJointCentre(
                       skeleton_, c.layout, o.position_in_world_mm, o.weight * inv_sigma)
                 : JointCentreCost::Create(skeleton_, c.layout, o.position_in_world_mm,
                                           o.weight * inv_sigma);
    costs.push_back(std::move(c));
  }
  const SkeletonState initial = *state;
  Parameters p = ToParameters(skeleton_, *state);
  FitSummary summary = Solve(skeleton_, options_, active_, std::move(costs), &p, initial);
  if (summary.usable) FromParameters(skeleton_, p, state);
  const Pose pose = ComputePose(skeleton_, state->dofs, state->bone_lengths_mm);
  double sum = 0.0;
  for (const JointObservation& o : observations) {
    const double r = (pose.joint_in_world_mm[o.joint] - o.position_in_world_mm).norm();
    summary.residuals_mm.push_back(r);
    sum += r * r;
  }
  summary.rms_residual_mm = std::sqrt(sum / static_cast<double>(observations.size()));
  return summary;
}

FitSummary SkeletonFitter::FitMarkers(const MarkerModel& model,
                                      const std::vector<MarkerObservation>& observations,
                                      SkeletonState* state) const {
  CheckState(skeleton_, *state);
  state->dofs = ClampToLimits(skeleton_, state->dofs);
  const double inv_sigma = 1.0 / options_.observation_sigma_mm;
  std::vector<Observation> costs;
  std::vector<int> used;  // index into observations of each cost
  for (size_t i = 0; i < observations.size(); ++i) {
    const MarkerObservation& o = observations[i];
    CHECK_GE(o.marker, 0);
    CHECK_LT(o.marker, model.NumMarkers());
    const MarkerAttachment& m = model.markers[o.marker];
    Observation c;
    if (options_.use_marker_offsets && m.has_offset) {
      const int frame_joint = skeleton_.segments()[m.segment].joint;
      c.layout = MakeChainLayout(skeleton_, frame_joint, true, options_.fit_bone_lengths,
                                 state->bone_lengths_mm);
      c.cost =
          options_.analytic_jacobians
              ? AnalyticChainCost::CreateMarkerOffset(
                    skeleton_, c.layout, m.offset_in_segment_mm, o.position_in_world_mm,
                    o.weight * inv_sigma)
              : MarkerOffsetCost::Create(skeleton_, c.layout, m.offset_in_segment_mm,
                                         o.position_in_world_mm, o.weight * inv_sigma);
    } else if (m.has_distance) {
      c.layout = MakeChainLayout(skeleton_, m.joint, false, options_.fit_bone_lengths,
                                 state->bone_lengths_mm);
      c.cost =
          options_.analytic_jacobians
              ? AnalyticChainCost::CreateMarkerSphere(
                    skeleton_, c.layout, m.distance_to_joint_mm, o.position_in_world_mm,
                    o.weight * inv_sigma)
              : MarkerSphereCost::Create(skeleton_, c.layout, m.distance_to_joint_mm,
                                         o.position_in_world_mm, o.weight * inv_sigma);
    } else {
      continue;  // a marker without statistics says nothing about the posture
    }
    costs.push_back(std::move(c));
    used.push_back(static_cast<int>(i));
  }
  if (costs.empty()) {
    FitSummary summary;
    summary.num_observations = 0;
    summary.message = "no markers with a calibrated marker model";
    summary.residuals_mm.assign(observations.size(), std::nan(""));
    return summary;
  }
  const SkeletonState initial = *state;
  Parameters p = ToParameters(skeleton_, *state);
  FitSummary summary = Solve(skeleton_, options_, active_, std::move(costs), &p, initial);
  if (summary.usable) FromParameters(skeleton_, p, state);
  const Pose pose = ComputePose(skeleton_, state->dofs, state->bone_lengths_mm);
  summary.residuals_mm.assign(observations.size(), std::nan(""));
  double sum = 0.0;
  for (const int i : used) {
    const MarkerObservation& o = observations[i];
    const MarkerAttachment& m = model.markers[o.marker];
    double r = 0.0;
    if (options_.use_marker_offsets && m.has_offset) {
      r = (PredictMarker(skeleton_, pose, m) - o.position_in_world_mm).norm();
    } else {
      r = std::abs(DistanceToJointMm(pose, m, o.position_in_world_mm) -
                   m.distance_to_joint_mm);
    }
    summary.residuals_mm[i] = r;
    sum += r * r;
  }
  summary.rms_residual_mm = std::sqrt(sum / static_cast<double>(used.size()));
  return summary;
}

}  // namespace skeltrack
