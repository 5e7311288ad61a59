// The whole skeleton-based per-frame pipeline (Herda et al. 2.2.3, 2.4:
// reconstruction with the tracker's prediction, visibility tests, tracking,
// marker inventory, skeleton fit) at 41 markers x 8 cameras, on a simulated
// karate capture of the procedural subject (default corruption). Reports
// frames/s (items_per_second), the median and p99 frame time, and the mean
// time per frame of each step of the loop (us_<step>, the steps' own clocks:
// where the time goes).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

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

}  // namespace
}  // namespace skeltrack

BENCHMARK_MAIN();
