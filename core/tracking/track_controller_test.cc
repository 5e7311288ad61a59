#include "core/tracking/track_controller.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/reconstruction/synthetic_scene.h"
#include "core/tracking/track_steps.h"

namespace skeltrack {
namespace {

struct Scene {
  std::vector<std::vector<Eigen::Vector3d>> truth;
  RenderedScene rendered;
  std::vector<std::string> labels;
  std::vector<SeedMarker> seed;
};

Scene MakeScene(int markers, int cameras, int frames, const RenderOptions& render,
                uint32_t seed) {
  Scene s;
  s.truth = MakeSmoothMotion(markers, frames, 100.0, seed);
  s.rendered = RenderCentroids(MakeCameraRing(cameras), s.truth, 100.0, render);
  for (int m = 0; m < markers; ++m) {
    s.labels.push_back("M" + std::to_string(m));
    // A technician's click is a few mm off.
    s.seed.push_back({s.labels[m], s.truth[0][m] + Eigen::Vector3d(3.0, -2.0, 4.0)});
  }
  return s;
}

// Removes every centroid of `marker` in frames [first, last].
void Hide(Scene* s, int marker, int first, int last) {
  for (int f = first; f <= last; ++f) {
    for (size_t c = 0; c < s->rendered.labels[f].size(); ++c) {
      auto& labels = s->rendered.labels[f][c];
      auto& pixels = s->rendered.capture.frames[f][c];
      for (int i = static_cast<int>(labels.size()) - 1; i >= 0; --i) {
        if (labels[i] == marker) {
          labels.erase(labels.begin() + i);
          pixels.erase(pixels.begin() + i);
        }
      }
    }
  }
}

struct Score {
  int correct = 0;  // within 5 mm of the label's truth
  int wrong = 0;    // a position, but not the label's
  int missing = 0;
  int stereo_wrong = 0;       // points whose centroids are not all of the label
  std::vector<int> unbroken;  // per label: frames right from frame 0
};

Score Evaluate(const Scene& s, const TrackResult& result) {
  Score score;
  score.unbroken.assign(result.NumLabels(), 0);
  std::vector<bool> broken(result.NumLabels(), false);
  for (int f = 0; f < result.num_frames; ++f) {
    for (int m = 0; m < result.NumLabels(); ++m) {
      const LabelledPoint& p = result.At(f, m);
      bool right = false;
      if (p.source == MarkerSource::kMissing) {
        ++score.missing;
      } else if ((p.position_mm - s.truth[f][m]).norm() < 5.0) {
        ++score.correct;
        right = true;
      } else {
        ++score.wrong;
      }
      if (p.source != MarkerSource::kMissing) {
        for (const auto& [camera, index] : p.centroids) {
          if (s.rendered.labels[f][camera][index] != m) {
            ++score.stereo_wrong;
            break;
          }
        }
      }
      if (!right) broken[m] = true;
      if (!broken[m]) ++score.unbroken[m];
    }
  }
  return score;
}

// The baseline tracks a 41-marker scene seen by 8 cameras, with noise,
// dropouts and ghosts, from the seed to the end: every label right in
// essentially every frame, no wrong label, and the report counts the steps.
TEST(TrackControllerTest, TracksANoisySceneToTheEnd) {
  RenderOptions render;
  render.noise_px = 0.2;
  render.dropout_probability = 0.03;
  render.random_ghosts_per_camera = 3;
  render.static_ghosts_mm = {Eigen::Vector3d(1200.0, -1500.0, 30.0)};
  const Scene s = MakeScene(41, 8, 200, render, 11);
  TrackController controller(s.rendered.capture, s.labels, {});
  int progress_calls = 0;
  const TrackResult result = controller.Run(s.seed, [&](int done, int total) {
    ++progress_calls;
    EXPECT_EQ(total, 200);
    EXPECT_EQ(done, progress_calls);
  });
  ASSERT_EQ(result.num_frames, 200);
  const Score score = Evaluate(s, result);
  EXPECT_EQ(score.wrong, 0);
  // A centroid of another marker is taken only where two images nearly
  // coincide in one camera (< 0.5 % of label-frames).
  EXPECT_LE(score.stereo_wrong, 41 * 200 / 200);
  EXPECT_GE(score.correct, 41 * 200 * 998 / 1000);
  for (int m = 0; m < 41; ++m) EXPECT_EQ(score.unbroken[m], 200) << s.labels[m];
  const TrackReport& report = controller.report();
  EXPECT_TRUE(report.seeds_not_found.empty());
  EXPECT_TRUE(report.lost.empty());
  EXPECT_EQ(report.frames_processed, 200);
  EXPECT_EQ(report.Total("seeded"), 41);
  // After frame 0 nearly every point comes from the tracking shortcuts.
  EXPECT_GT(report.Total("from_2d_links") + report.Total("from_prediction"),
            41 * 199 * 99 / 100);
  EXPECT_GT(report.Total("links_2d"), 0);
  // Static ghost: reconstructed but never labelled.
  for (int f = 0; f < 200; ++f) {
    for (int m = 0; m < 41; ++m) {
      EXPECT_GT((result.At(f, m).position_mm - render.static_ghosts_mm[0]).norm(), 100.0);
    }
  }
}

// The same with the shortcuts off: global stereo matching and tracking alone
// give the same labels (the shortcuts are only faster).
TEST(TrackControllerTest, SameLabelsWithoutShortcuts) {
  RenderOptions render;
  render.noise_px = 0.2;
  render.dropout_probability = 0.03;
  render.random_ghosts_per_camera = 2;
  const Scene s = MakeScene(30, 6, 60, render, 12);
  TrackControllerOptions options;
  options.use_2d_links = false;
  options.use_prediction = false;
  TrackController controller(s.rendered.capture, s.labels, options);
  const TrackResult result = controller.Run(s.seed);
  const Score score = Evaluate(s, result);
  EXPECT_EQ(score.wrong, 0);
  EXPECT_GE(score.correct, 30 * 60 * 99 / 100);
  EXPECT_EQ(controller.report().Total("from_2d_links"), 0);
}

// A seed with nothing near it is reported by label and stays missing; a
// label absent from the seed is reported too.
TEST(TrackControllerTest, ReportsMissingSeed) {
  const Scene base = MakeScene(20, 8, 20, {}, 13);
  Scene s = base;
  s.seed[4].position_mm += Eigen::Vector3d(0.0, 0.0, 400.0);
  s.seed.pop_back();  // M19 not seeded
  TrackController controller(s.rendered.capture, s.labels, {});
  const TrackResult result = controller.Run(s.seed);
  EXPECT_EQ(controller.report().seeds_not_found, std::vector<std::string>{"M4"});
  EXPECT_EQ(controller.report().labels_not_seeded, std::vector<std::string>{"M19"});
  for (int f = 0; f < 20; ++f) {
    EXPECT_EQ(result.At(f, 4).source, MarkerSource::kMissing);
    EXPECT_EQ(result.At(f, 19).source, MarkerSource::kMissing);
    EXPECT_NE(result.At(f, 3).source, MarkerSource::kMissing);
  }
}

// The baseline loses a marker for good after a gap longer than max_gap (it is
// seen again later but never recovered), and bridges a short gap.
TEST(TrackControllerTest, BaselineLosesMarkerForGoodAfterLongGap) {
  Scene s = MakeScene(20, 8, 80, {}, 14);
  Hide(&s, 7, 30, 45);  // 16 frames: long
  Hide(&s, 9, 30, 31);  // 2 frames: bridged
  TrackController controller(s.rendered.capture, s.labels, {});
  const TrackResult result = controller.Run(s.seed);
  for (int f = 0; f < 80; ++f) {
    EXPECT_EQ(result.At(f, 7).source == MarkerSource::kMissing, f >= 30) << f;
    EXPECT_EQ(result.At(f, 9).source == MarkerSource::kMissing, f == 30 || f == 31) << f;
  }
  ASSERT_EQ(controller.report().lost.size(), 1u);
  EXPECT_EQ(controller.report().lost[0].first, "M7");
  EXPECT_EQ(controller.report().lost[0].second, 33);  // after max_gap = 3 frames
  const Score score = Evaluate(s, result);
  EXPECT_EQ(score.wrong, 0);
}

// A sudden stop and a fast start of the whole subject are tracked through.
TEST(TrackControllerTest, TracksThroughSuddenStopAndFastAcceleration) {
  Scene s;
  const auto base = MakeSmoothMotion(25, 1, 100.0, 15);
  // Moves at 25 mm/frame (2.5 m/s), stops dead at frame 20, stands, then
  // jumps off at 12 mm/frame^2 from frame 40.
  Eigen::Vector3d offset = Eigen::Vector3d::Zero(), velocity(25.0, 0.0, 0.0);
  for (int f = 0; f < 70; ++f) {
    if (f == 20) velocity.setZero();
    if (f >= 40 && f < 45) velocity += Eigen::Vector3d(0.0, 12.0, 0.0);
    offset += velocity;
    std::vector<Eigen::Vector3d> frame;
    for (const Eigen::Vector3d& p : base[0])
      frame.push_back(p + offset - Eigen::Vector3d(500, 0, 0));
    s.truth.push_back(frame);
  }
  RenderOptions render;
  render.noise_px = 0.2;
  s.rendered = RenderCentroids(MakeCameraRing(8), s.truth, 100.0, render);
  for (int m = 0; m < 25; ++m) {
    s.labels.push_back("M" + std::to_string(m));
    s.seed.push_back({s.labels[m], s.truth[0][m]});
  }
  TrackController controller(s.rendered.capture, s.labels, {});
  const TrackResult result = controller.Run(s.seed);
  const Score score = Evaluate(s, result);
  EXPECT_EQ(score.wrong, 0);
  EXPECT_EQ(score.missing, 0);
  for (int m = 0; m < 25; ++m) EXPECT_EQ(score.unbroken[m], 70);
}

// The stop flag ends the run between frames with what was done.
TEST(TrackControllerTest, StopFlagReturnsWhatWasDone) {
  const Scene s = MakeScene(10, 6, 50, {}, 16);
  TrackController controller(s.rendered.capture, s.labels, {});
  std::atomic<bool> stop{false};
  const TrackResult result = controller.Run(
      s.seed, [&](int done, int) { stop = done >= 12; }, &stop);
  EXPECT_EQ(result.num_frames, 12);
  EXPECT_EQ(result.points.size(), 12u * 10u);
  EXPECT_TRUE(controller.report().stopped);
  EXPECT_EQ(controller.report().frames_processed, 12);
}

// Reads, after the baseline steps, how long each centroid's 2-D track has
// lasted in frame `frame`.
class TrackFramesProbe : public TrackStep {
 public:
  TrackFramesProbe(int frame, std::vector<std::vector<int>>* out)
      : frame_(frame), out_(out) {}
  std::string_view Name() const override { return "probe"; }
  int Run(TrackContext& context) override {
    if (context.current.frame == frame_) *out_ = context.current.track_frames;
    return 0;
  }

 private:
  int frame_;
  std::vector<std::vector<int>>* out_;
};

// A centroid's 2-D track counts the frames it has lasted: since frame 0 for
// a marker always seen, since it reappeared for one hidden in frames 20-22.
TEST(TrackControllerTest, TwoDTracksCountTheFramesTheyLasted) {
  Scene s = MakeScene(10, 4, 40, {}, 18);
  Hide(&s, 0, 20, 22);
  for (const auto& [frame, expect_hidden] : {std::pair{19, 20}, {30, 8}}) {
    TrackController controller(s.rendered.capture, s.labels, {});
    std::vector<std::unique_ptr<TrackStep>> steps = MakeBaselineSteps();
    std::vector<std::vector<int>> track_frames;
    steps.push_back(std::make_unique<TrackFramesProbe>(frame, &track_frames));
    controller.SetSteps(std::move(steps));
    controller.Run(s.seed, {});
    ASSERT_EQ(track_frames.size(), 4u);
    int hidden_seen = 0;
    for (int c = 0; c < 4; ++c) {
      const std::vector<int>& labels = s.rendered.labels[frame][c];
      ASSERT_EQ(track_frames[c].size(), labels.size());
      for (size_t i = 0; i < labels.size(); ++i) {
        if (labels[i] == 0) {
          EXPECT_EQ(track_frames[c][i], expect_hidden) << frame << " cam " << c;
          ++hidden_seen;
        } else {
          EXPECT_EQ(track_frames[c][i], frame + 1) << frame << " cam " << c;
        }
      }
    }
    EXPECT_GT(hidden_seen, 0);
  }
}

TEST(TrackControllerTest, WritesReportJson) {
  const Scene s = MakeScene(10, 6, 10, {}, 17);
  TrackController controller(s.rendered.capture, s.labels, {});
  controller.Run(s.seed);
  const std::filesystem::path dir =
      std::filesystem::path(SKELTRACK_TEST_TMP_DIR) / "track_report";
  std::filesystem::create_directories(dir);
  WriteTrackReportJson(dir / "report.json", controller.report());
  std::ifstream in(dir / "report.json");
  const nlohmann::json json = nlohmann::json::parse(in);
  EXPECT_EQ(json["mode"], "no-skeleton");
  EXPECT_EQ(json["frames_processed"], 10);
  EXPECT_EQ(json["per_frame"]["identified"].size(), 10u);
  EXPECT_EQ(json["per_frame"]["identified"][9], 10);
  EXPECT_EQ(json["step_totals"]["seeded"], 10);
  EXPECT_EQ(json["settings"]["epipolar-band"], "2 px");
  ASSERT_EQ(json["camera_residuals"].size(), 6u);
  EXPECT_EQ(json["camera_residuals"][0]["camera"], s.rendered.capture.cameras[0].name);
  EXPECT_FALSE(json["camera_residuals"][0]["suspect"]);
}

TEST(TrackControllerTest, ACameraMovedSinceCalibrationIsNamed) {
  RenderOptions render;
  render.noise_px = 0.2;
  Scene s = MakeScene(12, 6, 200, render, 23);
  TrackController agreeing(s.rendered.capture, s.labels, {});
  agreeing.Run(s.seed);
  ASSERT_EQ(agreeing.report().camera_residuals.size(), 6u);
  for (const TrackReport::CameraResidual& r : agreeing.report().camera_residuals) {
    EXPECT_GE(r.samples, 50) << r.camera;
    EXPECT_LT(r.median_px, 0.5) << r.camera;
    EXPECT_FALSE(r.suspect) << r.camera;
  }
  EXPECT_TRUE(SuspectCameraNotes(agreeing.report()).empty());

  // Camera 2 tilted by 0.15 degrees about its own x axis after the
  // calibration was written: its images move by ~2-3 px.
  Camera& moved = s.rendered.capture.cameras[2];
  moved = TurnedAndMoved(moved,
                         Eigen::AngleAxisd(-0.15 * M_PI / 180.0, Eigen::Vector3d::UnitX())
                             .toRotationMatrix());
  TrackController controller(s.rendered.capture, s.labels, {});
  controller.Run(s.seed);
  const std::vector<TrackReport::CameraResidual>& residuals =
      controller.report().camera_residuals;
  ASSERT_EQ(residuals.size(), 6u);
  for (int c = 0; c < 6; ++c) {
    EXPECT_EQ(residuals[c].suspect, c == 2) << residuals[c].camera;
  }
  EXPECT_GT(residuals[2].median_px, 1.0);
  const std::vector<std::string> notes = SuspectCameraNotes(controller.report());
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find(residuals[2].camera), std::string::npos) << notes[0];
}

TEST(TrackReportTest, CameraResidualsNeedARigToCompareWith) {
  std::vector<std::vector<float>> samples(4);
  for (int i = 0; i < 100; ++i) {
    for (int c = 0; c < 3; ++c) samples[c].push_back(0.2f + 0.002f * i);
    samples[3].push_back(1.5f + 0.01f * i);
  }
  const std::vector<TrackReport::CameraResidual> r =
      SummariseCameraResiduals({"a", "b", "c", "d"}, &samples);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_NEAR(r[0].median_px, 0.3, 0.01);
  EXPECT_NEAR(r[3].median_px, 2.0, 0.02);
  EXPECT_NEAR(r[3].p90_px, 2.4, 0.02);
  EXPECT_TRUE(r[3].suspect);
  EXPECT_FALSE(r[0].suspect);
  // Too few samples, or too few cameras: nothing is judged.
  std::vector<std::vector<float>> few = {{0.2f}, {0.2f}, {0.2f}, {3.0f}};
  for (const TrackReport::CameraResidual& c :
       SummariseCameraResiduals({"a", "b", "c", "d"}, &few))
    EXPECT_FALSE(c.suspect);
  std::vector<std::vector<float>> two(2, std::vector<float>(60, 0.2f));
  two[1].assign(60, 3.0f);
  for (const TrackReport::CameraResidual& c : SummariseCameraResiduals({"a", "b"}, &two))
    EXPECT_FALSE(c.suspect);
  // A camera that saw nothing has no samples and no figures.
  std::vector<std::vector<float>> none(1);
  const std::vector<TrackReport::CameraResidual> empty =
      SummariseCameraResiduals({"blind"}, &none);
  EXPECT_EQ(empty[0].samples, 0);
  EXPECT_FALSE(empty[0].suspect);
}

}  // namespace
}  // namespace skeltrack
