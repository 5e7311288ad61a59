// The no-skeleton baseline on captures simulated from real labelled trials
// (../shared/data): the CMU karate kata 135_02 (fast) and the HDM05 take
// bd_05-01 (starts in a T-pose, standing upper-body activity), with 8 and 6
// cameras and the simulator's default corruption. Prints the identification
// curve (fraction of labels with an unbroken trajectory), stereo-match
// correctness and throughput, and holds them to what the baseline achieves.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cctype>
#include <chrono>
#include <filesystem>

#include "core/evaluation/evaluation.h"
#include "core/io/markerset.h"
#include "core/io/trajectory_io.h"
#include "core/simulation/rig.h"
#include "core/simulation/simulator.h"
#include "core/tracking/track_controller.h"

namespace skeltrack {
namespace {

namespace fs = std::filesystem;

struct Case {
  const char* trial;  // under SKELTRACK_SHARED_DATA_DIR
  int cameras;
  double min_stereo_consistency;
  double min_unbroken_at_1s;  // fraction of labels unbroken through 1 s
};

class TrackRealDataTest : public ::testing::TestWithParam<Case> {};

TEST_P(TrackRealDataTest, BaselineOnSimulatedTrial) {
  const Case c = GetParam();
  const fs::path trial_path = fs::path(SKELTRACK_SHARED_DATA_DIR) / c.trial;
  if (!fs::exists(trial_path)) GTEST_SKIP() << "no shared data at " << trial_path;
  MarkerSet marker_set = LoadMarkerSet(fs::path(SKELTRACK_RESOURCE_DIR) / "subject" /
                                       "default_markerset.toml");
  constexpr int kFrames = 1200;  // 10 s at 120 Hz
  const MarkerTrajectories markers =
      SelectTrialMarkers(ReadTrajectories(trial_path), &marker_set, 0, kFrames);
  RigOptions rig;
  rig.num_cameras = c.cameras;
  const std::vector<Camera> cameras =
      GenerateRig(ComputeMotionVolume(markers, DetectUpAxis(markers, &marker_set)), rig);
  const Simulation sim = Simulate(markers, marker_set, cameras, SimulatorOptions{});
  std::vector<std::string> labels;
  for (const MarkerDefinition& m : sim.marker_set.markers) labels.push_back(m.label);

  TrackController controller(sim.capture, labels, {});
  const auto start = std::chrono::steady_clock::now();
  const TrackResult result = controller.Run(sim.seed);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const Evaluation e =
      Evaluate(result, sim.truth_markers, &sim.truth_centroids, &sim.capture, {});
  ASSERT_TRUE(e.stereo.has_value());
  const double rate = sim.capture.frame_rate_hz;
  auto curve = [&](double t_s) {
    const int f = std::min(kFrames - 1, static_cast<int>(t_s * rate));
    return e.unbroken_curve[f];
  };
  std::cout << fmt::format(
      "[{} {} cameras] labels {}, frames {}: accuracy {:.2f} % (correct {}, missing {}, "
      "wrong {}, swap {}, ghost {}); unbroken: 0.1 s {:.2f}, 1 s {:.2f}, 2.5 s {:.2f}, "
      "5 s {:.2f}, 10 s {:.2f}, mean {:.3f}; stereo: {} points, consistent {:.4f}, "
      "right marker {:.4f}, mixed {}, with ghost {}, with merged {}, bad refs {}; seeds "
      "not found {}; "
      "{:.0f} frames/s\n",
      c.trial, c.cameras, labels.size(), kFrames, 100.0 * e.accuracy, e.overall.correct,
      e.overall.missing, e.overall.wrong, e.overall.swap, e.overall.ghost, curve(0.1),
      curve(1.0), curve(2.5), curve(5.0), curve(10.0), e.mean_unbroken_fraction,
      e.stereo->points, e.stereo->consistency,
      static_cast<double>(e.stereo->right_marker) /
          std::max<int64_t>(1, e.stereo->points),
      e.stereo->mixed, e.stereo->with_ghost, e.stereo->with_merged,
      e.stereo->bad_references, controller.report().seeds_not_found.size(),
      kFrames / seconds);
  EXPECT_EQ(result.num_frames, kFrames);
  EXPECT_GE(e.stereo->consistency, c.min_stereo_consistency);
  EXPECT_GE(curve(1.0), c.min_unbroken_at_1s);
  EXPECT_EQ(e.overall.ghost, 0);
}

INSTANTIATE_TEST_SUITE_P(
    Trials, TrackRealDataTest,
    ::testing::Values(
        Case{"mocaprecovery_numediart/135_02.c3d", 8, 0.975, 0.6},
        Case{"mocaprecovery_numediart/135_02.c3d", 6, 0.96, 0.4},
        Case{"mocaprecovery_numediart/HDM_bd_05-01_01_120.c3d", 8, 0.975, 0.8},
        Case{"mocaprecovery_numediart/HDM_bd_05-01_01_120.c3d", 6, 0.96, 0.5}),
    [](const ::testing::TestParamInfo<Case>& info) {
      std::string name = fs::path(info.param.trial).stem().string() + "_" +
                         std::to_string(info.param.cameras) + "cameras";
      for (char& ch : name) {
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      }
      return name;
    });

}  // namespace
}  // namespace skeltrack
