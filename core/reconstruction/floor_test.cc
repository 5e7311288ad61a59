#include "core/reconstruction/floor.h"

#include <gtest/gtest.h>

#include <random>

#include "core/reconstruction/reconstructor.h"
#include "core/reconstruction/synthetic_scene.h"

namespace skeltrack {
namespace {

ReconstructedPoint PointAt(const Eigen::Vector3d& x) {
  ReconstructedPoint p;
  p.position_in_world_mm = x;
  p.centroids = {{0, 0}, {1, 0}, {2, 0}};
  return p;
}

TEST(FloorTest, APlaneMirrorsAndBoundsTheMarkers) {
  const FloorPlane floor{Eigen::Vector3d::UnitY(), 20.0};
  EXPECT_DOUBLE_EQ(floor.HeightOf(Eigen::Vector3d(5, 70, 9)), 50.0);
  EXPECT_LT((floor.Mirror(Eigen::Vector3d(5, 70, 9)) - Eigen::Vector3d(5, -30, 9)).norm(),
            1e-12);
  EXPECT_TRUE(floor.TooLowForAMarker(Eigen::Vector3d(0, 22, 0)));
  EXPECT_FALSE(floor.TooLowForAMarker(Eigen::Vector3d(0, 24, 0)));
}

TEST(FloorTest, TheRigSaysWhichWayIsUp) {
  const std::optional<Eigen::Vector3d> up = WorldUpFromCameras(MakeCameraRing(6));
  ASSERT_TRUE(up.has_value());
  EXPECT_LT((*up - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  EXPECT_FALSE(WorldUpFromCameras({}).has_value());
}

// Feet walking over a shiny floor 5 mm below the world's origin: their
// markers' mirror images give the floor within a millimetre in a few frames;
// the same walk on a matte floor (a knee over an ankle now and then, two
// fixed spots one above the other) gives none.
TEST(FloorTest, MirrorImagesOfWalkingFeetGiveTheFloor) {
  const double floor_mm = -5.0;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.5, 0.5);
  auto frame = [&](int f, bool shiny) {
    std::vector<ReconstructedPoint> points;
    for (int foot = 0; foot < 2; ++foot) {
      const double x = 4.0 * f + 300.0 * foot;  // walking along x
      for (int m = 0; m < 3; ++m) {
        const Eigen::Vector3d marker(x + 60.0 * m, 200.0 * foot + 10.0 * m,
                                     30.0 + 25.0 * m);
        points.push_back(PointAt(marker));
        if (shiny) {
          Eigen::Vector3d mirrored = marker;
          mirrored.z() = 2.0 * floor_mm - marker.z() + jitter(rng);
          points.push_back(PointAt(mirrored));
        }
      }
      // A knee over the ankle once in a while.
      if (f % 7 == 0)
        points.push_back(PointAt(Eigen::Vector3d(x + 3.0, 200.0 * foot, 480.0)));
    }
    // Two static spots one above the other.
    points.push_back(PointAt(Eigen::Vector3d(2000.0, 0.0, 100.0)));
    points.push_back(PointAt(Eigen::Vector3d(2000.0, 2.0, 300.0)));
    return points;
  };
  FloorLearner shiny(Eigen::Vector3d::UnitZ());
  int found_at = -1;
  for (int f = 0; f < 200 && found_at < 0; ++f) {
    shiny.Observe(frame(f, true));
    if (shiny.Floor()) found_at = f;
  }
  ASSERT_GE(found_at, 0);
  EXPECT_LT(found_at, 20);
  EXPECT_NEAR(shiny.Floor()->height_mm, floor_mm, 1.0);
  EXPECT_LT((shiny.Floor()->up - Eigen::Vector3d::UnitZ()).norm(), 1e-12);

  FloorLearner matte(Eigen::Vector3d::UnitZ());
  for (int f = 0; f < 600; ++f) matte.Observe(frame(f, false));
  EXPECT_FALSE(matte.Floor().has_value());
  EXPECT_GT(matte.Pairs(), 100);  // the static pair, every frame

  // A stance held while stepping about: each knee straight over its ankle
  // marker, every frame, their midpoints at 280 mm; the feet's markers
  // below that have no mirror: no floor there.
  FloorLearner stance(Eigen::Vector3d::UnitZ());
  for (int f = 0; f < 600; ++f) {
    std::vector<ReconstructedPoint> points = frame(f, false);
    for (int foot = 0; foot < 2; ++foot) {
      const Eigen::Vector3d ankle(4.0 * f + 300.0 * foot, 200.0 * foot + 100.0, 80.0);
      points.push_back(PointAt(ankle));
      points.push_back(PointAt(ankle + Eigen::Vector3d(1.0, 1.0, 400.0 + jitter(rng))));
    }
    stance.Observe(points);
  }
  EXPECT_FALSE(stance.Floor().has_value());
}

// Once a floor is set, a point more than floor_margin_mm below it is no
// point; one above it, or any with the test off, is.
TEST(FloorTest, NoPointBelowTheFloor) {
  const std::vector<Camera> cameras = MakeCameraRing(6);
  auto reconstructs = [&](const Eigen::Vector3d& x, const ReconstructionOptions& options,
                          bool with_floor) {
    Reconstructor reconstructor(cameras, options);
    if (with_floor) reconstructor.SetFloor(FloorPlane{Eigen::Vector3d::UnitZ(), 0.0});
    std::vector<CameraCentroids> frame(6);
    for (int c = 0; c < 6; ++c) frame[c].push_back(*cameras[c].Project(x));
    const FrameObservations obs = MakeFrameObservations(cameras, frame, 0);
    return reconstructor.Triangulate(obs, {{0, 0}, {2, 0}, {4, 0}}).has_value();
  };
  const Eigen::Vector3d mirror(100.0, 50.0, -40.0), marker(100.0, 50.0, 40.0);
  EXPECT_FALSE(reconstructs(mirror, {}, true));
  EXPECT_TRUE(reconstructs(marker, {}, true));
  EXPECT_TRUE(reconstructs(Eigen::Vector3d(100.0, 50.0, -5.0), {}, true));
  EXPECT_TRUE(reconstructs(mirror, {}, false));
  ReconstructionOptions off;
  off.floor_margin_mm = 0.0;
  EXPECT_TRUE(reconstructs(mirror, off, true));
}

}  // namespace
}  // namespace skeltrack
