#include "core/tracking/tracker_2d.h"

#include <gtest/gtest.h>

#include "core/reconstruction/synthetic_scene.h"

namespace skeltrack {
namespace {

// On a moving 41-marker scene with noise, dropouts and ghosts, 2-D links are
// right essentially always and cover nearly every continued marker image.
TEST(Tracker2dTest, LinksMovingCentroidsCorrectly) {
  const std::vector<Camera> cameras = MakeCameraRing(8);
  const auto truth = MakeSmoothMotion(41, 60, 100.0, 5);
  RenderOptions render;
  render.noise_px = 0.2;
  render.dropout_probability = 0.02;
  render.random_ghosts_per_camera = 3;
  const RenderedScene scene = RenderCentroids(cameras, truth, 100.0, render);
  std::vector<FrameObservations> obs;
  for (int f = 0; f < 60; ++f) {
    obs.push_back(MakeFrameObservations(cameras, scene.capture.frames[f], f));
  }
  const Tracker2d tracker({});
  Links2d previous_links;
  int correct = 0, wrong = 0, continued = 0;
  for (int f = 1; f < 60; ++f) {
    const Links2d links =
        tracker.Link(f >= 2 ? &obs[f - 2] : nullptr, previous_links, obs[f - 1], obs[f],
                     f + 1 < 60 ? &obs[f + 1] : nullptr);
    for (int c = 0; c < 8; ++c) {
      const auto& now = scene.labels[f][c];
      const auto& before = scene.labels[f - 1][c];
      for (size_t k = 0; k < now.size(); ++k) {
        if (now[k] >= 0 && std::count(before.begin(), before.end(), now[k]) > 0)
          ++continued;
        const int i = links[c][k];
        if (i < 0 || now[k] < 0) continue;
        (before[i] == now[k] ? correct : wrong)++;
      }
    }
    previous_links = links;
  }
  EXPECT_GT(continued, 10000);
  EXPECT_LE(wrong, continued / 1000);
  EXPECT_GE(correct, continued * 97 / 100);
}

// A pinhole camera of 1000 x 1000 px, f = 1000 px.
Camera OneCamera() {
  Camera camera;
  camera.K << 1000, 0, 500, 0, 1000, 500, 0, 0, 1;
  camera.width_px = camera.height_px = 1000;
  return camera;
}

// Two centroids whose neighbourhoods overlap: the f+1 look-ahead keeps each
// on its own straight path.
TEST(Tracker2dTest, LookAheadResolvesOverlappingNeighbourhoods) {
  const std::vector<Camera> cameras = {OneCamera()};
  // A moves right 4 px/frame along y=100; B moves up-right along a line
  // crossing A's path near frame 2.
  auto a = [](int f) { return Eigen::Vector2d(100 + 4 * f, 100); };
  auto b = [](int f) { return Eigen::Vector2d(104 + 4 * f, 108 - 3 * f); };
  std::vector<FrameObservations> obs;
  for (int f = 0; f < 5; ++f) {
    // Listed in swapped order every other frame, so order means nothing.
    std::vector<CameraCentroids> frame = {f % 2 ? CameraCentroids{b(f), a(f)}
                                                : CameraCentroids{a(f), b(f)}};
    obs.push_back(MakeFrameObservations(cameras, frame, f));
  }
  auto label = [](int f, int i) { return (f % 2 ? 1 - i : i); };  // 0 = A, 1 = B
  const Tracker2d tracker({});
  Links2d previous_links;
  Tracking2dStats stats;
  for (int f = 1; f < 5; ++f) {
    const Links2d links =
        tracker.Link(f >= 2 ? &obs[f - 2] : nullptr, previous_links, obs[f - 1], obs[f],
                     f + 1 < 5 ? &obs[f + 1] : nullptr, &stats);
    for (int k = 0; k < 2; ++k) {
      ASSERT_GE(links[0][k], 0) << "frame " << f;
      EXPECT_EQ(label(f - 1, links[0][k]), label(f, k)) << "frame " << f;
    }
    previous_links = links;
  }
  EXPECT_GT(stats.ambiguous, 0);
}

// The seed frame in the middle of a fast movement: two centroids of a bar
// 20 px apart move 25 px a frame along it. At the first link nothing has a
// velocity; within the default radius the front centroid's nearest
// continuation is the rear one's, and the wider start radius with the f+1
// look-ahead keeps each on its own straight path.
TEST(Tracker2dTest, FirstLinkFollowsAFastStartByTheLookAhead) {
  const std::vector<Camera> cameras = {OneCamera()};
  auto rear = [](int f) { return Eigen::Vector2d(100 + 25 * f, 300); };
  auto front = [](int f) { return Eigen::Vector2d(120 + 25 * f, 300); };
  std::vector<FrameObservations> obs;
  for (int f = 0; f < 3; ++f) {
    obs.push_back(MakeFrameObservations(
        cameras,
        {f % 2 ? CameraCentroids{front(f), rear(f)} : CameraCentroids{rear(f), front(f)}},
        f));
  }
  // Frame 1 lists front first: links[0][0] is the front centroid's.
  const Tracker2d tracker({});
  const Links2d links = tracker.Link(nullptr, {}, obs[0], obs[1], &obs[2]);
  EXPECT_EQ(links[0][0], 1);  // front of frame 0
  EXPECT_EQ(links[0][1], 0);  // rear of frame 0

  Tracking2dOptions narrow;
  narrow.start_radius_px = narrow.default_radius_px;
  const Links2d narrow_links =
      Tracker2d(narrow).Link(nullptr, {}, obs[0], obs[1], &obs[2]);
  EXPECT_EQ(narrow_links[0][0], -1);  // the front moved beyond the radius
  EXPECT_EQ(narrow_links[0][1], 1);   // the rear took the front's place
}

TEST(Tracker2dTest, OptionsCheck) {
  Tracking2dOptions options;
  EXPECT_EQ(options.Check(), "");
  options.search_radius_px = 0.0;
  EXPECT_NE(options.Check().find("search-radius-2d"), std::string::npos);
  options = {};
  options.start_radius_px = -1.0;
  EXPECT_NE(options.Check().find("start-radius-2d"), std::string::npos);
}

}  // namespace
}  // namespace skeltrack
