#include "core/io/truth.h"

#include <fmt/format.h>

#include <algorithm>
#include <unordered_map>

#include "core/util/atomic_file.h"
#include "core/util/csv.h"
#include "core/util/error.h"

namespace skeltrack {
namespace {

constexpr std::string_view kGhostLabel = "ghost";
constexpr std::string_view kMergedPrefix = "merged:";

}  // namespace

void WriteTruthMarkers(const std::filesystem::path& path,
                       const MarkerTrajectories& markers) {
  WriteFileAtomically(path, [&](std::ostream& out) {
    out << "frame,label,x,y,z\n";
    std::string line;
    for (int f = 0; f < markers.num_frames; ++f) {
      for (int m = 0; m < markers.NumMarkers(); ++m) {
        if (!markers.Valid(f, m)) continue;
        const Eigen::Vector3d& p = markers.Position(f, m);
        line.clear();
        fmt::format_to(std::back_inserter(line), "{},{},{:.4f},{:.4f},{:.4f}\n", f,
                       CsvEscape(markers.labels[m]), p.x(), p.y(), p.z());
        out << line;
      }
    }
  });
}

MarkerTrajectories ReadTruthMarkers(const std::filesystem::path& path) {
  const CsvTable table = CsvTable::Read(path.string());
  const int c_frame = table.RequireColumn("frame");
  const int c_label = table.RequireColumn("label");
  const int c_x = table.RequireColumn("x");
  const int c_y = table.RequireColumn("y");
  const int c_z = table.RequireColumn("z");
  struct Row {
    int frame;
    int marker;
    Eigen::Vector3d p;
  };
  std::vector<Row> rows;
  rows.reserve(table.rows().size());
  std::unordered_map<std::string, int> index_of;
  MarkerTrajectories out;
  int max_frame = -1;
  for (const CsvTable::Row& row : table.rows()) {
    const long long frame = table.Integer(row, c_frame);
    if (frame < 0 || frame > 100'000'000) {
      throw InputError(table.file(), row.line, "frame",
                       fmt::format("frame {} is out of range", frame));
    }
    const std::string label(table.Text(row, c_label));
    if (label.empty()) throw InputError(table.file(), row.line, "label", "empty label");
    auto [it, inserted] = index_of.try_emplace(label, out.NumMarkers());
    if (inserted) {
      out.labels.push_back(label);
      out.descriptions.emplace_back();
    }
    rows.push_back({static_cast<int>(frame), it->second,
                    Eigen::Vector3d(table.Double(row, c_x), table.Double(row, c_y),
                                    table.Double(row, c_z))});
    max_frame = std::max(max_frame, static_cast<int>(frame));
  }
  out.frame_rate_hz = 0.0;
  out.first_frame = 0;
  out.Resize(max_frame + 1);
  for (size_t i = 0; i < rows.size(); ++i) {
    const size_t k = out.Index(rows[i].frame, rows[i].marker);
    if (out.valid[k]) {
      throw InputError(table.file(), table.rows()[i].line, "label",
                       fmt::format("{} appears twice in frame {}",
                                   out.labels[rows[i].marker], rows[i].frame));
    }
    out.positions_mm[k] = rows[i].p;
    out.valid[k] = 1;
    out.residuals[k] = 0.0f;
  }
  return out;
}

std::string_view ToString(TruthCentroidKind kind) {
  switch (kind) {
    case TruthCentroidKind::kMarker:
      return "marker";
    case TruthCentroidKind::kGhost:
      return "ghost";
    case TruthCentroidKind::kMerged:
      return "merged";
  }
  return "marker";
}

namespace {

// Returns "" on success, else what is wrong with the label.
std::string ParseLabel(std::string_view label, TruthCentroidLabel* out) {
  if (label.empty()) return "empty truth centroid label";
  if (label == kGhostLabel) {
    out->kind = TruthCentroidKind::kGhost;
    return "";
  }
  if (label.substr(0, kMergedPrefix.size()) == kMergedPrefix) {
    out->kind = TruthCentroidKind::kMerged;
    const std::string_view rest = label.substr(kMergedPrefix.size());
    size_t start = 0;
    for (;;) {
      const size_t plus = rest.find('+', start);
      const std::string_view part = rest.substr(
          start, plus == std::string_view::npos ? std::string_view::npos : plus - start);
      if (part.empty()) {
        return fmt::format("'{}': empty marker name in merged label", label);
      }
      out->markers.emplace_back(part);
      if (plus == std::string_view::npos) break;
      start = plus + 1;
    }
    if (out->markers.size() < 2) {
      return fmt::format("'{}': a merged label names at least two markers", label);
    }
    return "";
  }
  out->kind = TruthCentroidKind::kMarker;
  out->markers.emplace_back(label);
  return "";
}

}  // namespace

TruthCentroidLabel ParseTruthCentroidLabel(std::string_view label) {
  TruthCentroidLabel out;
  const std::string error = ParseLabel(label, &out);
  if (!error.empty()) throw InputError("", 0, "label", error);
  return out;
}

std::string FormatTruthCentroidLabel(const TruthCentroidLabel& label) {
  switch (label.kind) {
    case TruthCentroidKind::kGhost:
      return std::string(kGhostLabel);
    case TruthCentroidKind::kMerged: {
      std::string out(kMergedPrefix);
      for (size_t i = 0; i < label.markers.size(); ++i) {
        if (i > 0) out += '+';
        out += label.markers[i];
      }
      return out;
    }
    case TruthCentroidKind::kMarker:
      break;
  }
  return label.markers.empty() ? std::string() : label.markers.front();
}

int TruthCentroids::CameraIndex(const std::string& name) const {
  for (size_t i = 0; i < camera_names.size(); ++i) {
    if (camera_names[i] == name) return static_cast<int>(i);
  }
  return -1;
}

void WriteTruthCentroids(const std::filesystem::path& path, const TruthCentroids& truth) {
  WriteFileAtomically(path, [&](std::ostream& out) {
    out << "frame,camera,x,y,label\n";
    std::string line;
    for (const TruthCentroid& c : truth.rows) {
      if (c.camera < 0 || c.camera >= static_cast<int>(truth.camera_names.size())) {
        throw InputError(path.string(), 0, "camera",
                         fmt::format("camera index {} has no name", c.camera));
      }
      line.clear();
      fmt::format_to(std::back_inserter(line), "{},{},{:.4f},{:.4f},{}\n", c.frame,
                     CsvEscape(truth.camera_names[c.camera]), c.position_px.x(),
                     c.position_px.y(), CsvEscape(c.label));
      out << line;
    }
  });
}

TruthCentroids ReadTruthCentroids(const std::filesystem::path& path,
                                  const std::vector<std::string>& camera_names) {
  const CsvTable table = CsvTable::Read(path.string());
  const int c_frame = table.RequireColumn("frame");
  const int c_camera = table.RequireColumn("camera");
  const int c_x = table.RequireColumn("x");
  const int c_y = table.RequireColumn("y");
  const int c_label = table.RequireColumn("label");
  TruthCentroids out;
  out.camera_names = camera_names;
  std::unordered_map<std::string, int> camera_of;
  for (size_t i = 0; i < camera_names.size(); ++i) {
    camera_of[camera_names[i]] = static_cast<int>(i);
  }
  out.rows.reserve(table.rows().size());
  for (const CsvTable::Row& row : table.rows()) {
    TruthCentroid c;
    const long long frame = table.Integer(row, c_frame);
    if (frame < 0 || frame > 100'000'000) {
      throw InputError(table.file(), row.line, "frame",
                       fmt::format("frame {} is out of range", frame));
    }
    c.frame = static_cast<int>(frame);
    const std::string camera(table.Text(row, c_camera));
    auto it = camera_of.find(camera);
    if (it == camera_of.end()) {
      if (!camera_names.empty() || camera.empty()) {
        throw InputError(table.file(), row.line, "camera",
                         fmt::format("unknown camera '{}'", camera));
      }
      it = camera_of.emplace(camera, static_cast<int>(out.camera_names.size())).first;
      out.camera_names.push_back(camera);
    }
    c.camera = it->second;
    c.position_px = Eigen::Vector2d(table.Double(row, c_x), table.Double(row, c_y));
    c.label = std::string(table.Text(row, c_label));
    TruthCentroidLabel parsed;
    const std::string error = ParseLabel(c.label, &parsed);
    if (!error.empty()) throw InputError(table.file(), row.line, "label", error);
    out.rows.push_back(std::move(c));
  }
  return out;
}

}  // namespace skeltrack
