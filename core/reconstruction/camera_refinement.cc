#include "core/reconstruction/camera_refinement.h"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "core/reconstruction/frame_observations.h"

namespace skeltrack {

std::string CameraRefinementOptions::Check() const { return Registry().Check(*this); }

const OptionRegistry<CameraRefinementOptions>& CameraRefinementOptions::Registry() {
  using O = CameraRefinementOptions;
  static const OptionRegistry<O> registry{{
      {"refine-cameras",
       "Refine the cameras' poses from the capture's markers when their images lie off "
       "the points the other cameras reconstruct",
       "", &O::enabled, 0.0, 1.0},
      {"refine-cameras-trigger",
       "... when a camera's median distance passes this (else the calibration stays)",
       "px", &O::trigger_px, 0.01, 100.0},
      {"refine-cameras-frames",
       "... from the markers of this many frames across the capture", "frames",
       &O::frames, 1, 100000},
      {"refine-cameras-gain",
       "... and keep the refined poses when the rig's median distance falls by this "
       "share",
       "", &O::min_gain, 0.01, 0.99},
  }};
  return registry;
}

namespace {

// One image of a marker point: camera, pixel and undistorted normalised
// coordinates (the lens is not refined).
struct Image {
  int camera = -1;
  Eigen::Vector2d pixel;
  Eigen::Vector2d normalized;
};
using MarkerImages = std::vector<Image>;

// A camera's pose: rotation world -> camera and centre in the world.
struct Pose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
};

Camera WithPose(const Camera& camera, const Pose& pose) {
  Camera out = camera;
  out.cam_from_world_rotation = pose.rotation;
  out.cam_from_world_translation_mm = -pose.rotation * pose.centre;
  return out;
}

// The point nearest the rays of the images, but those of camera `skip`
// (-1: none); nullopt with fewer than two rays or nearly parallel ones.
std::optional<Eigen::Vector3d> Triangulate(const MarkerImages& images,
                                           const std::vector<Pose>& poses, int skip) {
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  int rays = 0;
  for (const Image& image : images) {
    if (image.camera == skip) continue;
    const Pose& pose = poses[image.camera];
    const Eigen::Vector3d d =
        (pose.rotation.transpose() * image.normalized.homogeneous()).normalized();
    const Eigen::Matrix3d across = Eigen::Matrix3d::Identity() - d * d.transpose();
    a += across;
    b += across * pose.centre;
    ++rays;
  }
  if (rays < 2) return std::nullopt;
  // Two rays meeting at under about two degrees fix no depth (their matrix's
  // determinant is twice the sine of their angle, squared).
  constexpr double kMinDeterminant = 0.0027;
  if (!(a.determinant() > kMinDeterminant)) return std::nullopt;
  return a.ldlt().solve(b);
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Per camera, the distances of its images from the points the other cameras
// make (px).
std::vector<std::vector<double>> LeaveOneOut(const std::vector<MarkerImages>& markers,
                                             const std::vector<Camera>& cameras,
                                             const std::vector<Pose>& poses) {
  std::vector<std::vector<double>> out(cameras.size());
  std::vector<Camera> posed;
  for (size_t c = 0; c < cameras.size(); ++c)
    posed.push_back(WithPose(cameras[c], poses[c]));
  for (const MarkerImages& images : markers) {
    for (const Image& image : images) {
      const std::optional<Eigen::Vector3d> x = Triangulate(images, poses, image.camera);
      if (!x) continue;
      const std::optional<Eigen::Vector2d> at = posed[image.camera].Project(*x);
      if (at) out[image.camera].push_back((*at - image.pixel).norm());
    }
  }
  return out;
}

// `pose0` turned by exp(w) and its centre moved by dc, (w, dc) = `deviation`
// (rad, mm).
Pose Deviated(const Pose& pose0, const Eigen::Matrix<double, 6, 1>& deviation) {
  const Eigen::Vector3d w = deviation.head<3>();
  const double angle = w.norm();
  Pose p;
  p.rotation = (angle > 0.0 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix()
                            : Eigen::Matrix3d::Identity()) *
               pose0.rotation;
  p.centre = pose0.centre + deviation.tail<3>();
  return p;
}

// The pose of a camera (rotation exp(w) R0, centre C0 + dc from the
// calibration's pose0) that best re-projects the points onto its images:
// Gauss-Newton with Huber weights and a prior holding (w, dc) near zero.
// `state` holds (w, dc) in and out.
void FitPose(const Camera& camera, const Pose& pose0,
             const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector2d>>& seen,
             Eigen::Matrix<double, 6, 1>* state) {
  constexpr double kHuberPx = 1.5;
  constexpr double kPriorRad = 0.5 * M_PI / 180.0;
  constexpr double kPriorMm = 30.0;
  constexpr int kIterations = 4;
  Eigen::Matrix<double, 6, 1> prior_scale;
  prior_scale << kPriorRad, kPriorRad, kPriorRad, kPriorMm, kPriorMm, kPriorMm;
  for (int iteration = 0; iteration < kIterations; ++iteration) {
    const Camera now = WithPose(camera, Deviated(pose0, *state));
    Eigen::Matrix<double, 6, 6> normal = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
    for (int k = 0; k < 6; ++k) {
      normal(k, k) = 1.0 / (prior_scale[k] * prior_scale[k]);
      rhs[k] = -(*state)[k] / (prior_scale[k] * prior_scale[k]);
    }
    // Numeric Jacobian (central differences) of every projection.
    std::array<Camera, 12> shifted;
    for (int k = 0; k < 6; ++k) {
      const double h = k < 3 ? 1e-6 : 1e-3;
      Eigen::Matrix<double, 6, 1> s = *state;
      s[k] += h;
      shifted[2 * k] = WithPose(camera, Deviated(pose0, s));
      s[k] -= 2.0 * h;
      shifted[2 * k + 1] = WithPose(camera, Deviated(pose0, s));
    }
    int used = 0;
    for (const auto& [x, pixel] : seen) {
      const std::optional<Eigen::Vector2d> at = now.Project(x);
      if (!at) continue;
      const Eigen::Vector2d r = *at - pixel;
      Eigen::Matrix<double, 2, 6> j;
      bool ok = true;
      for (int k = 0; k < 6 && ok; ++k) {
        const double h = k < 3 ? 1e-6 : 1e-3;
        const std::optional<Eigen::Vector2d> plus = shifted[2 * k].Project(x);
        const std::optional<Eigen::Vector2d> minus = shifted[2 * k + 1].Project(x);
        ok = plus && minus;
        if (ok) j.col(k) = (*plus - *minus) / (2.0 * h);
      }
      if (!ok) continue;
      const double norm = r.norm();
      const double weight = norm <= kHuberPx ? 1.0 : kHuberPx / norm;
      normal += weight * j.transpose() * j;
      rhs -= weight * j.transpose() * r;
      ++used;
    }
    if (used < 6) return;
    const Eigen::Matrix<double, 6, 1> step = normal.ldlt().solve(rhs);
    if (!step.allFinite()) return;
    *state += step;
    if (step.head<3>().norm() < 1e-8 && step.tail<3>().norm() < 1e-5) break;
  }
}

}  // namespace

CameraRefinement RefineCameraPoses(
    const std::vector<Camera>& cameras,
    const std::vector<std::vector<std::vector<Eigen::Vector2d>>>& frames,
    const ReconstructionOptions& reconstruction, const CameraRefinementOptions& options) {
  CameraRefinement out;
  const int num_cameras = static_cast<int>(cameras.size());
  if (!options.enabled || num_cameras < 3 || frames.empty()) return out;
  // The markers' points: matched with tolerances wide enough for a camera a
  // few pixels off (three or more cameras, so that a false match is rare).
  constexpr double kWiden = 3.0;
  ReconstructionOptions wide = reconstruction;
  wide.epipolar_band_px *= kWiden;
  wide.reprojection_tolerance_px *= kWiden;
  wide.max_residual_px *= kWiden;
  wide.floor_margin_mm = 0.0;
  const Reconstructor reconstructor(cameras, wide);
  std::vector<MarkerImages> markers;
  const int num_frames = static_cast<int>(frames.size());
  const int step = std::max(1, num_frames / std::max(1, options.frames));
  for (int f = 0; f < num_frames; f += step) {
    const FrameObservations obs = MakeFrameObservations(cameras, frames[f], f);
    std::vector<ReconstructedPoint> points;
    CentroidOwners owners = obs.EmptyOwners();
    reconstructor.MatchStereo(obs, /*binocular=*/false, &points, &owners);
    for (const ReconstructedPoint& point : points) {
      if (point.NumCameras() < 3) continue;
      MarkerImages images;
      for (const CentroidRef& ref : point.centroids) {
        images.push_back({ref.camera, obs.pixels[ref.camera][ref.index],
                          obs.normalized[ref.camera][ref.index]});
      }
      markers.push_back(std::move(images));
    }
  }
  out.points = static_cast<int>(markers.size());
  constexpr int kMinPoints = 50;
  if (out.points < kMinPoints) return out;
  std::vector<Pose> calibrated(num_cameras);
  for (int c = 0; c < num_cameras; ++c) {
    calibrated[c].rotation = cameras[c].cam_from_world_rotation;
    calibrated[c].centre = cameras[c].CenterInWorld();
  }
  std::vector<std::vector<double>> before = LeaveOneOut(markers, cameras, calibrated);
  out.looked = true;
  out.before_px.resize(num_cameras);
  out.images.resize(num_cameras);
  double worst = 0.0;
  std::vector<double> all_before;
  for (int c = 0; c < num_cameras; ++c) {
    out.before_px[c] = Median(before[c]);
    out.images[c] = static_cast<int>(before[c].size());
    if (before[c].size() >= 20) worst = std::max(worst, out.before_px[c]);
    all_before.insert(all_before.end(), before[c].begin(), before[c].end());
  }
  out.after_px = out.before_px;
  out.moved_deg.assign(num_cameras, 0.0);
  out.moved_mm.assign(num_cameras, 0.0);
  if (worst <= options.trigger_px) return out;

  // Rounds of resection, camera after camera (each against the points the
  // others make as they are now: moving all at once against the others'
  // last points overshoots and diverges).
  constexpr int kRounds = 4;
  constexpr size_t kMaxImagesPerCamera = 3000;
  std::vector<Eigen::Matrix<double, 6, 1>> state(num_cameras,
                                                 Eigen::Matrix<double, 6, 1>::Zero());
  std::vector<Pose> poses = calibrated;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector2d>> seen;
  for (int round = 0; round < kRounds; ++round) {
    for (int c = 0; c < num_cameras; ++c) {
      seen.clear();
      for (const MarkerImages& images : markers) {
        for (const Image& image : images) {
          if (image.camera != c) continue;
          const std::optional<Eigen::Vector3d> x = Triangulate(images, poses, c);
          if (x) seen.push_back({*x, image.pixel});
        }
      }
      // At most kMaxImagesPerCamera of its images, spread over the capture
      // (a large rig's refinement stays a fraction of a second a camera).
      if (seen.size() > kMaxImagesPerCamera) {
        const size_t stride =
            (seen.size() + kMaxImagesPerCamera - 1) / kMaxImagesPerCamera;
        size_t kept = 0;
        for (size_t i = 0; i < seen.size(); i += stride) seen[kept++] = seen[i];
        seen.resize(kept);
      }
      FitPose(cameras[c], calibrated[c], seen, &state[c]);
      poses[c] = Deviated(calibrated[c], state[c]);
    }
  }
  // The world stays the calibration's: the similarity that takes the refined
  // centres back onto the calibrated ones (the images fix the rig only up to
  // one) is applied to every camera.
  Eigen::Matrix3Xd from(3, num_cameras), to(3, num_cameras);
  for (int c = 0; c < num_cameras; ++c) {
    from.col(c) = poses[c].centre;
    to.col(c) = calibrated[c].centre;
  }
  const Eigen::Matrix4d back = Eigen::umeyama(from, to, true);
  const double scale = back.topLeftCorner<3, 3>().col(0).norm();
  const Eigen::Matrix3d q = back.topLeftCorner<3, 3>() / scale;
  for (int c = 0; c < num_cameras; ++c) {
    poses[c].rotation = poses[c].rotation * q.transpose();
    poses[c].centre = scale * q * poses[c].centre + back.topRightCorner<3, 1>();
  }
  const std::vector<std::vector<double>> after = LeaveOneOut(markers, cameras, poses);
  std::vector<double> all_after;
  for (int c = 0; c < num_cameras; ++c) {
    out.after_px[c] = Median(after[c]);
    all_after.insert(all_after.end(), after[c].begin(), after[c].end());
    const Eigen::AngleAxisd turn(poses[c].rotation * calibrated[c].rotation.transpose());
    out.moved_deg[c] = turn.angle() * 180.0 / M_PI;
    out.moved_mm[c] = (poses[c].centre - calibrated[c].centre).norm();
  }
  if (!(Median(all_after) <= (1.0 - options.min_gain) * Median(all_before))) return out;
  out.applied = true;
  for (int c = 0; c < num_cameras; ++c)
    out.cameras.push_back(WithPose(cameras[c], poses[c]));
  return out;
}

std::vector<std::string> CameraRefinementNotes(const CameraRefinement& refinement,
                                               const std::vector<Camera>& cameras) {
  std::vector<std::string> notes;
  if (!refinement.applied) return notes;
  for (size_t c = 0; c < cameras.size() && c < refinement.before_px.size(); ++c) {
    if (c < refinement.images.size() && refinement.images[c] == 0) {
      notes.push_back(fmt::format(
          "camera {}: no marker images to refine its pose by (kept in the refined rig's "
          "frame: turned {:.3f} deg, moved {:.1f} mm)",
          cameras[c].name, refinement.moved_deg[c], refinement.moved_mm[c]));
      continue;
    }
    notes.push_back(fmt::format(
        "camera {}: pose refined from the capture's markers ({:.2f} -> {:.2f} px median, "
        "turned {:.3f} deg, moved {:.1f} mm)",
        cameras[c].name, refinement.before_px[c], refinement.after_px[c],
        refinement.moved_deg[c], refinement.moved_mm[c]));
  }
  return notes;
}

}  // namespace skeltrack
