#include "core/calibration/skeleton_fit.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <algorithm>
#include <memory>

#include "core/skeleton/forward_kinematics.h"

namespace skeltrack {
namespace {

// The kinematic chain from the root to one joint. Parameter blocks, in
// order: the frame's DOF vector (NumDofs(): one block per frame, so the Schur
// complement eliminates frames), each chain bone (1 each, the bones ending at
// joints[1..]), and the offset (3) when the point is a marker.
struct Chain {
  std::vector<int> joints;  // root first, frame joint last
  bool with_offset = false;
};

Chain MakeChain(const SkeletonDefinition& skeleton, int frame_joint, bool with_offset) {
  Chain chain;
  for (int j = frame_joint; j >= 0; j = skeleton.joint(j).parent)
    chain.joints.push_back(j);
  std::reverse(chain.joints.begin(), chain.joints.end());
  chain.with_offset = with_offset;
  return chain;
}

// Residual (predicted - observed) / sigma of one point through its chain:
// the frame joint's centre, plus its rotation times the offset for a marker.
struct ChainResidual {
  const SkeletonDefinition* skeleton;
  Chain chain;
  Eigen::Vector3d observed_mm;
  double inv_sigma;

  template <typename T>
  bool operator()(T const* const* blocks, T* residual) const {
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    using Mat3 = Eigen::Matrix<T, 3, 3>;
    // blocks[0]: the frame's whole DOF vector; then the chain bones; the offset.
    const T* all_dofs = blocks[0];
    int b = 1;
    const T* root_t = all_dofs;
    const T* root_r = all_dofs + 3;
    std::vector<const T*> dofs(chain.joints.size(), nullptr);
    for (size_t i = 0; i < chain.joints.size(); ++i) {
      const JointDefinition& joint = skeleton->joint(chain.joints[i]);
      if (!joint.dofs.empty()) dofs[i] = all_dofs + joint.first_dof;
    }
    Vec3 position(root_t[0], root_t[1], root_t[2]);
    Mat3 rotation = RotationFromRotationVector<T>(root_r);
    for (size_t i = 0; i < chain.joints.size(); ++i) {
      const JointDefinition& joint = skeleton->joint(chain.joints[i]);
      if (i > 0) {
        const T length = blocks[b++][0];
        position += rotation * (joint.direction_in_parent.cast<T>() * length);
      }
      if (dofs[i] != nullptr) rotation = rotation * JointLocalRotation<T>(joint, dofs[i]);
    }
    Vec3 predicted = position;
    if (chain.with_offset) {
      const T* offset = blocks[b++];
      predicted += rotation * Vec3(offset[0], offset[1], offset[2]);
    }
    for (int k = 0; k < 3; ++k)
      residual[k] = (predicted(k) - T(observed_mm(k))) * T(inv_sigma);
    return true;
  }
};

// (length - prior) / (fraction * prior).
struct BonePriorResidual {
  double prior_mm;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* length, T* residual) const {
    residual[0] = (length[0] - T(prior_mm)) * T(inv_sigma);
    return true;
  }
};

// Hands every iteration to a FitIterationCallback; SOLVER_ABORT when it
// returns false (Ceres' documented way to cancel a solve).
class IterationHook : public ceres::IterationCallback {
 public:
  explicit IterationHook(const FitIterationCallback& callback) : callback_(callback) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    if (!callback_ || callback_(summary.iteration)) return ceres::SOLVER_CONTINUE;
    aborted_ = true;
    return ceres::SOLVER_ABORT;
  }
  bool aborted() const { return aborted_; }

 private:
  const FitIterationCallback& callback_;
  bool aborted_ = false;
};

}  // namespace

std::string SkeletonFitOptions::Check() const {
  if (!(marker_sigma_mm > 0.0 && marker_sigma_mm <= 1000.0)) {
    return "marker_sigma_mm must be in (0, 1000]";
  }
  if (!(joint_centre_sigma_mm > 0.0 && joint_centre_sigma_mm <= 1000.0)) {
    return "joint_centre_sigma_mm must be in (0, 1000]";
  }
  if (!(huber_sigmas > 0.0 && huber_sigmas <= 1000.0))
    return "huber_sigmas must be in (0, 1000]";
  if (!(bone_prior_fraction > 0.0 && bone_prior_fraction <= 10.0)) {
    return "bone_prior_fraction must be in (0, 10]";
  }
  for (double f : bone_prior_fractions) {
    if (!(f > 0.0 && f <= 10.0)) return "bone_prior_fractions must be in (0, 10]";
  }
  if (max_iterations < 1 || max_iterations > 10000)
    return "max_iterations must be in [1, 10000]";
  if (!(initial_trust_region_radius > 0.0 && initial_trust_region_radius <= 1e16)) {
    return "initial_trust_region_radius must be in (0, 1e16]";
  }
  return "";
}

SkeletonFitSummary FitSkeleton(const SkeletonDefinition& skeleton,
                               const std::vector<FitObservation>& marker_observations,
                               const std::vector<FitObservation>& joint_observations,
                               const SkeletonFitOptions& options,
                               std::vector<Eigen::VectorXd>* frame_dofs,
                               Eigen::VectorXd* bone_lengths_mm,
                               std::vector<FitMarker>* markers,
                               const Eigen::VectorXd& bone_prior_mm,
                               const FitIterationCallback& on_iteration) {
  CHECK_EQ(options.Check(), "");
  CHECK(frame_dofs != nullptr && bone_lengths_mm != nullptr);
  CHECK_EQ(bone_lengths_mm->size(), skeleton.NumBones());
  for (const Eigen::VectorXd& d : *frame_dofs) CHECK_EQ(d.size(), skeleton.NumDofs());
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  // One loss shared by every block; the problem deletes it once.
  ceres::LossFunction* loss = new ceres::HuberLoss(options.huber_sigmas);

  std::vector<uint8_t> active(skeleton.NumJoints(),
                              options.active_joints.empty() ? 1 : 0);
  for (int j : options.active_joints) active[j] = 1;

  std::vector<uint8_t> frame_used(frame_dofs->size(), 0);
  auto add = [&](const FitObservation& obs, int frame_joint, double* offset,
                 double sigma) {
    Chain chain = MakeChain(skeleton, frame_joint, offset != nullptr);
    Eigen::VectorXd& dofs = (*frame_dofs)[obs.frame];
    frame_used[obs.frame] = 1;
    std::vector<double*> blocks = {dofs.data()};
    std::vector<int> sizes = {skeleton.NumDofs()};
    std::vector<double*> bone_blocks;
    for (size_t i = 1; i < chain.joints.size(); ++i) {
      bone_blocks.push_back(bone_lengths_mm->data() +
                            skeleton.joint(chain.joints[i]).bone);
    }
    for (double* p : bone_blocks) {
      blocks.push_back(p);
      sizes.push_back(1);
    }
    if (offset != nullptr) {
      blocks.push_back(offset);
      sizes.push_back(3);
    }
    auto* cost = new ceres::DynamicAutoDiffCostFunction<ChainResidual, 48>(
        new ChainResidual{&skeleton, chain, obs.position_in_world_mm, 1.0 / sigma});
    for (int size : sizes) cost->AddParameterBlock(size);
    cost->SetNumResiduals(3);
    problem.AddResidualBlock(cost, loss, blocks);
    for (double* p : bone_blocks) {
      if (!options.fit_bone_lengths) {
        problem.SetParameterBlockConstant(p);
      } else {
        problem.SetParameterLowerBound(p, 0, 1.0);
      }
    }
    if (offset != nullptr && !options.fit_marker_offsets) {
      problem.SetParameterBlockConstant(offset);
    }
  };

  for (const FitObservation& obs : joint_observations) {
    add(obs, obs.target, nullptr, options.joint_centre_sigma_mm * obs.sigma_scale);
  }
  if (markers != nullptr) {
    for (const FitObservation& obs : marker_observations) {
      FitMarker& marker = (*markers)[obs.target];
      add(obs, marker.segment_joint, marker.offset_in_segment_mm.data(),
          options.marker_sigma_mm * obs.sigma_scale);
    }
  }
  // Joint limits as bounds; inactive joints' DOF held by a SubsetManifold.
  std::vector<int> constant_dofs;
  for (int j = 0; j < skeleton.NumJoints(); ++j) {
    if (active[j]) continue;
    const JointDefinition& joint = skeleton.joint(j);
    for (size_t k = 0; k < joint.dofs.size(); ++k)
      constant_dofs.push_back(joint.first_dof + k);
  }
  auto* ordering = new ceres::ParameterBlockOrdering;
  for (size_t f = 0; f < frame_dofs->size(); ++f) {
    if (!frame_used[f]) continue;
    double* p = (*frame_dofs)[f].data();
    for (int j = 0; j < skeleton.NumJoints(); ++j) {
      const JointDefinition& joint = skeleton.joint(j);
      for (size_t k = 0; k < joint.dofs.size(); ++k) {
        const int index = joint.first_dof + static_cast<int>(k);
        problem.SetParameterLowerBound(p, index, joint.dofs[k].min_rad);
        problem.SetParameterUpperBound(p, index, joint.dofs[k].max_rad);
      }
    }
    if (!constant_dofs.empty()) {
      problem.SetManifold(p,
                          new ceres::SubsetManifold(skeleton.NumDofs(), constant_dofs));
    }
    ordering->AddElementToGroup(p, 0);
  }
  auto fraction = [&](int b) {
    return options.bone_prior_fractions.empty() ? options.bone_prior_fraction
                                                : options.bone_prior_fractions[b];
  };
  CHECK(options.bone_prior_fractions.empty() ||
        static_cast<int>(options.bone_prior_fractions.size()) == skeleton.NumBones());
  if (options.fit_bone_lengths && bone_prior_mm.size() == skeleton.NumBones()) {
    for (int b = 0; b < skeleton.NumBones(); ++b) {
      double* p = bone_lengths_mm->data() + b;
      if (!problem.HasParameterBlock(p) || !(bone_prior_mm(b) > 0.0)) continue;
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<BonePriorResidual, 1, 1>(new BonePriorResidual{
              bone_prior_mm(b), 1.0 / (fraction(b) * bone_prior_mm(b))}),
          nullptr, p);
    }
  }
  SkeletonFitSummary out;
  if (problem.NumResidualBlocks() == 0) {
    out.message = "no observations";
    return out;
  }
  ceres::Solver::Options solver;
  solver.max_num_iterations = options.max_iterations;
  solver.initial_trust_region_radius = options.initial_trust_region_radius;
  // Bones and offsets form the reduced system; frames are eliminated.
  std::vector<double*> shared_blocks;
  problem.GetParameterBlocks(&shared_blocks);
  for (double* p : shared_blocks) {
    if (!ordering->IsMember(p)) ordering->AddElementToGroup(p, 1);
  }
  if (ordering->NumGroups() > 1) {
    solver.linear_solver_ordering.reset(ordering);
    solver.linear_solver_type = ceres::DENSE_SCHUR;
  } else {
    delete ordering;
    solver.linear_solver_type = ceres::DENSE_QR;
  }
  solver.num_threads = 1;
  solver.logging_type = ceres::SILENT;
  IterationHook hook(on_iteration);
  if (on_iteration) solver.callbacks.push_back(&hook);
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  out.aborted = hook.aborted();
  out.usable = summary.IsSolutionUsable();
  out.iterations = static_cast<int>(summary.iterations.size());
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  if (!summary.iterations.empty())
    out.final_trust_region_radius = summary.iterations.back().trust_region_radius;
  out.message = summary.BriefReport();
  return out;
}

Eigen::VectorXd InitialRootDofs(const SkeletonDefinition& skeleton,
                                const Eigen::Vector3d& pelvis_mm,
                                const Eigen::Vector3d& l_hip_mm,
                                const Eigen::Vector3d& r_hip_mm,
                                const Eigen::Vector3d& above_mm) {
  Eigen::VectorXd dofs = Eigen::VectorXd::Zero(skeleton.NumDofs());
  dofs.head<3>() = pelvis_mm;
  Eigen::Vector3d y = l_hip_mm - r_hip_mm;
  Eigen::Vector3d up = above_mm - pelvis_mm;
  if (y.norm() < 1e-6 || up.norm() < 1e-6) return dofs;
  y.normalize();
  Eigen::Vector3d x = y.cross(up);
  if (x.norm() < 1e-6) return dofs;
  x.normalize();
  const Eigen::Vector3d z = x.cross(y);
  Eigen::Matrix3d world_from_root;
  world_from_root << x, y, z;
  dofs.segment<3>(3) = RotationVectorFromRotation(world_from_root);
  return dofs;
}

}  // namespace skeltrack
