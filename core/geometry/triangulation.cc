#include "core/geometry/triangulation.h"

#include <fmt/format.h>
#include <glog/logging.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

namespace skeltrack {
namespace {

// Step halvings tried before a Gauss-Newton iteration gives up.
constexpr int kMaxStepHalvings = 4;

// Sum of squared reprojection errors (px^2) and the Gauss-Newton normal
// equations at `point`; false when the point is behind a camera.
bool Evaluate(std::span<const TriangulationView> views, const Eigen::Vector3d& point,
              Eigen::Matrix3d* hessian, Eigen::Vector3d* gradient, double* cost) {
  hessian->setZero();
  gradient->setZero();
  *cost = 0.0;
  Eigen::Vector2d pixel;
  Eigen::Matrix<double, 2, 3> jacobian;
  for (const TriangulationView& view : views) {
    if (!view.camera->ProjectWithJacobian(point, &pixel, &jacobian)) return false;
    const Eigen::Vector2d residual = pixel - view.pixel_px;
    *hessian += jacobian.transpose() * jacobian;
    *gradient += jacobian.transpose() * residual;
    *cost += residual.squaredNorm();
  }
  return std::isfinite(*cost);
}

bool InFrontOfAll(std::span<const TriangulationView> views, const Eigen::Vector3d& point,
                  double min_depth_mm) {
  for (const TriangulationView& view : views) {
    if (!(view.camera->WorldToCamera(point).z() >= min_depth_mm)) return false;
  }
  return true;
}

TriangulationResult Fail(TriangulationStatus status) {
  TriangulationResult result;
  result.status = status;
  return result;
}

}  // namespace

std::string TriangulationOptions::Check() const {
  if (max_refine_iterations < 1) {
    return fmt::format("max_refine_iterations must be >= 1 (got {})",
                       max_refine_iterations);
  }
  if (!(refine_step_tolerance_mm > 0.0)) {
    return fmt::format("refine_step_tolerance_mm must be > 0 (got {})",
                       refine_step_tolerance_mm);
  }
  if (!(min_depth_mm >= 0.0)) {
    return fmt::format("min_depth_mm must be >= 0 (got {})", min_depth_mm);
  }
  if (!(degenerate_ratio > 0.0 && degenerate_ratio < 1.0)) {
    return fmt::format("degenerate_ratio must be in (0, 1) (got {})", degenerate_ratio);
  }
  return {};
}

const OptionRegistry<TriangulationOptions>& TriangulationOptions::Registry() {
  using O = TriangulationOptions;
  static const OptionRegistry<O> registry{{
      {"triangulation-refine", "Gauss-Newton refinement of the DLT point", "", &O::refine,
       0.0, 1.0},
      {"triangulation-refine-iterations", "most Gauss-Newton iterations", "",
       &O::max_refine_iterations, 1.0, 1000.0},
      {"triangulation-step-tolerance", "refinement stops below this step", "mm",
       &O::refine_step_tolerance_mm, 1e-12, 1e3},
      {"triangulation-min-depth", "points closer to a camera plane fail", "mm",
       &O::min_depth_mm, 0.0, 1e6},
      {"triangulation-degenerate-ratio",
       "second-smallest over largest DLT singular value below which views are degenerate",
       "", &O::degenerate_ratio, 1e-300, 0.999},
  }};
  return registry;
}

const char* ToString(TriangulationStatus status) {
  switch (status) {
    case TriangulationStatus::kOk:
      return "ok";
    case TriangulationStatus::kTooFewViews:
      return "too_few_views";
    case TriangulationStatus::kTooManyViews:
      return "too_many_views";
    case TriangulationStatus::kDegenerate:
      return "degenerate";
    case TriangulationStatus::kBehindCamera:
      return "behind_camera";
  }
  return "unknown";
}

TriangulationView MakeTriangulationView(const Camera& camera,
                                        const Eigen::Vector2d& pixel_px) {
  TriangulationView view;
  view.camera = &camera;
  view.pixel_px = pixel_px;
  view.normalized = camera.PixelToNormalized(pixel_px);
  return view;
}

TriangulationResult TriangulatePoint(std::span<const TriangulationView> views,
                                     const TriangulationOptions& options) {
  const int num_views = static_cast<int>(views.size());
  if (num_views < 2) return Fail(TriangulationStatus::kTooFewViews);
  if (num_views > kMaxTriangulationViews) {
    return Fail(TriangulationStatus::kTooManyViews);
  }

  // Conditioning (HZ 4.4.4 applied to the world side): X = centre + scale * X'.
  std::array<Eigen::Vector3d, kMaxTriangulationViews> centers;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (int i = 0; i < num_views; ++i) {
    DCHECK(views[i].camera != nullptr);
    centers[i] = views[i].camera->CenterInWorld();
    centre += centers[i];
  }
  centre /= num_views;
  double scale = 0.0;
  for (int i = 0; i < num_views; ++i) scale += (centers[i] - centre).norm();
  scale /= num_views;
  if (!(scale > 1e-9)) scale = 1.0;

  // DLT (HZ 12.2): each view gives u p3 - p1 and v p3 - p2 for the camera
  // [R | (R centre + t) / scale] on normalised coordinates; accumulate A^T A.
  Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();
  for (const TriangulationView& view : views) {
    const Camera& camera = *view.camera;
    Eigen::Matrix<double, 3, 4> projection;
    projection.leftCols<3>() = camera.cam_from_world_rotation;
    projection.col(3) =
        (camera.cam_from_world_rotation * centre + camera.cam_from_world_translation_mm) /
        scale;
    for (int k = 0; k < 2; ++k) {
      Eigen::Matrix<double, 1, 4> row =
          view.normalized[k] * projection.row(2) - projection.row(k);
      const double norm = row.norm();
      if (norm > 0.0) row /= norm;
      normal.noalias() += row.transpose() * row;
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eigen(normal);
  const Eigen::Vector4d eigenvalues = eigen.eigenvalues();  // ascending, = sigma^2
  if (!(eigenvalues(1) >
        options.degenerate_ratio * options.degenerate_ratio * eigenvalues(3))) {
    return Fail(TriangulationStatus::kDegenerate);
  }
  const Eigen::Vector4d homogeneous = eigen.eigenvectors().col(0);
  if (!(std::abs(homogeneous(3)) > 1e-12 * homogeneous.head<3>().norm())) {
    return Fail(TriangulationStatus::kDegenerate);
  }
  Eigen::Vector3d point = centre + scale * homogeneous.head<3>() / homogeneous(3);
  if (!InFrontOfAll(views, point, options.min_depth_mm)) {
    return Fail(TriangulationStatus::kBehindCamera);
  }

  TriangulationResult result;
  if (options.refine) {
    // Gauss-Newton on the distorted-pixel reprojection error (HZ A6.1), with
    // step halving so the cost never increases.
    Eigen::Matrix3d hessian, next_hessian;
    Eigen::Vector3d gradient, next_gradient;
    double cost = 0.0, next_cost = 0.0;
    if (Evaluate(views, point, &hessian, &gradient, &cost)) {
      for (int iteration = 0; iteration < options.max_refine_iterations; ++iteration) {
        Eigen::Vector3d step = -hessian.ldlt().solve(gradient);
        if (!step.allFinite()) break;
        bool accepted = false;
        for (int halving = 0; halving <= kMaxStepHalvings; ++halving) {
          if (Evaluate(views, point + step, &next_hessian, &next_gradient, &next_cost) &&
              next_cost <= cost) {
            accepted = true;
            break;
          }
          step *= 0.5;
        }
        if (!accepted) break;
        point += step;
        hessian = next_hessian;
        gradient = next_gradient;
        cost = next_cost;
        ++result.refine_iterations;
        if (step.norm() < options.refine_step_tolerance_mm) break;
      }
    }
    if (!InFrontOfAll(views, point, options.min_depth_mm)) {
      return Fail(TriangulationStatus::kBehindCamera);
    }
  }

  result.status = TriangulationStatus::kOk;
  result.ok = true;
  result.point_in_world_mm = point;
  result.num_views = num_views;
  double sum = 0.0, max = 0.0;
  for (int i = 0; i < num_views; ++i) {
    const double residual =
        ReprojectionErrorPx(*views[i].camera, point, views[i].pixel_px);
    result.residuals_px[i] = residual;
    sum += residual;
    max = std::max(max, residual);
  }
  result.mean_residual_px = sum / num_views;
  result.max_residual_px = max;
  return result;
}

TriangulationResult TriangulatePoint(std::span<const Camera* const> cameras,
                                     std::span<const Eigen::Vector2d> pixels_px,
                                     const TriangulationOptions& options) {
  CHECK_EQ(cameras.size(), pixels_px.size());
  if (cameras.size() > static_cast<size_t>(kMaxTriangulationViews)) {
    return Fail(TriangulationStatus::kTooManyViews);
  }
  std::array<TriangulationView, kMaxTriangulationViews> views;
  for (size_t i = 0; i < cameras.size(); ++i) {
    CHECK(cameras[i] != nullptr);
    views[i] = MakeTriangulationView(*cameras[i], pixels_px[i]);
  }
  return TriangulatePoint(
      std::span<const TriangulationView>(views.data(), cameras.size()), options);
}

TriangulationResult TriangulatePoint(const std::vector<Camera>& rig,
                                     std::span<const int> camera_indices,
                                     std::span<const Eigen::Vector2d> pixels_px,
                                     const TriangulationOptions& options) {
  CHECK_EQ(camera_indices.size(), pixels_px.size());
  if (camera_indices.size() > static_cast<size_t>(kMaxTriangulationViews)) {
    return Fail(TriangulationStatus::kTooManyViews);
  }
  std::array<TriangulationView, kMaxTriangulationViews> views;
  for (size_t i = 0; i < camera_indices.size(); ++i) {
    CHECK(camera_indices[i] >= 0 && camera_indices[i] < static_cast<int>(rig.size()))
        << "camera index " << camera_indices[i] << " outside the rig of " << rig.size();
    views[i] = MakeTriangulationView(rig[camera_indices[i]], pixels_px[i]);
  }
  return TriangulatePoint(
      std::span<const TriangulationView>(views.data(), camera_indices.size()), options);
}

double ReprojectionErrorPx(const Camera& camera, const Eigen::Vector3d& point_in_world_mm,
                           const Eigen::Vector2d& pixel_px) {
  const std::optional<Eigen::Vector2d> projected = camera.Project(point_in_world_mm);
  if (!projected) return std::numeric_limits<double>::infinity();
  return (*projected - pixel_px).norm();
}

}  // namespace skeltrack
