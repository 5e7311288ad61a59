#include "core/calibration/calibration_report.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "core/calibration/svg_plot.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace skeltrack {

nlohmann::json CalibrationReportJson(const SkeletonDefinition& skeleton,
                                     const CalibrationResult& calibration,
                                     const MotionFit& motion,
                                     const nlohmann::json& extra) {
  const nlohmann::json model =
      nlohmann::json::parse(ModelToJson(skeleton, calibration.model));
  nlohmann::json per_marker = nlohmann::json::object();
  const MarkerModel& markers = calibration.model.marker_model;
  for (size_t i = 0; i < markers.markers.size() && i < motion.per_marker_rms_mm.size();
       ++i) {
    if (calibration.marker_columns[i] >= 0) {
      per_marker[markers.markers[i].label] = motion.per_marker_rms_mm[i];
    }
  }
  nlohmann::json report = {
      {"skeleton", model["skeleton"]},
      {"statistics", model["statistics"]},
      {"source", model["source"]},
      {"motion_fit",
       {{"frames", motion.frames.size()},
        {"marker_rms_mm", motion.marker_rms_mm},
        {"marker_median_mm", motion.marker_median_mm},
        {"marker_p95_mm", motion.marker_p95_mm},
        {"per_marker_rms_mm", per_marker}}},
  };
  for (auto it = extra.begin(); it != extra.end(); ++it) report[it.key()] = it.value();
  return report;
}

void WriteCalibrationReport(const std::filesystem::path& dir,
                            const SkeletonDefinition& skeleton,
                            const CalibrationResult& calibration, const MotionFit& motion,
                            const nlohmann::json& extra) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir.string(), 0, "--report", "cannot create: " + ec.message());
  const CalibrationModel& model = calibration.model;
  WriteFileAtomically(
      dir / "report.json",
      CalibrationReportJson(skeleton, calibration, motion, extra).dump(2) + "\n");

  BarChart bones{"Bone lengths: fitted vs anthropometric prior",
                 "length (mm)",
                 {"fitted", "prior", "from joint centres"},
                 {}};
  for (const BoneStatistics& b : model.bones) {
    bones.groups.push_back(
        {b.name,
         {b.fitted_mm, b.prior_mm,
          b.source == "joint_centres" ? b.initial_mm
                                      : std::numeric_limits<double>::quiet_NaN()}});
  }
  WriteFileAtomically(dir / "bones.svg", RenderBarChart(bones, 1100, 460));

  BarChart joints{"Centres of rotation: sphere-fit residual and fitted-skeleton distance",
                  "mm",
                  {"sphere residual", "skeleton fit RMS"},
                  {}};
  BarChart coverage{
      "Centres of rotation: coverage (range of motion)", "degrees", {"coverage"}, {}};
  for (const JointStatistics& j : model.joints) {
    const std::string label =
        j.joint + (j.method == "sphere_fit" ? "" : " (" + j.method + ")");
    joints.groups.push_back({label, {j.residual_mm, j.skeleton_fit_rms_mm}});
    coverage.groups.push_back({label, {j.coverage_deg}});
  }
  WriteFileAtomically(dir / "joints.svg", RenderGrid({RenderBarChart(joints, 900, 380),
                                                      RenderBarChart(coverage, 900, 380)},
                                                     1, 900, 380));

  BarChart sets{"Rigidity of the marker sets (RMS std of inter-marker distances)",
                "mm",
                {"rigidity", "worst pair std"},
                {}};
  for (const MarkerSetStatistics& s : model.marker_sets) {
    sets.groups.push_back({s.name, {s.rigidity_mm, s.max_distance_std_mm}});
  }
  WriteFileAtomically(dir / "marker_sets.svg", RenderBarChart(sets, 900, 400));

  std::vector<std::string> histograms;
  for (size_t i = 0; i < model.marker_statistics.size(); ++i) {
    const MarkerStatistics& s = model.marker_statistics[i];
    if (s.histogram_counts.empty()) continue;
    // The histogram is stored binned: rebuild samples at bin centres.
    Histogram h;
    h.title = fmt::format("{} to {} (median {:.1f} mm)", s.label,
                          skeleton.joint(model.marker_model.markers[i].joint).name,
                          model.marker_model.markers[i].distance_to_joint_mm);
    h.x_label = "distance (mm)";
    h.num_bins = static_cast<int>(s.histogram_counts.size());
    h.min_value = s.histogram_min_mm;
    h.max_value = s.histogram_min_mm + s.histogram_bin_mm * h.num_bins;
    for (int b = 0; b < h.num_bins; ++b) {
      for (int c = 0; c < s.histogram_counts[b]; ++c) {
        h.samples.push_back(s.histogram_min_mm + (b + 0.5) * s.histogram_bin_mm);
      }
    }
    h.markers.push_back(model.marker_model.markers[i].distance_to_joint_mm);
    histograms.push_back(RenderHistogram(h, 320, 200));
  }
  WriteFileAtomically(dir / "marker_distances.svg", RenderGrid(histograms, 4, 320, 200));
}

}  // namespace skeltrack
