#pragma once

#include <Eigen/Core>

#include "core/geometry/camera.h"

namespace skeltrack {

// Fundamental matrix F_b_from_a between two calibrated cameras, on UNDISTORTED
// pixels (Camera::UndistortPixel): x_b^T F x_a = 0 for the images x_a, x_b of
// one world point, and l_b = F x_a is the epipolar line of x_a in image b.
// F = K_b^-T [t]x R K_a^-1 with (R, t) = b_from_a (HZ 9.2.2, 9.6). Normalised
// to unit Frobenius norm.
Eigen::Matrix3d FundamentalMatrix(const Camera& camera_a, const Camera& camera_b);

// The epipolar line in image b of the undistorted pixel `undistorted_px_a` of
// image a: (a, b, c) with a x + b y + c = 0 and a^2 + b^2 = 1, so that
// a x + b y + c is the signed distance in px. HZ 9.2.
Eigen::Vector3d EpipolarLine(const Eigen::Matrix3d& fundamental_b_from_a,
                             const Eigen::Vector2d& undistorted_px_a);

// Same, from a DISTORTED pixel of camera a (undistorts it first).
Eigen::Vector3d EpipolarLineOfPixel(const Camera& camera_a,
                                    const Eigen::Matrix3d& fundamental_b_from_a,
                                    const Eigen::Vector2d& pixel_a);

// Unsigned distance, px, of a point from a line normalised as EpipolarLine returns.
double PointLineDistancePx(const Eigen::Vector3d& line, const Eigen::Vector2d& point_px);

// Distance, px, in image b from undistorted pixel b to the epipolar line of
// undistorted pixel a (both undistorted). HZ 11.4.3 (one-sided).
double EpipolarDistancePx(const Eigen::Matrix3d& fundamental_b_from_a,
                          const Eigen::Vector2d& undistorted_px_a,
                          const Eigen::Vector2d& undistorted_px_b);

// Mean of the two one-sided distances (in image b to the line of a, in image
// a to the line of b), px: the symmetric epipolar distance (HZ 11.4.3).
double SymmetricEpipolarDistancePx(const Eigen::Matrix3d& fundamental_b_from_a,
                                   const Eigen::Vector2d& undistorted_px_a,
                                   const Eigen::Vector2d& undistorted_px_b);

}  // namespace skeltrack
