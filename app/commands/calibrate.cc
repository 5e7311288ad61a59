#include "app/commands/calibrate.h"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>

#include "app/commands/command.h"
#include "app/commands/option_flags.h"
#include "core/calibration/calibration_report.h"
#include "core/calibration/reattach.h"
#include "core/evaluation/evaluation.h"
#include "core/evaluation/model_scoring.h"
#include "core/io/capture.h"
#include "core/io/markerset.h"
#include "core/io/trajectory_io.h"
#include "core/io/truth.h"
#include "core/skeleton/bvh.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace skeltrack {
namespace {

// Set by SIGINT while a CLI calibration runs; Calibrate polls it.
std::atomic<bool> g_calibrate_interrupted{false};

extern "C" void OnCalibrateInterrupt(int) { g_calibrate_interrupted.store(true); }

// A one-line progress on a terminal: the phase and its steps, at most every
// 200 ms and at every phase change.
CalibrationProgressCallback TerminalProgress(std::ostream& err) {
  using Clock = std::chrono::steady_clock;
  auto last_phase = std::make_shared<std::string>();
  auto last_time = std::make_shared<Clock::time_point>();
  return [&err, last_phase, last_time](const CalibrationProgress& p) {
    const Clock::time_point now = Clock::now();
    if (p.phase == *last_phase && now - *last_time < std::chrono::milliseconds(200))
      return;
    *last_phase = p.phase;
    *last_time = now;
    err << fmt::format("\rcalibrate: {} {}/{}          ", p.phase, p.done, p.total)
        << std::flush;
  };
}

}  // namespace

std::string CalibrateCommandOptions::Check() const {
  if (capture.empty() == markers.empty()) {
    return "give either a CAPTURE directory or --markers FILE (not both)";
  }
  if (markerset.empty()) return "--markerset is required";
  if (!capture.empty() && seed.empty()) return "--seed is required with a capture";
  if (output.empty()) return "-o MODEL.json is required";
  if (start_frame < 0) return "--start must not be negative";
  if (num_frames == 0 || num_frames < -1) return "--frames must be positive";
  if (frame_stride < 1) return "--stride must be at least 1";
  if (motion_stride < 1) return "--motion-stride must be at least 1";
  if (heldout_start < 0) return "--heldout-start must not be negative";
  if (heldout_frames < 0) return "--heldout-frames must not be negative";
  if (std::string e = calibration.Check(); !e.empty()) return e;
  if (!capture.empty()) {
    if (std::string e = tracking.Check(); !e.empty()) return e;
    if (std::string e = reattach.Check(); !e.empty()) return "re-attachment: " + e;
  }
  return "";
}

int RunCalibrate(const CalibrateCommandOptions& options, std::ostream& out,
                 std::ostream& err, const std::atomic<bool>* stop,
                 const CalibrationProgressCallback& progress) {
  auto stopped = [stop] { return stop != nullptr && stop->load(); };
  const bool show_progress =
      !progress &&
      (options.progress > 0 || (options.progress < 0 && isatty(fileno(stderr)) != 0));
  const CalibrationProgressCallback shown =
      show_progress ? TerminalProgress(err) : progress;
  return RunGuarded("calibrate", err, [&]() {
    if (std::string e = options.Check(); !e.empty()) throw InputError("", 0, "", e);
    CalibrationOptions calibration_options = options.calibration;
    if (!options.review.empty()) {
      calibration_options.joint_reviews =
          LoadJointReviews(options.review, options.calibration.joint_centres);
    }
    const MarkerSet marker_set = LoadMarkerSet(options.markerset);
    SkeletonDefinition loaded;
    if (!options.skeleton.empty()) loaded = LoadSkeleton(options.skeleton);
    const SkeletonDefinition& skeleton =
        options.skeleton.empty() ? DefaultSkeleton() : loaded;

    // Step 1: labelled trajectories, from a file or by tracking the capture.
    MarkerTrajectories trajectories;
    nlohmann::json tracking_report = nlohmann::json::object();
    std::string source;
    if (!options.markers.empty()) {
      // truth/markers.csv (frame,label,x,y,z, no source column) is read as
      // truth; any other file by its extension.
      const std::string header = ReadFileToString(options.markers).substr(0, 200);
      const bool truth_csv =
          LowerExtension(options.markers) == ".csv" &&
          header.substr(0, header.find('\n')).find("source") == std::string::npos;
      trajectories = truth_csv ? ReadTruthMarkers(options.markers)
                               : ReadTrajectories(options.markers);
      source = options.markers;
    } else {
      const Capture capture = LoadCapture(options.capture);
      std::string seed_note;
      const std::vector<SeedMarker> seed =
          LoadSeedForCapture(options.seed, capture.mm_per_unit, &seed_note);
      if (!seed_note.empty())
        err << "skeltrack calibrate: warning: " << seed_note << "\n";
      std::vector<std::string> labels;
      for (const MarkerDefinition& m : marker_set.markers) labels.push_back(m.label);
      TrackController controller(capture, labels, options.tracking);
      auto reattach_log = std::make_shared<ReattachLog>();
      controller.SetSteps(MakeCalibrationTrackSteps(options.reattach, reattach_log));
      const TrackResult result = controller.Run(seed, {}, stop);
      if (stopped()) {
        err << "skeltrack calibrate: stopped while tracking the calibration motion; "
               "nothing written\n";
        return 130;
      }
      if (!options.report.empty()) {
        std::filesystem::create_directories(options.report);
        WriteMarkersCsv(std::filesystem::path(options.report) / "tracked_markers.csv",
                        result);
      }
      trajectories = TrajectoriesFromTrackResult(result);
      source = options.capture;
      // What tracking lost and could not get back: per label, the frames
      // missing, the first frame it was lost in, and the frames re-attached.
      nlohmann::json lost = nlohmann::json::array();
      nlohmann::json reattached = nlohmann::json::array();
      for (int l = 0; l < result.NumLabels(); ++l) {
        if (!reattach_log->labels.empty() && reattach_log->reattached_frames[l] > 0) {
          reattached.push_back(
              {{"label", result.labels[l]},
               {"reattached_times", reattach_log->reattached_frames[l]},
               {"first_reattached_frame", reattach_log->first_reattached_frame[l]}});
        }
        int missing = 0;
        int first_lost = -1;
        for (int f = 0; f < result.num_frames; ++f) {
          if (result.At(f, l).source == MarkerSource::kMissing) {
            ++missing;
            if (first_lost < 0) first_lost = f;
          }
        }
        if (missing > 0) {
          lost.push_back({{"label", result.labels[l]},
                          {"missing_frames", missing},
                          {"first_lost_frame", first_lost}});
        }
      }
      tracking_report = {{"tracked_frames", result.num_frames},
                         {"lost_markers", lost},
                         {"reattached_markers", reattached}};
      if (!reattached.empty()) {
        err << fmt::format(
            "skeltrack calibrate: {} lost markers were re-attached where they reappeared "
            "near their predicted position\n",
            reattached.size());
      }
      // Long gaps one line each; gaps of a few frames (a marker hidden for a
      // moment) summed up. The report lists every one.
      int short_gaps = 0;
      for (const nlohmann::json& l : lost) {
        if (l["missing_frames"].get<int>() < 10) {
          ++short_gaps;
          continue;
        }
        err << fmt::format(
            "skeltrack calibrate: could not re-attach {} in {} frames (first lost in "
            "frame {})\n",
            l["label"].get<std::string>(), l["missing_frames"].get<int>(),
            l["first_lost_frame"].get<int>());
      }
      if (short_gaps > 0) {
        err << fmt::format(
            "skeltrack calibrate: {} more markers missing in fewer than 10 frames each "
            "(see the report)\n",
            short_gaps);
      }
    }
    if (options.start_frame >= trajectories.num_frames) {
      throw InputError(source, 0, "--start",
                       fmt::format("beyond the {} frames", trajectories.num_frames));
    }
    MarkerTrajectories heldout;
    if (options.heldout_frames > 0) {
      if (options.heldout_start >= trajectories.num_frames) {
        throw InputError(source, 0, "--heldout-start",
                         fmt::format("beyond the {} frames", trajectories.num_frames));
      }
      heldout = SliceFrames(trajectories, options.heldout_start, options.heldout_frames,
                            options.frame_stride);
    }
    trajectories = SliceFrames(trajectories, options.start_frame, options.num_frames,
                               options.frame_stride);

    // Steps 2-4.
    const CalibrationResult calibration =
        Calibrate(trajectories, marker_set, skeleton, calibration_options, source,
                  options.markerset, shown, stop);
    if (show_progress) err << "\n";
    if (calibration.stopped) {
      err << "skeltrack calibrate: stopped; " << options.output << " not written\n";
      return 130;
    }
    if (calibration.fit_frames.empty()) {
      throw InputError(
          source, 0, "",
          "no frame shows the pelvis and both hips: cannot fit the skeleton");
    }
    SaveModel(options.output, skeleton, calibration.model);
    const MotionFit motion =
        FitMotion(trajectories, skeleton, calibration, options.calibration.per_frame_fit,
                  options.motion_stride, stop, options.calibration.restarts);
    if (motion.stopped) {
      err << "skeltrack calibrate: stopped after writing " << options.output
          << "; the report and skeleton.bvh not written\n";
      return 130;
    }
    std::string bvh = options.bvh;
    if (bvh.empty() && !options.report.empty()) {
      bvh = (std::filesystem::path(options.report) / "skeleton.bvh").string();
    }
    if (!options.report.empty()) {
      WriteCalibrationReport(options.report, skeleton, calibration, motion,
                             {{"tracking", tracking_report}});
    }
    if (!bvh.empty() && !motion.dofs.empty()) {
      const double frame_time_s = trajectories.frame_rate_hz > 0.0
                                      ? options.motion_stride / trajectories.frame_rate_hz
                                      : 0.01;
      WriteBvh(bvh, skeleton, calibration.bone_lengths_mm, motion.dofs, frame_time_s);
    }

    // Against a simulator's truth: the model's numbers and the fitted
    // skeleton's joint centres frame by frame (truth frame = start + i x stride).
    nlohmann::json truth_scores;
    if (!options.truth.empty()) {
      const std::filesystem::path truth_dir(options.truth);
      const ModelEvaluation scored = EvaluateModel(
          nlohmann::json::parse(ReadFileToString(options.output)),
          nlohmann::json::parse(ReadFileToString(truth_dir / "subject.json")));
      const JointCentreTrack truth_joints =
          ReadTruthJointCentres(truth_dir / "joints.csv");
      auto fitted = [&](const std::vector<int>& frames,
                        const std::vector<Eigen::VectorXd>& dofs) {
        JointCentreTrack track;
        for (int j = 0; j < skeleton.NumJoints(); ++j)
          track.joints.push_back(skeleton.joint(j).name);
        for (size_t i = 0; i < frames.size(); ++i) {
          track.frames.push_back(options.start_frame + frames[i] * options.frame_stride);
          const Pose pose = ComputePose(skeleton, dofs[i], calibration.bone_lengths_mm);
          track.positions_mm.emplace_back(pose.joint_in_world_mm.begin(),
                                          pose.joint_in_world_mm.end());
        }
        return ScoreJointCentres(track, truth_joints);
      };
      const JointCentreScore fit_score =
          fitted(calibration.fit_frames, calibration.fit_dofs);
      const JointCentreScore motion_score = fitted(motion.frames, motion.dofs);
      out << fmt::format(
          "against truth {}: bones RMS {:.2f} mm (max {:.2f}); marker-to-joint distances "
          "RMS {:.2f} mm (max {:.2f}, {} not calibrated); joint centres RMS {:.2f} mm "
          "(worst joint {:.2f}) over {} fit frames, {:.2f} mm (worst joint {:.2f}) over "
          "{} motion frames; segment origins {:.2f} mm over {} segments\n",
          options.truth, scored.bone_rms_mm, scored.bone_max_mm,
          scored.marker_distance_rms_mm, scored.marker_distance_max_mm,
          scored.markers_not_calibrated, fit_score.rms_mm, fit_score.worst_joint_rms_mm,
          fit_score.frames, motion_score.rms_mm, motion_score.worst_joint_rms_mm,
          motion_score.frames, scored.joint_centre_rms_mm, scored.joint_centre_samples);
      nlohmann::json per_joint = nlohmann::json::object();
      for (const JointCentreScore::Joint& j : motion_score.joints) {
        per_joint[j.name] = {{"rms_mm", j.rms_mm}, {"max_mm", j.max_mm}};
      }
      truth_scores = {{"bone_rms_mm", scored.bone_rms_mm},
                      {"bone_max_mm", scored.bone_max_mm},
                      {"marker_distance_rms_mm", scored.marker_distance_rms_mm},
                      {"marker_distance_max_mm", scored.marker_distance_max_mm},
                      {"markers_not_calibrated", scored.markers_not_calibrated},
                      {"joint_centre_fit_frames_rms_mm", fit_score.rms_mm},
                      {"joint_centre_motion_rms_mm", motion_score.rms_mm},
                      {"joint_centre_motion_per_joint", per_joint},
                      {"segment_origin_rms_mm", scored.joint_centre_rms_mm}};
      if (!options.report.empty()) {
        WriteFileAtomically(std::filesystem::path(options.report) / "truth_scores.json",
                            truth_scores.dump(2) + "\n");
      }
    }

    const CalibrationModel& model = calibration.model;
    out << fmt::format("calibrated {} from {} ({} frames, {} in the global fit)\n",
                       skeleton.name(), source, trajectories.num_frames,
                       model.fitted_frames);
    out << "joint centres:\n";
    for (const JointStatistics& j : model.joints) {
      out << fmt::format(
          "  {:<11} {:<16} residual {:5.2f} mm  coverage {:5.1f} deg{}{}\n", j.joint,
          j.method, j.residual_mm, j.coverage_deg,
          j.review.empty() ? "" : "  [" + j.review + "]",
          j.note.empty() ? "" : "  (" + j.note + ")");
    }
    out << "bones (fitted / prior, mm):\n";
    for (const BoneStatistics& b : model.bones) {
      out << fmt::format("  {:<22} {:7.1f} / {:7.1f}  {}\n", b.name, b.fitted_mm,
                         b.prior_mm, b.source);
    }
    out << fmt::format(
        "marker residuals of the fitted skeleton: calibration frames RMS {:.2f} mm "
        "(median "
        "{:.2f}, p95 {:.2f}); whole motion ({} frames) RMS {:.2f} mm (median {:.2f}, p95 "
        "{:.2f})\n",
        model.marker_rms_mm, model.marker_median_mm, model.marker_p95_mm,
        motion.frames.size(), motion.marker_rms_mm, motion.marker_median_mm,
        motion.marker_p95_mm);
    if (heldout.num_frames > 0) {
      const MotionFit held =
          FitMotion(heldout, skeleton, calibration, options.calibration.per_frame_fit,
                    options.motion_stride, stop, options.calibration.restarts);
      out << fmt::format(
          "held-out frames {}-{} ({} fitted): marker residuals RMS {:.2f} mm (median "
          "{:.2f}, p95 {:.2f})\n",
          options.heldout_start,
          options.heldout_start + heldout.num_frames * options.frame_stride - 1,
          held.frames.size(), held.marker_rms_mm, held.marker_median_mm,
          held.marker_p95_mm);
    }
    for (const std::string& u : model.unattached_markers) {
      err << "skeltrack calibrate: marker not used: " << u << "\n";
    }
    out << "wrote " << options.output << "\n";
    return 0;
  });
}

void AddCalibrateCommand(CLI::App& app, int* exit_code) {
  auto options = std::make_shared<CalibrateCommandOptions>();
  CLI::App* sub = app.add_subcommand(
      "calibrate",
      "Calibrate the skeleton-and-marker model (MODEL.json) from a calibration motion: "
      "rigid marker sets, functional joint centres, bone lengths, marker offsets "
      "(Herda et al. 3.1-3.3). Ctrl-C stops it (exit 130; MODEL.json is written only "
      "by a complete calibration).");
  sub->add_option("capture", options->capture,
                  "Capture directory (tracked without a skeleton from --seed)");
  sub->add_option("--markers", options->markers,
                  "Labelled trajectories instead of a capture (.c3d, .trc, markers.csv)");
  sub->add_option("--markerset", options->markerset,
                  "markerset.toml: the joint of each marker")
      ->required();
  sub->add_option("--seed", options->seed,
                  "seed.csv: first-frame labelling (with a capture)");
  sub->add_option("-o,--output", options->output, "MODEL.json to write")->required();
  sub->add_option("--report", options->report,
                  "Directory for report.json, SVG plots and skeleton.bvh");
  sub->add_option("--bvh", options->bvh,
                  "skeleton.bvh of the fitted calibration motion (default: in --report)");
  sub->add_option(
      "--skeleton", options->skeleton,
      "Skeleton definition TOML (default: resources/skeleton/default_skeleton.toml)");
  sub->add_option(
      "--truth", options->truth,
      "Simulator truth directory (subject.json, joints.csv) to score the model "
      "against");
  sub->add_option("--review", options->review,
                  "MODEL.review.json (the studio's calibration inspection): per-joint "
                  "verdicts applied (accepted, re-run with the reviewer's options, "
                  "rejected: the fallback centre) and recorded in MODEL.json");
  sub->add_option("--progress", options->progress,
                  "Progress on stderr: -1 when it is a terminal, 0 off, 1 on")
      ->check(CLI::Range(-1, 1))
      ->default_str("-1");
  sub->add_option("--start", options->start_frame, "First frame used (0-based)")
      ->default_str("0");
  sub->add_option("--frames", options->num_frames,
                  "Number of frames used (default: all)");
  sub->add_option("--stride", options->frame_stride, "Use every n-th input frame")
      ->default_str("1");
  sub->add_option("--motion-stride", options->motion_stride,
                  "Fit every n-th frame for skeleton.bvh and the motion residuals")
      ->default_str("1");
  sub->add_option("--heldout-start", options->heldout_start,
                  "First input frame of a held-out part fitted with the model (0-based)");
  sub->add_option(
      "--heldout-frames", options->heldout_frames,
      "Frames of the held-out part (0: none); its marker residuals are printed");
  sub->add_option("--fit-frames", options->calibration.max_fit_frames,
                  "Frames in the global fit of bones and marker offsets")
      ->default_str(std::to_string(options->calibration.max_fit_frames));
  sub->add_option("--min-coverage", options->calibration.joint_centres.min_coverage_deg,
                  "Coverage (deg) below which a joint uses its fallback centre")
      ->default_str(
          fmt::format("{}", options->calibration.joint_centres.min_coverage_deg));
  sub->add_option("--min-coverage-bracketed",
                  options->calibration.joint_centres.min_coverage_bracketed_deg,
                  "Coverage (deg) below which a joint bracketed by two markers of the "
                  "parent's segment (a wrist bar) uses their midpoint")
      ->default_str(fmt::format(
          "{}", options->calibration.joint_centres.min_coverage_bracketed_deg));
  sub->add_option("--rigid-range",
                  options->calibration.joint_centres.rigid.max_distance_range_mm,
                  "Largest distance range (mm) of markers counted as one rigid set")
      ->default_str(fmt::format(
          "{}", options->calibration.joint_centres.rigid.max_distance_range_mm));
  sub->add_option("--rigidity-filter", options->calibration.rigidity_filter_mad_factor,
                  "Drop marker samples off their segment's rigidity by this many robust "
                  "sigmas (0: off)")
      ->default_str(fmt::format("{}", options->calibration.rigidity_filter_mad_factor));
  sub->add_option("--sphere-trim",
                  options->calibration.joint_centres.cor.outlier_mad_factor,
                  "Refit joint centres without samples this many robust sigmas off their "
                  "sphere (0: off)")
      ->default_str(
          fmt::format("{}", options->calibration.joint_centres.cor.outlier_mad_factor));
  sub->add_option(
         "--sphere-cell", options->calibration.joint_centres.cor.sample_cell_mm,
         "Merge each marker's sphere-fit samples per cell of this size (mm), so a "
         "pose held most of the motion weighs as one sample (0: off)")
      ->default_str(
          fmt::format("{}", options->calibration.joint_centres.cor.sample_cell_mm));
  AddRegistryOptions(sub, FitterOptions::Registry(), &options->calibration.per_frame_fit,
                     "Per-frame fit");
  AddRegistryOptions(sub, TrackControllerOptions::Registry(), &options->tracking,
                     "Tracking (capture input)");
  sub->callback([options, exit_code]() {
    g_calibrate_interrupted.store(false);
    auto previous = std::signal(SIGINT, OnCalibrateInterrupt);
    *exit_code = RunCalibrate(*options, std::cout, std::cerr, &g_calibrate_interrupted);
    std::signal(SIGINT, previous);
  });
}

}  // namespace skeltrack
