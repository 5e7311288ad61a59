#include "core/geometry/camera.h"

#include <glog/logging.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>

namespace skeltrack {
namespace {

// cv::undistortPoints runs a fixed number of fixed-point iterations (5 by
// default), which leaves errors of a few 1e-3 px for strong lenses. We run the
// same iteration to convergence and polish with Newton steps, so the result is
// the exact inverse of Distort where cv::undistortPoints is only close to it.
// The fixed-point iteration converges linearly, Newton quadratically once
// close: the first hands over to the second at kNewtonFromTolerance.
constexpr int kMaxFixedPointIterations = 20;
constexpr double kNewtonFromTolerance = 1e-3;  // in normalised coordinates
constexpr int kMaxNewtonIterations = 10;
constexpr double kUndistortTolerance = 1e-14;  // in normalised coordinates

}  // namespace

Eigen::Vector3d Camera::CenterInWorld() const {
  return -cam_from_world_rotation.transpose() * cam_from_world_translation_mm;
}

Camera TurnedAndMoved(const Camera& camera, const Eigen::Matrix3d& turn,
                      const Eigen::Vector3d& shift_in_world_mm) {
  Camera out = camera;
  const Eigen::Vector3d centre = camera.CenterInWorld() + shift_in_world_mm;
  out.cam_from_world_rotation = turn * camera.cam_from_world_rotation;
  out.cam_from_world_translation_mm = -out.cam_from_world_rotation * centre;
  return out;
}

Eigen::Vector3d Camera::WorldToCamera(const Eigen::Vector3d& point_in_world) const {
  return cam_from_world_rotation * point_in_world + cam_from_world_translation_mm;
}

std::optional<Eigen::Vector2d> Camera::Project(
    const Eigen::Vector3d& point_in_world) const {
  const Eigen::Vector3d point_in_cam = WorldToCamera(point_in_world);
  if (!(point_in_cam.z() > 0.0)) return std::nullopt;
  const Eigen::Vector2d normalized = point_in_cam.head<2>() / point_in_cam.z();
  return NormalizedToPixel(Distort(normalized));
}

bool Camera::InImage(const Eigen::Vector2d& pixel, double margin_px) const {
  // Pixel centres run 0 .. width-1; the image covers [-0.5, width - 0.5].
  return pixel.x() >= -0.5 + margin_px && pixel.y() >= -0.5 + margin_px &&
         pixel.x() <= width_px - 0.5 - margin_px &&
         pixel.y() <= height_px - 0.5 - margin_px;
}

Eigen::Vector2d Camera::Distort(const Eigen::Vector2d& normalized) const {
  const double k1 = distortion[0], k2 = distortion[1], p1 = distortion[2],
               p2 = distortion[3], k3 = distortion[4];
  const double x = normalized.x(), y = normalized.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
          y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y};
}

Eigen::Matrix2d Camera::DistortJacobian(const Eigen::Vector2d& normalized) const {
  const double k1 = distortion[0], k2 = distortion[1], p1 = distortion[2],
               p2 = distortion[3], k3 = distortion[4];
  const double x = normalized.x(), y = normalized.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double d_radial_d_r2 = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);
  Eigen::Matrix2d jacobian;
  jacobian(0, 0) = radial + x * d_radial_d_r2 * 2.0 * x + 2.0 * p1 * y + 6.0 * p2 * x;
  jacobian(0, 1) = x * d_radial_d_r2 * 2.0 * y + 2.0 * p1 * x + 2.0 * p2 * y;
  jacobian(1, 0) = y * d_radial_d_r2 * 2.0 * x + 2.0 * p1 * x + 2.0 * p2 * y;
  jacobian(1, 1) = radial + y * d_radial_d_r2 * 2.0 * y + 6.0 * p1 * y + 2.0 * p2 * x;
  return jacobian;
}

Eigen::Vector2d Camera::Undistort(const Eigen::Vector2d& distorted_normalized) const {
  if (!HasDistortion()) return distorted_normalized;
  const double k1 = distortion[0], k2 = distortion[1], p1 = distortion[2],
               p2 = distortion[3], k3 = distortion[4];
  // The iteration of cv::undistortPoints (cvUndistortPointsInternal), robust
  // far from the centre, until Newton's quadratic convergence takes over.
  Eigen::Vector2d point = distorted_normalized;
  for (int i = 0; i < kMaxFixedPointIterations; ++i) {
    const double x = point.x(), y = point.y();
    const double r2 = x * x + y * y;
    const double icdist = 1.0 / (1.0 + r2 * (k1 + r2 * (k2 + r2 * k3)));
    if (!std::isfinite(icdist) || icdist < 0.0) break;
    const double delta_x = 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
    const double delta_y = p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
    const Eigen::Vector2d next((distorted_normalized.x() - delta_x) * icdist,
                               (distorted_normalized.y() - delta_y) * icdist);
    const double step = (next - point).squaredNorm();
    point = next;
    if (step < kNewtonFromTolerance * kNewtonFromTolerance) break;
  }
  // Newton polish; falls back to the fixed-point result if it does not help.
  Eigen::Vector2d residual = Distort(point) - distorted_normalized;
  for (int i = 0; i < kMaxNewtonIterations; ++i) {
    if (residual.squaredNorm() < kUndistortTolerance * kUndistortTolerance) break;
    const Eigen::Matrix2d jacobian = DistortJacobian(point);
    const double det = jacobian.determinant();
    if (std::abs(det) < 1e-12) break;
    const Eigen::Vector2d candidate = point - jacobian.inverse() * residual;
    const Eigen::Vector2d candidate_residual = Distort(candidate) - distorted_normalized;
    if (candidate_residual.squaredNorm() >= residual.squaredNorm()) break;
    point = candidate;
    residual = candidate_residual;
  }
  return point;
}

Eigen::Vector2d Camera::NormalizedToPixel(const Eigen::Vector2d& normalized) const {
  return {K(0, 0) * normalized.x() + K(0, 1) * normalized.y() + K(0, 2),
          K(1, 1) * normalized.y() + K(1, 2)};
}

Eigen::Vector2d Camera::PixelToNormalized(const Eigen::Vector2d& pixel) const {
  const double y = (pixel.y() - K(1, 2)) / K(1, 1);
  const double x = (pixel.x() - K(0, 2) - K(0, 1) * y) / K(0, 0);
  return Undistort(Eigen::Vector2d(x, y));
}

Eigen::Vector2d Camera::UndistortPixel(const Eigen::Vector2d& pixel) const {
  if (!HasDistortion()) return pixel;
  return NormalizedToPixel(PixelToNormalized(pixel));
}

Ray3 Camera::BackProject(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d normalized = PixelToNormalized(pixel);
  const Eigen::Vector3d direction_in_cam =
      Eigen::Vector3d(normalized.x(), normalized.y(), 1.0).normalized();
  Ray3 ray;
  ray.origin_in_world = CenterInWorld();
  ray.direction_in_world = cam_from_world_rotation.transpose() * direction_in_cam;
  return ray;
}

Eigen::Matrix<double, 3, 4> Camera::ProjectionMatrix() const {
  Eigen::Matrix<double, 3, 4> cam_from_world;
  cam_from_world << cam_from_world_rotation, cam_from_world_translation_mm;
  return K * cam_from_world;
}

bool Camera::HasDistortion() const {
  for (double coefficient : distortion) {
    if (coefficient != 0.0) return true;
  }
  return false;
}

bool Camera::ProjectWithJacobian(const Eigen::Vector3d& point_in_world,
                                 Eigen::Vector2d* pixel,
                                 Eigen::Matrix<double, 2, 3>* d_pixel_d_point) const {
  const Eigen::Vector3d point_in_cam = WorldToCamera(point_in_world);
  const double z = point_in_cam.z();
  if (!(z > 0.0)) return false;
  const double inv_z = 1.0 / z;
  const Eigen::Vector2d normalized = point_in_cam.head<2>() * inv_z;
  const Eigen::Vector2d distorted = Distort(normalized);
  *pixel = NormalizedToPixel(distorted);
  Eigen::Matrix2d d_pixel_d_distorted;
  d_pixel_d_distorted << K(0, 0), K(0, 1), 0.0, K(1, 1);
  Eigen::Matrix<double, 2, 3> d_normalized_d_cam;
  d_normalized_d_cam << inv_z, 0.0, -normalized.x() * inv_z, 0.0, inv_z,
      -normalized.y() * inv_z;
  *d_pixel_d_point = d_pixel_d_distorted * DistortJacobian(normalized) *
                     d_normalized_d_cam * cam_from_world_rotation;
  return true;
}

Eigen::Matrix3d RotationFromRodrigues(const Eigen::Vector3d& rodrigues_rad) {
  // cv::Rodrigues: R = cos(theta) I + (1 - cos(theta)) r r^T + sin(theta) [r]x.
  const double theta = rodrigues_rad.norm();
  if (theta < 1e-300) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(theta, rodrigues_rad / theta).toRotationMatrix();
}

Eigen::Vector3d RodriguesFromRotation(const Eigen::Matrix3d& rotation) {
  // As cv::Rodrigues, the input is first projected onto the nearest rotation
  // (SVD), so slightly non-orthonormal matrices from files are accepted.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(rotation,
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d orthonormal = svd.matrixU() * svd.matrixV().transpose();
  if (orthonormal.determinant() < 0.0) {
    Eigen::Matrix3d u = svd.matrixU();
    u.col(2) *= -1.0;
    orthonormal = u * svd.matrixV().transpose();
  }
  const Eigen::AngleAxisd angle_axis(Eigen::Quaterniond(orthonormal).normalized());
  // Eigen keeps the angle in [0, pi]; a zero angle may come with any axis.
  if (angle_axis.angle() == 0.0) return Eigen::Vector3d::Zero();
  return angle_axis.axis() * angle_axis.angle();
}

Camera CameraFromProjection(const Eigen::Matrix<double, 3, 4>& projection) {
  Eigen::Matrix<double, 3, 4> p = projection;
  Eigen::Matrix3d m = p.leftCols<3>();
  CHECK(std::isfinite(m.sum()) && std::isfinite(p.col(3).sum()))
      << "projection matrix has non-finite entries";
  // P is defined up to scale; a negative determinant means the overall sign
  // flipped, which would put the scene behind the camera (HZ 6.2.4).
  if (m.determinant() < 0.0) {
    p = -p;
    m = -m;
  }
  // RQ decomposition through QR of the row-reversed transpose:
  // (J M)^T = Q U  =>  M = (J U^T J) (J Q^T), J the exchange matrix.
  Eigen::Matrix3d exchange = Eigen::Matrix3d::Zero();
  exchange(0, 2) = exchange(1, 1) = exchange(2, 0) = 1.0;
  const Eigen::HouseholderQR<Eigen::Matrix3d> qr((exchange * m).transpose());
  const Eigen::Matrix3d q = qr.householderQ();
  const Eigen::Matrix3d u = qr.matrixQR().triangularView<Eigen::Upper>();
  Eigen::Matrix3d k = exchange * u.transpose() * exchange;
  Eigen::Matrix3d r = exchange * q.transpose();
  // Make the diagonal of K positive: K D, D R with D = D^-1 = diag(+-1).
  for (int i = 0; i < 3; ++i) {
    if (k(i, i) < 0.0) {
      k.col(i) *= -1.0;
      r.row(i) *= -1.0;
    }
  }
  Camera camera;
  const double scale = k(2, 2);
  CHECK(scale > 0.0) << "degenerate projection matrix";
  camera.cam_from_world_translation_mm = k.triangularView<Eigen::Upper>().solve(p.col(3));
  camera.K = k / scale;
  camera.K(1, 0) = camera.K(2, 0) = camera.K(2, 1) = 0.0;
  camera.K(2, 2) = 1.0;
  camera.cam_from_world_rotation = r;
  return camera;
}

}  // namespace skeltrack
