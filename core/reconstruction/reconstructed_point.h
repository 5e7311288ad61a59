#pragma once

#include <Eigen/Core>
#include <limits>
#include <string_view>
#include <vector>

#include "core/util/small_vector.h"

namespace skeltrack {

// One 2-D centroid of one frame: camera index and index in that camera's list.
struct CentroidRef {
  int camera = -1;
  int index = -1;
  friend bool operator==(const CentroidRef&, const CentroidRef&) = default;
};

// Centroids kept inline in a CentroidList; a rig with more cameras than this
// spills a point's list to the heap.
constexpr size_t kInlineCentroids = 16;
// The centroids of one 3-D point (at most one per camera): a std::vector-like
// list without a heap allocation for up to kInlineCentroids cameras (points
// are built and dropped many times per frame).
using CentroidList = SmallVector<CentroidRef, kInlineCentroids>;

// Which reconstruction step produced a 3-D point (Herda et al. 2.2).
enum class PointOrigin {
  kTrinocular,  // stereo match confirmed by re-projection onto >= 1 more camera
  kBinocular,   // stereo match seen by two cameras only (fallback, to confirm)
  kTracked,     // built directly from 2-D links or the 3-D tracking prediction
};
std::string_view ToString(PointOrigin origin);

// A reconstructed 3-D point in world coordinates (mm) with its provenance:
// the centroids that made it (at most one per camera, sorted by camera) and
// its mean reprojection residual over those cameras (px, distorted image).
struct ReconstructedPoint {
  Eigen::Vector3d position_in_world_mm = Eigen::Vector3d::Zero();
  CentroidList centroids;
  double residual_px = std::numeric_limits<double>::quiet_NaN();
  PointOrigin origin = PointOrigin::kTrinocular;

  int NumCameras() const { return static_cast<int>(centroids.size()); }
};

}  // namespace skeltrack
