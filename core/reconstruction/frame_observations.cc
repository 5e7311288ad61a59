#include "core/reconstruction/frame_observations.h"

#include <glog/logging.h>
#include <algorithm>

namespace skeltrack {

PointIndex2d::PointIndex2d(const std::vector<Eigen::Vector2d>& points) {
  sorted_.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    sorted_.push_back({points[i].x(), points[i].y(), static_cast<int>(i)});
  }
  std::sort(sorted_.begin(), sorted_.end(),
            [](const Entry& a, const Entry& b) { return a.x < b.x; });
}

std::vector<PointIndex2d::Entry>::const_iterator PointIndex2d::LowerBound(
    double x) const {
  return std::lower_bound(sorted_.begin(), sorted_.end(), x,
                          [](const Entry& e, double value) { return e.x < value; });
}

int FrameObservations::TotalCentroids() const {
  int total = 0;
  for (const auto& camera_pixels : pixels)
    total += static_cast<int>(camera_pixels.size());
  return total;
}

CentroidOwners FrameObservations::EmptyOwners() const {
  CentroidOwners owners(pixels.size());
  for (size_t c = 0; c < pixels.size(); ++c) owners[c].assign(pixels[c].size(), -1);
  return owners;
}

FrameObservations MakeFrameObservations(const std::vector<Camera>& cameras,
                                        const std::vector<CameraCentroids>& frame,
                                        int frame_index) {
  CHECK_EQ(cameras.size(), frame.size());
  FrameObservations obs;
  obs.frame = frame_index;
  obs.pixels = frame;
  obs.normalized.resize(cameras.size());
  obs.pixel_index.reserve(cameras.size());
  for (size_t c = 0; c < cameras.size(); ++c) {
    obs.normalized[c].reserve(frame[c].size());
    for (const Eigen::Vector2d& pixel : frame[c]) {
      obs.normalized[c].push_back(cameras[c].PixelToNormalized(pixel));
    }
    obs.pixel_index.emplace_back(frame[c]);
  }
  return obs;
}

}  // namespace skeltrack
