#include "core/calibration/rigid_transform.h"

#include <Eigen/SVD>
#include <cmath>

namespace skeltrack {

std::optional<Eigen::Isometry3d> FitRigidTransform(
    const std::vector<Eigen::Vector3d>& points_in_a,
    const std::vector<Eigen::Vector3d>& points_in_b, double* rms_residual_mm) {
  const size_t n = points_in_a.size();
  if (n < 3 || points_in_b.size() != n) return std::nullopt;
  Eigen::Vector3d centroid_a = Eigen::Vector3d::Zero();
  Eigen::Vector3d centroid_b = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    centroid_a += points_in_a[i];
    centroid_b += points_in_b[i];
  }
  centroid_a /= static_cast<double>(n);
  centroid_b /= static_cast<double>(n);
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    covariance +=
        (points_in_b[i] - centroid_b) * (points_in_a[i] - centroid_a).transpose();
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance,
                                        Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d singular = svd.singularValues();
  // Collinear (or coincident) points leave the rotation about their line free.
  if (singular(0) <= 0.0 || singular(1) < 1e-9 * singular(0)) return std::nullopt;
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) d(2, 2) = -1.0;
  const Eigen::Matrix3d rotation = svd.matrixU() * d * svd.matrixV().transpose();
  Eigen::Isometry3d b_from_a = Eigen::Isometry3d::Identity();
  b_from_a.linear() = rotation;
  b_from_a.translation() = centroid_b - rotation * centroid_a;
  if (rms_residual_mm != nullptr) {
    double sum_sq = 0.0;
    for (size_t i = 0; i < n; ++i) {
      sum_sq += (b_from_a * points_in_a[i] - points_in_b[i]).squaredNorm();
    }
    *rms_residual_mm = std::sqrt(sum_sq / static_cast<double>(n));
  }
  return b_from_a;
}

}  // namespace skeltrack
