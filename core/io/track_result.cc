#include "core/io/track_result.h"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <map>
#include <ostream>
#include <unordered_map>

#include "core/util/atomic_file.h"
#include "core/util/csv.h"
#include "core/util/error.h"

namespace skeltrack {
namespace {

constexpr std::array<std::pair<MarkerSource, std::string_view>, 9> kSourceNames = {{
    {MarkerSource::kTrinocular, "trinocular"},
    {MarkerSource::kBinocular, "binocular"},
    {MarkerSource::kTracked, "tracked"},
    {MarkerSource::kMonocular, "monocular"},
    {MarkerSource::kClosestLimb, "closest_limb"},
    {MarkerSource::kBound, "bound"},
    {MarkerSource::kPredicted, "predicted"},
    {MarkerSource::kEdited, "edited"},
    {MarkerSource::kMissing, "missing"},
}};

std::string_view WithoutSubject(std::string_view label) {
  const size_t colon = label.rfind(':');
  return colon == std::string_view::npos ? label : label.substr(colon + 1);
}

}  // namespace

std::string_view ToString(MarkerSource source) {
  for (const auto& [s, name] : kSourceNames) {
    if (s == source) return name;
  }
  return "missing";
}

std::optional<MarkerSource> MarkerSourceFromString(std::string_view text) {
  for (const auto& [s, name] : kSourceNames) {
    if (name == text) return s;
  }
  return std::nullopt;
}

int TrackResult::FindLabel(const std::string& label) const {
  for (int i = 0; i < NumLabels(); ++i) {
    if (labels[i] == label) return i;
  }
  const std::string_view wanted = WithoutSubject(label);
  for (int i = 0; i < NumLabels(); ++i) {
    if (WithoutSubject(labels[i]) == wanted) return i;
  }
  return -1;
}

void WriteMarkersCsv(const std::filesystem::path& path, const TrackResult& result) {
  const size_t expected =
      static_cast<size_t>(std::max(result.num_frames, 0)) * result.labels.size();
  if (result.points.size() != expected) {
    throw InputError(path.string(), 0, "points",
                     fmt::format("{} frames x {} labels but {} points", result.num_frames,
                                 result.labels.size(), result.points.size()));
  }
  WriteFileAtomically(path, [&](std::ostream& out) {
    out << "frame,label,x,y,z,source,residual,cameras\n";
    std::string line;
    for (int f = 0; f < result.num_frames; ++f) {
      for (int l = 0; l < result.NumLabels(); ++l) {
        const LabelledPoint& p = result.At(f, l);
        const bool missing =
            p.source == MarkerSource::kMissing || !p.position_mm.allFinite();
        line = fmt::format("{},{},", f, CsvEscape(result.labels[l]));
        if (missing) {
          line += ",,";
        } else {
          line += fmt::format("{},{},{}", p.position_mm.x(), p.position_mm.y(),
                              p.position_mm.z());
        }
        line += ",";
        line += missing ? "missing" : ToString(p.source);
        line += ",";
        if (!missing && std::isfinite(p.residual_px))
          line += fmt::format("{}", p.residual_px);
        line += ",";
        for (size_t c = 0; c < p.cameras.size(); ++c) {
          const int cam = p.cameras[c];
          if (c > 0) line += ";";
          line += cam >= 0 && cam < static_cast<int>(result.camera_names.size())
                      ? result.camera_names[cam]
                      : fmt::format("cam_{}", cam);
        }
        line += "\n";
        out << line;
      }
    }
  });
}

TrackResult ReadMarkersCsv(const std::filesystem::path& path) {
  const CsvTable table = CsvTable::Read(path.string());
  const int c_frame = table.RequireColumn("frame");
  const int c_label = table.RequireColumn("label");
  const int c_x = table.RequireColumn("x");
  const int c_y = table.RequireColumn("y");
  const int c_z = table.RequireColumn("z");
  const int c_source = table.RequireColumn("source");
  const std::optional<int> c_residual = table.FindColumn("residual");
  const std::optional<int> c_cameras = table.FindColumn("cameras");

  struct Parsed {
    int frame;
    int label;
    LabelledPoint point;
  };
  TrackResult result;
  std::unordered_map<std::string, int> label_index;
  std::unordered_map<std::string, int> camera_index;
  std::vector<Parsed> parsed;
  parsed.reserve(table.rows().size());
  int max_frame = -1;
  for (const CsvTable::Row& row : table.rows()) {
    const long long frame = table.Integer(row, c_frame);
    if (frame < 0 || frame > (1LL << 30)) {
      throw InputError(table.file(), row.line, "frame",
                       fmt::format("frame {} out of range (0-based, >= 0)", frame));
    }
    const std::string label(table.Text(row, c_label));
    if (label.empty()) throw InputError(table.file(), row.line, "label", "empty label");
    auto [it, inserted] = label_index.emplace(label, result.NumLabels());
    if (inserted) result.labels.push_back(label);
    Parsed p{static_cast<int>(frame), it->second, LabelledPoint{}};
    const std::string_view source_text = table.Text(row, c_source);
    const std::optional<MarkerSource> source = MarkerSourceFromString(source_text);
    if (!source) {
      throw InputError(table.file(), row.line, "source",
                       fmt::format("unknown source '{}'", source_text));
    }
    p.point.source = *source;
    if (*source != MarkerSource::kMissing) {
      p.point.position_mm = Eigen::Vector3d(
          table.Double(row, c_x), table.Double(row, c_y), table.Double(row, c_z));
      if (c_residual) {
        if (std::optional<double> r = table.OptionalDouble(row, *c_residual)) {
          if (*r < 0) {
            throw InputError(table.file(), row.line, "residual",
                             fmt::format("negative residual {}", *r));
          }
          p.point.residual_px = *r;
        }
      }
    } else {
      // A missing point has no coordinates; anything there is a contradiction.
      for (int c : {c_x, c_y, c_z}) {
        if (c < static_cast<int>(row.fields.size()) && !row.fields[c].empty()) {
          throw InputError(table.file(), row.line, table.header()[c],
                           "a 'missing' row must leave x, y, z empty");
        }
      }
    }
    if (c_cameras && *c_cameras < static_cast<int>(row.fields.size())) {
      std::string_view cams = row.fields[*c_cameras];
      while (!cams.empty()) {
        const size_t semi = cams.find(';');
        std::string_view name = cams.substr(0, semi);
        while (!name.empty() && name.front() == ' ') name.remove_prefix(1);
        while (!name.empty() && name.back() == ' ') name.remove_suffix(1);
        if (name.empty()) {
          throw InputError(table.file(), row.line, "cameras",
                           "empty camera name in the ';'-separated list");
        }
        auto [cit, cinserted] = camera_index.emplace(
            std::string(name), static_cast<int>(camera_index.size()));
        if (cinserted) result.camera_names.emplace_back(name);
        p.point.cameras.push_back(cit->second);
        if (semi == std::string_view::npos) break;
        cams.remove_prefix(semi + 1);
      }
    }
    max_frame = std::max(max_frame, p.frame);
    parsed.push_back(std::move(p));
  }
  // markers.csv lists every label in every frame; a frame number far beyond
  // what the rows could fill is a typo, not a reason to allocate gigabytes.
  const size_t implied = static_cast<size_t>(max_frame + 1) * result.labels.size();
  if (implied > 64 * parsed.size() + (1u << 20)) {
    throw InputError(
        table.file(), 0, "frame",
        fmt::format("frame numbers up to {} with {} labels imply {} points, "
                    "but the file has only {} rows",
                    max_frame, result.labels.size(), implied, parsed.size()));
  }
  result.Resize(max_frame + 1);
  std::vector<uint8_t> seen(result.points.size(), 0);
  for (size_t i = 0; i < parsed.size(); ++i) {
    const size_t idx =
        static_cast<size_t>(parsed[i].frame) * result.labels.size() + parsed[i].label;
    if (seen[idx]) {
      throw InputError(table.file(), table.rows()[i].line, "label",
                       fmt::format("frame {} label '{}' appears twice", parsed[i].frame,
                                   result.labels[parsed[i].label]));
    }
    seen[idx] = 1;
    result.points[idx] = std::move(parsed[i].point);
  }
  return result;
}

}  // namespace skeltrack
