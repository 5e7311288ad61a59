#include "core/geometry/epipolar.h"

#include <Eigen/Geometry>
#include <cmath>

namespace skeltrack {
namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d skew;
  skew << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return skew;
}

}  // namespace

Eigen::Matrix3d FundamentalMatrix(const Camera& camera_a, const Camera& camera_b) {
  const Eigen::Matrix3d b_from_a_rotation =
      camera_b.cam_from_world_rotation * camera_a.cam_from_world_rotation.transpose();
  const Eigen::Vector3d b_from_a_translation =
      camera_b.cam_from_world_translation_mm -
      b_from_a_rotation * camera_a.cam_from_world_translation_mm;
  const Eigen::Matrix3d essential = Skew(b_from_a_translation) * b_from_a_rotation;
  const Eigen::Matrix3d fundamental =
      camera_b.K.inverse().transpose() * essential * camera_a.K.inverse();
  const double norm = fundamental.norm();
  return norm > 0.0 ? Eigen::Matrix3d(fundamental / norm) : fundamental;
}

Eigen::Vector3d EpipolarLine(const Eigen::Matrix3d& fundamental_b_from_a,
                             const Eigen::Vector2d& undistorted_px_a) {
  const Eigen::Vector3d line = fundamental_b_from_a * undistorted_px_a.homogeneous();
  const double norm = line.head<2>().norm();
  // At the epipole the line is undefined (F x = 0); a zero line then gives
  // distance 0 to every point, i.e. no constraint.
  if (!(norm > 0.0)) return Eigen::Vector3d::Zero();
  return line / norm;
}

Eigen::Vector3d EpipolarLineOfPixel(const Camera& camera_a,
                                    const Eigen::Matrix3d& fundamental_b_from_a,
                                    const Eigen::Vector2d& pixel_a) {
  return EpipolarLine(fundamental_b_from_a, camera_a.UndistortPixel(pixel_a));
}

double PointLineDistancePx(const Eigen::Vector3d& line, const Eigen::Vector2d& point_px) {
  return std::abs(line.dot(point_px.homogeneous()));
}

double EpipolarDistancePx(const Eigen::Matrix3d& fundamental_b_from_a,
                          const Eigen::Vector2d& undistorted_px_a,
                          const Eigen::Vector2d& undistorted_px_b) {
  return PointLineDistancePx(EpipolarLine(fundamental_b_from_a, undistorted_px_a),
                             undistorted_px_b);
}

double SymmetricEpipolarDistancePx(const Eigen::Matrix3d& fundamental_b_from_a,
                                   const Eigen::Vector2d& undistorted_px_a,
                                   const Eigen::Vector2d& undistorted_px_b) {
  // The line of b in image a uses F^T (HZ 9.2.3).
  return 0.5 *
         (EpipolarDistancePx(fundamental_b_from_a, undistorted_px_a, undistorted_px_b) +
          EpipolarDistancePx(fundamental_b_from_a.transpose(), undistorted_px_b,
                             undistorted_px_a));
}

}  // namespace skeltrack
