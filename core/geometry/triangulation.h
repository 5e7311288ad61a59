#pragma once

#include <Eigen/Core>
#include <array>
#include <span>
#include <string>
#include <vector>

#include "core/geometry/camera.h"
#include "core/util/option_registry.h"

namespace skeltrack {

// Most views one triangulation takes (results keep residuals inline, with no
// heap allocation); more views give TriangulationStatus::kTooManyViews.
inline constexpr int kMaxTriangulationViews = 64;

// Options of TriangulatePoint.
struct TriangulationOptions {
  // Gauss-Newton refinement of the DLT point, minimising the reprojection
  // error in distorted pixels.
  bool refine = true;
  // Most Gauss-Newton iterations, >= 1.
  int max_refine_iterations = 10;
  // Refinement stops when a step is shorter than this, mm, > 0.
  double refine_step_tolerance_mm = 1e-7;
  // A point closer than this to any camera's image plane (depth, mm), or
  // behind it, fails with kBehindCamera. >= 0.
  double min_depth_mm = 1.0;
  // The DLT system has no unique solution (parallel rays from one centre,
  // coincident centres) when its second-smallest singular value is below this
  // fraction of its largest; such views fail with kDegenerate. In (0, 1).
  double degenerate_ratio = 1e-9;

  // Empty when valid, else a readable message.
  std::string Check() const;
  // The fields for the CLI, config files and option panels.
  static const OptionRegistry<TriangulationOptions>& Registry();
};

// Why a triangulation failed (expected failures, not exceptions).
enum class TriangulationStatus {
  kOk,
  kTooFewViews,   // fewer than 2 views
  kTooManyViews,  // more than kMaxTriangulationViews
  kDegenerate,    // parallel rays, coincident centres, point at infinity
  kBehindCamera,  // the point lies behind (or too close to) some camera
};
// Stable snake_case name of a status, for logs and reports.
const char* ToString(TriangulationStatus status);

// One observation: a camera and the centroid it reported. `normalized` is
// the undistorted normalised coordinate of `pixel_px`; precompute it once per
// centroid with MakeTriangulationView when the same centroid enters many
// triangulations (reconstruction's hot loop).
struct TriangulationView {
  const Camera* camera = nullptr;
  Eigen::Vector2d pixel_px = Eigen::Vector2d::Zero();  // distorted, as measured
  Eigen::Vector2d normalized =
      Eigen::Vector2d::Zero();  // camera->PixelToNormalized(pixel_px)
};
TriangulationView MakeTriangulationView(const Camera& camera,
                                        const Eigen::Vector2d& pixel_px);

// Result of TriangulatePoint. residuals_px[i] is the reprojection error of
// view i in distorted pixels (first num_views entries used).
struct TriangulationResult {
  TriangulationStatus status = TriangulationStatus::kTooFewViews;
  bool ok = false;  // status == kOk
  Eigen::Vector3d point_in_world_mm = Eigen::Vector3d::Zero();
  int num_views = 0;
  std::array<double, kMaxTriangulationViews> residuals_px{};
  double mean_residual_px = 0.0;
  double max_residual_px = 0.0;
  int refine_iterations = 0;  // Gauss-Newton iterations taken

  std::span<const double> Residuals() const {
    return {residuals_px.data(), size_t(num_views)};
  }
};

// N-view linear triangulation (DLT, HZ 12.2) on undistorted normalised
// coordinates, world coordinates centred and scaled on the camera centres
// for conditioning (HZ 4.4.4), then optional Gauss-Newton refinement of the
// reprojection error in distorted pixels (HZ 12.3 / A6.1). No heap allocation.
TriangulationResult TriangulatePoint(std::span<const TriangulationView> views,
                                     const TriangulationOptions& options = {});

// Convenience: cameras and their distorted pixels (same length).
TriangulationResult TriangulatePoint(std::span<const Camera* const> cameras,
                                     std::span<const Eigen::Vector2d> pixels_px,
                                     const TriangulationOptions& options = {});

// Convenience: indices into a rig and their distorted pixels (same length).
TriangulationResult TriangulatePoint(const std::vector<Camera>& rig,
                                     std::span<const int> camera_indices,
                                     std::span<const Eigen::Vector2d> pixels_px,
                                     const TriangulationOptions& options = {});

// Reprojection error, px, of a world point against a distorted pixel;
// +infinity when the point is behind the camera.
double ReprojectionErrorPx(const Camera& camera, const Eigen::Vector3d& point_in_world_mm,
                           const Eigen::Vector2d& pixel_px);

}  // namespace skeltrack
