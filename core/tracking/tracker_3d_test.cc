#include "core/tracking/tracker_3d.h"

#include <gtest/gtest.h>

namespace skeltrack {
namespace {

ReconstructedPoint At(const Eigen::Vector3d& p) {
  ReconstructedPoint point;
  point.position_in_world_mm = p;
  point.centroids = {{0, 0}, {1, 0}, {2, 0}};
  point.residual_px = 0.1;
  return point;
}

// Records a straight constant-velocity history ending in frame `last`.
void RecordLine(Tracker3d* tracker, int marker, int last, const Eigen::Vector3d& end,
                const Eigen::Vector3d& velocity) {
  for (int f = 0; f <= last; ++f) tracker->Record(marker, f, end - (last - f) * velocity);
}

struct Assignment {
  std::vector<int> point_of_label;
  std::vector<int> label_of_point;
  IdentifyStats stats;
};

Assignment Identify(const Tracker3d& tracker, int frame,
                    const std::vector<ReconstructedPoint>& points, double factor = 1.0,
                    const LookAhead3d& lookahead = {}, std::vector<int> hints = {}) {
  Assignment a;
  a.point_of_label.assign(tracker.NumMarkers(), -1);
  a.label_of_point.assign(points.size(), -1);
  if (hints.empty()) hints.assign(points.size(), -1);
  a.stats = tracker.Identify(frame, points, hints, factor, lookahead, &a.point_of_label,
                             &a.label_of_point);
  return a;
}

TEST(Tracker3dTest, PredictionIsASegmentFromZeroDisplacement) {
  Tracker3d tracker(1, {});
  RecordLine(&tracker, 0, 5, Eigen::Vector3d(100, 0, 1000), Eigen::Vector3d(20, 0, 0));
  PredictionCase which;
  const PredictionSegment3d s = tracker.Predict(0, 6, &which);
  EXPECT_EQ(which, PredictionCase::kLinked);
  EXPECT_TRUE(s.start.isApprox(Eigen::Vector3d(100, 0, 1000)));
  EXPECT_TRUE(s.end.isApprox(Eigen::Vector3d(120, 0, 1000)));
  // Adaptive: min 10 + 3 * 0 (no acceleration) + 0.1 * 20.
  EXPECT_NEAR(s.radius, 12.0, 1e-9);
  EXPECT_NEAR(s.Distance(Eigen::Vector3d(110, 5, 1000)), 5.0, 1e-9);
  EXPECT_NEAR(s.Distance(Eigen::Vector3d(90, 0, 1000)), 10.0, 1e-9);
}

// A marker moving at 30 mm/frame stops dead: the stopped position is the
// segment's start and is found, while a point-only prediction (30 mm ahead,
// radius 13 mm) would miss it.
TEST(Tracker3dTest, FindsAMarkerThatSuddenlyStops) {
  Tracker3d tracker(1, {});
  const Eigen::Vector3d last(0, 0, 1000);
  RecordLine(&tracker, 0, 10, last, Eigen::Vector3d(30, 0, 0));
  const PredictionSegment3d s = tracker.Predict(0, 11);
  EXPECT_GT((s.end - last).norm(), s.radius);  // a point prediction misses it
  const Assignment a =
      Identify(tracker, 11, {At(last + Eigen::Vector3d(0.5, -0.3, 0.2))});
  EXPECT_EQ(a.point_of_label[0], 0);
}

// Fast acceleration from rest: 16 mm off the (zero) prediction is outside the
// normal 10 mm neighbourhood but inside the second pass's 2x.
TEST(Tracker3dTest, SecondPassCatchesFastAcceleration) {
  Tracker3d tracker(1, {});
  RecordLine(&tracker, 0, 10, Eigen::Vector3d(0, 0, 1000), Eigen::Vector3d::Zero());
  const std::vector<ReconstructedPoint> points = {At(Eigen::Vector3d(16, 0, 1000))};
  EXPECT_EQ(Identify(tracker, 11, points, 1.0).point_of_label[0], -1);
  EXPECT_EQ(Identify(tracker, 11, points, 2.0).point_of_label[0], 0);
}

// The adaptive neighbourhood grows with a marker's own recent acceleration,
// so a marker that has been accelerating keeps being found in pass 1; the
// fixed one stays the same for every marker.
TEST(Tracker3dTest, AdaptiveNeighbourhoodFollowsRecentAcceleration) {
  Tracker3d adaptive(2, {});
  Tracking3dOptions fixed_options;
  fixed_options.adaptive_neighbourhood = false;
  Tracker3d fixed(2, fixed_options);
  for (Tracker3d* t : {&adaptive, &fixed}) {
    RecordLine(t, 0, 10, Eigen::Vector3d(0, 0, 1000), Eigen::Vector3d(5, 0, 0));
    // Marker 1 accelerates 6 mm/frame^2 for the last frames.
    Eigen::Vector3d p(0, 500, 1000), v(0, 0, 0);
    for (int f = 0; f <= 10; ++f) {
      if (f > 5) v += Eigen::Vector3d(6, 0, 0);
      p += v;
      t->Record(1, f, p);
    }
  }
  EXPECT_NEAR(adaptive.Predict(0, 11).radius, 10.5, 1e-9);
  EXPECT_NEAR(adaptive.Predict(1, 11).radius, 10.0 + 3.0 * 6.0 + 0.1 * 30.0, 1e-9);
  EXPECT_DOUBLE_EQ(fixed.Predict(0, 11).radius, 25.0);
  EXPECT_DOUBLE_EQ(fixed.Predict(1, 11).radius, 25.0);
}

// Two candidates in the neighbourhood: the one whose extension into f+1 has
// the smaller acceleration wins (Malik et al.).
TEST(Tracker3dTest, LookAheadChoosesTheSmoothestCandidate) {
  Tracker3d tracker(1, {});
  RecordLine(&tracker, 0, 5, Eigen::Vector3d(0, 0, 1000), Eigen::Vector3d(10, 0, 0));
  // True continuation: (13, -3) then (26, -6). Distractor nearer the
  // prediction (10, 0): at (9, 4), whose f+1 extension finds nothing.
  const std::vector<ReconstructedPoint> points = {At(Eigen::Vector3d(13, -3, 1000)),
                                                  At(Eigen::Vector3d(9, 4, 1000))};
  const std::vector<Eigen::Vector3d> next = {Eigen::Vector3d(26, -6, 1000),
                                             Eigen::Vector3d(9, 30, 1000)};
  const LookAhead3d lookahead = [&](const Eigen::Vector3d& predicted,
                                    double radius) -> std::optional<Eigen::Vector3d> {
    std::optional<Eigen::Vector3d> best;
    for (const Eigen::Vector3d& q : next) {
      if ((q - predicted).norm() <= radius &&
          (!best || (q - predicted).norm() < (*best - predicted).norm())) {
        best = q;
      }
    }
    return best;
  };
  const Assignment a = Identify(tracker, 6, points, 1.0, lookahead);
  EXPECT_EQ(a.point_of_label[0], 0);
  EXPECT_EQ(a.stats.ambiguous, 1);
  EXPECT_EQ(a.stats.lookahead_calls, 2);
  // Without look-ahead the nearer distractor would have won.
  EXPECT_EQ(Identify(tracker, 6, points, 1.0, {}).point_of_label[0], 1);
}

// A point built for a marker from its 2-D links decides when it is also the
// marker's nearest candidate; a farther hinted point does not override the
// prediction.
TEST(Tracker3dTest, HintedPointDecidesOnlyWhenNearest) {
  Tracker3d tracker(2, {});
  RecordLine(&tracker, 0, 5, Eigen::Vector3d(0, 0, 1000), Eigen::Vector3d(10, 0, 0));
  RecordLine(&tracker, 1, 5, Eigen::Vector3d(0, 8, 1000), Eigen::Vector3d(10, 0, 0));
  // Point 0 is near both predictions; the hint gives it to marker 0.
  const std::vector<ReconstructedPoint> points = {At(Eigen::Vector3d(10, 3, 1000)),
                                                  At(Eigen::Vector3d(10, 9, 1000))};
  const Assignment a = Identify(tracker, 6, points, 1.0, {}, {0, -1});
  EXPECT_EQ(a.point_of_label[0], 0);
  EXPECT_EQ(a.stats.from_hint, 1);
  // A hinted point 6 mm off while another lies on the prediction: no override.
  const std::vector<ReconstructedPoint> far = {At(Eigen::Vector3d(10, 0, 1000)),
                                               At(Eigen::Vector3d(16, -3, 1000))};
  const Assignment b = Identify(tracker, 6, far, 1.0, {}, {-1, 0});
  EXPECT_EQ(b.stats.from_hint, 0);
  EXPECT_EQ(b.point_of_label[0], 0);
}

// When a marker is left without a point and wants the one another marker
// got nearly as much, neither gets it (lose, don't swap).
TEST(Tracker3dTest, UnclearPointIsWithheld) {
  Tracker3d tracker(2, {});
  RecordLine(&tracker, 0, 5, Eigen::Vector3d(0, 0, 1000), Eigen::Vector3d(2, 0, 0));
  RecordLine(&tracker, 1, 5, Eigen::Vector3d(0, 6, 1000), Eigen::Vector3d(2, 0, 0));
  const Assignment a = Identify(tracker, 6, {At(Eigen::Vector3d(2, 2.5, 1000))});
  EXPECT_EQ(a.point_of_label[0], -1);
  EXPECT_EQ(a.point_of_label[1], -1);
  EXPECT_EQ(a.stats.withheld, 1);
}

// Each point goes to one marker: two markers converging on one point.
TEST(Tracker3dTest, EachPointOnce) {
  Tracker3d tracker(2, {});
  RecordLine(&tracker, 0, 5, Eigen::Vector3d(0, 0, 1000), Eigen::Vector3d(2, 0, 0));
  RecordLine(&tracker, 1, 5, Eigen::Vector3d(0, 6, 1000), Eigen::Vector3d(2, 0, 0));
  const Assignment a = Identify(tracker, 6, {At(Eigen::Vector3d(2, 1, 1000))});
  EXPECT_EQ(a.point_of_label[0], 0);
  EXPECT_EQ(a.point_of_label[1], -1);
}

// Cases 2 and 3: an unlinked marker borrows its linked neighbours' motion;
// alone, it gets the default displacement (zero) and radius.
TEST(Tracker3dTest, CorrelatedAndDefaultCases) {
  Tracker3d tracker(3, {});
  RecordLine(&tracker, 0, 5, Eigen::Vector3d(0, 0, 1000), Eigen::Vector3d(8, 0, 0));
  tracker.Record(1, 5, Eigen::Vector3d(0, 100, 1000));   // new, near marker 0
  tracker.Record(2, 5, Eigen::Vector3d(3000, 0, 1000));  // new, alone
  PredictionCase which;
  const PredictionSegment3d s1 = tracker.Predict(1, 6, &which);
  EXPECT_EQ(which, PredictionCase::kCorrelated);
  EXPECT_TRUE(s1.end.isApprox(Eigen::Vector3d(8, 100, 1000)));
  const PredictionSegment3d s2 = tracker.Predict(2, 6, &which);
  EXPECT_EQ(which, PredictionCase::kDefault);
  EXPECT_TRUE(s2.end.isApprox(s2.start));
  EXPECT_DOUBLE_EQ(s2.radius, 40.0);
}

// A gap longer than max_gap_frames loses the marker for good.
TEST(Tracker3dTest, LostForGoodAfterALongGap) {
  Tracking3dOptions options;
  options.max_gap_frames = 2;
  Tracker3d tracker(1, options);
  RecordLine(&tracker, 0, 5, Eigen::Vector3d(0, 0, 1000), Eigen::Vector3d(1, 0, 0));
  EXPECT_TRUE(tracker.EndFrame(6).empty());
  EXPECT_TRUE(tracker.EndFrame(7).empty());
  EXPECT_TRUE(tracker.Active(0));
  // Within the gap the neighbourhood grows with it, up to max_radius_mm.
  EXPECT_NEAR(tracker.Predict(0, 7).radius, 2.0 * 10.1, 1e-9);
  EXPECT_NEAR(tracker.Predict(0, 8).radius, 3.0 * 10.1, 1e-9);
  EXPECT_NEAR(tracker.Predict(0, 12).radius, 60.0, 1e-9);
  EXPECT_EQ(tracker.EndFrame(8), std::vector<int>{0});
  EXPECT_FALSE(tracker.Active(0));
  EXPECT_TRUE(tracker.Lost(0));
}

TEST(Tracker3dTest, OptionsCheck) {
  Tracking3dOptions options;
  EXPECT_EQ(options.Check(), "");
  options.min_radius_mm = 100.0;
  EXPECT_NE(options.Check().find("min-radius"), std::string::npos);
  options = {};
  options.second_pass_factor = 0.5;
  EXPECT_NE(options.Check().find("second-pass-factor"), std::string::npos);
}

}  // namespace
}  // namespace skeltrack
