#include "core/io/marker_trajectories.h"

#include <glog/logging.h>

#include <algorithm>

namespace skeltrack {
namespace {

// "male:LFHD" -> "LFHD"; labels without a prefix are returned unchanged.
std::string_view WithoutSubject(std::string_view label) {
  const size_t colon = label.rfind(':');
  return colon == std::string_view::npos ? label : label.substr(colon + 1);
}

}  // namespace

int MarkerTrajectories::Find(const std::string& label) const {
  for (int m = 0; m < NumMarkers(); ++m) {
    if (labels[m] == label) return m;
  }
  const std::string_view wanted = WithoutSubject(label);
  for (int m = 0; m < NumMarkers(); ++m) {
    if (WithoutSubject(labels[m]) == wanted) return m;
  }
  return -1;
}

void MarkerTrajectories::Resize(int frames) {
  num_frames = frames < 0 ? 0 : frames;
  descriptions.resize(labels.size());
  const size_t n = static_cast<size_t>(num_frames) * labels.size();
  positions_mm.assign(n, Eigen::Vector3d::Zero());
  valid.assign(n, 0);
  residuals.assign(n, -1.0f);
  camera_masks.assign(n, 0);
}

MarkerTrajectories SliceFrames(const MarkerTrajectories& in, int start, int count,
                               int stride) {
  CHECK_GE(start, 0);
  CHECK_GE(stride, 1);
  MarkerTrajectories out;
  out.labels = in.labels;
  out.descriptions = in.descriptions;
  out.descriptions.resize(out.labels.size());
  out.frame_rate_hz = in.frame_rate_hz / stride;
  out.first_frame = in.first_frame + start;
  const int end = count < 0 ? in.num_frames : std::min(in.num_frames, start + count);
  for (int f = start; f < end; f += stride) {
    for (int m = 0; m < in.NumMarkers(); ++m) {
      out.positions_mm.push_back(in.positions_mm[in.Index(f, m)]);
      out.valid.push_back(in.valid[in.Index(f, m)]);
    }
    ++out.num_frames;
  }
  return out;
}

}  // namespace skeltrack
