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

}  // namespace skeltrack::ui
