#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "core/geometry/camera.h"

namespace skeltrack {

// The centroids one camera reported in one frame (distorted pixels).
using CameraCentroids = std::vector<Eigen::Vector2d>;

// A capture directory (capture-format.md section 1) in memory, in mm.
struct Capture {
  std::string name;
  double frame_rate_hz = 100.0;
  // The length unit of the capture's files (capture.toml `units`) in mm: 1000
  // for "m". Everything in `cameras` is converted to mm already.
  double mm_per_unit = 1.0;
  std::vector<Camera> cameras;
  // frames[f][c]: the centroids of camera c in frame f. Spans 0 .. max(frame).
  std::vector<std::vector<CameraCentroids>> frames;

  int NumFrames() const { return static_cast<int>(frames.size()); }
  int NumCameras() const { return static_cast<int>(cameras.size()); }
  // Index of a camera by name, or -1.
  int CameraIndex(const std::string& name) const;
};

// Loads capture.toml and the calibration and centroids it names. Lengths in
// "m" are converted to mm here, once. Throws InputError naming file, line and
// field on anything malformed (unknown camera, negative frame, NaN, ...).
Capture LoadCapture(const std::filesystem::path& dir);

// Writes capture.toml, calibration.toml and centroids.csv (atomically) in mm.
// capture.toml also gets `num_frames` (a skeltrack extension that LoadCapture
// honours) so that trailing frames without centroids survive a round trip.
// Throws InputError on values the format cannot hold (NaN, names with commas).
void WriteCapture(const std::filesystem::path& dir, const Capture& capture);

// calibration.toml (anipose layout, or a raw `projection` per camera,
// decomposed by CameraFromProjection with zero distortion). Cameras in file
// order; a [metadata] table is ignored; `rotation` may also be a 3x3 matrix.
// `mm_per_unit` scales translations (1000 for "m").
std::vector<Camera> LoadCalibration(const std::filesystem::path& path,
                                    double mm_per_unit = 1.0);
void WriteCalibration(const std::filesystem::path& path,
                      const std::vector<Camera>& cameras);

}  // namespace skeltrack
