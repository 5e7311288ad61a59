#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "core/geometry/camera.h"
#include "core/reconstruction/reconstructed_point.h"

namespace skeltrack {

// A lab's floor: the world plane up . x = height_mm (up a unit vector).
struct FloorPlane {
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  double height_mm = 0.0;

  // A marker's centre is its radius (7 mm or more) above the floor: a point a
  // camera's ray gives (its depth along the ray a placement's) lower than
  // this above it is a mirror image's.
  static constexpr double kMinMarkerHeightMm = 3.0;

  double HeightOf(const Eigen::Vector3d& p) const { return p.dot(up) - height_mm; }
  Eigen::Vector3d Mirror(const Eigen::Vector3d& p) const {
    return p - 2.0 * HeightOf(p) * up;
  }
  bool TooLowForAMarker(const Eigen::Vector3d& p) const {
    return HeightOf(p) < kMinMarkerHeightMm;
  }
};

// The world's up direction as the rig has it: the world axis (+-x, +-y or
// +-z) the cameras' image "up" directions agree on (their mean within 30 deg
// of it; Vicon and Qualisys worlds are z up, OptiTrack's y up). nullopt when
// they do not agree.
std::optional<Eigen::Vector3d> WorldUpFromCameras(const std::vector<Camera>& cameras);

// Beyond the paper: a shiny floor mirrors the markers near it, and each
// mirror image triangulates consistently, below the floor. FloorLearner finds
// such a floor from the frames' points: a point straight below another (their
// offset across `up` under 8 mm, 20-600 mm apart along it) is a mirror pair
// whose midpoint lies on the floor; vertical pairs of markers (a knee over an
// ankle) scatter their midpoints, mirror pairs pile theirs up at one height.
// The floor is that height once at least 40 pairs lie within 5 mm of it, they
// are at least half of all the pairs seen, their points spread over 300 mm or
// more across `up` (feet walking, not two fixed spots one above the other),
// and in the last 60 frames at least 80 % of the points more than 10 mm
// below it (40 or more) are mirror images of a point above it (a knee held
// over an ankle through a stance pairs up too, but the feet's markers below
// that "floor" have no mirror).
class FloorLearner {
 public:
  explicit FloorLearner(const Eigen::Vector3d& up);

  // The points of one frame (those of two or more cameras count).
  void Observe(const std::vector<ReconstructedPoint>& points);
  // The floor, once found (it is then kept).
  const std::optional<FloorPlane>& Floor() const { return floor_; }
  int Pairs() const { return pairs_; }

 private:
  static constexpr double kBinMm = 2.0;
  Eigen::Vector3d up_;
  Eigen::Vector3d across_a_, across_b_;
  // Midpoint heights binned (kBinMm), with the across-up positions of the
  // pairs' lower points per bin: bounds for the spread.
  struct Bin {
    int count = 0;
    double sum_mm = 0.0;  // of the midpoint heights
    Eigen::Vector2d low = Eigen::Vector2d::Constant(1e300);
    Eigen::Vector2d high = Eigen::Vector2d::Constant(-1e300);
  };
  std::vector<std::pair<long long, Bin>> bins_;  // sorted by key
  // The last frames' points: height along up, position across it.
  struct Seen {
    double height;
    Eigen::Vector2d across;
  };
  std::vector<std::vector<Seen>> recent_;
  size_t next_recent_ = 0;
  // Whether a floor at `height` mirrors most of the recent points below it.
  bool MirrorsWhatIsBelow(double height) const;
  int pairs_ = 0;
  std::optional<FloorPlane> floor_;
};

}  // namespace skeltrack
