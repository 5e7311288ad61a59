#include "app/commands/evaluate.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "app/commands/simulate.h"
#include "core/io/track_result.h"
#include "core/io/truth.h"
#include "core/util/atomic_file.h"
#include "tests/support/scratch_dir.h"
#include "tests/support/truth_result.h"

namespace skeltrack {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 60;

// A simulated capture of the procedural subject (6 cameras, kFrames frames).
fs::path SimulatedCapture(const fs::path& dir) {
  SimulateCommandOptions options;
  options.subject = "default";
  options.motion = "jump";
  options.num_frames = kFrames;
  options.rig.num_cameras = 6;
  options.output = (dir / "capture").string();
  std::ostringstream out, err;
  EXPECT_EQ(RunSimulate(options, out, err), 0) << err.str();
  return dir / "capture";
}

using testing_support::TruthAsResult;

// The table row of `label` (the line starting with it).
std::string Row(const std::string& table, const std::string& label) {
  std::istringstream lines(table);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.rfind(label + " ", 0) == 0) return line;
  }
  return "";
}

TEST(EvaluateCommand, ShowsTwoRunsSideBySidePerMarker) {
  const fs::path dir = testing_support::TestScratchDir("evaluate_command_test");
  const fs::path capture = SimulatedCapture(dir);
  const MarkerTrajectories truth = ReadTruthMarkers(capture / "truth" / "markers.csv");
  ASSERT_EQ(truth.num_frames, kFrames);
  ASSERT_GE(truth.NumMarkers(), 3);
  for (int f = 0; f < kFrames; ++f) {
    for (int m = 0; m < 3; ++m) ASSERT_TRUE(truth.Valid(f, m)) << f << " " << m;
  }
  // Run A: the truth itself. Run B: labels 0 and 1 swapped over 10 frames,
  // label 2 missing in the first 5.
  const TrackResult perfect = TruthAsResult(truth);
  TrackResult flawed = perfect;
  for (int f = 10; f < 20; ++f) std::swap(flawed.At(f, 0), flawed.At(f, 1));
  for (int f = 0; f < 5; ++f) flawed.At(f, 2) = LabelledPoint{};
  fs::create_directories(dir / "a");
  fs::create_directories(dir / "b");
  WriteMarkersCsv(dir / "a" / "markers.csv", perfect);
  WriteMarkersCsv(dir / "b" / "markers.csv", flawed);

  EvaluateCommandOptions options;
  options.capture = capture.string();
  options.output = (dir / "a").string();
  options.compare = {(dir / "b").string()};
  std::ostringstream out, err;
  ASSERT_EQ(RunEvaluate(options, out, err), 0) << err.str();
  const std::string table = out.str();
  EXPECT_NE(table.find("2 runs side by side"), std::string::npos) << table;
  // Each row: label | A: accuracy swap ghost missing | B: the same.
  auto cells = [](const std::string& row) {
    std::istringstream in(row);
    std::vector<std::string> words;
    for (std::string w; in >> w;) {
      if (w != "|") words.push_back(w);
    }
    return words;
  };
  const std::vector<std::string> first = cells(Row(table, truth.labels[0]));
  ASSERT_EQ(first.size(), 9u) << table;
  EXPECT_EQ(first[1], "100.00%");
  EXPECT_EQ(first[2], "0");
  EXPECT_EQ(first[5], fmt::format("{:.2f}%", 100.0 * (kFrames - 10) / kFrames));
  EXPECT_EQ(first[6], "10");  // swapped label-frames
  const std::vector<std::string> third = cells(Row(table, truth.labels[2]));
  ASSERT_EQ(third.size(), 9u) << table;
  EXPECT_EQ(third[8], "5");  // missing
  const std::vector<std::string> all = cells(Row(table, "all"));
  ASSERT_EQ(all.size(), 9u) << table;
  EXPECT_EQ(all[1], "100.00%");
  EXPECT_EQ(all[6], "20");
  EXPECT_EQ(all[7], "0");
  EXPECT_EQ(all[8], "5");
  // Both runs' scores are written beside them.
  const nlohmann::json a =
      nlohmann::json::parse(ReadFileToString(dir / "a" / "evaluation.json"));
  const nlohmann::json b =
      nlohmann::json::parse(ReadFileToString(dir / "b" / "evaluation.json"));
  EXPECT_DOUBLE_EQ(a["accuracy"].get<double>(), 1.0);
  EXPECT_EQ(b["overall"]["swap"].get<int>(), 20);
  EXPECT_EQ(b["overall"]["missing"].get<int>(), 5);
}

TEST(EvaluateCommand, SideBySideRejectsSingleRunOptionsAndMissingResults) {
  const fs::path dir = testing_support::TestScratchDir("evaluate_command_test");
  const fs::path capture = SimulatedCapture(dir);
  fs::create_directories(dir / "a");
  WriteMarkersCsv(dir / "a" / "markers.csv",
                  TruthAsResult(ReadTruthMarkers(capture / "truth" / "markers.csv")));
  EvaluateCommandOptions options;
  options.capture = capture.string();
  options.output = (dir / "a").string();
  options.compare = {(dir / "nowhere").string()};
  std::ostringstream out, err;
  EXPECT_EQ(RunEvaluate(options, out, err), 2);
  EXPECT_NE(err.str().find("nowhere"), std::string::npos) << err.str();
  options.compare = {(dir / "a").string()};
  options.json = (dir / "x.json").string();
  std::ostringstream err2;
  EXPECT_EQ(RunEvaluate(options, out, err2), 2);
  EXPECT_NE(err2.str().find("--compare"), std::string::npos) << err2.str();
}

}  // namespace
}  // namespace skeltrack
