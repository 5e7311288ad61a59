#include "core/geometry/triangulation.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <numeric>
#include <random>

namespace skeltrack {
namespace {

Camera LookAtCamera(const Eigen::Vector3d& center, const Eigen::Vector3d& target,
                    std::array<double, 5> distortion) {
  const Eigen::Vector3d z = (target - center).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitZ().cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Camera camera;
  camera.width_px = 2048;
  camera.height_px = 1536;
  camera.K << 1500, 0, 1024, 0, 1500, 768, 0, 0, 1;
  camera.distortion = distortion;
  camera.cam_from_world_rotation.row(0) = x;
  camera.cam_from_world_rotation.row(1) = y;
  camera.cam_from_world_rotation.row(2) = z;
  camera.cam_from_world_translation_mm = -camera.cam_from_world_rotation * center;
  return camera;
}

// Eight cameras on a 4 m circle, 2.5 m high, looking at the capture volume.
std::vector<Camera> Rig() {
  std::vector<Camera> rig;
  for (int i = 0; i < 8; ++i) {
    const double angle = 2.0 * M_PI * i / 8.0;
    rig.push_back(
        LookAtCamera({4000.0 * std::cos(angle), 4000.0 * std::sin(angle), 2500.0},
                     {0, 0, 1000}, {-0.15 + 0.01 * i, 0.04, 0.0005, -0.0003, 0.0}));
    rig.back().name = "cam_" + std::to_string(i);
  }
  return rig;
}

double Cost(const std::vector<TriangulationView>& views, const Eigen::Vector3d& point) {
  double cost = 0.0;
  for (const TriangulationView& view : views) {
    cost += (*view.camera->Project(point) - view.pixel_px).squaredNorm();
  }
  return cost;
}

TEST(TriangulationTest, ExactOnNoiseFreeRandomScenes) {
  const std::vector<Camera> rig = Rig();
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> count(2, 8);
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Vector3d truth(unit(rng) * 1000, unit(rng) * 1000,
                                1000 + unit(rng) * 900);
    std::vector<int> indices(8);
    std::iota(indices.begin(), indices.end(), 0);
    std::shuffle(indices.begin(), indices.end(), rng);
    indices.resize(count(rng));
    std::vector<Eigen::Vector2d> pixels;
    for (int index : indices) pixels.push_back(*rig[index].Project(truth));
    for (bool refine : {false, true}) {
      TriangulationOptions options;
      options.refine = refine;
      const TriangulationResult result = TriangulatePoint(rig, indices, pixels, options);
      ASSERT_TRUE(result.ok) << ToString(result.status);
      EXPECT_EQ(result.status, TriangulationStatus::kOk);
      EXPECT_EQ(result.num_views, static_cast<int>(indices.size()));
      EXPECT_LT((result.point_in_world_mm - truth).norm(), 1e-6);
      EXPECT_LT(result.mean_residual_px, 1e-6);
      EXPECT_LT(result.max_residual_px, 1e-6);
    }
  }
}

TEST(TriangulationTest, RefinementReachesTheReprojectionOptimum) {
  const std::vector<Camera> rig = Rig();
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.5);  // px
  double dlt_error_sum = 0.0, refined_error_sum = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d truth(unit(rng) * 1000, unit(rng) * 1000,
                                1000 + unit(rng) * 900);
    std::vector<TriangulationView> views;
    for (const Camera& camera : rig) {
      const Eigen::Vector2d pixel =
          *camera.Project(truth) + Eigen::Vector2d(noise(rng), noise(rng));
      views.push_back(MakeTriangulationView(camera, pixel));
    }
    TriangulationOptions linear;
    linear.refine = false;
    const TriangulationResult dlt = TriangulatePoint(views, linear);
    const TriangulationResult refined = TriangulatePoint(views);
    ASSERT_TRUE(dlt.ok);
    ASSERT_TRUE(refined.ok);
    EXPECT_GE(refined.refine_iterations, 1);
    const double refined_cost = Cost(views, refined.point_in_world_mm);
    EXPECT_LE(refined_cost, Cost(views, dlt.point_in_world_mm) + 1e-12);
    // A minimum: no axis step of 1 um lowers the cost.
    for (int k = 0; k < 3; ++k) {
      for (double sign : {-1.0, 1.0}) {
        const Eigen::Vector3d moved =
            refined.point_in_world_mm + sign * 1e-3 * Eigen::Vector3d::Unit(k);
        EXPECT_GE(Cost(views, moved), refined_cost - 1e-9);
      }
    }
    // Residuals are the per-camera reprojection errors.
    for (int i = 0; i < refined.num_views; ++i) {
      EXPECT_NEAR(refined.residuals_px[i],
                  (*rig[i].Project(refined.point_in_world_mm) - views[i].pixel_px).norm(),
                  1e-12);
    }
    EXPECT_EQ(refined.Residuals().size(), 8u);
    EXPECT_GT(refined.mean_residual_px, 0.05);
    EXPECT_LT(refined.mean_residual_px, 2.0);
    dlt_error_sum += (dlt.point_in_world_mm - truth).norm();
    refined_error_sum += (refined.point_in_world_mm - truth).norm();
  }
  // 0.5 px at ~4 m with f = 1500 px is ~1.3 mm per ray; 8 rays give well under that.
  EXPECT_LT(refined_error_sum / 200, 1.0);
  EXPECT_LT(dlt_error_sum / 200, 1.5);
}

TEST(TriangulationTest, OverloadsAgree) {
  const std::vector<Camera> rig = Rig();
  const Eigen::Vector3d truth(120.0, -340.0, 1250.0);
  const std::vector<int> indices = {1, 4, 6};
  std::vector<const Camera*> cameras;
  std::vector<Eigen::Vector2d> pixels;
  for (int index : indices) {
    cameras.push_back(&rig[index]);
    pixels.push_back(*rig[index].Project(truth) + Eigen::Vector2d(0.3, -0.2));
  }
  const TriangulationResult by_index = TriangulatePoint(rig, indices, pixels);
  const TriangulationResult by_pointer = TriangulatePoint(cameras, pixels);
  ASSERT_TRUE(by_index.ok && by_pointer.ok);
  EXPECT_EQ(by_index.point_in_world_mm, by_pointer.point_in_world_mm);
  EXPECT_EQ(by_index.mean_residual_px, by_pointer.mean_residual_px);
}

TEST(TriangulationTest, TooFewAndTooManyViews) {
  const std::vector<Camera> rig = Rig();
  const std::vector<int> one = {0};
  const std::vector<Eigen::Vector2d> one_pixel = {{100.0, 100.0}};
  const TriangulationResult few = TriangulatePoint(rig, one, one_pixel);
  EXPECT_FALSE(few.ok);
  EXPECT_EQ(few.status, TriangulationStatus::kTooFewViews);
  EXPECT_STREQ(ToString(few.status), "too_few_views");

  std::vector<int> many(kMaxTriangulationViews + 1, 0);
  std::vector<Eigen::Vector2d> many_pixels(many.size(), Eigen::Vector2d(100.0, 100.0));
  for (size_t i = 0; i < many.size(); ++i) many[i] = static_cast<int>(i % rig.size());
  const TriangulationResult too_many = TriangulatePoint(rig, many, many_pixels);
  EXPECT_FALSE(too_many.ok);
  EXPECT_EQ(too_many.status, TriangulationStatus::kTooManyViews);
}

TEST(TriangulationTest, DegenerateViews) {
  const std::vector<Camera> rig = Rig();
  const Eigen::Vector2d pixel = *rig[0].Project({0, 0, 1000});
  // The same camera twice: the ray is known, the depth is not.
  const std::vector<int> same = {0, 0};
  const std::vector<Eigen::Vector2d> pixels = {pixel, pixel};
  const TriangulationResult coincident = TriangulatePoint(rig, same, pixels);
  EXPECT_FALSE(coincident.ok);
  EXPECT_EQ(coincident.status, TriangulationStatus::kDegenerate);

  // Two parallel cameras and the principal point: parallel rays, point at infinity.
  Camera a = LookAtCamera({0, -3000, 1000}, {0, 0, 1000}, {0, 0, 0, 0, 0});
  Camera b = a;
  b.cam_from_world_translation_mm += Eigen::Vector3d(500, 0, 0);
  const std::vector<const Camera*> cameras = {&a, &b};
  const std::vector<Eigen::Vector2d> centre = {{1024.0, 768.0}, {1024.0, 768.0}};
  const TriangulationResult parallel = TriangulatePoint(cameras, centre);
  EXPECT_FALSE(parallel.ok);
  EXPECT_EQ(parallel.status, TriangulationStatus::kDegenerate);
}

TEST(TriangulationTest, PointBehindACameraFails) {
  // Two cameras looking the same way (+y), one 3 m behind the other; the
  // point sits between them, so it is behind the front camera. Its image in
  // the front camera is what the algebra (not a real lens) would give.
  Camera back = LookAtCamera({0, -3000, 1000}, {0, 0, 1000}, {0, 0, 0, 0, 0});
  Camera front = LookAtCamera({300, 0, 1200}, {300, 3000, 1200}, {0, 0, 0, 0, 0});
  const Eigen::Vector3d point(100.0, -1500.0, 1100.0);
  ASSERT_TRUE(back.Project(point).has_value());
  ASSERT_FALSE(front.Project(point).has_value());
  const Eigen::Vector2d algebraic =
      (front.ProjectionMatrix() * point.homogeneous()).hnormalized();
  const std::vector<const Camera*> cameras = {&back, &front};
  const std::vector<Eigen::Vector2d> pixels = {*back.Project(point), algebraic};
  TriangulationOptions options;
  options.refine = false;
  const TriangulationResult result = TriangulatePoint(cameras, pixels, options);
  EXPECT_FALSE(result.ok);
  EXPECT_EQ(result.status, TriangulationStatus::kBehindCamera);
}

TEST(TriangulationTest, ReprojectionErrorBehindIsInfinite) {
  const std::vector<Camera> rig = Rig();
  EXPECT_TRUE(
      std::isinf(ReprojectionErrorPx(rig[0], rig[0].CenterInWorld() * 2.0, {0, 0})));
  const Eigen::Vector3d point(0, 0, 1000);
  EXPECT_NEAR(
      ReprojectionErrorPx(rig[0], point, *rig[0].Project(point) + Eigen::Vector2d(3, 4)),
      5.0, 1e-9);
}

TEST(TriangulationTest, OptionsCheck) {
  EXPECT_EQ(TriangulationOptions().Check(), "");
  EXPECT_EQ(TriangulationOptions::Registry().Check(TriangulationOptions()), "");
  EXPECT_EQ(TriangulationOptions::Registry().fields.size(), 5u);
  TriangulationOptions options;
  options.max_refine_iterations = 0;
  EXPECT_NE(options.Check().find("max_refine_iterations"), std::string::npos);
  options = {};
  options.refine_step_tolerance_mm = 0.0;
  EXPECT_NE(options.Check().find("refine_step_tolerance_mm"), std::string::npos);
  options = {};
  options.min_depth_mm = -1.0;
  EXPECT_NE(options.Check().find("min_depth_mm"), std::string::npos);
  options = {};
  options.degenerate_ratio = 1.0;
  EXPECT_NE(options.Check().find("degenerate_ratio"), std::string::npos);
}

}  // namespace
}  // namespace skeltrack
