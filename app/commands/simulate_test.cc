#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/commands/evaluate.h"
#include "app/commands/simulate.h"
#include "core/io/capture.h"
#include "core/io/markerset.h"
#include "core/io/track_result.h"
#include "core/io/trajectory_io.h"
#include "core/io/truth.h"
#include "core/util/atomic_file.h"
#include "tests/support/truth_result.h"

namespace skeltrack {
namespace {

namespace fs = std::filesystem;

fs::path TmpDir(const std::string& name) {
  const fs::path dir = fs::path(SKELTRACK_TEST_TMP_DIR) / "simulate_command_test" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

using testing_support::TruthAsResult;

TEST(SimulateCommand, ProceduralSubjectThenEvaluateTruthGivesFullMarks) {
  const fs::path dir = TmpDir("jump");
  SimulateCommandOptions options;
  options.subject = "default";
  options.motion = "jump";
  options.num_frames = 120;
  options.rig.num_cameras = 6;
  options.output = (dir / "capture").string();
  std::ostringstream out, err;
  ASSERT_EQ(RunSimulate(options, out, err), 0) << err.str();
  EXPECT_NE(out.str().find("marker-frames/s"), std::string::npos);
  const Capture capture = LoadCapture(dir / "capture");
  EXPECT_EQ(capture.NumCameras(), 6);
  EXPECT_EQ(capture.NumFrames(), 120);
  EXPECT_EQ(capture.name, "capture");
  for (const char* f : {"truth/markers.csv", "truth/centroids.csv", "truth/subject.json",
                        "truth/joints.csv", "seed.csv", "markerset.toml"}) {
    EXPECT_TRUE(fs::exists(dir / "capture" / f)) << f;
  }
  const MarkerTrajectories truth =
      ReadTruthMarkers(dir / "capture" / "truth" / "markers.csv");
  fs::create_directories(dir / "track");
  WriteMarkersCsv(dir / "track" / "markers.csv", TruthAsResult(truth, 120));
  // A model equal to the truth's bone lengths scores zero error.
  const nlohmann::json subject =
      nlohmann::json::parse(ReadFileToString(dir / "capture" / "truth" / "subject.json"));
  nlohmann::json model;
  for (const auto& bone : subject["bones"]) {
    model["skeleton"]["bone_lengths_mm"][bone["name"].get<std::string>()] =
        bone["length_mm"];
  }
  WriteFileAtomically(dir / "track" / "MODEL.json", model.dump());
  EvaluateCommandOptions eval;
  eval.capture = (dir / "capture").string();
  eval.output = (dir / "track").string();
  eval.model = (dir / "track" / "MODEL.json").string();
  std::ostringstream eout, eerr;
  ASSERT_EQ(RunEvaluate(eval, eout, eerr), 0) << eerr.str();
  EXPECT_NE(eout.str().find("100.00%"), std::string::npos) << eout.str();
  const nlohmann::json json =
      nlohmann::json::parse(ReadFileToString(dir / "track" / "evaluation.json"));
  EXPECT_DOUBLE_EQ(json["accuracy"].get<double>(), 1.0);
  EXPECT_EQ(json["overall"]["correct"].get<int>(), 120 * 41);
  EXPECT_TRUE(json["model"]["available"].get<bool>());
  EXPECT_NEAR(json["model"]["bone_max_mm"].get<double>(), 0.0, 1e-9);
  // A model alone (no markers.csv beside it) is scored alone.
  fs::create_directories(dir / "model_only");
  fs::copy_file(dir / "track" / "MODEL.json", dir / "model_only" / "MODEL.json");
  EvaluateCommandOptions model_only;
  model_only.capture = eval.capture;
  model_only.output = (dir / "model_only").string();
  model_only.model = (dir / "model_only" / "MODEL.json").string();
  std::ostringstream mout, merr;
  ASSERT_EQ(RunEvaluate(model_only, mout, merr), 0) << merr.str();
  EXPECT_NE(mout.str().find("scoring the model only"), std::string::npos) << mout.str();
  EXPECT_NE(mout.str().find("bone length error rms 0.0 mm"), std::string::npos)
      << mout.str();

  // The same motion as a trial file with a subject prefix, filmed again
  // through the first capture's cameras.
  MarkerTrajectories trial = truth;
  for (std::string& label : trial.labels) label = "actor:" + label;
  trial.frame_rate_hz = 100.0;
  WriteTrajectories(dir / "trial.trc", trial);
  SimulateCommandOptions again;
  again.trial = (dir / "trial.trc").string();
  again.marker_set = (dir / "capture" / "markerset.toml").string();
  again.calibration = (dir / "capture" / "calibration.toml").string();
  again.start_frame = 20;
  again.num_frames = 50;
  again.output = (dir / "from_trial").string();
  std::ostringstream tout, terr;
  ASSERT_EQ(RunSimulate(again, tout, terr), 0) << terr.str();
  const Capture second = LoadCapture(dir / "from_trial");
  EXPECT_EQ(second.NumFrames(), 50);
  EXPECT_EQ(second.NumCameras(), 6);
  const MarkerTrajectories second_truth =
      ReadTruthMarkers(dir / "from_trial" / "truth" / "markers.csv");
  EXPECT_EQ(second_truth.Find("LFHD"), 0);
  EXPECT_NEAR((second_truth.Position(0, 0) - truth.Position(20, 0)).norm(), 0.0, 0.01);

  // Every third of those frames: a system filming at a third of the rate.
  again.stride = 3;
  again.output = (dir / "every_third").string();
  std::ostringstream sout, serr;
  ASSERT_EQ(RunSimulate(again, sout, serr), 0) << serr.str();
  const Capture third = LoadCapture(dir / "every_third");
  EXPECT_EQ(third.NumFrames(), 17);  // source frames 20, 23, ..., 68
  EXPECT_NEAR(third.frame_rate_hz, 100.0 / 3.0, 1e-9);
  const MarkerTrajectories third_truth =
      ReadTruthMarkers(dir / "every_third" / "truth" / "markers.csv");
  ASSERT_EQ(third_truth.num_frames, 17);
  for (int f : {0, 1, 16}) {
    EXPECT_NEAR((third_truth.Position(f, 0) - truth.Position(20 + 3 * f, 0)).norm(), 0.0,
                0.01)
        << "frame " << f;
  }
}

TEST(SimulateCommand, BadArgumentsAreOneLineErrors) {
  SimulateCommandOptions options;
  options.output = (TmpDir("bad") / "x").string();
  options.trial = "nowhere.c3d";
  std::ostringstream out, err;
  EXPECT_EQ(RunSimulate(options, out, err), 2);
  EXPECT_NE(err.str().find("--markerset"), std::string::npos) << err.str();
  options.marker_set = "nowhere.toml";
  std::ostringstream err2;
  EXPECT_NE(RunSimulate(options, out, err2), 0);
  EXPECT_NE(err2.str().find("nowhere"), std::string::npos) << err2.str();
  SimulateCommandOptions procedural;
  procedural.output = options.output;
  procedural.subject = "default";
  procedural.motion = "breakdance";
  std::ostringstream err3;
  EXPECT_EQ(RunSimulate(procedural, out, err3), 2);
  EXPECT_NE(err3.str().find("breakdance"), std::string::npos);
  procedural.motion = "jump";
  procedural.stride = 0;
  std::ostringstream err5;
  EXPECT_EQ(RunSimulate(procedural, out, err5), 2);
  EXPECT_NE(err5.str().find("--stride"), std::string::npos) << err5.str();
  EvaluateCommandOptions eval;
  eval.capture = TmpDir("no_truth").string();
  eval.output = eval.capture;
  std::ostringstream err4;
  EXPECT_EQ(RunEvaluate(eval, out, err4), 2);
  EXPECT_NE(err4.str().find("truth"), std::string::npos);
}

}  // namespace
}  // namespace skeltrack
