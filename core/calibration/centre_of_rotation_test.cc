#include "core/calibration/centre_of_rotation.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "core/calibration/rigid_clusters.h"
#include "core/calibration/rigid_transform.h"

namespace skeltrack {
namespace {

Eigen::Matrix3d Rotation(double rx, double ry, double rz) {
  return (Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

TEST(RigidTransformTest, RecoversKnownTransformAndRejectsCollinear) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.linear() = Rotation(0.3, -1.1, 2.0);
  truth.translation() = Eigen::Vector3d(100.0, -50.0, 900.0);
  std::vector<Eigen::Vector3d> a;
  std::vector<Eigen::Vector3d> b;
  for (int i = 0; i < 6; ++i) {
    a.emplace_back(100.0 * noise(rng), 100.0 * noise(rng), 100.0 * noise(rng));
    b.push_back(truth * a.back());
  }
  double rms = -1.0;
  const auto fit = FitRigidTransform(a, b, &rms);
  ASSERT_TRUE(fit.has_value());
  EXPECT_LT((fit->matrix() - truth.matrix()).norm(), 1e-9);
  EXPECT_LT(rms, 1e-9);
  const std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}};
  EXPECT_FALSE(FitRigidTransform(line, line).has_value());
  EXPECT_FALSE(FitRigidTransform({a[0], a[1]}, {b[0], b[1]}).has_value());
}

TEST(SphereFitTest, CommonCentreOfSeveralSpheresWithNoise) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.5);
  std::uniform_real_distribution<double> angle(-0.8, 0.8);
  const Eigen::Vector3d centre(10.0, -20.0, 30.0);
  const std::vector<Eigen::Vector3d> offsets = {
      {0, 0, -200}, {40, 0, -350}, {0, 50, -120}};
  std::vector<std::vector<Eigen::Vector3d>> sets(offsets.size());
  for (int f = 0; f < 400; ++f) {
    const Eigen::Matrix3d r = Rotation(angle(rng), angle(rng), angle(rng));
    for (size_t k = 0; k < offsets.size(); ++k) {
      sets[k].push_back(centre + r * offsets[k] +
                        Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    }
  }
  const auto fit = FitSphereCentre(sets, CentreOfRotationOptions{});
  ASSERT_TRUE(fit.has_value());
  EXPECT_LT((fit->centre - centre).norm(), 1.0);
  EXPECT_NEAR(fit->radii_mm[1], offsets[1].norm(), 1.0);
  EXPECT_NEAR(fit->rms_residual_mm, 0.5 * std::sqrt(1.0), 0.2);
  EXPECT_FALSE(fit->has_weak_direction);
}

TEST(SphereFitTest, HingeAxisComponentComesFromPrior) {
  // Markers rotating about the y axis only: the centre slides along y.
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.3);
  const Eigen::Vector3d centre(0.0, 0.0, -400.0);
  const std::vector<Eigen::Vector3d> offsets = {{30, 60, -150}, {-20, 50, -300}};
  std::vector<std::vector<Eigen::Vector3d>> sets(offsets.size());
  for (int f = 0; f < 300; ++f) {
    const double flexion = 1.6 * f / 300.0;
    const Eigen::Matrix3d r = Rotation(0.0, flexion, 0.0);
    for (size_t k = 0; k < offsets.size(); ++k) {
      sets[k].push_back(centre + r * offsets[k] +
                        Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    }
  }
  const Eigen::Vector3d prior(5.0, 0.0, 0.0);  // the parent centre above the knee
  const auto fit = FitSphereCentre(sets, CentreOfRotationOptions{}, prior);
  ASSERT_TRUE(fit.has_value());
  EXPECT_TRUE(fit->has_weak_direction);
  EXPECT_GT(std::abs(fit->weak_axis.y()), 0.99);
  EXPECT_LT((fit->centre - centre).norm(), 2.0);
}

// A two-segment chain: a parent body of 4 markers and a child of 3 markers
// rotating about a ball joint; checks rigid clusters, the parent tracking and
// the centre in the parent's frame, with 1 mm noise and a gap.
TEST(CentreOfRotationTest, BallJointBetweenTwoRigidSets) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 1.0);
  const std::vector<Eigen::Vector3d> parent_in_body = {
      {100, 80, 0}, {-100, 80, 0}, {100, -80, 20}, {-90, -70, 60}};
  const Eigen::Vector3d joint_in_body(60.0, 90.0, -90.0);
  const std::vector<Eigen::Vector3d> child_in_child = {
      {0, 60, -150}, {40, 40, -250}, {-30, 50, -380}};
  MarkerTrajectories t;
  for (int i = 0; i < 7; ++i) t.labels.push_back("M" + std::to_string(i));
  t.descriptions.resize(7);
  t.num_frames = 600;
  t.positions_mm.resize(600 * 7);
  t.valid.assign(600 * 7, 1);
  std::vector<Eigen::Vector3d> truth_joint;
  for (int f = 0; f < t.num_frames; ++f) {
    const double s = f / 100.0;
    Eigen::Isometry3d world_from_body = Eigen::Isometry3d::Identity();
    world_from_body.linear() =
        Rotation(0.2 * std::sin(s), 0.1 * s, 0.5 * std::cos(0.7 * s));
    world_from_body.translation() =
        Eigen::Vector3d(500.0 * std::sin(0.3 * s), 20.0 * s, 950.0);
    const Eigen::Matrix3d body_from_child = Rotation(
        0.9 * std::sin(1.3 * s), 0.8 * std::sin(2.1 * s + 1.0), 0.6 * std::cos(0.9 * s));
    for (int i = 0; i < 4; ++i) {
      t.positions_mm[t.Index(f, i)] = world_from_body * parent_in_body[i] +
                                      Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    }
    for (int i = 0; i < 3; ++i) {
      t.positions_mm[t.Index(f, 4 + i)] =
          world_from_body * (joint_in_body + body_from_child * child_in_child[i]) +
          Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    }
    truth_joint.push_back(world_from_body * joint_in_body);
  }
  for (int f = 100; f < 150; ++f) t.valid[t.Index(f, 1)] = 0;  // a gap
  for (int f = 300; f < 310; ++f) {
    for (int i = 0; i < 3; ++i) t.valid[t.Index(f, i)] = 0;  // parent unseen
  }

  const PairwiseDistances distances = ComputePairwiseDistances(t);
  EXPECT_NEAR(distances.std_mm(0, 1), std::sqrt(2.0), 0.3);
  EXPECT_EQ(distances.common_frames(0, 1), 540);  // 50 gap + 10 unseen frames
  EXPECT_GT(distances.std_mm(0, 6), 10.0);
  const std::vector<RigidCluster> clusters = FindRigidClusters(distances, {});
  ASSERT_EQ(clusters.size(), 2u);
  EXPECT_EQ(clusters[0].markers, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(clusters[1].markers, (std::vector<int>{4, 5, 6}));
  EXPECT_NEAR(clusters[0].rigidity_mm, std::sqrt(2.0), 0.3);
  // Seed groups keep markers apart even when rigid.
  const std::vector<RigidCluster> seeded =
      FindRigidClusters(distances, {}, {0, 0, 1, 1, 2, 2, 2});
  EXPECT_EQ(seeded.size(), 3u);

  const auto reference = BuildRigidBodyReference(t, {0, 1, 2, 3});
  ASSERT_TRUE(reference.has_value());
  const auto world_from_parent = TrackRigidBody(t, *reference);
  EXPECT_FALSE(world_from_parent[305].has_value());
  EXPECT_TRUE(world_from_parent[120].has_value());
  const auto cor = EstimateCentreOfRotation(t, world_from_parent, {4, 5, 6}, {});
  ASSERT_TRUE(cor.has_value());
  EXPECT_EQ(cor->frames_used, 590);
  EXPECT_GT(cor->coverage_deg, 60.0);
  EXPECT_NEAR(cor->fit.rms_residual_mm, 1.0, 0.5);
  double worst = 0.0;
  double sum_sq = 0.0;
  int n = 0;
  for (int f = 0; f < t.num_frames; ++f) {
    if (!world_from_parent[f]) continue;
    const double e =
        (*world_from_parent[f] * cor->centre_in_parent - truth_joint[f]).norm();
    worst = std::max(worst, e);
    sum_sq += e * e;
    ++n;
  }
  // The per-frame error is dominated by the 4-marker parent pose under 1 mm noise.
  EXPECT_LT(std::sqrt(sum_sq / n), 2.5);
  EXPECT_LT(worst, 8.0);
}

// An ankle-like joint: the child held still through most of the motion (3000
// frames) and circled in one short phase (200 frames, +-25 and +-20 deg),
// the parent tracked from 3 noisy markers, one far from the joint. The held
// pose's cluster has the parent frame's anisotropic noise; unmerged, its
// thousands of samples tilt the centre (the procedural subject's ankles:
// 11-16 mm); merged per 1 mm cell they weigh as a few samples.
TEST(CentreOfRotationTest, HeldPoseDoesNotOutweighTheMovementPhase) {
  std::mt19937 rng(21);
  std::normal_distribution<double> noise(0.0, 0.7);
  const std::vector<Eigen::Vector3d> parent_in_body = {
      {0, 0, 430}, {50, 20, 230}, {-5, 40, 0}};  // knee centre, shin, malleolus
  const std::vector<Eigen::Vector3d> child_in_child = {
      {-60, 0, -35}, {150, 5, -40}, {110, 42, -55}};  // heel, toe, 5th metatarsal
  const int still_frames = 3000;
  MarkerTrajectories t;
  for (int i = 0; i < 6; ++i) t.labels.push_back("M" + std::to_string(i));
  t.descriptions.resize(6);
  t.num_frames = still_frames + 200;
  t.positions_mm.resize(t.num_frames * 6);
  t.valid.assign(t.num_frames * 6, 1);
  std::vector<Eigen::Vector3d> truth_joint;
  for (int f = 0; f < t.num_frames; ++f) {
    const double s = f / 100.0;
    Eigen::Isometry3d world_from_body = Eigen::Isometry3d::Identity();
    world_from_body.linear() = Rotation(0.3 * std::sin(0.4 * s), 0.8 * std::sin(0.25 * s),
                                        0.5 * std::sin(0.1 * s));
    world_from_body.translation() =
        Eigen::Vector3d(100.0 * std::sin(0.2 * s), 0.0, 100.0);
    Eigen::Matrix3d body_from_child = Eigen::Matrix3d::Identity();
    if (f >= still_frames) {
      const double p = 2.0 * M_PI * (f - still_frames) / 125.0;
      body_from_child = Rotation(0.35 * std::cos(p), 0.44 * std::sin(p), 0.0);
    }
    for (int i = 0; i < 3; ++i) {
      t.positions_mm[t.Index(f, i)] = world_from_body * parent_in_body[i] +
                                      Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      t.positions_mm[t.Index(f, 3 + i)] =
          world_from_body * (body_from_child * child_in_child[i]) +
          Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    }
    truth_joint.push_back(world_from_body.translation());
  }
  const auto reference = BuildRigidBodyReference(t, {0, 1, 2});
  ASSERT_TRUE(reference.has_value());
  const auto world_from_parent = TrackRigidBody(t, *reference);
  auto centre_error = [&](double cell_mm) {
    CentreOfRotationOptions options;
    options.sample_cell_mm = cell_mm;
    const auto cor = EstimateCentreOfRotation(t, world_from_parent, {3, 4, 5}, options);
    if (!cor) return 1e9;
    double sum_sq = 0.0;
    for (int f = 0; f < t.num_frames; ++f) {
      sum_sq +=
          (*world_from_parent[f] * cor->centre_in_parent - truth_joint[f]).squaredNorm();
    }
    return std::sqrt(sum_sq / t.num_frames);
  };
  // 9.6 mm unmerged, 3.2 mm with the default 1 mm cells, 2.0 mm with 2 mm.
  const double unmerged_mm = centre_error(0.0);
  const double merged_mm = centre_error(CentreOfRotationOptions{}.sample_cell_mm);
  RecordProperty("unmerged_mm", std::to_string(unmerged_mm));
  RecordProperty("merged_mm", std::to_string(merged_mm));
  EXPECT_GT(unmerged_mm, 8.0);
  EXPECT_LT(merged_mm, 4.0);
  EXPECT_LT(centre_error(2.0), 2.5);
}

}  // namespace
}  // namespace skeltrack
