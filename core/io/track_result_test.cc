#include "core/io/track_result.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "tests/support/scratch_dir.h"

namespace skeltrack {
namespace {

namespace fs = std::filesystem;

fs::path TmpFile(const std::string& name) {
  const fs::path dir = testing_support::TestScratchDir("track_result_test");
  fs::create_directories(dir);
  return dir / name;
}

TrackResult MakeResult() {
  TrackResult r;
  r.labels = {"LSHO", "male:RSHO", "C7"};
  r.camera_names = {"cam_0", "cam_3", "cam_5"};
  r.Resize(3);
  for (int f = 0; f < 3; ++f) {
    for (int l = 0; l < 3; ++l) {
      LabelledPoint& p = r.At(f, l);
      p.position_mm = Eigen::Vector3d(-180.4 + f, 1403.1 + l, 249.7 + 0.1 * f * l);
      p.source = static_cast<MarkerSource>((f * 3 + l) % 8);
      p.residual_px = 0.21 * (l + 1);
      p.cameras = {l % 3, (l + 1) % 3};
    }
  }
  r.At(1, 2).source = MarkerSource::kMissing;
  r.At(1, 2).cameras.clear();
  r.At(2, 0).residual_px = std::numeric_limits<double>::quiet_NaN();
  r.At(2, 0).cameras.clear();
  return r;
}

TEST(TrackResultTest, SourceNamesRoundTrip) {
  for (int i = 0; i <= static_cast<int>(MarkerSource::kMissing); ++i) {
    const auto s = static_cast<MarkerSource>(i);
    EXPECT_EQ(MarkerSourceFromString(ToString(s)), s);
  }
  EXPECT_EQ(ToString(MarkerSource::kClosestLimb), "closest_limb");
  EXPECT_FALSE(MarkerSourceFromString("Tracked").has_value());
  EXPECT_FALSE(MarkerSourceFromString("").has_value());
}

TEST(TrackResultTest, FindLabelIgnoresSubjectPrefix) {
  const TrackResult r = MakeResult();
  EXPECT_EQ(r.FindLabel("LSHO"), 0);
  EXPECT_EQ(r.FindLabel("RSHO"), 1);
  EXPECT_EQ(r.FindLabel("male:RSHO"), 1);
  EXPECT_EQ(r.FindLabel("female:C7"), 2);
  EXPECT_EQ(r.FindLabel("RKNE"), -1);
}

TEST(TrackResultTest, MarkersCsvRoundTrip) {
  const TrackResult r = MakeResult();
  const fs::path path = TmpFile("markers.csv");
  WriteMarkersCsv(path, r);
  const std::string text = ReadFileToString(path);
  EXPECT_EQ(text.substr(0, text.find('\n')), "frame,label,x,y,z,source,residual,cameras");
  EXPECT_NE(text.find("1,C7,,,,missing,,\n"), std::string::npos) << text;
  const TrackResult back = ReadMarkersCsv(path);
  ASSERT_EQ(back.labels, r.labels);
  ASSERT_EQ(back.num_frames, 3);
  for (int f = 0; f < 3; ++f) {
    for (int l = 0; l < 3; ++l) {
      const LabelledPoint& a = r.At(f, l);
      const LabelledPoint& b = back.At(f, l);
      EXPECT_EQ(a.source, b.source);
      if (a.source == MarkerSource::kMissing) continue;
      EXPECT_EQ(a.position_mm, b.position_mm);  // shortest round-trip numbers
      if (std::isnan(a.residual_px)) {
        EXPECT_TRUE(std::isnan(b.residual_px));
      } else {
        EXPECT_EQ(a.residual_px, b.residual_px);
      }
      ASSERT_EQ(a.cameras.size(), b.cameras.size());
      for (size_t c = 0; c < a.cameras.size(); ++c) {
        EXPECT_EQ(r.camera_names[a.cameras[c]], back.camera_names[b.cameras[c]]);
      }
    }
  }
}

TEST(TrackResultTest, MissingRowsBecomeMissingPoints) {
  const fs::path path = TmpFile("sparse.csv");
  WriteFileAtomically(path,
                      "frame,label,x,y,z,source,residual\n"
                      "0,A,1,2,3,tracked,0.5\n"
                      "2,B,4,5,6,predicted,\n");
  const TrackResult r = ReadMarkersCsv(path);
  EXPECT_EQ(r.num_frames, 3);
  EXPECT_EQ(r.labels, (std::vector<std::string>{"A", "B"}));
  EXPECT_EQ(r.At(0, 1).source, MarkerSource::kMissing);
  EXPECT_EQ(r.At(1, 0).source, MarkerSource::kMissing);
  EXPECT_EQ(r.At(2, 1).source, MarkerSource::kPredicted);
  EXPECT_TRUE(std::isnan(r.At(2, 1).residual_px));
  EXPECT_TRUE(r.camera_names.empty());
}

TEST(TrackResultTest, BadRowsNameFileLineAndField) {
  const std::string header = "frame,label,x,y,z,source,residual,cameras\n";
  auto error_of = [&](const std::string& name, const std::string& text) -> std::string {
    const fs::path path = TmpFile(name);
    WriteFileAtomically(path, text);
    try {
      ReadMarkersCsv(path);
    } catch (const InputError& e) {
      return std::string(e.what()).substr(path.string().size());
    }
    return "no error";
  };
  EXPECT_EQ(error_of("neg.csv", header + "0,A,1,2,3,tracked,,\n-1,A,1,2,3,tracked,,\n"),
            ":3: frame: frame -1 out of range (0-based, >= 0)");
  EXPECT_EQ(error_of("nan.csv", header + "0,A,nan,2,3,tracked,,\n"),
            ":2: x: not a finite number: 'nan'");
  EXPECT_EQ(error_of("word.csv", header + "0,A,1,two,3,tracked,,\n"),
            ":2: y: not a number: 'two'");
  EXPECT_EQ(error_of("src.csv", header + "0,A,1,2,3,guessed,,\n"),
            ":2: source: unknown source 'guessed'");
  EXPECT_EQ(error_of("dup.csv", header + "0,A,1,2,3,tracked,,\n0,A,1,2,3,tracked,,\n"),
            ":3: label: frame 0 label 'A' appears twice");
  EXPECT_EQ(error_of("col.csv", "frame,label,x,y,source\n0,A,1,2,tracked\n"),
            ":1: z: required column is missing from the header");
  EXPECT_EQ(error_of("empty_z.csv", header + "0,A,1,2,,tracked,,\n"),
            ":2: z: empty field, a number is required");
  EXPECT_EQ(error_of("frac.csv", header + "0.5,A,1,2,3,tracked,,\n"),
            ":2: frame: not an integer: '0.5'");
  EXPECT_EQ(error_of("short.csv", header + "0,A,1,2\n"),
            ":2: source: missing field (row has 4 fields)");
  EXPECT_EQ(error_of("res.csv", header + "0,A,1,2,3,tracked,-1,\n"),
            ":2: residual: negative residual -1");
  EXPECT_EQ(error_of("miss.csv", header + "0,A,1,2,3,missing,,\n"),
            ":2: x: a 'missing' row must leave x, y, z empty");
  EXPECT_EQ(error_of("cams.csv", header + "0,A,1,2,3,tracked,,cam_0;;cam_1\n"),
            ":2: cameras: empty camera name in the ';'-separated list");
  EXPECT_EQ(error_of("huge.csv", header + "1000000000,A,1,2,3,tracked,,\n").substr(0, 9),
            ": frame: ");
  EXPECT_THROW(ReadMarkersCsv(TmpFile("nonexistent.csv")), InputError);
}

}  // namespace
}  // namespace skeltrack
