#include "core/reconstruction/floor.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace skeltrack {

std::optional<Eigen::Vector3d> WorldUpFromCameras(const std::vector<Camera>& cameras) {
  if (cameras.empty()) return std::nullopt;
  Eigen::Vector3d image_up = Eigen::Vector3d::Zero();
  for (const Camera& camera : cameras)
    image_up += camera.cam_from_world_rotation.transpose() * Eigen::Vector3d(0, -1, 0);
  if (image_up.norm() < 1e-9) return std::nullopt;
  image_up.normalize();
  int axis = 0;
  image_up.cwiseAbs().maxCoeff(&axis);
  if (std::abs(image_up[axis]) < std::cos(30.0 * M_PI / 180.0)) return std::nullopt;
  return Eigen::Vector3d::Unit(axis) * (image_up[axis] > 0.0 ? 1.0 : -1.0);
}

FloorLearner::FloorLearner(const Eigen::Vector3d& up) : up_(up.normalized()) {
  across_a_ = up_.unitOrthogonal();
  across_b_ = up_.cross(across_a_);
}

void FloorLearner::Observe(const std::vector<ReconstructedPoint>& points) {
  if (floor_) return;
  constexpr double kAcrossMm = 8.0;
  constexpr double kMinGapMm = 20.0, kMaxGapMm = 600.0;
  constexpr int kMinPairs = 40;
  constexpr double kWindowMm = 5.0;
  constexpr double kMinSpreadMm = 300.0;
  std::vector<Seen> seen;
  seen.reserve(points.size());
  for (const ReconstructedPoint& p : points) {
    if (p.NumCameras() < 2) continue;
    const Eigen::Vector3d& x = p.position_in_world_mm;
    seen.push_back({x.dot(up_), Eigen::Vector2d(x.dot(across_a_), x.dot(across_b_))});
  }
  std::sort(seen.begin(), seen.end(),
            [](const Seen& a, const Seen& b) { return a.across.x() < b.across.x(); });
  constexpr size_t kRecentFrames = 60;
  if (recent_.size() < kRecentFrames) {
    recent_.push_back(seen);
  } else {
    recent_[next_recent_] = seen;
    next_recent_ = (next_recent_ + 1) % kRecentFrames;
  }
  bool added = false;
  for (size_t i = 0; i < seen.size(); ++i) {
    for (size_t j = i + 1; j < seen.size(); ++j) {
      if (seen[j].across.x() - seen[i].across.x() > kAcrossMm) break;
      if ((seen[j].across - seen[i].across).norm() > kAcrossMm) continue;
      const double gap = std::abs(seen[j].height - seen[i].height);
      if (gap < kMinGapMm || gap > kMaxGapMm) continue;
      const Seen& low = seen[i].height < seen[j].height ? seen[i] : seen[j];
      const double middle = 0.5 * (seen[i].height + seen[j].height);
      const long long key = static_cast<long long>(std::floor(middle / kBinMm));
      auto it = std::lower_bound(
          bins_.begin(), bins_.end(), key,
          [](const std::pair<long long, Bin>& b, long long k) { return b.first < k; });
      if (it == bins_.end() || it->first != key) it = bins_.insert(it, {key, Bin{}});
      Bin& bin = it->second;
      ++bin.count;
      bin.sum_mm += middle;
      bin.low = bin.low.cwiseMin(low.across);
      bin.high = bin.high.cwiseMax(low.across);
      ++pairs_;
      added = true;
    }
  }
  if (!added || pairs_ < kMinPairs) return;
  // The densest window of 2 x kWindowMm.
  const long long half = static_cast<long long>(std::ceil(kWindowMm / kBinMm));
  int best = 0;
  size_t best_first = 0, best_last = 0;
  size_t first = 0;
  int count = 0;
  for (size_t last = 0; last < bins_.size(); ++last) {
    count += bins_[last].second.count;
    while (bins_[last].first - bins_[first].first > 2 * half) {
      count -= bins_[first].second.count;
      ++first;
    }
    if (count > best) {
      best = count;
      best_first = first;
      best_last = last;
    }
  }
  if (best < kMinPairs || 2 * best < pairs_) return;
  Eigen::Vector2d low = Eigen::Vector2d::Constant(1e300);
  Eigen::Vector2d high = Eigen::Vector2d::Constant(-1e300);
  double sum = 0.0;
  for (size_t k = best_first; k <= best_last; ++k) {
    const Bin& bin = bins_[k].second;
    low = low.cwiseMin(bin.low);
    high = high.cwiseMax(bin.high);
    sum += bin.sum_mm;
  }
  if ((high - low).norm() < kMinSpreadMm) return;
  if (!MirrorsWhatIsBelow(sum / best)) return;
  floor_ = FloorPlane{up_, sum / best};
}

bool FloorLearner::MirrorsWhatIsBelow(double height) const {
  constexpr double kBelowMm = 10.0, kAcrossMm = 8.0, kMiddleMm = 5.0;
  constexpr int kMinBelow = 40;
  int below = 0, mirrored = 0;
  for (const std::vector<Seen>& frame : recent_) {
    for (const Seen& low : frame) {
      if (low.height > height - kBelowMm) continue;
      ++below;
      for (const Seen& high : frame) {
        if (high.height <= height) continue;
        if ((high.across - low.across).norm() > kAcrossMm) continue;
        if (std::abs(0.5 * (high.height + low.height) - height) > kMiddleMm) continue;
        ++mirrored;
        break;
      }
    }
  }
  return below >= kMinBelow && 5 * mirrored >= 4 * below;
}

}  // namespace skeltrack
