#pragma once

#include <CLI/CLI.hpp>
#include <iosfwd>
#include <string>

#include "core/simulation/motion_generator.h"
#include "core/simulation/procedural_subject.h"
#include "core/simulation/rig.h"
#include "core/simulation/simulator.h"

namespace skeltrack {

// `skeltrack simulate`: renders a capture directory with its ground truth
// (capture-format.md 1 and 4) from a labelled trial (C3D/TRC + marker set) or
// from the procedural subject and one of its motions (issue 3).
struct SimulateCommandOptions {
  std::string trial;                   // .c3d/.trc/.csv labelled trajectories, or empty
  std::string marker_set;              // markerset.toml for --trial
  std::string subject;                 // "default" for the procedural subject, or empty
  std::string motion = "calibration";  // calibration | karate | jump | walk
  int start_frame = 0;                 // first frame of the trial (or motion) used
  int num_frames = -1;                 // frames used; -1: to the end
  int stride = 1;                      // every stride-th of those frames (a lower rate)
  std::string calibration;  // calibration.toml to use instead of a generated rig
  std::string output;       // the capture directory to write
  std::string name;         // capture name (default: the output folder's name)
  SimulatorOptions simulator;
  RigOptions rig;
  SubjectOptions subject_options;
  MotionOptions motion_options;

  // "" when valid, otherwise a readable message.
  std::string Check() const;
};

// Runs the simulation and writes the capture; prints a summary (visibility,
// centroid counts, marker-frames per second) to `out`, errors as one line on
// `err`. Returns the exit code (0 success, 2 bad input, 1 other failure).
int RunSimulate(const SimulateCommandOptions& options, std::ostream& out,
                std::ostream& err);

// Registers `simulate` with the CLI; its callback stores the exit code.
void AddSimulateCommand(CLI::App& app, int* exit_code);

}  // namespace skeltrack
