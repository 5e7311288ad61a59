#include "app/commands/evaluate.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "app/commands/simulate.h"
#include "core/io/capture.h"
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

// A run that refined the cameras' poses (OUT/calibration_refined.toml) is
// scored with them: the ghost test projects its points into the rig it
// tracked with, not the stale calibration beside the capture.
TEST(EvaluateCommand, ARunsRefinedCalibrationJudgesItsGhosts) {
  const fs::path dir = testing_support::TestScratchDir("evaluate_refined_rig");
  fs::remove_all(dir / "run");
  SimulateCommandOptions simulate;
  simulate.subject = "default";
  simulate.motion = "jump";
  simulate.num_frames = kFrames;
  simulate.rig.num_cameras = 6;
  simulate.simulator.random_ghosts_per_frame = 2.0;
  simulate.output = (dir / "capture").string();
  std::ostringstream sim_out, sim_err;
  ASSERT_EQ(RunSimulate(simulate, sim_out, sim_err), 0) << sim_err.str();
  const fs::path stale = dir / "capture";
  const std::vector<Camera> rig = LoadCalibration(stale / "calibration.toml");
  std::vector<std::string> names;
  for (const Camera& c : rig) names.push_back(c.name);
  const TruthCentroids centroids =
      ReadTruthCentroids(stale / "truth" / "centroids.csv", names);
  const TruthCentroid* ghost = nullptr;
  for (const TruthCentroid& row : centroids.rows) {
    if (row.label == "ghost" && row.frame > 5) {
      ghost = &row;
      break;
    }
  }
  ASSERT_NE(ghost, nullptr);
  // Label 0, in the ghost's frame, 3 m down the ghost's ray of the camera
  // that filmed it.
  const Ray3 ray = rig[ghost->camera].BackProject(ghost->position_px);
  const MarkerTrajectories truth = ReadTruthMarkers(stale / "truth" / "markers.csv");
  TrackResult run = TruthAsResult(truth);
  run.camera_names = names;
  LabelledPoint& on_ghost = run.At(ghost->frame, 0);
  on_ghost.position_mm = ray.origin_in_world + 3000.0 * ray.direction_in_world;
  on_ghost.cameras = {ghost->camera};
  fs::create_directories(dir / "run");
  WriteMarkersCsv(dir / "run" / "markers.csv", run);
  // The calibration beside the capture goes stale: the ghost's camera turned
  // by half a degree about its own x axis (~10 px).
  std::vector<Camera> turned = rig;
  turned[ghost->camera] = TurnedAndMoved(
      rig[ghost->camera],
      Eigen::AngleAxisd(0.5 * M_PI / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix());
  WriteCalibration(stale / "calibration.toml", turned);
  auto ghosts = [&]() {
    EvaluateCommandOptions options;
    options.capture = stale.string();
    options.output = (dir / "run").string();
    options.evaluation.ghost_min_cameras = 1;
    std::ostringstream out, err;
    EXPECT_EQ(RunEvaluate(options, out, err), 0) << err.str();
    const nlohmann::json json =
        nlohmann::json::parse(ReadFileToString(dir / "run" / "evaluation.json"));
    return json["overall"]["ghost"].get<int>();
  };
  EXPECT_EQ(ghosts(), 0);  // the stale calibration projects it pixels away
  WriteCalibration(dir / "run" / "calibration_refined.toml", rig);
  EXPECT_EQ(ghosts(), 1);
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
