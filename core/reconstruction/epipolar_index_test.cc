#include "core/reconstruction/epipolar_index.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "core/reconstruction/synthetic_scene.h"

namespace skeltrack {
namespace {

// The bucketed query returns exactly the brute-force set, for every pair of
// a ring (epipoles inside the image for opposite cameras, far away for
// neighbours at right angles).
TEST(EpipolarIndexTest, MatchesBruteForceOnEveryPairOfARing) {
  const std::vector<Camera> cameras = MakeCameraRing(8);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  int total_hits = 0;
  for (int a = 0; a < 8; ++a) {
    for (int b = 0; b < 8; ++b) {
      if (a == b) continue;
      const CameraPairGeometry pair =
          CameraPairGeometry::Make(cameras[a], cameras[b], a, b, /*band_px=*/3.0);
      std::vector<Eigen::Vector2d> points_b(400);
      for (Eigen::Vector2d& p : points_b) p = Eigen::Vector2d(u(rng), u(rng));
      // A few points right at the epipole, where angles say nothing.
      const Eigen::Vector3d e = pair.epipole_in_b;
      if (std::abs(e.z()) > 1e-9) points_b[0] = e.head<2>() / e.z();
      const EpipolarIndex index(pair, points_b);
      for (int q = 0; q < 200; ++q) {
        const Eigen::Vector2d query(u(rng), u(rng));
        const Eigen::Vector3d line = pair.LineInB(query);
        std::vector<int> expected, got;
        for (int j = 0; j < static_cast<int>(points_b.size()); ++j) {
          if (DistanceToLine(line, points_b[j]) <= pair.band_normalized)
            expected.push_back(j);
        }
        index.ForEachInBand(query, [&](int j) { got.push_back(j); });
        std::sort(got.begin(), got.end());
        ASSERT_EQ(got, expected) << "pair " << a << "," << b;
        total_hits += static_cast<int>(got.size());
      }
    }
  }
  EXPECT_GT(total_hits, 1000);  // the test exercises real hits
}

// A true correspondence lies on the epipolar line (distance ~ 0).
TEST(EpipolarIndexTest, TrueMatchOnTheLine) {
  const std::vector<Camera> cameras = MakeCameraRing(4);
  const CameraPairGeometry pair =
      CameraPairGeometry::Make(cameras[0], cameras[1], 0, 1, 1.0);
  const Eigen::Vector3d point(120.0, -80.0, 1300.0);
  const Eigen::Vector2d pa = cameras[0].PixelToNormalized(*cameras[0].Project(point));
  const Eigen::Vector2d pb = cameras[1].PixelToNormalized(*cameras[1].Project(point));
  EXPECT_LT(DistanceToLine(pair.LineInB(pa), pb), 1e-9);
  EXPECT_GT(DistanceToLine(pair.LineInB(pa), pb + Eigen::Vector2d(0.0, 0.01)), 1e-4);
}

}  // namespace
}  // namespace skeltrack
