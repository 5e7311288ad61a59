#include "core/io/trc.h"

#include <fmt/format.h>
#include <glog/logging.h>

#include <charconv>
#include <cmath>
#include <optional>
#include <sstream>

#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace skeltrack {
namespace {

bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

std::string_view Trim(std::string_view s) {
  while (!s.empty() && IsBlank(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsBlank(s.back())) s.remove_suffix(1);
  return s;
}

// Whitespace-separated tokens (runs of tabs/blanks count as one separator).
std::vector<std::string_view> Tokens(std::string_view line) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsBlank(line[i])) ++i;
    const size_t start = i;
    while (i < line.size() && !IsBlank(line[i])) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

// Tab-separated cells, each trimmed; empty cells kept (they mean "missing").
std::vector<std::string_view> Cells(std::string_view line) {
  std::vector<std::string_view> out;
  size_t start = 0;
  for (;;) {
    const size_t tab = line.find('\t', start);
    if (tab == std::string_view::npos) {
      out.push_back(Trim(line.substr(start)));
      return out;
    }
    out.push_back(Trim(line.substr(start, tab - start)));
    start = tab + 1;
  }
}

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::optional<double> ParseDouble(std::string_view s) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double v = 0.0;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

double MmPerUnit(std::string_view units, const std::string& file, int line) {
  const std::string u = Lower(units);
  if (u == "mm" || u == "millimeters" || u == "millimetres") return 1.0;
  if (u == "cm" || u == "centimeters" || u == "centimetres") return 10.0;
  if (u == "m" || u == "meters" || u == "metres") return 1000.0;
  throw InputError(file, line, "Units",
                   fmt::format("unknown length unit '{}' (mm, cm or m)", units));
}

}  // namespace

TrcFile ParseTrc(std::string_view text, const std::string& file) {
  TrcFile trc;
  std::vector<std::string_view> lines;
  for (size_t pos = 0; pos <= text.size();) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    pos = end + 1;
  }
  auto line_at = [&](int number) -> std::string_view {
    return number <= static_cast<int>(lines.size()) ? lines[number - 1]
                                                    : std::string_view();
  };
  if (lines.size() < 5) {
    throw InputError(file, static_cast<int>(lines.size()), "header",
                     "file ends inside the 5-line TRC header");
  }
  if (Trim(line_at(1)).substr(0, 12) != "PathFileType") {
    throw InputError(file, 1, "PathFileType",
                     "not a TRC file (first line must start with PathFileType)");
  }
  const std::vector<std::string_view> keys = Tokens(line_at(2));
  const std::vector<std::string_view> values = Tokens(line_at(3));
  auto value_of = [&](std::string_view key, bool required) -> std::optional<std::string> {
    for (size_t i = 0; i < keys.size(); ++i) {
      if (Lower(keys[i]) == Lower(key)) {
        if (i < values.size()) return std::string(values[i]);
        break;
      }
    }
    if (required) {
      throw InputError(file, 3, std::string(key), "missing header value");
    }
    return std::nullopt;
  };
  auto number_of = [&](std::string_view key, bool required) -> std::optional<double> {
    const std::optional<std::string> s = value_of(key, required);
    if (!s) return std::nullopt;
    const std::optional<double> v = ParseDouble(*s);
    if (!v || !std::isfinite(*v)) {
      throw InputError(file, 3, std::string(key), fmt::format("not a number: '{}'", *s));
    }
    return v;
  };
  const double rate = *number_of("DataRate", true);
  if (rate <= 0) {
    throw InputError(file, 3, "DataRate", fmt::format("must be > 0, is {}", rate));
  }
  trc.camera_rate_hz = number_of("CameraRate", false).value_or(rate);
  const double declared_frames = *number_of("NumFrames", true);
  const double declared_markers = *number_of("NumMarkers", true);
  if (declared_frames < 0 || declared_markers < 0) {
    throw InputError(file, 3, declared_frames < 0 ? "NumFrames" : "NumMarkers",
                     "must not be negative");
  }
  trc.units = *value_of("Units", true);
  const double mm_per_unit = MmPerUnit(trc.units, file, 3);

  // Marker names: the non-empty cells of line 4 after Frame# and Time, so that
  // padded or doubled tabs between names do not shift them.
  std::vector<std::string> names;
  {
    std::vector<std::string_view> cells = Cells(line_at(4));
    std::vector<std::string_view> nonempty;
    for (std::string_view c : cells) {
      if (!c.empty()) nonempty.push_back(c);
    }
    if (nonempty.size() < 2 || Lower(nonempty[0]) != "frame#" ||
        Lower(nonempty[1]) != "time") {
      throw InputError(file, 4, "Frame#",
                       "marker name row must start with Frame# and Time");
    }
    for (size_t i = 2; i < nonempty.size(); ++i) names.emplace_back(nonempty[i]);
  }
  if (static_cast<double>(names.size()) != declared_markers) {
    trc.warnings.push_back(
        fmt::format("NumMarkers = {} but the name row has {} names; "
                    "using the names",
                    declared_markers, names.size()));
  }
  const int num_markers = static_cast<int>(names.size());

  MarkerTrajectories& t = trc.trajectories;
  t.labels = names;
  t.descriptions.assign(names.size(), "");
  t.frame_rate_hz = rate;
  struct Row {
    int line;
    std::vector<std::string_view> cells;
  };
  std::vector<Row> rows;
  for (int number = 6; number <= static_cast<int>(lines.size()); ++number) {
    const std::string_view line = line_at(number);
    if (Trim(line).empty()) continue;
    rows.push_back(Row{
        number, line.find('\t') == std::string_view::npos ? Tokens(line) : Cells(line)});
  }
  t.Resize(static_cast<int>(rows.size()));
  const size_t needed = 2 + 3 * static_cast<size_t>(num_markers);
  bool warned_extra = false;
  bool warned_gap = false;
  int previous_frame = -1;
  size_t zero_samples = 0;
  for (size_t r = 0; r < rows.size(); ++r) {
    const Row& row = rows[r];
    if (row.cells.size() < needed) {
      const size_t missing = row.cells.size();
      const std::string field =
          missing < 2
              ? (missing == 0 ? "Frame#" : "Time")
              : fmt::format("{} {}", names[(missing - 2) / 3], "XYZ"[(missing - 2) % 3]);
      throw InputError(file, row.line, field,
                       fmt::format("missing column (row has {} cells, {} needed)",
                                   row.cells.size(), needed));
    }
    if (!warned_extra) {
      for (size_t c = needed; c < row.cells.size(); ++c) {
        if (!row.cells[c].empty()) {
          trc.warnings.push_back(fmt::format(
              "line {}: {} data columns beyond the {} named markers are ignored",
              row.line, row.cells.size() - needed, num_markers));
          warned_extra = true;
          break;
        }
      }
    }
    const std::string_view frame_text = row.cells[0];
    long long frame_number = 0;
    {
      auto [ptr, ec] = std::from_chars(
          frame_text.data(), frame_text.data() + frame_text.size(), frame_number);
      if (frame_text.empty() || ec != std::errc() ||
          ptr != frame_text.data() + frame_text.size()) {
        throw InputError(file, row.line, "Frame#",
                         fmt::format("not an integer: '{}'", frame_text));
      }
      if (frame_number < 0 || frame_number > (1LL << 30)) {
        throw InputError(file, row.line, "Frame#",
                         fmt::format("frame number {} out of range", frame_number));
      }
    }
    const std::optional<double> time = ParseDouble(row.cells[1]);
    if (!time || !std::isfinite(*time)) {
      throw InputError(file, row.line, "Time",
                       fmt::format("not a number: '{}'", row.cells[1]));
    }
    if (r == 0) t.first_frame = static_cast<int>(frame_number);
    if (previous_frame >= 0 && frame_number != previous_frame + 1 && !warned_gap) {
      trc.warnings.push_back(
          fmt::format("line {}: Frame# jumps from {} to {}; rows are "
                      "read as consecutive frames",
                      row.line, previous_frame, frame_number));
      warned_gap = true;
    }
    previous_frame = static_cast<int>(frame_number);
    for (int m = 0; m < num_markers; ++m) {
      double xyz[3];
      int present = 0;
      for (int k = 0; k < 3; ++k) {
        const std::string_view cell = row.cells[2 + 3 * m + k];
        if (cell.empty() || Lower(cell) == "nan") continue;
        const std::optional<double> v = ParseDouble(cell);
        if (!v || !std::isfinite(*v)) {
          throw InputError(file, row.line, fmt::format("{} {}", names[m], "XYZ"[k]),
                           fmt::format("not a number: '{}'", cell));
        }
        xyz[k] = *v;
        ++present;
      }
      if (present == 0) continue;
      if (present != 3) {
        throw InputError(file, row.line, names[m],
                         "some but not all of X, Y, Z are given");
      }
      if (xyz[0] == 0 && xyz[1] == 0 && xyz[2] == 0) {
        ++zero_samples;  // the zero-fill convention for gaps, as in C3D
        continue;
      }
      const size_t idx = t.Index(static_cast<int>(r), m);
      t.valid[idx] = 1;
      t.positions_mm[idx] = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]) * mm_per_unit;
      t.residuals[idx] = 0.0f;
    }
  }
  if (zero_samples > 0) {
    trc.warnings.push_back(
        fmt::format("{} samples at exactly (0, 0, 0) are read as gaps "
                    "(the zero-fill convention for missing markers)",
                    zero_samples));
  }
  if (static_cast<double>(rows.size()) != declared_frames) {
    trc.warnings.push_back(
        fmt::format("NumFrames = {} but the file has {} data rows; "
                    "using the rows",
                    declared_frames, rows.size()));
  }
  for (const std::string& w : trc.warnings) VLOG(1) << file << ": " << w;
  return trc;
}

TrcFile ReadTrcFile(const std::filesystem::path& path) {
  return ParseTrc(ReadFileToString(path), path.string());
}

MarkerTrajectories ReadTrc(const std::filesystem::path& path) {
  return ReadTrcFile(path).trajectories;
}

std::string SerializeTrc(const MarkerTrajectories& t, const std::string& path_name) {
  const int n = t.NumMarkers();
  const size_t samples = static_cast<size_t>(std::max(t.num_frames, 0)) * t.labels.size();
  if (t.positions_mm.size() != samples || t.valid.size() != samples) {
    throw InputError("", 0, "trajectories",
                     fmt::format("{} frames x {} markers but {} positions", t.num_frames,
                                 n, t.positions_mm.size()));
  }
  std::string out;
  out += fmt::format("PathFileType\t4\t(X/Y/Z)\t{}\n", path_name);
  out +=
      "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
      "OrigDataStartFrame\tOrigNumFrames\n";
  out += fmt::format("{}\t{}\t{}\t{}\tmm\t{}\t{}\t{}\n", t.frame_rate_hz, t.frame_rate_hz,
                     t.num_frames, n, t.frame_rate_hz, t.first_frame, t.num_frames);
  out += "Frame#\tTime";
  for (const std::string& label : t.labels) out += "\t" + label + "\t\t";
  out += "\n\t";
  for (int m = 1; m <= n; ++m) out += fmt::format("\tX{0}\tY{0}\tZ{0}", m);
  out += "\n\n";
  for (int f = 0; f < t.num_frames; ++f) {
    const double time_s = t.frame_rate_hz > 0 ? f / t.frame_rate_hz : 0.0;
    out += fmt::format("{}\t{}", t.first_frame + f, time_s);
    for (int m = 0; m < n; ++m) {
      const size_t idx = t.Index(f, m);
      const Eigen::Vector3d& p = t.positions_mm[idx];
      if (t.valid[idx] && p.allFinite()) {
        out += fmt::format("\t{}\t{}\t{}", p.x(), p.y(), p.z());
      } else {
        out += "\t\t\t";
      }
    }
    out += "\n";
  }
  return out;
}

void WriteTrc(const std::filesystem::path& path, const MarkerTrajectories& trajectories) {
  std::string text;
  try {
    text = SerializeTrc(trajectories, path.filename().string());
  } catch (const InputError& e) {
    throw InputError(path.string(), 0, "", e.what());
  }
  WriteFileAtomically(path, text);
}

}  // namespace skeltrack
