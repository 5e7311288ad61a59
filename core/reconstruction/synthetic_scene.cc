#include "core/reconstruction/synthetic_scene.h"

#include <glog/logging.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

namespace skeltrack {
namespace {

constexpr double kPi = 3.14159265358979323846;

Camera LookAt(const Eigen::Vector3d& center, const Eigen::Vector3d& target, int index) {
  Camera camera;
  camera.name = "cam_" + std::to_string(index);
  camera.width_px = 1280;
  camera.height_px = 1024;
  camera.K << 1400.0, 0.0, 640.0, 0.0, 1400.0, 512.0, 0.0, 0.0, 1.0;
  camera.distortion = {-0.04, 0.01, 0.0, 0.0, 0.0};
  const Eigen::Vector3d z = (target - center).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  camera.cam_from_world_rotation.row(0) = x.transpose();
  camera.cam_from_world_rotation.row(1) = y.transpose();
  camera.cam_from_world_rotation.row(2) = z.transpose();
  camera.cam_from_world_translation_mm = -camera.cam_from_world_rotation * center;
  return camera;
}

}  // namespace

std::vector<Camera> MakeCameraRing(int num_cameras, double radius_mm,
                                   double aim_height_mm) {
  CHECK_GE(num_cameras, 2);
  std::vector<Camera> cameras;
  for (int c = 0; c < num_cameras; ++c) {
    // A small irregularity in azimuth, as in a real room.
    const double azimuth = 2.0 * kPi * c / num_cameras + 0.07 * std::sin(3.0 * c);
    const double height_mm = (c % 2 == 0) ? 2600.0 : 1500.0;
    const Eigen::Vector3d center(radius_mm * std::cos(azimuth),
                                 radius_mm * std::sin(azimuth), height_mm);
    cameras.push_back(LookAt(center, Eigen::Vector3d(0.0, 0.0, aim_height_mm), c));
  }
  return cameras;
}

std::vector<std::vector<Eigen::Vector3d>> MakeSmoothMotion(int num_markers,
                                                           int num_frames,
                                                           double frame_rate_hz,
                                                           uint32_t seed,
                                                           double min_separation_mm) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // Base positions in a body-sized cylinder, rejection-sampled for spacing.
  std::vector<Eigen::Vector3d> base;
  int attempts = 0;
  while (static_cast<int>(base.size()) < num_markers) {
    CHECK_LT(++attempts, 1000000) << "cannot place markers that far apart";
    const double r = 280.0 * std::sqrt(unit(rng));
    const double a = 2.0 * kPi * unit(rng);
    const Eigen::Vector3d p(r * std::cos(a), r * std::sin(a), 100.0 + 1700.0 * unit(rng));
    bool ok = true;
    for (const Eigen::Vector3d& q : base) ok = ok && (p - q).norm() >= min_separation_mm;
    if (ok) base.push_back(p);
  }
  struct Sway {
    Eigen::Vector3d amplitude_mm;
    Eigen::Vector3d phase_rad;
    double frequency_hz;
  };
  std::vector<Sway> sway(num_markers);
  // Sway amplitudes stay below a third of the spacing so points never meet.
  const double sway_mm = min_separation_mm / 6.0;
  for (Sway& s : sway) {
    s.amplitude_mm = sway_mm * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
    s.phase_rad = 2.0 * kPi * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
    s.frequency_hz = 0.5 + 1.5 * unit(rng);
  }
  std::vector<std::vector<Eigen::Vector3d>> frames(num_frames);
  for (int f = 0; f < num_frames; ++f) {
    const double t = f / frame_rate_hz;
    // Walk on a circle of 600 mm at 0.15 Hz (about 0.6 m/s) with a heading turn.
    const double walk = 2.0 * kPi * 0.15 * t;
    const Eigen::Vector3d offset(600.0 * std::sin(walk),
                                 600.0 * (1.0 - std::cos(walk)) - 300.0,
                                 30.0 * std::sin(4.0 * walk));
    const Eigen::Matrix3d heading =
        Eigen::AngleAxisd(walk, Eigen::Vector3d::UnitZ()).matrix();
    frames[f].resize(num_markers);
    for (int m = 0; m < num_markers; ++m) {
      const Sway& s = sway[m];
      Eigen::Vector3d local = base[m];
      for (int k = 0; k < 3; ++k) {
        local[k] +=
            s.amplitude_mm[k] * std::sin(2.0 * kPi * s.frequency_hz * t + s.phase_rad[k]);
      }
      frames[f][m] = heading * local + offset;
    }
  }
  return frames;
}

RenderedScene RenderCentroids(const std::vector<Camera>& cameras,
                              const std::vector<std::vector<Eigen::Vector3d>>& points_mm,
                              double frame_rate_hz, const RenderOptions& options) {
  std::mt19937 rng(options.seed);
  std::normal_distribution<double> noise(0.0, options.noise_px);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  RenderedScene scene;
  scene.capture.name = "synthetic";
  scene.capture.frame_rate_hz = frame_rate_hz;
  scene.capture.cameras = cameras;
  const int num_frames = static_cast<int>(points_mm.size());
  const int num_cameras = static_cast<int>(cameras.size());
  scene.capture.frames.assign(num_frames, std::vector<CameraCentroids>(num_cameras));
  scene.labels.assign(num_frames, std::vector<std::vector<int>>(num_cameras));
  for (int f = 0; f < num_frames; ++f) {
    for (int c = 0; c < num_cameras; ++c) {
      const Camera& camera = cameras[c];
      std::vector<std::pair<Eigen::Vector2d, int>> seen;
      auto add = [&](const Eigen::Vector3d& point, int label) {
        const std::optional<Eigen::Vector2d> pixel = camera.Project(point);
        if (!pixel || !camera.InImage(*pixel)) return;
        if (label >= 0 && unit(rng) < options.dropout_probability) return;
        seen.emplace_back(*pixel + Eigen::Vector2d(noise(rng), noise(rng)), label);
      };
      for (int m = 0; m < static_cast<int>(points_mm[f].size()); ++m)
        add(points_mm[f][m], m);
      for (const Eigen::Vector3d& ghost : options.static_ghosts_mm) add(ghost, -1);
      for (int g = 0; g < options.random_ghosts_per_camera; ++g) {
        seen.emplace_back(Eigen::Vector2d(unit(rng) * (camera.width_px - 1),
                                          unit(rng) * (camera.height_px - 1)),
                          -1);
      }
      std::shuffle(seen.begin(), seen.end(), rng);
      for (const auto& [pixel, label] : seen) {
        scene.capture.frames[f][c].push_back(pixel);
        scene.labels[f][c].push_back(label);
      }
    }
  }
  return scene;
}

}  // namespace skeltrack
