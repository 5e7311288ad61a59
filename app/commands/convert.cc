#include "app/commands/convert.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <ostream>

#include "app/commands/command.h"
#include "core/io/c3d.h"
#include "core/io/trajectory_io.h"
#include "core/util/error.h"

namespace skeltrack {
namespace {

bool KnownExtension(const std::string& ext) {
  return ext == ".c3d" || ext == ".trc" || ext == ".csv";
}

}  // namespace

std::string ConvertOptions::Check() const {
  if (input.empty() || output.empty()) return "an input and an output path are required";
  for (const std::string* p : {&input, &output}) {
    const std::string ext = LowerExtension(*p);
    if (!KnownExtension(ext)) {
      return fmt::format("'{}': unknown extension '{}' (.c3d, .trc or .csv)", *p, ext);
    }
  }
  std::error_code ec;
  if (std::filesystem::equivalent(input, output, ec)) {
    return "input and output are the same file";
  }
  if (!(frame_rate_hz >= 0.0 && frame_rate_hz <= 1e6)) {
    return fmt::format("frame-rate = {} is outside [0, 1e6] Hz", frame_rate_hz);
  }
  return "";
}

int RunConvert(const ConvertOptions& options, std::ostream& out, std::ostream& err) {
  return RunGuarded("convert", err, [&]() -> int {
    if (const std::string problem = options.Check(); !problem.empty()) {
      throw InputError("", 0, "", problem);
    }
    const std::string in_ext = LowerExtension(options.input);
    const std::string out_ext = LowerExtension(options.output);
    MarkerTrajectories written;
    if (in_ext == ".c3d" && out_ext == ".c3d") {
      // Keep every parameter group and the analog samples.
      C3dFile c3d = ReadC3dFile(options.input);
      if (options.frame_rate_hz > 0)
        c3d.trajectories.frame_rate_hz = options.frame_rate_hz;
      WriteC3dFile(options.output, c3d);
      written = std::move(c3d.trajectories);
    } else {
      written = ReadTrajectories(options.input);
      if (options.frame_rate_hz > 0) written.frame_rate_hz = options.frame_rate_hz;
      WriteTrajectories(options.output, written);
    }
    size_t valid = 0;
    for (uint8_t v : written.valid) valid += v;
    out << fmt::format("wrote {}: {} markers, {} frames at {:.6g} Hz, {} valid samples\n",
                       options.output, written.NumMarkers(), written.num_frames,
                       written.frame_rate_hz, valid);
    return 0;
  });
}

void AddConvertCommand(CLI::App& app, int* exit_code) {
  auto options = std::make_shared<ConvertOptions>();
  CLI::App* sub =
      app.add_subcommand("convert",
                         "Convert labelled trajectories between C3D, TRC and markers.csv "
                         "(by extension)");
  sub->add_option("input", options->input, "Input .c3d, .trc or .csv")->required();
  sub->add_option("output", options->output, "Output .c3d, .trc or .csv")->required();
  sub->add_option("--frame-rate", options->frame_rate_hz,
                  "Frame rate to write, Hz (0: the input's; markers.csv has none)")
      ->check(CLI::Range(0.0, 1e6));
  sub->callback(
      [options, exit_code] { *exit_code = RunConvert(*options, std::cout, std::cerr); });
}

}  // namespace skeltrack
