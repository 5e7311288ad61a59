#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/geometry/camera.h"
#include "core/io/capture.h"

namespace skeltrack {

// Small synthetic rigs and scenes for the tests and benchmarks of
// reconstruction and tracking (the realistic simulator is core/simulation):
// a ring of cameras, smoothly moving 3-D points, and their rendering into
// centroids with noise, dropouts and ghosts, with the truth of every centroid.

// Options of RenderCentroids.
struct RenderOptions {
  double noise_px = 0.15;            // Gaussian centroid noise (sigma), px
  double dropout_probability = 0;    // a visible marker's centroid is lost, [0, 1]
  int random_ghosts_per_camera = 0;  // uniformly placed per frame
  std::vector<Eigen::Vector3d> static_ghosts_mm;  // reflections fixed in the room
  uint32_t seed = 1;
};

// The centroids of a scene and which marker each came from (-1: ghost).
struct RenderedScene {
  Capture capture;
  // labels[f][c][i]: truth marker index of centroid i of camera c in frame f.
  std::vector<std::vector<std::vector<int>>> labels;
};

// n cameras on a circle of radius_mm around the z axis (z up), alternating
// between two heights, aimed at (0, 0, aim_height_mm); 1280 x 1024 px,
// focal 1400 px, mild radial distortion.
std::vector<Camera> MakeCameraRing(int num_cameras, double radius_mm = 4500.0,
                                   double aim_height_mm = 1000.0);

// Smooth motion of num_markers points: a body-sized cloud (points at least
// min_separation_mm apart) that walks on a circle and whose points sway
// individually. [frame][marker], mm.
std::vector<std::vector<Eigen::Vector3d>> MakeSmoothMotion(
    int num_markers, int num_frames, double frame_rate_hz, uint32_t seed,
    double min_separation_mm = 60.0);

// Projects every point into every camera (points outside the image or
// behind a camera are not seen), adds noise, dropouts and ghosts, and
// shuffles each camera's list so that order carries no identity.
RenderedScene RenderCentroids(const std::vector<Camera>& cameras,
                              const std::vector<std::vector<Eigen::Vector3d>>& points_mm,
                              double frame_rate_hz, const RenderOptions& options);

}  // namespace skeltrack
