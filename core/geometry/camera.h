#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>

namespace skeltrack {

// A ray in world coordinates: origin + s * direction, s >= 0, |direction| = 1.
struct Ray3 {
  Eigen::Vector3d origin_in_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction_in_world = Eigen::Vector3d::UnitZ();
};

// A calibrated pinhole camera with OpenCV's distortion model, as calibrated by
// anipose/OpenCV: x_cam = R * x_world + t, pixel = K * distort(x_cam / z_cam).
// World lengths in mm, image coordinates in px (OpenCV convention, distorted).
struct Camera {
  std::string name;
  int width_px = 0;
  int height_px = 0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  // intrinsics, px
  // OpenCV k1 k2 p1 p2 k3.
  std::array<double, 5> distortion = {0.0, 0.0, 0.0, 0.0, 0.0};
  Eigen::Matrix3d cam_from_world_rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d cam_from_world_translation_mm = Eigen::Vector3d::Zero();

  // Camera centre in world coordinates, mm.
  Eigen::Vector3d CenterInWorld() const;
  // Point in the camera frame, mm.
  Eigen::Vector3d WorldToCamera(const Eigen::Vector3d& point_in_world) const;
  // Projects a world point to distorted pixel coordinates. nullopt when the
  // point is behind (or on) the camera plane.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& point_in_world) const;
  // True when a pixel lies inside the image (with a margin, px).
  bool InImage(const Eigen::Vector2d& pixel, double margin_px = 0.0) const;
  // Applies the lens distortion to normalised image coordinates (x/z, y/z).
  Eigen::Vector2d Distort(const Eigen::Vector2d& normalized) const;
  // Inverse of Distort: cv::undistortPoints' fixed-point iteration, run to
  // convergence (OpenCV stops after 5 steps) and polished by Newton steps.
  Eigen::Vector2d Undistort(const Eigen::Vector2d& distorted_normalized) const;
  // Normalised undistorted coordinates of a distorted pixel.
  Eigen::Vector2d PixelToNormalized(const Eigen::Vector2d& pixel) const;
  // The world ray through a (distorted) pixel.
  Ray3 BackProject(const Eigen::Vector2d& pixel) const;
  // Undistorted 3x4 projection matrix K [R | t].
  Eigen::Matrix<double, 3, 4> ProjectionMatrix() const;
  bool HasDistortion() const;

  // Pixel of normalised coordinates (no distortion applied): K * (x, y, 1).
  Eigen::Vector2d NormalizedToPixel(const Eigen::Vector2d& normalized) const;
  // Undistorted pixel of a distorted pixel: K * Undistort(K^-1 * pixel). The
  // coordinates the fundamental matrix (epipolar.h) works on.
  Eigen::Vector2d UndistortPixel(const Eigen::Vector2d& pixel) const;
  // Project and the 2x3 Jacobian d(pixel)/d(point_in_world) (analytic, OpenCV
  // model). Returns false (outputs untouched) when the point is behind or on
  // the camera plane. Pointer outputs: used in the triangulation hot loop.
  bool ProjectWithJacobian(const Eigen::Vector3d& point_in_world, Eigen::Vector2d* pixel,
                           Eigen::Matrix<double, 2, 3>* d_pixel_d_point) const;
  // The 2x2 Jacobian of Distort at `normalized`.
  Eigen::Matrix2d DistortJacobian(const Eigen::Vector2d& normalized) const;
};

// `camera` turned about its own centre by `turn` (acting in the camera's
// frame: the new world-to-camera rotation is turn * R) and its centre moved
// by `shift_in_world_mm`; lens and image unchanged. A rig bumped since its
// calibration (the simulator's calibration error, the tests of the pose
// refinement).
Camera TurnedAndMoved(const Camera& camera, const Eigen::Matrix3d& turn,
                      const Eigen::Vector3d& shift_in_world_mm = Eigen::Vector3d::Zero());

// Rodrigues vector (axis * angle, rad) <-> rotation matrix, as cv::Rodrigues.
Eigen::Matrix3d RotationFromRodrigues(const Eigen::Vector3d& rodrigues_rad);
Eigen::Vector3d RodriguesFromRotation(const Eigen::Matrix3d& rotation);

// Decomposes a 3x4 projection matrix P = K [R | t] (RQ decomposition, K with
// a positive diagonal, det R = +1). HZ 6.2.4.
Camera CameraFromProjection(const Eigen::Matrix<double, 3, 4>& projection);

}  // namespace skeltrack
