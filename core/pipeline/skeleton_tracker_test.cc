#include "core/pipeline/skeleton_tracker.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/evaluation/evaluation.h"
#include "core/pipeline/skeleton_tracker_test_scene.h"
#include "core/util/atomic_file.h"

namespace skeltrack {
namespace {

// The procedural subject calibrated on its calibration motion, tracking a
// simulated karate capture (default corruption, 8 cameras).
class SkeletonTrackerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new testing::TrackingScene(testing::MakeTrackingScene(8, 4.0));
  }
  static void TearDownTestSuite() { delete scene_; }

  static Evaluation Score(const TrackResult& result) {
    return Evaluate(result, scene_->truth_markers, &scene_->truth_centroids,
                    &scene_->capture, EvaluationOptions{});
  }

  static testing::TrackingScene* scene_;
};

testing::TrackingScene* SkeletonTrackerTest::scene_ = nullptr;

// The scene's capture and truth centroids with `label`'s images in frames
// first..last kept in the first `cameras` cameras that see it (in the rows'
// order) and dropped from the others. `seen_by[f]`: the cameras kept in
// frame f. Returns the rows kept.
int KeepCameras(const testing::TrackingScene& scene, const std::string& label, int first,
                int last, size_t cameras, Capture* capture, TruthCentroids* truth,
                std::vector<std::vector<int>>* seen_by) {
  *capture = scene.capture;
  truth->camera_names = scene.truth_centroids.camera_names;
  truth->rows.clear();
  // Rows of one (frame, camera) are that camera's centroid list, in order.
  for (auto& frame : capture->frames)
    for (CameraCentroids& centroids : frame) centroids.clear();
  seen_by->assign(capture->NumFrames(), {});
  int kept = 0;
  for (const TruthCentroid& row : scene.truth_centroids.rows) {
    const int camera = capture->CameraIndex(truth->camera_names[row.camera]);
    if (camera < 0) continue;
    if (row.label == label && row.frame >= first && row.frame <= last) {
      std::vector<int>& in = (*seen_by)[row.frame];
      if (in.size() >= cameras && std::find(in.begin(), in.end(), camera) == in.end())
        continue;
      if (std::find(in.begin(), in.end(), camera) == in.end()) in.push_back(camera);
      ++kept;
    }
    capture->frames[row.frame][camera].push_back(row.position_px);
    truth->rows.push_back(row);
  }
  return kept;
}

TEST_F(SkeletonTrackerTest, BeatsTheBaselineOnASimulatedCapture) {
  const Capture& capture = scene_->capture;
  SkeletonTracker tracker(capture, DefaultSkeleton(), scene_->model,
                          SkeletonTrackerOptions{});
  tracker.SetTruthCentroids(scene_->truth_centroids);
  const TrackResult with_skeleton = tracker.Run(scene_->seed);
  ASSERT_EQ(with_skeleton.num_frames, capture.NumFrames());

  TrackController baseline(capture, tracker.labels(), TrackControllerOptions{});
  const TrackResult without = baseline.Run(scene_->seed);

  const Evaluation skeleton_score = Score(with_skeleton);
  const Evaluation baseline_score = Score(without);
  RecordProperty("skeleton_accuracy", std::to_string(skeleton_score.accuracy));
  RecordProperty("baseline_accuracy", std::to_string(baseline_score.accuracy));
  std::cout << "skeleton:\n"
            << FormatEvaluationTable(skeleton_score) << "baseline:\n"
            << FormatEvaluationTable(baseline_score);
  EXPECT_GT(skeleton_score.accuracy, baseline_score.accuracy);
  // 99.87 % measured (Herda et al.'s bar is every marker right; the rest is
  // mostly the unseeded LFIN, which a wrong point drags off for ~20 frames).
  EXPECT_GE(skeleton_score.accuracy, 0.995);
  EXPECT_EQ(skeleton_score.overall.ghost, 0);
  EXPECT_EQ(skeleton_score.overall.swap, 0);
  EXPECT_LT(skeleton_score.overall.missing, baseline_score.overall.missing);

  // Every label of every frame has a position once the skeleton was fitted.
  const SkeletonTrackStats& stats = tracker.stats();
  ASSERT_EQ(stats.fitted.size(), static_cast<size_t>(capture.NumFrames()));
  EXPECT_EQ(stats.fitted[0], 1);
  int missing_after_fit = 0;
  for (int f = 1; f < with_skeleton.num_frames; ++f) {
    for (int l = 0; l < with_skeleton.NumLabels(); ++l) {
      if (with_skeleton.At(f, l).source == MarkerSource::kMissing) ++missing_after_fit;
    }
  }
  EXPECT_EQ(missing_after_fit, 0);
  // The visibility tests ran and the stereo matches were scored (Fig. 7, 8).
  EXPECT_GT(stats.visibility.points_tested, 0);
  EXPECT_TRUE(stats.stereo_scored);
  EXPECT_GT(stats.with_tests.points, 0);
  EXPECT_GE(double(stats.with_tests.correct) / stats.with_tests.points,
            double(stats.without_tests.correct) / stats.without_tests.points);
  // The room's static reflections (the simulator's default three) were
  // learned and held, and no marker's image with them.
  EXPECT_GT(stats.reflections.images_held, 0);
  EXPECT_EQ(stats.reflections.marker_images_held, 0);
  // The fitted skeleton follows the markers.
  double rms_sum = 0.0;
  int fits = 0;
  for (size_t f = 0; f < stats.fitted.size(); ++f) {
    if (!stats.fitted[f]) continue;
    rms_sum += stats.fit_rms_mm[f];
    ++fits;
  }
  ASSERT_GT(fits, capture.NumFrames() / 2);
  EXPECT_LT(rms_sum / fits, 5.0);

  // report.json has the skeleton section.
  const std::filesystem::path dir =
      std::filesystem::path(SKELTRACK_TEST_TMP_DIR) / "skeleton_tracker";
  std::filesystem::create_directories(dir);
  WriteSkeletonTrackReportJson(dir / "report.json", tracker.report(), stats,
                               tracker.labels());
  const nlohmann::json report =
      nlohmann::json::parse(ReadFileToString(dir / "report.json"));
  EXPECT_EQ(report["mode"], "skeleton");
  EXPECT_EQ(report["skeleton"]["dofs"].size(), static_cast<size_t>(capture.NumFrames()));
  EXPECT_TRUE(report["skeleton"].contains("stereo_matches"));
  EXPECT_EQ(report["skeleton"]["static_reflections"]["images_held"],
            stats.reflections.images_held);
  // The placed runs were filled, each filled point flagged, and counted.
  int64_t flagged_filled = 0;
  for (uint32_t flags : stats.flags) flagged_filled += (flags & kFlagGapFilled) != 0;
  EXPECT_GT(stats.gap_fill.frames_filled, 0);
  EXPECT_EQ(flagged_filled, stats.gap_fill.frames_filled);
  EXPECT_EQ(report["skeleton"]["gap_fill"]["frames_filled"],
            stats.gap_fill.frames_filled);
  EXPECT_EQ(report["skeleton"]["gap_fill"]["runs_interpolated"],
            stats.gap_fill.runs_interpolated);
  EXPECT_EQ(report["skeleton"]["gap_fill"]["runs_rigid"], stats.gap_fill.runs_rigid);
  // Snapped onto a free image's ray: flagged, counted, monocular with a camera.
  int64_t flagged_snapped = 0;
  for (size_t at = 0; at < stats.flags.size(); ++at) {
    if ((stats.flags[at] & kFlagRaySnapped) == 0) continue;
    ++flagged_snapped;
    EXPECT_EQ(with_skeleton.points[at].source, MarkerSource::kMonocular);
    EXPECT_GE(with_skeleton.points[at].cameras.size(), 1u);
  }
  EXPECT_GT(stats.gap_fill.frames_snapped, 0);
  EXPECT_EQ(flagged_snapped, stats.gap_fill.frames_snapped);
  EXPECT_EQ(report["skeleton"]["gap_fill"]["frames_snapped"],
            stats.gap_fill.frames_snapped);
}

TEST_F(SkeletonTrackerTest, DiscoversAMarkerNoSeedLabelledAndCalibrationNeverSaw) {
  // LFIN is hidden in frame 0 (not in the seed); here calibration never
  // measured it either: the model knows only its joint.
  CalibrationModel model = scene_->model;
  const int lfin = model.marker_model.Find("LFIN");
  ASSERT_GE(lfin, 0);
  for (const SeedMarker& s : scene_->seed) ASSERT_NE(s.label, "LFIN");
  MarkerAttachment& attachment = model.marker_model.markers[lfin];
  const double calibrated_mm = attachment.distance_to_joint_mm;
  attachment.has_distance = false;
  attachment.has_offset = false;
  attachment.distance_to_joint_mm = 0.0;

  auto lfin_score = [&](const TrackResult& result) {
    const Evaluation score = Score(result);
    EXPECT_EQ(score.overall.ghost, 0);
    EXPECT_EQ(score.overall.swap, 0);
    for (const LabelEvaluation& label : score.labels) {
      if (label.label == "LFIN") return label;
    }
    ADD_FAILURE() << "no LFIN in the result";
    return LabelEvaluation{};
  };
  SkeletonTracker tracker(scene_->capture, DefaultSkeleton(), model,
                          SkeletonTrackerOptions{});
  const LabelEvaluation found = lfin_score(tracker.Run(scene_->seed));
  EXPECT_EQ(tracker.report().Total("discovered"), 1);
  // Recorded and flagged for review; its sphere is the calibrated one's.
  const SkeletonTrackStats& stats = tracker.stats();
  ASSERT_EQ(stats.discovered.size(), 1u);
  EXPECT_EQ(stats.discovered[0].label, lfin);
  EXPECT_NEAR(stats.discovered[0].distance_mm, calibrated_mm, 3.0);
  const int frame = stats.discovered[0].frame;
  ASSERT_GE(frame, DiscoveryOptions{}.min_frames - 1);
  EXPECT_TRUE(stats.flags[static_cast<size_t>(frame) * stats.num_labels + lfin] &
              kFlagDiscovered);
  // Its run before the discovery is labelled after the fact (flagged too).
  const int first = stats.discovered[0].first_frame;
  EXPECT_LE(first, frame - (DiscoveryOptions{}.min_frames - 1));
  EXPECT_TRUE(stats.flags[static_cast<size_t>(first) * stats.num_labels + lfin] &
              kFlagDiscovered);
  // Found once it kept its distance for 20 frames (frame 127 of 400), its
  // run labelled from frame 72 on, then kept, never on a wrong point.
  EXPECT_EQ(found.counts.wrong + found.counts.swap + found.counts.ghost, 0);
  EXPECT_GE(found.accuracy, 0.80);
  EXPECT_LE(found.counts.missing, 80);
  // Without discovery it stays missing.
  SkeletonTrackerOptions off;
  off.discovery.enabled = false;
  SkeletonTracker without(scene_->capture, DefaultSkeleton(), model, off);
  const LabelEvaluation lost = lfin_score(without.Run(scene_->seed));
  EXPECT_EQ(without.report().Total("discovered"), 0);
  EXPECT_EQ(lost.counts.correct, 0);
  RecordProperty("lfin_accuracy", std::to_string(found.accuracy));
  RecordProperty("lfin_calibrated_distance_mm", std::to_string(calibrated_mm));
}

// A marker only one camera sees for a second (its other images dropped from
// the capture) is placed on that camera's ray at the depth of the fitted
// skeleton's local offset. Its joint sphere is made 12 mm too large, as a
// sphere calibrated on another motion is a few mm off (real trials: the
// monocular ray/sphere points of HDM05 bd's RFIN were 16-33 mm off where the
// skeleton placed it within 3 mm): the sphere's depth is then worse.
TEST_F(SkeletonTrackerTest, AMarkerOneCameraSeesIsPlacedOnItsRay) {
  const std::string target = "RWRA";
  constexpr int kFirst = 150;
  constexpr int kLast = 249;
  Capture capture = scene_->capture;
  TruthCentroids truth;
  std::vector<std::vector<int>> seen_by;
  const int kept_rows =
      KeepCameras(*scene_, target, kFirst, kLast, 1, &capture, &truth, &seen_by);
  std::vector<int> seen_in(capture.NumFrames(), -1);
  for (int f = 0; f < capture.NumFrames(); ++f)
    if (!seen_by[f].empty()) seen_in[f] = seen_by[f][0];
  ASSERT_GE(kept_rows, 90);  // seen by one camera in (nearly) every frame
  CalibrationModel model = scene_->model;
  const int attachment = model.marker_model.Find(target);
  ASSERT_GE(attachment, 0);
  ASSERT_TRUE(model.marker_model.markers[attachment].has_offset);
  model.marker_model.markers[attachment].distance_to_joint_mm += 12.0;

  const int label = scene_->truth_markers.Find(target);
  ASSERT_GE(label, 0);
  struct Placement {
    int within_15_mm = 0;
    int on_ray = 0;
    double mean_error_mm = 0.0;
  };
  auto run = [&](bool ray_placement, bool fit_rays = false) {
    SkeletonTrackerOptions options;
    options.inventory.ray_placement = ray_placement;
    options.fit_monocular_rays = fit_rays;
    SkeletonTracker tracker(capture, DefaultSkeleton(), model, options);
    tracker.SetTruthCentroids(truth);
    const TrackResult result = tracker.Run(scene_->seed);
    const int l = result.FindLabel(target);
    EXPECT_GE(l, 0);
    Placement p;
    int frames = 0;
    for (int f = kFirst; f <= kLast; ++f) {
      if (seen_in[f] < 0 || !scene_->truth_markers.Valid(f, label)) continue;
      const LabelledPoint& point = result.At(f, l);
      const double error =
          (point.position_mm - scene_->truth_markers.Position(f, label)).norm();
      p.within_15_mm += error <= 15.0;
      p.on_ray += point.source == MarkerSource::kMonocular && point.cameras.size() == 1 &&
                  point.cameras[0] == seen_in[f];
      p.mean_error_mm += error;
      ++frames;
    }
    p.mean_error_mm /= std::max(frames, 1);
    EXPECT_EQ(Score(result).overall.swap, 0);
    EXPECT_EQ(tracker.stats().inventory.ray_placed > 0, ray_placement);
    return p;
  };
  const Placement on = run(true);
  const Placement off = run(false);
  RecordProperty("on_ray_mean_error_mm", std::to_string(on.mean_error_mm));
  RecordProperty("sphere_mean_error_mm", std::to_string(off.mean_error_mm));
  std::cout << target << " seen by one camera: on its ray " << on.on_ray << " frames, "
            << on.within_15_mm << " within 15 mm, mean " << on.mean_error_mm
            << " mm; on its sphere: " << off.on_ray << " frames, " << off.within_15_mm
            << " within 15 mm, mean " << off.mean_error_mm << " mm\n";
  EXPECT_GE(on.on_ray, kept_rows * 9 / 10);
  EXPECT_GE(on.within_15_mm, kept_rows * 98 / 100);
  EXPECT_LT(on.mean_error_mm, 5.0);
  EXPECT_LT(on.mean_error_mm, 0.7 * off.mean_error_mm);
  // The monocular markers' rays in the skeleton fit (off by default) place
  // it as well.
  const Placement fitted_to_rays = run(true, true);
  EXPECT_GE(fitted_to_rays.within_15_mm, kept_rows * 98 / 100);
  EXPECT_LT(fitted_to_rays.mean_error_mm, 5.0);
}

// As above, and in every frame a ghost in another camera lies on the
// epipolar line of the marker's only image, 60 mm deeper along its ray: the
// two-camera point they make holds the marker's image, and no label takes
// that point. The placed marker's ray takes the image all the same.
TEST_F(SkeletonTrackerTest, AMarkerOneCameraSeesTakesItsImageFromAGhostPair) {
  const std::string target = "RWRA";
  constexpr int kFirst = 150;
  constexpr int kLast = 249;
  constexpr double kGhostDepthMm = 60.0;
  Capture kept;
  TruthCentroids kept_truth;
  std::vector<std::vector<int>> seen_by;
  ASSERT_GE(KeepCameras(*scene_, target, kFirst, kLast, 1, &kept, &kept_truth, &seen_by),
            90);
  const int label = scene_->truth_markers.Find(target);
  ASSERT_GE(label, 0);
  // The ghost of frame f: camera and pixel, in the camera seeing most
  // across the marker's ray.
  std::vector<std::pair<int, Eigen::Vector2d>> ghost(
      kept.NumFrames(), std::make_pair(-1, Eigen::Vector2d(Eigen::Vector2d::Zero())));
  for (int f = kFirst; f <= kLast; ++f) {
    if (seen_by[f].size() != 1 || !scene_->truth_markers.Valid(f, label)) continue;
    const Camera& seeing = kept.cameras[seen_by[f][0]];
    const Eigen::Vector3d marker = scene_->truth_markers.Position(f, label);
    const Eigen::Vector3d sight = (marker - seeing.CenterInWorld()).normalized();
    const Eigen::Vector3d deeper = marker + kGhostDepthMm * sight;
    double best = 0.0;
    for (int c = 0; c < kept.NumCameras(); ++c) {
      if (c == seen_by[f][0]) continue;
      const std::optional<Eigen::Vector2d> pixel = kept.cameras[c].Project(deeper);
      if (!pixel || !kept.cameras[c].InImage(*pixel)) continue;
      const double across =
          sight.cross((deeper - kept.cameras[c].CenterInWorld()).normalized()).norm();
      if (across > best) {
        best = across;
        ghost[f] = {c, *pixel};
      }
    }
  }
  Capture capture = kept;
  TruthCentroids truth;
  truth.camera_names = kept_truth.camera_names;
  int ghosts = 0;
  for (size_t r = 0; r < kept_truth.rows.size(); ++r) {
    const TruthCentroid& row = kept_truth.rows[r];
    truth.rows.push_back(row);
    const bool group_ends = r + 1 == kept_truth.rows.size() ||
                            kept_truth.rows[r + 1].frame != row.frame ||
                            kept_truth.rows[r + 1].camera != row.camera;
    const int camera = capture.CameraIndex(truth.camera_names[row.camera]);
    if (!group_ends || ghost[row.frame].first != camera) continue;
    capture.frames[row.frame][camera].push_back(ghost[row.frame].second);
    truth.rows.push_back({row.frame, row.camera, ghost[row.frame].second, "ghost"});
    ++ghosts;
  }
  ASSERT_GE(ghosts, 90);
  // The tracker's own ray placement, frame by frame: the snap after the
  // take (GapFillOptions) off, which finds the image too (below).
  auto run = [&](bool takes_unclaimed, bool snap = false) {
    SkeletonTrackerOptions options;
    options.inventory.ray_takes_unclaimed_pairs = takes_unclaimed;
    if (!snap) options.gap_fill.ray_snap_gate_mm = 0.0;
    SkeletonTracker tracker(capture, DefaultSkeleton(), scene_->model, options);
    tracker.SetTruthCentroids(truth);
    const TrackResult result = tracker.Run(scene_->seed);
    const int l = result.FindLabel(target);
    EXPECT_GE(l, 0);
    int on_ray = 0, within_15_mm = 0;
    for (int f = kFirst; f <= kLast; ++f) {
      if (seen_by[f].size() != 1 || !scene_->truth_markers.Valid(f, label)) continue;
      const LabelledPoint& point = result.At(f, l);
      on_ray += point.source == MarkerSource::kMonocular && point.cameras.size() == 1 &&
                point.cameras[0] == seen_by[f][0];
      within_15_mm +=
          (point.position_mm - scene_->truth_markers.Position(f, label)).norm() <= 15.0;
    }
    std::cout << target << " with a ghost pairing its image, unclaimed pairs "
              << (takes_unclaimed ? "taken" : "kept") << (snap ? ", snapped" : "")
              << ": on its ray " << on_ray << " frames, within 15 mm " << within_15_mm
              << "\n";
    return std::make_pair(on_ray, within_15_mm);
  };
  const auto [on_ray, within] = run(true);
  const auto [kept_on_ray, kept_within] = run(false);
  EXPECT_GE(on_ray, ghosts * 9 / 10);
  EXPECT_GE(within, ghosts * 95 / 100);
  EXPECT_LT(kept_on_ray, on_ray / 2);
  // Kept, the pair's image is free for the snap onto rays after the take.
  const auto [snapped_on_ray, snapped_within] = run(false, true);
  EXPECT_GE(snapped_on_ray, ghosts * 9 / 10);
  EXPECT_GE(snapped_within, ghosts * 95 / 100);
}

// A marker hidden for half a second, then seen by two cameras only, is
// found again on binocular points, though the frame's points (ghosts and
// static reflections among them) outnumber the markers: the paper's rule
// alone skips the binocular pass, and 3-D tracking has nothing to follow.
TEST_F(SkeletonTrackerTest, TheBinocularPassRunsWhileAMarkerIsLost) {
  const std::string target = "LSHO";
  constexpr int kHidden = 150;
  constexpr int kFirst = 200;
  constexpr int kLast = 259;
  Capture hidden_capture;
  TruthCentroids hidden_truth;
  std::vector<std::vector<int>> unused;
  KeepCameras(*scene_, target, kHidden, kFirst - 1, 0, &hidden_capture, &hidden_truth,
              &unused);
  testing::TrackingScene hidden = *scene_;
  hidden.capture = hidden_capture;
  hidden.truth_centroids = hidden_truth;
  Capture capture;
  TruthCentroids truth;
  std::vector<std::vector<int>> seen_by;
  KeepCameras(hidden, target, kFirst, kLast, 2, &capture, &truth, &seen_by);
  int two_camera_frames = 0;
  for (int f = kFirst; f <= kLast; ++f) two_camera_frames += seen_by[f].size() == 2;
  ASSERT_GE(two_camera_frames, 50);
  const int label = scene_->truth_markers.Find(target);
  ASSERT_GE(label, 0);
  auto run = [&](bool for_missing, int* on_two_cameras, int* binocular_points) {
    SkeletonTrackerOptions options;
    options.binocular_for_missing = for_missing;
    SkeletonTracker tracker(capture, DefaultSkeleton(), scene_->model, options);
    tracker.SetTruthCentroids(truth);
    const TrackResult result = tracker.Run(scene_->seed);
    *binocular_points = tracker.report().Total("binocular");
    const int l = result.FindLabel(target);
    *on_two_cameras = 0;
    int within = 0;
    for (int f = kFirst; f <= kLast; ++f) {
      if (seen_by[f].size() != 2 || !scene_->truth_markers.Valid(f, label)) continue;
      const LabelledPoint& point = result.At(f, l);
      within +=
          (point.position_mm - scene_->truth_markers.Position(f, label)).norm() <= 15.0;
      // A stereo point of the two cameras (binocular, or tracked onto one).
      *on_two_cameras +=
          point.cameras.size() == 2 && point.source != MarkerSource::kMonocular;
    }
    const Evaluation score = Score(result);
    EXPECT_EQ(score.overall.swap, 0);
    EXPECT_EQ(score.overall.ghost, 0);
    return within;
  };
  int stereo_on = 0, stereo_off = 0, pass_on = 0, pass_off = 0;
  const int within_on = run(true, &stereo_on, &pass_on);
  const int within_off = run(false, &stereo_off, &pass_off);
  std::cout << target << " seen by two cameras in " << two_camera_frames
            << " frames after " << kFirst - kHidden
            << " hidden: on a two-camera point in " << stereo_on << " (" << within_on
            << " within 15 mm), " << pass_on
            << " binocular points in the run; with the paper's rule only " << stereo_off
            << " (" << within_off << "), " << pass_off << "\n";
  EXPECT_GE(stereo_on, two_camera_frames * 9 / 10);
  EXPECT_GE(within_on, two_camera_frames * 98 / 100);
  EXPECT_GE(within_on, within_off);
  // The binocular pass ran in the frames the paper's rule skips (here the
  // prediction of the procedural subject's exact model finds LSHO's
  // two-camera point either way; in HDM05 bd's it had drifted 40-60 mm).
  EXPECT_GT(pass_on, pass_off);
}

TEST_F(SkeletonTrackerTest, StopFlagEndsTheRunEarly) {
  SkeletonTracker tracker(scene_->capture, DefaultSkeleton(), scene_->model,
                          SkeletonTrackerOptions{});
  std::atomic<bool> stop{false};
  const TrackResult result = tracker.Run(
      scene_->seed,
      [&stop](int done, int) {
        if (done == 20) stop.store(true);
      },
      &stop);
  EXPECT_EQ(result.num_frames, 20);
  EXPECT_TRUE(tracker.report().stopped);
  EXPECT_EQ(tracker.stats().dofs.size(), 20u);
}

}  // namespace
}  // namespace skeltrack
