// `skeltrack calibrate`: a stop flag (Ctrl-C) ends it without MODEL.json;
// `--review MODEL.review.json` applies a reviewer's per-joint verdicts.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <sstream>
#include <string>

#include "app/commands/calibrate.h"
#include "core/calibration/calibration_model.h"
#include "core/calibration/procedural_subject_test_util.h"
#include "core/io/markerset.h"
#include "core/io/truth.h"
#include "core/util/atomic_file.h"
#include "tests/support/scratch_dir.h"

namespace skeltrack {
namespace {

namespace fs = std::filesystem;

// The procedural subject's calibration motion as truth markers.csv and its
// marker set, in `dir`; options calibrating it quickly.
CalibrateCommandOptions WriteMotion(const fs::path& dir) {
  const SkeletonDefinition& s = DefaultSkeleton();
  const testing::Subject subject = testing::MakeSubject(s, 100);
  WriteTruthMarkers(dir / "markers.csv", testing::Observe(s, subject, 0.5, 0.02, 3));
  WriteMarkerSet(dir / "markerset.toml", testing::MarkerSetOf(subject));
  CalibrateCommandOptions options;
  options.markers = (dir / "markers.csv").string();
  options.markerset = (dir / "markerset.toml").string();
  options.output = (dir / "MODEL.json").string();
  options.motion_stride = 20;
  options.calibration.max_fit_frames = 30;
  options.calibration.global_fit.max_iterations = 10;
  return options;
}

TEST(CalibrateReviewTest, StopFlagEndsWithoutModel) {
  const fs::path dir = testing_support::TestScratchDir("calibrate_review");
  const CalibrateCommandOptions options = WriteMotion(dir);
  std::atomic<bool> stop{true};
  std::ostringstream out, err;
  EXPECT_EQ(RunCalibrate(options, out, err, &stop), 130);
  EXPECT_NE(err.str().find("stopped"), std::string::npos) << err.str();
  EXPECT_FALSE(fs::exists(options.output));
  // Stopped from the progress callback in the global fit: no model either.
  stop = false;
  int global_fit_reports = 0;
  EXPECT_EQ(RunCalibrate(options, out, err, &stop,
                         [&](const CalibrationProgress& p) {
                           if (p.phase != "global fit") return;
                           ++global_fit_reports;
                           stop = true;
                         }),
            130);
  EXPECT_EQ(global_fit_reports, 1);
  EXPECT_FALSE(fs::exists(options.output));
}

// `skeltrack calibrate` interrupted by SIGINT (Ctrl-C) once its progress
// line shows the joint centres being estimated: exit 130, no MODEL.json.
TEST(CalibrateReviewTest, CtrlCStopsTheCommand) {
  const fs::path dir = testing_support::TestScratchDir("calibrate_review");
  const CalibrateCommandOptions options = WriteMotion(dir);
  int pipe_fds[2];
  ASSERT_EQ(pipe(pipe_fds), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    dup2(pipe_fds[1], STDERR_FILENO);
    close(pipe_fds[0]);
    close(pipe_fds[1]);
    execl(SKELTRACK_CLI_BINARY, SKELTRACK_CLI_BINARY, "calibrate", "--markers",
          options.markers.c_str(), "--markerset", options.markerset.c_str(), "-o",
          options.output.c_str(), "--progress", "1", static_cast<char*>(nullptr));
    _exit(127);
  }
  close(pipe_fds[1]);
  // Waits for the progress line (no timing: the output says where it is).
  std::string seen;
  char buffer[256];
  bool interrupted = false;
  ssize_t n = 0;
  while ((n = read(pipe_fds[0], buffer, sizeof buffer)) > 0) {
    seen.append(buffer, static_cast<size_t>(n));
    if (!interrupted && seen.find("calibrate: joint centres") != std::string::npos) {
      kill(pid, SIGINT);
      interrupted = true;
    }
  }
  close(pipe_fds[0]);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(interrupted) << seen;
  ASSERT_TRUE(WIFEXITED(status)) << seen;
  EXPECT_EQ(WEXITSTATUS(status), 130) << seen;
  EXPECT_NE(seen.find("stopped; " + options.output + " not written"), std::string::npos)
      << seen;
  EXPECT_FALSE(fs::exists(options.output));
}

TEST(CalibrateReviewTest, ProgressLineOnRequest) {
  const fs::path dir = testing_support::TestScratchDir("calibrate_review");
  CalibrateCommandOptions options = WriteMotion(dir);
  options.progress = 1;
  std::ostringstream out, err;
  ASSERT_EQ(RunCalibrate(options, out, err), 0) << err.str();
  for (const char* phase : {"calibrate: joint centres", "calibrate: per-frame fit",
                            "calibrate: global fit"}) {
    EXPECT_NE(err.str().find(std::string("\r") + phase), std::string::npos) << phase;
  }
  options.progress = 0;
  std::ostringstream quiet;
  ASSERT_EQ(RunCalibrate(options, out, quiet), 0);
  EXPECT_EQ(quiet.str().find("\rcalibrate: "), std::string::npos) << quiet.str();
}

const JointStatistics& Joint(const CalibrationModel& model, const std::string& name) {
  for (const JointStatistics& j : model.joints) {
    if (j.joint == name) return j;
  }
  ADD_FAILURE() << "no joint " << name;
  return model.joints.front();
}

TEST(CalibrateReviewTest, ReviewFileIsAppliedAndRecorded) {
  const fs::path dir = testing_support::TestScratchDir("calibrate_review");
  CalibrateCommandOptions options = WriteMotion(dir);
  std::ostringstream out, err;
  ASSERT_EQ(RunCalibrate(options, out, err), 0) << err.str();
  const CalibrationModel before = LoadModel(options.output);
  ASSERT_EQ(Joint(before, "l_elbow").method, "sphere_fit");
  EXPECT_EQ(Joint(before, "l_elbow").review, "");

  // As the studio writes it: a re-run with a coverage bar above the elbow's
  // coverage (its fallback), a rejected wrist, an accepted hip.
  const fs::path review = dir / "MODEL.review.json";
  WriteFileAtomically(review, R"({
  "format": "skeltrack-joint-review", "version": 1, "model": "MODEL.json",
  "joints": [
    {"joint": "l_elbow", "verdict": "rerun",
     "options": {"min_coverage_deg": 170, "max_residual_mm": 25,
                 "rigid_max_distance_range_mm": 10},
     "rerun": {"method": "marker_midpoint", "residual_mm": 0.0}},
    {"joint": "r_wrist", "verdict": "rejected"},
    {"joint": "l_hip", "verdict": "accepted"}
  ]
})");
  options.review = review.string();
  out.str("");
  ASSERT_EQ(RunCalibrate(options, out, err), 0) << err.str();
  const CalibrationModel after = LoadModel(options.output);
  EXPECT_EQ(Joint(after, "l_elbow").method, "marker_midpoint");
  EXPECT_EQ(Joint(after, "l_elbow").review, "rerun");
  EXPECT_EQ(Joint(after, "r_wrist").method, "marker_midpoint");
  EXPECT_EQ(Joint(after, "r_wrist").review, "rejected");
  EXPECT_EQ(Joint(after, "l_hip").review, "accepted");
  EXPECT_EQ(Joint(after, "l_hip").method, Joint(before, "l_hip").method);
  EXPECT_NEAR(Joint(after, "l_hip").residual_mm, Joint(before, "l_hip").residual_mm,
              1e-6);
  EXPECT_EQ(Joint(after, "r_elbow").review, "");
  // The summary shows them.
  EXPECT_NE(out.str().find("[rerun]"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("[rejected]"), std::string::npos);
}

TEST(CalibrateReviewTest, MalformedReviewIsAnInputError) {
  const fs::path dir = testing_support::TestScratchDir("calibrate_review");
  CalibrateCommandOptions options = WriteMotion(dir);
  const fs::path review = dir / "MODEL.review.json";
  options.review = review.string();
  auto run = [&](const std::string& text) {
    WriteFileAtomically(review, text);
    std::ostringstream out, err;
    EXPECT_EQ(RunCalibrate(options, out, err), 2);
    EXPECT_FALSE(fs::exists(options.output));
    return err.str();
  };
  std::string message = run("{\"joints\": [\n  {\"joint\": \"l_knee\",,}\n]}");
  EXPECT_NE(message.find(review.string() + ":2:"), std::string::npos) << message;
  message = run(R"({"joints": [{"joint": "l_knee", "verdict": "redo"}]})");
  EXPECT_NE(message.find(review.string()), std::string::npos) << message;
  EXPECT_NE(message.find("/joints/0/verdict"), std::string::npos) << message;
  message = run(R"({"joints": [{"joint": "l_knee", "verdict": "rerun",
                               "options": {"max_residual_mm": "big"}}]})");
  EXPECT_NE(message.find("/joints/0/options/max_residual_mm"), std::string::npos)
      << message;
  options.review = (dir / "absent.review.json").string();
  std::ostringstream out, err;
  EXPECT_EQ(RunCalibrate(options, out, err), 2);
  EXPECT_NE(err.str().find("absent.review.json"), std::string::npos) << err.str();
}

}  // namespace
}  // namespace skeltrack
