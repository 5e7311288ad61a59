#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <limits>
#include <vector>

#include "core/geometry/camera.h"

namespace skeltrack {

// The relative geometry of an ordered camera pair (a, b) in normalised,
// undistorted coordinates: the essential matrix E_ba with x_b^T E_ba x_a = 0
// and the epipole in b (the image of a's centre). HZ 9.6.
struct CameraPairGeometry {
  int camera_a = -1;
  int camera_b = -1;
  Eigen::Matrix3d essential_b_from_a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d epipole_in_b = Eigen::Vector3d::Zero();  // homogeneous, normalised
  double band_normalized = 0.0;  // epipolar band in b's normalised units

  // Computes E and the epipole; `band_px` is converted with b's focal length.
  static CameraPairGeometry Make(const Camera& a, const Camera& b, int index_a,
                                 int index_b, double band_px);
  // The epipolar line in b of a normalised point of a (l, with l . x_b = 0).
  Eigen::Vector3d LineInB(const Eigen::Vector2d& normalized_a) const {
    return essential_b_from_a * Eigen::Vector3d(normalized_a.x(), normalized_a.y(), 1.0);
  }
};

// Distance (normalised units) of a point of b from an epipolar line in b.
double DistanceToLine(const Eigen::Vector3d& line, const Eigen::Vector2d& point);

// The centroids of camera b bucketed along the pencil of epipolar lines of a
// camera pair: every epipolar line passes through the epipole, so each point
// is keyed by the angle of the line through it (mod pi) and a query scans
// only the angular window the band allows. Points near the epipole, where an
// angle says little, are tested exhaustively; an epipole at infinity keys by
// the perpendicular offset instead. Cost per query: O(log n + k).
class EpipolarIndex {
 public:
  EpipolarIndex() = default;
  // `normalized_b`: the centroids of b (normalised); only those with
  // include[i] (or all, when include is empty) are indexed.
  EpipolarIndex(const CameraPairGeometry& pair,
                const std::vector<Eigen::Vector2d>& normalized_b,
                const std::vector<bool>& include = {});

  // Calls visit(index in b) for each indexed point of b within the band of
  // the epipolar line of normalised point `normalized_a` of camera a.
  template <typename Visit>
  void ForEachInBand(const Eigen::Vector2d& normalized_a, Visit&& visit) const;

  int Size() const { return static_cast<int>(keyed_.size() + near_.size()); }

 private:
  struct Entry {
    double key;
    int index;
  };
  double KeyOfLine(const Eigen::Vector3d& line) const;

  const CameraPairGeometry* pair_ = nullptr;
  const std::vector<Eigen::Vector2d>* points_ = nullptr;
  bool parallel_ = false;                                 // epipole at infinity
  Eigen::Vector2d epipole_ = Eigen::Vector2d::Zero();     // finite epipole
  Eigen::Vector2d direction_ = Eigen::Vector2d::UnitX();  // parallel lines
  double window_ = 0.0;                                   // half-width of the key window
  std::vector<Entry> keyed_;                              // sorted by key
  std::vector<int> near_;  // close to the epipole: tested directly
};

template <typename Visit>
void EpipolarIndex::ForEachInBand(const Eigen::Vector2d& normalized_a,
                                  Visit&& visit) const {
  const Eigen::Vector3d line = pair_->LineInB(normalized_a);
  const double band = pair_->band_normalized;
  auto test = [&](int index) {
    if (DistanceToLine(line, (*points_)[index]) <= band) visit(index);
  };
  for (int index : near_) test(index);
  if (keyed_.empty()) return;
  const double key = KeyOfLine(line);
  auto scan = [&](double lo, double hi) {
    auto it = std::lower_bound(keyed_.begin(), keyed_.end(), lo,
                               [](const Entry& e, double v) { return e.key < v; });
    for (; it != keyed_.end() && it->key <= hi; ++it) test(it->index);
  };
  if (parallel_) {
    scan(key - window_, key + window_);
    return;
  }
  // Angles live on [0, pi): the window may wrap around.
  constexpr double kPi = 3.14159265358979323846;
  const double lo = key - window_, hi = key + window_;
  if (lo < 0.0) {
    scan(0.0, hi);
    scan(lo + kPi, kPi);
  } else if (hi >= kPi) {
    scan(lo, kPi);
    scan(0.0, hi - kPi);
  } else {
    scan(lo, hi);
  }
}

}  // namespace skeltrack
