#include "core/calibration/posture_restarts.h"

#include <fmt/format.h>
#include <glog/logging.h>

#include <cmath>

#include "core/calibration/rigid_transform.h"
#include "core/skeleton/forward_kinematics.h"

namespace skeltrack {
namespace {

// Sum of squared residuals of the observations of each limb (-1 for a limb
// without observations).
std::vector<double> LimbSquaredResiduals(const std::vector<int>& joint_limb,
                                         int num_limbs,
                                         const std::vector<int>& observation_joints,
                                         const FitSummary& summary,
                                         std::vector<int>* counts) {
  std::vector<double> out(num_limbs, 0.0);
  counts->assign(num_limbs, 0);
  for (size_t i = 0; i < observation_joints.size() && i < summary.residuals_mm.size();
       ++i) {
    const int j = observation_joints[i];
    if (j < 0 || joint_limb[j] < 0) continue;
    out[joint_limb[j]] += summary.residuals_mm[i] * summary.residuals_mm[i];
    ++(*counts)[joint_limb[j]];
  }
  return out;
}

}  // namespace

std::string PostureRestartOptions::Check() const {
  if (!(limb_residual_mm > 0.0 && limb_residual_mm <= 1000.0)) {
    return "limb_residual_mm must be in (0, 1000]";
  }
  if (range_fractions.empty() || range_fractions.size() > 5) {
    return "range_fractions must hold 1 to 5 values";
  }
  for (double f : range_fractions) {
    if (!(f >= 0.0 && f <= 1.0)) return "range_fractions must be in [0, 1]";
  }
  return "";
}

std::vector<std::vector<int>> SkeletonLimbs(const SkeletonDefinition& skeleton) {
  std::vector<std::vector<int>> limbs;
  for (int j = 0; j < skeleton.NumJoints(); ++j) {
    const int parent = skeleton.joint(j).parent;
    if (parent < 0 || skeleton.Children(parent).size() < 2) continue;
    std::vector<int> chain = {j};
    bool unbranched = true;
    for (int k = j; !skeleton.Children(k).empty(); k = skeleton.Children(k).front()) {
      if (skeleton.Children(k).size() > 1) {
        unbranched = false;
        break;
      }
      chain.push_back(skeleton.Children(k).front());
    }
    if (unbranched && !skeleton.joint(j).dofs.empty()) limbs.push_back(std::move(chain));
  }
  return limbs;
}

PostureRestartSummary FitWithPostureRestarts(
    const SkeletonDefinition& skeleton,
    const std::function<FitSummary(SkeletonState*)>& fit,
    const std::vector<int>& observation_joints, const PostureRestartOptions& options,
    SkeletonState* state) {
  CHECK_EQ(options.Check(), "");
  CHECK(state != nullptr);
  PostureRestartSummary out;
  out.fit = fit(state);
  if (!out.fit.usable) return out;
  const std::vector<std::vector<int>> limbs = SkeletonLimbs(skeleton);
  std::vector<int> joint_limb(skeleton.NumJoints(), -1);
  for (size_t l = 0; l < limbs.size(); ++l) {
    for (int j : limbs[l]) joint_limb[j] = static_cast<int>(l);
  }
  const int num_limbs = static_cast<int>(limbs.size());
  std::vector<int> counts;
  const std::vector<double> warm_sq =
      LimbSquaredResiduals(joint_limb, num_limbs, observation_joints, out.fit, &counts);
  std::vector<int> bad;
  for (int l = 0; l < num_limbs; ++l) {
    if (counts[l] > 0 && std::sqrt(warm_sq[l] / counts[l]) > options.limb_residual_mm) {
      bad.push_back(l);
    }
  }
  if (bad.empty()) return out;
  out.restarted_limbs = static_cast<int>(bad.size());

  const SkeletonState warm = *state;
  const Eigen::VectorXd& lower = skeleton.DofLowerBounds();
  const Eigen::VectorXd& upper = skeleton.DofUpperBounds();
  const int num_values = static_cast<int>(options.range_fractions.size());
  int max_root_dofs = 0;
  for (int l : bad) {
    max_root_dofs = std::max(
        max_root_dofs, static_cast<int>(skeleton.joint(limbs[l].front()).dofs.size()));
  }
  int num_starts = 1;
  for (int d = 0; d < max_root_dofs; ++d) num_starts *= num_values;
  // Per bad limb: the best limb residual so far and the DOF that gave it.
  std::vector<double> best_sq(bad.size());
  std::vector<Eigen::VectorXd> best_dofs(bad.size(), warm.dofs);
  for (size_t i = 0; i < bad.size(); ++i) best_sq[i] = warm_sq[bad[i]];
  for (int start = 0; start < num_starts; ++start) {
    SkeletonState trial = warm;
    for (int l : bad) {
      const JointDefinition& root = skeleton.joint(limbs[l].front());
      int code = start;
      for (size_t d = 0; d < root.dofs.size(); ++d) {
        const int k = root.first_dof + static_cast<int>(d);
        const double t = options.range_fractions[code % num_values];
        code /= num_values;
        trial.dofs(k) = lower(k) + t * (upper(k) - lower(k));
      }
    }
    const FitSummary s = fit(&trial);
    if (!s.usable) continue;
    std::vector<int> trial_counts;
    const std::vector<double> sq =
        LimbSquaredResiduals(joint_limb, num_limbs, observation_joints, s, &trial_counts);
    for (size_t i = 0; i < bad.size(); ++i) {
      if (sq[bad[i]] < best_sq[i]) {
        best_sq[i] = sq[bad[i]];
        best_dofs[i] = trial.dofs;
      }
    }
  }
  // The warm-started posture with every improved limb taken from its best
  // start, fitted once more; kept when its cost is lower.
  SkeletonState composed = warm;
  for (size_t i = 0; i < bad.size(); ++i) {
    if (best_sq[i] >= warm_sq[bad[i]]) continue;
    ++out.improved_limbs;
    for (int j : limbs[bad[i]]) {
      const JointDefinition& joint = skeleton.joint(j);
      for (size_t d = 0; d < joint.dofs.size(); ++d) {
        composed.dofs(joint.first_dof + d) = best_dofs[i](joint.first_dof + d);
      }
    }
  }
  if (out.improved_limbs == 0) return out;
  const FitSummary s = fit(&composed);
  if (s.usable && s.final_cost < out.fit.final_cost) {
    *state = composed;
    out.fit = s;
    out.restarts_kept = true;
  }
  return out;
}

std::vector<int> MarkerObservationJoints(
    const SkeletonDefinition& skeleton, const MarkerModel& model,
    const std::vector<MarkerObservation>& observations) {
  std::vector<int> out;
  out.reserve(observations.size());
  for (const MarkerObservation& o : observations) {
    const int segment = model.markers[o.marker].segment;
    out.push_back(segment >= 0 ? skeleton.segments()[segment].joint : -1);
  }
  return out;
}

bool AlignRootToMarkers(const SkeletonDefinition& skeleton, const MarkerModel& model,
                        const std::vector<MarkerObservation>& observations,
                        const Eigen::VectorXd& bone_lengths_mm, Eigen::VectorXd* dofs) {
  CHECK(dofs != nullptr);
  const Pose pose = ComputePose(skeleton, *dofs, bone_lengths_mm);
  std::vector<Eigen::Vector3d> predicted, observed;
  for (const MarkerObservation& o : observations) {
    predicted.push_back(PredictMarker(skeleton, pose, model.markers[o.marker]));
    observed.push_back(o.position_in_world_mm);
  }
  const std::optional<Eigen::Isometry3d> world_from_old =
      FitRigidTransform(predicted, observed);
  if (!world_from_old) return false;
  const Eigen::Matrix3d rotation = world_from_old->linear();
  const Eigen::Vector3d translation = world_from_old->translation();
  const Eigen::Vector3d root_mm = dofs->head<3>();
  const Eigen::Vector3d rotation_vector = dofs->segment<3>(3);
  const Eigen::Matrix3d root_rotation =
      RotationFromRotationVector<double>(rotation_vector.data());
  dofs->head<3>() = rotation * root_mm + translation;
  dofs->segment<3>(3) = RotationVectorFromRotation(rotation * root_rotation);
  return true;
}

}  // namespace skeltrack
