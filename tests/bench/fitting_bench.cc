// Time per frame of the skeleton fit (core/fitting), warm-started from the
// previous frame as the tracker runs it: 41 markers on the default skeleton
// following a smooth synthetic motion. Reports median and p99 per frame.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "core/fitting/skeleton_fitter.h"
#include "core/fitting/synthetic_markers.h"

namespace skeltrack {
namespace {

constexpr int kNumMarkers = 41;
constexpr int kFramesPerSegment = 25;  // 100 Hz: a new random target every 0.25 s

// Frame f of a motion through random postures (linear blend, so consecutive
// frames differ as much as a brisk motion at 100 Hz).
Eigen::VectorXd MotionFrame(const SkeletonDefinition& s, int frame) {
  const int segment = frame / kFramesPerSegment;
  const double t = static_cast<double>(frame % kFramesPerSegment) / kFramesPerSegment;
  const Eigen::VectorXd a =
      RandomPosture(s, Eigen::Vector3d(10.0 * segment, 0, 950), 0.4, 100 + segment);
  const Eigen::VectorXd b =
      RandomPosture(s, Eigen::Vector3d(10.0 * (segment + 1), 0, 950), 0.4, 101 + segment);
  Eigen::VectorXd dofs = (1.0 - t) * a + t * b;
  dofs.segment<3>(3) = Eigen::Vector3d(0.0, 0.0, 0.3 * (segment + t));  // turning slowly
  return dofs;
}

void ReportPercentiles(benchmark::State& state, std::vector<double> frame_us) {
  std::sort(frame_us.begin(), frame_us.end());
  const auto at = [&](double q) {
    return frame_us[std::min(
        frame_us.size() - 1,
        static_cast<size_t>(q * static_cast<double>(frame_us.size())))];
  };
  state.counters["median_us"] = at(0.5);
  state.counters["p99_us"] = at(0.99);
  state.counters["frames"] = static_cast<double>(frame_us.size());
}

void RunMarkerFit(benchmark::State& state, bool use_offsets) {
  const SkeletonDefinition& s = DefaultSkeleton();
  const Eigen::VectorXd lengths = s.DefaultBoneLengths(1750.0);
  const MarkerModel model = SyntheticMarkerModel(s, lengths, kNumMarkers, 7);
  constexpr int kFrames = 400;
  std::vector<std::vector<MarkerObservation>> frames(kFrames);
  for (int f = 0; f < kFrames; ++f) {
    const Pose pose = ComputePose(s, MotionFrame(s, f), lengths);
    for (int m = 0; m < model.NumMarkers(); ++m) {
      frames[f].push_back({m, PredictMarker(s, pose, model.markers[m]), 1.0});
    }
  }
  FitterOptions options;
  options.use_marker_offsets = use_offsets;
  const SkeletonFitter fitter(s, options);
  SkeletonState fit{MotionFrame(s, 0), lengths};
  std::vector<double> frame_us;
  int f = 0;
  double rms_sum = 0.0;
  double iterations_sum = 0.0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const FitSummary summary = fitter.FitMarkers(model, frames[f], &fit);
    const auto end = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(summary.final_cost);
    frame_us.push_back(std::chrono::duration<double, std::micro>(end - start).count());
    rms_sum += summary.rms_residual_mm;
    iterations_sum += summary.iterations;
    f = (f + 1) % kFrames;
    if (f == 0) fit.dofs = MotionFrame(s, 0);
  }
  state.counters["rms_residual_mm"] = rms_sum / static_cast<double>(frame_us.size());
  state.counters["iterations"] = iterations_sum / static_cast<double>(frame_us.size());
  ReportPercentiles(state, std::move(frame_us));
}

// 41 markers through their local offsets (the default).
void BM_FitMarkersOffsetsWarmStarted(benchmark::State& state) {
  RunMarkerFit(state, true);
}
BENCHMARK(BM_FitMarkersOffsetsWarmStarted)
    ->Unit(benchmark::kMicrosecond)
    ->Iterations(400);

// 41 markers through the paper's spheres of marker-to-joint distance.
void BM_FitMarkersSpheresWarmStarted(benchmark::State& state) {
  RunMarkerFit(state, false);
}
BENCHMARK(BM_FitMarkersSpheresWarmStarted)
    ->Unit(benchmark::kMicrosecond)
    ->Iterations(400);

// Calibration step 3: 13 joint centres, 10 active joints.
void BM_FitJointCentresFewActive(benchmark::State& state) {
  const SkeletonDefinition& s = DefaultSkeleton();
  const Eigen::VectorXd lengths = s.DefaultBoneLengths(1750.0);
  std::vector<int> joints;
  for (const char* name :
       {"pelvis", "l_shoulder", "r_shoulder", "l_elbow", "r_elbow", "l_wrist", "r_wrist",
        "l_hip", "r_hip", "l_knee", "r_knee", "l_ankle", "r_ankle"}) {
    joints.push_back(s.FindJoint(name));
  }
  constexpr int kFrames = 400;
  std::vector<std::vector<JointObservation>> frames(kFrames);
  for (int f = 0; f < kFrames; ++f) {
    const Pose pose = ComputePose(s, MotionFrame(s, f), lengths);
    for (const int j : joints) frames[f].push_back({j, pose.joint_in_world_mm[j], 1.0});
  }
  SkeletonFitter fitter(s, FitterOptions{});
  fitter.UseFewObservationActiveJoints();
  SkeletonState fit{MotionFrame(s, 0), lengths};
  std::vector<double> frame_us;
  int f = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const FitSummary summary = fitter.FitJoints(frames[f], &fit);
    const auto end = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(summary.final_cost);
    frame_us.push_back(std::chrono::duration<double, std::micro>(end - start).count());
    f = (f + 1) % kFrames;
    if (f == 0) fit.dofs = MotionFrame(s, 0);
  }
  ReportPercentiles(state, std::move(frame_us));
}
BENCHMARK(BM_FitJointCentresFewActive)->Unit(benchmark::kMicrosecond)->Iterations(400);

}  // namespace
}  // namespace skeltrack

BENCHMARK_MAIN();
