#include "core/calibration/skeleton_fit.h"

#include <gtest/gtest.h>

#include <random>

#include "core/calibration/procedural_subject_test_util.h"
#include "core/skeleton/forward_kinematics.h"

namespace skeltrack {
namespace {

// A fit to the procedural subject's noisy joint centres (bone lengths free)
// from perturbed postures, stopped after 2 iterations, then restarted from
// where it stopped with its final trust region (the calibration's second
// global pass): the restart continues from the first solve's cost and
// lowers it.
TEST(SkeletonFitTest, RestartsFromItsFinalTrustRegion) {
  const SkeletonDefinition& skeleton = DefaultSkeleton();
  const testing::Subject subject = testing::MakeSubject(skeleton, 20);
  std::mt19937 rng(4);
  std::normal_distribution<double> perturb(0.0, 0.3);
  std::normal_distribution<double> noise(0.0, 5.0);
  std::vector<FitObservation> centres;
  std::vector<Eigen::VectorXd> dofs;
  for (int i = 0; i < 6; ++i) {
    const Eigen::VectorXd& truth = subject.dofs[i * 20 + 5];
    const Pose pose = ComputePose(skeleton, truth, subject.bone_lengths_mm);
    for (int j = 0; j < skeleton.NumJoints(); ++j) {
      centres.push_back(
          FitObservation{i, j,
                         pose.joint_in_world_mm[j] +
                             Eigen::Vector3d(noise(rng), noise(rng), noise(rng))});
    }
    Eigen::VectorXd start = truth;
    for (int d = 6; d < start.size(); ++d) start(d) += perturb(rng);
    dofs.push_back(start);
  }
  Eigen::VectorXd lengths = subject.bone_lengths_mm;
  std::vector<FitMarker> markers;
  SkeletonFitOptions options;
  options.max_iterations = 2;
  options.fit_bone_lengths = true;
  const SkeletonFitSummary first = FitSkeleton(
      skeleton, {}, centres, options, &dofs, &lengths, &markers, subject.bone_lengths_mm);
  ASSERT_TRUE(first.usable);
  ASSERT_GT(first.final_trust_region_radius, 0.0);
  auto restart = [&](double radius) {
    std::vector<Eigen::VectorXd> d = dofs;
    Eigen::VectorXd l = lengths;
    std::vector<FitMarker> m = markers;
    SkeletonFitOptions o = options;
    o.initial_trust_region_radius = radius;
    return FitSkeleton(skeleton, {}, centres, o, &d, &l, &m, subject.bone_lengths_mm);
  };
  const SkeletonFitSummary warm = restart(first.final_trust_region_radius);
  ASSERT_TRUE(warm.usable);
  RecordProperty("first_cost", std::to_string(first.final_cost));
  RecordProperty("warm_cost", std::to_string(warm.final_cost));
  EXPECT_NEAR(warm.initial_cost, first.final_cost, 1e-6 * (1.0 + first.final_cost));
  EXPECT_LT(warm.final_cost, first.final_cost);
  EXPECT_GT(warm.final_trust_region_radius, 0.0);

  SkeletonFitOptions bad;
  bad.initial_trust_region_radius = 0.0;
  EXPECT_NE(bad.Check(), "");
}

}  // namespace
}  // namespace skeltrack
