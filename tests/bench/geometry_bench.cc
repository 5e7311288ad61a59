// Projection and triangulation speed: the inner loops of reconstruction.
// Run: build/bin/bench/geometry_bench (see tests/bench/RESULTS.md).

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>

#include <random>
#include <vector>

#include "core/geometry/camera.h"
#include "core/geometry/triangulation.h"

namespace skeltrack {
namespace {

Camera LookAtCamera(const Eigen::Vector3d& center, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - center).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitZ().cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Camera camera;
  camera.width_px = 2048;
  camera.height_px = 1536;
  camera.K << 1500, 0, 1024, 0, 1500, 768, 0, 0, 1;
  camera.distortion = {-0.15, 0.04, 0.0005, -0.0003, 0.001};
  camera.cam_from_world_rotation.row(0) = x;
  camera.cam_from_world_rotation.row(1) = y;
  camera.cam_from_world_rotation.row(2) = z;
  camera.cam_from_world_translation_mm = -camera.cam_from_world_rotation * center;
  return camera;
}

std::vector<Camera> Rig(int num_cameras) {
  std::vector<Camera> rig;
  for (int i = 0; i < num_cameras; ++i) {
    const double angle = 2.0 * M_PI * i / num_cameras;
    rig.push_back(LookAtCamera(
        {4000.0 * std::cos(angle), 4000.0 * std::sin(angle), 2500.0}, {0, 0, 1000}));
  }
  return rig;
}

std::vector<Eigen::Vector3d> Points(int count) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < count; ++i) {
    points.emplace_back(unit(rng) * 1000, unit(rng) * 1000, 1000 + unit(rng) * 900);
  }
  return points;
}

void BM_Project(benchmark::State& state) {
  const Camera camera = Rig(8)[0];
  const std::vector<Eigen::Vector3d> points = Points(1024);
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(camera.Project(points[i]));
    i = (i + 1) & 1023;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Project);

void BM_PixelToNormalized(benchmark::State& state) {
  const Camera camera = Rig(8)[0];
  std::vector<Eigen::Vector2d> pixels;
  for (const Eigen::Vector3d& point : Points(1024))
    pixels.push_back(*camera.Project(point));
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(camera.PixelToNormalized(pixels[i]));
    i = (i + 1) & 1023;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PixelToNormalized);

// Triangulation of one point seen by all 8 cameras (0.3 px noise), views
// precomputed as reconstruction does; arg 0 = DLT only, 1 = DLT + Gauss-Newton.
void BM_Triangulate8(benchmark::State& state) {
  const std::vector<Camera> rig = Rig(8);
  const std::vector<Eigen::Vector3d> points = Points(256);
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<std::vector<TriangulationView>> views(points.size());
  for (size_t p = 0; p < points.size(); ++p) {
    for (const Camera& camera : rig) {
      const Eigen::Vector2d pixel =
          *camera.Project(points[p]) + Eigen::Vector2d(noise(rng), noise(rng));
      views[p].push_back(MakeTriangulationView(camera, pixel));
    }
  }
  TriangulationOptions options;
  options.refine = state.range(0) != 0;
  size_t i = 0;
  for (auto _ : state) {
    const TriangulationResult result = TriangulatePoint(views[i], options);
    benchmark::DoNotOptimize(result.point_in_world_mm);
    i = (i + 1) & 255;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Triangulate8)->Arg(0)->Arg(1)->ArgName("refine");

// Same, from raw distorted pixels (undistortion inside the call).
void BM_Triangulate8FromPixels(benchmark::State& state) {
  const std::vector<Camera> rig = Rig(8);
  const std::vector<Eigen::Vector3d> points = Points(256);
  std::vector<std::vector<Eigen::Vector2d>> pixels(points.size());
  for (size_t p = 0; p < points.size(); ++p) {
    for (const Camera& camera : rig) pixels[p].push_back(*camera.Project(points[p]));
  }
  const std::vector<int> indices = {0, 1, 2, 3, 4, 5, 6, 7};
  TriangulationOptions options;
  options.refine = state.range(0) != 0;
  size_t i = 0;
  for (auto _ : state) {
    const TriangulationResult result = TriangulatePoint(rig, indices, pixels[i], options);
    benchmark::DoNotOptimize(result.point_in_world_mm);
    i = (i + 1) & 255;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Triangulate8FromPixels)->Arg(0)->Arg(1)->ArgName("refine");

}  // namespace
}  // namespace skeltrack

BENCHMARK_MAIN();
