#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/geometry/camera.h"
#include "core/io/capture.h"

namespace skeltrack {

// Radius queries over a small set of 2-D points (px or normalised units):
// the points sorted by x, a query scans the x-window and tests y. O(log n + k)
// per query, cheap to build every frame.
class PointIndex2d {
 public:
  PointIndex2d() = default;
  explicit PointIndex2d(const std::vector<Eigen::Vector2d>& points);

  // Calls visit(index, squared distance) for every point within radius of query.
  template <typename Visit>
  void ForEachWithin(const Eigen::Vector2d& query, double radius, Visit&& visit) const {
    auto it = LowerBound(query.x() - radius);
    const double radius_sq = radius * radius;
    for (; it != sorted_.end() && it->x <= query.x() + radius; ++it) {
      const double dx = it->x - query.x();
      const double dy = it->y - query.y();
      const double d_sq = dx * dx + dy * dy;
      if (d_sq <= radius_sq) visit(it->index, d_sq);
    }
  }
  // Index of the nearest point within radius for which accept(index) holds,
  // or -1.
  template <typename Accept>
  int Nearest(const Eigen::Vector2d& query, double radius, Accept&& accept) const {
    int best = -1;
    double best_sq = radius * radius;
    ForEachWithin(query, radius, [&](int index, double d_sq) {
      if (d_sq <= best_sq && accept(index)) {
        best = index;
        best_sq = d_sq;
      }
    });
    return best;
  }
  int Size() const { return static_cast<int>(sorted_.size()); }

 private:
  struct Entry {
    double x;
    double y;
    int index;
  };
  std::vector<Entry>::const_iterator LowerBound(double x) const;
  std::vector<Entry> sorted_;
};

// Per-camera owner of each centroid of one frame: -1 when unused, otherwise
// the index of the 3-D point that took it. [camera][centroid]. (The skeleton
// inventory marks centroids a ray took, kMonocularOwner, and those of static
// reflections, kReflectionOwner, once reconstruction is done.)
using CentroidOwners = std::vector<std::vector<int>>;

// Owner value of a centroid on a static reflection (StaticReflections) that
// no point of three or more cameras took: no two-camera point, no ray.
inline constexpr int kReflectionOwner = -3;

// The centroids of one frame prepared once for reconstruction and tracking:
// distorted pixels as reported, their undistorted normalised coordinates
// (x/z, y/z in the camera frame) and a pixel index per camera.
struct FrameObservations {
  int frame = -1;
  std::vector<std::vector<Eigen::Vector2d>> pixels;      // [camera][i], px
  std::vector<std::vector<Eigen::Vector2d>> normalized;  // [camera][i], unitless
  std::vector<PointIndex2d> pixel_index;                 // [camera]

  int NumCameras() const { return static_cast<int>(pixels.size()); }
  int NumCentroids(int camera) const { return static_cast<int>(pixels[camera].size()); }
  int TotalCentroids() const;
  // All centroids free (-1).
  CentroidOwners EmptyOwners() const;
};

// Undistorts and indexes the centroids of one frame (capture.frames[f]).
FrameObservations MakeFrameObservations(const std::vector<Camera>& cameras,
                                        const std::vector<CameraCentroids>& frame,
                                        int frame_index);

}  // namespace skeltrack
