// Throughput of the capture simulator (issue 3 asks for >= 50,000
// marker-frames per second). items_per_second = marker-frames per second.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "core/io/markerset.h"
#include "core/io/trajectory_io.h"
#include "core/simulation/motion_generator.h"
#include "core/simulation/procedural_subject.h"
#include "core/simulation/rig.h"
#include "core/simulation/simulator.h"

namespace skeltrack {
namespace {

// The procedural subject's karate motion, 41 markers, N cameras, default
// corruption (noise, dropout, ghosts, merges, splits, occlusion, facing).
void BM_SimulateProceduralKarate(benchmark::State& state) {
  const ProceduralSubject subject = MakeDefaultSubject(SubjectOptions{});
  MotionOptions mo;
  mo.duration_s = 4.0;
  const SubjectMotion motion =
      AnimateSubject(subject, GenerateMotion(subject, MotionKind::kKarate, mo), 100.0);
  RigOptions rig;
  rig.num_cameras = static_cast<int>(state.range(0));
  const std::vector<Camera> cameras =
      GenerateRig(ComputeMotionVolume(motion.markers, Eigen::Vector3d::UnitZ()), rig);
  const MarkerSet set = subject.ToMarkerSet();
  int64_t marker_frames = 0;
  for (auto _ : state) {
    const Simulation sim =
        Simulate(motion.markers, set, cameras, SimulatorOptions{}, &motion.joints);
    benchmark::DoNotOptimize(sim.stats.centroids);
    marker_frames += sim.stats.marker_frames;
  }
  state.SetItemsProcessed(marker_frames);
}
BENCHMARK(BM_SimulateProceduralKarate)->Arg(8)->Arg(16)->Unit(benchmark::kMillisecond);

// A real trial (CMU 135_02 karate, 41 markers, first 1200 frames) with joint
// centres estimated from the markers, 8 cameras.
void BM_SimulateCmuTrial(benchmark::State& state) {
  const std::filesystem::path trial_path =
      std::filesystem::path(SKELTRACK_SHARED_DATA_DIR) /
      "mocaprecovery_numediart/135_02.c3d";
  const std::filesystem::path set_path =
      std::filesystem::path(SKELTRACK_RESOURCE_DIR) / "subject/default_markerset.toml";
  if (!std::filesystem::exists(trial_path)) {
    state.SkipWithError("no shared data");
    return;
  }
  MarkerSet set = LoadMarkerSet(set_path);
  const MarkerTrajectories markers =
      SelectTrialMarkers(ReadTrajectories(trial_path), &set, 0, 1200);
  const std::vector<Camera> cameras = GenerateRig(
      ComputeMotionVolume(markers, DetectUpAxis(markers, &set)), RigOptions{});
  int64_t marker_frames = 0;
  for (auto _ : state) {
    const Simulation sim = Simulate(markers, set, cameras, SimulatorOptions{});
    benchmark::DoNotOptimize(sim.stats.centroids);
    marker_frames += sim.stats.marker_frames;
  }
  state.SetItemsProcessed(marker_frames);
}
BENCHMARK(BM_SimulateCmuTrial)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace skeltrack

BENCHMARK_MAIN();
