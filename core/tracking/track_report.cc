#include "core/tracking/track_report.h"

#include <fmt/format.h>

#include <algorithm>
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

std::vector<TrackReport::CameraResidual> SummariseCameraResiduals(
    const std::vector<std::string>& names, std::vector<std::vector<float>>* samples) {
  constexpr int kMinSamples = 50;
  constexpr double kSuspectRatio = 2.0;
  constexpr double kSuspectMinPx = 0.5;
  std::vector<TrackReport::CameraResidual> out(names.size());
  auto quantile = [](std::vector<float>* v, double q) {
    const size_t k = std::min(v->size() - 1, static_cast<size_t>(q * v->size()));
    std::nth_element(v->begin(), v->begin() + k, v->end());
    return static_cast<double>((*v)[k]);
  };
  std::vector<double> medians;
  for (size_t c = 0; c < names.size(); ++c) {
    out[c].camera = names[c];
    if (c >= samples->size() || (*samples)[c].empty()) continue;
    std::vector<float>& v = (*samples)[c];
    out[c].samples = static_cast<int>(v.size());
    out[c].p90_px = quantile(&v, 0.9);
    out[c].median_px = quantile(&v, 0.5);
    if (out[c].samples >= kMinSamples) medians.push_back(out[c].median_px);
  }
  if (medians.size() < 3) return out;
  std::nth_element(medians.begin(), medians.begin() + medians.size() / 2, medians.end());
  const double rig = medians[medians.size() / 2];
  for (TrackReport::CameraResidual& r : out) {
    r.suspect = r.samples >= kMinSamples && r.median_px > kSuspectRatio * rig &&
                r.median_px > kSuspectMinPx;
  }
  return out;
}

std::vector<std::string> SuspectCameraNotes(const TrackReport& report) {
  std::vector<double> others;
  for (const TrackReport::CameraResidual& r : report.camera_residuals) {
    if (!r.suspect && r.samples > 0) others.push_back(r.median_px);
  }
  std::sort(others.begin(), others.end());
  const double rig = others.empty() ? 0.0 : others[others.size() / 2];
  std::vector<std::string> notes;
  // The whole rig off: centroids far noisier than a calibrated system's, or
  // a calibration that no longer fits (the tolerances are set for ~0.3 px).
  constexpr double kRigHighPx = 1.0;
  if (rig > kRigHighPx) {
    notes.push_back(fmt::format(
        "the cameras' images lie {:.2f} px (median) from the points the others "
        "reconstruct: noisy centroids or a calibration that no longer fits the rig",
        rig));
  }
  for (const TrackReport::CameraResidual& r : report.camera_residuals) {
    if (!r.suspect) continue;
    notes.push_back(fmt::format(
        "camera {}: its images lie {:.2f} px (median of {}) from the points the rig "
        "reconstructs, the other cameras' {:.2f} px: its calibration may have moved",
        r.camera, r.median_px, r.samples, rig));
  }
  return notes;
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
  nlohmann::ordered_json residuals = nlohmann::ordered_json::array();
  for (const TrackReport::CameraResidual& r : report.camera_residuals) {
    residuals.push_back({{"camera", r.camera},
                         {"samples", r.samples},
                         {"median_px", r.median_px},
                         {"p90_px", r.p90_px},
                         {"suspect", r.suspect}});
  }
  json["camera_residuals"] = residuals;
  const CameraRefinement& refinement = report.camera_refinement;
  if (refinement.looked) {
    nlohmann::ordered_json cameras = nlohmann::ordered_json::array();
    for (size_t c = 0; c < refinement.before_px.size(); ++c) {
      cameras.push_back(
          {{"camera", c < report.camera_names.size() ? report.camera_names[c] : ""},
           {"images", c < refinement.images.size() ? refinement.images[c] : 0},
           {"before_px", refinement.before_px[c]},
           {"after_px", c < refinement.after_px.size() ? refinement.after_px[c] : 0.0},
           {"turned_deg",
            c < refinement.moved_deg.size() ? refinement.moved_deg[c] : 0.0},
           {"moved_mm", c < refinement.moved_mm.size() ? refinement.moved_mm[c] : 0.0}});
    }
    json["camera_refinement"] = {{"applied", refinement.applied},
                                 {"points", refinement.points},
                                 {"cameras", cameras}};
  } else {
    json["camera_refinement"] = nullptr;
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
