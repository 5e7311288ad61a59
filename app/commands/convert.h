#pragma once

#include <CLI/CLI.hpp>
#include <iosfwd>
#include <string>

namespace skeltrack {

// `skeltrack convert IN OUT`: labelled trajectories between C3D, TRC and
// markers.csv, chosen by extension. C3D to C3D keeps every parameter group
// and the analog samples of the input.
struct ConvertOptions {
  std::string input;
  std::string output;
  // Frame rate to write, Hz; 0 keeps the input's (markers.csv carries none:
  // its trajectories get 100 Hz unless this is set). Range [0, 1e6].
  double frame_rate_hz = 0.0;

  // "" when valid, otherwise a readable message.
  std::string Check() const;
};

// Converts; one line of summary on `out`, errors as one line on `err`.
// Returns the exit code (0 success, 2 bad input, 1 other failure).
int RunConvert(const ConvertOptions& options, std::ostream& out, std::ostream& err);

// Registers `convert` with the CLI; its callback stores the exit code.
void AddConvertCommand(CLI::App& app, int* exit_code);

}  // namespace skeltrack
