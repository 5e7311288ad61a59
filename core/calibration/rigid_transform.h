#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <vector>

namespace skeltrack {

// The rigid transform b_from_a (rotation + translation, no scale) that best maps
// points_in_a onto points_in_b in the least-squares sense: Kabsch's SVD
// solution with the reflection fix (Arun, Huang & Blostein 1987; Umeyama 1991).
// Needs at least 3 pairs that are not collinear; nullopt otherwise.
// `rms_residual_mm`, when given, receives the RMS distance after the fit.
std::optional<Eigen::Isometry3d> FitRigidTransform(
    const std::vector<Eigen::Vector3d>& points_in_a,
    const std::vector<Eigen::Vector3d>& points_in_b, double* rms_residual_mm = nullptr);

}  // namespace skeltrack
