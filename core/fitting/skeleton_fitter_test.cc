#include "core/fitting/skeleton_fitter.h"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "core/fitting/synthetic_markers.h"

namespace skeltrack {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

class SkeletonFitterTest : public ::testing::Test {
 protected:
  SkeletonFitterTest()
      : s_(DefaultSkeleton()),
        lengths_(s_.DefaultBoneLengths(1720.0)),
        truth_(RandomPosture(s_, Eigen::Vector3d(300.0, 150.0, 900.0), 0.5, 21)),
        pose_(ComputePose(s_, truth_, lengths_)),
        model_(SyntheticMarkerModel(s_, lengths_, 41, 4)) {}

  // The truth perturbed by up to `amount_rad` per DOF and 30 mm: a warm start.
  SkeletonState WarmStart(double amount_rad, uint32_t seed) const {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    SkeletonState state{truth_, lengths_};
    for (int d = 0; d < 3; ++d) state.dofs[d] += 30.0 * u(rng);
    for (int d = 3; d < s_.NumDofs(); ++d) state.dofs[d] += amount_rad * u(rng);
    state.dofs = ClampToLimits(s_, state.dofs);
    return state;
  }

  std::vector<MarkerObservation> MarkerObservations() const {
    std::vector<MarkerObservation> obs;
    for (int m = 0; m < model_.NumMarkers(); ++m) {
      obs.push_back({m, PredictMarker(s_, pose_, model_.markers[m]), 1.0});
    }
    return obs;
  }

  double MaxJointError(const SkeletonState& state, bool with_end_sites = true) const {
    const Pose fitted = ComputePose(s_, state.dofs, state.bone_lengths_mm);
    double worst = 0.0;
    for (int j = 0; j < s_.NumJoints(); ++j) {
      worst = std::max(worst,
                       (fitted.joint_in_world_mm[j] - pose_.joint_in_world_mm[j]).norm());
    }
    for (int e = 0; with_end_sites && e < s_.NumEndSites(); ++e) {
      worst = std::max(
          worst, (fitted.end_site_in_world_mm[e] - pose_.end_site_in_world_mm[e]).norm());
    }
    return worst;
  }

  const SkeletonDefinition& s_;
  Eigen::VectorXd lengths_;
  Eigen::VectorXd truth_;
  Pose pose_;
  MarkerModel model_;
};

TEST_F(SkeletonFitterTest, OptionsCheckAndRegistry) {
  FitterOptions options;
  EXPECT_EQ(options.Check(), "");
  options.loss_scale_mm = -1.0;
  EXPECT_NE(options.Check().find("fit-loss-scale"), std::string::npos);
  options = FitterOptions{};
  options.max_iterations = 0;
  EXPECT_NE(options.Check().find("fit-max-iterations"), std::string::npos);
  EXPECT_GE(FitterOptions::Registry().fields.size(), 8u);
  EXPECT_EQ(RobustLossFromString("huber"), RobustLoss::kHuber);
  EXPECT_EQ(ToString(RobustLoss::kCauchy), "cauchy");
  EXPECT_FALSE(RobustLossFromString("tukey").has_value());
}

TEST_F(SkeletonFitterTest, RecoversPostureFromMarkers) {
  SkeletonFitter fitter(s_, FitterOptions{});
  SkeletonState state = WarmStart(0.15, 1);
  const FitSummary summary = fitter.FitMarkers(model_, MarkerObservations(), &state);
  EXPECT_TRUE(summary.usable) << summary.message;
  EXPECT_EQ(summary.num_observations, 41);
  EXPECT_LT(summary.rms_residual_mm, 1e-3);
  EXPECT_LT(MaxJointError(state), 1e-2);
  // Every DOF is determined by 41 markers on 15 segments.
  const Pose fitted = ComputePose(s_, state.dofs, lengths_);
  for (int j = 0; j < s_.NumJoints(); ++j) {
    EXPECT_LT((fitted.world_from_joint[j] - pose_.world_from_joint[j]).norm(), 1e-4)
        << s_.joint(j).name;
  }
  for (int d = kNumRootDofs; d < s_.NumDofs(); ++d) {
    EXPECT_NEAR(state.dofs[d], truth_[d], 1e-4) << s_.DofName(d);
  }
}

TEST_F(SkeletonFitterTest, RecoversJointPositionsFromJointCentres) {
  std::vector<JointObservation> obs;
  for (int j = 0; j < s_.NumJoints(); ++j)
    obs.push_back({j, pose_.joint_in_world_mm[j], 1.0});
  SkeletonFitter fitter(s_, FitterOptions{});
  SkeletonState state = WarmStart(0.15, 2);
  const FitSummary summary = fitter.FitJoints(obs, &state);
  EXPECT_TRUE(summary.usable) << summary.message;
  EXPECT_LT(summary.rms_residual_mm, 1e-3);
  const Pose fitted = ComputePose(s_, state.dofs, lengths_);
  for (int j = 0; j < s_.NumJoints(); ++j) {
    EXPECT_LT((fitted.joint_in_world_mm[j] - pose_.joint_in_world_mm[j]).norm(), 1e-2)
        << s_.joint(j).name;
  }
  // Elbow and knee flexion are determined by joint centres.
  for (const char* dof : {"l_elbow.flexion", "r_knee.flexion", "l_hip.flexion"}) {
    EXPECT_NEAR(state.dofs[s_.FindDof(dof)], truth_[s_.FindDof(dof)], 1e-4) << dof;
  }
}

TEST_F(SkeletonFitterTest, FewObservationActiveJointsKeepOthersFixed) {
  // The paper's calibration fit: 13 key joint centres, 10 active joints.
  std::vector<JointObservation> obs;
  for (const char* name :
       {"pelvis", "l_shoulder", "r_shoulder", "l_elbow", "r_elbow", "l_wrist", "r_wrist",
        "l_hip", "r_hip", "l_knee", "r_knee", "l_ankle", "r_ankle"}) {
    const int j = s_.FindJoint(name);
    obs.push_back({j, pose_.joint_in_world_mm[j], 1.0});
  }
  SkeletonFitter fitter(s_, FitterOptions{});
  fitter.UseFewObservationActiveJoints();
  EXPECT_FALSE(fitter.active_joints()[s_.FindJoint("l_wrist")]);
  EXPECT_TRUE(fitter.active_joints()[s_.FindJoint("l_knee")]);
  SkeletonState state = WarmStart(0.1, 3);
  const SkeletonState start = state;
  const FitSummary summary = fitter.FitJoints(obs, &state);
  EXPECT_TRUE(summary.usable);
  EXPECT_LT(summary.rms_residual_mm, 1e-2);
  for (const char* dof : {"l_wrist.flexion", "neck.flexion", "r_ankle.inversion"}) {
    EXPECT_DOUBLE_EQ(state.dofs[s_.FindDof(dof)], start.dofs[s_.FindDof(dof)]) << dof;
  }
  EXPECT_NEAR(state.dofs[s_.FindDof("l_knee.flexion")],
              truth_[s_.FindDof("l_knee.flexion")], 1e-4);
}

TEST_F(SkeletonFitterTest, RobustLossRejectsOneWrongMarker) {
  std::vector<MarkerObservation> obs = MarkerObservations();
  obs[7].position_in_world_mm += Eigen::Vector3d(150.0, -120.0, 90.0);  // a swap or ghost
  FitterOptions robust;
  robust.loss = RobustLoss::kCauchy;
  SkeletonState state = WarmStart(0.1, 4);
  SkeletonFitter(s_, robust).FitMarkers(model_, obs, &state);
  const double robust_error = MaxJointError(state);
  FitterOptions plain = robust;
  plain.loss = RobustLoss::kNone;
  SkeletonState plain_state = WarmStart(0.1, 4);
  const FitSummary plain_summary =
      SkeletonFitter(s_, plain).FitMarkers(model_, obs, &plain_state);
  const double plain_error = MaxJointError(plain_state);
  EXPECT_LT(robust_error, 3.0);
  EXPECT_GT(plain_error, 2.0 * robust_error);
  // The wrong marker stands out in the residuals of the robust fit.
  SkeletonState again = WarmStart(0.1, 4);
  const FitSummary summary = SkeletonFitter(s_, robust).FitMarkers(model_, obs, &again);
  EXPECT_GT(summary.residuals_mm[7], 150.0);
  EXPECT_EQ(plain_summary.residuals_mm.size(), obs.size());
}

TEST_F(SkeletonFitterTest, JointLimitsAreRespected) {
  // Observed ankle in front of the knee: a hyperextended knee, beyond -15 deg.
  SkeletonState state{RestDofs(s_), lengths_};
  state.dofs[2] = 1000.0;
  const Pose rest = ComputePose(s_, state.dofs, lengths_);
  const int knee = s_.FindJoint("l_knee");
  const int ankle = s_.FindJoint("l_ankle");
  const double shank = lengths_[s_.joint(ankle).bone];
  std::vector<JointObservation> obs;
  for (int j = 0; j < s_.NumJoints(); ++j) {
    if (j == ankle) continue;
    obs.push_back({j, rest.joint_in_world_mm[j], 1.0});
  }
  obs.push_back(
      {ankle, rest.joint_in_world_mm[knee] + Eigen::Vector3d(shank, 0, 0), 1.0});
  FitterOptions options;
  options.loss = RobustLoss::kNone;
  SkeletonFitter fitter(s_, options);
  fitter.SetActiveJoints({s_.FindJoint("l_knee")});
  const FitSummary summary = fitter.FitJoints(obs, &state);
  EXPECT_TRUE(summary.usable);
  const int flexion = s_.FindDof("l_knee.flexion");
  EXPECT_GE(state.dofs[flexion], -15.0 * kDeg - 1e-9);
  EXPECT_NEAR(state.dofs[flexion], -15.0 * kDeg, 1e-6);  // pinned at the limit
  // A warm start outside the limits is clamped before solving.
  SkeletonState outside = state;
  outside.dofs[flexion] = -1.0;
  fitter.FitJoints(obs, &outside);
  EXPECT_GE(outside.dofs[flexion], -15.0 * kDeg - 1e-9);
}

TEST_F(SkeletonFitterTest, SphereResidualsFitMarkerDistances) {
  FitterOptions options;
  options.use_marker_offsets = false;
  SkeletonFitter fitter(s_, options);
  SkeletonState state = WarmStart(0.05, 5);
  const double start_error = MaxJointError(state, false);
  const FitSummary summary = fitter.FitMarkers(model_, MarkerObservations(), &state);
  EXPECT_TRUE(summary.usable);
  // Spheres leave the posture partly free (Herda et al. 4.3.4); the distances
  // are met all the same, and the posture moves towards the truth.
  EXPECT_LT(summary.rms_residual_mm, 0.5);
  RecordProperty("sphere_fit_joint_error_mm",
                 std::to_string(MaxJointError(state, false)));
  EXPECT_LT(MaxJointError(state, false), start_error);
}

TEST_F(SkeletonFitterTest, FitsBoneLengthsToJointCentres) {
  // A subject 6 % taller than the prior's lengths, seen in three postures
  // through its joint centres and end sites (the calibration's global fit
  // works frame by frame here).
  const Eigen::VectorXd true_lengths = 1.06 * lengths_;
  FitterOptions options;
  options.fit_bone_lengths = true;
  options.loss = RobustLoss::kNone;
  options.bone_length_prior_sigma_mm = 1000.0;
  SkeletonFitter fitter(s_, options);
  const Eigen::VectorXd dofs = RandomPosture(s_, Eigen::Vector3d(0, 0, 950), 0.4, 8);
  const Pose truth = ComputePose(s_, dofs, true_lengths);
  std::vector<JointObservation> obs;
  for (int j = 0; j < s_.NumJoints(); ++j)
    obs.push_back({j, truth.joint_in_world_mm[j], 1.0});
  SkeletonState state{dofs, lengths_};
  const FitSummary summary = fitter.FitJoints(obs, &state);
  EXPECT_TRUE(summary.usable);
  for (int j = 1; j < s_.NumJoints(); ++j) {
    const int b = s_.joint(j).bone;
    EXPECT_NEAR(state.bone_lengths_mm[b], true_lengths[b], 0.5) << s_.bones()[b].name;
  }
  // End-site bones are unobserved: they stay at their prior.
  const int head = s_.FindBone("neck->head_top");
  EXPECT_DOUBLE_EQ(state.bone_lengths_mm[head], lengths_[head]);
}

TEST_F(SkeletonFitterTest, WarmStartedSequenceTracksMotion) {
  // A smooth motion: each frame starts from the previous frame's fit.
  SkeletonFitter fitter(s_, FitterOptions{});
  const Eigen::VectorXd a = RandomPosture(s_, Eigen::Vector3d(0, 0, 950), 0.4, 30);
  const Eigen::VectorXd b = RandomPosture(s_, Eigen::Vector3d(400, 100, 950), 0.4, 31);
  SkeletonState state{a, lengths_};
  for (int f = 0; f <= 20; ++f) {
    const double t = f / 20.0;
    Eigen::VectorXd dofs = (1.0 - t) * a + t * b;
    dofs.segment<3>(3) = a.segment<3>(3);
    const Pose pose = ComputePose(s_, dofs, lengths_);
    std::vector<MarkerObservation> obs;
    for (int m = 0; m < model_.NumMarkers(); ++m) {
      obs.push_back({m, PredictMarker(s_, pose, model_.markers[m]), 1.0});
    }
    const FitSummary summary = fitter.FitMarkers(model_, obs, &state);
    ASSERT_TRUE(summary.usable);
    EXPECT_LT(summary.rms_residual_mm, 1e-2) << "frame " << f;
    EXPECT_LT(summary.iterations, 15) << "frame " << f;
  }
}

TEST_F(SkeletonFitterTest, AnalyticAndAutodiffFitsAgree) {
  FitterOptions autodiff;
  autodiff.analytic_jacobians = false;
  SkeletonState a = WarmStart(0.15, 9);
  SkeletonState b = a;
  SkeletonFitter(s_, FitterOptions{}).FitMarkers(model_, MarkerObservations(), &a);
  SkeletonFitter(s_, autodiff).FitMarkers(model_, MarkerObservations(), &b);
  EXPECT_LT((a.dofs - b.dofs).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT(MaxJointError(b), 1e-2);
}

}  // namespace
}  // namespace skeltrack
