#include "app/commands/convert.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "core/io/c3d.h"
#include "core/io/trajectory_io.h"
#include "tests/support/scratch_dir.h"

namespace skeltrack {
namespace {

namespace fs = std::filesystem;

long CountLines(const std::string& text) {
  return std::count(text.begin(), text.end(), '\n');
}

fs::path TmpDir() {
  const fs::path dir = testing_support::TestScratchDir("convert_test");
  fs::create_directories(dir);
  return dir;
}

TEST(ConvertTest, SharedC3dToTrcToCsvToC3d) {
  const fs::path c3d = fs::path(SKELTRACK_SHARED_DATA_DIR) / "cmu_c3d_to_xyz/01_01.c3d";
  if (!fs::exists(c3d)) GTEST_SKIP() << "no shared data at " << c3d;
  const MarkerTrajectories original = ReadC3d(c3d);
  const std::string trc = (TmpDir() / "01_01.trc").string();
  const std::string csv = (TmpDir() / "01_01.csv").string();
  const std::string back = (TmpDir() / "01_01_back.c3d").string();
  auto run = [](const std::string& in, const std::string& out_path, double rate) {
    ConvertOptions options;
    options.input = in;
    options.output = out_path;
    options.frame_rate_hz = rate;
    std::ostringstream out, err;
    const int code = RunConvert(options, out, err);
    EXPECT_EQ(code, 0) << err.str();
    EXPECT_NE(out.str().find("wrote " + out_path), std::string::npos) << out.str();
    return out.str();
  };
  EXPECT_NE(run(c3d.string(), trc, 0).find("42 markers, 2751 frames at 120 Hz"),
            std::string::npos);
  run(trc, csv, 0);
  run(csv, back, 120.0);  // markers.csv carries no rate
  const MarkerTrajectories result = ReadC3d(back);
  EXPECT_EQ(result.labels, original.labels);
  EXPECT_EQ(result.num_frames, original.num_frames);
  EXPECT_DOUBLE_EQ(result.frame_rate_hz, 120.0);
  EXPECT_EQ(result.valid, original.valid);
  for (size_t i = 0; i < original.positions_mm.size(); ++i) {
    if (original.valid[i]) {
      ASSERT_EQ(result.positions_mm[i], original.positions_mm[i]);
    }
  }
}

TEST(ConvertTest, C3dToC3dKeepsGroups) {
  const fs::path c3d =
      fs::path(SKELTRACK_SHARED_DATA_DIR) / "ezc3d_testfiles/Qualisys.c3d";
  if (!fs::exists(c3d)) GTEST_SKIP() << "no shared data at " << c3d;
  ConvertOptions options;
  options.input = c3d.string();
  options.output = (TmpDir() / "qualisys_copy.c3d").string();
  std::ostringstream out, err;
  ASSERT_EQ(RunConvert(options, out, err), 0) << err.str();
  const C3dFile a = ReadC3dFile(c3d);
  const C3dFile b = ReadC3dFile(options.output);
  for (const C3dGroup& g : a.groups) EXPECT_NE(b.FindGroup(g.name), nullptr) << g.name;
  EXPECT_EQ(a.analog, b.analog);
}

TEST(ConvertTest, OptionsCheck) {
  ConvertOptions o;
  EXPECT_FALSE(o.Check().empty());
  o.input = "a.c3d";
  o.output = "b.bvh";
  EXPECT_EQ(o.Check(), "'b.bvh': unknown extension '.bvh' (.c3d, .trc or .csv)");
  o.output = "b.TRC";
  EXPECT_EQ(o.Check(), "");
  o.frame_rate_hz = -1;
  EXPECT_EQ(o.Check(), "frame-rate = -1 is outside [0, 1e6] Hz");
}

TEST(ConvertTest, BadInputIsOneLineAndNonZero) {
  ConvertOptions options;
  options.input = (TmpDir() / "absent.trc").string();
  options.output = (TmpDir() / "absent.c3d").string();
  std::ostringstream out, err;
  EXPECT_EQ(RunConvert(options, out, err), 2);
  EXPECT_EQ(err.str().rfind("skeltrack convert: ", 0), 0u) << err.str();
  EXPECT_NE(err.str().find("absent.trc"), std::string::npos) << err.str();
  EXPECT_EQ(CountLines(err.str()), 1);
  EXPECT_FALSE(fs::exists(options.output));

  options.output = "x.bvh";
  std::ostringstream out2, err2;
  EXPECT_EQ(RunConvert(options, out2, err2), 2);
  EXPECT_NE(err2.str().find("unknown extension"), std::string::npos);
}

}  // namespace
}  // namespace skeltrack
