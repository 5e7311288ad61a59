// The issue-5 bar on the simulated capture path: the procedural subject's
// calibration motion filmed by `skeltrack simulate` (8 cameras, 0.25 px
// noise, default corruption), tracked without a skeleton with lost markers
// re-attached, calibrated, and scored against the simulator's truth.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/commands/calibrate.h"
#include "app/commands/simulate.h"
#include "tests/support/scratch_dir.h"

namespace skeltrack {
namespace {

namespace fs = std::filesystem;

TEST(CalibrateSimulatedCapture, MeetsTheIssueBarsAgainstTruth) {
  const fs::path dir = testing_support::TestScratchDir("calibrate_simulated");
  fs::create_directories(dir);
  SimulateCommandOptions sim;
  sim.subject = "default";
  sim.motion = "calibration";
  sim.output = (dir / "sim").string();
  std::ostringstream out, err;
  ASSERT_EQ(RunSimulate(sim, out, err), 0) << err.str();
  ASSERT_DOUBLE_EQ(sim.simulator.centroid_noise_px, 0.25);

  CalibrateCommandOptions options;
  options.capture = sim.output;
  options.seed = (dir / "sim" / "seed.csv").string();
  options.markerset = (dir / "sim" / "markerset.toml").string();
  options.output = (dir / "MODEL.json").string();
  options.report = (dir / "report").string();
  options.truth = (dir / "sim" / "truth").string();
  out.str("");
  err.str("");
  ASSERT_EQ(RunCalibrate(options, out, err), 0) << err.str();

  std::ifstream scores_file(dir / "report" / "truth_scores.json");
  const nlohmann::json scores = nlohmann::json::parse(scores_file);
  RecordProperty("bone_rms_mm", std::to_string(scores["bone_rms_mm"].get<double>()));
  RecordProperty("joint_centre_rms_mm",
                 std::to_string(scores["joint_centre_motion_rms_mm"].get<double>()));
  RecordProperty("marker_distance_rms_mm",
                 std::to_string(scores["marker_distance_rms_mm"].get<double>()));
  // Bones within 5 mm (every one of them): 0.37 mm RMS, max 1.06 measured
  // (1.26 / 3.01 before the sphere fits merged their samples per cell).
  EXPECT_LT(scores["bone_rms_mm"].get<double>(), 0.8);
  EXPECT_LT(scores["bone_max_mm"].get<double>(), 2.0);
  // Joint centres within 10 mm (RMS over the 15 joints and every frame of the
  // fitted motion; 1.69 mm measured, 5.6 before); no joint worse than 6 mm
  // (the left wrist, whose hand marker is never seen, 3.95 mm, and the ankles,
  // 2.6-2.8 mm, are the worst; before, the ankles' sphere fits, dominated by
  // the foot held still through 31 s of 35, were 9.7 and 13.3 mm).
  EXPECT_LT(scores["joint_centre_motion_rms_mm"].get<double>(), 3.0);
  EXPECT_LT(scores["joint_centre_fit_frames_rms_mm"].get<double>(), 3.0);
  for (const auto& [joint, s] : scores["joint_centre_motion_per_joint"].items()) {
    EXPECT_LT(s["rms_mm"].get<double>(), 6.0) << joint;
  }
  // Marker-to-joint distances within 3 mm: 1.13 mm RMS, max 3.86 (LWRA/LWRB
  // +-3.9, the left wrist; LANK/RANK -2.5) measured; 3.64 (max 12.6: the
  // lateral malleoli 9-13 mm) before.
  EXPECT_LT(scores["marker_distance_rms_mm"].get<double>(), 2.0);
  EXPECT_LT(scores["marker_distance_max_mm"].get<double>(), 6.0);
  // LFIN is hidden in frame 0, so tracking never labels it: not calibrated.
  EXPECT_LE(scores["markers_not_calibrated"].get<int>(), 1);

  // Step 1: lost markers re-attached, the rest reported.
  std::ifstream report_file(dir / "report" / "report.json");
  const nlohmann::json report = nlohmann::json::parse(report_file);
  const nlohmann::json& tracking = report["tracking"];
  EXPECT_GE(tracking["reattached_markers"].size(), 5u);
  int foot_missing = 0;
  bool lfin_reported = false;
  for (const auto& lost : tracking["lost_markers"]) {
    const std::string label = lost["label"].get<std::string>();
    if (label == "LFIN") lfin_reported = true;
    if (label == "LTOE" || label == "LHEE" || label == "LMT5") {
      foot_missing += lost["missing_frames"].get<int>();
    }
  }
  EXPECT_TRUE(lfin_reported);
  // Without re-attachment the left foot's markers miss ~4400 frames.
  EXPECT_LT(foot_missing, 1000);
  EXPECT_NE(err.str().find("could not re-attach LFIN"), std::string::npos);
}

}  // namespace
}  // namespace skeltrack
