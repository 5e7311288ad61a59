#include "app/commands/inspect.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <ostream>

#include "app/commands/command.h"
#include "core/io/c3d.h"
#include "core/io/capture.h"
#include "core/io/trajectory_io.h"
#include "core/io/trc.h"
#include "core/util/error.h"

namespace skeltrack {
namespace {

namespace fs = std::filesystem;

void PrintTrajectories(const MarkerTrajectories& t, bool per_marker, std::ostream& out) {
  out << fmt::format("markers: {}\n", t.NumMarkers());
  out << fmt::format("frames: {} (first frame {})\n", t.num_frames, t.first_frame);
  out << fmt::format("rate: {:.6g} Hz\n", t.frame_rate_hz);
  if (t.frame_rate_hz > 0) {
    out << fmt::format("duration: {:.3f} s\n", t.num_frames / t.frame_rate_hz);
  }
  size_t valid_total = 0;
  for (uint8_t v : t.valid) valid_total += v;
  const double total = static_cast<double>(t.valid.size());
  out << fmt::format("valid: {:.1f}% of {} samples\n",
                     total > 0 ? 100.0 * valid_total / total : 0.0, t.valid.size());
  if (!per_marker || t.NumMarkers() == 0) return;
  size_t width = 6;
  for (const std::string& l : t.labels) width = std::max(width, l.size());
  out << fmt::format("{:<{}}  {:>7}  {:>7}  {:>5}\n", "marker", width, "valid%", "frames",
                     "gaps");
  for (int m = 0; m < t.NumMarkers(); ++m) {
    int valid = 0;
    int gaps = 0;
    bool seen = false;
    bool in_gap = false;
    for (int f = 0; f < t.num_frames; ++f) {
      if (t.Valid(f, m)) {
        ++valid;
        if (seen && in_gap) ++gaps;  // a gap between two valid stretches
        seen = true;
        in_gap = false;
      } else {
        in_gap = true;
      }
    }
    out << fmt::format("{:<{}}  {:>7.1f}  {:>7}  {:>5}\n", t.labels[m], width,
                       t.num_frames > 0 ? 100.0 * valid / t.num_frames : 0.0, valid,
                       gaps);
  }
}

void PrintCapture(const fs::path& dir, bool per_frame, std::ostream& out) {
  const Capture capture = LoadCapture(dir);
  out << fmt::format("capture: {}\n", capture.name);
  out << fmt::format("cameras: {}\n", capture.NumCameras());
  out << fmt::format("frames: {}\n", capture.NumFrames());
  out << fmt::format("rate: {:.6g} Hz\n", capture.frame_rate_hz);
  out << "units: mm\n";
  size_t width = 6;
  for (const Camera& c : capture.cameras) width = std::max(width, c.name.size());
  out << fmt::format("{:<{}}  {:>11}  {:>9}  {:>5}  {:>7}  {:>5}  {:>10}\n", "camera",
                     width, "size_px", "centroids", "min", "mean", "max", "empty");
  for (int c = 0; c < capture.NumCameras(); ++c) {
    size_t total = 0;
    size_t lo = std::numeric_limits<size_t>::max();
    size_t hi = 0;
    int empty = 0;
    for (const auto& frame : capture.frames) {
      const size_t n = frame[c].size();
      total += n;
      lo = std::min(lo, n);
      hi = std::max(hi, n);
      empty += n == 0;
    }
    if (capture.frames.empty()) lo = 0;
    const Camera& cam = capture.cameras[c];
    out << fmt::format(
        "{:<{}}  {:>11}  {:>9}  {:>5}  {:>7.1f}  {:>5}  {:>10}\n", cam.name, width,
        fmt::format("{}x{}", cam.width_px, cam.height_px), total, lo,
        capture.frames.empty() ? 0.0 : static_cast<double>(total) / capture.frames.size(),
        hi, empty);
  }
  if (!per_frame) return;
  out << "frame";
  for (const Camera& cam : capture.cameras) out << "," << cam.name;
  out << "\n";
  for (int f = 0; f < capture.NumFrames(); ++f) {
    out << f;
    for (int c = 0; c < capture.NumCameras(); ++c)
      out << "," << capture.frames[f][c].size();
    out << "\n";
  }
}

void PrintWarnings(const std::vector<std::string>& warnings, std::ostream& out) {
  for (const std::string& w : warnings) out << "warning: " << w << "\n";
}

}  // namespace

std::string InspectOptions::Check() const {
  if (path.empty()) return "a path is required";
  return "";
}

int RunInspect(const InspectOptions& options, std::ostream& out, std::ostream& err) {
  return RunGuarded("inspect", err, [&]() -> int {
    if (const std::string problem = options.Check(); !problem.empty()) {
      throw InputError("", 0, "path", problem);
    }
    const fs::path path(options.path);
    std::error_code ec;
    if (fs::is_directory(path, ec)) {
      PrintCapture(path, options.per_frame, out);
      return 0;
    }
    if (!fs::exists(path, ec)) throw InputError(options.path, 0, "", "no such file");
    const std::string ext = LowerExtension(path);
    out << fmt::format("file: {}\n", options.path);
    if (ext == ".c3d") {
      const C3dFile c3d = ReadC3dFile(path);
      out << fmt::format("format: c3d ({}, {} data, {} analog values per frame)\n",
                         ToString(c3d.processor), c3d.integer_data ? "integer" : "float",
                         c3d.analog_values_per_frame);
      out << fmt::format("units: mm (file: {})\n", c3d.units);
      PrintWarnings(c3d.warnings, out);
      PrintTrajectories(c3d.trajectories, options.per_marker, out);
    } else if (ext == ".trc") {
      const TrcFile trc = ReadTrcFile(path);
      out << "format: trc\n";
      out << fmt::format("units: mm (file: {})\n", trc.units);
      PrintWarnings(trc.warnings, out);
      PrintTrajectories(trc.trajectories, options.per_marker, out);
    } else if (ext == ".csv") {
      out << "format: markers.csv (no frame rate in the file; 100 Hz assumed)\n";
      out << "units: mm\n";
      PrintTrajectories(ReadTrajectories(path), options.per_marker, out);
    } else {
      throw InputError(options.path, 0, "",
                       fmt::format("cannot inspect '{}' files (.c3d, .trc, .csv or a "
                                   "capture directory)",
                                   ext));
    }
    return 0;
  });
}

void AddInspectCommand(CLI::App& app, int* exit_code) {
  auto options = std::make_shared<InspectOptions>();
  CLI::App* sub = app.add_subcommand(
      "inspect",
      "Summarise a C3D, TRC or markers.csv file (markers, frames, rate, units, "
      "validity per marker) or a capture directory (cameras, centroids per camera)");
  sub->add_option("path", options->path, "File or capture directory")->required();
  sub->add_flag("--frames", options->per_frame,
                "Capture directory: also list centroids per frame per camera (CSV)");
  auto no_markers = std::make_shared<bool>(false);
  sub->add_flag("--no-markers", *no_markers,
                "Trajectories: leave out the per-marker validity table");
  sub->callback([options, no_markers, exit_code] {
    options->per_marker = !*no_markers;
    *exit_code = RunInspect(*options, std::cout, std::cerr);
  });
}

}  // namespace skeltrack
