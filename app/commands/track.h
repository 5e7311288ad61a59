#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <filesystem>
#include <iosfwd>
#include <string>

#include "core/io/capture.h"
#include "core/pipeline/skeleton_tracker.h"
#include "core/tracking/track_controller.h"

namespace skeltrack {

// `skeltrack track CAPTURE --markerset M.toml --seed SEED.csv --no-skeleton -o OUT`:
// labels frame 0 from the seed, tracks through the trial without a skeleton
// (Herda et al. 2.2-2.3, the paper's "simple tracking" baseline: a marker
// whose trajectory breaks stays missing) and writes OUT/markers.csv,
// OUT/labelled.c3d and OUT/report.json (capture-format.md 3).
struct TrackCommandOptions {
  std::string capture;       // capture directory
  std::string markerset;     // markerset.toml: the labels worn
  std::string seed;          // seed.csv: first-frame labelling
  std::string output;        // output directory (created)
  bool no_skeleton = false;  // the baseline; otherwise --model is required
  // Skeleton-based tracking (app/commands/track_model.h): MODEL.json and the
  // tracker's options (its `controller` is taken from `tracking`).
  std::string model;
  SkeletonTrackerOptions skeleton;
  // Progress (frames/s, ETA) on stderr: -1 when stderr is a terminal, 0 off, 1 on.
  int progress = -1;
  TrackControllerOptions tracking;

  // "" when valid, otherwise a readable message.
  std::string Check() const;
};

// Writes DIR/calibration_refined.toml: `capture`'s cameras as refined before
// tracking (RefineCaptureCameras), in the capture's units, for the next
// capture on the same rig.
void WriteRefinedCalibration(const std::filesystem::path& dir, const Capture& capture);

// Runs the command: summary on `out`, seeds not found and errors on `err`.
// `stop` (may be null) ends the run between frames, writing what was done.
// Returns the exit code (0 success, 2 bad input, 1 other failure).
int RunTrack(const TrackCommandOptions& options, std::ostream& out, std::ostream& err,
             const std::atomic<bool>* stop = nullptr);

// Registers `track` with the CLI (Ctrl-C stops it with what was done).
void AddTrackCommand(CLI::App& app, int* exit_code);

}  // namespace skeltrack
