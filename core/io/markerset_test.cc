#include "core/io/markerset.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/util/error.h"
#include "tests/support/scratch_dir.h"

namespace skeltrack {
namespace {

namespace fs = std::filesystem;

fs::path ScratchFile(const std::string& name, const std::string& text) {
  const fs::path dir = testing_support::TestScratchDir("io_markerset_test");
  fs::create_directories(dir);
  const fs::path path = dir / name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

template <typename F>
InputError ExpectInputError(F load) {
  try {
    load();
  } catch (const InputError& error) {
    return error;
  }
  ADD_FAILURE() << "no InputError thrown";
  return InputError("", 0, "", "");
}

TEST(MarkerSetTest, LoadsInFileOrder) {
  const MarkerSet set = LoadMarkerSet(ScratchFile("set.toml", R"(# a marker set
[markers]
RSHO = { joint = "r_shoulder" }
LSHO = { joint = "l_shoulder" }
LFRA = { segment = "l_forearm" }
"male:LELB" = { joint = "l_elbow", segment = "l_upper_arm" }
)"));
  ASSERT_EQ(set.NumMarkers(), 4);
  EXPECT_EQ(set.markers[0].label, "RSHO");
  EXPECT_EQ(set.markers[0].joint, "r_shoulder");
  EXPECT_EQ(set.markers[1].label, "LSHO");
  EXPECT_EQ(set.markers[2].joint, "");
  EXPECT_EQ(set.markers[2].segment, "l_forearm");
  EXPECT_EQ(set.markers[3].label, "male:LELB");
  EXPECT_EQ(set.markers[3].segment, "l_upper_arm");
  EXPECT_EQ(set.Find("LSHO"), 1);
  EXPECT_EQ(set.Find("LELB"), 3);
  EXPECT_EQ(set.Find("female:LELB"), 3);
  EXPECT_EQ(set.Find("subject:RSHO"), 0);
  EXPECT_EQ(set.Find("LKNE"), -1);
}

TEST(MarkerSetTest, StripSubjectPrefix) {
  EXPECT_EQ(StripSubjectPrefix("male:LFHD"), "LFHD");
  EXPECT_EQ(StripSubjectPrefix("LFHD"), "LFHD");
  EXPECT_EQ(StripSubjectPrefix("a:b:LFHD"), "LFHD");
  EXPECT_EQ(StripSubjectPrefix(""), "");
}

TEST(MarkerSetTest, RoundTrip) {
  MarkerSet set;
  set.markers = {{"LSHO", "l_shoulder", ""},
                 {"sub:R.ELB", "r_elbow", "r_upper_arm"},
                 {"T10", "", "lumbar_segment"},
                 {"Q\"uote", "neck", ""}};
  const fs::path path = ScratchFile("round_trip.toml", "");
  WriteMarkerSet(path, set);
  const MarkerSet loaded = LoadMarkerSet(path);
  ASSERT_EQ(loaded.NumMarkers(), set.NumMarkers());
  for (int i = 0; i < set.NumMarkers(); ++i) {
    EXPECT_EQ(loaded.markers[i].label, set.markers[i].label);
    EXPECT_EQ(loaded.markers[i].joint, set.markers[i].joint);
    EXPECT_EQ(loaded.markers[i].segment, set.markers[i].segment);
  }
}

TEST(MarkerSetTest, Errors) {
  InputError error = ExpectInputError([] {
    LoadMarkerSet(ScratchFile("no_table.toml", "[marker]\nA = { joint = \"neck\" }\n"));
  });
  EXPECT_EQ(error.field(), "markers");

  error = ExpectInputError([] {
    LoadMarkerSet(
        ScratchFile("type.toml", "[markers]\nA = { joint = \"neck\" }\nB = 3\n"));
  });
  EXPECT_EQ(error.line(), 3);
  EXPECT_EQ(error.field(), "markers.B");

  error = ExpectInputError([] {
    LoadMarkerSet(ScratchFile("joint_type.toml", "[markers]\nA = { joint = 7 }\n"));
  });
  EXPECT_EQ(error.line(), 2);
  EXPECT_EQ(error.field(), "markers.A.joint");

  error = ExpectInputError([] {
    LoadMarkerSet(ScratchFile("no_joint.toml", "[markers]\nA = { side = \"left\" }\n"));
  });
  EXPECT_EQ(error.field(), "markers.A.joint");

  error = ExpectInputError([] {
    LoadMarkerSet(ScratchFile("dup.toml",
                              "[markers]\nA = { joint = \"neck\" }\n"
                              "\"s:A\" = { joint = \"pelvis\" }\n"));
  });
  EXPECT_EQ(error.line(), 3);

  error = ExpectInputError([] {
    LoadMarkerSet(ScratchFile("syntax.toml", "[markers]\nA = { joint = \"neck\" \n"));
  });
  EXPECT_EQ(error.line(), 2);

  error =
      ExpectInputError([] { LoadMarkerSet(ScratchFile("empty.toml", "[markers]\n")); });
  EXPECT_EQ(error.field(), "markers");
}

TEST(SeedTest, LoadWithUnits) {
  const fs::path path = ScratchFile("seed.csv",
                                    "label,x,y,z\nLSHO,-180.2,1402.9,250.0\n"
                                    "RSHO,180.5,1399.0,251.5\n");
  const std::vector<SeedMarker> seed = LoadSeed(path);
  ASSERT_EQ(seed.size(), 2u);
  EXPECT_EQ(seed[0].label, "LSHO");
  EXPECT_EQ(seed[0].position_mm, Eigen::Vector3d(-180.2, 1402.9, 250.0));
  const std::vector<SeedMarker> metres = LoadSeed(path, 1000.0);
  EXPECT_LT(
      (metres[1].position_mm - Eigen::Vector3d(180500.0, 1399000.0, 251500.0)).norm(),
      1e-6);
}

// A seed in metres beside a capture in mm (or in mm beside one in m) is read
// in the unit that gives a body's size, and said so; one that fits its
// capture's unit, or spans no body in either, is read as it is.
TEST(SeedTest, ForACaptureInTheUnitThatGivesABody) {
  const fs::path metres = ScratchFile("seed_m.csv",
                                      "label,x,y,z\nLSHO,-0.1802,1.4029,0.25\n"
                                      "RSHO,0.1805,1.399,0.2515\nLTOE,0.1,0.05,0.1\n");
  std::string note;
  std::vector<SeedMarker> seed = LoadSeedForCapture(metres, 1.0, &note);
  ASSERT_EQ(seed.size(), 3u);
  EXPECT_LT((seed[0].position_mm - Eigen::Vector3d(-180.2, 1402.9, 250.0)).norm(), 1e-9);
  EXPECT_NE(note.find("seed_m.csv"), std::string::npos) << note;
  EXPECT_NE(note.find("read in m"), std::string::npos) << note;
  seed = LoadSeedForCapture(metres, 1000.0, &note);
  EXPECT_LT((seed[1].position_mm - Eigen::Vector3d(180.5, 1399.0, 251.5)).norm(), 1e-9);
  EXPECT_EQ(note, "");

  const fs::path millimetres = ScratchFile(
      "seed_mm.csv", "label,x,y,z\nLSHO,-180.2,1402.9,250.0\nRSHO,180.5,1399.0,251.5\n");
  seed = LoadSeedForCapture(millimetres, 1000.0, &note);
  EXPECT_LT((seed[0].position_mm - Eigen::Vector3d(-180.2, 1402.9, 250.0)).norm(), 1e-9);
  EXPECT_NE(note.find("read in mm"), std::string::npos) << note;
  seed = LoadSeedForCapture(millimetres, 1.0, &note);
  EXPECT_EQ(seed[0].position_mm, Eigen::Vector3d(-180.2, 1402.9, 250.0));
  EXPECT_EQ(note, "");

  // Two markers 1 mm apart fit no body in m either: left alone.
  const fs::path tiny =
      ScratchFile("seed_tiny.csv", "label,x,y,z\nA,0,0,0\nB,0.001,0,0\n");
  seed = LoadSeedForCapture(tiny, 1.0, &note);
  EXPECT_EQ(seed[1].position_mm, Eigen::Vector3d(0.001, 0, 0));
  EXPECT_EQ(note, "");
}

TEST(SeedTest, RoundTrip) {
  const std::vector<SeedMarker> seed = {
      {"LSHO", {-180.2, 1402.9, 250.0}},
      {"male:RASI", {1.0 / 3.0, -2e-9, 12345.678901234}}};
  const fs::path path = ScratchFile("seed_round_trip.csv", "");
  WriteSeed(path, seed);
  const std::vector<SeedMarker> loaded = LoadSeed(path);
  ASSERT_EQ(loaded.size(), seed.size());
  for (size_t i = 0; i < seed.size(); ++i) {
    EXPECT_EQ(loaded[i].label, seed[i].label);
    EXPECT_EQ(loaded[i].position_mm, seed[i].position_mm);
  }
  EXPECT_THROW(WriteSeed(path, {{"A,B", {0, 0, 0}}}), InputError);
  EXPECT_THROW(WriteSeed(path, {{"A", {0, std::nan(""), 0}}}), InputError);
}

TEST(SeedTest, Errors) {
  InputError error = ExpectInputError(
      [] { LoadSeed(ScratchFile("seed_nan.csv", "label,x,y,z\nA,1,2,3\nB,1,nan,3\n")); });
  EXPECT_EQ(error.line(), 3);
  EXPECT_EQ(error.field(), "y");
  error = ExpectInputError(
      [] { LoadSeed(ScratchFile("seed_col.csv", "label,x,y\nA,1,2\n")); });
  EXPECT_EQ(error.field(), "z");
  error = ExpectInputError(
      [] { LoadSeed(ScratchFile("seed_dup.csv", "label,x,y,z\nA,1,2,3\nA,1,2,3\n")); });
  EXPECT_EQ(error.line(), 3);
  EXPECT_EQ(error.field(), "label");
  error = ExpectInputError(
      [] { LoadSeed(ScratchFile("seed_empty.csv", "label,x,y,z\n,1,2,3\n")); });
  EXPECT_EQ(error.field(), "label");
}

}  // namespace
}  // namespace skeltrack
