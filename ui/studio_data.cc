#include "ui/studio_data.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/io/truth.h"
#include "core/util/atomic_file.h"

namespace skeltrack::ui {
namespace {

namespace fs = std::filesystem;

std::optional<fs::path> FirstExisting(const std::vector<fs::path>& candidates) {
  for (const fs::path& p : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) return p;
  }
  return std::nullopt;
}

// Snaps a direction to the nearest coordinate axis when it is within ~25 deg
// of it: rigs are set up with one axis vertical, and an exact axis keeps the
// floor grid square.
Eigen::Vector3d SnapToAxis(const Eigen::Vector3d& direction) {
  int axis = 0;
  direction.cwiseAbs().maxCoeff(&axis);
  if (std::abs(direction[axis]) > 0.9) {
    Eigen::Vector3d snapped = Eigen::Vector3d::Zero();
    snapped[axis] = direction[axis] > 0 ? 1.0 : -1.0;
    return snapped;
  }
  return direction.normalized();
}

}  // namespace

SceneFrame EstimateSceneFrame(const Capture& capture, const TrackResult* result,
                              const MarkerTrajectories* truth) {
  SceneFrame scene;
  Eigen::Vector3d up_sum = Eigen::Vector3d::Zero();
  for (const Camera& camera : capture.cameras) {
    // Image y points down, so the camera's up in the world is -R^T e_y.
    up_sum += -camera.cam_from_world_rotation.transpose() * Eigen::Vector3d::UnitY();
  }
  if (up_sum.norm() > 1e-9) scene.up_in_world = SnapToAxis(up_sum.normalized());

  // Marker positions: a sample of frames of the result, else of the truth.
  std::vector<Eigen::Vector3d> points;
  if (result != nullptr && result->num_frames > 0) {
    const int step = std::max(1, result->num_frames / 200);
    for (int f = 0; f < result->num_frames; f += step) {
      for (int l = 0; l < result->NumLabels(); ++l) {
        const LabelledPoint& p = result->At(f, l);
        if (p.source != MarkerSource::kMissing) points.push_back(p.position_mm);
      }
    }
  }
  if (points.empty() && truth != nullptr && truth->num_frames > 0) {
    const int step = std::max(1, truth->num_frames / 200);
    for (int f = 0; f < truth->num_frames; f += step) {
      for (int m = 0; m < truth->NumMarkers(); ++m) {
        if (truth->Valid(f, m)) points.push_back(truth->Position(f, m));
      }
    }
  }
  Eigen::Vector3d camera_mean = Eigen::Vector3d::Zero();
  for (const Camera& camera : capture.cameras) camera_mean += camera.CenterInWorld();
  if (!capture.cameras.empty()) camera_mean /= capture.NumCameras();

  if (!points.empty()) {
    // Robust statistics: a few wild points (a marker extrapolated far away
    // by a prediction) must not move the view off the subject.
    auto quantile = [](std::vector<double> values, double q) {
      const size_t k =
          std::min(values.size() - 1, static_cast<size_t>(q * values.size()));
      std::nth_element(values.begin(), values.begin() + k, values.end());
      return values[k];
    };
    std::vector<double> xs, ys, zs, heights;
    for (const Eigen::Vector3d& p : points) {
      xs.push_back(p.x());
      ys.push_back(p.y());
      zs.push_back(p.z());
      heights.push_back(p.dot(scene.up_in_world));
    }
    scene.center_in_world =
        Eigen::Vector3d(quantile(xs, 0.5), quantile(ys, 0.5), quantile(zs, 0.5));
    const double min_height = quantile(heights, 0.005);
    std::vector<double> distances;
    for (const Eigen::Vector3d& p : points) {
      distances.push_back((p - scene.center_in_world).norm());
    }
    scene.subject_radius_mm = std::max(300.0, quantile(distances, 0.95));
    // A floor at the world origin is the usual convention; take it when the
    // lowest marker stands a little above it.
    scene.floor_height_mm =
        (min_height >= 0.0 && min_height < 300.0) ? 0.0 : min_height - 20.0;
  } else {
    // No markers yet: the point the cameras surround, projected to height 0.
    scene.center_in_world =
        camera_mean - camera_mean.dot(scene.up_in_world) * scene.up_in_world;
    scene.floor_height_mm = 0.0;
  }
  double radius = 1000.0;
  for (const Camera& camera : capture.cameras) {
    radius = std::max(radius, (camera.CenterInWorld() - scene.center_in_world).norm());
  }
  scene.radius_mm = radius;
  return scene;
}

std::shared_ptr<const CaptureSnapshot> LoadCaptureSnapshot(const fs::path& dir) {
  auto snapshot = std::make_shared<CaptureSnapshot>();
  snapshot->dir = dir;
  snapshot->capture = LoadCapture(dir);
  const fs::path truth_path = dir / "truth" / "markers.csv";
  std::error_code ec;
  if (fs::is_regular_file(truth_path, ec)) {
    snapshot->truth = ReadTruthMarkers(truth_path);
  }
  if (auto set_path =
          FirstExisting({dir / "markerset.toml", dir.parent_path() / "markerset.toml"})) {
    snapshot->marker_set = LoadMarkerSet(*set_path);
    snapshot->marker_set_path = *set_path;
  }
  if (auto seed_path = FirstExisting({dir / "seed.csv"}))
    snapshot->seed_path = *seed_path;
  snapshot->scene = EstimateSceneFrame(snapshot->capture, nullptr,
                                       snapshot->truth ? &*snapshot->truth : nullptr);
  return snapshot;
}

std::shared_ptr<const ResultSnapshot> MakeResultSnapshot(
    std::shared_ptr<const TrackResult> result, const Capture& capture, fs::path dir,
    std::string report_json) {
  auto snapshot = std::make_shared<ResultSnapshot>();
  snapshot->dir = std::move(dir);
  snapshot->report_json = std::move(report_json);
  snapshot->capture_camera_of.reserve(result->camera_names.size());
  for (const std::string& name : result->camera_names) {
    snapshot->capture_camera_of.push_back(capture.CameraIndex(name));
  }
  snapshot->flagged_count_of_label.assign(result->NumLabels(), 0);
  for (int f = 0; f < result->num_frames; ++f) {
    bool any = false;
    for (int l = 0; l < result->NumLabels(); ++l) {
      if (result->At(f, l).flagged) {
        any = true;
        ++snapshot->flagged_count_of_label[l];
      }
    }
    if (any) snapshot->flagged_frames.push_back(f);
  }
  snapshot->result = std::move(result);
  return snapshot;
}

std::shared_ptr<const ResultSnapshot> LoadResultSnapshot(const fs::path& dir,
                                                         const Capture& capture) {
  auto result = std::make_shared<const TrackResult>(ReadMarkersCsv(dir / "markers.csv"));
  std::string report;
  std::error_code ec;
  if (fs::is_regular_file(dir / "report.json", ec)) {
    report = ReadFileToString(dir / "report.json");
  }
  return MakeResultSnapshot(std::move(result), capture, dir, std::move(report));
}

FrameView BuildFrameView(const CaptureSnapshot& snapshot, const ResultSnapshot* result,
                         int frame) {
  const Capture& capture = snapshot.capture;
  FrameView view;
  view.frame = frame;
  view.cameras.resize(capture.cameras.size());
  if (frame < 0 || frame >= capture.NumFrames()) return view;
  for (int c = 0; c < capture.NumCameras(); ++c) {
    for (const Eigen::Vector2d& pixel : capture.frames[frame][c]) {
      view.cameras[c].centroids.push_back({pixel, CentroidRole::kUnused, -1});
    }
  }
  if (result == nullptr || frame >= result->result->num_frames) return view;
  const TrackResult& track = *result->result;
  for (int l = 0; l < track.NumLabels(); ++l) {
    const LabelledPoint& point = track.At(frame, l);
    if (point.source == MarkerSource::kMissing) continue;
    std::vector<bool> contributed(capture.cameras.size(), false);
    for (int rc : point.cameras) {
      if (rc >= 0 && rc < static_cast<int>(result->capture_camera_of.size())) {
        const int c = result->capture_camera_of[rc];
        if (c >= 0) contributed[c] = true;
      }
    }
    // Centroid indices recorded by the engine claim their centroids directly.
    std::vector<bool> claimed(capture.cameras.size(), false);
    for (const auto& [rc, index] : point.centroids) {
      if (rc < 0 || rc >= static_cast<int>(result->capture_camera_of.size())) continue;
      const int c = result->capture_camera_of[rc];
      if (c < 0 || index < 0 ||
          index >= static_cast<int>(view.cameras[c].centroids.size()))
        continue;
      CentroidView& centroid = view.cameras[c].centroids[index];
      centroid.role = CentroidRole::kLabelled;
      centroid.label = l;
      claimed[c] = true;
      contributed[c] = true;
    }
    for (int c = 0; c < capture.NumCameras(); ++c) {
      const std::optional<Eigen::Vector2d> pixel =
          capture.cameras[c].Project(point.position_mm);
      if (!pixel || !capture.cameras[c].InImage(*pixel, 50.0)) continue;
      view.cameras[c].projections.push_back({l, *pixel, contributed[c], point.source});
      if (!contributed[c] || claimed[c]) continue;
      // markers.csv keeps camera names only: the nearest free centroid of a
      // contributing camera is the one that made the point.
      double best = kCentroidAssociationRadiusPx;
      int best_index = -1;
      auto& centroids = view.cameras[c].centroids;
      for (int i = 0; i < static_cast<int>(centroids.size()); ++i) {
        if (centroids[i].role != CentroidRole::kUnused) continue;
        const double d = (centroids[i].pixel - *pixel).norm();
        if (d < best) {
          best = d;
          best_index = i;
        }
      }
      if (best_index >= 0) {
        centroids[best_index].role = CentroidRole::kLabelled;
        centroids[best_index].label = l;
      }
    }
  }
  return view;
}

std::vector<Eigen::Vector2d> EpipolarCurve(const Camera& from,
                                           const Eigen::Vector2d& pixel_in_from,
                                           const Camera& to, double min_depth_mm,
                                           double max_depth_mm, int samples) {
  std::vector<Eigen::Vector2d> curve;
  const Ray3 ray = from.BackProject(pixel_in_from);
  // Depths spaced geometrically: the curve bends most close to the camera.
  const double ratio = std::pow(max_depth_mm / min_depth_mm, 1.0 / (samples - 1));
  double depth = min_depth_mm;
  for (int i = 0; i < samples; ++i, depth *= ratio) {
    const Eigen::Vector3d point = ray.origin_in_world + depth * ray.direction_in_world;
    if (const auto pixel = to.Project(point)) {
      if (to.InImage(*pixel, 0.5 * (to.width_px + to.height_px))) curve.push_back(*pixel);
    }
  }
  return curve;
}

std::optional<int> NextFlaggedFrame(const ResultSnapshot& result, int frame) {
  auto it =
      std::upper_bound(result.flagged_frames.begin(), result.flagged_frames.end(), frame);
  if (it == result.flagged_frames.end()) return std::nullopt;
  return *it;
}

std::optional<int> PreviousFlaggedFrame(const ResultSnapshot& result, int frame) {
  auto it =
      std::lower_bound(result.flagged_frames.begin(), result.flagged_frames.end(), frame);
  if (it == result.flagged_frames.begin()) return std::nullopt;
  return *std::prev(it);
}

}  // namespace skeltrack::ui
