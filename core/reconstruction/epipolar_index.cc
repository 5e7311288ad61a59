#include "core/reconstruction/epipolar_index.h"

#include <algorithm>
#include <cmath>

namespace skeltrack {
namespace {

constexpr double kPi = 3.14159265358979323846;
// An epipole farther than this (normalised units, i.e. focal lengths) from
// the principal point is treated as at infinity: the lines are parallel.
constexpr double kFarEpipole = 1e8;
// Points closer to the epipole than this many bands are tested directly.
constexpr double kNearEpipoleBands = 20.0;

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

double AngleModPi(double y, double x) {
  double angle = std::atan2(y, x);
  if (angle < 0.0) angle += kPi;
  if (angle >= kPi) angle -= kPi;
  return angle;
}

}  // namespace

CameraPairGeometry CameraPairGeometry::Make(const Camera& a, const Camera& b, int index_a,
                                            int index_b, double band_px) {
  CameraPairGeometry pair;
  pair.camera_a = index_a;
  pair.camera_b = index_b;
  const Eigen::Matrix3d b_from_a_rotation =
      b.cam_from_world_rotation * a.cam_from_world_rotation.transpose();
  const Eigen::Vector3d b_from_a_translation =
      b.cam_from_world_translation_mm -
      b_from_a_rotation * a.cam_from_world_translation_mm;
  pair.essential_b_from_a = Skew(b_from_a_translation) * b_from_a_rotation;
  pair.epipole_in_b = b_from_a_translation;
  const double focal_px = 0.5 * (b.K(0, 0) + b.K(1, 1));
  pair.band_normalized = band_px / focal_px;
  return pair;
}

double DistanceToLine(const Eigen::Vector3d& line, const Eigen::Vector2d& point) {
  const double norm = std::hypot(line.x(), line.y());
  if (norm == 0.0) return std::numeric_limits<double>::infinity();
  return std::abs(line.x() * point.x() + line.y() * point.y() + line.z()) / norm;
}

EpipolarIndex::EpipolarIndex(const CameraPairGeometry& pair,
                             const std::vector<Eigen::Vector2d>& normalized_b,
                             const std::vector<bool>& include)
    : pair_(&pair), points_(&normalized_b) {
  const Eigen::Vector3d& e = pair.epipole_in_b;
  const double band = pair.band_normalized;
  parallel_ = !(std::abs(e.z()) * kFarEpipole > e.head<2>().norm());
  if (parallel_) {
    direction_ = e.head<2>().normalized();
    window_ = band;
  } else {
    epipole_ = e.head<2>() / e.z();
  }
  std::vector<int> indices;
  for (int i = 0; i < static_cast<int>(normalized_b.size()); ++i) {
    if (include.empty() || include[i]) indices.push_back(i);
  }
  if (parallel_) {
    for (int i : indices) {
      const Eigen::Vector2d& p = normalized_b[i];
      keyed_.push_back({direction_.x() * p.y() - direction_.y() * p.x(), i});
    }
  } else {
    // The window must hold every point whose distance to the query line is
    // within the band: r |sin(dtheta)| <= band, so dtheta <= asin(band / r)
    // with r the smallest distance from the epipole of a keyed point.
    double min_far_radius = std::numeric_limits<double>::infinity();
    const double near_radius = kNearEpipoleBands * band;
    for (int i : indices) {
      const double r = (normalized_b[i] - epipole_).norm();
      if (r < near_radius) {
        near_.push_back(i);
      } else {
        min_far_radius = std::min(min_far_radius, r);
        const Eigen::Vector2d d = normalized_b[i] - epipole_;
        keyed_.push_back({AngleModPi(d.y(), d.x()), i});
      }
    }
    // Margin of a few 1e-12 rad for the rounding of atan2.
    window_ =
        keyed_.empty() ? 0.0 : std::asin(std::min(1.0, band / min_far_radius)) + 1e-12;
  }
  std::sort(keyed_.begin(), keyed_.end(),
            [](const Entry& x, const Entry& y) { return x.key < y.key; });
}

double EpipolarIndex::KeyOfLine(const Eigen::Vector3d& line) const {
  if (parallel_) {
    // Any point of the line: the foot of the perpendicular from the origin.
    const double n_sq = line.x() * line.x() + line.y() * line.y();
    const Eigen::Vector2d foot = -line.z() / n_sq * Eigen::Vector2d(line.x(), line.y());
    return direction_.x() * foot.y() - direction_.y() * foot.x();
  }
  // The line's direction (perpendicular to its normal).
  return AngleModPi(-line.x(), line.y());
}

}  // namespace skeltrack
