#include "app/commands/track.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/io/c3d.h"
#include "core/io/capture.h"
#include "core/io/markerset.h"
#include "core/io/track_result.h"
#include "core/reconstruction/synthetic_scene.h"

namespace skeltrack {
namespace {

namespace fs = std::filesystem;

// A capture written to disk with WriteCapture, its marker set and seed, and
// the truth to score against.
struct DiskScene {
  fs::path dir;
  std::vector<std::vector<Eigen::Vector3d>> truth;
  std::vector<std::string> labels;
};

DiskScene WriteScene(const std::string& name, int markers, int frames,
                     const std::vector<int>& seed_far_off = {}) {
  DiskScene s;
  s.dir = fs::path(SKELTRACK_TEST_TMP_DIR) / "track_command" / name;
  fs::remove_all(s.dir);
  fs::create_directories(s.dir / "capture");
  s.truth = MakeSmoothMotion(markers, frames, 100.0, 21);
  RenderOptions render;
  render.noise_px = 0.2;
  render.dropout_probability = 0.02;
  render.random_ghosts_per_camera = 2;
  RenderedScene rendered = RenderCentroids(MakeCameraRing(8), s.truth, 100.0, render);
  rendered.capture.name = name;
  WriteCapture(s.dir / "capture", rendered.capture);
  MarkerSet set;
  std::vector<SeedMarker> seed;
  for (int m = 0; m < markers; ++m) {
    s.labels.push_back("M" + std::to_string(m));
    set.markers.push_back({s.labels[m], "pelvis", ""});
    Eigen::Vector3d p = s.truth[0][m] + Eigen::Vector3d(2.0, 3.0, -1.0);
    if (std::count(seed_far_off.begin(), seed_far_off.end(), m) > 0) p.z() += 500.0;
    seed.push_back({s.labels[m], p});
  }
  WriteMarkerSet(s.dir / "markerset.toml", set);
  WriteSeed(s.dir / "seed.csv", seed);
  return s;
}

TrackCommandOptions Options(const DiskScene& s) {
  TrackCommandOptions options;
  options.capture = (s.dir / "capture").string();
  options.markerset = (s.dir / "markerset.toml").string();
  options.seed = (s.dir / "seed.csv").string();
  options.output = (s.dir / "out").string();
  options.no_skeleton = true;
  options.progress = 0;
  return options;
}

// The whole command on a capture read from disk: markers.csv has every label
// in every frame, right within 5 mm; labelled.c3d holds the same; report.json
// the counts. A seed with nothing near is named on stderr and in the report,
// and its label is missing throughout.
TEST(TrackCommandTest, TracksACaptureFromDisk) {
  const DiskScene s = WriteScene("basic", 25, 80, {6});
  std::ostringstream out, err;
  ASSERT_EQ(RunTrack(Options(s), out, err), 0) << err.str();
  EXPECT_NE(err.str().find("seed M6"), std::string::npos) << err.str();
  EXPECT_NE(out.str().find("tracked 80 of 80 frames"), std::string::npos) << out.str();

  const TrackResult result = ReadMarkersCsv(s.dir / "out" / "markers.csv");
  ASSERT_EQ(result.num_frames, 80);
  ASSERT_EQ(result.NumLabels(), 25);
  int right = 0;
  for (int f = 0; f < 80; ++f) {
    for (int m = 0; m < 25; ++m) {
      const int l = result.FindLabel(s.labels[m]);
      ASSERT_GE(l, 0);
      const LabelledPoint& p = result.At(f, l);
      if (m == 6) {
        EXPECT_EQ(p.source, MarkerSource::kMissing);
        continue;
      }
      ASSERT_NE(p.source, MarkerSource::kMissing) << f << " " << m;
      EXPECT_LT((p.position_mm - s.truth[f][m]).norm(), 5.0);
      EXPECT_FALSE(p.cameras.empty());
      right += (p.position_mm - s.truth[f][m]).norm() < 5.0;
    }
  }
  EXPECT_EQ(right, 24 * 80);

  const MarkerTrajectories c3d = ReadC3d(s.dir / "out" / "labelled.c3d");
  EXPECT_EQ(c3d.NumMarkers(), 25);
  EXPECT_EQ(c3d.num_frames, 80);
  EXPECT_FALSE(c3d.Valid(10, c3d.Find("M6")));
  EXPECT_LT((c3d.Position(10, c3d.Find("M3")) - s.truth[10][3]).norm(), 5.0);

  std::ifstream in(s.dir / "out" / "report.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  EXPECT_EQ(report["seeds_not_found"], nlohmann::json::array({"M6"}));
  EXPECT_EQ(report["frames_processed"], 80);
  EXPECT_EQ(report["per_frame"]["identified"][40], 24);
  EXPECT_TRUE(report["settings"].contains("second-pass-factor"));
}

// A seed written in metres beside this capture in mm attaches all the same,
// with a warning naming the file.
TEST(TrackCommandTest, ASeedInMetresIsReadInMetres) {
  const DiskScene s = WriteScene("seed_in_metres", 25, 20, {});
  std::vector<SeedMarker> seed = LoadSeed(s.dir / "seed.csv");
  for (SeedMarker& marker : seed) marker.position_mm /= 1000.0;
  WriteSeed(s.dir / "seed.csv", seed);
  std::ostringstream out, err;
  ASSERT_EQ(RunTrack(Options(s), out, err), 0) << err.str();
  EXPECT_NE(err.str().find("seed.csv: the seeded markers span"), std::string::npos)
      << err.str();
  std::ifstream in(s.dir / "out" / "report.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  EXPECT_EQ(report["seeds_not_found"], nlohmann::json::array());
  EXPECT_EQ(report["per_frame"]["identified"][10], 25);
}

// Right within 5 mm, over every label and frame of a run's markers.csv.
int RightWithin5mm(const DiskScene& s, const fs::path& out) {
  const TrackResult result = ReadMarkersCsv(out / "markers.csv");
  int right = 0;
  for (int f = 0; f < result.num_frames; ++f) {
    for (size_t m = 0; m < s.labels.size(); ++m) {
      const LabelledPoint& p = result.At(f, result.FindLabel(s.labels[m]));
      right += p.source != MarkerSource::kMissing &&
               (p.position_mm - s.truth[f][m]).norm() < 5.0;
    }
  }
  return right;
}

// Label-frames of a run's markers.csv whose point used the camera named so.
int UsingCamera(const fs::path& out, const std::string& camera) {
  const TrackResult result = ReadMarkersCsv(out / "markers.csv");
  const auto named =
      std::find(result.camera_names.begin(), result.camera_names.end(), camera);
  if (named == result.camera_names.end()) return 0;
  const int index = static_cast<int>(named - result.camera_names.begin());
  int n = 0;
  for (const LabelledPoint& p : result.points)
    n += std::count(p.cameras.begin(), p.cameras.end(), index) > 0;
  return n;
}

// A camera turned by 0.2 degrees since its calibration was written: its
// images lie pixels off, and without the refinement its matches are lost.
// The refined poses are used, named on stderr, in report.json and written
// to calibration_refined.toml (which reads back and agrees with the images).
TEST(TrackCommandTest, ACameraTurnedSinceCalibrationIsRefined) {
  const DiskScene s = WriteScene("camera_turned", 25, 200, {});
  const fs::path calibration = s.dir / "capture" / "calibration.toml";
  const std::vector<Camera> made = LoadCalibration(calibration);
  std::vector<Camera> written = made;
  written[3] = TurnedAndMoved(
      written[3],
      Eigen::AngleAxisd(0.2 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix());
  WriteCalibration(calibration, written);

  TrackCommandOptions refined = Options(s);
  std::ostringstream out, err;
  ASSERT_EQ(RunTrack(refined, out, err), 0) << err.str();
  EXPECT_NE(err.str().find("camera " + made[3].name + ": pose refined"),
            std::string::npos)
      << err.str();
  std::ifstream in(s.dir / "out" / "report.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  EXPECT_EQ(report["camera_refinement"]["applied"], true);
  EXPECT_GT(report["camera_refinement"]["cameras"][3]["before_px"], 1.5);
  EXPECT_LT(report["camera_refinement"]["cameras"][3]["after_px"], 0.6);
  const std::vector<Camera> back =
      LoadCalibration(s.dir / "out" / "calibration_refined.toml");
  ASSERT_EQ(back.size(), made.size());
  const Eigen::Vector3d x = s.truth[100][7];
  EXPECT_LT((*back[3].Project(x) - *made[3].Project(x)).norm(), 0.5);
  EXPECT_GT((*written[3].Project(x) - *made[3].Project(x)).norm(), 2.0);

  TrackCommandOptions kept = Options(s);
  kept.output = (s.dir / "out_kept").string();
  kept.tracking.camera_refinement.enabled = false;
  std::ostringstream out_kept, err_kept;
  ASSERT_EQ(RunTrack(kept, out_kept, err_kept), 0) << err_kept.str();
  EXPECT_FALSE(fs::exists(s.dir / "out_kept" / "calibration_refined.toml"));
  const int with = RightWithin5mm(s, s.dir / "out");
  const int without = RightWithin5mm(s, s.dir / "out_kept");
  EXPECT_GE(with, 25 * 200 * 99 / 100);
  EXPECT_GE(with, without);
  // The turned camera's images: in the points again (the seven others kept
  // every marker here, but with it ignored).
  const int used = UsingCamera(s.dir / "out", made[3].name);
  const int ignored = UsingCamera(s.dir / "out_kept", made[3].name);
  EXPECT_GT(used, 2 * ignored) << used << " " << ignored;
  EXPECT_GT(used, 25 * 200 / 4);
}

// A stop request (as Ctrl-C sets) ends the run with what was done written.
TEST(TrackCommandTest, StopWritesWhatWasDone) {
  const DiskScene s = WriteScene("stopped", 10, 30);
  std::atomic<bool> stop{true};
  std::ostringstream out, err;
  EXPECT_EQ(RunTrack(Options(s), out, err, &stop), 130);
  EXPECT_TRUE(fs::exists(s.dir / "out" / "markers.csv"));
  std::ifstream in(s.dir / "out" / "report.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  EXPECT_EQ(report["stopped"], true);
  EXPECT_EQ(report["frames_processed"], 0);
}

TEST(TrackCommandTest, BadInputIsAOneLineError) {
  const DiskScene s = WriteScene("bad", 5, 3);
  {
    TrackCommandOptions options = Options(s);
    options.no_skeleton = false;
    std::ostringstream out, err;
    EXPECT_EQ(RunTrack(options, out, err), 2);
    EXPECT_NE(err.str().find("--no-skeleton"), std::string::npos);
  }
  {
    // A seed label the marker set does not have names the file, line, field.
    WriteSeed(s.dir / "bad_seed.csv",
              {{"M1", Eigen::Vector3d::Zero()}, {"NOPE", Eigen::Vector3d::Zero()}});
    TrackCommandOptions options = Options(s);
    options.seed = (s.dir / "bad_seed.csv").string();
    std::ostringstream out, err;
    EXPECT_EQ(RunTrack(options, out, err), 2);
    EXPECT_NE(err.str().find("bad_seed.csv:3: label"), std::string::npos) << err.str();
  }
  {
    TrackCommandOptions options = Options(s);
    options.tracking.tracking_3d.second_pass_factor = 0.1;
    std::ostringstream out, err;
    EXPECT_EQ(RunTrack(options, out, err), 2);
    EXPECT_NE(err.str().find("second-pass-factor"), std::string::npos);
  }
  {
    TrackCommandOptions options = Options(s);
    options.capture = (s.dir / "nowhere").string();
    std::ostringstream out, err;
    EXPECT_EQ(RunTrack(options, out, err), 2);
  }
}

// Every threshold is an option documented in --help.
TEST(TrackCommandTest, HelpListsEveryThreshold) {
  CLI::App app;
  int exit_code = 0;
  AddTrackCommand(app, &exit_code);
  const std::string help = app.get_subcommand("track")->help();
  for (const std::string flag :
       {"--epipolar-band", "--max-residual", "--merge-distance", "--search-radius-2d",
        "--adaptive-neighbourhood", "--second-pass-factor", "--max-gap",
        "--seed-tolerance", "--min-radius", "--acceleration-factor"}) {
    EXPECT_NE(help.find(flag), std::string::npos) << flag;
  }
  // Thresholds parse (the run then fails on the missing capture: exit 2).
  app.parse(
      "track nowhere --markerset m.toml --seed s.csv -o out --no-skeleton --max-gap 5 "
      "--epipolar-band 1.5 --adaptive-neighbourhood false --progress 0",
      false);
  EXPECT_EQ(exit_code, 2);
  EXPECT_THROW(app.parse("track c --markerset m --seed s -o o --max-gap -1", false),
               CLI::ValidationError);
}

}  // namespace
}  // namespace skeltrack
