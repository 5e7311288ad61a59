#pragma once

#include <filesystem>

namespace skeltrack::ui {

// Paths of a capture made for the studio's tests.
struct StudioFixture {
  std::filesystem::path capture_dir;  // capture.toml, truth/, markerset.toml, seed.csv
  std::filesystem::path result_dir;   // capture_dir/out: markers.csv, report.json
};

// Writes a small deterministic capture for the studio's tests and
// development: a ring of `num_cameras` cameras around `num_markers` points in
// smooth motion (core/reconstruction/synthetic_scene.h) with noise, dropouts
// and ghosts, its truth, a marker set (markers attached to the default
// skeleton's joints in turn), the frame-0 seed, and a track result made by
// the engine's TrackController (no skeleton). Returns the paths.
StudioFixture WriteStudioFixture(const std::filesystem::path& dir, int num_cameras = 6,
                                 int num_markers = 14, int num_frames = 150);

// A capture tracked with the skeleton, for the studio's skeleton tests.
struct SkeletonFixture {
  std::filesystem::path capture_dir;  // the procedural subject's karate, simulated
  std::filesystem::path result_dir;   // capture_dir/out: `track --model` output
  std::filesystem::path model_path;   // dir/MODEL.json the track used
};

// Simulates `num_frames` of the procedural subject's karate (`skeltrack
// simulate --subject default`, 8 cameras), writes the subject's exact
// skeleton-and-marker model as MODEL.json (bone lengths and marker offsets of
// the default subject, the model calibration would estimate) and tracks the
// capture with it (`skeltrack track --model`). Throws on failure.
SkeletonFixture WriteSkeletonFixture(const std::filesystem::path& dir,
                                     int num_frames = 120);

// Simulates a short calibration motion of the procedural subject (each joint
// in turn, 50 Hz, twice the speed, `num_frames`) for the calibrate run.
std::filesystem::path WriteCalibrationCapture(const std::filesystem::path& dir,
                                              int num_frames = 500);

}  // namespace skeltrack::ui
