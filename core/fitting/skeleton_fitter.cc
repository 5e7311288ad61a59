#include "core/fitting/skeleton_fitter.h"

#include <ceres/ceres.h>
#include <ceres/normal_prior.h>
#include <ceres/rotation.h>
#include <fmt/format.h>
#include <glog/logging.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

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

// What an observation measures: a joint centre, a marker by its local
// offset, or a marker on its sphere of marker-to-joint distance.
enum class ObservationKind { kJointCentre, kMarkerOffset, kMarkerSphere, kMarkerRay };

// One observation: what the dense LM evaluates directly, and the residual
// block Ceres gets (the cost, owned here and lent to a ceres::Problem, with
// its chain), built only when Ceres solves (BuildCosts).
struct Observation {
  ObservationKind kind = ObservationKind::kJointCentre;
  int joint = -1;  // the joint observed, or whose frame the marker moves with
  Eigen::Vector3d offset_in_joint_mm = Eigen::Vector3d::Zero();  // kMarkerOffset
  Eigen::Vector3d observed_in_world_mm = Eigen::Vector3d::Zero();
  double distance_to_joint_mm = 0.0;  // kMarkerSphere
  // kMarkerRay: observed_in_world_mm is the ray's origin, this its direction.
  Eigen::Vector3d ray_direction_in_world = Eigen::Vector3d::Zero();
  double scale = 1.0;  // weight / sigma

  // Whether the observed point turns with the joint's frame (a local offset).
  bool Rotates() const {
    return kind == ObservationKind::kMarkerOffset || kind == ObservationKind::kMarkerRay;
  }
  std::unique_ptr<ceres::CostFunction> cost;
  ChainLayout layout;
};

// The Ceres residual blocks of the observations (analytic or autodiff).
void BuildCosts(const SkeletonDefinition& skeleton, const FitterOptions& options,
                const Eigen::VectorXd& bone_lengths_mm,
                std::vector<Observation>* observations) {
  for (Observation& o : *observations) {
    if (o.cost != nullptr) continue;
    o.layout = MakeChainLayout(skeleton, o.joint, o.Rotates(), options.fit_bone_lengths,
                               bone_lengths_mm);
    const bool analytic = options.analytic_jacobians;
    switch (o.kind) {
      case ObservationKind::kJointCentre:
        o.cost.reset(analytic ? AnalyticChainCost::CreateJointCentre(
                                    skeleton, o.layout, o.observed_in_world_mm, o.scale)
                              : JointCentreCost::Create(skeleton, o.layout,
                                                        o.observed_in_world_mm, o.scale));
        break;
      case ObservationKind::kMarkerOffset:
        o.cost.reset(
            analytic ? AnalyticChainCost::CreateMarkerOffset(
                           skeleton, o.layout, o.offset_in_joint_mm,
                           o.observed_in_world_mm, o.scale)
                     : MarkerOffsetCost::Create(skeleton, o.layout, o.offset_in_joint_mm,
                                                o.observed_in_world_mm, o.scale));
        break;
      case ObservationKind::kMarkerSphere:
        o.cost.reset(analytic ? AnalyticChainCost::CreateMarkerSphere(
                                    skeleton, o.layout, o.distance_to_joint_mm,
                                    o.observed_in_world_mm, o.scale)
                              : MarkerSphereCost::Create(
                                    skeleton, o.layout, o.distance_to_joint_mm,
                                    o.observed_in_world_mm, o.scale));
        break;
      case ObservationKind::kMarkerRay:
        o.cost.reset(analytic
                         ? AnalyticChainCost::CreateMarkerRay(
                               skeleton, o.layout, o.offset_in_joint_mm,
                               o.observed_in_world_mm, o.ray_direction_in_world, o.scale)
                         : MarkerRayCost::Create(skeleton, o.layout, o.offset_in_joint_mm,
                                                 o.observed_in_world_mm,
                                                 o.ray_direction_in_world, o.scale));
        break;
    }
  }
}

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
      {"fit-stop-on-predicted",
       "the fast fit stops when its next step's predicted decrease is negligible", "",
       &FitterOptions::stop_on_small_predicted_step, 0, 1},
      {"fit-project-limits",
       "the fast fit projects steps on the joint limits (else Ceres takes over there)",
       "", &FitterOptions::project_joint_limits, 0, 1},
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
FitSummary SolveWithCeres(const SkeletonDefinition& skeleton,
                          const FitterOptions& options, const std::vector<bool>& active,
                          const std::vector<Observation>& observations, Parameters* p,
                          const SkeletonState& initial) {
  FitSummary summary;
  summary.num_observations = static_cast<int>(observations.size());
  ceres::Problem::Options problem_options;
  // The blocks are built here, consistently; skip Ceres' per-block validation.
  problem_options.disable_all_safety_checks = true;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  // The problem borrows every cost function; the priors built here live in
  // `priors` until the solve is done.
  std::vector<std::unique_ptr<ceres::CostFunction>> priors;
  // A loss object per residual block: the problem owns each.
  for (const Observation& o : observations) {
    const std::vector<double*> blocks =
        ChainBlocks(skeleton, o.layout, p->root_translation, p->root_quaternion,
                    p->joint_dofs.data(), p->bone_lengths.data());
    problem.AddResidualBlock(o.cost.get(), MakeLoss(options), blocks);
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
    priors.push_back(std::make_unique<ceres::NormalPrior>(a, start));
    problem.AddResidualBlock(priors.back().get(), nullptr, block);
  }
  if (options.fit_bone_lengths) {
    for (int b = 0; b < skeleton.NumBones(); ++b) {
      if (!problem.HasParameterBlock(&p->bone_lengths[b])) continue;
      const ceres::Matrix a =
          ceres::Matrix::Identity(1, 1) / options.bone_length_prior_sigma_mm;
      const ceres::Vector prior = ceres::Vector::Constant(1, initial.bone_lengths_mm[b]);
      priors.push_back(std::make_unique<ceres::NormalPrior>(a, prior));
      problem.AddResidualBlock(priors.back().get(), nullptr, &p->bone_lengths[b]);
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

// The dense Levenberg-Marquardt of the common per-frame case (Madsen, Nielsen
// & Tingleff 2004, "Methods for non-linear least squares problems" 3.2; the
// trust-region bookkeeping, robust-loss correction (Triggs et al. 2000,
// "Bundle adjustment - a modern synthesis" 6.8) and stopping rules are those of
// Ceres' LEVENBERG_MARQUARDT with DENSE_NORMAL_CHOLESKY, so it stops at the same
// minimum). It skips Ceres' per-solve problem set-up and preprocessing, which
// dominated a 41-marker frame. Tangent coordinates: root translation (3), the
// root quaternion's QuaternionManifold tangent (3), then the joint DOF, i.e.
// the DOF vector's indices. Joint limits are a box: DOF pressed against a
// limit are held there (the binding set of projected Newton, Bertsekas 1982)
// and, with project_joint_limits, a step leaving the box is projected onto
// it, so a posture at a limit (a straight knee) stays on the fast path. It
// gives up (returns false, *p untouched) when bone lengths are fitted, without
// convergence, when the end point fails the box's KKT test, or at a step
// leaving the box without project_joint_limits; the caller then solves with
// Ceres from the same start.
class DenseLevenbergMarquardt {
 public:
  DenseLevenbergMarquardt(const SkeletonDefinition& skeleton,
                          const FitterOptions& options, const std::vector<bool>& active,
                          const std::vector<Observation>& observations,
                          const SkeletonState& initial)
      : skeleton_(skeleton),
        options_(options),
        observations_(observations),
        initial_(initial),
        loss_(MakeLoss(options)),
        compact_(skeleton.NumDofs(), -1) {
    int n = 0;
    if (active[0]) {
      for (int t = 0; t < kNumRootDofs; ++t) compact_[t] = n++;
    }
    for (int j = 0; j < skeleton.NumJoints(); ++j) {
      const JointDefinition& joint = skeleton.joint(j);
      if (!active[j]) continue;
      for (size_t k = 0; k < joint.dofs.size(); ++k) {
        compact_[joint.first_dof + static_cast<int>(k)] = n++;
      }
    }
    num_free_ = n;
    jacobian_.setZero(3, skeleton.NumDofs());
    columns_.assign(skeleton.NumDofs(), -1);
    joint_in_world_.resize(skeleton.NumJoints());
    world_from_joint_.resize(skeleton.NumJoints());
    axis_in_world_.assign(skeleton.NumDofs(), Eigen::Vector3d::Zero());
  }

  bool Solve(Parameters* p, FitSummary* summary) {
    if (options_.fit_bone_lengths || num_free_ == 0) return false;
    constexpr double kGradientTolerance = 1e-12;
    constexpr double kParameterTolerance = 1e-10;
    constexpr double kMinRelativeDecrease = 1e-3;
    constexpr double kMinTrustRegionRadius = 1e-32;
    constexpr double kInitialTrustRegionRadius = 1e4;
    constexpr double kMaxTrustRegionRadius = 1e16;
    constexpr double kMinDiagonal = 1e-6;
    constexpr double kMaxDiagonal = 1e32;
    Parameters x = *p;
    Eigen::MatrixXd hessian(num_free_, num_free_);
    Eigen::VectorXd gradient(num_free_);
    double cost = 0.0;
    if (!Evaluate(x, &cost, &hessian, &gradient)) return false;
    summary->initial_cost = cost;
    // A joint DOF resting on a limit the descent presses it against stays
    // there (the binding set of projected Newton, Bertsekas 1982); the set is
    // renewed after every accepted step and the KKT sign checked at the end.
    UpdatePinned(x, gradient);
    Parameters candidate = x;
    Eigen::MatrixXd candidate_hessian(num_free_, num_free_);
    Eigen::VectorXd candidate_gradient(num_free_);
    Eigen::MatrixXd lhs(num_free_, num_free_);
    Eigen::VectorXd step(num_free_);
    Eigen::VectorXd taken(num_free_);  // the step after projection on the limits
    Eigen::VectorXd rhs(num_free_);
    double radius = kInitialTrustRegionRadius;
    double decrease_factor = 2.0;
    // Ceres' count: the initial evaluation is iteration 0, and the step that
    // ends the solve on a tolerance is not recorded.
    int steps = 0;
    bool converged = false;
    std::string message;
    if (ProjectedGradientNorm(gradient) <= kGradientTolerance) {
      converged = true;
      message = "Gradient tolerance reached (dense LM).";
    }
    while (!converged && steps < options_.max_iterations) {
      lhs = hessian;
      rhs = -gradient;
      for (int i = 0; i < num_free_; ++i) {
        lhs(i, i) += std::clamp(hessian(i, i), kMinDiagonal, kMaxDiagonal) / radius;
        if (!pinned_[i]) continue;
        lhs.row(i).setZero();
        lhs.col(i).setZero();
        lhs(i, i) = 1.0;
        rhs[i] = 0.0;
      }
      if (!SolveCholesky(&lhs, rhs, &step)) return false;
      if (!step.allFinite()) return false;
      // A step leaving a joint limit stops on it (the projection Ceres'
      // bounded Plus makes); the model's decrease is that of the step taken.
      const bool projected = Plus(x, step, &candidate, &taken);
      if (projected && !options_.project_joint_limits) return false;  // Ceres decides
      const double step_norm = step.norm();
      if (step_norm <= kParameterTolerance * (Norm(x) + kParameterTolerance)) {
        converged = true;
        message = "Parameter tolerance reached (dense LM).";
        break;
      }
      const double model_decrease =
          -(gradient.dot(taken) + 0.5 * taken.dot(hessian * taken));
      // A warm-started frame ends with a step that only confirms convergence:
      // when the trust region never shrank (the step is Gauss-Newton's to
      // 1e-4) and the model predicts a decrease below the function tolerance,
      // stop without evaluating it (it would change the cost by about that).
      if (options_.stop_on_small_predicted_step && !projected &&
          radius >= kInitialTrustRegionRadius && model_decrease >= 0.0 &&
          model_decrease <= options_.function_tolerance * cost) {
        converged = true;
        message = "Function tolerance reached by the predicted step (dense LM).";
        break;
      }
      double candidate_cost = 0.0;
      const bool evaluated =
          Evaluate(candidate, &candidate_cost, &candidate_hessian, &candidate_gradient);
      const double decrease = cost - candidate_cost;
      const double ratio =
          evaluated && model_decrease > 0.0 ? decrease / model_decrease : -1.0;
      // Ceres' order: a negligible change ends the solve (keeping the better
      // point), else a good step is taken and the trust region adapts.
      // A projected step changes the binding set: no convergence on it.
      const bool small_change = evaluated && !projected &&
                                std::abs(decrease) <= options_.function_tolerance * cost;
      if (ratio > kMinRelativeDecrease) {
        std::swap(x, candidate);
        std::swap(hessian, candidate_hessian);
        std::swap(gradient, candidate_gradient);
        cost = candidate_cost;
        UpdatePinned(x, gradient);
        radius =
            std::min(kMaxTrustRegionRadius,
                     radius / std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * ratio - 1.0, 3)));
        decrease_factor = 2.0;
      } else {
        radius /= decrease_factor;
        decrease_factor *= 2.0;
      }
      if (small_change) {
        converged = true;
        message = "Function tolerance reached (dense LM).";
        break;
      }
      ++steps;
      if (ProjectedGradientNorm(gradient) <= kGradientTolerance) {
        converged = true;
        message = "Gradient tolerance reached (dense LM).";
      } else if (radius < kMinTrustRegionRadius) {
        converged = true;
        message = "Minimum trust region radius reached (dense LM).";
      }
    }
    if (!converged || !std::isfinite(cost)) return false;
    for (int c = 0; c < num_free_; ++c) {
      if (!pinned_[c]) continue;
      // Still pressed against its limit, else the box's KKT point is elsewhere.
      const int d = static_cast<int>(std::find(compact_.begin(), compact_.end(), c) -
                                     compact_.begin());
      const double value = x.joint_dofs[d - kNumRootDofs];
      if (value <= skeleton_.DofLowerBounds()[d] ? gradient[c] < 0.0
                                                 : gradient[c] > 0.0) {
        return false;
      }
    }
    *p = x;
    summary->converged = true;
    summary->usable = true;
    summary->iterations = 1 + steps;
    summary->final_cost = cost;
    summary->message = message;
    return true;
  }

 private:
  static double Norm(const Parameters& x) {
    double sum = 0.0;
    for (const double v : x.root_translation) sum += v * v;
    for (const double v : x.root_quaternion) sum += v * v;
    for (const double v : x.joint_dofs) sum += v * v;
    for (const double v : x.bone_lengths) sum += v * v;
    return std::sqrt(sum);
  }

  // Solves lhs * step = rhs for a symmetric positive definite lhs by an
  // in-place Cholesky factorisation of its lower triangle (Golub & Van Loan
  // 4.2, the column "gaxpy" form): at the size of a skeleton (~40) Eigen's
  // blocked LLT spends more in its GEMM packing than in the arithmetic.
  // False when lhs is not positive definite.
  static bool SolveCholesky(Eigen::MatrixXd* lhs, const Eigen::VectorXd& rhs,
                            Eigen::VectorXd* step) {
    const Eigen::Index n = lhs->rows();
    double* a = lhs->data();  // column-major: a[i + j * n]
    for (Eigen::Index j = 0; j < n; ++j) {
      double* column_j = a + j * n;
      for (Eigen::Index k = 0; k < j; ++k) {
        const double* column_k = a + k * n;
        const double factor = column_k[j];
        for (Eigen::Index i = j; i < n; ++i) column_j[i] -= factor * column_k[i];
      }
      const double pivot = column_j[j];
      if (!(pivot > 0.0) || !std::isfinite(pivot)) return false;
      const double root = std::sqrt(pivot);
      column_j[j] = root;
      const double inverse = 1.0 / root;
      for (Eigen::Index i = j + 1; i < n; ++i) column_j[i] *= inverse;
    }
    // L y = rhs, then L^T step = y.
    *step = rhs;
    double* x = step->data();
    for (Eigen::Index j = 0; j < n; ++j) {
      const double* column_j = a + j * n;
      x[j] /= column_j[j];
      for (Eigen::Index i = j + 1; i < n; ++i) x[i] -= column_j[i] * x[j];
    }
    for (Eigen::Index j = n - 1; j >= 0; --j) {
      const double* column_j = a + j * n;
      double sum = x[j];
      for (Eigen::Index i = j + 1; i < n; ++i) sum -= column_j[i] * x[i];
      x[j] = sum / column_j[j];
    }
    return true;
  }

  // Pins the free joint DOF that rest on a limit the gradient presses them
  // against, frees the others.
  void UpdatePinned(const Parameters& x, const Eigen::VectorXd& gradient) {
    pinned_.assign(num_free_, false);
    for (int d = kNumRootDofs; d < skeleton_.NumDofs(); ++d) {
      const int c = compact_[d];
      if (c < 0) continue;
      const double value = x.joint_dofs[d - kNumRootDofs];
      if ((value <= skeleton_.DofLowerBounds()[d] && gradient[c] > 0.0) ||
          (value >= skeleton_.DofUpperBounds()[d] && gradient[c] < 0.0)) {
        pinned_[c] = true;
      }
    }
  }

  // x [+] step on the manifold, each joint DOF projected onto its limits;
  // `taken` gets the step actually made (tangent coordinates). True when a
  // DOF was projected.
  bool Plus(const Parameters& x, const Eigen::VectorXd& step, Parameters* out,
            Eigen::VectorXd* taken) const {
    *out = x;
    *taken = step;
    bool projected = false;
    if (compact_[0] >= 0) {
      double delta[3];
      for (int c = 0; c < 3; ++c) {
        out->root_translation[c] = x.root_translation[c] + step[compact_[c]];
        delta[c] = step[compact_[3 + c]];
      }
      quaternion_manifold_.Plus(x.root_quaternion, delta, out->root_quaternion);
    }
    for (int j = 0; j < skeleton_.NumJoints(); ++j) {
      const JointDefinition& joint = skeleton_.joint(j);
      for (size_t k = 0; k < joint.dofs.size(); ++k) {
        const int d = joint.first_dof + static_cast<int>(k);
        if (compact_[d] < 0) continue;
        const double start = x.joint_dofs[d - kNumRootDofs];
        const double value = std::clamp(start + step[compact_[d]], joint.dofs[k].min_rad,
                                        joint.dofs[k].max_rad);
        if (value != start + step[compact_[d]]) {
          projected = true;
          (*taken)[compact_[d]] = value - start;
        }
        out->joint_dofs[d - kNumRootDofs] = value;
      }
    }
    return projected;
  }

  // Ceres' gradient check |x - Project(x [-] gradient)|_inf: zero along a
  // pinned DOF, the gradient elsewhere (a step onto another limit hands over
  // to Ceres).
  double ProjectedGradientNorm(const Eigen::VectorXd& gradient) const {
    double norm = 0.0;
    for (int c = 0; c < num_free_; ++c) {
      if (!pinned_[c]) norm = std::max(norm, std::abs(gradient[c]));
    }
    return norm;
  }

  // Cost (Ceres' 1/2 sum rho(|r|^2)), Gauss-Newton Hessian J^T J and gradient
  // J^T r of the robust-corrected residuals and the DOF prior, in the compact
  // tangent coordinates.
  bool Evaluate(const Parameters& x, double* cost, Eigen::MatrixXd* hessian,
                Eigen::VectorXd* gradient) {
    hessian->setZero();
    gradient->setZero();
    double total = 0.0;
    ForwardKinematics(x);
    const Eigen::Vector3d root(x.root_translation[0], x.root_translation[1],
                               x.root_translation[2]);
    for (const Observation& o : observations_) {
      // The observed point and d residual / d point: scale * I (3 rows), or
      // the sphere's gradient row.
      const bool offset = o.Rotates();
      const bool ray = o.kind == ObservationKind::kMarkerRay;
      Eigen::Vector3d point = joint_in_world_[o.joint];
      if (offset) point += world_from_joint_[o.joint] * o.offset_in_joint_mm;
      double residuals[3];
      Eigen::Vector3d sphere_gradient = Eigen::Vector3d::Zero();
      int rows = 3;
      if (o.kind == ObservationKind::kMarkerSphere) {
        const Eigen::Vector3d d = o.observed_in_world_mm - point;
        const double distance = std::sqrt(d.squaredNorm() + 1e-6);
        residuals[0] = o.scale * (distance - o.distance_to_joint_mm);
        sphere_gradient = -o.scale * d / distance;
        rows = 1;
      } else if (ray) {
        const Eigen::Vector3d d = point - o.observed_in_world_mm;
        const Eigen::Vector3d across =
            o.scale * (d - o.ray_direction_in_world * o.ray_direction_in_world.dot(d));
        for (int c = 0; c < 3; ++c) residuals[c] = across[c];
      } else {
        for (int c = 0; c < 3; ++c) {
          residuals[c] = o.scale * (point[c] - o.observed_in_world_mm[c]);
        }
      }
      if (!std::isfinite(residuals[0])) return false;
      // This observation's Jacobian in the free tangent coordinates it
      // touches: d point / d DOF is axis x (point - joint) along the chain
      // (the analytic chain cost's derivative, with the forward kinematics
      // shared by all observations); the root rotation's tangent (the
      // QuaternionManifold's, a rotation by twice delta) moves it by
      // 2 delta x (point - root).
      int num_columns = 0;
      const auto add_column = [&](int tangent_index, const Eigen::Vector3d& d_point) {
        const int c = compact_[tangent_index];
        if (c < 0) return;
        columns_[num_columns] = c;
        if (ray) {  // d_residual = scale (I - d d^T)
          jacobian_.col(num_columns) =
              o.scale * (d_point - o.ray_direction_in_world *
                                       o.ray_direction_in_world.dot(d_point));
        } else if (rows == 3) {
          jacobian_.col(num_columns) = o.scale * d_point;  // d_residual = scale I
        } else {
          jacobian_(0, num_columns) = sphere_gradient.dot(d_point);
        }
        ++num_columns;
      };
      const Eigen::Vector3d arm = point - root;
      for (int c = 0; c < 3; ++c) add_column(c, Eigen::Vector3d::Unit(c));
      for (int c = 0; c < 3; ++c) {
        add_column(3 + c, 2.0 * Eigen::Vector3d::Unit(c).cross(arm));
      }
      int chain[kMaxJoints];
      int depth = 0;
      for (int j = o.joint; j >= 0; j = skeleton_.joint(j).parent) chain[depth++] = j;
      for (int i = depth - 1; i >= 0; --i) {
        const int j = chain[i];
        if (j == o.joint && !offset) continue;  // its own DOF do not move it
        const JointDefinition& joint = skeleton_.joint(j);
        const Eigen::Vector3d lever = point - joint_in_world_[j];
        for (size_t k = 0; k < joint.dofs.size(); ++k) {
          const int d = joint.first_dof + static_cast<int>(k);
          add_column(d, axis_in_world_[d].cross(lever));
        }
      }
      // Robust loss: Ceres' corrector (Triggs et al. 2000, 6.8).
      Eigen::Map<Eigen::VectorXd> r(residuals, rows);
      const double sq_norm = r.squaredNorm();
      auto j = jacobian_.leftCols(num_columns);
      if (loss_ != nullptr) {
        double rho[3];
        loss_->Evaluate(sq_norm, rho);
        total += 0.5 * rho[0];
        const double sqrt_rho1 = std::sqrt(rho[1]);
        double residual_scaling = sqrt_rho1;
        double alpha_sq_norm = 0.0;
        if (sq_norm != 0.0 && rho[2] > 0.0) {
          const double d = 1.0 + 2.0 * sq_norm * rho[2] / rho[1];
          const double alpha = 1.0 - std::sqrt(d);
          residual_scaling = sqrt_rho1 / (1.0 - alpha);
          alpha_sq_norm = alpha / sq_norm;
        }
        if (alpha_sq_norm != 0.0) {
          const Eigen::RowVectorXd rt_j = r.transpose() * j.topRows(rows);
          j.topRows(rows) -= alpha_sq_norm * r * rt_j;
        }
        j.topRows(rows) *= sqrt_rho1;
        r *= residual_scaling;
      } else {
        total += 0.5 * sq_norm;
      }
      // J^T J of a 1- or 3-row block by hand: Eigen's GEMM packing costs more
      // than the product at this size.
      const double* jd = jacobian_.data();  // column-major, 3 rows
      for (int a = 0; a < num_columns; ++a) {
        const double* ja = jd + 3 * a;
        double* column =
            hessian->data() + static_cast<Eigen::Index>(columns_[a]) * num_free_;
        if (rows == 1) {
          (*gradient)[columns_[a]] += ja[0] * r[0];
          for (int b = 0; b <= a; ++b) column[columns_[b]] += ja[0] * jd[3 * b];
        } else {
          (*gradient)[columns_[a]] += ja[0] * r[0] + ja[1] * r[1] + ja[2] * r[2];
          for (int b = 0; b <= a; ++b) {
            const double* jb = jd + 3 * b;
            column[columns_[b]] += ja[0] * jb[0] + ja[1] * jb[1] + ja[2] * jb[2];
          }
        }
      }
    }
    // The weak DOF prior (a NormalPrior on every active joint).
    const double prior_weight =
        1.0 / (options_.dof_prior_sigma_rad * options_.dof_prior_sigma_rad);
    for (int d = kNumRootDofs; d < skeleton_.NumDofs(); ++d) {
      const int c = compact_[d];
      if (c < 0) continue;
      const double diff = x.joint_dofs[d - kNumRootDofs] - initial_.dofs[d];
      total += 0.5 * prior_weight * diff * diff;
      (*gradient)[c] += prior_weight * diff;
      (*hessian)(c, c) += prior_weight;
    }
    // The lower triangle was accumulated (columns sorted or not): mirror it.
    for (int a = 0; a < num_free_; ++a) {
      for (int b = 0; b < a; ++b) {
        const double v = (*hessian)(a, b) + (*hessian)(b, a);
        (*hessian)(a, b) = v;
        (*hessian)(b, a) = v;
      }
    }
    *cost = total;
    return std::isfinite(total);
  }

  // Joint positions, frames and DOF axes (world) of the whole skeleton at x:
  // the analytic chain cost's forward pass (Herda et al. 2.1), once for all
  // observations instead of once per chain.
  void ForwardKinematics(const Parameters& x) {
    Eigen::Matrix3d world_from_root;
    ceres::QuaternionToRotation(x.root_quaternion,
                                ceres::ColumnMajorAdapter3x3(world_from_root.data()));
    for (int j = 0; j < skeleton_.NumJoints(); ++j) {
      const JointDefinition& joint = skeleton_.joint(j);
      Eigen::Matrix3d rotation;
      if (joint.parent < 0) {
        rotation = world_from_root;
        joint_in_world_[j] = Eigen::Vector3d(x.root_translation[0], x.root_translation[1],
                                             x.root_translation[2]);
      } else {
        rotation = world_from_joint_[joint.parent];
        const Eigen::Vector3d bone_in_world = rotation * joint.direction_in_parent;
        joint_in_world_[j] =
            joint_in_world_[joint.parent] + bone_in_world * x.bone_lengths[joint.bone];
      }
      for (size_t k = 0; k < joint.dofs.size(); ++k) {
        const DofDefinition& dof = joint.dofs[k];
        const int d = joint.first_dof + static_cast<int>(k);
        axis_in_world_[d] = dof.sign * rotation.col(dof.axis);
        rotation = rotation * PrincipalAxisRotation<double>(
                                  dof.axis, dof.sign * x.joint_dofs[d - kNumRootDofs]);
      }
      world_from_joint_[j] = rotation;
    }
  }

  const SkeletonDefinition& skeleton_;
  const FitterOptions& options_;
  const std::vector<Observation>& observations_;
  const SkeletonState& initial_;
  std::unique_ptr<ceres::LossFunction> loss_;
  ceres::QuaternionManifold quaternion_manifold_;
  std::vector<int> compact_;  // DOF-vector index -> free coordinate, -1 when fixed
  int num_free_ = 0;
  std::vector<bool> pinned_;  // per free coordinate: held on its joint limit
  // The forward kinematics at the point evaluated ([joint], [DOF index]).
  std::vector<Eigen::Vector3d> joint_in_world_;
  std::vector<Eigen::Matrix3d> world_from_joint_;
  std::vector<Eigen::Vector3d> axis_in_world_;
  // Per-observation scratch: its Jacobian in the free coordinates (columns_
  // says which).
  Eigen::Matrix<double, 3, Eigen::Dynamic> jacobian_;
  std::vector<int> columns_;
};

// The fast dense LM for analytic Jacobians (falls back to Ceres when it gives
// up); Ceres for the autodiff reference and bone-length fits.
FitSummary Solve(const SkeletonDefinition& skeleton, const FitterOptions& options,
                 const std::vector<bool>& active, std::vector<Observation>* observations,
                 Parameters* p, const SkeletonState& initial) {
  if (options.analytic_jacobians && !options.fit_bone_lengths) {
    FitSummary summary;
    summary.num_observations = static_cast<int>(observations->size());
    DenseLevenbergMarquardt solver(skeleton, options, active, *observations, initial);
    if (solver.Solve(p, &summary)) return summary;
  }
  BuildCosts(skeleton, options, initial.bone_lengths_mm, observations);
  return SolveWithCeres(skeleton, options, active, *observations, p, initial);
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
    c.kind = ObservationKind::kJointCentre;
    c.joint = o.joint;
    c.observed_in_world_mm = o.position_in_world_mm;
    c.scale = o.weight * inv_sigma;
    costs.push_back(std::move(c));
  }
  const SkeletonState initial = *state;
  Parameters p = ToParameters(skeleton_, *state);
  FitSummary summary = Solve(skeleton_, options_, active_, &costs, &p, initial);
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
    c.observed_in_world_mm = o.position_in_world_mm;
    c.scale = o.weight * inv_sigma;
    if (options_.use_marker_offsets && m.has_offset) {
      c.kind = o.IsRay() ? ObservationKind::kMarkerRay : ObservationKind::kMarkerOffset;
      c.joint = skeleton_.segments()[m.segment].joint;
      c.offset_in_joint_mm = m.offset_in_segment_mm;
      c.ray_direction_in_world = o.ray_direction_in_world.normalized();
    } else if (o.IsRay()) {
      continue;  // the depth along the ray is unknown; a sphere needs a point
    } else if (m.has_distance) {
      c.kind = ObservationKind::kMarkerSphere;
      c.joint = m.joint;
      c.distance_to_joint_mm = m.distance_to_joint_mm;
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
  FitSummary summary = Solve(skeleton_, options_, active_, &costs, &p, initial);
  if (summary.usable) FromParameters(skeleton_, p, state);
  const Pose pose = ComputePose(skeleton_, state->dofs, state->bone_lengths_mm);
  summary.residuals_mm.assign(observations.size(), std::nan(""));
  double sum = 0.0;
  for (const int i : used) {
    const MarkerObservation& o = observations[i];
    const MarkerAttachment& m = model.markers[o.marker];
    double r = 0.0;
    if (options_.use_marker_offsets && m.has_offset) {
      const Eigen::Vector3d d =
          PredictMarker(skeleton_, pose, m) - o.position_in_world_mm;
      const Eigen::Vector3d u = o.ray_direction_in_world.normalized();
      r = o.IsRay() ? (d - u * u.dot(d)).norm() : d.norm();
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

Eigen::VectorXd RootDofsFromMarkers(const SkeletonDefinition& skeleton,
                                    const MarkerModel& model,
                                    const std::vector<MarkerObservation>& observations) {
  Eigen::VectorXd dofs = RestDofs(skeleton);
  Eigen::Vector3d all = Eigen::Vector3d::Zero(), low = all, high = all, left = all,
                  right = all;
  int n_all = 0, n_low = 0, n_high = 0, n_left = 0, n_right = 0;
  for (const MarkerObservation& o : observations) {
    if (o.IsRay()) continue;  // its position is a camera's centre
    const std::string& name = skeleton.joint(model.markers[o.marker].joint).name;
    all += o.position_in_world_mm;
    ++n_all;
    if (name == "pelvis" || name == "l_hip" || name == "r_hip") {
      low += o.position_in_world_mm;
      ++n_low;
    }
    if (name == "neck" || name == "lumbar" || name == "l_shoulder" ||
        name == "r_shoulder") {
      high += o.position_in_world_mm;
      ++n_high;
    }
    if (name.rfind("l_", 0) == 0) {
      left += o.position_in_world_mm;
      ++n_left;
    } else if (name.rfind("r_", 0) == 0) {
      right += o.position_in_world_mm;
      ++n_right;
    }
  }
  const Eigen::Vector3d root = n_low > 0 ? Eigen::Vector3d(low / n_low)
                                         : Eigen::Vector3d(all / std::max(n_all, 1));
  dofs.head<3>() = root;
  if (n_high == 0 || n_left == 0 || n_right == 0) return dofs;
  const Eigen::Vector3d z = (high / n_high - root).normalized();
  Eigen::Vector3d y = left / n_left - right / n_right;
  y = (y - y.dot(z) * z).normalized();
  Eigen::Matrix3d world_from_root;
  world_from_root.col(0) = y.cross(z);
  world_from_root.col(1) = y;
  world_from_root.col(2) = z;
  dofs.segment<3>(3) = RotationVectorFromRotation(world_from_root);
  return dofs;
}

}  // namespace skeltrack
