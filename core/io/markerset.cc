#include "core/io/markerset.h"

#include <fmt/format.h>

#include <algorithm>
#include <unordered_map>

#include "core/io/toml_reader.h"
#include "core/util/atomic_file.h"
#include "core/util/csv.h"
#include "core/util/error.h"

namespace skeltrack {
namespace {

bool WritableLabel(const std::string& label) {
  return !label.empty() && label.find_first_of(",\"\n\r") == std::string::npos &&
         label.front() != '#' && label.front() != ' ' && label.back() != ' ';
}

}  // namespace

std::string StripSubjectPrefix(const std::string& label) {
  const size_t colon = label.rfind(':');
  return colon == std::string::npos ? label : label.substr(colon + 1);
}

int MarkerSet::Find(const std::string& label) const {
  const std::string stripped = StripSubjectPrefix(label);
  for (int i = 0; i < NumMarkers(); ++i) {
    if (StripSubjectPrefix(markers[i].label) == stripped) return i;
  }
  return -1;
}

MarkerSet LoadMarkerSet(const std::filesystem::path& path) {
  const TomlReader toml(path);
  const toml::table& markers =
      toml.Table(toml.Require(toml.root(), "markers", "markers"), "markers");
  // Entries in file order (toml++ keeps keys sorted).
  std::vector<std::pair<std::string, const toml::node*>> entries;
  for (const auto& [key, node] : markers)
    entries.emplace_back(std::string(key.str()), &node);
  std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) {
    const toml::source_position pa = a.second->source().begin;
    const toml::source_position pb = b.second->source().begin;
    return pa.line != pb.line ? pa.line < pb.line : pa.column < pb.column;
  });

  MarkerSet set;
  std::unordered_map<std::string, std::string> seen;  // stripped label -> label
  for (const auto& [label, node] : entries) {
    const std::string field = "markers." + label;
    if (label.empty()) toml.Fail(*node, field, "empty marker label");
    const toml::table& entry = toml.Table(*node, field);
    MarkerDefinition marker;
    marker.label = label;
    if (const toml::node* joint = entry.get("joint")) {
      marker.joint = toml.String(*joint, field + ".joint");
    }
    if (const toml::node* segment = entry.get("segment")) {
      marker.segment = toml.String(*segment, field + ".segment");
    }
    if (marker.joint.empty() && marker.segment.empty()) {
      toml.Fail(*node, field + ".joint",
                "a marker needs a `joint` (or a `segment`) it is attached to");
    }
    const auto [it, inserted] = seen.emplace(StripSubjectPrefix(label), label);
    if (!inserted) {
      toml.Fail(*node, field,
                fmt::format("marker '{}' is the same label as '{}' (subject prefixes are "
                            "ignored)",
                            label, it->second));
    }
    set.markers.push_back(std::move(marker));
  }
  if (set.markers.empty()) toml.Fail(markers, "markers", "the marker set has no markers");
  return set;
}

void WriteMarkerSet(const std::filesystem::path& path, const MarkerSet& set) {
  std::string text = "[markers]\n";
  for (size_t i = 0; i < set.markers.size(); ++i) {
    const MarkerDefinition& marker = set.markers[i];
    if (marker.label.empty()) {
      throw InputError(path.string(), 0, fmt::format("markers[{}]", i),
                       "empty marker label");
    }
    if (marker.joint.empty() && marker.segment.empty()) {
      throw InputError(path.string(), 0, fmt::format("markers.{}", marker.label),
                       "a marker needs a joint or a segment");
    }
    std::string fields;
    if (!marker.joint.empty()) fields += "joint = " + TomlQuote(marker.joint);
    if (!marker.segment.empty()) {
      fields += (fields.empty() ? "" : ", ") + std::string("segment = ") +
                TomlQuote(marker.segment);
    }
    text += fmt::format("{} = {{ {} }}\n", TomlKey(marker.label), fields);
  }
  WriteFileAtomically(path, text);
}

std::vector<SeedMarker> LoadSeed(const std::filesystem::path& path, double mm_per_unit) {
  const CsvTable table = CsvTable::Read(path.string());
  const int label_col = table.RequireColumn("label");
  const int x_col = table.RequireColumn("x");
  const int y_col = table.RequireColumn("y");
  const int z_col = table.RequireColumn("z");
  std::vector<SeedMarker> seed;
  std::unordered_map<std::string, int> line_of;
  for (const CsvTable::Row& row : table.rows()) {
    SeedMarker marker;
    marker.label = std::string(table.Text(row, label_col));
    if (marker.label.empty())
      throw InputError(table.file(), row.line, "label", "empty label");
    const auto [it, inserted] = line_of.emplace(marker.label, row.line);
    if (!inserted) {
      throw InputError(
          table.file(), row.line, "label",
          fmt::format("label '{}' already seeded on line {}", marker.label, it->second));
    }
    marker.position_mm =
        Eigen::Vector3d(table.Double(row, x_col), table.Double(row, y_col),
                        table.Double(row, z_col)) *
        mm_per_unit;
    seed.push_back(std::move(marker));
  }
  return seed;
}

std::vector<SeedMarker> LoadSeedForCapture(const std::filesystem::path& path,
                                           double capture_mm_per_unit,
                                           std::string* note) {
  if (note != nullptr) note->clear();
  std::vector<SeedMarker> seed = LoadSeed(path, capture_mm_per_unit);
  if (seed.size() < 2) return seed;
  Eigen::Vector3d low = seed[0].position_mm, high = low;
  for (const SeedMarker& s : seed) {
    low = low.cwiseMin(s.position_mm);
    high = high.cwiseMax(s.position_mm);
  }
  const double span_mm = (high - low).norm();
  constexpr double kMinBodyMm = 50.0, kMaxBodyMm = 50000.0;
  const bool in_mm = capture_mm_per_unit == 1.0;
  double scale = 1.0;
  if (span_mm < kMinBodyMm && in_mm) scale = 1000.0;  // the seed is in m
  if (span_mm > kMaxBodyMm && !in_mm) scale = 1.0 / capture_mm_per_unit;  // in mm
  const double rescaled_mm = span_mm * scale;
  if (scale == 1.0 || rescaled_mm < kMinBodyMm || rescaled_mm > kMaxBodyMm) return seed;
  for (SeedMarker& s : seed) s.position_mm *= scale;
  if (note != nullptr) {
    *note = fmt::format(
        "{}: the seeded markers span {:.4g} {} in the capture's units; read in {} "
        "instead ({:.0f} mm)",
        path.string(), span_mm / capture_mm_per_unit, in_mm ? "mm" : "m",
        in_mm ? "m" : "mm", rescaled_mm);
  }
  return seed;
}

void WriteSeed(const std::filesystem::path& path, const std::vector<SeedMarker>& seed) {
  for (size_t i = 0; i < seed.size(); ++i) {
    if (!WritableLabel(seed[i].label)) {
      throw InputError(
          path.string(), 0, fmt::format("seed[{}].label", i),
          fmt::format("label '{}' cannot be written to CSV (empty, or with a "
                      "comma, quote, line break, surrounding blank or leading "
                      "'#')",
                      seed[i].label));
    }
    if (!seed[i].position_mm.allFinite()) {
      throw InputError(path.string(), 0, fmt::format("seed[{}]", i),
                       "position is not finite");
    }
  }
  WriteFileAtomically(path, [&](std::ostream& out) {
    out << "label,x,y,z\n";
    for (const SeedMarker& marker : seed) {
      out << fmt::format("{},{},{},{}\n", marker.label, marker.position_mm.x(),
                         marker.position_mm.y(), marker.position_mm.z());
    }
  });
}

}  // namespace skeltrack
