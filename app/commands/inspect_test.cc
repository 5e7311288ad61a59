#include "app/commands/inspect.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "core/io/c3d.h"
#include "core/io/capture.h"
#include "core/util/atomic_file.h"
#include "tests/support/scratch_dir.h"

namespace skeltrack {
namespace {

namespace fs = std::filesystem;

long CountLines(const std::string& text) {
  return std::count(text.begin(), text.end(), '\n');
}

fs::path TmpDir() {
  const fs::path dir = testing_support::TestScratchDir("inspect_test");
  fs::create_directories(dir);
  return dir;
}

TEST(InspectTest, SyntheticC3dShowsValidityPerMarker) {
  MarkerTrajectories t;
  t.labels = {"LFHD", "RFHD"};
  t.frame_rate_hz = 50.0;
  t.Resize(10);
  for (int f = 0; f < 10; ++f) {
    for (int m = 0; m < 2; ++m) {
      if (m == 1 && (f == 3 || f == 4 || f == 7)) continue;  // two gaps
      t.valid[t.Index(f, m)] = 1;
      t.positions_mm[t.Index(f, m)] = Eigen::Vector3d(f, m, 1000);
      t.residuals[t.Index(f, m)] = 0.0f;
    }
  }
  const fs::path path = TmpDir() / "two.c3d";
  WriteC3d(path, t);
  std::ostringstream out;
  std::ostringstream err;
  InspectOptions options;
  options.path = path.string();
  ASSERT_EQ(RunInspect(options, out, err), 0) << err.str();
  const std::string text = out.str();
  EXPECT_NE(text.find("format: c3d (intel, float data, 0 analog values per frame)"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("markers: 2\n"), std::string::npos) << text;
  EXPECT_NE(text.find("frames: 10 (first frame 1)\n"), std::string::npos) << text;
  EXPECT_NE(text.find("rate: 50 Hz\n"), std::string::npos) << text;
  EXPECT_NE(text.find("valid: 85.0% of 20 samples"), std::string::npos) << text;
  EXPECT_NE(text.find("LFHD      100.0       10      0"), std::string::npos) << text;
  EXPECT_NE(text.find("RFHD       70.0        7      2"), std::string::npos) << text;
  EXPECT_TRUE(err.str().empty());
}

TEST(InspectTest, SharedTrcAndC3d) {
  const fs::path data(SKELTRACK_SHARED_DATA_DIR);
  if (!fs::exists(data)) GTEST_SKIP() << "no shared data at " << data;
  {
    std::ostringstream out, err;
    InspectOptions options;
    options.path = (data / "btkdata/TRCSamples/MOTEK/T.trc").string();
    ASSERT_EQ(RunInspect(options, out, err), 0) << err.str();
    EXPECT_NE(out.str().find("markers: 41\n"), std::string::npos) << out.str();
    EXPECT_NE(out.str().find("frames: 89 (first frame 1)\n"), std::string::npos);
    EXPECT_NE(out.str().find("rate: 30 Hz\n"), std::string::npos);
  }
  {
    std::ostringstream out, err;
    InspectOptions options;
    options.path = (data / "btkdata/C3DSamples/c3d.org/sample13/Dance.c3d").string();
    options.per_marker = false;
    ASSERT_EQ(RunInspect(options, out, err), 0) << err.str();
    EXPECT_NE(out.str().find("warning: POINT:DATA_START is 0"), std::string::npos)
        << out.str();
    EXPECT_EQ(out.str().find("Channel101"), std::string::npos);  // no table
  }
}

TEST(InspectTest, CaptureDirectoryShowsCentroidsPerCamera) {
  Capture capture;
  capture.name = "tiny";
  capture.frame_rate_hz = 100.0;
  for (int c = 0; c < 2; ++c) {
    Camera cam;
    cam.name = "cam_" + std::to_string(c);
    cam.width_px = 1280;
    cam.height_px = 1024;
    cam.K << 1400, 0, 640, 0, 1400, 512, 0, 0, 1;
    cam.cam_from_world_translation_mm = Eigen::Vector3d(100.0 * c, 0, 5000);
    capture.cameras.push_back(cam);
  }
  capture.frames.resize(3, std::vector<CameraCentroids>(2));
  capture.frames[0][0] = {Eigen::Vector2d(10, 20), Eigen::Vector2d(30, 40)};
  capture.frames[1][0] = {Eigen::Vector2d(11, 21)};
  capture.frames[2][1] = {Eigen::Vector2d(12, 22), Eigen::Vector2d(5, 6),
                          Eigen::Vector2d(7, 8)};
  const fs::path dir = TmpDir() / "capture";
  WriteCapture(dir, capture);
  std::ostringstream out, err;
  InspectOptions options;
  options.path = dir.string();
  options.per_frame = true;
  ASSERT_EQ(RunInspect(options, out, err), 0) << err.str();
  const std::string text = out.str();
  EXPECT_NE(text.find("capture: tiny\n"), std::string::npos) << text;
  EXPECT_NE(text.find("cameras: 2\n"), std::string::npos) << text;
  EXPECT_NE(text.find("frames: 3\n"), std::string::npos) << text;
  // cam_0: 3 centroids, min 0, mean 1.0, max 2, 1 empty frame.
  EXPECT_NE(
      text.find("cam_0     1280x1024          3      0      1.0      2           1"),
      std::string::npos)
      << text;
  EXPECT_NE(text.find("frame,cam_0,cam_1\n0,2,0\n1,1,0\n2,0,3\n"), std::string::npos)
      << text;
}

TEST(InspectTest, BadInputIsOneLineAndNonZero) {
  std::ostringstream out, err;
  InspectOptions options;
  options.path = (TmpDir() / "missing.c3d").string();
  EXPECT_EQ(RunInspect(options, out, err), 2);
  EXPECT_EQ(err.str(), "skeltrack inspect: " + options.path + ": no such file\n");

  const fs::path junk = TmpDir() / "junk.c3d";
  WriteFileAtomically(junk, std::string(600, 'x'));
  std::ostringstream out2, err2;
  options.path = junk.string();
  EXPECT_EQ(RunInspect(options, out2, err2), 2);
  EXPECT_NE(err2.str().find("not a C3D file"), std::string::npos) << err2.str();
  EXPECT_EQ(CountLines(err2.str()), 1);

  const fs::path other = TmpDir() / "notes.txt";
  WriteFileAtomically(other, "hello");
  std::ostringstream out3, err3;
  options.path = other.string();
  EXPECT_EQ(RunInspect(options, out3, err3), 2);
  EXPECT_NE(err3.str().find("cannot inspect '.txt' files"), std::string::npos);

  InspectOptions empty;
  EXPECT_FALSE(empty.Check().empty());
}

TEST(InspectTest, CommandLineParsing) {
  CLI::App app;
  int exit_code = -1;
  AddInspectCommand(app, &exit_code);
  const fs::path path = TmpDir() / "nothing_here.trc";
  std::vector<std::string> args = {path.string(), "inspect"};  // reversed for CLI11
  app.parse(args);
  EXPECT_EQ(exit_code, 2);
}

}  // namespace
}  // namespace skeltrack
