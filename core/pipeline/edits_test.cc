#include "core/pipeline/edits.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <random>

#include "core/io/trc.h"
#include "core/util/error.h"

namespace skeltrack {
namespace {

// A result with three labels moving on distinct smooth paths, all trinocular.
TrackResult MakeResult(int frames) {
  TrackResult result;
  result.labels = {"LKNE", "RKNE", "LANK"};
  result.camera_names = {"cam_0", "cam_1", "cam_2"};
  result.Resize(frames);
  for (int f = 0; f < frames; ++f) {
    for (int l = 0; l < 3; ++l) {
      LabelledPoint& p = result.At(f, l);
      p.position_mm =
          Eigen::Vector3d(100.0 * l + 2.0 * f, 50.0 * std::sin(0.05 * f), 500.0 + l);
      p.source = MarkerSource::kTrinocular;
      p.residual_px = 0.2;
      p.cameras = {0, 1, 2};
    }
  }
  return result;
}

TEST(EditsTest, SwapFromFrameOnExchangesPointsAndMarksThemEdited) {
  const TrackResult base = MakeResult(50);
  TrackResult result = base;
  ApplyEdit({EditKind::kSwap, "LKNE", "RKNE", 20, -1}, &result);
  for (int f = 0; f < 50; ++f) {
    if (f < 20) {
      EXPECT_EQ(result.At(f, 0).position_mm, base.At(f, 0).position_mm);
      EXPECT_EQ(result.At(f, 0).source, MarkerSource::kTrinocular);
    } else {
      EXPECT_EQ(result.At(f, 0).position_mm, base.At(f, 1).position_mm);
      EXPECT_EQ(result.At(f, 1).position_mm, base.At(f, 0).position_mm);
      EXPECT_EQ(result.At(f, 0).source, MarkerSource::kEdited);
      EXPECT_EQ(result.At(f, 1).cameras, base.At(f, 0).cameras);
    }
    EXPECT_EQ(result.At(f, 2).position_mm, base.At(f, 2).position_mm);
  }
}

TEST(EditsTest, RelabelRangeMovesPointsAndLeavesSourceMissing) {
  TrackResult result = MakeResult(30);
  const TrackResult base = result;
  ApplyEdit({EditKind::kRelabel, "LANK", "RKNE", 5, 9}, &result);
  for (int f = 0; f < 30; ++f) {
    const bool in = f >= 5 && f <= 9;
    EXPECT_EQ(result.At(f, 2).source,
              in ? MarkerSource::kMissing : MarkerSource::kTrinocular);
    EXPECT_EQ(result.At(f, 1).position_mm,
              in ? base.At(f, 2).position_mm : base.At(f, 1).position_mm);
  }
}

TEST(EditsTest, UnlabelAndConfirm) {
  TrackResult result = MakeResult(10);
  result.At(3, 0).flagged = true;
  result.At(4, 0).flagged = true;
  ApplyEdit({EditKind::kConfirm, "LKNE", "", 0, 3}, &result);
  EXPECT_FALSE(result.At(3, 0).flagged);
  EXPECT_TRUE(result.At(4, 0).flagged);
  EXPECT_EQ(result.At(3, 0).source, MarkerSource::kTrinocular);
  ApplyEdit({EditKind::kUnlabel, "LKNE", "", 4, 4}, &result);
  EXPECT_EQ(result.At(4, 0).source, MarkerSource::kMissing);
  EXPECT_FALSE(result.At(4, 0).flagged);
  EXPECT_EQ(result.At(5, 0).source, MarkerSource::kTrinocular);
}

TEST(EditsTest, FillGapIsExactOnACubicAndLeavesOpenEndsMissing) {
  TrackResult result = MakeResult(40);
  // x(f) = f^2 / 10 is reproduced by Hermite interpolation with exact
  // tangents; the finite-difference tangents make it close, not exact.
  for (int f = 0; f < 40; ++f)
    result.At(f, 0).position_mm = Eigen::Vector3d(f * f / 10.0, 3.0 * f, 7.0);
  const TrackResult truth = result;
  for (int f = 10; f <= 19; ++f) result.At(f, 0) = LabelledPoint{};
  for (int f = 35; f < 40; ++f) result.At(f, 0) = LabelledPoint{};  // open end
  ApplyEdit({EditKind::kFillGap, "LKNE", "", 0, -1}, &result);
  for (int f = 10; f <= 19; ++f) {
    EXPECT_EQ(result.At(f, 0).source, MarkerSource::kEdited);
    EXPECT_NEAR(result.At(f, 0).position_mm.y(), truth.At(f, 0).position_mm.y(), 1e-9);
    EXPECT_NEAR(result.At(f, 0).position_mm.x(), truth.At(f, 0).position_mm.x(), 1.0);
  }
  for (int f = 35; f < 40; ++f) EXPECT_EQ(result.At(f, 0).source, MarkerSource::kMissing);
}

TEST(EditsTest, FillGapOnARealTrialStaysClose) {
  const std::filesystem::path trc = std::filesystem::path(SKELTRACK_SHARED_DATA_DIR) /
                                    "btkdata" / "TRCSamples" / "SprintMotion.trc";
  if (!std::filesystem::exists(trc)) GTEST_SKIP() << "shared data absent: " << trc;
  const MarkerTrajectories trial = ReadTrc(trc);
  ASSERT_GT(trial.num_frames, 60);
  TrackResult result;
  result.labels = trial.labels;
  result.Resize(trial.num_frames);
  for (int f = 0; f < trial.num_frames; ++f) {
    for (int m = 0; m < trial.NumMarkers(); ++m) {
      if (!trial.Valid(f, m)) continue;
      result.At(f, m).position_mm = trial.Position(f, m);
      result.At(f, m).source = MarkerSource::kTrinocular;
    }
  }
  // Cut a 5-frame gap from every marker measured around frame 30, fill it.
  std::vector<int> cut;
  for (int m = 0; m < trial.NumMarkers(); ++m) {
    bool all = true;
    for (int f = 27; f <= 38; ++f) all = all && trial.Valid(f, m);
    if (!all) continue;
    cut.push_back(m);
    for (int f = 30; f <= 34; ++f) result.At(f, m) = LabelledPoint{};
  }
  ASSERT_FALSE(cut.empty());
  double worst_mm = 0.0;
  for (int m : cut) {
    ApplyEdit({EditKind::kFillGap, trial.labels[m], "", 25, 40}, &result);
    for (int f = 30; f <= 34; ++f) {
      worst_mm =
          std::max(worst_mm, (result.At(f, m).position_mm - trial.Position(f, m)).norm());
    }
  }
  // Frame rate ~ 100+ Hz: a 50 ms gap of a sprinting subject, within 2 cm.
  EXPECT_LT(worst_mm, 20.0);
}

TEST(EditsTest, PatchUndoesEveryKind) {
  std::mt19937 rng(7);
  const TrackResult base = MakeResult(60);
  TrackResult with_gap = base;
  for (int f = 20; f < 30; ++f) with_gap.At(f, 1) = LabelledPoint{};
  with_gap.At(33, 2).flagged = true;
  const std::vector<TrackEdit> edits = {{EditKind::kSwap, "LKNE", "RKNE", 10, -1},
                                        {EditKind::kRelabel, "LANK", "LKNE", 0, 15},
                                        {EditKind::kUnlabel, "RKNE", "", 40, 45},
                                        {EditKind::kFillGap, "RKNE", "", 0, -1},
                                        {EditKind::kConfirm, "LANK", "", 30, 40}};
  for (const TrackEdit& edit : edits) {
    TrackResult result = with_gap;
    const PointPatch patch = CapturePatch(result, FootprintOf(result, edit));
    ApplyEdit(edit, &result);
    RestorePatch(patch, &result);
    for (size_t i = 0; i < result.points.size(); ++i) {
      ASSERT_EQ(result.points[i].position_mm, with_gap.points[i].position_mm)
          << Describe(edit);
      ASSERT_EQ(result.points[i].source, with_gap.points[i].source) << Describe(edit);
      ASSERT_EQ(result.points[i].flagged, with_gap.points[i].flagged) << Describe(edit);
    }
  }
  (void)rng;
}

TEST(EditsTest, ReplayOfJsonLogMatchesDirectApplication) {
  const TrackResult base = MakeResult(40);
  const std::vector<TrackEdit> edits = {{EditKind::kSwap, "LKNE", "RKNE", 10, -1},
                                        {EditKind::kUnlabel, "LANK", "", 12, 14},
                                        {EditKind::kFillGap, "LANK", "", 0, -1}};
  std::vector<TrackEdit> parsed;
  for (const TrackEdit& edit : edits) {
    const std::string text = EditToJson(edit).dump();
    parsed.push_back(EditFromJson(nlohmann::json::parse(text), "log.json", "edits[0]"));
  }
  EXPECT_EQ(parsed, edits);
  const TrackResult a = ReplayEdits(base, edits);
  TrackResult b = base;
  for (const TrackEdit& edit : parsed) ApplyEdit(edit, &b);
  for (size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_EQ(a.points[i].position_mm, b.points[i].position_mm);
    EXPECT_EQ(a.points[i].source, b.points[i].source);
  }
  EXPECT_EQ(a.At(13, 2).source, MarkerSource::kEdited);  // gap made, then filled
}

TEST(EditsTest, FillPredictedPlacesGivenPositionsInGapsOnlyAndReplaysFromJson) {
  const TrackResult base = MakeResult(20);
  TrackResult result = base;
  ApplyEdit({EditKind::kUnlabel, "RKNE", "", 5, 7}, &result);
  TrackEdit fill{EditKind::kFillPredicted, "RKNE", "", 4, 8};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  fill.positions_mm = {{1, 2, 3}, {10, 20, 30}, {nan, nan, nan}, {12, 22, 32}, {4, 5, 6}};
  fill.note = "skeleton prediction re-run";
  const TrackEdit parsed =
      EditFromJson(nlohmann::json::parse(EditToJson(fill).dump()), "s.json", "edits[0]");
  ASSERT_EQ(parsed.positions_mm.size(), size_t{5});
  // The log says which prediction made it.
  EXPECT_EQ(parsed.note, fill.note);
  EXPECT_NE(Describe(parsed).find("(skeleton prediction re-run)"), std::string::npos);
  EXPECT_EQ(parsed.positions_mm[1], Eigen::Vector3d(10, 20, 30));
  EXPECT_FALSE(parsed.positions_mm[2].allFinite());
  ApplyEdit(parsed, &result);
  // Present frames keep their points; the missing ones take the prediction.
  EXPECT_EQ(result.At(4, 1).position_mm, base.At(4, 1).position_mm);
  EXPECT_EQ(result.At(8, 1).position_mm, base.At(8, 1).position_mm);
  EXPECT_EQ(result.At(5, 1).position_mm, Eigen::Vector3d(10, 20, 30));
  EXPECT_EQ(result.At(5, 1).source, MarkerSource::kEdited);
  EXPECT_EQ(result.At(6, 1).source, MarkerSource::kMissing);  // no prediction
  EXPECT_EQ(result.At(7, 1).position_mm, Eigen::Vector3d(12, 22, 32));
  fill.positions_mm.pop_back();
  EXPECT_THROW(ApplyEdit(fill, &result), InputError);
}

TEST(EditsTest, BadEditsAreInputErrorsNamingTheField) {
  TrackResult result = MakeResult(10);
  try {
    ApplyEdit({EditKind::kSwap, "LKNE", "NOPE", 0, -1}, &result);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "other_label");
  }
  EXPECT_THROW(ApplyEdit({EditKind::kSwap, "LKNE", "LKNE", 0, -1}, &result), InputError);
  EXPECT_THROW(ApplyEdit({EditKind::kConfirm, "LKNE", "", 10, -1}, &result), InputError);
  try {
    EditFromJson(nlohmann::json{{"kind", "explode"}, {"label", "LKNE"}}, "s.json",
                 "edits[2]");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "s.json");
    EXPECT_EQ(e.field(), "edits[2].kind");
  }
  EXPECT_THROW(EditFromJson(nlohmann::json{{"kind", "swap"}, {"label", "A"}}, "s", "e"),
               InputError);
}

}  // namespace
}  // namespace skeltrack
