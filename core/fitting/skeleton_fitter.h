#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/skeleton/forward_kinematics.h"
#include "core/skeleton/marker_model.h"
#include "core/skeleton/skeleton.h"
#include "core/util/option_registry.h"

namespace skeltrack {

// Robust loss applied to each observation's residual (Ceres' loss functions).
enum class RobustLoss { kNone, kHuber, kCauchy };
std::string_view ToString(RobustLoss loss);
std::optional<RobustLoss> RobustLossFromString(std::string_view text);

// Options of the per-frame skeleton fit (Herda et al. 3.3 step 3 and 2.4).
struct FitterOptions {
  // Robust loss against a wrong observation; scale in mm of the residual.
  RobustLoss loss = RobustLoss::kCauchy;
  double loss_scale_mm = 15.0;  // (0, 1000] mm
  // Solver iterations per frame, [1, 1000].
  int max_iterations = 30;
  // Relative cost decrease at which a frame stops, (0, 1).
  double function_tolerance = 1e-7;
  // Also fit bone lengths (calibration); they stay near their prior values.
  bool fit_bone_lengths = false;
  // Prior on bone lengths when fitted: sigma (mm) of the pull towards the
  // initial lengths, (0, 1e6]; and their relative bounds around them, (0, 1).
  double bone_length_prior_sigma_mm = 50.0;
  double bone_length_relative_bound = 0.3;
  // Weak prior pulling every joint DOF towards its warm-start value (rad): it
  // only decides directions the observations leave free, (0, 1e6].
  double dof_prior_sigma_rad = 10.0;
  // Markers: use the local offset where estimated (true) or always the
  // paper's sphere of marker-to-joint distance (false).
  bool use_marker_offsets = true;
  // Noise of an observation, mm, (0, 1000]: residuals are divided by it.
  double observation_sigma_mm = 5.0;
  // Analytic Jacobians (fast, the default: solved by the fitter's dense
  // Levenberg-Marquardt, handing over to Ceres without convergence) or Ceres
  // autodiff of the templated functors (the reference, always Ceres); both
  // give the same fit.
  bool analytic_jacobians = true;
  // The dense LM projects a step that leaves the joint limits onto them and
  // carries on (projected Newton, Bertsekas 1982; the per-frame tracking fit:
  // it reaches a cost at most Ceres' in a fraction of the time), else Ceres
  // takes over from the start at such a step (the calibration's setting,
  // whose tests are tuned to Ceres' fits there).
  bool project_joint_limits = false;
  // The dense LM stops, without evaluating it, at an undamped step whose
  // predicted cost decrease is below function_tolerance (the step that only
  // confirms convergence of a warm-started frame; the cost differs by about
  // function_tolerance). Off: Ceres' rule, the step is evaluated.
  bool stop_on_small_predicted_step = false;

  // "" when valid, else a readable message naming the field.
  std::string Check() const;
  // The numeric fields, for the CLI, config files and the studio.
  static const OptionRegistry<FitterOptions>& Registry();
};

// An observed joint centre (calibration: from the centre-of-rotation fits).
struct JointObservation {
  int joint = -1;
  Eigen::Vector3d position_in_world_mm = Eigen::Vector3d::Zero();
  double weight = 1.0;  // multiplies the residual
};

// An observed, identified marker (index into the MarkerModel).
struct MarkerObservation {
  int marker = -1;
  Eigen::Vector3d position_in_world_mm = Eigen::Vector3d::Zero();
  double weight = 1.0;  // multiplies the residual
  // Non-zero for a marker one camera sees: position_in_world_mm is then a
  // point of the camera's ray (its centre) and this the ray's direction; the
  // residual is the marker's distance from the ray (MarkerRayCost). Only a
  // marker with a local offset (and use_marker_offsets) is fitted so; a
  // sphere says nothing across a ray.
  Eigen::Vector3d ray_direction_in_world = Eigen::Vector3d::Zero();
  bool IsRay() const { return ray_direction_in_world.squaredNorm() > 0.0; }
};

// Skeleton state: the NumDofs() DOF vector (see kNumRootDofs) and NumBones()
// bone lengths (mm).
struct SkeletonState {
  Eigen::VectorXd dofs;
  Eigen::VectorXd bone_lengths_mm;
};

// What one fit did.
struct FitSummary {
  bool converged = false;  // Ceres reported convergence
  bool usable = false;     // enough observations and a finite result
  int iterations = 0;
  int num_observations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  double rms_residual_mm = 0.0;      // over observations, without the robust loss
  std::vector<double> residuals_mm;  // per observation (same order as input)
  std::string message;               // Ceres' message or why the fit was skipped
};

// Per-frame least-squares fit of the skeleton's DOF (and optionally bone
// lengths) to joint centres or markers with Ceres (Herda et al. 3.3 step 3,
// 2.4 "fit the skeleton"). The root rotation is a unit quaternion on
// ceres::QuaternionManifold; joint DOF are bounded by the joint limits; each
// observation has its own robust loss; DOF of inactive joints stay at their
// warm-start values. Bone-length fits and the autodiff reference run Ceres;
// the per-frame case runs a dense LM with Ceres' rules and falls back to
// Ceres (see analytic_jacobians). A fit keeps no state between calls, so a
// reused fitter gives what a fresh one gives; not thread-safe.
class SkeletonFitter {
 public:
  SkeletonFitter(const SkeletonDefinition& skeleton, const FitterOptions& options);

  // Restrict the free DOF to these joints (the root's 6 global DOF are free
  // when the root is listed). Empty: all joints active.
  void SetActiveJoints(const std::vector<int>& joints);
  // The paper's 10 active joints (skeleton.few_observation_active_joints()).
  void UseFewObservationActiveJoints();
  const std::vector<bool>& active_joints() const { return active_; }

  // Fits to joint centres starting from *state (warm start), writes the
  // result back. Joint DOF outside the limits are clamped first.
  FitSummary FitJoints(const std::vector<JointObservation>& observations,
                       SkeletonState* state) const;
  // Fits to identified markers through the marker model: local-offset
  // residuals (3-D) where estimated and enabled, else the sphere residual
  // |marker - joint| - distance (1-D).
  FitSummary FitMarkers(const MarkerModel& model,
                        const std::vector<MarkerObservation>& observations,
                        SkeletonState* state) const;

  const FitterOptions& options() const { return options_; }
  const SkeletonDefinition& skeleton() const { return skeleton_; }

 private:
  const SkeletonDefinition& skeleton_;
  FitterOptions options_;
  std::vector<bool> active_;
};

// A rough posture from identified markers, to start a first fit where no
// earlier frame does: the rest posture with the root at the mean of the
// pelvis and hip markers (all markers when none), its z towards the trunk
// markers (lumbar, neck, shoulders) and its y from the right-side (r_*) to
// the left-side (l_*) markers; the root stays unrotated when a side is
// missing. As the tracker's first frame (Herda et al. 2.4 start from a
// labelled first frame).
Eigen::VectorXd RootDofsFromMarkers(const SkeletonDefinition& skeleton,
                                    const MarkerModel& model,
                                    const std::vector<MarkerObservation>& observations);

}  // namespace skeltrack
