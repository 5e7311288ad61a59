#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/io/capture.h"
#include "core/io/marker_trajectories.h"
#include "core/io/markerset.h"
#include "core/io/track_result.h"

namespace skeltrack::ui {

// Where the studio's 3-D scene stands: the world's up direction and the floor
// height along it, estimated from the rig (cameras are mounted upright, so the
// mean of their image "up" vectors is the world's up) and the markers.
struct SceneFrame {
  Eigen::Vector3d up_in_world = Eigen::Vector3d::UnitZ();
  double floor_height_mm = 0.0;                               // along up_in_world
  Eigen::Vector3d center_in_world = Eigen::Vector3d::Zero();  // of the subject
  double radius_mm = 2000.0;          // of the whole scene, cameras included
  double subject_radius_mm = 1000.0;  // of the markers about center_in_world
};

// A capture as the studio shows it. Immutable once published to the GUI
// (held as std::shared_ptr<const CaptureSnapshot>).
struct CaptureSnapshot {
  std::filesystem::path dir;
  Capture capture;
  // truth/markers.csv beside a simulated capture, when present (shown as an
  // optional overlay; never used to label anything).
  std::optional<MarkerTrajectories> truth;
  std::optional<MarkerSet> marker_set;
  std::filesystem::path marker_set_path;
  std::filesystem::path seed_path;  // seed.csv beside the capture, when present
  SceneFrame scene;
};

// A track result (OUT/markers.csv + report.json) as the studio shows it.
// Immutable once published; an edit publishes a new one.
struct ResultSnapshot {
  std::filesystem::path dir;  // empty for a result made in the studio
  std::shared_ptr<const TrackResult> result;
  std::string report_json;  // report.json text ("" when absent)
  // The MODEL.json of a skeleton-based run made in the studio ("" unknown).
  std::filesystem::path model_path;
  // result camera index -> capture camera index (-1: not in the capture).
  std::vector<int> capture_camera_of;
  std::vector<int> flagged_frames;          // sorted, frames with any flag
  std::vector<int> flagged_count_of_label;  // frames flagged per label
};

// Loads a capture directory with its optional truth, marker set
// (markerset.toml beside it or in its parent) and seed. Throws InputError.
std::shared_ptr<const CaptureSnapshot> LoadCaptureSnapshot(
    const std::filesystem::path& dir);

// Reads OUT/markers.csv and OUT/report.json. Throws InputError.
std::shared_ptr<const ResultSnapshot> LoadResultSnapshot(const std::filesystem::path& dir,
                                                         const Capture& capture);

// Wraps a result (made or edited in the studio) with its derived indices.
std::shared_ptr<const ResultSnapshot> MakeResultSnapshot(
    std::shared_ptr<const TrackResult> result, const Capture& capture,
    std::filesystem::path dir = {}, std::string report_json = {});

// Estimates the scene frame from the cameras and, when given, markers.
SceneFrame EstimateSceneFrame(const Capture& capture, const TrackResult* result,
                              const MarkerTrajectories* truth);

// What a 2-D centroid became in the current frame.
enum class CentroidRole { kUnused, kLabelled, kGhost };

struct CentroidView {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  CentroidRole role = CentroidRole::kUnused;
  int label = -1;  // result label index when kLabelled
};

// A 3-D marker of the result projected into one camera (a crosshair).
struct MarkerProjection {
  int label = -1;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  bool seen = false;  // this camera contributed to the 3-D point
  MarkerSource source = MarkerSource::kMissing;
};

struct CameraFrameView {
  std::vector<CentroidView> centroids;
  std::vector<MarkerProjection> projections;
};

// Everything the camera views draw for one frame, derived from the capture
// and the result; built on frame change in well under a millisecond.
struct FrameView {
  int frame = 0;
  std::vector<CameraFrameView> cameras;  // capture camera order
};

// Distance under which a projected marker claims a centroid of a camera that
// contributed to it when the result records no centroid indices (markers.csv
// keeps only camera names), px.
inline constexpr double kCentroidAssociationRadiusPx = 4.0;

// Builds the view of `frame`: centroids classified by what they became and
// the result's markers projected into every camera. `result` may be null.
FrameView BuildFrameView(const CaptureSnapshot& capture, const ResultSnapshot* result,
                         int frame);

// A polyline in camera `to`'s image along the epipolar curve of pixel
// `pixel_in_from` of camera `from` (the projection of the back-projected ray,
// sampled in depth, so lens distortion bends it as it should). HZ 9.1.
std::vector<Eigen::Vector2d> EpipolarCurve(const Camera& from,
                                           const Eigen::Vector2d& pixel_in_from,
                                           const Camera& to, double min_depth_mm,
                                           double max_depth_mm, int samples = 96);

// The next / previous flagged frame after / before `frame`, or nullopt.
std::optional<int> NextFlaggedFrame(const ResultSnapshot& result, int frame);
std::optional<int> PreviousFlaggedFrame(const ResultSnapshot& result, int frame);

}  // namespace skeltrack::ui
