// The offline fill of model-placed runs: interpolation of short runs, the
// corrected placement of long ones, one-sided runs, the segment's turn, and
// the guards.

#include "core/pipeline/gap_fill.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <vector>

namespace skeltrack {
namespace {

constexpr int kFrames = 60;

// A marker circling at 1 m/s (100 Hz, radius 200 mm): far from straight over
// a long run, nearly straight over a few frames.
Eigen::Vector3d Truth(int f) {
  const double angle = 0.05 * f;
  return {200.0 * std::cos(angle), 200.0 * std::sin(angle), 1000.0 + 2.0 * f};
}

// One label (and a second one far away) measured in every frame but
// [first, last], where it is placed `bias(f)` off its truth.
template <typename Bias>
TrackResult Scene(int first, int last, Bias bias) {
  TrackResult result;
  result.labels = {"LFIN", "RFIN"};
  result.Resize(kFrames);
  for (int f = 0; f < kFrames; ++f) {
    LabelledPoint& p = result.At(f, 0);
    p.position_mm = Truth(f);
    p.source = MarkerSource::kTrinocular;
    if (f >= first && f <= last) {
      p.position_mm += bias(f);
      p.source = MarkerSource::kPredicted;
      p.flagged = true;
    }
    LabelledPoint& other = result.At(f, 1);
    other.position_mm = Eigen::Vector3d(-1000.0, 0.0, 1000.0);
    other.source = MarkerSource::kTrinocular;
  }
  return result;
}

double MaxError(const TrackResult& result, int first, int last) {
  double worst = 0.0;
  for (int f = first; f <= last; ++f) {
    worst = std::max(worst, (result.At(f, 0).position_mm - Truth(f)).norm());
  }
  return worst;
}

TEST(GapFillTest, AShortRunIsInterpolatedBetweenItsMeasuredFrames) {
  TrackResult result = Scene(20, 23, [](int) { return Eigen::Vector3d(0, 0, 30); });
  std::vector<uint8_t> filled(result.points.size(), 0);
  const GapFillStats stats = FillPlacedGaps({}, &result, {}, &filled);
  EXPECT_EQ(stats.runs_interpolated, 1);
  EXPECT_EQ(stats.runs_corrected, 0);
  EXPECT_EQ(stats.frames_filled, 4);
  for (int f = 20; f <= 23; ++f) {
    const double t = (f - 19) / 5.0;
    EXPECT_LT(
        (result.At(f, 0).position_mm - ((1 - t) * Truth(19) + t * Truth(24))).norm(),
        1e-9);
    // Still placed, for review; marked filled.
    EXPECT_EQ(result.At(f, 0).source, MarkerSource::kPredicted);
    EXPECT_TRUE(result.At(f, 0).flagged);
    EXPECT_EQ(filled[static_cast<size_t>(f) * 2], 1);
  }
  EXPECT_EQ(filled[19 * 2], 0);
  // The chord of 5 frames of the circle is within 2 mm of it; the placement
  // was 30 mm off.
  EXPECT_LT(MaxError(result, 20, 23), 2.0);
}

TEST(GapFillTest, ALongRunKeepsThePlacementsMotionAndMeetsItsMeasuredSides) {
  // The placement's bias drifts from 20 to 35 mm over the run (the fitted
  // skeleton off its markers).
  auto bias = [](int f) { return Eigen::Vector3d(20.0 + 0.5 * (f - 10), -10.0, 5.0); };
  TrackResult result = Scene(10, 40, bias);
  const GapFillStats stats = FillPlacedGaps({}, &result);
  EXPECT_EQ(stats.runs_corrected, 1);
  EXPECT_EQ(stats.frames_filled, 31);
  // The bias is linear in time, the correction too: what remains is the
  // velocity's error from the circle's curvature (0.5 mm a frame).
  EXPECT_LT(MaxError(result, 10, 40), 1.5);

  // Interpolated instead, the 31 frames cut across the circle.
  TrackResult chord = Scene(10, 40, bias);
  GapFillOptions options;
  options.max_interpolated_frames = 100;
  FillPlacedGaps(options, &chord);
  EXPECT_GT(MaxError(chord, 10, 40), 20.0);
}

TEST(GapFillTest, ARunWithOneMeasuredSideTakesThatSidesCorrection) {
  auto bias = [](int) { return Eigen::Vector3d(0, 25, 0); };
  // From the trial's start: only the side after it.
  TrackResult start = Scene(0, 15, bias);
  EXPECT_EQ(FillPlacedGaps({}, &start).runs_corrected, 1);
  EXPECT_LT(MaxError(start, 0, 15), 1.0);
  // To the trial's end: only the side before it.
  TrackResult end = Scene(45, kFrames - 1, bias);
  EXPECT_EQ(FillPlacedGaps({}, &end).runs_corrected, 1);
  EXPECT_LT(MaxError(end, 45, kFrames - 1), 1.0);
}

TEST(GapFillTest, TheCorrectionTurnsWithTheSegment) {
  // The label's segment turns 90 degrees about z over the run; the placement
  // is 30 mm off along the segment's x.
  auto rotation = [](int f) {
    const double angle = std::clamp((f - 10) / 30.0, 0.0, 1.0) * std::numbers::pi / 2;
    return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  };
  auto bias = [&](int f) -> Eigen::Vector3d {
    return rotation(f) * Eigen::Vector3d(30, 0, 0);
  };
  const SegmentRotationFn segment = [&](int f, int label, Eigen::Matrix3d* out) {
    if (label != 0) return false;
    *out = rotation(f);
    return true;
  };
  GapFillOptions one_sided;  // the side after the run is too far to trust
  TrackResult turned = Scene(10, 40, bias);
  turned.At(41, 0).position_mm += Eigen::Vector3d(500, 0, 0);
  FillPlacedGaps(one_sided, &turned, segment);
  EXPECT_LT(MaxError(turned, 10, 40), 2.0);
  // In world, the correction taken at the run's start stays along x.
  TrackResult world = Scene(10, 40, bias);
  world.At(41, 0).position_mm += Eigen::Vector3d(500, 0, 0);
  FillPlacedGaps(one_sided, &world);
  EXPECT_GT(MaxError(world, 10, 40), 30.0);
}

TEST(GapFillTest, ASideFarFromThePlacementCorrectsNothing) {
  auto bias = [](int) { return Eigen::Vector3d(0, 0, 250); };
  TrackResult result = Scene(10, 40, bias);
  const TrackResult before = result;
  const GapFillStats stats = FillPlacedGaps({}, &result);
  EXPECT_EQ(stats.runs_corrected, 0);
  EXPECT_EQ(stats.frames_filled, 0);
  for (int f = 10; f <= 40; ++f) {
    EXPECT_EQ(result.At(f, 0).position_mm, before.At(f, 0).position_mm);
  }
}

TEST(GapFillTest, AFillOntoAnotherLabelsPointStaysPlaced) {
  TrackResult result = Scene(20, 22, [](int) { return Eigen::Vector3d(0, 0, 40); });
  // RFIN sits where LFIN's interpolation puts it in frame 21.
  const Eigen::Vector3d on_it = 0.5 * (Truth(19) + Truth(23));
  result.At(21, 1).position_mm = on_it + Eigen::Vector3d(5, 0, 0);
  const Eigen::Vector3d placed = result.At(21, 0).position_mm;
  const GapFillStats stats = FillPlacedGaps({}, &result);
  EXPECT_EQ(stats.frames_kept_apart, 1);
  EXPECT_EQ(stats.frames_filled, 2);
  EXPECT_EQ(result.At(21, 0).position_mm, placed);
  EXPECT_LT((result.At(20, 0).position_mm - Truth(20)).norm(), 2.0);
}

TEST(GapFillTest, MissingFramesAreNoSideAndNothingIsFilledWhenOff) {
  TrackResult result = Scene(10, 20, [](int) { return Eigen::Vector3d(0, 0, 30); });
  for (int f = 0; f < 10; ++f) result.At(f, 0).source = MarkerSource::kMissing;
  for (int f = 21; f < kFrames; ++f) result.At(f, 0).source = MarkerSource::kMissing;
  TrackResult off = result;
  EXPECT_EQ(FillPlacedGaps({}, &result).frames_filled, 0);
  GapFillOptions disabled;
  disabled.enabled = false;
  off.At(9, 0).source = MarkerSource::kTrinocular;
  EXPECT_EQ(FillPlacedGaps(disabled, &off).frames_filled, 0);
}

TEST(GapFillTest, OptionsAreChecked) {
  EXPECT_EQ(GapFillOptions{}.Check(), "");
  GapFillOptions bad;
  bad.max_interpolated_frames = -1;
  EXPECT_NE(bad.Check().find("gap-interpolate"), std::string::npos);
  bad = {};
  bad.max_correction_mm = 0.0;
  EXPECT_NE(bad.Check().find("gap-max-correction"), std::string::npos);
}

}  // namespace
}  // namespace skeltrack
