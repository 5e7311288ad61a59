#include "core/simulation/rig.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "core/simulation/random.h"

namespace skeltrack {
namespace {

// Frames sampled evenly over a trial for statistics (bounds, up axis).
std::vector<int> SampleFrames(int num_frames, int max_samples) {
  std::vector<int> frames;
  if (num_frames <= 0) return frames;
  const int n = std::min(num_frames, max_samples);
  for (int i = 0; i < n; ++i) {
    frames.push_back(static_cast<int>((static_cast<int64_t>(i) * num_frames) / n));
  }
  return frames;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  return v[mid];
}

double Percentile(std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

bool IsUpperJoint(const std::string& joint) {
  return joint == "neck" || joint == "l_shoulder" || joint == "r_shoulder";
}
bool IsLowerJoint(const std::string& joint) {
  return joint == "l_ankle" || joint == "r_ankle";
}

}  // namespace

Eigen::Vector3d DetectUpAxis(const MarkerTrajectories& trajectories,
                             const MarkerSet* marker_set) {
  const std::vector<int> frames = SampleFrames(trajectories.num_frames, 400);
  std::array<std::vector<double>, 3> extents;
  std::vector<double> all_coordinates[3];
  for (int f : frames) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300);
    Eigen::Vector3d hi = Eigen::Vector3d::Constant(-1e300);
    int count = 0;
    for (int m = 0; m < trajectories.NumMarkers(); ++m) {
      if (!trajectories.Valid(f, m)) continue;
      const Eigen::Vector3d& p = trajectories.Position(f, m);
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      for (int a = 0; a < 3; ++a) all_coordinates[a].push_back(p[a]);
      ++count;
    }
    if (count < 3) continue;
    for (int a = 0; a < 3; ++a) extents[a].push_back(hi[a] - lo[a]);
  }
  if (extents[0].empty()) return Eigen::Vector3d::UnitZ();
  int axis = 0;
  double best = -1.0;
  for (int a = 0; a < 3; ++a) {
    const double e = Median(extents[a]);
    if (e > best) {
      best = e;
      axis = a;
    }
  }
  double sign = 0.0;
  if (marker_set != nullptr) {
    double sum = 0.0;
    int n = 0;
    for (int f : frames) {
      double upper = 0.0, lower = 0.0;
      int nu = 0, nl = 0;
      for (int m = 0; m < trajectories.NumMarkers(); ++m) {
        if (!trajectories.Valid(f, m)) continue;
        const int d = marker_set->Find(trajectories.labels[m]);
        if (d < 0) continue;
        const std::string& joint = marker_set->markers[d].joint;
        if (IsUpperJoint(joint)) {
          upper += trajectories.Position(f, m)[axis];
          ++nu;
        } else if (IsLowerJoint(joint)) {
          lower += trajectories.Position(f, m)[axis];
          ++nl;
        }
      }
      if (nu > 0 && nl > 0) {
        sum += upper / nu - lower / nl;
        ++n;
      }
    }
    if (n > 0 && sum != 0.0) sign = sum > 0.0 ? 1.0 : -1.0;
  }
  if (sign == 0.0) sign = Median(all_coordinates[axis]) >= 0.0 ? 1.0 : -1.0;
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  up[axis] = sign;
  return up;
}

MotionVolume ComputeMotionVolume(const MarkerTrajectories& trajectories,
                                 const Eigen::Vector3d& up_in_world) {
  MotionVolume volume;
  volume.up_in_world = up_in_world.normalized();
  std::vector<double> coordinates[3];
  for (int f : SampleFrames(trajectories.num_frames, 1000)) {
    for (int m = 0; m < trajectories.NumMarkers(); ++m) {
      if (!trajectories.Valid(f, m)) continue;
      const Eigen::Vector3d& p = trajectories.Position(f, m);
      for (int a = 0; a < 3; ++a) coordinates[a].push_back(p[a]);
    }
  }
  for (int a = 0; a < 3; ++a) {
    volume.min_mm[a] = Percentile(coordinates[a], 0.01);
    volume.max_mm[a] = Percentile(coordinates[a], 0.99);
  }
  // A volume that is flat along some axis (a static pose) still needs room.
  for (int a = 0; a < 3; ++a) {
    const double extent = volume.max_mm[a] - volume.min_mm[a];
    if (extent < 400.0) {
      volume.min_mm[a] -= 0.5 * (400.0 - extent);
      volume.max_mm[a] += 0.5 * (400.0 - extent);
    }
  }
  return volume;
}

const OptionRegistry<RigOptions>& RigOptions::Registry() {
  static const OptionRegistry<RigOptions> registry{{
      {"cameras", "number of cameras of the simulated rig", "", &RigOptions::num_cameras,
       2, 32},
      {"image-width", "sensor width", "px", &RigOptions::width_px, 64, 16384},
      {"image-height", "sensor height", "px", &RigOptions::height_px, 64, 16384},
      {"camera-standoff", "camera ring distance beyond the motion volume's radius", "mm",
       &RigOptions::standoff_mm, 0.0, 50000.0},
      {"camera-min-distance", "smallest horizontal camera distance to the volume centre",
       "mm", &RigOptions::min_distance_mm, 500.0, 100000.0},
      {"camera-fill",
       "fraction of the smaller image side the volume's bounding sphere fills", "",
       &RigOptions::fill_fraction, 0.1, 1.5},
      {"camera-low-height", "height of the low camera row above the floor", "mm",
       &RigOptions::low_height_mm, -5000.0, 20000.0},
      {"camera-middle-height", "height of the middle camera row above the floor", "mm",
       &RigOptions::middle_height_mm, -5000.0, 20000.0},
      {"camera-high-height", "height of the high camera row above the floor", "mm",
       &RigOptions::high_height_mm, -5000.0, 20000.0},
      {"camera-azimuth-jitter", "random deviation of camera azimuths from even spacing",
       "deg", &RigOptions::azimuth_jitter_deg, 0.0, 30.0},
      {"camera-aim-jitter", "random offset of each camera's aim point from the centre",
       "mm", &RigOptions::aim_jitter_mm, 0.0, 1000.0},
      {"lens-max-k1", "largest radial distortion |k1| (barrel)", "", &RigOptions::max_k1,
       0.0, 0.5},
      {"principal-offset", "largest principal point offset from the image centre", "px",
       &RigOptions::max_principal_offset_px, 0.0, 200.0},
      {"rig-seed", "seed of the rig layout", "", &RigOptions::seed, 0, 2147483647.0},
  }};
  return registry;
}

std::string RigOptions::Check() const { return Registry().Check(*this); }

Eigen::Matrix3d LookAtRotation(const Eigen::Vector3d& center_in_world,
                               const Eigen::Vector3d& target_in_world,
                               const Eigen::Vector3d& up_in_world) {
  const Eigen::Vector3d z = (target_in_world - center_in_world).normalized();
  Eigen::Vector3d x = z.cross(up_in_world);
  if (x.norm() < 1e-9) x = z.unitOrthogonal();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d cam_from_world;
  cam_from_world.row(0) = x.transpose();
  cam_from_world.row(1) = y.transpose();
  cam_from_world.row(2) = z.transpose();
  return cam_from_world;
}

std::vector<Camera> GenerateRig(const MotionVolume& volume, const RigOptions& options) {
  const std::string error = options.Check();
  if (!error.empty()) throw std::invalid_argument("rig options: " + error);
  SimRandom random(static_cast<uint64_t>(options.seed), 0x5167);
  const Eigen::Vector3d up = volume.up_in_world.normalized();
  const Eigen::Vector3d e1 = up.unitOrthogonal();
  const Eigen::Vector3d e2 = up.cross(e1);
  const Eigen::Vector3d center = volume.Center();
  double floor_height = 1e300;
  double horizontal_radius = 0.0;
  for (int corner = 0; corner < 8; ++corner) {
    Eigen::Vector3d p;
    for (int a = 0; a < 3; ++a)
      p[a] = (corner >> a) & 1 ? volume.max_mm[a] : volume.min_mm[a];
    floor_height = std::min(floor_height, p.dot(up));
    const Eigen::Vector3d d = p - center;
    horizontal_radius = std::max(horizontal_radius, (d - d.dot(up) * up).norm());
  }
  const Eigen::Vector3d center_on_floor = center - (center.dot(up) - floor_height) * up;
  const double distance =
      std::max(options.min_distance_mm, horizontal_radius + options.standoff_mm);
  const double heights[3] = {options.low_height_mm, options.middle_height_mm,
                             options.high_height_mm};
  const double jitter_rad = options.azimuth_jitter_deg * M_PI / 180.0;
  std::vector<Camera> cameras;
  for (int i = 0; i < options.num_cameras; ++i) {
    Camera camera;
    camera.name = fmt::format("cam_{}", i);
    camera.width_px = options.width_px;
    camera.height_px = options.height_px;
    const double azimuth =
        2.0 * M_PI * i / options.num_cameras + random.Uniform(-jitter_rad, jitter_rad);
    const Eigen::Vector3d center_in_world =
        center_on_floor + distance * (std::cos(azimuth) * e1 + std::sin(azimuth) * e2) +
        heights[i % 3] * up;
    const Eigen::Vector3d aim =
        center + options.aim_jitter_mm *
                     Eigen::Vector3d(random.Uniform(-1, 1), random.Uniform(-1, 1),
                                     random.Uniform(-1, 1)) /
                     std::sqrt(3.0);
    camera.cam_from_world_rotation = LookAtRotation(center_in_world, aim, up);
    camera.cam_from_world_translation_mm =
        -camera.cam_from_world_rotation * center_in_world;
    // Focal length so that the volume's bounding sphere (seen from here)
    // fills `fill_fraction` of the smaller image side.
    const double range = (aim - center_in_world).norm();
    const double half_angle =
        std::asin(std::min(0.95, volume.Radius() / std::max(range, 1.0)));
    const double half_side = 0.5 * std::min(options.width_px, options.height_px);
    const double focal_px = options.fill_fraction * half_side / std::tan(half_angle);
    camera.K = Eigen::Matrix3d::Identity();
    camera.K(0, 0) = focal_px;
    camera.K(1, 1) = focal_px * (1.0 + random.Uniform(-1e-3, 1e-3));
    camera.K(0, 2) = 0.5 * (options.width_px - 1) +
                     random.Uniform(-1, 1) * options.max_principal_offset_px;
    camera.K(1, 2) = 0.5 * (options.height_px - 1) +
                     random.Uniform(-1, 1) * options.max_principal_offset_px;
    const double k1 = -random.Uniform(options.max_k1 / 3.0, options.max_k1);
    camera.distortion = {k1, -0.2 * k1 * random.Uniform(), random.Normal(0.0, 1e-4),
                         random.Normal(0.0, 1e-4), 0.0};
    cameras.push_back(std::move(camera));
  }
  return cameras;
}

}  // namespace skeltrack
