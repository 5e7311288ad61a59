// Calibrate's stop flag and progress (a cancel button, Ctrl-C).

#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <string>

#include "core/calibration/calibrator.h"
#include "core/calibration/procedural_subject_test_util.h"

namespace skeltrack {
namespace {

using testing::MakeSubject;
using testing::MarkerSetOf;
using testing::Observe;
using testing::Subject;

// A short calibration motion of the procedural subject (800 frames).
struct Motion {
  Subject subject;
  MarkerTrajectories trajectories;
};
const Motion& ShortMotion() {
  static const Motion motion = [] {
    Motion m;
    m.subject = MakeSubject(DefaultSkeleton(), 100);
    m.trajectories = Observe(DefaultSkeleton(), m.subject, 0.5, 0.02, 5);
    return m;
  }();
  return motion;
}

CalibrationOptions FastOptions() {
  CalibrationOptions options;
  options.max_fit_frames = 30;
  options.global_fit.max_iterations = 10;
  return options;
}

// Progress reports per phase, and a stop flag set at a chosen report.
struct Recorder {
  std::map<std::string, int> calls;
  std::atomic<bool> stop{false};
  std::string stop_phase;
  int stop_at = -1;  // set the flag at this report's `done` of stop_phase
  CalibrationProgressCallback Callback() {
    return [this](const CalibrationProgress& p) {
      ++calls[p.phase];
      EXPECT_GE(p.done, 0);
      EXPECT_LE(p.done, p.total) << p.phase;
      if (p.phase == stop_phase && p.done >= stop_at) stop = true;
    };
  }
};

TEST(CalibratorControlTest, RunsEveryPhaseWithoutStop) {
  const Motion& m = ShortMotion();
  Recorder r;
  const CalibrationResult result =
      Calibrate(m.trajectories, MarkerSetOf(m.subject), DefaultSkeleton(), FastOptions(),
                "procedural", "markerset.toml", r.Callback(), &r.stop);
  EXPECT_FALSE(result.stopped);
  EXPECT_EQ(r.calls["joint centres"], 15);
  EXPECT_GT(r.calls["per-frame fit"], 30);
  // Two offset rounds over the fit frames (some dropped as outliers later).
  EXPECT_GE(r.calls["marker offsets"], 2 * static_cast<int>(result.fit_frames.size()));
  EXPECT_EQ(r.calls["marker offsets"] % 2, 0);
  EXPECT_GT(r.calls["global fit"], 2);
  EXPECT_EQ(r.calls["statistics"], 1);
  EXPECT_EQ(result.model.bones.size(), static_cast<size_t>(DefaultSkeleton().NumBones()));
}

TEST(CalibratorControlTest, PresetStopReturnsAtOnce) {
  const Motion& m = ShortMotion();
  Recorder r;
  r.stop = true;
  const CalibrationResult result =
      Calibrate(m.trajectories, MarkerSetOf(m.subject), DefaultSkeleton(), FastOptions(),
                "procedural", "markerset.toml", r.Callback(), &r.stop);
  EXPECT_TRUE(result.stopped);
  EXPECT_TRUE(r.calls.empty());
  EXPECT_TRUE(result.model.joints.empty());
  EXPECT_TRUE(result.fit_frames.empty());
}

TEST(CalibratorControlTest, StopDuringJointCentres) {
  const Motion& m = ShortMotion();
  Recorder r;
  r.stop_phase = "joint centres";
  r.stop_at = 3;  // after the hips and the pelvis
  const CalibrationResult result =
      Calibrate(m.trajectories, MarkerSetOf(m.subject), DefaultSkeleton(), FastOptions(),
                "procedural", "markerset.toml", r.Callback(), &r.stop);
  EXPECT_TRUE(result.stopped);
  EXPECT_EQ(r.calls["joint centres"], 4);  // done = 0, 1, 2, 3
  EXPECT_EQ(result.joint_centres.size(), 3u);
  EXPECT_EQ(r.calls.count("per-frame fit"), 0u);
  EXPECT_EQ(r.calls.count("global fit"), 0u);
}

TEST(CalibratorControlTest, StopDuringPerFrameFitSkipsTheRest) {
  const Motion& m = ShortMotion();
  Recorder r;
  r.stop_phase = "per-frame fit";
  r.stop_at = 5;
  const CalibrationResult result =
      Calibrate(m.trajectories, MarkerSetOf(m.subject), DefaultSkeleton(), FastOptions(),
                "procedural", "markerset.toml", r.Callback(), &r.stop);
  EXPECT_TRUE(result.stopped);
  EXPECT_EQ(r.calls["joint centres"], 15);
  EXPECT_EQ(r.calls["per-frame fit"], 6);  // done = 0 .. 5, then the check
  EXPECT_EQ(r.calls.count("marker offsets"), 0u);
  EXPECT_EQ(r.calls.count("global fit"), 0u);
  EXPECT_EQ(r.calls.count("statistics"), 0u);
}

TEST(CalibratorControlTest, StopAbortsTheGlobalFitSolve) {
  const Motion& m = ShortMotion();
  Recorder r;
  r.stop_phase = "global fit";
  r.stop_at = 2;
  const CalibrationResult result =
      Calibrate(m.trajectories, MarkerSetOf(m.subject), DefaultSkeleton(), FastOptions(),
                "procedural", "markerset.toml", r.Callback(), &r.stop);
  EXPECT_TRUE(result.stopped);
  // Iterations 0, 1 and 2 reported; the callback's SOLVER_ABORT ends the solve
  // there, and the second pass never starts.
  EXPECT_EQ(r.calls["global fit"], 3);
  EXPECT_EQ(r.calls.count("statistics"), 0u);
  EXPECT_TRUE(result.model.bones.empty());
}

TEST(CalibratorControlTest, FitMotionStops) {
  const Motion& m = ShortMotion();
  const CalibrationResult calibration = Calibrate(m.trajectories, MarkerSetOf(m.subject),
                                                  DefaultSkeleton(), FastOptions(), "p");
  ASSERT_FALSE(calibration.stopped);
  std::atomic<bool> stop{true};
  const MotionFit stopped = FitMotion(m.trajectories, DefaultSkeleton(), calibration,
                                      FitterOptions{}, 50, &stop);
  EXPECT_TRUE(stopped.stopped);
  EXPECT_TRUE(stopped.frames.empty());
  stop = false;
  const MotionFit full = FitMotion(m.trajectories, DefaultSkeleton(), calibration,
                                   FitterOptions{}, 50, &stop);
  EXPECT_FALSE(full.stopped);
  EXPECT_EQ(full.frames.size(), 16u);
}

}  // namespace
}  // namespace skeltrack
