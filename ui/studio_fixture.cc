#include "ui/studio_fixture.h"

#include <fmt/format.h>

#include <sstream>
#include <stdexcept>

#include "app/commands/simulate.h"
#include "app/commands/track.h"
#include "core/calibration/calibration_model.h"
#include "core/simulation/procedural_subject.h"

#include "core/io/capture.h"
#include "core/io/markerset.h"
#include "core/io/track_result.h"
#include "core/io/truth.h"
#include "core/reconstruction/synthetic_scene.h"
#include "core/tracking/track_controller.h"
#include "tests/support/exact_model.h"

namespace skeltrack::ui {

namespace fs = std::filesystem;

StudioFixture WriteStudioFixture(const fs::path& dir, int num_cameras, int num_markers,
                                 int num_frames) {
  constexpr double kRateHz = 100.0;
  static const char* kJoints[] = {"pelvis",     "lumbar",  "neck",    "l_shoulder",
                                  "r_shoulder", "l_elbow", "r_elbow", "l_wrist",
                                  "r_wrist",    "l_hip",   "r_hip",   "l_knee",
                                  "r_knee",     "l_ankle", "r_ankle"};
  StudioFixture fixture{dir / "capture", dir / "capture" / "out"};
  fs::remove_all(dir);
  fs::create_directories(fixture.result_dir);

  const std::vector<Camera> cameras = MakeCameraRing(num_cameras);
  const auto motion = MakeSmoothMotion(num_markers, num_frames, kRateHz, /*seed=*/11);
  RenderOptions render;
  render.noise_px = 0.15;
  render.dropout_probability = 0.02;
  render.random_ghosts_per_camera = 1;
  render.seed = 5;
  RenderedScene scene = RenderCentroids(cameras, motion, kRateHz, render);
  scene.capture.name = "studio_fixture";
  WriteCapture(fixture.capture_dir, scene.capture);

  MarkerSet set;
  MarkerTrajectories truth;
  truth.frame_rate_hz = kRateHz;
  for (int m = 0; m < num_markers; ++m) {
    const std::string label = fmt::format("M{:02d}", m);
    set.markers.push_back({label, kJoints[m % 15], ""});
    truth.labels.push_back(label);
    truth.descriptions.push_back("");
  }
  truth.Resize(num_frames);
  for (int f = 0; f < num_frames; ++f) {
    for (int m = 0; m < num_markers; ++m) {
      truth.positions_mm[truth.Index(f, m)] = motion[f][m];
      truth.valid[truth.Index(f, m)] = 1;
    }
  }
  fs::create_directories(fixture.capture_dir / "truth");
  WriteTruthMarkers(fixture.capture_dir / "truth" / "markers.csv", truth);
  WriteMarkerSet(fixture.capture_dir / "markerset.toml", set);
  std::vector<SeedMarker> seed;
  for (int m = 0; m < num_markers; ++m) seed.push_back({truth.labels[m], motion[0][m]});
  WriteSeed(fixture.capture_dir / "seed.csv", seed);

  TrackController controller(scene.capture, truth.labels, TrackControllerOptions{});
  const TrackResult result = controller.Run(seed);
  WriteMarkersCsv(fixture.result_dir / "markers.csv", result);
  WriteTrackReportJson(fixture.result_dir / "report.json", controller.report());
  return fixture;
}

namespace {

void Simulate(const SimulateCommandOptions& options) {
  std::ostringstream out, err;
  if (RunSimulate(options, out, err) != 0) {
    throw std::runtime_error("simulate failed: " + err.str());
  }
}

}  // namespace

SkeletonFixture WriteSkeletonFixture(const fs::path& dir, int num_frames) {
  SkeletonFixture fixture{dir / "karate", dir / "karate" / "out", dir / "MODEL.json"};
  fs::remove_all(dir);
  fs::create_directories(dir);
  SimulateCommandOptions simulate;
  simulate.subject = "default";
  simulate.motion = "karate";
  simulate.num_frames = num_frames;
  simulate.output = fixture.capture_dir.string();
  simulate.rig.num_cameras = 8;
  simulate.rig.seed = 7;
  simulate.simulator.seed = 2002;
  Simulate(simulate);
  const ProceduralSubject subject = MakeDefaultSubject(simulate.subject_options);
  SaveModel(fixture.model_path, *subject.skeleton, testing_support::ExactModel(subject));

  TrackCommandOptions track;
  track.capture = fixture.capture_dir.string();
  track.markerset = (fixture.capture_dir / "markerset.toml").string();
  track.seed = (fixture.capture_dir / "seed.csv").string();
  track.output = fixture.result_dir.string();
  track.model = fixture.model_path.string();
  track.progress = 0;
  std::ostringstream out, err;
  if (RunTrack(track, out, err) != 0) {
    throw std::runtime_error("track --model failed: " + err.str());
  }
  return fixture;
}

fs::path WriteCalibrationCapture(const fs::path& dir, int num_frames) {
  fs::remove_all(dir);
  fs::create_directories(dir.parent_path());
  SimulateCommandOptions simulate;
  simulate.subject = "default";
  simulate.motion = "calibration";
  simulate.num_frames = num_frames;
  simulate.output = dir.string();
  simulate.rig.num_cameras = 8;
  simulate.rig.seed = 7;
  simulate.simulator.seed = 2001;
  simulate.motion_options.frame_rate_hz = 50.0;
  simulate.motion_options.speed = 2.0;
  Simulate(simulate);
  return dir;
}

}  // namespace skeltrack::ui
