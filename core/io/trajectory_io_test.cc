#include "core/io/trajectory_io.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/io/c3d.h"
#include "core/util/error.h"
#include "tests/support/scratch_dir.h"

namespace skeltrack {
namespace {

namespace fs = std::filesystem;

fs::path TmpFile(const std::string& name) {
  const fs::path dir = testing_support::TestScratchDir("trajectory_io_test");
  fs::create_directories(dir);
  return dir / name;
}

MarkerTrajectories MakeTrajectories() {
  MarkerTrajectories t;
  t.labels = {"LFHD", "RFHD", "C7"};
  t.frame_rate_hz = 100.0;
  t.first_frame = 0;
  t.Resize(4);
  for (int f = 0; f < 4; ++f) {
    for (int m = 0; m < 3; ++m) {
      if (f == 2 && m == 1) continue;
      const size_t i = t.Index(f, m);
      t.valid[i] = 1;
      t.positions_mm[i] = Eigen::Vector3d(100.5 * m, 1500.25 + f, -20.125 * f);
      t.residuals[i] = 0.25f * static_cast<float>(m);
      t.camera_masks[i] = static_cast<uint8_t>(0b0000101 << m);
    }
  }
  return t;
}

TEST(TrajectoryIoTest, TrackResultConversionsKeepPointsAndCameras) {
  const MarkerTrajectories t = MakeTrajectories();
  const TrackResult r = TrackResultFromTrajectories(t);
  ASSERT_EQ(r.camera_names.size(), 7u);
  EXPECT_EQ(r.At(2, 1).source, MarkerSource::kMissing);
  EXPECT_EQ(r.At(0, 1).source, MarkerSource::kTracked);
  EXPECT_EQ(r.At(0, 1).cameras, (std::vector<int>{1, 3}));
  const MarkerTrajectories back = TrajectoriesFromTrackResult(r);
  EXPECT_EQ(back.labels, t.labels);
  EXPECT_EQ(back.valid, t.valid);
  EXPECT_EQ(back.camera_masks, t.camera_masks);
  EXPECT_EQ(back.residuals, t.residuals);
  EXPECT_EQ(back.positions_mm, t.positions_mm);
}

TEST(TrajectoryIoTest, EveryFormatRoundTrips) {
  const MarkerTrajectories t = MakeTrajectories();
  for (const char* name : {"t.c3d", "t.trc", "t.csv", "T.C3D"}) {
    SCOPED_TRACE(name);
    WriteTrajectories(TmpFile(name), t);
    const MarkerTrajectories back = ReadTrajectories(TmpFile(name));
    EXPECT_EQ(back.labels, t.labels);
    EXPECT_EQ(back.num_frames, t.num_frames);
    EXPECT_EQ(back.valid, t.valid);
    EXPECT_DOUBLE_EQ(back.frame_rate_hz, 100.0);
    for (size_t i = 0; i < t.positions_mm.size(); ++i) {
      if (t.valid[i]) {
        EXPECT_EQ(back.positions_mm[i], t.positions_mm[i]);
      }
    }
  }
}

TEST(TrajectoryIoTest, UnknownExtensionIsAnInputError) {
  EXPECT_THROW(ReadTrajectories(TmpFile("x.bvh")), InputError);
  EXPECT_THROW(WriteTrajectories(TmpFile("x.txt"), MakeTrajectories()), InputError);
  EXPECT_EQ(LowerExtension("a/b/Trial.TRC"), ".trc");
}

TEST(TrajectoryIoTest, SharedC3dToTrcAndBack) {
  const fs::path c3d =
      fs::path(SKELTRACK_SHARED_DATA_DIR) / "mocaprecovery_numediart/85_02.c3d";
  if (!fs::exists(c3d)) GTEST_SKIP() << "no shared data at " << c3d;
  const MarkerTrajectories t = ReadTrajectories(c3d);
  WriteTrajectories(TmpFile("85_02.trc"), t);
  WriteTrajectories(TmpFile("85_02.csv"), t);
  const MarkerTrajectories trc = ReadTrajectories(TmpFile("85_02.trc"));
  const MarkerTrajectories csv = ReadTrajectories(TmpFile("85_02.csv"));
  EXPECT_EQ(trc.labels, t.labels);
  EXPECT_EQ(csv.labels, t.labels);
  EXPECT_EQ(trc.valid, t.valid);
  EXPECT_EQ(csv.valid, t.valid);
  for (size_t i = 0; i < t.positions_mm.size(); ++i) {
    if (!t.valid[i]) continue;
    ASSERT_EQ(trc.positions_mm[i], t.positions_mm[i]);
    ASSERT_EQ(csv.positions_mm[i], t.positions_mm[i]);
  }
}

}  // namespace
}  // namespace skeltrack
