// `skeltrack calibrate`: a stop flag (Ctrl-C) ends it without MODEL.json;
// `--review MODEL.review.json` applies a reviewer's per-joint verdicts.

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <sstream>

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

}  // namespace
}  // namespace skeltrack
