#pragma once

#include <CLI/CLI.hpp>
#include <iosfwd>
#include <string>
#include <vector>

#include "core/evaluation/evaluation.h"

namespace skeltrack {

// `skeltrack evaluate CAPTURE OUT`: scores a track output (OUT/markers.csv)
// against the capture's truth (CAPTURE/truth) and, when given, a calibration
// model against CAPTURE/truth/subject.json; prints a table and writes
// OUT/evaluation.json (issue 3). `skeltrack evaluate CAPTURE OUT_A OUT_B ...`
// (or --compare OUT_B) scores every output the same way, writes each one's
// evaluation.json and prints them side by side per marker (issue 6).
struct EvaluateCommandOptions {
  std::string capture;               // the simulated capture directory (with truth/)
  std::string output;                // the track output directory
  std::vector<std::string> compare;  // more track output directories, side by side
  std::string result;                // markers.csv to score (default OUT/markers.csv)
  std::string model;                 // MODEL.json to score (optional)
  std::string json;  // where to write the JSON (default OUT/evaluation.json)
  EvaluationOptions evaluation;

  std::string Check() const;
};

// Scores and writes; the table goes to `out`, errors as one line on `err`.
// Returns the exit code (0 success, 2 bad input, 1 other failure).
int RunEvaluate(const EvaluateCommandOptions& options, std::ostream& out,
                std::ostream& err);

// Registers `evaluate` with the CLI; its callback stores the exit code.
void AddEvaluateCommand(CLI::App& app, int* exit_code);

}  // namespace skeltrack
