#include "core/fitting/cost_functions.h"

#include <ceres/manifold.h>
#include <ceres/rotation.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <memory>

#include "core/fitting/synthetic_markers.h"
#include "core/skeleton/forward_kinematics.h"

namespace skeltrack {
namespace {

// Parameter storage of a DOF vector as the costs read it.
struct Storage {
  explicit Storage(const SkeletonDefinition& s, const Eigen::VectorXd& dofs,
                   const Eigen::VectorXd& lengths)
      : joint_dofs(dofs.data() + kNumRootDofs, dofs.data() + s.NumDofs()),
        bone_lengths(lengths.data(), lengths.data() + lengths.size()) {
    for (int c = 0; c < 3; ++c) translation[c] = dofs[c];
    ceres::AngleAxisToQuaternion(dofs.data() + 3, quaternion);
  }
  double translation[3];
  double quaternion[4];
  std::vector<double> joint_dofs;
  std::vector<double> bone_lengths;
};

// Compares the autodiff Jacobian, taken to each block's tangent space (the
// quaternion through QuaternionManifold::PlusJacobian), with central finite
// differences along the tangent directions (Plus(x, +-h e_k)).
void ExpectGradientsMatch(const ceres::CostFunction& cost, const ChainLayout& layout,
                          const std::vector<double*>& blocks) {
  const int num_residuals = cost.num_residuals();
  const size_t num_blocks = layout.block_sizes.size();
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
      jacobians(num_blocks);
  std::vector<double*> jacobian_ptrs(num_blocks);
  for (size_t b = 0; b < num_blocks; ++b) {
    jacobians[b].resize(num_residuals, layout.block_sizes[b]);
    jacobian_ptrs[b] = jacobians[b].data();
  }
  Eigen::VectorXd residuals(num_residuals);
  ASSERT_TRUE(cost.Evaluate(blocks.data(), residuals.data(), jacobian_ptrs.data()));
  const ceres::QuaternionManifold quaternion_manifold;
  for (size_t b = 0; b < num_blocks; ++b) {
    const int ambient = layout.block_sizes[b];
    const bool is_quaternion = b == 1;
    const int tangent = is_quaternion ? 3 : ambient;
    Eigen::MatrixXd analytic = jacobians[b];
    if (is_quaternion) {
      Eigen::Matrix<double, 4, 3, Eigen::RowMajor> plus_jacobian;
      quaternion_manifold.PlusJacobian(blocks[b], plus_jacobian.data());
      analytic = jacobians[b] * plus_jacobian;
    }
    Eigen::MatrixXd numeric(num_residuals, tangent);
    const std::vector<double> saved(blocks[b], blocks[b] + ambient);
    for (int k = 0; k < tangent; ++k) {
      const double h = 1e-5;
      Eigen::VectorXd r_plus(num_residuals);
      Eigen::VectorXd r_minus(num_residuals);
      for (const double sign : {1.0, -1.0}) {
        std::vector<double> delta(tangent, 0.0);
        delta[k] = sign * h;
        if (is_quaternion) {
          quaternion_manifold.Plus(saved.data(), delta.data(), blocks[b]);
        } else {
          for (int c = 0; c < ambient; ++c) blocks[b][c] = saved[c] + delta[c];
        }
        ASSERT_TRUE(
            cost.Evaluate(blocks.data(), (sign > 0 ? r_plus : r_minus).data(), nullptr));
      }
      std::copy(saved.begin(), saved.end(), blocks[b]);
      numeric.col(k) = (r_plus - r_minus) / (2.0 * h);
    }
    const double scale = std::max(1.0, numeric.cwiseAbs().maxCoeff());
    EXPECT_LT((analytic - numeric).cwiseAbs().maxCoeff(), 1e-6 * scale)
        << "block " << b << "\nanalytic\n"
        << analytic << "\nnumeric\n"
        << numeric;
  }
}

class CostFunctionsTest : public ::testing::Test {
 protected:
  CostFunctionsTest()
      : s_(DefaultSkeleton()),
        lengths_(s_.DefaultBoneLengths(1750.0)),
        dofs_(RandomPosture(s_, Eigen::Vector3d(200.0, -300.0, 950.0), 0.6, 5)),
        pose_(ComputePose(s_, dofs_, lengths_)) {}
  const SkeletonDefinition& s_;
  Eigen::VectorXd lengths_;
  Eigen::VectorXd dofs_;
  Pose pose_;
};

TEST_F(CostFunctionsTest, ChainLayoutReadsOnlyTheChain) {
  const int wrist = s_.FindJoint("l_wrist");
  const ChainLayout position_only = MakeChainLayout(s_, wrist, false, false, lengths_);
  // pelvis, lumbar, l_shoulder, l_elbow, l_wrist; pelvis has no DOF, the
  // wrist's own DOF do not move the wrist.
  ASSERT_EQ(position_only.joints.size(), 5u);
  EXPECT_EQ(position_only.block_sizes, (std::vector<int>{3, 4, 3, 3, 2}));
  const ChainLayout with_lengths = MakeChainLayout(s_, wrist, true, true, lengths_);
  EXPECT_EQ(with_lengths.block_sizes, (std::vector<int>{3, 4, 3, 3, 2, 2, 1, 1, 1, 1}));
}

TEST_F(CostFunctionsTest, JointCentreCostResidualAndGradients) {
  Storage storage(s_, dofs_, lengths_);
  for (const char* name : {"r_ankle", "l_wrist", "neck", "pelvis"}) {
    for (const bool fit_lengths : {false, true}) {
      const int joint = s_.FindJoint(name);
      const ChainLayout layout = MakeChainLayout(s_, joint, false, fit_lengths, lengths_);
      const Eigen::Vector3d observed =
          pose_.joint_in_world_mm[joint] + Eigen::Vector3d(1, 2, 3);
      std::unique_ptr<ceres::CostFunction> cost(
          JointCentreCost::Create(s_, layout, observed, 0.5));
      const std::vector<double*> blocks =
          ChainBlocks(s_, layout, storage.translation, storage.quaternion,
                      storage.joint_dofs.data(), storage.bone_lengths.data());
      double residuals[3];
      ASSERT_TRUE(cost->Evaluate(blocks.data(), residuals, nullptr));
      EXPECT_NEAR(residuals[0], -0.5, 1e-9) << name;
      EXPECT_NEAR(residuals[1], -1.0, 1e-9) << name;
      EXPECT_NEAR(residuals[2], -1.5, 1e-9) << name;
      ExpectGradientsMatch(*cost, layout, blocks);
    }
  }
}

TEST_F(CostFunctionsTest, MarkerOffsetCostResidualAndGradients) {
  Storage storage(s_, dofs_, lengths_);
  const MarkerModel model = SyntheticMarkerModel(s_, lengths_, 30, 9);
  for (const MarkerAttachment& m : model.markers) {
    const int frame_joint = s_.segments()[m.segment].joint;
    const ChainLayout layout = MakeChainLayout(s_, frame_joint, true, true, lengths_);
    const Eigen::Vector3d predicted = PredictMarker(s_, pose_, m);
    std::unique_ptr<ceres::CostFunction> cost(MarkerOffsetCost::Create(
        s_, layout, m.offset_in_segment_mm, predicted + Eigen::Vector3d(0, 0, 4), 1.0));
    const std::vector<double*> blocks =
        ChainBlocks(s_, layout, storage.translation, storage.quaternion,
                    storage.joint_dofs.data(), storage.bone_lengths.data());
    double residuals[3];
    ASSERT_TRUE(cost->Evaluate(blocks.data(), residuals, nullptr));
    EXPECT_NEAR(residuals[0], 0.0, 1e-9) << m.label;
    EXPECT_NEAR(residuals[2], -4.0, 1e-9) << m.label;
    ExpectGradientsMatch(*cost, layout, blocks);
  }
}

TEST_F(CostFunctionsTest, MarkerSphereCostResidualAndGradients) {
  Storage storage(s_, dofs_, lengths_);
  const int knee = s_.FindJoint("l_knee");
  const ChainLayout layout = MakeChainLayout(s_, knee, false, true, lengths_);
  const Eigen::Vector3d observed =
      pose_.joint_in_world_mm[knee] + Eigen::Vector3d(0, 60, 80);
  std::unique_ptr<ceres::CostFunction> cost(
      MarkerSphereCost::Create(s_, layout, 90.0, observed, 2.0));
  const std::vector<double*> blocks =
      ChainBlocks(s_, layout, storage.translation, storage.quaternion,
                  storage.joint_dofs.data(), storage.bone_lengths.data());
  double residual = 0.0;
  ASSERT_TRUE(cost->Evaluate(blocks.data(), &residual, nullptr));
  EXPECT_NEAR(residual, 2.0 * (100.0 - 90.0), 1e-6);
  ExpectGradientsMatch(*cost, layout, blocks);
}

// A marker on the ray has no residual whatever its depth; off the ray the
// residual is its distance across the ray, none of it along.
TEST_F(CostFunctionsTest, MarkerRayCostMeasuresOnlyAcrossTheRay) {
  Storage storage(s_, dofs_, lengths_);
  const MarkerModel model = SyntheticMarkerModel(s_, lengths_, 30, 9);
  const Eigen::Vector3d camera(3000.0, -2500.0, 2200.0);
  for (const MarkerAttachment& m : model.markers) {
    const int frame_joint = s_.segments()[m.segment].joint;
    const ChainLayout layout = MakeChainLayout(s_, frame_joint, true, true, lengths_);
    const Eigen::Vector3d marker = PredictMarker(s_, pose_, m);
    const Eigen::Vector3d along = (marker - camera).normalized();
    const Eigen::Vector3d across = along.cross(Eigen::Vector3d::UnitZ()).normalized();
    const std::vector<double*> blocks =
        ChainBlocks(s_, layout, storage.translation, storage.quaternion,
                    storage.joint_dofs.data(), storage.bone_lengths.data());
    // The ray through the marker: zero residual.
    std::unique_ptr<ceres::CostFunction> through(
        MarkerRayCost::Create(s_, layout, m.offset_in_segment_mm, camera, along, 1.0));
    double residuals[3];
    ASSERT_TRUE(through->Evaluate(blocks.data(), residuals, nullptr));
    EXPECT_LT(Eigen::Map<Eigen::Vector3d>(residuals).norm(), 1e-9) << m.label;
    // A ray 7 mm beside it (origin moved across, and along by 500 mm).
    const Eigen::Vector3d origin = camera + 7.0 * across - 500.0 * along;
    std::unique_ptr<ceres::CostFunction> beside(AnalyticChainCost::CreateMarkerRay(
        s_, layout, m.offset_in_segment_mm, origin, 2.0 * along, 2.0));
    ASSERT_TRUE(beside->Evaluate(blocks.data(), residuals, nullptr));
    const Eigen::Vector3d r = Eigen::Map<Eigen::Vector3d>(residuals);
    EXPECT_NEAR(r.norm(), 14.0, 1e-6) << m.label;
    EXPECT_NEAR(r.dot(along), 0.0, 1e-6) << m.label;
    ExpectGradientsMatch(*beside, layout, blocks);
  }
}

// The analytic Jacobians equal autodiff's (in the tangent space) and finite
// differences, for every joint of the skeleton and all four residual kinds.
TEST_F(CostFunctionsTest, AnalyticJacobiansMatchAutodiffAndFiniteDifferences) {
  Storage storage(s_, dofs_, lengths_);
  const Eigen::Vector3d offset(30.0, -50.0, -120.0);
  for (int joint = 0; joint < s_.NumJoints(); ++joint) {
    for (const bool fit_lengths : {false, true}) {
      const Eigen::Vector3d observed =
          pose_.joint_in_world_mm[joint] + Eigen::Vector3d(20.0, -35.0, 50.0);
      const ChainLayout position =
          MakeChainLayout(s_, joint, false, fit_lengths, lengths_);
      const ChainLayout rotating =
          MakeChainLayout(s_, joint, true, fit_lengths, lengths_);
      struct Pair {
        std::unique_ptr<ceres::CostFunction> analytic;
        std::unique_ptr<ceres::CostFunction> autodiff;
        const ChainLayout* layout;
      };
      std::vector<Pair> pairs;
      pairs.push_back(
          {std::unique_ptr<ceres::CostFunction>(
               AnalyticChainCost::CreateJointCentre(s_, position, observed, 0.7)),
           std::unique_ptr<ceres::CostFunction>(
               JointCentreCost::Create(s_, position, observed, 0.7)),
           &position});
      pairs.push_back(
          {std::unique_ptr<ceres::CostFunction>(AnalyticChainCost::CreateMarkerOffset(
               s_, rotating, offset, observed, 0.3)),
           std::unique_ptr<ceres::CostFunction>(
               MarkerOffsetCost::Create(s_, rotating, offset, observed, 0.3)),
           &rotating});
      const Eigen::Vector3d direction = Eigen::Vector3d(0.3, -0.8, 0.5).normalized();
      pairs.push_back(
          {std::unique_ptr<ceres::CostFunction>(AnalyticChainCost::CreateMarkerRay(
               s_, rotating, offset, observed, direction, 0.9)),
           std::unique_ptr<ceres::CostFunction>(
               MarkerRayCost::Create(s_, rotating, offset, observed, direction, 0.9)),
           &rotating});
      pairs.push_back(
          {std::unique_ptr<ceres::CostFunction>(
               AnalyticChainCost::CreateMarkerSphere(s_, position, 40.0, observed, 1.5)),
           std::unique_ptr<ceres::CostFunction>(
               MarkerSphereCost::Create(s_, position, 40.0, observed, 1.5)),
           &position});
      for (Pair& pair : pairs) {
        const ChainLayout& layout = *pair.layout;
        const std::vector<double*> blocks =
            ChainBlocks(s_, layout, storage.translation, storage.quaternion,
                        storage.joint_dofs.data(), storage.bone_lengths.data());
        const int rows = pair.analytic->num_residuals();
        ASSERT_EQ(rows, pair.autodiff->num_residuals());
        std::vector<std::vector<double>> ja(blocks.size());
        std::vector<std::vector<double>> jd(blocks.size());
        std::vector<double*> pa;
        std::vector<double*> pd;
        for (size_t b = 0; b < blocks.size(); ++b) {
          ja[b].resize(rows * layout.block_sizes[b]);
          jd[b].resize(rows * layout.block_sizes[b]);
          pa.push_back(ja[b].data());
          pd.push_back(jd[b].data());
        }
        double ra[3];
        double rd[3];
        ASSERT_TRUE(pair.analytic->Evaluate(blocks.data(), ra, pa.data()));
        ASSERT_TRUE(pair.autodiff->Evaluate(blocks.data(), rd, pd.data()));
        for (int r = 0; r < rows; ++r) EXPECT_NEAR(ra[r], rd[r], 1e-9);
        ceres::QuaternionManifold manifold;
        Eigen::Matrix<double, 4, 3, Eigen::RowMajor> plus;
        manifold.PlusJacobian(blocks[1], plus.data());
        for (size_t b = 0; b < blocks.size(); ++b) {
          using RowMajor =
              Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
          Eigen::Map<RowMajor> a(ja[b].data(), rows, layout.block_sizes[b]);
          Eigen::Map<RowMajor> d(jd[b].data(), rows, layout.block_sizes[b]);
          const RowMajor a_local = b == 1 ? RowMajor(a * plus) : RowMajor(a);
          const RowMajor d_local = b == 1 ? RowMajor(d * plus) : RowMajor(d);
          EXPECT_LT((a_local - d_local).cwiseAbs().maxCoeff(),
                    1e-9 * std::max(1.0, d_local.cwiseAbs().maxCoeff()))
              << s_.joint(joint).name << " block " << b;
        }
        ExpectGradientsMatch(*pair.analytic, layout, blocks);
      }
    }
  }
}

}  // namespace
}  // namespace skeltrack
