#include "app/commands/simulate.h"

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <ostream>

#include "app/commands/command.h"
#include "app/commands/option_flags.h"
#include "core/io/capture.h"
#include "core/io/marker_trajectories.h"
#include "core/io/markerset.h"
#include "core/io/trajectory_io.h"
#include "core/util/error.h"

namespace skeltrack {
namespace {

namespace fs = std::filesystem;

void PrintSummary(const Simulation& sim, double seconds, std::ostream& out) {
  const SimulationStats& s = sim.stats;
  const double views = s.marker_views > 0 ? static_cast<double>(s.marker_views) : 1.0;
  out << fmt::format("frames: {} at {} Hz, markers: {}, cameras: {}\n",
                     sim.capture.NumFrames(), sim.capture.frame_rate_hz,
                     sim.truth_markers.NumMarkers(), sim.capture.NumCameras());
  out << fmt::format(
      "marker views: {} ({:.1f}% outside an image, {:.1f}% hidden by the "
      "body, {:.1f}% facing away, {:.1f}% dropped)\n",
      s.marker_views, 100.0 * s.outside_image / views, 100.0 * s.hidden_by_body / views,
      100.0 * s.facing_away / views, 100.0 * s.dropped / views);
  out << fmt::format(
      "marker-frames seen by >=1/>=2/>=3 cameras: {:.1f}% / {:.1f}% / "
      "{:.1f}%, {:.2f} cameras on average\n",
      100.0 * s.seen_by_1, 100.0 * s.seen_by_2, 100.0 * s.seen_by_3,
      s.mean_cameras_per_marker);
  out << fmt::format("centroids: {} ({} merged, {} split halves, {} ghosts)\n",
                     s.centroids, s.merged_centroids, s.split_centroids,
                     s.ghost_centroids);
  out << fmt::format("seed: {} of {} markers seen in frame 0\n", sim.seed.size(),
                     sim.truth_markers.NumMarkers());
  if (seconds > 0.0) {
    out << fmt::format("simulated {} marker-frames in {:.3f} s: {:.0f} marker-frames/s\n",
                       s.marker_frames, seconds, s.marker_frames / seconds);
  }
}

}  // namespace

std::string SimulateCommandOptions::Check() const {
  if (output.empty()) return "an output directory (-o) is required";
  if (trial.empty() == subject.empty()) return "give either --trial or --subject";
  if (!trial.empty() && marker_set.empty()) return "--trial needs --markerset";
  if (!subject.empty() && subject != "default") {
    return fmt::format("unknown subject '{}' (only 'default')", subject);
  }
  if (!subject.empty() && !MotionKindFromString(motion)) {
    return fmt::format("unknown motion '{}' (calibration, karate, jump, walk)", motion);
  }
  if (start_frame < 0) return "--start must be >= 0";
  if (num_frames == 0 || num_frames < -1) return "--frames must be positive";
  if (stride < 1) return "--stride must be at least 1";
  for (const std::string& problem : {simulator.Check(), rig.Check(),
                                     subject_options.Check(), motion_options.Check()}) {
    if (!problem.empty()) return problem;
  }
  return "";
}

int RunSimulate(const SimulateCommandOptions& options, std::ostream& out,
                std::ostream& err) {
  return RunGuarded("simulate", err, [&]() -> int {
    if (const std::string problem = options.Check(); !problem.empty()) {
      throw InputError("", 0, "", problem);
    }
    MarkerTrajectories markers;
    MarkerSet marker_set;
    std::optional<ProceduralSubject> subject;
    std::optional<SubjectMotion> motion;
    if (!options.trial.empty()) {
      const MarkerTrajectories trial = ReadTrajectories(options.trial);
      marker_set = LoadMarkerSet(options.marker_set);
      std::vector<std::string> missing;
      try {
        markers = SelectTrialMarkers(trial, &marker_set, options.start_frame,
                                     options.num_frames, &missing);
      } catch (const InputError& e) {
        throw InputError(options.trial, 0, "", e.what());
      }
      // A lower frame rate: every stride-th frame (the rate divided).
      if (options.stride > 1) markers = SliceFrames(markers, 0, -1, options.stride);
      if (!missing.empty()) {
        err << fmt::format(
            "skeltrack simulate: warning: {} marker(s) of {} not in {}: {}\n",
            missing.size(), options.marker_set, options.trial, fmt::join(missing, " "));
      }
    } else {
      subject = MakeDefaultSubject(options.subject_options);
      const MotionKind kind = *MotionKindFromString(options.motion);
      std::vector<Eigen::VectorXd> dofs =
          GenerateMotion(*subject, kind, options.motion_options);
      const int available = static_cast<int>(dofs.size());
      if (options.start_frame >= available) {
        throw InputError("", 0, "start",
                         fmt::format("start frame {} beyond the motion's {} frames",
                                     options.start_frame, available));
      }
      const int count =
          options.num_frames < 0
              ? available - options.start_frame
              : std::min(options.num_frames, available - options.start_frame);
      std::vector<Eigen::VectorXd> used;
      for (int f = options.start_frame; f < options.start_frame + count;
           f += options.stride)
        used.push_back(dofs[f]);
      motion = AnimateSubject(*subject, used,
                              options.motion_options.frame_rate_hz / options.stride);
      markers = motion->markers;
      marker_set = subject->ToMarkerSet();
    }
    std::vector<Camera> cameras;
    if (!options.calibration.empty()) {
      cameras = LoadCalibration(options.calibration);
    } else {
      const Eigen::Vector3d up = DetectUpAxis(markers, &marker_set);
      cameras = GenerateRig(ComputeMotionVolume(markers, up), options.rig);
    }
    const auto start = std::chrono::steady_clock::now();
    Simulation sim = Simulate(markers, marker_set, cameras, options.simulator,
                              motion ? &motion->joints : nullptr);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const fs::path dir(options.output);
    sim.capture.name = !options.name.empty()              ? options.name
                       : !dir.filename().string().empty() ? dir.filename().string()
                                                          : "simulated";
    WriteSimulation(dir, sim);
    if (subject) WriteSubjectTruth(dir / "truth", *subject, *motion, options.motion);
    out << fmt::format("wrote {} ({})\n", dir.string(),
                       subject ? "procedural subject, motion " + options.motion
                               : "trial " + options.trial);
    PrintSummary(sim, seconds, out);
    return 0;
  });
}

void AddSimulateCommand(CLI::App& app, int* exit_code) {
  auto options = std::make_shared<SimulateCommandOptions>();
  CLI::App* sub = app.add_subcommand(
      "simulate",
      "Render what an N-camera optical system reports (centroids.csv, calibration.toml) "
      "of a labelled trial or of the procedural subject, with its ground truth "
      "(truth/markers.csv, truth/centroids.csv, truth/subject.json) and seed.csv");
  sub->add_option(
         "--trial", options->trial,
         "Labelled trial to film (.c3d, .trc or markers.csv); labels may carry a "
         "subject prefix (male:LFHD)")
      ->group("Source");
  sub->add_option("--markerset", options->marker_set,
                  "markerset.toml naming the trial's markers and their joints")
      ->group("Source");
  sub->add_option("--subject", options->subject,
                  "Procedural subject instead of a trial: 'default'")
      ->group("Source");
  sub->add_option("--motion", options->motion,
                  "Procedural motion: calibration (35 s), karate (~12 s), jump (~4 s), "
                  "walk (~8 s)")
      ->default_str(options->motion)
      ->group("Source");
  sub->add_option("--start", options->start_frame,
                  "First frame of the source used (0-based)")
      ->default_str("0")
      ->group("Source");
  sub->add_option("--frames", options->num_frames, "Number of frames used (default: all)")
      ->group("Source");
  sub->add_option("--stride", options->stride,
                  "Every N-th of those frames: the frame rate divided by N (a lower-rate "
                  "system filming the same motion)")
      ->default_str("1")
      ->group("Source");
  sub->add_option("--calibration", options->calibration,
                  "calibration.toml with the cameras to use instead of a generated rig")
      ->group("Cameras");
  sub->add_option("-o,--output", options->output, "Capture directory to write")
      ->required();
  sub->add_option("--name", options->name, "Capture name (default: the folder's name)");
  AddRegistryOptions(sub, RigOptions::Registry(), &options->rig, "Cameras");
  AddRegistryOptions(sub, SimulatorOptions::Registry(), &options->simulator,
                     "Corruption");
  AddRegistryOptions(sub, SubjectOptions::Registry(), &options->subject_options,
                     "Procedural subject");
  AddRegistryOptions(sub, MotionOptions::Registry(), &options->motion_options,
                     "Procedural subject");
  sub->callback(
      [options, exit_code] { *exit_code = RunSimulate(*options, std::cout, std::cerr); });
}

}  // namespace skeltrack
