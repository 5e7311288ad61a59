#include "app/commands/calibrate.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/calibration/calibration_model.h"

namespace skeltrack {
namespace {

namespace fs = std::filesystem;

TEST(CalibrateCommandTest, BadArgumentsAreInputErrors) {
  std::ostringstream out, err;
  CalibrateCommandOptions options;
  options.markerset = "missing.toml";
  options.output = (fs::path(SKELTRACK_TEST_TMP_DIR) / "never.json").string();
  EXPECT_EQ(RunCalibrate(options, out, err), 2);  // neither capture nor --markers
  EXPECT_NE(err.str().find("--markers"), std::string::npos);
  options.markers = "/nonexistent/trial.c3d";
  err.str("");
  EXPECT_EQ(RunCalibrate(options, out, err), 2);  // the marker set file is absent
  EXPECT_NE(err.str().find("missing.toml"), std::string::npos);
  EXPECT_FALSE(fs::exists(options.output));
}

// A real CMU 41-marker karate trial (135_02, 43 s at 120 Hz), its first 20 s
// at 60 Hz: calibration completes, the hips are found functionally, and the
// fitted skeleton reproduces the markers (median residual; the foot has no toe
// joint and the torso no spine bend, so the tail is wider).
TEST(CalibrateCommandTest, CalibratesRealCmuTrial) {
  const fs::path trial =
      fs::path(SKELTRACK_SHARED_DATA_DIR) / "mocaprecovery_numediart" / "135_02.c3d";
  if (!fs::exists(trial)) GTEST_SKIP() << "shared data absent: " << trial;
  const fs::path dir = fs::path(SKELTRACK_TEST_TMP_DIR) / "calibrate_cmu";
  fs::remove_all(dir);
  CalibrateCommandOptions options;
  options.markers = trial.string();
  options.markerset =
      (fs::path(SKELTRACK_RESOURCE_DIR) / "markersets" / "cmu41.toml").string();
  options.output = (dir / "MODEL.json").string();
  options.report = (dir / "report").string();
  options.num_frames = 2400;
  options.frame_stride = 2;
  options.motion_stride = 10;
  options.calibration.max_fit_frames = 40;
  std::ostringstream out, err;
  ASSERT_EQ(RunCalibrate(options, out, err), 0) << err.str();

  const CalibrationModel model = LoadModel(options.output);
  EXPECT_EQ(model.marker_model.NumMarkers(), 41);
  for (const MarkerAttachment& m : model.marker_model.markers) EXPECT_TRUE(m.has_offset);
  // The 13 key joints of Herda et al. 3.2 plus the spine's lumbar and neck.
  ASSERT_EQ(model.joints.size(), 15u);
  for (const JointStatistics& j : model.joints) {
    if (j.joint == "l_hip" || j.joint == "r_hip") {
      EXPECT_EQ(j.method, "sphere_fit");
      EXPECT_LT(j.residual_mm, 10.0);
      EXPECT_GT(j.coverage_deg, 60.0);
    }
    // The spine joints are functional only on a rigid torso (a real spine
    // bends) and have no marker-midpoint fallback: left to the anthropometric
    // table here.
    if (j.joint == "lumbar" || j.joint == "neck") {
      EXPECT_EQ(j.method, "missing") << j.joint;
    } else {
      EXPECT_NE(j.method, "missing") << j.joint;
    }
  }
  const Eigen::VectorXd bones = model.BoneLengths(DefaultSkeleton());
  const int thigh = DefaultSkeleton().joint(DefaultSkeleton().FindJoint("l_knee")).bone;
  EXPECT_GT(bones(thigh), 350.0);
  EXPECT_LT(bones(thigh), 520.0);
  EXPECT_LT(model.marker_median_mm, 12.0);

  for (const char* file : {"report.json", "bones.svg", "joints.svg", "marker_sets.svg",
                           "marker_distances.svg", "skeleton.bvh"}) {
    EXPECT_TRUE(fs::exists(dir / "report" / file)) << file;
  }
  std::ifstream report_file(dir / "report" / "report.json");
  const nlohmann::json report = nlohmann::json::parse(report_file);
  EXPECT_EQ(report["motion_fit"]["frames"].get<int>(), 120);
  EXPECT_LT(report["motion_fit"]["marker_median_mm"].get<double>(), 12.0);
  std::printf(
      "CMU 135_02 (20 s at 60 Hz): calibration-frame marker RMS %.2f mm, median %.2f, "
      "p95 %.2f; whole-motion median %.2f mm\n",
      model.marker_rms_mm, model.marker_median_mm, model.marker_p95_mm,
      report["motion_fit"]["marker_median_mm"].get<double>());
}

}  // namespace
}  // namespace skeltrack
