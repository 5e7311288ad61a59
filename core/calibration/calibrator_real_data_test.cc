#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "core/calibration/calibrator.h"
#include "core/io/markerset.h"
#include "core/io/trajectory_io.h"

namespace skeltrack {
namespace {

namespace fs = std::filesystem;

// CMU 135_02 (karate, narrow functional shoulders, a spine that bends):
// calibrated from frames 0-2399 (every 2nd), the model is fitted frame by
// frame to those frames and to frames 3000-4199 it never saw. Before the
// torso bones were measured through the missing lumbar joint and limbs were
// restarted, the per-frame fit to the centres twisted the torso to its limit
// and the whole-motion residual was 70 mm RMS (p95 156 mm), held out 42 mm.
TEST(CalibratorRealDataTest, CmuKarateModelFitsCalibrationAndHeldOutFrames) {
  const fs::path trial =
      fs::path(SKELTRACK_SHARED_DATA_DIR) / "mocaprecovery_numediart" / "135_02.c3d";
  if (!fs::exists(trial)) GTEST_SKIP() << "shared data absent: " << trial;
  const MarkerTrajectories all = ReadTrajectories(trial);
  ASSERT_GE(all.num_frames, 4200);
  const MarkerSet marker_set =
      LoadMarkerSet(fs::path(SKELTRACK_RESOURCE_DIR) / "markersets" / "cmu41.toml");
  const SkeletonDefinition& s = DefaultSkeleton();
  CalibrationOptions options;
  options.max_fit_frames = 60;
  const CalibrationResult result =
      Calibrate(SliceFrames(all, 0, 2400, 2), marker_set, s, options, trial.string());
  ASSERT_FALSE(result.fit_frames.empty());

  // The torso: shoulders as far apart as the subject's centres (~260 mm,
  // the table's would be ~410 mm), the lumbar bone from that geometry.
  const int lumbar_bone = s.joint(s.FindJoint("lumbar")).bone;
  const int l_shoulder_bone = s.joint(s.FindJoint("l_shoulder")).bone;
  EXPECT_EQ(result.model.bones[lumbar_bone].source, "joint_centre_geometry");
  EXPECT_EQ(result.model.bones[l_shoulder_bone].source, "joint_centre_geometry");
  EXPECT_LT(result.bone_lengths_mm(l_shoulder_bone), 300.0);

  // The distances the motion kept: the wrist bar's ends (150 mm) and the
  // finger marker to the bar's thumb end, not the finger to its other end
  // (the wrist bends between them) nor a thigh to an ankle.
  auto pair = [&](const std::string& a,
                  const std::string& b) -> const MarkerPairStatistics* {
    for (const MarkerPairStatistics& q : result.model.marker_pairs)
      if ((q.a == a && q.b == b) || (q.a == b && q.b == a)) return &q;
    return nullptr;
  };
  ASSERT_NE(pair("LWRA", "LWRB"), nullptr);
  EXPECT_NEAR(pair("LWRA", "LWRB")->distance_mm, 150.0, 5.0);
  EXPECT_NE(pair("LWRA", "LFIN"), nullptr);
  EXPECT_EQ(pair("LWRB", "LFIN"), nullptr);
  EXPECT_EQ(pair("LTHI", "LANK"), nullptr);
  EXPECT_NE(pair("LFHD", "RBHD"), nullptr);

  const MotionFit calibration_frames =
      FitMotion(SliceFrames(all, 0, 2400, 2), s, result, options.per_frame_fit, 5,
                nullptr, options.restarts);
  const MotionFit held_out =
      FitMotion(SliceFrames(all, 3000, 1200, 2), s, result, options.per_frame_fit, 5,
                nullptr, options.restarts);
  std::printf(
      "CMU 135_02: calibration frames RMS %.2f mm (median %.2f, p95 %.2f); held out "
      "3000-4199 RMS %.2f mm (median %.2f, p95 %.2f)\n",
      calibration_frames.marker_rms_mm, calibration_frames.marker_median_mm,
      calibration_frames.marker_p95_mm, held_out.marker_rms_mm, held_out.marker_median_mm,
      held_out.marker_p95_mm);
  EXPECT_EQ(calibration_frames.frames.size(), 240u);
  EXPECT_GE(held_out.frames.size(), 115u);
  EXPECT_LT(calibration_frames.marker_rms_mm, 14.0);
  EXPECT_LT(calibration_frames.marker_p95_mm, 28.0);
  EXPECT_LT(held_out.marker_rms_mm, 18.0);
  EXPECT_LT(held_out.marker_p95_mm, 40.0);
}

}  // namespace
}  // namespace skeltrack
