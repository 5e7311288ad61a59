#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/calibration/calibrator.h"
#include "core/skeleton/skeleton.h"

namespace skeltrack {

// The calibration report for the studio and the user (issue 5, `--report
// DIR`): DIR/report.json (the model's statistics, the motion fit's marker
// residuals and `extra`, e.g. what tracking could not re-attach) and SVG plots
// made by core/calibration/svg_plot.h: bones.svg (fitted vs anthropometric
// prior), joints.svg (centre-of-rotation residual and coverage per joint),
// marker_sets.svg (rigidity per set), marker_distances.svg (one
// marker-to-joint distance histogram per marker). Files are written atomically.
void WriteCalibrationReport(const std::filesystem::path& dir,
                            const SkeletonDefinition& skeleton,
                            const CalibrationResult& calibration, const MotionFit& motion,
                            const nlohmann::json& extra = nlohmann::json::object());

// The report.json document WriteCalibrationReport writes.
nlohmann::json CalibrationReportJson(const SkeletonDefinition& skeleton,
                                     const CalibrationResult& calibration,
                                     const MotionFit& motion,
                                     const nlohmann::json& extra);

}  // namespace skeltrack
