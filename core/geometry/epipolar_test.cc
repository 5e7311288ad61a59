#include "core/geometry/epipolar.h"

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
  camera.width_px = 1280;
  camera.height_px = 1024;
  camera.K << 1100, 0, 640, 0, 1120, 512, 0, 0, 1;
  camera.distortion = distortion;
  camera.cam_from_world_rotation.row(0) = x;
  camera.cam_from_world_rotation.row(1) = y;
  camera.cam_from_world_rotation.row(2) = z;
  camera.cam_from_world_translation_mm = -camera.cam_from_world_rotation * center;
  return camera;
}

TEST(EpipolarTest, CorrespondingPointsSatisfyConstraintOnRandomScenes) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int used = 0;
  for (int scene = 0; scene < 20; ++scene) {
    const Camera a =
        LookAtCamera(Eigen::Vector3d(unit(rng), unit(rng), 0.3) * 4000.0,
                     Eigen::Vector3d(0, 0, 1000), {-0.2, 0.05, 0.001, 0.0, 0.0});
    const Camera b =
        LookAtCamera(Eigen::Vector3d(unit(rng), unit(rng), 0.5) * 4000.0,
                     Eigen::Vector3d(0, 0, 1000), {0.1, -0.02, 0.0, 0.002, 0.0});
    const Eigen::Matrix3d f = FundamentalMatrix(a, b);
    EXPECT_NEAR(f.norm(), 1.0, 1e-12);
    EXPECT_NEAR(f.determinant(), 0.0, 1e-12);  // rank 2
    for (int i = 0; i < 50; ++i) {
      const Eigen::Vector3d point(unit(rng) * 800.0, unit(rng) * 800.0,
                                  1000 + unit(rng) * 800.0);
      // Only points both cameras see: outside the image the lens model need
      // not be invertible.
      const std::optional<Eigen::Vector2d> projected_a = a.Project(point);
      const std::optional<Eigen::Vector2d> projected_b = b.Project(point);
      if (!projected_a || !projected_b || !a.InImage(*projected_a) ||
          !b.InImage(*projected_b)) {
        continue;
      }
      ++used;
      const Eigen::Vector2d pa = *projected_a, pb = *projected_b;
      const Eigen::Vector2d ua = a.UndistortPixel(pa), ub = b.UndistortPixel(pb);
      EXPECT_LT(std::abs(ub.homogeneous().dot(f * ua.homogeneous())), 1e-9);
      EXPECT_LT(EpipolarDistancePx(f, ua, ub), 1e-6);
      EXPECT_LT(SymmetricEpipolarDistancePx(f, ua, ub), 1e-6);
      EXPECT_LT(PointLineDistancePx(EpipolarLineOfPixel(a, f, pa), ub), 1e-6);
    }
  }
  EXPECT_GT(used, 500);
}

TEST(EpipolarTest, DistanceIsInPixels) {
  // Two parallel cameras side by side (a stereo pair along x): epipolar lines
  // are image rows, so the distance is the row difference.
  Camera a = LookAtCamera({0, -3000, 1000}, {0, 0, 1000}, {0, 0, 0, 0, 0});
  Camera b = a;
  b.cam_from_world_translation_mm -= Eigen::Vector3d(500, 0, 0);
  const Eigen::Matrix3d f = FundamentalMatrix(a, b);
  const Eigen::Vector3d line = EpipolarLine(f, {300.0, 400.0});
  EXPECT_NEAR(line.head<2>().norm(), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(line.y()), 1.0, 1e-12);  // horizontal line y = 400
  EXPECT_NEAR(EpipolarDistancePx(f, {300.0, 400.0}, {100.0, 400.0}), 0.0, 1e-9);
  EXPECT_NEAR(EpipolarDistancePx(f, {300.0, 400.0}, {100.0, 407.5}), 7.5, 1e-9);
  EXPECT_NEAR(SymmetricEpipolarDistancePx(f, {300.0, 400.0}, {900.0, 397.0}), 3.0, 1e-9);
}

TEST(EpipolarTest, LineOfPointPassesThroughEpipole) {
  const Camera a = LookAtCamera({-3000, -3000, 2000}, {0, 0, 1000}, {0, 0, 0, 0, 0});
  const Camera b = LookAtCamera({3000, -3000, 2000}, {0, 0, 1000}, {0, 0, 0, 0, 0});
  const Eigen::Matrix3d f = FundamentalMatrix(a, b);
  // The epipole in b is the image of a's centre; every epipolar line in b passes through
  // it.
  const Eigen::Vector3d epipole = b.ProjectionMatrix() * a.CenterInWorld().homogeneous();
  for (const Eigen::Vector2d& pa : {Eigen::Vector2d(10, 20), Eigen::Vector2d(900, 700)}) {
    const Eigen::Vector3d line = EpipolarLine(f, pa);
    EXPECT_LT(std::abs(line.dot(epipole / epipole.norm())), 1e-9);
  }
}

}  // namespace
}  // namespace skeltrack
