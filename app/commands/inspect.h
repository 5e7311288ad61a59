#pragma once

#include <CLI/CLI.hpp>
#include <iosfwd>
#include <string>

namespace skeltrack {

// `skeltrack inspect PATH`: what a C3D, TRC, markers.csv or capture directory
// holds (markers or cameras, frames, rate, units, validity per marker or
// centroids per camera).
struct InspectOptions {
  std::string path;        // a .c3d/.trc/.csv file or a capture directory
  bool per_frame = false;  // capture: also print centroids per frame per camera
  bool per_marker = true;  // trajectories: print the per-marker validity table

  // "" when valid, otherwise a readable message.
  std::string Check() const;
};

// Prints the summary to `out`; errors as one line on `err`. Returns the exit
// code (0 success, 2 bad input, 1 other failure).
int RunInspect(const InspectOptions& options, std::ostream& out, std::ostream& err);

// Registers `inspect` with the CLI; its callback stores the exit code.
void AddInspectCommand(CLI::App& app, int* exit_code);

}  // namespace skeltrack
