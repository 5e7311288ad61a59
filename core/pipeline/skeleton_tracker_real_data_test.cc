// The skeleton-based tracker on captures simulated from real labelled trials
// (issue 6, "measured, not assumed"), each tracked with the model calibrated on
// the take's labelled frames 0-2399 and without it:
// - HDM05 bd_05-01 (model from every 2nd frame), frames 3000-3599, 8 cameras,
//   default corruption, against the baseline;
// - CMU 135_02 karate, frames 3000-4199, 6 cameras of another rig and
//   corruption draw (`simulate --cameras 6 --rig-seed 2 --seed 2`), the
//   capture where the left wrist bar's markers exchanged for 1000 frames;
// - the same with 7 cameras and heavier corruption;
// each with and without the checks of the calibration's distances and offsets;
// - CMU 85_02 with the model of 85_12 (same subject), 6 cameras, draw 5.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "core/calibration/calibrator.h"
#include "core/evaluation/evaluation.h"
#include "core/io/capture.h"
#include "core/io/markerset.h"
#include "core/io/trajectory_io.h"
#include "core/pipeline/skeleton_tracker.h"
#include "core/simulation/rig.h"
#include "core/simulation/simulator.h"
#include "core/tracking/track_controller.h"

namespace skeltrack {
namespace {

namespace fs = std::filesystem;

constexpr char kTrial[] = "mocaprecovery_numediart/HDM_bd_05-01_01_120.c3d";
constexpr char kKarate[] = "mocaprecovery_numediart/135_02.c3d";

// Every 2nd frame of `in` (the frame rate halved).
MarkerTrajectories EveryOther(const MarkerTrajectories& in) {
  MarkerTrajectories out = in;
  out.frame_rate_hz = in.frame_rate_hz / 2.0;
  out.Resize((in.num_frames + 1) / 2);
  for (int f = 0; f < out.num_frames; ++f) {
    for (int m = 0; m < in.NumMarkers(); ++m) {
      out.positions_mm[out.Index(f, m)] = in.Position(2 * f, m);
      out.valid[out.Index(f, m)] = in.valid[in.Index(2 * f, m)];
    }
  }
  return out;
}

// A model calibrated on frames 0-2399 (CalibrationPart) of one labelled take
// (`skeltrack calibrate --markers CALIBRATION --start 0 --frames 2400`) and a capture of
// another take or part (`simulate --trial TRIAL --start START --frames FRAMES
// --cameras N --rig-seed K --seed K`).
struct RealCase {
  CalibrationResult calibration;
  Simulation sim;
};

// The marker set and the calibration's frames (from frame 0; every 2nd of
// them: `--stride 2`).
struct CalibrationPart {
  std::string marker_set = "cmu41.toml";
  int frames = 2400;
  bool every_other = false;
};

RealCase MakeRealCase(const fs::path& calibration_trial, const fs::path& trial_path,
                      int start, int frames, int cameras, int rig_seed, int seed,
                      SimulatorOptions simulator = {}, const CalibrationPart& part = {},
                      RigOptions rig = {}) {
  const fs::path marker_set_path =
      fs::path(SKELTRACK_RESOURCE_DIR) / "markersets" / part.marker_set;
  MarkerSet marker_set = LoadMarkerSet(marker_set_path);
  RealCase out;
  {
    MarkerSet calibration_set = marker_set;
    MarkerTrajectories calibration_markers = SelectTrialMarkers(
        ReadTrajectories(calibration_trial), &calibration_set, 0, part.frames);
    if (part.every_other) calibration_markers = EveryOther(calibration_markers);
    out.calibration = Calibrate(calibration_markers, calibration_set, DefaultSkeleton(),
                                CalibrationOptions{}, calibration_trial.string(),
                                marker_set_path.string());
  }
  const MarkerTrajectories markers =
      SelectTrialMarkers(ReadTrajectories(trial_path), &marker_set, start, frames);
  rig.num_cameras = cameras;
  rig.seed = rig_seed;
  const std::vector<Camera> rig_cameras =
      GenerateRig(ComputeMotionVolume(markers, DetectUpAxis(markers, &marker_set)), rig);
  simulator.seed = seed;
  out.sim = Simulate(markers, marker_set, rig_cameras, simulator);
  return out;
}

// The untuned suite's noisier corruption (`simulate --noise 0.35 --dropout 0.02
// --random-ghosts 0.2`).
SimulatorOptions Noisier() {
  SimulatorOptions options;
  options.centroid_noise_px = 0.35;
  options.dropout_probability = 0.02;
  options.random_ghosts_per_frame = 0.2;
  return options;
}

// HDM05 mm frames 2600-3799 with the model of its frames 0-2399, 7 cameras,
// rig and corruption draw 13, noisier (0.35 px, 2 % dropouts, 0.2 random
// ghosts a camera): the subject squats deep.
constexpr char kHdmSquat[] = "mocaprecovery_numediart/HDM_mm_01-02_03_120.c3d";
RealCase HdmSquatCase(const fs::path& trial_path) {
  return MakeRealCase(trial_path, trial_path, 2600, 1200, 7, 13, 13, Noisier());
}

// The capture and seed as `skeltrack simulate` writes them and `track` reads
// them (centroids rounded to the file's precision: a run on them can part
// from the run on the in-memory capture within a few hundred frames).
void ThroughFiles(const std::string& name, Simulation* sim) {
  const fs::path dir = fs::path(SKELTRACK_TEST_TMP_DIR) / name;
  fs::remove_all(dir);
  WriteSimulation(dir, *sim);
  sim->capture = LoadCapture(dir);
  sim->seed = LoadSeed(dir / "seed.csv");
}

Evaluation TrackAndScore(const RealCase& c, const SkeletonTrackerOptions& options) {
  SkeletonTracker tracker(c.sim.capture, DefaultSkeleton(), c.calibration.model, options);
  return Evaluate(tracker.Run(c.sim.seed), c.sim.truth_markers, &c.sim.truth_centroids,
                  &c.sim.capture, {});
}

// The paper's baseline (`track --no-skeleton`) on the model's labels.
Evaluation BaselineScore(const RealCase& c) {
  std::vector<std::string> labels;
  for (const MarkerAttachment& marker : c.calibration.model.marker_model.markers)
    labels.push_back(marker.label);
  TrackController baseline(c.sim.capture, labels, TrackControllerOptions{});
  return Evaluate(baseline.Run(c.sim.seed), c.sim.truth_markers, &c.sim.truth_centroids,
                  &c.sim.capture, {});
}

// Prints the runs side by side and records the first (the default's)
// accuracy and swaps in the test's XML report.
void ShowRuns(const std::vector<std::string>& names,
              const std::vector<Evaluation>& runs) {
  std::cout << FormatComparisonTable(names, runs);
  ::testing::Test::RecordProperty("skeleton_accuracy",
                                  fmt::format("{:.5f}", runs.front().accuracy));
  ::testing::Test::RecordProperty("skeleton_swaps",
                                  std::to_string(runs.front().overall.swap));
}

// With the calibrated distances' refinement of placements, the default
// until 2026-12-21 (without it the checks that fall back on the offsets and
// on reassignment do the work).
SkeletonTrackerOptions WithCalibratedPlacement(SkeletonTrackerOptions options = {}) {
  options.inventory.calibrated_placement_sigma_mm = 4.0;
  return options;
}

// The ray placement of before 2026-12-13 (20 mm gate, fixed 8 mm margin, no
// image acquired beyond the gate), under which the episodes the checks below
// mend began; the wider default gate avoids some of them upstream.
SkeletonTrackerOptions NarrowRays() {
  SkeletonTrackerOptions options;
  options.inventory.ray_gate_mm = 20.0;
  options.inventory.ray_ambiguity_ratio = 0.0;
  options.inventory.ray_acquire_px = 0.0;
  return options;
}

// A ray's depth from the skeleton alone (before 2026-12-21; no image
// acquired beyond the gate), under which the episode the reassignment and
// the calibrated placement mend began; the rigid partners' depth avoids it
// upstream.
SkeletonTrackerOptions SkeletonDepth(SkeletonTrackerOptions options = {}) {
  options.inventory.ray_partner_depth = false;
  options.inventory.ray_acquire_px = 0.0;
  return options;
}

TEST(SkeletonTrackerRealDataTest, HdmTrialWithTheModelBeatsTheBaseline) {
  const fs::path trial_path = fs::path(SKELTRACK_SHARED_DATA_DIR) / kTrial;
  if (!fs::exists(trial_path)) GTEST_SKIP() << "no shared data at " << trial_path;
  // The model from the labelled calibration part (every 2nd of frames
  // 0-2399, for time), as `skeltrack calibrate --markers TRIAL --start 0
  // --frames 2400 --stride 2` makes it; another part of the take, filmed.
  const RealCase c = MakeRealCase(trial_path, trial_path, 3000, 600, 8, 1, 1, {},
                                  {"cmu41.toml", 2400, true});
  ASSERT_FALSE(c.calibration.fit_frames.empty());
  const Evaluation skeleton_score = TrackAndScore(c, SkeletonTrackerOptions{});
  const Evaluation baseline_score = BaselineScore(c);
  // Without the placements on rays, the foreign-pair check and the binocular
  // pass while a marker is lost.
  SkeletonTrackerOptions plain;
  plain.inventory.ray_placement = false;
  plain.controller.reconstruction.foreign_pair_px = 0.0;
  plain.binocular_for_missing = false;
  const Evaluation plain_score = TrackAndScore(c, plain);
  ShowRuns({"skeleton", "without rays", "baseline"},
           {skeleton_score, plain_score, baseline_score});
  RecordProperty("baseline_accuracy", fmt::format("{:.5f}", baseline_score.accuracy));
  RecordProperty("without_rays_accuracy", fmt::format("{:.5f}", plain_score.accuracy));

  // Measured 99.98 %, 0 swaps with the gap fill as at 8e6a9bf, the same with
  // its snap onto free rays (99.94 % when
  // first written down, 99.97 % before the calibrated distances; 99.42 %
  // (99.44 % before the gap fill) without the rays, the foreign-pair check and
  // the binocular pass while lost) against the baseline's 90.31 % (151 swaps);
  // the bar leaves a little room for calibration changes.
  EXPECT_GE(skeleton_score.accuracy, 0.998);
  EXPECT_GT(skeleton_score.accuracy, plain_score.accuracy + 0.002);
  EXPECT_GT(skeleton_score.accuracy, baseline_score.accuracy + 0.05);
  EXPECT_EQ(skeleton_score.overall.swap, 0);
  EXPECT_LT(skeleton_score.overall.swap, baseline_score.overall.swap);
  EXPECT_EQ(skeleton_score.overall.ghost, 0);
  EXPECT_LE(skeleton_score.overall.missing, 41);  // only before the first fit
}

TEST(SkeletonTrackerRealDataTest, KaratesWristBarStaysTheRightWayRound) {
  const fs::path trial_path = fs::path(SKELTRACK_SHARED_DATA_DIR) / kKarate;
  if (!fs::exists(trial_path)) GTEST_SKIP() << "no shared data at " << trial_path;
  // The calibrated offsets of the left forearm's markers spread 11-20 mm (the
  // forearm twists against the wrist bar): none is reliable.
  const RealCase c = MakeRealCase(trial_path, trial_path, 3000, 1200, 6, 2, 2);
  ASSERT_FALSE(c.calibration.fit_frames.empty());
  const Evaluation now = TrackAndScore(c, SkeletonTrackerOptions{});
  SkeletonTrackerOptions no_acquisition;
  no_acquisition.inventory.ray_acquire_px = 0.0;
  const Evaluation within_gate = TrackAndScore(c, no_acquisition);
  const Evaluation narrow = TrackAndScore(c, WithCalibratedPlacement(NarrowRays()));
  const Evaluation no_placement = TrackAndScore(c, NarrowRays());
  // ... and the segment swap check with reliable offsets only; and the
  // placed markers' rays kept off the images of two-camera points no label
  // took.
  SkeletonTrackerOptions reliable_only = NarrowRays();
  reliable_only.inventory.segment_swap_max_spread_mm = 0.0;
  const Evaluation reliable = TrackAndScore(c, reliable_only);
  reliable_only.inventory.ray_takes_unclaimed_pairs = false;
  const Evaluation before = TrackAndScore(c, reliable_only);
  ShowRuns(
      {"skeleton", "no image beyond the ray gate", "20 mm ray gate, calibrated placement",
       "20 mm ray gate", "+ reliable offsets only", "+ unclaimed pairs kept"},
      {now, within_gate, narrow, no_placement, reliable, before});

  // Measured 96.95 % / 2 swaps with the gap fill's snap onto free rays (96.54 %
  // / 2 with no image beyond the gate). 96.90 % / 2 swaps with the gap fill
  // (96.39 % / 2 before it; 95.88 %
  // before a placement took the lasting image near its projection beyond the ray
  // gate), 96.35 % / 2 with no image beyond the gate; with the 20 mm ray gate and
  // the calibrated placement 95.99 % / 53 (95.37 % / 49 before the fill), 95.67 % /
  // 82 without the placement, the same with reliable offsets only too, 92.39 % /
  // 1717 with the unclaimed pairs' images kept from the rays as well (91.71 % /
  // 1629 before the fill; LWRA and LWRB exchanged from frame 232 to the end;
  // either check alone prevents it).
  // The left hand's markers, placed while one camera sees them, take those
  // images: +0.5 %. With the fit giving way to a point it rejected three
  // frames in one place: 96.64 % / 4, 95.76 % / 177 without the placement and
  // 92.77 % / 1830 with the unclaimed pairs' images kept from the rays too
  // (under ctest -j2 in CI; the gap was 3.3 %, now 3.0).
  EXPECT_GE(now.accuracy, 0.955);
  EXPECT_LT(now.overall.swap, 50);
  EXPECT_GT(now.accuracy, within_gate.accuracy + 0.003);
  EXPECT_LE(now.overall.swap, within_gate.overall.swap + 5);
  EXPECT_GE(narrow.accuracy, 0.94);
  EXPECT_LT(narrow.overall.swap, 150);
  EXPECT_GT(no_placement.accuracy, before.accuracy + 0.025);
  EXPECT_LT(5 * no_placement.overall.swap, before.overall.swap);
  EXPECT_GT(reliable.accuracy, before.accuracy + 0.025);
  EXPECT_LT(5 * reliable.overall.swap, before.overall.swap);
  EXPECT_EQ(now.overall.ghost, 0);
}

TEST(SkeletonTrackerRealDataTest, KaratesLostWristBarEndTakesItsPointBack) {
  // CMU 135_02 with 7 cameras and heavier corruption (`simulate --cameras 7
  // --rig-seed 7 --seed 3 --noise 0.4 --dropout 0.03 --random-ghosts 0.3
  // --max-view-angle 80 --body-radius-scale 1.2`): the left hand is seen by
  // one or two cameras for long stretches; LWRA lost, LFIN on its point and
  // LWRB on LFIN's, for 1000 frames.
  const fs::path trial_path = fs::path(SKELTRACK_SHARED_DATA_DIR) / kKarate;
  if (!fs::exists(trial_path)) GTEST_SKIP() << "no shared data at " << trial_path;
  SimulatorOptions heavier;
  heavier.centroid_noise_px = 0.4;
  heavier.dropout_probability = 0.03;
  heavier.random_ghosts_per_frame = 0.3;
  heavier.max_view_angle_deg = 80.0;
  heavier.body_radius_scale = 1.2;
  RealCase c = MakeRealCase(trial_path, trial_path, 3000, 1200, 7, 7, 3, heavier);
  ASSERT_FALSE(c.calibration.fit_frames.empty());
  ThroughFiles("karate_hard", &c.sim);
  const Evaluation now = TrackAndScore(c, SkeletonTrackerOptions{});
  const Evaluation skeleton_depth =
      TrackAndScore(c, WithCalibratedPlacement(SkeletonDepth()));
  const Evaluation no_placement = TrackAndScore(c, SkeletonDepth());
  SkeletonTrackerOptions neither = SkeletonDepth();
  neither.inventory.pair_reassign = false;
  const Evaluation before = TrackAndScore(c, neither);
  ShowRuns({"skeleton", "skeleton's depth on a ray, calibrated placement",
            "skeleton's depth on a ray", "+ no reassignment"},
           {now, skeleton_depth, no_placement, before});

  // Measured 96.43 % / 80 swaps with the gap fill's snap onto free rays;
  // 96.19 % / 77 with the gap fill (95.89 % / 75 before it,
  // 95.90 % / 71 before images were acquired beyond the ray gate); with the
  // skeleton's depth on a ray and the calibrated placement 94.73 % / 383
  // (94.56 % / 378 unfilled), 94.04 % / 678 without the placement (93.76 % /
  // 671), 90.59 % / 1622 without the reassignment too (90.19 % / 1556). The
  // hand's episodes there start and end on small differences: the same binary
  // under ctest -j2 (a model that differs in the last digits) gave 92.74 % /
  // 1028 for the last. One label-frame on a ghost without the placement and
  // without the reassignment. With the fit giving way to a point it rejected
  // three frames in one place (fit_insist_frames): 96.71 % / 77, 95.28 % /
  // 383, 94.49 % / 685 and 94.23 % / 984: without the reassignment the hand's
  // points are now kept that the fit had dropped, and the reassignment buys
  // 0.3 % there, not 0.5 (96.70 / 95.27 / 94.48 / 91.07 % before it).
  EXPECT_GE(now.accuracy, 0.945);
  EXPECT_LT(now.overall.swap, 150);
  EXPECT_GE(skeleton_depth.accuracy, 0.94);
  EXPECT_GT(skeleton_depth.accuracy, before.accuracy + 0.01);
  EXPECT_GT(no_placement.accuracy, before.accuracy + 0.002);
  EXPECT_LT(10 * no_placement.overall.swap, 8 * before.overall.swap);
  EXPECT_LE(now.overall.ghost, before.overall.ghost);
}

TEST(SkeletonTrackerRealDataTest, AnotherTakesHandAndWristBarStayApart) {
  // CMU subject 85: the model from 85_12, tracking all of 85_02 (6 cameras,
  // rig and corruption draw 5), where RFIN and RWRB (hand and forearm: no
  // segment's chirality ties them) exchanged for 150 frames.
  const fs::path data = fs::path(SKELTRACK_SHARED_DATA_DIR) / "mocaprecovery_numediart";
  if (!fs::exists(data / "85_12.c3d") || !fs::exists(data / "85_02.c3d"))
    GTEST_SKIP() << "no shared data at " << data;
  const RealCase c = MakeRealCase(data / "85_12.c3d", data / "85_02.c3d", 0, -1, 6, 5, 5);
  ASSERT_FALSE(c.calibration.fit_frames.empty());
  ASSERT_FALSE(c.calibration.model.marker_pairs.empty());
  const Evaluation now = TrackAndScore(c, SkeletonTrackerOptions{});
  const Evaluation narrow = TrackAndScore(c, NarrowRays());
  SkeletonTrackerOptions no_pairs = NarrowRays();
  no_pairs.inventory.pair_swap_check = false;
  const Evaluation before = TrackAndScore(c, no_pairs);
  ShowRuns({"skeleton", "20 mm ray gate", "+ no pair check"}, {now, narrow, before});

  // Measured 98.93 % / 26 swaps with the gap fill's snap onto free rays, 98.95 %
  // / 19 with the 20 mm gate, 97.85 % / 324 with it and no pair check. (2026-12-21)
  // 98.87 % / 24 swaps with the gap fill (98.67 % / 26
  // before it, 98.65 % before images were acquired beyond the ray gate); with
  // the 20 mm ray gate 98.86 % / 18 (98.54 % / 20) against 97.76 % / 321
  // (97.41 % / 316) without the pair check. Before the
  // static reflections were masked the runs gave LBWT a binocular point with
  // a reflection's centroid in 2 frames (tests/bench/RESULTS.md).
  EXPECT_GE(now.accuracy, 0.978);
  EXPECT_LT(now.overall.swap, 60);
  EXPECT_EQ(now.overall.ghost, 0);
  EXPECT_GE(narrow.accuracy, 0.975);
  EXPECT_GT(narrow.accuracy, before.accuracy + 0.003);
  EXPECT_LT(narrow.overall.swap, 60);
  EXPECT_LT(4 * narrow.overall.swap, before.overall.swap);
}

TEST(SkeletonTrackerRealDataTest, HdmWristBarsTwistIsNoSwap) {
  // HDM05 bd, another part of the take (frames 4200-5399, 8 cameras, rig and
  // corruption draw 11): from frame 1001 the forearm's twist takes LFRM's
  // calibrated distances to both ends of the left wrist bar just past their
  // tolerance, and the pair check exchanged LWRA and LWRB, both tracked on
  // trinocular points all along, to the end.
  const fs::path trial_path = fs::path(SKELTRACK_SHARED_DATA_DIR) / kTrial;
  if (!fs::exists(trial_path)) GTEST_SKIP() << "no shared data at " << trial_path;
  RealCase c = MakeRealCase(trial_path, trial_path, 4200, 1200, 8, 11, 11);
  ASSERT_FALSE(c.calibration.model.marker_pairs.empty());
  ThroughFiles("hdm_4200", &c.sim);
  const Evaluation now = TrackAndScore(c, SkeletonTrackerOptions{});
  SkeletonTrackerOptions no_gain;
  no_gain.inventory.pair_swap_gain = 0.0;
  const Evaluation before = TrackAndScore(c, no_gain);
  ShowRuns({"skeleton", "pair check without the gain"}, {now, before});

  // Measured 99.78 % / 0 swaps with the gap fill's snap onto free rays, 98.97 %
  // / 398 without the gain; 99.76 % / 0 with the gap fill (99.68 % / 0 before it);
  // 98.95 % / 398 without the gain (98.87 % / 398).
  EXPECT_GE(now.accuracy, 0.99);
  EXPECT_LT(now.overall.swap, 20);
  EXPECT_GT(before.overall.swap, 200);
  EXPECT_EQ(now.overall.ghost, 0);
}

TEST(SkeletonTrackerRealDataTest, HdmShoulderTwistPastItsLimitKeepsTheWristBars) {
  // HDM05 bd frames 3000-4199, 6 cameras, rig and corruption draw 2: with
  // the right arm abducted near the horizontal, the shoulder's internal
  // rotation (its Euler sequence's third angle) sat on its 110-degree limit
  // and the fitted forearm turned the wrong way: RWRA and RWRB exchanged.
  const fs::path trial_path = fs::path(SKELTRACK_SHARED_DATA_DIR) / kTrial;
  if (!fs::exists(trial_path)) GTEST_SKIP() << "no shared data at " << trial_path;
  const RealCase c = MakeRealCase(trial_path, trial_path, 3000, 1200, 6, 2, 2);
  ASSERT_FALSE(c.calibration.fit_frames.empty());
  const Evaluation now = TrackAndScore(c, SkeletonTrackerOptions{});
  SkeletonTrackerOptions at_limits;
  at_limits.tracking_margins = false;
  const Evaluation before = TrackAndScore(c, at_limits);
  ShowRuns({"skeleton", "within the anatomical limits"}, {now, before});

  // Measured 99.66 % / 13 swaps with the gap fill's snap onto free rays, 99.23 %
  // / 253 within the limits; 99.64 % / 13 with the gap fill (99.41 % / 13 before it);
  // 99.22 % / 242 within the limits (99.02 % / 191 before the fill; RWRA 88 %).
  EXPECT_GE(now.accuracy, 0.99);
  EXPECT_GT(now.accuracy, before.accuracy + 0.002);
  EXPECT_LT(4 * now.overall.swap, before.overall.swap);
  EXPECT_EQ(now.overall.ghost, 0);
}

TEST(SkeletonTrackerRealDataTest, KaratesSeedInTheMiddleOfAStrike) {
  // CMU 135_02 from frame 2500, 6 cameras, rig and corruption draw 13: the
  // seed frame is in the middle of a strike, the left hand moving 65-75 mm a
  // frame. The first 2-D link had only the radius of a centroid without a
  // history (12 px, zero displacement): LWRB took LFIN's images, LWRA and
  // LFIN were lost, and the hand's labels stayed exchanged for 100 frames.
  const fs::path trial_path = fs::path(SKELTRACK_SHARED_DATA_DIR) / kKarate;
  if (!fs::exists(trial_path)) GTEST_SKIP() << "no shared data at " << trial_path;
  const RealCase c = MakeRealCase(trial_path, trial_path, 2500, 1200, 6, 13, 13);
  ASSERT_FALSE(c.calibration.fit_frames.empty());
  const Evaluation now = TrackAndScore(c, SkeletonTrackerOptions{});
  SkeletonTrackerOptions narrow_start;
  narrow_start.controller.tracking_2d.start_radius_px =
      narrow_start.controller.tracking_2d.default_radius_px;
  const Evaluation before = TrackAndScore(c, narrow_start);
  ShowRuns({"skeleton", "first link within the default radius"}, {now, before});

  // Measured 96.83 % / 143 swaps with the gap fill's snap onto free rays, 96.15 %
  // / 338 with the narrow first link; 96.68 % / 131 with the gap fill (96.15 % /
  // 87 before it);
  // 95.94 % / 318 with the narrow first link (95.35 % / 289).
  EXPECT_GT(now.accuracy, before.accuracy + 0.005);
  EXPECT_LT(2 * now.overall.swap, before.overall.swap);
  EXPECT_EQ(now.overall.ghost, 0);
}

TEST(SkeletonTrackerRealDataTest, HdmSquatPlacesThePelvisMarkerByItsSegment) {
  // HDM05 mm frames 2600-3799 (7 cameras, rig and corruption draw 13, noisier:
  // 0.35 px, 2 % dropouts, 0.2 random ghosts a camera): squatting deep, the
  // whole skeleton's fit leaves the pelvis 25-85 mm off its three measured
  // markers, and LFWT, placed by it, was 80-120 mm off for 200 frames while a
  // trinocular point sat on it.
  const fs::path trial_path = fs::path(SKELTRACK_SHARED_DATA_DIR) / kHdmSquat;
  if (!fs::exists(trial_path)) GTEST_SKIP() << "no shared data at " << trial_path;
  const RealCase c = HdmSquatCase(trial_path);
  ASSERT_FALSE(c.calibration.fit_frames.empty());
  const Evaluation now = TrackAndScore(c, SkeletonTrackerOptions{});
  SkeletonTrackerOptions by_the_fit;
  by_the_fit.inventory.segment_fill = false;
  const Evaluation before = TrackAndScore(c, by_the_fit);
  ShowRuns({"skeleton", "placed by the whole fit"}, {now, before});

  // Measured 98.15 % / 90 swaps (LFWT 99.0 %); 97.86 % / 90 placed by the
  // whole fit (LFWT 90.5 %); with the rival rule 98.16 % / 77 and 97.88 % / 77;
  // with the gap fill 98.77 % / 79 and 98.48 % / 79; with its snap onto free
  // rays 98.83 % / 79 and 98.60 % / 79; with the rigid-body fill of placed
  // runs 98.84 % / 79 and 98.63 % / 77 (two of the whole fit's placed frames
  // filled from their donors are no longer within 15 mm of the neighbour's
  // marker). Both runs
  // gave 5 label-frames to ghosts before the static reflections were masked
  // (HdmStaticReflectionsTakeNoLabel). With the fit giving way to a point it
  // rejected three frames in one place (fit_insist_frames), the whole fit's
  // run keeps LFWT's trinocular point too: 98.84 % / 78 and 98.84 % / 77 (the
  // segment's fill still counts on the 13 other suite captures: 98.874 % off,
  // 98.912 % on; tests/bench/RESULTS.md).
  EXPECT_GE(now.accuracy, before.accuracy);
  EXPECT_GE(now.accuracy, 0.985);
  EXPECT_LE(now.overall.swap, before.overall.swap + 2);
  EXPECT_LE(now.overall.ghost, before.overall.ghost);
}

TEST(SkeletonTrackerRealDataTest, HdmStaticReflectionsTakeNoLabel) {
  // HDM05 mm frames 2600-3799, 7 cameras, noisier (the squat above): the
  // room's static reflections sit at fixed pixels of some cameras for the
  // whole take, and a label lost for a frame or two took a two-camera point
  // of its marker's image in one camera and a reflection's in another.
  const fs::path trial_path = fs::path(SKELTRACK_SHARED_DATA_DIR) / kHdmSquat;
  if (!fs::exists(trial_path)) GTEST_SKIP() << "no shared data at " << trial_path;
  const RealCase c = HdmSquatCase(trial_path);
  ASSERT_FALSE(c.calibration.fit_frames.empty());
  // The mask's own figures, scored against the simulator's truth.
  SkeletonTracker tracker(c.sim.capture, DefaultSkeleton(), c.calibration.model,
                          SkeletonTrackerOptions{});
  tracker.SetTruthCentroids(c.sim.truth_centroids);
  const Evaluation now = Evaluate(tracker.Run(c.sim.seed), c.sim.truth_markers,
                                  &c.sim.truth_centroids, &c.sim.capture, {});
  const ReflectionMaskCounts& mask = tracker.stats().reflections;
  SkeletonTrackerOptions unmasked;
  unmasked.static_reflections.enabled = false;
  const Evaluation before = TrackAndScore(c, unmasked);
  ShowRuns({"skeleton", "static reflections not masked"}, {now, before});
  std::cout << fmt::format(
      "reflection images held {}, two-camera points dropped {}, "
      "marker images held {}\n",
      mask.images_held, mask.points_dropped, mask.marker_images_held);

  // Measured: 0 ghost label-frames, 5 without the mask; 3,590 images held,
  // none a marker's (with the gap fill 98.77 % / 79 swaps, 98.76 % / 79
  // unmasked; with its snap onto free rays 98.83 % / 79, 98.82 % / 79).
  EXPECT_GT(mask.images_held, 1000);
  EXPECT_EQ(mask.marker_images_held, 0);
  EXPECT_EQ(now.overall.ghost, 0);
  EXPECT_GT(before.overall.ghost, 0);
  EXPECT_GE(now.accuracy, before.accuracy - 0.0005);
  EXPECT_LE(now.overall.swap, before.overall.swap);
}

TEST(SkeletonTrackerRealDataTest, HdmTurnedFootLeavesTheMetatarsalsPoint) {
  // HDM05 mm frames 2600-3799, 7 cameras, noisier (the squat above): RTOE,
  // unseen, took RMT5's point by a fitted foot turned about the heel, 30 mm
  // from RTOE's model position (gate 33) and 46.6 mm from RMT5's (beyond
  // its gate), and kept it on trinocular points.
  const fs::path trial_path = fs::path(SKELTRACK_SHARED_DATA_DIR) / kHdmSquat;
  if (!fs::exists(trial_path)) GTEST_SKIP() << "no shared data at " << trial_path;
  const RealCase c = HdmSquatCase(trial_path);
  ASSERT_FALSE(c.calibration.fit_frames.empty());
  const Evaluation now = TrackAndScore(c, SkeletonTrackerOptions{});
  SkeletonTrackerOptions no_rivals;
  no_rivals.inventory.fit_rival_ratio = 0.0;
  const Evaluation before = TrackAndScore(c, no_rivals);
  ShowRuns({"skeleton", "no rival labels beyond their gate"}, {now, before});

  // Measured 98.16 % / 77 swaps (RTOE 76) against 98.16 % / 90 (RTOE 89):
  // the entries go, the episode that 3-D tracking carries in from another
  // one stays (with the gap fill 98.77 % / 79 against 98.77 % / 91; with its
  // snap onto free rays 98.83 % / 79 against 98.82 % / 91).
  EXPECT_LT(now.overall.swap, before.overall.swap);
  EXPECT_GE(now.accuracy, before.accuracy);
}

TEST(SkeletonTrackerRealDataTest, KaratesUnseededWristBarEndKeepsItsBar) {
  // CMU 135_02 frames 4000-5199 (7 cameras, rig and corruption draw 13,
  // noisier): RWRA, RFIN and LFWT are not in the seed. RWRA's first point was
  // the hand marker's, 70 mm from RWRB where the calibration kept the bar
  // 150 mm long, and RWRA and RFIN stayed exchanged for 150 frames.
  const fs::path trial_path = fs::path(SKELTRACK_SHARED_DATA_DIR) / kKarate;
  if (!fs::exists(trial_path)) GTEST_SKIP() << "no shared data at " << trial_path;
  const RealCase c =
      MakeRealCase(trial_path, trial_path, 4000, 1200, 7, 13, 13, Noisier());
  ASSERT_FALSE(c.calibration.model.marker_pairs.empty());
  const Evaluation now = TrackAndScore(c, SkeletonTrackerOptions{});
  SkeletonTrackerOptions not_asked;
  not_asked.inventory.first_sighting_slack_mm = 0.0;
  const Evaluation before = TrackAndScore(c, not_asked);
  ShowRuns({"skeleton", "first points not held to calibrated distances"}, {now, before});

  // Measured 98.43 % / 13 swaps (RWRA 91.8 %); 97.30 % / 345 without
  // (RWRA 75.7 %); with the gap fill 98.85 % / 13 and 97.75 % / 359; with its
  // snap onto free rays 98.88 % / 13 and 97.79 % / 380.
  EXPECT_GT(now.accuracy, before.accuracy + 0.007);
  EXPECT_LT(5 * now.overall.swap, before.overall.swap);
  EXPECT_LE(now.overall.ghost, before.overall.ghost);
}

TEST(SkeletonTrackerRealDataTest, KaratesPlacementAcquiresNoReflection) {
  // CMU 135_02 frames 3000-4199, 8 cameras, rig and corruption draw 3: the
  // left wrist bar, placed 40 mm off while no camera saw LWRA, acquired the
  // image of cam_4's reflection that RFRM's passes had explained too often
  // for the mask to take it.
  const fs::path trial_path = fs::path(SKELTRACK_SHARED_DATA_DIR) / kKarate;
  if (!fs::exists(trial_path)) GTEST_SKIP() << "no shared data at " << trial_path;
  const RealCase c = MakeRealCase(trial_path, trial_path, 3000, 1200, 8, 3, 3);
  ASSERT_FALSE(c.calibration.fit_frames.empty());
  const Evaluation now = TrackAndScore(c, SkeletonTrackerOptions{});
  SkeletonTrackerOptions spots_acquired;
  spots_acquired.static_reflections.hold_spots_from_acquisition = false;
  const Evaluation before = TrackAndScore(c, spots_acquired);
  SkeletonTrackerOptions no_acquisition;
  no_acquisition.inventory.ray_acquire_px = 0.0;
  const Evaluation within_gate = TrackAndScore(c, no_acquisition);
  ShowRuns({"skeleton", "spot images acquired", "no image beyond the ray gate"},
           {now, before, within_gate});

  // Measured 98.79 % / 0 swaps / 2 ghost label-frames (RFRM's two frames on
  // that reflection, tests/bench/RESULTS.md), 3 with the spot's image
  // acquired; 98.70 % / 0 / 2 without the acquisition. With the gap fill
  // 98.91 % / 0 / 2, 98.91 % / 0 / 3 and 98.90 % / 0 / 2; with its snap onto
  // free rays 98.91 % / 0 / 2, 98.91 % / 0 / 3 and 98.96 % / 0 / 2: the snap,
  // from the filled positions, takes many of the images the acquisition
  // took, and more of them without it on this take (not on the suites:
  // RESULTS.md). With the rigid-body fill of placed runs 98.97 % / 1 / 2,
  // 98.97 % / 1 / 3 and 98.96 % / 1 / 2: one label-frame filled from donors
  // lands within 15 mm of another marker in all three.
  EXPECT_LT(now.overall.ghost, before.overall.ghost);
  EXPECT_LE(now.overall.ghost, within_gate.overall.ghost);
  EXPECT_GE(now.accuracy, within_gate.accuracy - 0.001);
  EXPECT_LE(now.overall.swap, 1);
}

TEST(SkeletonTrackerRealDataTest, PlugInGaitServeWithTheModelBeatsTheBaseline) {
  // Another marker set and lab: an OptiTrack Plug-in-Gait tennis serve (39
  // markers, 50 Hz, the racket hand moving up to 260 mm a frame). The model
  // from every 2nd of its frames 0-599, a capture of frames 600-1091.
  const fs::path trial_path = fs::path(SKELTRACK_SHARED_DATA_DIR) /
                              "kineticstoolkit/data/kinematics_tennis_serve.c3d";
  if (!fs::exists(trial_path)) GTEST_SKIP() << "no shared data at " << trial_path;
  const RealCase c = MakeRealCase(trial_path, trial_path, 600, 492, 8, 1, 1, {},
                                  {"plugin_gait.toml", 600, true});
  ASSERT_FALSE(c.calibration.fit_frames.empty());
  // The left wrist turns through ~40 deg in those frames: it takes its bar's
  // midpoint (LWRA, LWRB), and the forearms come out nearer alike: 239 and
  // 276 mm, against 209 and 294 by a sphere fit over that arc (39.5 deg).
  const CalibrationModel& model = c.calibration.model;
  const auto wrist =
      std::find_if(model.joints.begin(), model.joints.end(),
                   [](const JointStatistics& j) { return j.joint == "l_wrist"; });
  ASSERT_NE(wrist, model.joints.end());
  EXPECT_EQ(wrist->method, "marker_midpoint") << wrist->note;
  auto bone = [&](const std::string& name) {
    const auto it = std::find(model.bone_names.begin(), model.bone_names.end(), name);
    return it == model.bone_names.end()
               ? 0.0
               : model.bone_lengths_mm[it - model.bone_names.begin()];
  };
  const double left = bone("l_elbow->l_wrist"), right = bone("r_elbow->r_wrist");
  std::cout << "forearms " << left << " " << right << " mm\n";
  EXPECT_GT(left, 0.0);
  EXPECT_LT(std::abs(left - right), 50.0);
  const Evaluation with_skeleton = TrackAndScore(c, SkeletonTrackerOptions{});
  SkeletonTrackerOptions no_acquisition;
  no_acquisition.inventory.ray_acquire_px = 0.0;
  const Evaluation within_gate = TrackAndScore(c, no_acquisition);
  const Evaluation without = BaselineScore(c);
  ShowRuns({"skeleton", "no image beyond the ray gate", "baseline"},
           {with_skeleton, within_gate, without});

  // Measured 95.77 % / 382 swaps with the gap fill's snap onto free rays (94.03 %
  // / 608 without the acquisition); 95.73 % / 381 with the gap fill (95.53 % / 380
  // before it),
  // 93.96 % / 606 without the acquisition (93.65 % / 600 unfilled; the
  // racket hand's markers, placed far off while one camera sees them, take
  // those images), against the baseline's 67.54 % / 546 (89.54 % / 1006 with
  // the shoulders' twist held to its anatomical limits in the tracking fit),
  // far from the CMU and HDM05 takes: the calibration's fit misses its own
  // frames by ~75 mm RMS there (the upper arm's twist on its bounds overhead;
  // no shoulder girdle; tests/bench/RESULTS.md). The ghost's label-frames: 0
  // (the baseline: 3). With the wrist bar's midpoint for the left wrist (the
  // calibration's functional centre over 40 deg of motion had put it short;
  // the CLI's forearms 214 and 272 mm, now 235 and 257): 95.04 % / 223 swaps, 94.92 % /
  // 214 without the acquisition: the racket hand, placed nearer, needs the
  // images beyond the ray gate less.
  EXPECT_GE(with_skeleton.accuracy, within_gate.accuracy);
  EXPECT_GE(with_skeleton.accuracy, 0.935);
  EXPECT_GT(with_skeleton.accuracy, without.accuracy + 0.2);
  EXPECT_LE(with_skeleton.overall.ghost, 2);
}

TEST(SkeletonTrackerRealDataTest, HdmFourCamerasTheFitGivesWayToAPointItKeepsRejecting) {
  // HDM05 bd frames 3000-4199 with four cameras (rig and corruption draw 21,
  // the quality suite's bd_4): two cameras see a marker in 73 % of its
  // frames. The fitted upper arm missed LUPA's right two-camera point by over
  // 45 mm; closest limb took it and the fit dropped it, frame after frame,
  // and the label went onto one camera's ray 25-35 mm off.
  const fs::path trial_path = fs::path(SKELTRACK_SHARED_DATA_DIR) / kTrial;
  if (!fs::exists(trial_path)) GTEST_SKIP() << "no shared data at " << trial_path;
  const RealCase c = MakeRealCase(trial_path, trial_path, 3000, 1200, 4, 21, 21, {},
                                  {"cmu41.toml", 2400, true});
  ASSERT_FALSE(c.calibration.fit_frames.empty());
  const Evaluation now = TrackAndScore(c, SkeletonTrackerOptions{});
  SkeletonTrackerOptions never;
  never.inventory.fit_insist_frames = 0;
  const Evaluation before = TrackAndScore(c, never);
  ShowRuns({"skeleton", "the fit never gives way"}, {now, before});
  // Measured 93.41 % / 250 swaps / 0 ghost label-frames against 91.40 % / 284
  // / 0 (fit_insist_frames 0).
  EXPECT_GT(now.accuracy, before.accuracy + 0.01);
  EXPECT_LE(now.overall.ghost, before.overall.ghost);
}

TEST(SkeletonTrackerRealDataTest, VgaCamerasTightenTheirPixelTolerances) {
  // CMU 85_02 with the model of 85_12 on seven 640 x 480 cameras (rig and
  // corruption draw 4; focal lengths ~400 px against the suites' 700-900):
  // with the pixel tolerances of 1.3 MP cameras, a third camera's image of
  // a neighbour 3-4 px off (~30 mm there) joined two true ones as a
  // "trinocular" point, and hands and hips were exchanged for hundreds of
  // frames.
  const fs::path data = fs::path(SKELTRACK_SHARED_DATA_DIR) / "mocaprecovery_numediart";
  if (!fs::exists(data / "85_12.c3d") || !fs::exists(data / "85_02.c3d"))
    GTEST_SKIP() << "no shared data at " << data;
  RigOptions vga;
  vga.width_px = 640;
  vga.height_px = 480;
  const RealCase c =
      MakeRealCase(data / "85_12.c3d", data / "85_02.c3d", 0, -1, 7, 4, 4, {}, {}, vga);
  ASSERT_FALSE(c.calibration.fit_frames.empty());
  for (const Camera& camera : c.sim.capture.cameras) EXPECT_LT(camera.K(0, 0), 500.0);
  const Evaluation now = TrackAndScore(c, SkeletonTrackerOptions{});
  SkeletonTrackerOptions unscaled;
  unscaled.controller.reconstruction.tolerance_focal_px = 0.0;
  const Evaluation before = TrackAndScore(c, unscaled);
  ShowRuns({"skeleton", "tolerances unscaled"}, {now, before});
  // Measured 98.67 % / 50 swap label-frames against 94.51 % / 1091.
  EXPECT_GT(now.accuracy, before.accuracy + 0.02);
  EXPECT_LT(now.overall.swap, before.overall.swap);
  EXPECT_GT(now.accuracy, 0.97);
}

TEST(SkeletonTrackerRealDataTest, HdmShinyFloorsMirrorImagesTakeNoLabel) {
  // HDM05 mm frames 2600-3799 (walking and squatting) with the model of its
  // frames 0-2399, 8 cameras, over a shiny floor: 70 % of the markers within
  // 300 mm of it show their mirror image to each camera above it. Without
  // the floor the toes' and metatarsals' labels went onto their mirror
  // images, which triangulate as well as they do, for hundreds of frames.
  const fs::path trial_path = fs::path(SKELTRACK_SHARED_DATA_DIR) / kHdmSquat;
  if (!fs::exists(trial_path)) GTEST_SKIP() << "no shared data at " << trial_path;
  SimulatorOptions shiny;
  shiny.floor_reflections = 0.7;
  const RealCase c = MakeRealCase(trial_path, trial_path, 2600, 1200, 8, 1, 1, shiny);
  ASSERT_FALSE(c.calibration.fit_frames.empty());
  SkeletonTracker tracker(c.sim.capture, DefaultSkeleton(), c.calibration.model, {});
  const TrackResult result = tracker.Run(c.sim.seed);
  const Evaluation now =
      Evaluate(result, c.sim.truth_markers, &c.sim.truth_centroids, &c.sim.capture, {});
  EXPECT_GE(tracker.report().floor_frame, 0);
  EXPECT_LT(tracker.report().floor_frame, 100);
  EXPECT_NEAR(tracker.report().floor_height_mm, 0.0, 3.0);
  SkeletonTrackerOptions no_floor;
  no_floor.controller.reconstruction.floor_margin_mm = 0.0;
  const Evaluation before = TrackAndScore(c, no_floor);
  ShowRuns({"skeleton", "no floor"}, {now, before});
  // Measured 98.99 % / 6 swap / 199 ghost label-frames against 97.65 % / 0 /
  // 1014 without the floor.
  EXPECT_LT(4 * now.overall.ghost, before.overall.ghost);
  EXPECT_GT(now.accuracy, before.accuracy + 0.005);
}

TEST(SkeletonTrackerRealDataTest, ARigBumpedSinceCalibrationIsRefinedFromItsMarkers) {
  // CMU 135_02 frames 3000-4199 on 6 cameras, the calibration handed out
  // with the capture off from the rig that filmed it (each camera turned by
  // up to 0.15 degrees, moved by up to 3 mm: `simulate --calibration-error
  // 0.15 --calibration-error-mm 3`), its images 1-3 px off the points the
  // others make: the pixel tolerances lose matches and let wrong ones in.
  const fs::path trial_path = fs::path(SKELTRACK_SHARED_DATA_DIR) / kKarate;
  if (!fs::exists(trial_path)) GTEST_SKIP() << "no shared data at " << trial_path;
  SimulatorOptions bumped;
  bumped.calibration_error_deg = 0.15;
  bumped.calibration_error_mm = 3.0;
  RealCase c = MakeRealCase(trial_path, trial_path, 3000, 1200, 6, 1, 1, bumped);
  ASSERT_FALSE(c.calibration.fit_frames.empty());
  const Evaluation before = TrackAndScore(c, {});
  const CameraRefinement refinement = RefineCaptureCameras({}, &c.sim.capture);
  ASSERT_TRUE(refinement.applied);
  double worst_before = 0.0;
  for (size_t k = 0; k < refinement.before_px.size(); ++k) {
    worst_before = std::max(worst_before, refinement.before_px[k]);
    EXPECT_LT(refinement.after_px[k], 0.6) << k;
  }
  EXPECT_GT(worst_before, 1.5);
  const Evaluation after = TrackAndScore(c, {});
  ShowRuns({"refined", "as calibrated"}, {after, before});
  // Measured 97.49 % / 53 swap label-frames against 94.95 % / 758 as
  // calibrated (97.18 % / 108 on the exact calibration).
  EXPECT_GT(after.accuracy, before.accuracy + 0.015);
  EXPECT_GE(after.accuracy, 0.968);
  EXPECT_LT(2 * after.overall.swap, before.overall.swap);
}

TEST(SkeletonTrackerRealDataTest, KaratesPlacedRunsMeetTheirMeasuredFrames) {
  // CMU 135_02 frames 3000-4199, 6 cameras, rig and corruption draw 2: the
  // left hand's markers are placed by the fitted skeleton for runs of up to
  // a hundred frames, 20-80 mm off, between frames that measured them.
  const fs::path trial_path = fs::path(SKELTRACK_SHARED_DATA_DIR) / kKarate;
  if (!fs::exists(trial_path)) GTEST_SKIP() << "no shared data at " << trial_path;
  const RealCase c = MakeRealCase(trial_path, trial_path, 3000, 1200, 6, 2, 2);
  ASSERT_FALSE(c.calibration.fit_frames.empty());
  const Evaluation now = TrackAndScore(c, SkeletonTrackerOptions{});
  SkeletonTrackerOptions no_rigid;
  no_rigid.gap_fill.rigid_max_frames = 0;
  const Evaluation placement_motion = TrackAndScore(c, no_rigid);
  SkeletonTrackerOptions no_interpolation = no_rigid;
  no_interpolation.gap_fill.max_interpolated_frames = 0;
  const Evaluation corrected_only = TrackAndScore(c, no_interpolation);
  SkeletonTrackerOptions no_snap;
  no_snap.gap_fill.ray_snap_gate_mm = 0.0;
  const Evaluation filled_only = TrackAndScore(c, no_snap);
  SkeletonTrackerOptions unfilled;
  unfilled.gap_fill.enabled = false;
  const Evaluation placed = TrackAndScore(c, unfilled);
  ShowRuns({"skeleton", "no rigid-body fill", "no rigid fill, no interpolation",
            "filled, not snapped", "placed runs not filled"},
           {now, placement_motion, corrected_only, filled_only, placed});

  const auto from = [](const Evaluation& e, MarkerSource source) {
    return e.by_source[static_cast<int>(source)];
  };
  const auto predicted = [&](const Evaluation& e) {
    return from(e, MarkerSource::kPredicted);
  };
  const auto monocular = [&](const Evaluation& e) {
    return from(e, MarkerSource::kMonocular);
  };
  std::cout << fmt::format(
      "placed label-frames within 15 mm: {} of {} filled, {} of {} not; monocular: {} of "
      "{} snapped, {} of {} not\n",
      predicted(filled_only).correct, predicted(filled_only).Scored(),
      predicted(placed).correct, predicted(placed).Scored(), monocular(now).correct,
      monocular(now).Scored(), monocular(filled_only).correct,
      monocular(filled_only).Scored());
  // Measured 97.03 % / 4 swaps; without the rigid-body fill (filled and
  // snapped) 96.95 % / 2, 96.92 % with no run interpolated either; not
  // snapped 97.00 % / 2, 528 of the 1,236 placed label-frames within 15 mm
  // (476 without the rigid-body fill); 96.39 % / 2 and 224 placed within
  // 15 mm unfilled (tests/bench/RESULTS.md).
  EXPECT_GT(filled_only.accuracy, placed.accuracy + 0.004);
  EXPECT_GT(predicted(filled_only).correct, predicted(placed).correct * 18 / 10);
  EXPECT_GT(now.accuracy, filled_only.accuracy);
  EXPECT_GT(monocular(now).correct, monocular(filled_only).correct);
  EXPECT_GT(now.accuracy, placement_motion.accuracy);
  EXPECT_GE(placement_motion.accuracy, corrected_only.accuracy);
  EXPECT_LE(now.overall.swap, placed.overall.swap + 5);
  EXPECT_EQ(now.overall.ghost, 0);
}

}  // namespace
}  // namespace skeltrack
