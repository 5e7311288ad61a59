#include "core/fitting/skeleton_fitter.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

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

// Markers one camera sees are fitted to their rays: with every third marker
// known only by a ray (from one of two cameras), the posture is recovered as
// well as from points, by the dense LM and by Ceres' autodiff alike; the ray
// residual reported is the distance across the ray.
TEST_F(SkeletonFitterTest, FitsMarkersSeenByOneCameraToTheirRays) {
  const std::vector<Eigen::Vector3d> cameras = {Eigen::Vector3d(4000.0, -3000.0, 2500.0),
                                                Eigen::Vector3d(-3500.0, 3200.0, 1800.0)};
  std::vector<MarkerObservation> obs = MarkerObservations();
  int rays = 0;
  for (size_t i = 0; i < obs.size(); i += 3) {
    const Eigen::Vector3d& camera = cameras[(i / 3) % 2];
    obs[i].ray_direction_in_world = (obs[i].position_in_world_mm - camera).normalized();
    obs[i].position_in_world_mm = camera;
    ++rays;
  }
  ASSERT_GE(rays, 13);
  FitterOptions autodiff;
  autodiff.analytic_jacobians = false;
  for (const FitterOptions& options : {FitterOptions{}, autodiff}) {
    SkeletonState state = WarmStart(0.15, 12);
    const FitSummary summary =
        SkeletonFitter(s_, options).FitMarkers(model_, obs, &state);
    ASSERT_TRUE(summary.usable) << summary.message;
    EXPECT_EQ(summary.num_observations, 41);
    EXPECT_LT(summary.rms_residual_mm, 1e-3);
    EXPECT_LT(MaxJointError(state), 1e-2);
  }
  // A ray 6 mm beside its marker, too lightly weighted to move the fit: the
  // reported residual is the 6 mm across.
  SkeletonState state{truth_, lengths_};
  std::vector<MarkerObservation> one = MarkerObservations();
  const Eigen::Vector3d along = (one[4].position_in_world_mm - cameras[0]).normalized();
  const Eigen::Vector3d across = along.cross(Eigen::Vector3d::UnitZ()).normalized();
  one[4].ray_direction_in_world = along;
  one[4].position_in_world_mm = cameras[0] + 6.0 * across;
  one[4].weight = 1e-6;
  const FitSummary summary =
      SkeletonFitter(s_, FitterOptions{}).FitMarkers(model_, one, &state);
  EXPECT_NEAR(summary.residuals_mm[4], 6.0, 1e-3);
}

// A motion frame of the tests below: the truth blended towards a second
// posture, and the observed subset of the 41 markers (one in `drop_every`
// left out, a different subset every frame; all markers when 0).
struct SequenceFrame {
  Eigen::VectorXd dofs;
  std::vector<MarkerObservation> observations;
};

std::vector<SequenceFrame> MakeSequence(const SkeletonDefinition& s,
                                        const Eigen::VectorXd& lengths,
                                        const MarkerModel& model, int num_frames,
                                        uint32_t seed) {
  const Eigen::VectorXd a = RandomPosture(s, Eigen::Vector3d(0, 0, 950), 0.4, seed);
  const Eigen::VectorXd b =
      RandomPosture(s, Eigen::Vector3d(300, 100, 950), 0.4, seed + 1);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> drop(3, 8);
  std::vector<SequenceFrame> frames;
  for (int f = 0; f < num_frames; ++f) {
    const double t = static_cast<double>(f) / num_frames;
    SequenceFrame frame;
    frame.dofs = (1.0 - t) * a + t * b;
    frame.dofs.segment<3>(3) = a.segment<3>(3);
    const Pose pose = ComputePose(s, frame.dofs, lengths);
    // Every 4th frame sees all markers; the others lose one marker in 3..8,
    // from a random phase, as occlusions come and go.
    const int every = f % 4 == 0 ? 0 : drop(rng);
    const int phase = every == 0 ? 0 : static_cast<int>(rng() % every);
    for (int m = 0; m < model.NumMarkers(); ++m) {
      if (every > 0 && m % every == phase) continue;
      frame.observations.push_back({m, PredictMarker(s, pose, model.markers[m]), 1.0});
    }
    frames.push_back(std::move(frame));
  }
  return frames;
}

TEST_F(SkeletonFitterTest, ReusedFitterMatchesFreshFitterAsObservedMarkersChange) {
  const std::vector<SequenceFrame> frames = MakeSequence(s_, lengths_, model_, 24, 40);
  SkeletonFitter reused(s_, FitterOptions{});
  SkeletonState state{frames[0].dofs, lengths_};
  size_t previous_count = 0;
  int subset_changes = 0;
  for (size_t f = 0; f < frames.size(); ++f) {
    // The active joints change too, half way through.
    if (f == frames.size() / 2) reused.SetActiveJoints({});
    const SkeletonState start = state;
    const FitSummary summary = reused.FitMarkers(model_, frames[f].observations, &state);
    SkeletonState fresh_state = start;
    const FitSummary fresh =
        SkeletonFitter(s_, FitterOptions{})
            .FitMarkers(model_, frames[f].observations, &fresh_state);
    ASSERT_TRUE(summary.usable) << "frame " << f << ": " << summary.message;
    EXPECT_EQ(summary.num_observations, fresh.num_observations);
    EXPECT_EQ(summary.iterations, fresh.iterations) << "frame " << f;
    EXPECT_LT((state.dofs - fresh_state.dofs).cwiseAbs().maxCoeff(), 1e-12)
        << "frame " << f;
    EXPECT_NEAR(summary.final_cost, fresh.final_cost, 1e-12 + 1e-9 * fresh.final_cost);
    ASSERT_EQ(summary.residuals_mm.size(), frames[f].observations.size());
    EXPECT_LT(summary.rms_residual_mm, 1e-2) << "frame " << f;
    // The truth is recovered whichever markers are missing.
    const Pose fitted = ComputePose(s_, state.dofs, lengths_);
    const Pose truth = ComputePose(s_, frames[f].dofs, lengths_);
    for (int j = 0; j < s_.NumJoints(); ++j) {
      EXPECT_LT((fitted.joint_in_world_mm[j] - truth.joint_in_world_mm[j]).norm(), 0.05)
          << "frame " << f << " " << s_.joint(j).name;
    }
    if (frames[f].observations.size() != previous_count) ++subset_changes;
    previous_count = frames[f].observations.size();
  }
  EXPECT_GE(subset_changes, 10);  // the sequence did vary the observed subset
}

TEST_F(SkeletonFitterTest, FastSolverMatchesCeresReferenceAcrossSequence) {
  // The analytic path runs the in-house dense LM; the autodiff path always
  // runs Ceres. From the same warm starts they reach the same minimum, with
  // markers missing, a wrong marker under the robust loss, and spheres.
  const std::vector<SequenceFrame> frames = MakeSequence(s_, lengths_, model_, 16, 50);
  for (const bool offsets : {true, false}) {
    FitterOptions fast;
    fast.use_marker_offsets = offsets;
    FitterOptions reference = fast;
    reference.analytic_jacobians = false;
    const SkeletonFitter fast_fitter(s_, fast);
    const SkeletonFitter reference_fitter(s_, reference);
    SkeletonState state{frames[0].dofs, lengths_};
    state.dofs[0] += 20.0;
    for (size_t f = 0; f < frames.size(); ++f) {
      std::vector<MarkerObservation> obs = frames[f].observations;
      if (f % 5 == 2) obs[3].position_in_world_mm += Eigen::Vector3d(80.0, -60.0, 40.0);
      SkeletonState reference_state = state;
      const FitSummary reference_summary =
          reference_fitter.FitMarkers(model_, obs, &reference_state);
      const FitSummary summary = fast_fitter.FitMarkers(model_, obs, &state);
      ASSERT_TRUE(summary.usable) << summary.message;
      ASSERT_TRUE(reference_summary.usable) << reference_summary.message;
      if (offsets) {
        EXPECT_TRUE(summary.converged) << summary.message;
        EXPECT_LE(std::abs(summary.iterations - reference_summary.iterations), 2)
            << "frame " << f;
      }
      EXPECT_NEAR(summary.initial_cost, reference_summary.initial_cost,
                  1e-9 * (1.0 + reference_summary.initial_cost));
      EXPECT_NEAR(summary.final_cost, reference_summary.final_cost,
                  1e-6 * (1.0 + reference_summary.final_cost))
          << "frame " << f;
      const Pose a = ComputePose(s_, state.dofs, lengths_);
      const Pose b = ComputePose(s_, reference_state.dofs, lengths_);
      double worst_mm = 0.0;
      for (int j = 0; j < s_.NumJoints(); ++j) {
        worst_mm =
            std::max(worst_mm, (a.joint_in_world_mm[j] - b.joint_in_world_mm[j]).norm());
      }
      // Both stop at the relative cost change function_tolerance (1e-7), so
      // they agree to what that leaves: ~1 um and ~1e-5 rad with offsets.
      // Spheres leave directions nearly free (Herda et al. 4.3.4): only the
      // joint positions, not every DOF, are pinned down there.
      EXPECT_LT(worst_mm, offsets ? 5e-3 : 0.5) << "frame " << f;
      if (offsets) {
        EXPECT_LT((state.dofs - reference_state.dofs).cwiseAbs().maxCoeff(), 5e-5)
            << "frame " << f;
      }
      // Continue both from the same state.
      state = reference_state;
    }
  }
}

}  // namespace
}  // namespace skeltrack

namespace skeltrack {
namespace {

TEST_F(SkeletonFitterTest, ProjectedLimitStepsStayOnTheFastPathAtTheMinimum) {
  // Markers of a posture with both knees hyperextended past their -15 deg
  // limit: the best fit rests on the limits. With project_joint_limits the
  // dense LM projects its steps there and carries on; without, Ceres takes
  // over (and its projected line searches stall above the minimum).
  Eigen::VectorXd outside = truth_;
  const int left = s_.FindDof("l_knee.flexion");
  const int right = s_.FindDof("r_knee.flexion");
  outside[left] = -25.0 * kDeg;
  outside[right] = -22.0 * kDeg;
  const Pose pose = ComputePose(s_, outside, lengths_);
  std::vector<MarkerObservation> obs;
  for (int m = 0; m < model_.NumMarkers(); ++m) {
    obs.push_back({m, PredictMarker(s_, pose, model_.markers[m]), 1.0});
  }
  FitterOptions projected;
  projected.project_joint_limits = true;
  FitterOptions handed_over;
  handed_over.project_joint_limits = false;
  FitterOptions reference;
  reference.analytic_jacobians = false;
  reference.max_iterations = 1000;
  std::vector<double> costs;
  for (const uint32_t seed : {3u, 4u, 5u}) {
    SkeletonState start = WarmStart(0.1, seed);
    start.dofs[left] = start.dofs[right] = 10.0 * kDeg;
    SkeletonState fast = start, fallback = start, ceres = start;
    const FitSummary a = SkeletonFitter(s_, projected).FitMarkers(model_, obs, &fast);
    const FitSummary b =
        SkeletonFitter(s_, handed_over).FitMarkers(model_, obs, &fallback);
    const FitSummary c = SkeletonFitter(s_, reference).FitMarkers(model_, obs, &ceres);
    ASSERT_TRUE(a.usable && b.usable && c.usable) << a.message;
    EXPECT_TRUE(a.converged) << a.message;
    EXPECT_NE(a.message.find("dense LM"), std::string::npos) << a.message;
    EXPECT_EQ(b.message.find("dense LM"), std::string::npos) << b.message;
    EXPECT_LT(a.iterations, 30) << "seed " << seed;
    EXPECT_NEAR(fast.dofs[left], -15.0 * kDeg, 1e-9);
    EXPECT_NEAR(fast.dofs[right], -15.0 * kDeg, 1e-9);
    EXPECT_LE(a.final_cost, c.final_cost * (1.0 + 1e-6) + 1e-9) << "seed " << seed;
    // A minimum of the bounded problem: Ceres started there stays there (to
    // what the function tolerance leaves along its flattest direction).
    SkeletonState polished = fast;
    const FitSummary d = SkeletonFitter(s_, reference).FitMarkers(model_, obs, &polished);
    EXPECT_LE(d.final_cost, a.final_cost);
    EXPECT_NEAR(d.final_cost, a.final_cost, 2e-4 * a.final_cost) << seed;
    const Pose pa = ComputePose(s_, fast.dofs, lengths_);
    const Pose pd = ComputePose(s_, polished.dofs, lengths_);
    for (int j = 0; j < s_.NumJoints(); ++j) {
      EXPECT_LT((pa.joint_in_world_mm[j] - pd.joint_in_world_mm[j]).norm(), 0.05)
          << s_.joint(j).name << " seed " << seed;
    }
    costs.push_back(a.final_cost);
  }
  // The same minimum from every start.
  for (const double cost : costs) EXPECT_NEAR(cost, costs[0], 1e-4 * costs[0]);
}

TEST_F(SkeletonFitterTest, StopOnSmallPredictedStepKeepsTheFit) {
  // Warm-started frames of a motion: skipping the step that only confirms
  // convergence (an evaluation of every marker) leaves the fit where Ceres'
  // rule leaves it, to the function tolerance, in as many iterations.
  std::vector<SequenceFrame> frames = MakeSequence(s_, lengths_, model_, 24, 60);
  // Measured markers: 0.5 mm of noise, so the minimum keeps a cost and the
  // last step of a frame changes it by a negligible fraction.
  std::mt19937 rng(61);
  std::normal_distribution<double> noise_mm(0.0, 0.5);
  for (SequenceFrame& frame : frames) {
    for (MarkerObservation& o : frame.observations) {
      o.position_in_world_mm +=
          Eigen::Vector3d(noise_mm(rng), noise_mm(rng), noise_mm(rng));
    }
  }
  FitterOptions ceres_rule;
  FitterOptions predicted;
  predicted.stop_on_small_predicted_step = true;
  SkeletonState a{frames[0].dofs, lengths_};
  a.dofs[0] += 20.0;
  SkeletonState b = a;
  int skipped = 0;
  for (size_t f = 0; f < frames.size(); ++f) {
    const FitSummary sa =
        SkeletonFitter(s_, ceres_rule).FitMarkers(model_, frames[f].observations, &a);
    const FitSummary sb =
        SkeletonFitter(s_, predicted).FitMarkers(model_, frames[f].observations, &b);
    ASSERT_TRUE(sa.usable && sb.usable) << sb.message;
    EXPECT_TRUE(sb.converged) << sb.message;
    EXPECT_LE(sb.iterations, sa.iterations) << "frame " << f;
    EXPECT_NEAR(sb.final_cost, sa.final_cost, 1e-6 * (1.0 + sa.final_cost))
        << "frame " << f;
    EXPECT_LT(sb.rms_residual_mm, 1.5) << "frame " << f;
    const Pose pa = ComputePose(s_, a.dofs, lengths_);
    const Pose pb = ComputePose(s_, b.dofs, lengths_);
    for (int j = 0; j < s_.NumJoints(); ++j) {
      EXPECT_LT((pa.joint_in_world_mm[j] - pb.joint_in_world_mm[j]).norm(), 5e-3)
          << s_.joint(j).name << " frame " << f;
    }
    if (sb.message.find("predicted step") != std::string::npos) ++skipped;
    b = a;  // both continue from the same state
  }
  EXPECT_GE(skipped, static_cast<int>(frames.size()) / 2);
}

}  // namespace
}  // namespace skeltrack
