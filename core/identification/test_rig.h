#pragma once

// Test-only helpers of the identification tests: a ring of pinhole cameras
// around the origin and the frame observations of a set of world points.

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "core/geometry/camera.h"
#include "core/io/capture.h"
#include "core/reconstruction/frame_observations.h"

namespace skeltrack::testing {

// A 1280x1024 camera at `center` looking at `target`, world Z up.
inline Camera LookAtCamera(const Eigen::Vector3d& center, const Eigen::Vector3d& target,
                           int index) {
  Camera camera;
  camera.name = "cam_" + std::to_string(index);
  camera.width_px = 1280;
  camera.height_px = 1024;
  camera.K << 1400.0, 0.0, 640.0, 0.0, 1400.0, 512.0, 0.0, 0.0, 1.0;
  const Eigen::Vector3d z = (target - center).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitX();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.row(0) = x.transpose();
  r.row(1) = y.transpose();
  r.row(2) = z.transpose();
  camera.cam_from_world_rotation = r;
  camera.cam_from_world_translation_mm = -r * center;
  return camera;
}

// `n` cameras on a ring of radius 4 m at 1.5 m height around (0, 0, 1000).
inline std::vector<Camera> RingRig(int n) {
  std::vector<Camera> cameras;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    cameras.push_back(
        LookAtCamera(Eigen::Vector3d(4000.0 * std::cos(a), 4000.0 * std::sin(a), 1500.0),
                     Eigen::Vector3d(0.0, 0.0, 1000.0), i));
  }
  return cameras;
}

// The centroids the cameras in `seen_by[p]` report of point p (exact projections).
inline std::vector<CameraCentroids> Centroids(
    const std::vector<Camera>& cameras, const std::vector<Eigen::Vector3d>& points,
    const std::vector<std::vector<int>>& seen_by) {
  std::vector<CameraCentroids> frame(cameras.size());
  for (size_t p = 0; p < points.size(); ++p) {
    for (int c : seen_by[p]) frame[c].push_back(*cameras[c].Project(points[p]));
  }
  return frame;
}

}  // namespace skeltrack::testing
