// Reconstruction and tracking per frame (issue 4): global stereo matching +
// triangulation on its own (how it grows with markers and cameras), and the
// whole no-skeleton per-frame loop (2-D tracking, points from links and
// predictions, matching of what is left, identification in two passes) at
// 41 markers x 8 cameras and 80 markers x 16 cameras. Scenes come from the
// synthetic generator (core/reconstruction/synthetic_scene.h) with noise,
// dropouts and ghosts.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <memory>

#include "core/reconstruction/camera_refinement.h"
#include "core/reconstruction/reconstructor.h"
#include "core/reconstruction/synthetic_scene.h"
#include "core/tracking/track_controller.h"

namespace skeltrack {
namespace {

constexpr int kFrames = 200;

struct BenchScene {
  RenderedScene rendered;
  std::vector<std::string> labels;
  std::vector<SeedMarker> seed;
  std::vector<FrameObservations> observations;
};

const BenchScene& Scene(int markers, int cameras) {
  static std::map<std::pair<int, int>, std::unique_ptr<BenchScene>> cache;
  auto& slot = cache[{markers, cameras}];
  if (slot == nullptr) {
    slot = std::make_unique<BenchScene>();
    const auto truth = MakeSmoothMotion(markers, kFrames, 100.0, 99);
    RenderOptions render;
    render.noise_px = 0.2;
    render.dropout_probability = 0.02;
    render.random_ghosts_per_camera = 2;
    slot->rendered = RenderCentroids(MakeCameraRing(cameras), truth, 100.0, render);
    for (int m = 0; m < markers; ++m) {
      slot->labels.push_back("M" + std::to_string(m));
      slot->seed.push_back({slot->labels.back(), truth[0][m]});
    }
    for (int f = 0; f < kFrames; ++f) {
      slot->observations.push_back(MakeFrameObservations(
          slot->rendered.capture.cameras, slot->rendered.capture.frames[f], f));
    }
  }
  return *slot;
}

// Global matching of every centroid of a frame (no tracking help): the cost
// of frame 0, of a lost subject, and of the binocular fallback.
void BM_StereoMatchFrame(benchmark::State& state) {
  const int markers = static_cast<int>(state.range(0));
  const int cameras = static_cast<int>(state.range(1));
  const BenchScene& scene = Scene(markers, cameras);
  const Reconstructor reconstructor(scene.rendered.capture.cameras, {});
  int f = 0;
  double points = 0, queries = 0, candidates = 0, naive = 0;
  for (auto _ : state) {
    const FrameObservations& obs = scene.observations[f];
    CentroidOwners owners = obs.EmptyOwners();
    std::vector<ReconstructedPoint> out;
    const StereoStats stats = reconstructor.MatchStereo(obs, false, &out, &owners);
    int merged = 0;
    reconstructor.MergeDuplicates(obs, &out, &owners, &merged);
    benchmark::DoNotOptimize(out.data());
    points += static_cast<double>(out.size());
    queries += stats.pair_queries;
    candidates += stats.band_candidates;
    for (int a = 0; a < cameras; ++a) {
      for (int b = a + 1; b < cameras; ++b)
        naive += obs.NumCentroids(a) * obs.NumCentroids(b);
    }
    f = (f + 1) % kFrames;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["points"] = points / n;
  state.counters["pair_queries"] = queries / n;
  state.counters["band_candidates"] = candidates / n;
  state.counters["naive_pairs"] = naive / n;
  state.counters["frames/s"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_StereoMatchFrame)
    ->Args({20, 8})
    ->Args({41, 8})
    ->Args({80, 8})
    ->Args({41, 16})
    ->Args({80, 16})
    ->Args({80, 32})
    ->Unit(benchmark::kMicrosecond);

// The whole no-skeleton loop over a 200-frame trial, per frame.
void BM_TrackFrame(benchmark::State& state) {
  const int markers = static_cast<int>(state.range(0));
  const int cameras = static_cast<int>(state.range(1));
  const BenchScene& scene = Scene(markers, cameras);
  TrackControllerOptions options;
  options.use_2d_links = state.range(2) != 0;
  options.use_prediction = state.range(2) != 0;
  double identified = 0;
  for (auto _ : state) {
    TrackController controller(scene.rendered.capture, scene.labels, options);
    const TrackResult result = controller.Run(scene.seed);
    benchmark::DoNotOptimize(result.points.data());
    identified = 0;
    for (int n : controller.report().identified) identified += n;
  }
  state.SetItemsProcessed(state.iterations() * kFrames);
  state.counters["frames/s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * kFrames), benchmark::Counter::kIsRate);
  state.counters["identified"] = identified / (kFrames * markers);
}
BENCHMARK(BM_TrackFrame)
    ->ArgNames({"markers", "cameras", "shortcuts"})
    ->Args({41, 8, 1})
    ->Args({41, 8, 0})
    ->Args({80, 16, 1})
    ->Args({80, 16, 0})
    ->Unit(benchmark::kMillisecond);

// Refining the poses of a rig with one camera turned by 0.15 degrees since
// its calibration (RefineCameraPoses over the default 150 sampled frames of
// a 1200-frame capture of 41 markers; arg 0: the rig as calibrated, so only
// the check runs).
void BM_RefineCameraPoses(benchmark::State& state) {
  const int cameras = static_cast<int>(state.range(0));
  const std::vector<std::vector<Eigen::Vector3d>> motion =
      MakeSmoothMotion(41, 1200, 100.0, 3);
  const std::vector<Camera> rig = MakeCameraRing(cameras);
  const RenderedScene rendered = RenderCentroids(rig, motion, 100.0, RenderOptions{});
  std::vector<Camera> calibration = rig;
  if (state.range(1) != 0) {
    calibration[1] = TurnedAndMoved(
        rig[1], Eigen::AngleAxisd(0.15 * M_PI / 180.0, Eigen::Vector3d::UnitX())
                    .toRotationMatrix());
  }
  bool applied = false;
  for (auto _ : state) {
    const CameraRefinement r =
        RefineCameraPoses(calibration, rendered.capture.frames, {}, {});
    applied = r.applied;
    benchmark::DoNotOptimize(r.after_px.data());
  }
  state.counters["applied"] = applied ? 1.0 : 0.0;
}
BENCHMARK(BM_RefineCameraPoses)
    ->ArgNames({"cameras", "turned"})
    ->Args({8, 1})
    ->Args({8, 0})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace skeltrack

BENCHMARK_MAIN();
