// The whole skeleton-based per-frame pipeline (Herda et al. 2.2.3, 2.4:
// reconstruction with the tracker's prediction, visibility tests, tracking,
// marker inventory, skeleton fit) at 41 markers x 8 cameras, on a simulated
// karate capture of the procedural subject (default corruption). Reports
// frames/s (items_per_second), the median and p99 frame time, and the mean
// time per frame of each step of the loop (us_<step>, the steps' own clocks:
// where the time goes). BM_GapFill: the offline fill of placed runs after
// the take, on 41 labels x 1200 frames with a placed run every 25 frames.
// BM_FillPlacedRuns: the whole offline pass (fills and snaps onto free rays,
// two rounds) on the karate's own tracked, unfilled result.

#include <benchmark/benchmark.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/pipeline/gap_fill.h"
#include "core/pipeline/skeleton_tracker.h"
#include "core/pipeline/skeleton_tracker_test_scene.h"

namespace skeltrack {
namespace {

const testing::TrackingScene& Scene() {
  static const testing::TrackingScene scene = testing::MakeTrackingScene(8, 4.0);
  return scene;
}

// fit_interval_frames: 1 fits every frame; larger fits only when a marker
// was not reliably found or the interval has passed.
void BM_SkeletonPipeline(benchmark::State& state) {
  const testing::TrackingScene& scene = Scene();
  SkeletonTrackerOptions options;
  options.fit_interval_frames = static_cast<int>(state.range(0));
  std::vector<double> frame_ms;
  std::vector<std::string> step_names;
  std::vector<double> step_seconds;
  int64_t frames = 0;
  for (auto _ : state) {
    SkeletonTracker tracker(scene.capture, DefaultSkeleton(), scene.model, options);
    using Clock = std::chrono::steady_clock;
    Clock::time_point last = Clock::now();
    const TrackResult result = tracker.Run(scene.seed, [&](int, int) {
      const Clock::time_point now = Clock::now();
      frame_ms.push_back(std::chrono::duration<double, std::milli>(now - last).count());
      last = now;
    });
    benchmark::DoNotOptimize(result.points.data());
    const TrackReport& report = tracker.report();
    step_names = report.step_names;
    step_seconds.resize(report.step_seconds.size(), 0.0);
    for (size_t s = 0; s < report.step_seconds.size(); ++s) {
      step_seconds[s] += report.step_seconds[s];
    }
    frames += report.frames_processed;
  }
  state.SetItemsProcessed(state.iterations() * scene.capture.NumFrames());
  std::sort(frame_ms.begin(), frame_ms.end());
  if (!frame_ms.empty()) {
    state.counters["median_frame_ms"] = frame_ms[frame_ms.size() / 2];
    state.counters["p99_frame_ms"] = frame_ms[frame_ms.size() * 99 / 100];
  }
  for (size_t s = 0; s < step_names.size() && frames > 0; ++s) {
    state.counters["us_" + step_names[s]] = 1e6 * step_seconds[s] / frames;
  }
}
BENCHMARK(BM_SkeletonPipeline)->Arg(1)->Arg(10)->Unit(benchmark::kMillisecond);

// Every label alternates 20 measured frames with a placed run of 3 frames
// (interpolated) or 30 (corrected, turning with a segment), staggered.
TrackResult PlacedRuns() {
  TrackResult result;
  for (int l = 0; l < 41; ++l) result.labels.push_back("M" + std::to_string(l));
  result.Resize(1200);
  for (int f = 0; f < result.num_frames; ++f) {
    for (int l = 0; l < result.NumLabels(); ++l) {
      LabelledPoint& p = result.At(f, l);
      const double t = 0.01 * f + l;
      p.position_mm = {100.0 * l + 200.0 * std::sin(t), 50.0 * std::cos(t), 10.0 * l};
      const int phase = (f + 7 * l) % 75;
      const bool placed = (phase >= 20 && phase < 23) || (phase >= 43 && phase < 73);
      p.source = placed ? MarkerSource::kPredicted : MarkerSource::kTrinocular;
      if (placed) p.position_mm += Eigen::Vector3d(30.0, -20.0, 10.0);
    }
  }
  return result;
}

void BM_GapFill(benchmark::State& state) {
  const TrackResult placed = PlacedRuns();
  const SegmentRotationFn rotation = [](int f, int, Eigen::Matrix3d* r) {
    *r = Eigen::AngleAxisd(0.01 * f, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return true;
  };
  int64_t filled = 0;
  for (auto _ : state) {
    state.PauseTiming();
    TrackResult result = placed;
    state.ResumeTiming();
    filled += FillPlacedGaps(GapFillOptions{}, &result, rotation).frames_filled;
    benchmark::DoNotOptimize(result.points.data());
  }
  state.SetItemsProcessed(state.iterations() *
                          static_cast<int64_t>(placed.points.size()));
  state.counters["frames_filled"] =
      static_cast<double>(filled) / std::max<int64_t>(state.iterations(), 1);
}
BENCHMARK(BM_GapFill)->Unit(benchmark::kMillisecond);

void BM_FillPlacedRuns(benchmark::State& state) {
  const testing::TrackingScene& scene = Scene();
  SkeletonTrackerOptions options;
  options.gap_fill.enabled = false;
  SkeletonTracker tracker(scene.capture, DefaultSkeleton(), scene.model, options);
  const TrackResult placed = tracker.Run(scene.seed);
  GapFillStats stats;
  for (auto _ : state) {
    state.PauseTiming();
    TrackResult result = placed;
    state.ResumeTiming();
    stats = FillPlacedRuns(GapFillOptions{}, scene.capture.cameras, scene.capture.frames,
                           &result);
    benchmark::DoNotOptimize(result.points.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(placed.num_frames));
  state.counters["frames_filled"] = static_cast<double>(stats.frames_filled);
  state.counters["frames_snapped"] = static_cast<double>(stats.frames_snapped);
}
BENCHMARK(BM_FillPlacedRuns)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace skeltrack

BENCHMARK_MAIN();
