#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/io/marker_trajectories.h"

namespace skeltrack {

// Ground truth written beside a simulated capture (capture-format.md section 4).
// skeltrack never reads it while tracking; only `evaluate` and the tests do.

// truth/markers.csv: frame,label,x,y,z (mm). Only valid (frame, marker) pairs
// are written: a gap of the source trial has no truth row.
void WriteTruthMarkers(const std::filesystem::path& path,
                       const MarkerTrajectories& markers);
// Reads truth/markers.csv: labels in first-seen order, frames 0 .. max(frame),
// rows absent from the file invalid. Throws InputError naming file, line, field.
MarkerTrajectories ReadTruthMarkers(const std::filesystem::path& path);

// What a truth centroid came from: a marker, a ghost reflection, or several
// markers whose images fused into one blob.
enum class TruthCentroidKind { kMarker, kGhost, kMerged };
std::string_view ToString(TruthCentroidKind kind);

// The label column of truth/centroids.csv parsed: "LSHO" (kMarker, {LSHO}),
// "ghost" (kGhost, {}), "merged:A+B" (kMerged, {A, B}).
struct TruthCentroidLabel {
  TruthCentroidKind kind = TruthCentroidKind::kMarker;
  std::vector<std::string> markers;
};
// Throws InputError (file/line/field left to the caller's context) when the
// label is empty or a merged label names fewer than two markers.
TruthCentroidLabel ParseTruthCentroidLabel(std::string_view label);
// Inverse of ParseTruthCentroidLabel.
std::string FormatTruthCentroidLabel(const TruthCentroidLabel& label);

// One row of truth/centroids.csv: a centroid of centroids.csv (distorted px)
// with the label it came from.
struct TruthCentroid {
  int frame = 0;
  int camera = 0;  // index into TruthCentroids::camera_names
  Eigen::Vector2d position_px = Eigen::Vector2d::Zero();
  std::string label;  // marker label, "ghost" or "merged:A+B"
};

// truth/centroids.csv in memory. Rows are kept in file order; within one
// (frame, camera) that order is the order of centroids.csv, so the k-th row of
// a (frame, camera) is centroid k of that camera's frame list in the capture.
struct TruthCentroids {
  std::vector<std::string> camera_names;
  std::vector<TruthCentroid> rows;

  // Index of a camera name, or -1.
  int CameraIndex(const std::string& name) const;
};

// frame,camera,x,y,label; coordinates written with enough digits (1e-4 px) to
// be matched to centroids.csv exactly.
void WriteTruthCentroids(const std::filesystem::path& path, const TruthCentroids& truth);
// Camera names in first-seen order unless `camera_names` is given (then an
// unknown camera is an InputError naming file, line and field).
TruthCentroids ReadTruthCentroids(const std::filesystem::path& path,
                                  const std::vector<std::string>& camera_names = {});

}  // namespace skeltrack
