#pragma once

#include <Eigen/Core>
#include <limits>
#include <string_view>
#include <vector>

namespace skeltrack {

// One 2-D centroid of one frame: camera index and index in that camera's list.
struct CentroidRef {
  int camera = -1;
  int index = -1;
  friend bool operator==(const CentroidRef&, const CentroidRef&) = default;
};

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
  std::vector<CentroidRef> centroids;
  double residual_px = std::numeric_limits<double>::quiet_NaN();
  PointOrigin origin = PointOrigin::kTrinocular;

  int NumCameras() const { return static_cast<int>(centroids.size()); }
};

}  // namespace skeltrack
