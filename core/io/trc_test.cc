#include "core/io/trc.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/util/error.h"

namespace skeltrack {
namespace {

namespace fs = std::filesystem;

fs::path SharedData() { return fs::path(SKELTRACK_SHARED_DATA_DIR); }

const char kSmallTrc[] =
    "PathFileType\t4\t(X/Y/Z)\tsmall.trc\n"
    "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
    "OrigDataStartFrame\tOrigNumFrames\n"
    "100\t100\t3\t2\tm\t100\t1\t3\n"
    "Frame#\tTime\tA\t\t\tB\t\t\n"
    "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
    "\n"
    "1\t0\t0.1\t0.2\t0.3\t1\t2\t3\n"
    "2\t0.01\t0.1\t0.2\t0.4\t\t\t\n"
    "3\t0.02\t0.1\t0.2\t0.5\tNaN\tNaN\tNaN\n";

TEST(TrcTest, ParsesUnitsGapsAndFrames) {
  const TrcFile trc = ParseTrc(kSmallTrc, "small.trc");
  const MarkerTrajectories& t = trc.trajectories;
  EXPECT_EQ(trc.units, "m");
  ASSERT_EQ(t.labels, (std::vector<std::string>{"A", "B"}));
  EXPECT_EQ(t.num_frames, 3);
  EXPECT_EQ(t.first_frame, 1);
  EXPECT_DOUBLE_EQ(t.frame_rate_hz, 100.0);
  EXPECT_TRUE(t.Valid(0, 0));
  EXPECT_NEAR((t.Position(0, 0) - Eigen::Vector3d(100, 200, 300)).norm(), 0, 1e-9);
  EXPECT_NEAR((t.Position(0, 1) - Eigen::Vector3d(1000, 2000, 3000)).norm(), 0, 1e-9);
  EXPECT_FALSE(t.Valid(1, 1));  // empty cells
  EXPECT_FALSE(t.Valid(2, 1));  // NaN cells
  EXPECT_TRUE(trc.warnings.empty());
}

TEST(TrcTest, DoubledTabsAndPaddingInTheHeader) {
  const std::string text =
      "PathFileType  4\t(X/Y/Z) C:\\some\\path\\\n"
      "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
      "OrigDataStartFrame\tOrigNumFrames\n"
      "  100.0\t\t  100.0\t\t    2\t\t     1\t\t mm\t  100.0\t      1\t    2\n"
      "Frame#\tTime\t\tR.Shoulder\t\t\t\n"
      "\t\tX1\tY1\tZ1\n"
      "\n"
      "1\t0.000\t10.5\t20.5\t30.5\n"
      "2\t0.010\t11.5\t21.5\t31.5\n";
  const TrcFile trc = ParseTrc(text, "padded.trc");
  ASSERT_EQ(trc.trajectories.labels, (std::vector<std::string>{"R.Shoulder"}));
  EXPECT_EQ(trc.trajectories.num_frames, 2);
  EXPECT_EQ(trc.trajectories.Position(1, 0), Eigen::Vector3d(11.5, 21.5, 31.5));
}

TEST(TrcTest, BadInputNamesFileLineAndField) {
  auto error_of = [](const std::string& text) -> std::string {
    try {
      ParseTrc(text, "bad.trc");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  std::string base = kSmallTrc;
  // Junk number.
  std::string junk = base;
  junk.replace(junk.find("0.2\t0.3"), 3, "abc");
  EXPECT_EQ(error_of(junk), "bad.trc:7: A Y: not a number: 'abc'");
  // Negative frame.
  std::string negative = base;
  negative.replace(negative.find("\n2\t0.01"), 2, "\n-2");
  EXPECT_EQ(error_of(negative), "bad.trc:8: Frame#: frame number -2 out of range");
  // Missing column.
  std::string short_row = base;
  short_row.replace(short_row.find("\t1\t2\t3\n"), 7, "\t1\t2\n");
  EXPECT_EQ(error_of(short_row),
            "bad.trc:7: B Z: missing column (row has 7 cells, 8 needed)");
  // Infinity is not a coordinate.
  std::string inf = base;
  inf.replace(inf.find("0.1\t0.2\t0.3"), 3, "inf");
  EXPECT_NE(error_of(inf).find("bad.trc:7: A X"), std::string::npos);
  // Partly given.
  std::string partial = base;
  partial.replace(partial.find("0.1\t0.2\t0.4"), 11, "0.1\t\t0.4");
  EXPECT_EQ(error_of(partial), "bad.trc:8: A: some but not all of X, Y, Z are given");
  // Unknown unit; not a TRC; truncated header.
  std::string feet = base;
  feet.replace(feet.find("\tm\t"), 3, "\tft\t");
  EXPECT_EQ(error_of(feet), "bad.trc:3: Units: unknown length unit 'ft' (mm, cm or m)");
  EXPECT_NE(error_of("hello\nworld\n\n\n\n").find("PathFileType"), std::string::npos);
  EXPECT_NE(error_of("PathFileType\t4\n").find("header"), std::string::npos);
  std::string no_rate = base;
  no_rate.replace(no_rate.find("100\t100"), 3, "x");
  EXPECT_EQ(error_of(no_rate), "bad.trc:3: DataRate: not a number: 'x'");
}

TEST(TrcTest, WriteReadRoundTripIsExact) {
  const TrcFile original = ParseTrc(kSmallTrc, "small.trc");
  const TrcFile back = ParseTrc(SerializeTrc(original.trajectories), "back.trc");
  EXPECT_EQ(back.trajectories.labels, original.trajectories.labels);
  EXPECT_EQ(back.trajectories.valid, original.trajectories.valid);
  EXPECT_EQ(back.trajectories.first_frame, original.trajectories.first_frame);
  EXPECT_EQ(back.units, "mm");
  for (size_t i = 0; i < back.trajectories.positions_mm.size(); ++i) {
    if (back.trajectories.valid[i]) {
      EXPECT_EQ(back.trajectories.positions_mm[i], original.trajectories.positions_mm[i]);
    }
  }
}

TEST(TrcTest, EverySharedTrcLoads) {
  if (!fs::exists(SharedData())) GTEST_SKIP() << "no shared data at " << SharedData();
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(SharedData())) {
    if (e.path().extension() != ".trc") continue;
    SCOPED_TRACE(e.path().string());
    ++files;
    const TrcFile trc = ReadTrcFile(e.path());
    const MarkerTrajectories& t = trc.trajectories;
    EXPECT_GT(t.NumMarkers(), 20);
    EXPECT_GT(t.num_frames, 50);
    EXPECT_GT(t.frame_rate_hz, 0);
    size_t valid = 0;
    for (uint8_t v : t.valid) valid += v;
    EXPECT_GT(valid, t.valid.size() / 2);
    // A marker at exactly the origin is a gap, never a position.
    for (size_t i = 0; i < t.valid.size(); ++i) {
      if (t.valid[i]) {
        ASSERT_NE(t.positions_mm[i], Eigen::Vector3d::Zero());
      }
    }
    // Round trip through the writer is exact.
    const TrcFile back = ParseTrc(SerializeTrc(t), "back.trc");
    EXPECT_EQ(back.trajectories.valid, t.valid);
    for (size_t i = 0; i < t.positions_mm.size(); ++i) {
      if (t.valid[i]) {
        ASSERT_EQ(back.trajectories.positions_mm[i], t.positions_mm[i]);
      }
    }
  }
  EXPECT_EQ(files, 12);
}

TEST(TrcTest, KnownFilesKeepTheirAxesAndLayout) {
  if (!fs::exists(SharedData())) GTEST_SKIP() << "no shared data at " << SharedData();
  // Padded / doubled-tab header.
  const TrcFile walk = ReadTrcFile(SharedData() /
                                   "opensim_models/Pipelines/Rajagopal/ExpData/"
                                   "motion_capture_walk.trc");
  EXPECT_EQ(walk.trajectories.NumMarkers(), 41);
  EXPECT_EQ(walk.trajectories.num_frames, 238);
  EXPECT_EQ(walk.trajectories.labels[0], "R.Shoulder");
  EXPECT_DOUBLE_EQ(walk.trajectories.frame_rate_hz, 100.0);
  // Y-up (OpenSim): the shoulder's height is its Y, kept as in the file.
  const Eigen::Vector3d shoulder = walk.trajectories.Position(0, 0);
  EXPECT_GT(shoulder.y(), 1000.0);
  EXPECT_LT(shoulder.y(), 1800.0);
  // Zero-filled gaps: Hamner's running trial has an empty L.Bicep.
  const TrcFile running =
      ReadTrcFile(SharedData() / "opensim_models/Pipelines/Hamner/subject02_running.trc");
  const int bicep = running.trajectories.Find("L.Bicep");
  ASSERT_GE(bicep, 0);
  for (int f = 0; f < running.trajectories.num_frames; ++f) {
    EXPECT_FALSE(running.trajectories.Valid(f, bicep));
  }
  EXPECT_TRUE(running.trajectories.Valid(0, 0));
  ASSERT_FALSE(running.warnings.empty());
  EXPECT_NE(running.warnings[0].find("600 samples at exactly (0, 0, 0)"),
            std::string::npos)
      << running.warnings[0];
  // More data columns than named markers: the names win, with a warning.
  const TrcFile sprint = ReadTrcFile(SharedData() / "btkdata/TRCSamples/SprintCalib.trc");
  EXPECT_EQ(sprint.trajectories.NumMarkers(), 65);
  EXPECT_EQ(sprint.trajectories.num_frames, 337);
  ASSERT_FALSE(sprint.warnings.empty());
  EXPECT_NE(sprint.warnings[0].find("beyond the 65 named markers"), std::string::npos);
}

}  // namespace
}  // namespace skeltrack
