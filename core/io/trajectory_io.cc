#include "core/io/trajectory_io.h"

#include <fmt/format.h>

#include <cmath>

#include "core/io/c3d.h"
#include "core/io/trc.h"
#include "core/util/error.h"

namespace skeltrack {

std::string LowerExtension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

MarkerTrajectories TrajectoriesFromTrackResult(const TrackResult& result) {
  MarkerTrajectories t;
  t.labels = result.labels;
  t.descriptions.assign(result.labels.size(), "");
  t.frame_rate_hz = result.frame_rate_hz;
  t.first_frame = 0;
  t.Resize(result.num_frames);
  for (int f = 0; f < result.num_frames; ++f) {
    for (int l = 0; l < result.NumLabels(); ++l) {
      const LabelledPoint& p = result.At(f, l);
      if (p.source == MarkerSource::kMissing || !p.position_mm.allFinite()) continue;
      const size_t i = t.Index(f, l);
      t.valid[i] = 1;
      t.positions_mm[i] = p.position_mm;
      t.residuals[i] =
          std::isfinite(p.residual_px) ? static_cast<float>(p.residual_px) : 0.0f;
      uint8_t mask = 0;
      for (int c : p.cameras) {
        if (c >= 0 && c < 7) mask = static_cast<uint8_t>(mask | (1u << c));
      }
      t.camera_masks[i] = mask;
    }
  }
  return t;
}

TrackResult TrackResultFromTrajectories(const MarkerTrajectories& t) {
  TrackResult result;
  result.labels = t.labels;
  result.frame_rate_hz = t.frame_rate_hz;
  bool any_mask = false;
  for (uint8_t m : t.camera_masks) any_mask = any_mask || m != 0;
  if (any_mask) {
    for (int c = 0; c < 7; ++c) result.camera_names.push_back(fmt::format("cam_{}", c));
  }
  result.Resize(t.num_frames);
  for (int f = 0; f < t.num_frames; ++f) {
    for (int m = 0; m < t.NumMarkers(); ++m) {
      const size_t i = t.Index(f, m);
      if (!t.valid[i]) continue;
      LabelledPoint& p = result.At(f, m);
      p.source = MarkerSource::kTracked;
      p.position_mm = t.positions_mm[i];
      if (i < t.residuals.size() && t.residuals[i] >= 0) p.residual_px = t.residuals[i];
      const uint8_t mask = i < t.camera_masks.size() ? t.camera_masks[i] : 0;
      for (int c = 0; c < 7; ++c) {
        if (mask & (1u << c)) p.cameras.push_back(c);
      }
    }
  }
  return result;
}

MarkerTrajectories ReadTrajectories(const std::filesystem::path& path) {
  const std::string ext = LowerExtension(path);
  if (ext == ".c3d") return ReadC3d(path);
  if (ext == ".trc") return ReadTrc(path);
  if (ext == ".csv") return TrajectoriesFromTrackResult(ReadMarkersCsv(path));
  throw InputError(
      path.string(), 0, "",
      fmt::format("unknown trajectory format '{}' (.c3d, .trc or .csv)", ext));
}

void WriteTrajectories(const std::filesystem::path& path,
                       const MarkerTrajectories& trajectories) {
  const std::string ext = LowerExtension(path);
  if (ext == ".c3d") return WriteC3d(path, trajectories);
  if (ext == ".trc") return WriteTrc(path, trajectories);
  if (ext == ".csv")
    return WriteMarkersCsv(path, TrackResultFromTrajectories(trajectories));
  throw InputError(
      path.string(), 0, "",
      fmt::format("unknown trajectory format '{}' (.c3d, .trc or .csv)", ext));
}

}  // namespace skeltrack
