#include "core/tracking/track_report.h"

#include <nlohmann/json.hpp>

#include "core/util/atomic_file.h"

namespace skeltrack {

int TrackReport::StepIndex(const std::string& name) const {
  for (size_t s = 0; s < step_names.size(); ++s) {
    if (step_names[s] == name) return static_cast<int>(s);
  }
  return -1;
}

long long TrackReport::Total(const std::string& name) const {
  const int s = StepIndex(name);
  if (s < 0) return 0;
  long long total = 0;
  for (const std::vector<int>& frame_counts : counts) total += frame_counts[s];
  return total;
}

void WriteTrackReportJson(const std::filesystem::path& path, const TrackReport& report) {
  nlohmann::ordered_json json;
  json["mode"] = report.mode;
  json["num_frames"] = report.num_frames;
  json["frames_processed"] = report.frames_processed;
  json["stopped"] = report.stopped;
  json["total_seconds"] = report.total_seconds;
  json["frames_per_second"] =
      report.total_seconds > 0.0 ? report.frames_processed / report.total_seconds : 0.0;
  json["seeds_not_found"] = report.seeds_not_found;
  json["labels_not_seeded"] = report.labels_not_seeded;
  nlohmann::ordered_json lost = nlohmann::ordered_json::array();
  for (const auto& [label, frame] : report.lost) {
    lost.push_back({{"label", label}, {"frame", frame}});
  }
  json["lost"] = lost;
  if (report.floor_frame >= 0) {
    json["shiny_floor"] = {{"found_at_frame", report.floor_frame},
                           {"height_mm", report.floor_height_mm}};
  } else {
    json["shiny_floor"] = nullptr;
  }
  nlohmann::ordered_json totals, seconds;
  for (size_t s = 0; s < report.step_names.size(); ++s) {
    totals[report.step_names[s]] = report.Total(report.step_names[s]);
    seconds[report.step_names[s]] =
        s < report.step_seconds.size() ? report.step_seconds[s] : 0.0;
  }
  json["step_totals"] = totals;
  json["step_seconds"] = seconds;
  nlohmann::ordered_json settings = nlohmann::ordered_json::object();
  for (const auto& [name, value] : report.settings) settings[name] = value;
  json["settings"] = settings;
  // Per-frame counts as columns (compact and easy to plot).
  nlohmann::ordered_json per_frame;
  per_frame["centroids"] = report.centroids;
  per_frame["points"] = report.points;
  per_frame["identified"] = report.identified;
  per_frame["flagged"] = report.flagged;
  for (size_t s = 0; s < report.step_names.size(); ++s) {
    std::vector<int> column;
    column.reserve(report.counts.size());
    for (const std::vector<int>& frame_counts : report.counts)
      column.push_back(frame_counts[s]);
    per_frame[report.step_names[s]] = column;
  }
  json["per_frame"] = per_frame;
  WriteFileAtomically(path, json.dump(2) + "\n");
}

}  // namespace skeltrack
