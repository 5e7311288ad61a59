#include "core/identification/marker_discovery.h"

#include <gtest/gtest.h>

#include <cmath>

namespace skeltrack {
namespace {

// A wrist (joint 0) moving 8 mm per frame along x with a hand marker 80 mm
// from it turning about it (label 1, to discover); label 0, a wrist-bar
// marker on the same joint, is found every frame; a static reflection and a
// marker of another limb swinging nearby are anonymous points too.
struct Scene {
  static Eigen::Vector3d Joint(int f) { return {8.0 * f, 0.0, 1000.0}; }
  static Eigen::Vector3d Hand(int f) {
    const double a = 0.05 * f;
    return Joint(f) + 80.0 * Eigen::Vector3d(std::cos(a), 0.0, -std::sin(a));
  }
  static Eigen::Vector3d Bar(int f) { return Joint(f) + Eigen::Vector3d(0, 60, 0); }
  static Eigen::Vector3d Swinging(int f) {
    return Joint(f) + Eigen::Vector3d(0, -60.0 - 40.0 * std::sin(0.3 * f), 40.0);
  }
};

ReconstructedPoint Point(const Eigen::Vector3d& p, int cameras = 3) {
  ReconstructedPoint point;
  point.position_in_world_mm = p;
  for (int c = 0; c < cameras; ++c) point.centroids.push_back({c, 0});
  return point;
}

BodyState Body(int f) {
  BodyState body;
  body.valid = true;
  body.joint_in_world_mm = {Scene::Joint(f)};
  body.joint_parent = {-1};
  body.anchors.resize(2);
  body.anchors[0].joint = 0;  // the bar marker has a sphere; the hand none
  body.anchors[0].distance_mm = 60.0;
  return body;
}

struct Frame {
  std::vector<ReconstructedPoint> points;
  std::vector<int> label_of_point;
  std::vector<LabelEstimate> labels;
};

// Points: 0 the bar marker (label 0), 1 a static reflection, 2 the swinging
// marker, 3 the hand marker.
Frame MakeFrame(int f, bool bar_found = true) {
  Frame frame;
  frame.points = {Point(Scene::Bar(f)), Point(Eigen::Vector3d(40, 30, 1050)),
                  Point(Scene::Swinging(f)), Point(Scene::Hand(f))};
  frame.label_of_point = {bar_found ? 0 : -1, -1, -1, -1};
  frame.labels.resize(2);
  if (bar_found) frame.labels[0].SetFromPoint(frame.points[0], 0, MarkerSource::kTracked);
  return frame;
}

TEST(MarkerDiscoveryTest, FindsTheAnonymousPointThatKeepsItsDistanceToTheJoint) {
  DiscoveryOptions options;
  MarkerDiscovery discovery({-1, 0}, options);
  ASSERT_TRUE(discovery.Active());
  for (int f = 0; f < options.min_frames - 1; ++f) {
    const Frame frame = MakeFrame(f);
    EXPECT_TRUE(
        discovery.Update(f, frame.points, frame.label_of_point, frame.labels, Body(f))
            .empty())
        << "frame " << f;
  }
  const int f = options.min_frames - 1;
  const Frame frame = MakeFrame(f);
  const std::vector<MarkerDiscovery::Found> found =
      discovery.Update(f, frame.points, frame.label_of_point, frame.labels, Body(f));
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].label, 1);
  EXPECT_EQ(found[0].point, 3);
  EXPECT_NEAR(found[0].distance_mm, 80.0, 1e-9);
  EXPECT_LT(found[0].spread_mm, 1e-6);
  // Its run before: frames 0 .. min_frames - 2, on the hand marker's points.
  ASSERT_EQ(static_cast<int>(found[0].earlier.size()), options.min_frames - 1);
  for (int k = 0; k < options.min_frames - 1; ++k) {
    EXPECT_EQ(found[0].earlier[k].frame, k);
    EXPECT_NEAR((found[0].earlier[k].position_in_world_mm - Scene::Hand(k)).norm(), 0.0,
                1e-9);
    EXPECT_EQ(found[0].earlier[k].centroids.size(), 3u);
  }
  EXPECT_FALSE(discovery.Active());
}

TEST(MarkerDiscoveryTest, WaitsWhileAMarkerOfTheJointIsLost) {
  const DiscoveryOptions options;
  MarkerDiscovery discovery({-1, 0}, options);
  // The bar marker lost from frame 10 on: its own point, anonymous, keeps
  // its distance too, so the candidate might be it.
  int found_at = -1;
  for (int f = 0; f < 2 * options.min_frames && found_at < 0; ++f) {
    const Frame frame = MakeFrame(f, f < 10);
    if (!discovery.Update(f, frame.points, frame.label_of_point, frame.labels, Body(f))
             .empty())
      found_at = f;
  }
  EXPECT_EQ(found_at, -1);
  // The bar marker placed by the model 100 mm off its real point, which is
  // anonymous and keeps its distance as the hand marker's does: nothing.
  MarkerDiscovery again({-1, 0}, options);
  for (int f = 0; f < 2 * options.min_frames; ++f) {
    Frame frame = MakeFrame(f, false);
    frame.labels[0].found = true;  // placed by the model, no point
    frame.labels[0].source = MarkerSource::kPredicted;
    frame.labels[0].position_in_world_mm = Scene::Bar(f) + Eigen::Vector3d(0, 0, 100);
    EXPECT_TRUE(again.Update(f, frame.points, frame.label_of_point, frame.labels, Body(f))
                    .empty());
  }
}

TEST(MarkerDiscoveryTest, AStillJointOrACloseLabelGivesNothing) {
  const DiscoveryOptions options;
  // The joint does not move: the static reflection keeps its distance too.
  MarkerDiscovery still({-1, 0}, options);
  for (int f = 0; f < 3 * options.min_frames; ++f) {
    Frame frame = MakeFrame(0);
    EXPECT_TRUE(still.Update(f, frame.points, frame.label_of_point, frame.labels, Body(0))
                    .empty());
  }
  // The hand point within 20 mm of another label's position every frame.
  MarkerDiscovery close({-1, 0}, options);
  for (int f = 0; f < 3 * options.min_frames; ++f) {
    Frame frame = MakeFrame(f);
    frame.labels[0].position_in_world_mm = Scene::Hand(f) + Eigen::Vector3d(0, 10, 0);
    EXPECT_TRUE(close.Update(f, frame.points, frame.label_of_point, frame.labels, Body(f))
                    .empty());
  }
  // Two-camera points are no candidates.
  MarkerDiscovery two({-1, 0}, options);
  for (int f = 0; f < 3 * options.min_frames; ++f) {
    Frame frame = MakeFrame(f);
    frame.points[3] = Point(Scene::Hand(f), 2);
    EXPECT_TRUE(
        two.Update(f, frame.points, frame.label_of_point, frame.labels, Body(f)).empty());
  }
}

TEST(MarkerDiscoveryTest, ALabelFoundOtherwiseOrOptionsOffIsNotLookedFor) {
  DiscoveryOptions options;
  MarkerDiscovery discovery({-1, 0}, options);
  Frame frame = MakeFrame(0);
  frame.labels[1].found = true;
  frame.labels[1].position_in_world_mm = Scene::Hand(0);
  frame.labels[1].source = MarkerSource::kTracked;
  discovery.Update(0, frame.points, frame.label_of_point, frame.labels, Body(0));
  EXPECT_FALSE(discovery.Active());
  options.enabled = false;
  EXPECT_FALSE(MarkerDiscovery({-1, 0}, options).Active());
  EXPECT_FALSE(MarkerDiscovery({-1, -1}, DiscoveryOptions{}).Active());
  options = DiscoveryOptions{};
  options.min_frames = 1;
  EXPECT_NE(options.Check(), "");
}

}  // namespace
}  // namespace skeltrack
