#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <iosfwd>
#include <string>

#include "core/calibration/calibrator.h"
#include "core/calibration/reattach.h"
#include "core/tracking/track_controller.h"

namespace skeltrack {

// `skeltrack calibrate`: the skeleton-and-marker model from a calibration
// motion (Herda et al. 3.1-3.3, issue 5). Either a capture (reconstructed and
// tracked without a skeleton by core/tracking's TrackController from the
// seed) or labelled trajectories (--markers .c3d/.trc/markers.csv).
struct CalibrateCommandOptions {
  std::string capture;    // capture directory, or empty with --markers
  std::string markers;    // labelled trajectories, or empty with a capture
  std::string markerset;  // markerset.toml (required)
  std::string seed;       // seed.csv (required with a capture)
  std::string output;     // MODEL.json to write
  std::string report;     // report directory, or empty
  std::string bvh;        // skeleton.bvh of the fitted motion (default: DIR/skeleton.bvh)
  std::string skeleton;   // skeleton TOML (default: the default skeleton)
  // A simulator's truth directory (subject.json, joints.csv): the model is
  // scored against it (bones, marker distances, joint centres per frame).
  std::string truth;
  // MODEL.review.json (core/calibration/joint_review.h): a reviewer's
  // per-joint verdicts, applied to calibration.joint_reviews; "" for none.
  std::string review;
  int start_frame = 0;    // first frame of the motion used
  int num_frames = -1;    // frames used, -1: to the end
  int frame_stride = 1;   // use every n-th frame of the input
  int motion_stride = 1;  // fit every n-th frame for the BVH and motion residuals
  // Progress (phase, steps) on stderr: -1 when stderr is a terminal, 0 off, 1 on.
  int progress = -1;
  // Held-out frames of the input (0 frames: none), fitted with the model
  // after calibration to measure its whole-motion residual on motion it was
  // not calibrated on (every motion_stride-th frame).
  int heldout_start = 0;
  int heldout_frames = 0;
  CalibrationOptions calibration;
  TrackControllerOptions tracking;
  ReattachOptions reattach;  // re-attachment of lost markers (capture input)

  // "" when valid, otherwise a readable message.
  std::string Check() const;
};

// Runs the command: a summary on `out` (joint methods, bone lengths, marker
// residuals), errors as one line on `err`. Returns 0, 2 for bad input, 1
// for another failure, 130 when `stop` (may be null: Ctrl-C, a cancel button)
// ended it: then MODEL.json is not written when the calibration itself was
// stopped, and the report and BVH are not written when the motion fit after
// it was. `progress` (may be empty) gets the calibration's progress.
int RunCalibrate(const CalibrateCommandOptions& options, std::ostream& out,
                 std::ostream& err, const std::atomic<bool>* stop = nullptr,
                 const CalibrationProgressCallback& progress = {});

// Registers `calibrate` with the CLI; its callback stores the exit code.
void AddCalibrateCommand(CLI::App& app, int* exit_code);

}  // namespace skeltrack
