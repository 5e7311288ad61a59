#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace skeltrack {

// Labelled 3-D marker trajectories, the one type that C3D, TRC and
// markers.csv land in. Positions in mm (converted at load), frame-major.
struct MarkerTrajectories {
  std::vector<std::string> labels;
  std::vector<std::string> descriptions;  // same size as labels (may be empty strings)
  double frame_rate_hz = 0.0;
  int first_frame = 1;  // the file's own first frame number (C3D/TRC), informative
  int num_frames = 0;
  // [frame * NumMarkers() + marker]
  std::vector<Eigen::Vector3d> positions_mm;
  std::vector<uint8_t> valid;
  std::vector<float> residuals;       // C3D residual; -1 where invalid
  std::vector<uint8_t> camera_masks;  // C3D camera mask (7 bits)

  int NumMarkers() const { return static_cast<int>(labels.size()); }
  size_t Index(int frame, int marker) const {
    return static_cast<size_t>(frame) * labels.size() + static_cast<size_t>(marker);
  }
  const Eigen::Vector3d& Position(int frame, int marker) const {
    return positions_mm[Index(frame, marker)];
  }
  bool Valid(int frame, int marker) const { return valid[Index(frame, marker)] != 0; }
  // Index of a label (exact match, then ignoring a "subject:" prefix), or -1.
  int Find(const std::string& label) const;
  // Allocates storage for num_frames x labels, all invalid.
  void Resize(int frames);
};

// Every `stride`-th frame of [start, start + count) of `in` (count < 0: to
// the end), the frame rate divided by the stride, first_frame moved on.
MarkerTrajectories SliceFrames(const MarkerTrajectories& in, int start, int count,
                               int stride = 1);

}  // namespace skeltrack
