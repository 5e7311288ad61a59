#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace skeltrack {

// How a marker's position in a frame was obtained (capture-format.md 3).
enum class MarkerSource {
  kTrinocular,
  kBinocular,
  kTracked,
  kMonocular,
  kClosestLimb,
  kBound,
  kPredicted,
  kEdited,
  kMissing,
};
std::string_view ToString(MarkerSource source);
std::optional<MarkerSource> MarkerSourceFromString(std::string_view text);

// One label in one frame.
struct LabelledPoint {
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();
  MarkerSource source = MarkerSource::kMissing;
  double residual_px = std::numeric_limits<double>::quiet_NaN();  // NaN: none
  std::vector<int> cameras;  // indices into TrackResult::camera_names
  // (camera, centroid index in that camera's frame list) that made the point;
  // empty when unknown. Used to score stereo matches against truth.
  std::vector<std::pair<int, int>> centroids;
  bool flagged = false;  // something doubtful happened (review queue)
};

// The labelled output of a track run: every label in every frame.
struct TrackResult {
  std::vector<std::string> labels;
  std::vector<std::string> camera_names;
  int num_frames = 0;
  double frame_rate_hz = 100.0;
  std::vector<LabelledPoint> points;  // [frame * labels.size() + label]

  int NumLabels() const { return static_cast<int>(labels.size()); }
  void Resize(int frames) {
    num_frames = frames;
    points.assign(static_cast<size_t>(frames) * labels.size(), LabelledPoint{});
  }
  LabelledPoint& At(int frame, int label) {
    return points[static_cast<size_t>(frame) * labels.size() + label];
  }
  const LabelledPoint& At(int frame, int label) const {
    return points[static_cast<size_t>(frame) * labels.size() + label];
  }
  int FindLabel(const std::string& label) const;
};

// markers.csv: frame,label,x,y,z,source,residual,cameras (cameras ';'-joined).
void WriteMarkersCsv(const std::filesystem::path& path, const TrackResult& result);
// Reads markers.csv; labels in first-seen order, camera names as they appear.
// Missing (frame, label) rows are `missing`. Throws InputError on bad rows.
TrackResult ReadMarkersCsv(const std::filesystem::path& path);

}  // namespace skeltrack
