#include "core/identification/visibility.h"

#include <glog/logging.h>

#include <cmath>

namespace skeltrack {

std::string VisibilityOptions::Check() const { return Registry().Check(*this); }

const OptionRegistry<VisibilityOptions>& VisibilityOptions::Registry() {
  using O = VisibilityOptions;
  static const OptionRegistry<O> registry{{
      {"visibility", "Test candidate points for visibility and occlusion by the body", "",
       &O::enabled, 0.0, 1.0},
      {"max-view-angle",
       "Largest angle between a marker's normal and its line of sight to a camera that "
       "still sees it",
       "deg", &O::max_view_angle_deg, 1.0, 180.0},
      {"occlusion-clearance",
       "Length of the line from a marker to a camera skipped by the occlusion test", "mm",
       &O::occlusion_clearance_mm, 0.0, 500.0},
      {"occlusion", "Test the line from a marker to each camera against the body solids",
       "", &O::occlusion, 0.0, 1.0},
      {"visibility-association",
       "A point is tested as the expected marker nearest to it within this distance",
       "mm", &O::association_radius_mm, 0.1, 1000.0},
  }};
  return registry;
}

VisibilityStats& VisibilityStats::operator+=(const VisibilityStats& o) {
  points_tested += o.points_tested;
  points_untested += o.points_untested;
  points_accepted += o.points_accepted;
  points_replaced += o.points_replaced;
  points_rejected += o.points_rejected;
  views_tested += o.views_tested;
  views_accepted += o.views_accepted;
  views_rejected_visibility += o.views_rejected_visibility;
  views_rejected_occlusion += o.views_rejected_occlusion;
  return *this;
}

VisibilityTester::VisibilityTester(const std::vector<Camera>& cameras,
                                   const VisibilityOptions& options)
    : options_(options) {
  const std::string problem = options_.Check();
  CHECK(problem.empty()) << problem;
  for (const Camera& camera : cameras) {
    camera_centers_in_world_mm_.push_back(camera.CenterInWorld());
  }
  min_cos_ = std::cos(options_.max_view_angle_deg * M_PI / 180.0);
}

bool VisibilityTester::FacesCamera(const Eigen::Vector3d& marker_in_world_mm,
                                   const Eigen::Vector3d& normal_in_world,
                                   int camera) const {
  const Eigen::Vector3d sight = camera_centers_in_world_mm_[camera] - marker_in_world_mm;
  const double length = sight.norm();
  if (length <= 0.0) return false;
  return normal_in_world.dot(sight) >= min_cos_ * length * normal_in_world.norm();
}

bool VisibilityTester::Occluded(const Eigen::Vector3d& marker_in_world_mm, int camera,
                                int own_segment, int own_joint,
                                const OcclusionQuery& occlusion) const {
  if (!options_.occlusion || !occlusion) return false;
  const Eigen::Vector3d& center = camera_centers_in_world_mm_[camera];
  const Eigen::Vector3d sight = center - marker_in_world_mm;
  const double length = sight.norm();
  if (length <= options_.occlusion_clearance_mm) return false;
  const Eigen::Vector3d from =
      marker_in_world_mm + sight * (options_.occlusion_clearance_mm / length);
  return occlusion(from, center, own_segment, own_joint);
}

int VisibilityTester::Associate(const Eigen::Vector3d& point_in_world_mm,
                                const std::vector<ExpectedMarker>& expected) const {
  int best = -1;
  double best_sq = options_.association_radius_mm * options_.association_radius_mm;
  for (size_t k = 0; k < expected.size(); ++k) {
    const double d_sq =
        (expected[k].position_in_world_mm - point_in_world_mm).squaredNorm();
    if (d_sq <= best_sq) {
      best = static_cast<int>(k);
      best_sq = d_sq;
    }
  }
  return best;
}

VisibilityStats VisibilityTester::FilterPoints(
    const Reconstructor& reconstructor, const FrameObservations& obs,
    const std::vector<ExpectedMarker>& expected, const OcclusionQuery& occlusion,
    std::vector<ReconstructedPoint>* points, CentroidOwners* owners,
    std::vector<int>* old_to_new) const {
  VisibilityStats stats;
  if (old_to_new != nullptr) {
    old_to_new->resize(points->size());
    for (size_t i = 0; i < points->size(); ++i) (*old_to_new)[i] = static_cast<int>(i);
  }
  if (!options_.enabled || expected.empty()) {
    stats.points_untested = static_cast<int>(points->size());
    return stats;
  }
  std::vector<ReconstructedPoint> kept;
  kept.reserve(points->size());
  CentroidList passing;
  for (size_t old = 0; old < points->size(); ++old) {
    ReconstructedPoint& point = (*points)[old];
    if (old_to_new != nullptr) (*old_to_new)[old] = static_cast<int>(kept.size());
    const int k = Associate(point.position_in_world_mm, expected);
    if (k < 0) {
      ++stats.points_untested;
      kept.push_back(std::move(point));
      continue;
    }
    ++stats.points_tested;
    const ExpectedMarker& marker = expected[k];
    bool replaced = false;
    bool rejected = false;
    // Each round drops at least one view, so this ends within NumCameras rounds.
    while (true) {
      passing.clear();
      for (const CentroidRef& ref : point.centroids) {
        ++stats.views_tested;
        if (!FacesCamera(point.position_in_world_mm, marker.normal_in_world,
                         ref.camera)) {
          ++stats.views_rejected_visibility;
        } else if (Occluded(point.position_in_world_mm, ref.camera, marker.segment,
                            marker.joint, occlusion)) {
          ++stats.views_rejected_occlusion;
        } else {
          ++stats.views_accepted;
          passing.push_back(ref);
        }
      }
      if (passing.size() == point.centroids.size()) break;
      if (passing.size() < 2) {
        rejected = true;
        break;
      }
      std::optional<ReconstructedPoint> rebuilt = reconstructor.Triangulate(obs, passing);
      if (!rebuilt ||
          !(rebuilt->residual_px <= reconstructor.ResidualLimitPx(rebuilt->centroids))) {
        rejected = true;
        break;
      }
      rebuilt->origin =
          rebuilt->NumCameras() >= 3 ? PointOrigin::kTrinocular : PointOrigin::kBinocular;
      if (point.origin == PointOrigin::kTracked) rebuilt->origin = PointOrigin::kTracked;
      point = std::move(*rebuilt);
      replaced = true;
    }
    if (rejected) {
      ++stats.points_rejected;
      if (old_to_new != nullptr) (*old_to_new)[old] = -1;
      continue;
    }
    if (replaced) {
      ++stats.points_replaced;
    } else {
      ++stats.points_accepted;
    }
    kept.push_back(std::move(point));
  }
  *points = std::move(kept);
  for (auto& camera_owners : *owners) {
    for (int& owner : camera_owners) {
      if (owner >= 0) owner = -1;
    }
  }
  for (size_t i = 0; i < points->size(); ++i) {
    for (const CentroidRef& ref : (*points)[i].centroids) {
      (*owners)[ref.camera][ref.index] = static_cast<int>(i);
    }
  }
  return stats;
}

}  // namespace skeltrack
