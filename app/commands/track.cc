#include "app/commands/track.h"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <ostream>

#include "app/commands/command.h"
#include "app/commands/option_flags.h"
#include "app/commands/track_model.h"
#include "core/io/c3d.h"
#include "core/io/capture.h"
#include "core/io/markerset.h"
#include "core/io/track_result.h"
#include "core/io/trajectory_io.h"
#include "core/tracking/track_report.h"
#include "core/util/error.h"

namespace skeltrack {
namespace {

// Set by SIGINT while a CLI run is going; RunTrack polls it between frames.
std::atomic<bool> g_interrupted{false};

extern "C" void OnInterrupt(int) { g_interrupted.store(true); }

// Throttled one-line progress on a terminal: frames, frames/s, ETA.
class ProgressLine {
 public:
  explicit ProgressLine(std::ostream& err) : err_(err), start_(Clock::now()) {}
  void Update(int done, int total) {
    const Clock::time_point now = Clock::now();
    if (done < total && now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    const double seconds = std::chrono::duration<double>(now - start_).count();
    const double fps = seconds > 0.0 ? done / seconds : 0.0;
    const double eta = fps > 0.0 ? (total - done) / fps : 0.0;
    err_ << fmt::format("\rtrack: frame {}/{}  {:.0f} frames/s  ETA {:.1f} s   ", done,
                        total, fps, eta)
         << std::flush;
    if (done == total) err_ << "\n";
  }
  void Finish() { err_ << "\n"; }

 private:
  using Clock = std::chrono::steady_clock;
  std::ostream& err_;
  Clock::time_point start_;
  Clock::time_point last_{};
};

}  // namespace

std::string TrackCommandOptions::Check() const {
  if (capture.empty()) return "a capture directory is required";
  if (no_skeleton && markerset.empty()) return "--markerset is required";
  if (seed.empty()) return "--seed is required";
  if (output.empty()) return "-o/--output is required";
  if (!no_skeleton && model.empty()) {
    return "--model MODEL.json is required (or --no-skeleton for the baseline)";
  }
  if (!no_skeleton) {
    SkeletonTrackerOptions checked = skeleton;
    checked.controller = tracking;
    return checked.Check();
  }
  return tracking.Check();
}

void WriteRefinedCalibration(const std::filesystem::path& dir, const Capture& capture) {
  std::vector<Camera> cameras = capture.cameras;
  for (Camera& camera : cameras)
    camera.cam_from_world_translation_mm /= capture.mm_per_unit;
  WriteCalibration(dir / "calibration_refined.toml", cameras);
}

int RunTrack(const TrackCommandOptions& options, std::ostream& out, std::ostream& err,
             const std::atomic<bool>* stop) {
  return RunGuarded("track", err, [&]() -> int {
    if (const std::string problem = options.Check(); !problem.empty()) {
      throw InputError("", 0, "", problem);
    }
    if (!options.no_skeleton) {
      // The skeleton-based tracker (app/commands/track_model.cc).
      const bool show =
          options.progress > 0 || (options.progress < 0 && isatty(fileno(stderr)) != 0);
      ProgressLine line(err);
      TrackProgressCallback progress;
      if (show) progress = [&](int done, int total) { line.Update(done, total); };
      const int code = RunTrackWithModel(options, out, err, stop, progress);
      if (show && code == 130) line.Finish();
      return code;
    }
    Capture capture = LoadCapture(options.capture);
    const MarkerSet markerset = LoadMarkerSet(options.markerset);
    std::string seed_note;
    std::vector<SeedMarker> seed =
        LoadSeedForCapture(options.seed, capture.mm_per_unit, &seed_note);
    if (!seed_note.empty()) err << "skeltrack track: warning: " << seed_note << "\n";
    std::vector<std::string> labels;
    for (const MarkerDefinition& marker : markerset.markers)
      labels.push_back(marker.label);
    // Seed labels name marker-set labels (a subject prefix is ignored).
    for (size_t s = 0; s < seed.size(); ++s) {
      const int m = markerset.Find(seed[s].label);
      if (m < 0) {
        throw InputError(
            options.seed, static_cast<int>(s) + 2, "label",
            fmt::format("'{}' is not a marker of {}", seed[s].label, options.markerset));
      }
      seed[s].label = labels[m];
    }
    if (capture.NumFrames() == 0) {
      throw InputError(options.capture, 0, "centroids", "the capture has no frames");
    }

    const CameraRefinement refinement = RefineCaptureCameras(options.tracking, &capture);
    for (const std::string& note : CameraRefinementNotes(refinement, capture.cameras))
      err << "skeltrack track: " << note << "\n";
    TrackController controller(capture, labels, options.tracking);
    const bool show_progress =
        options.progress > 0 || (options.progress < 0 && isatty(fileno(stderr)) != 0);
    ProgressLine progress_line(err);
    TrackProgressCallback progress;
    if (show_progress) {
      progress = [&](int done, int total) { progress_line.Update(done, total); };
    }
    const TrackResult result = controller.Run(seed, progress, stop);
    TrackReport report = controller.report();
    report.camera_refinement = refinement;
    if (show_progress && report.stopped) progress_line.Finish();

    for (const std::string& label : report.seeds_not_found) {
      err << fmt::format(
          "skeltrack track: seed {}: no reconstructed marker within {} mm in frame 0; it "
          "starts as missing\n",
          label, options.tracking.seed_tolerance_mm);
    }
    for (const std::string& note : SuspectCameraNotes(report))
      err << "skeltrack track: warning: " << note << "\n";
    const std::filesystem::path dir(options.output);
    std::filesystem::create_directories(dir);
    WriteMarkersCsv(dir / "markers.csv", result);
    WriteC3d(dir / "labelled.c3d", TrajectoriesFromTrackResult(result));
    WriteTrackReportJson(dir / "report.json", report);
    if (refinement.applied) WriteRefinedCalibration(dir, capture);

    long long identified = 0;
    for (int n : report.identified) identified += n;
    const long long total =
        static_cast<long long>(report.frames_processed) * labels.size();
    out << fmt::format(
        "tracked {} of {} frames ({}), {} labels: {:.2f} % of label-frames identified, "
        "{} lost; {:.2f} s ({:.0f} frames/s); wrote {}\n",
        report.frames_processed, report.num_frames,
        report.stopped ? "stopped" : "complete", labels.size(),
        total > 0 ? 100.0 * identified / total : 0.0, report.lost.size(),
        report.total_seconds,
        report.total_seconds > 0 ? report.frames_processed / report.total_seconds : 0.0,
        dir.string());
    return report.stopped ? 130 : 0;
  });
}

void AddTrackCommand(CLI::App& app, int* exit_code) {
  auto options = std::make_shared<TrackCommandOptions>();
  CLI::App* sub = app.add_subcommand(
      "track",
      "Label and track the markers of a capture from a first-frame seed. With "
      "--no-skeleton: reconstruction and tracking alone (the baseline: a marker whose "
      "trajectory breaks stays missing). With --model MODEL.json: skeleton-based "
      "reconstruction, tracking and marker inventory (every marker in every frame). "
      "Writes OUT/markers.csv, OUT/labelled.c3d, OUT/report.json (and OUT/skeleton.bvh "
      "with --model). Ctrl-C stops and writes what was done.");
  sub->add_option("capture", options->capture, "Capture directory (capture.toml)")
      ->required();
  sub->add_option("--markerset", options->markerset,
                  "markerset.toml: the markers worn (required with --no-skeleton)");
  sub->add_option("--model", options->model,
                  "MODEL.json from `skeltrack calibrate`: track with the skeleton "
                  "(writes OUT/skeleton.bvh too)");
  sub->add_option("--seed", options->seed,
                  "seed.csv: first-frame positions of the labels")
      ->required();
  sub->add_option("-o,--output", options->output, "Output directory")->required();
  sub->add_flag("--no-skeleton", options->no_skeleton,
                "Track without a skeleton model (reconstruction and tracking only)");
  sub->add_option("--progress", options->progress,
                  "Progress on stderr: -1 when it is a terminal, 0 off, 1 on")
      ->check(CLI::Range(-1, 1))
      ->default_str("-1");
  AddRegistryOptions(sub, TrackControllerOptions::Registry(), &options->tracking,
                     "Tracking");
  AddRegistryOptions(sub, ReconstructionOptions::Registry(),
                     &options->tracking.reconstruction, "Reconstruction");
  AddRegistryOptions(sub, Tracking2dOptions::Registry(), &options->tracking.tracking_2d,
                     "2-D tracking");
  AddRegistryOptions(sub, Tracking3dOptions::Registry(), &options->tracking.tracking_3d,
                     "3-D tracking");
  AddRegistryOptions(sub, CameraRefinementOptions::Registry(),
                     &options->tracking.camera_refinement, "Camera refinement");
  AddSkeletonTrackOptions(sub, &options->skeleton);
  sub->callback([options, exit_code] {
    g_interrupted.store(false);
    auto previous = std::signal(SIGINT, OnInterrupt);
    *exit_code = RunTrack(*options, std::cout, std::cerr, &g_interrupted);
    std::signal(SIGINT, previous);
  });
}

}  // namespace skeltrack
