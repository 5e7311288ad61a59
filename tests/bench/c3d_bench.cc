// Google Benchmark: C3D reading and writing throughput (MB/s) on a file the
// benchmark makes itself: 41 markers (the CMU/HDM05 set size) x 20000 frames
// at 120 Hz, float data, with gaps, written to the build's temp folder.
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "core/io/c3d.h"
#include "core/util/atomic_file.h"

namespace skeltrack {
namespace {

constexpr int kMarkers = 41;
constexpr int kFrames = 20000;

MarkerTrajectories MakeTrial() {
  MarkerTrajectories t;
  for (int m = 0; m < kMarkers; ++m) t.labels.push_back("M" + std::to_string(m));
  t.frame_rate_hz = 120.0;
  t.Resize(kFrames);
  for (int f = 0; f < kFrames; ++f) {
    for (int m = 0; m < kMarkers; ++m) {
      if ((f + 17 * m) % 97 == 0) continue;  // about 1% gaps
      const size_t i = t.Index(f, m);
      const double a = 0.01 * f + 0.3 * m;
      t.valid[i] = 1;
      t.positions_mm[i] = Eigen::Vector3d(800 * std::cos(a), 800 * std::sin(a), 1000 + m);
      t.residuals[i] = 0.5f;
      t.camera_masks[i] = 0x3f;
    }
  }
  return t;
}

const std::string& TrialBytes() {
  static const std::string bytes = SerializeC3d(C3dFileFromTrajectories(MakeTrial()));
  return bytes;
}

// Parsing from memory: the decoder itself.
void BM_ParseC3d(benchmark::State& state) {
  const std::string& bytes = TrialBytes();
  for (auto _ : state) {
    C3dFile c3d = ParseC3d(bytes, "bench.c3d");
    benchmark::DoNotOptimize(c3d.trajectories.positions_mm.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(bytes.size()));
  state.counters["file_MB"] = static_cast<double>(bytes.size()) / 1e6;
}
BENCHMARK(BM_ParseC3d)->Unit(benchmark::kMillisecond);

// Reading from disk (page cache warm): what `inspect` and `convert` pay.
void BM_ReadC3dFile(benchmark::State& state) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / "skeltrack_c3d_bench.c3d";
  WriteFileAtomically(path, TrialBytes());
  for (auto _ : state) {
    C3dFile c3d = ReadC3dFile(path);
    benchmark::DoNotOptimize(c3d.trajectories.positions_mm.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(TrialBytes().size()));
  std::filesystem::remove(path);
}
BENCHMARK(BM_ReadC3dFile)->Unit(benchmark::kMillisecond);

// Serialising to memory.
void BM_SerializeC3d(benchmark::State& state) {
  const C3dFile c3d = C3dFileFromTrajectories(MakeTrial());
  size_t bytes = 0;
  for (auto _ : state) {
    std::string out = SerializeC3d(c3d);
    bytes = out.size();
    benchmark::DoNotOptimize(out.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(bytes));
}
BENCHMARK(BM_SerializeC3d)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace skeltrack

BENCHMARK_MAIN();
