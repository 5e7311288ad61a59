#include "core/evaluation/evaluation.h"

#include <gtest/gtest.h>

#include "core/simulation/motion_generator.h"
#include "core/simulation/procedural_subject.h"
#include "core/simulation/rig.h"
#include "core/simulation/simulator.h"

namespace skeltrack {
namespace {

// A short procedural capture with static ghosts seen by every camera.
struct Fixture {
  ProceduralSubject subject;
  SubjectMotion motion;
  Simulation sim;
};

Fixture MakeFixture() {
  Fixture fx;
  fx.subject = MakeDefaultSubject(SubjectOptions{});
  MotionOptions mo;
  mo.duration_s = 1.0;
  fx.motion = AnimateSubject(fx.subject,
                             GenerateMotion(fx.subject, MotionKind::kWalk, mo), 100.0);
  // A gap: LTOE has no truth in frames 10..14.
  const int ltoe = fx.motion.markers.Find("LTOE");
  for (int f = 10; f < 15; ++f)
    fx.motion.markers.valid[fx.motion.markers.Index(f, ltoe)] = 0;
  RigOptions rig;
  const std::vector<Camera> cameras =
      GenerateRig(ComputeMotionVolume(fx.motion.markers, Eigen::Vector3d::UnitZ()), rig);
  SimulatorOptions options;
  options.centroid_noise_px = 0.0;
  options.random_ghosts_per_frame = 0.0;
  options.static_ghosts = 2;
  options.static_ghost_visibility = 1.0;
  options.static_ghost_flicker = 0.0;
  fx.sim = Simulate(fx.motion.markers, fx.subject.ToMarkerSet(), cameras, options,
                    &fx.motion.joints);
  return fx;
}

// The truth itself as a track result, with the centroids each marker made.
TrackResult ResultFromTruth(const Simulation& sim) {
  const MarkerTrajectories& truth = sim.truth_markers;
  TrackResult result;
  result.labels = truth.labels;
  for (const Camera& c : sim.capture.cameras) result.camera_names.push_back(c.name);
  result.Resize(truth.num_frames);
  for (int f = 0; f < truth.num_frames; ++f) {
    for (int m = 0; m < truth.NumMarkers(); ++m) {
      if (!truth.Valid(f, m)) continue;
      LabelledPoint& p = result.At(f, m);
      p.position_mm = truth.Position(f, m);
      p.source = MarkerSource::kTrinocular;
      p.residual_px = 0.0;
    }
  }
  std::map<std::pair<int, int>, int> next;
  for (const TruthCentroid& row : sim.truth_centroids.rows) {
    const int k = next[{row.frame, row.camera}]++;
    const int m = truth.Find(row.label);
    if (m >= 0) result.At(row.frame, m).centroids.push_back({row.camera, k});
  }
  return result;
}

TEST(Evaluation, TruthItselfScoresOneHundredPercent) {
  const Fixture fx = MakeFixture();
  const TrackResult result = ResultFromTruth(fx.sim);
  const Evaluation e = Evaluate(result, fx.sim.truth_markers, &fx.sim.truth_centroids,
                                &fx.sim.capture, EvaluationOptions{});
  EXPECT_DOUBLE_EQ(e.accuracy, 1.0);
  EXPECT_EQ(e.overall.correct, 100 * 41 - 5);
  EXPECT_EQ(e.overall.absent, 5);
  EXPECT_EQ(e.overall.missing + e.overall.wrong + e.overall.swap + e.overall.ghost, 0);
  EXPECT_EQ(e.by_source[static_cast<size_t>(MarkerSource::kTrinocular)].correct,
            100 * 41 - 5);
  for (const LabelEvaluation& l : e.labels) EXPECT_EQ(l.unbroken_frames, 100) << l.label;
  ASSERT_EQ(e.unbroken_curve.size(), 100u);
  EXPECT_DOUBLE_EQ(e.unbroken_curve.back(), 1.0);
  EXPECT_DOUBLE_EQ(e.mean_unbroken_fraction, 1.0);
  ASSERT_TRUE(e.stereo.has_value());
  EXPECT_GT(e.stereo->points, 3000);
  // Merged blobs are the only inconsistent matches truth itself can make.
  EXPECT_EQ(e.stereo->consistent + e.stereo->with_merged, e.stereo->points);
  EXPECT_EQ(e.stereo->right_marker, e.stereo->consistent);
  EXPECT_EQ(e.stereo->mixed, 0);
  EXPECT_TRUE(e.truth_labels_not_in_result.empty());
  const nlohmann::json json = ToJson(e);
  EXPECT_DOUBLE_EQ(json["accuracy"].get<double>(), 1.0);
  EXPECT_NE(FormatEvaluationTable(e).find("100.00%"), std::string::npos);
}

TEST(Evaluation, ComparisonTableShowsEachRunPerLabelAndInTotal) {
  Evaluation a;
  a.labels = {{"LFHD", true, {}, 0, 0.0}, {"RFHD", true, {}, 0, 0.0}};
  a.labels[0].counts.correct = 90;
  a.labels[0].counts.swap = 10;
  a.labels[1].counts.correct = 100;
  a.overall.correct = 190;
  a.overall.swap = 10;
  a.mean_unbroken_fraction = 0.5;
  Evaluation b;
  b.labels = {{"RFHD", true, {}, 0, 0.0}, {"C7", true, {}, 0, 0.0}};
  b.labels[0].counts.correct = 50;
  b.labels[0].counts.missing = 50;
  b.labels[1].counts.ghost = 4;
  b.labels[1].counts.correct = 96;
  b.overall.correct = 146;
  b.overall.missing = 50;
  b.overall.ghost = 4;
  const std::string table = FormatComparisonTable({"skeleton", "baseline"}, {a, b});
  auto row = [&](const std::string& label) {
    const size_t at = table.find("\n" + label + " ");
    return at == std::string::npos
               ? std::string()
               : table.substr(at + 1, table.find('\n', at + 1) - at - 1);
  };
  EXPECT_NE(table.find("skeleton"), std::string::npos);
  EXPECT_NE(table.find("baseline"), std::string::npos);
  EXPECT_NE(row("LFHD").find("90.00%     10      0        0 |         -"),
            std::string::npos)
      << table;
  EXPECT_NE(row("RFHD").find(
                "100.00%      0      0        0 |    50.00%      0      0       50"),
            std::string::npos)
      << table;
  EXPECT_NE(row("C7").find("|    96.00%      0      4        0"), std::string::npos)
      << table;
  EXPECT_NE(
      row("all").find("95.00%     10      0        0 |    73.00%      0      4       50"),
      std::string::npos)
      << table;
  EXPECT_THROW(FormatComparisonTable({"one"}, {a, b}), std::invalid_argument);
}

TEST(Evaluation, CountsPlantedSwapsGapsGhostsAndWrongPositionsExactly) {
  const Fixture fx = MakeFixture();
  TrackResult result = ResultFromTruth(fx.sim);
  const MarkerTrajectories& truth = fx.sim.truth_markers;
  const int lfhd = truth.Find("LFHD"), rfhd = truth.Find("RFHD");
  // 10 frames of a left/right head swap: 20 swapped rows.
  for (int f = 30; f < 40; ++f) std::swap(result.At(f, lfhd), result.At(f, rfhd));
  // 7 frames lost.
  const int lkne = truth.Find("LKNE");
  for (int f = 60; f < 67; ++f) result.At(f, lkne) = LabelledPoint{};
  // 3 rows on a static ghost (seen by every camera).
  const int strn = truth.Find("STRN");
  for (int f = 70; f < 73; ++f) {
    result.At(f, strn).position_mm = fx.sim.static_ghosts_in_world[0];
    result.At(f, strn).centroids.clear();
    result.At(f, strn).source = MarkerSource::kPredicted;
  }
  // 4 rows placed far from anything.
  const int rank = truth.Find("RANK");
  for (int f = 80; f < 84; ++f) {
    result.At(f, rank).position_mm += Eigen::Vector3d(0, 0, 400);
    result.At(f, rank).source = MarkerSource::kPredicted;
  }
  // 2 rows placed inside the LTOE gap (no truth there).
  const int ltoe = truth.Find("LTOE");
  for (int f = 10; f < 12; ++f) {
    result.At(f, ltoe).position_mm = Eigen::Vector3d(0, 0, 0);
    result.At(f, ltoe).source = MarkerSource::kPredicted;
  }
  // One stereo match mixed with another marker's centroid.
  const int lsho = truth.Find("LSHO");
  result.At(5, lsho).centroids.front() =
      result.At(5, truth.Find("RSHO")).centroids.front();

  const Evaluation e = Evaluate(result, truth, &fx.sim.truth_centroids, &fx.sim.capture,
                                EvaluationOptions{});
  EXPECT_EQ(e.overall.swap, 20);
  EXPECT_EQ(e.overall.missing, 7);
  EXPECT_EQ(e.overall.ghost, 3);
  EXPECT_EQ(e.overall.wrong, 4);
  EXPECT_EQ(e.overall.no_truth, 2);
  EXPECT_EQ(e.overall.absent, 3);
  EXPECT_EQ(e.overall.Scored(), 100 * 41 - 5);
  EXPECT_EQ(e.overall.correct, 100 * 41 - 5 - 20 - 7 - 3 - 4);
  EXPECT_NEAR(e.accuracy, static_cast<double>(e.overall.correct) / (100 * 41 - 5), 1e-12);
  const OutcomeCounts& predicted =
      e.by_source[static_cast<size_t>(MarkerSource::kPredicted)];
  EXPECT_EQ(predicted.ghost, 3);
  EXPECT_EQ(predicted.wrong, 4);
  EXPECT_EQ(predicted.no_truth, 2);
  EXPECT_EQ(e.by_source[static_cast<size_t>(MarkerSource::kMissing)].missing, 7);
  // Unbroken from frame 0 until the first bad frame; the LTOE gap does not break.
  EXPECT_EQ(e.labels[lfhd].unbroken_frames, 30);
  EXPECT_EQ(e.labels[rfhd].unbroken_frames, 30);
  EXPECT_EQ(e.labels[lkne].unbroken_frames, 60);
  EXPECT_EQ(e.labels[strn].unbroken_frames, 70);
  EXPECT_EQ(e.labels[rank].unbroken_frames, 80);
  EXPECT_EQ(e.labels[ltoe].unbroken_frames, 100);
  EXPECT_EQ(e.labels[lsho].unbroken_frames, 100);
  EXPECT_DOUBLE_EQ(e.unbroken_curve[29], 1.0);
  EXPECT_DOUBLE_EQ(e.unbroken_curve[30], 39.0 / 41.0);
  EXPECT_DOUBLE_EQ(e.unbroken_curve[99], 36.0 / 41.0);
  EXPECT_EQ(e.labels[lfhd].counts.swap, 10);
  ASSERT_TRUE(e.stereo.has_value());
  EXPECT_EQ(e.stereo->mixed, 1);
  // A tighter tolerance does not change what is a swap here, a looser one
  // still separates the head markers (about 90 mm apart).
  EvaluationOptions loose;
  loose.tolerance_mm = 40.0;
  EXPECT_EQ(Evaluate(result, truth, nullptr, nullptr, loose).overall.swap, 20);
  // Without centroids or cameras, ghost rows cannot be told from wrong ones.
  const Evaluation blind = Evaluate(result, truth, nullptr, nullptr, EvaluationOptions{});
  EXPECT_EQ(blind.overall.ghost, 0);
  EXPECT_EQ(blind.overall.wrong, 7);
  EXPECT_FALSE(blind.stereo.has_value());
}

// A binocular point made of a ghost's image in one camera and a marker's in
// another (on the ghost's ray, nearest the marker), as `track` writes it to
// markers.csv: its cameras, no centroid indices. It re-projects onto a ghost
// in one camera only, but the centroid that made it there is the ghost: a
// ghost row, not a wrong one.
TEST(Evaluation, APointReadFromFilesWithAGhostImageIsAGhostRow) {
  const Fixture fx = MakeFixture();
  TrackResult result = ResultFromTruth(fx.sim);
  const MarkerTrajectories& truth = fx.sim.truth_markers;
  const int frame = 20, rank = truth.Find("RANK");
  const TruthCentroid* ghost = nullptr;
  const TruthCentroid* marker = nullptr;
  for (const TruthCentroid& row : fx.sim.truth_centroids.rows) {
    if (row.frame != frame) continue;
    if (ghost == nullptr && row.label == "ghost") ghost = &row;
  }
  ASSERT_NE(ghost, nullptr);
  for (const TruthCentroid& row : fx.sim.truth_centroids.rows) {
    if (row.frame == frame && row.camera != ghost->camera && row.label == "LFHD") {
      marker = &row;
      break;
    }
  }
  ASSERT_NE(marker, nullptr);
  // Where the ghost's ray passes nearest the marker (a stereo match of the two
  // images within a few pixels would lie there).
  const Camera& camera = fx.sim.capture.cameras[ghost->camera];
  const Ray3 ray = camera.BackProject(ghost->position_px);
  const Eigen::Vector3d lfhd = truth.Position(frame, truth.Find("LFHD"));
  const double depth = (lfhd - ray.origin_in_world).dot(ray.direction_in_world);
  const std::vector<int> cameras = {ghost->camera, marker->camera};
  LabelledPoint& row = result.At(frame, rank);
  row.position_mm = ray.origin_in_world + depth * ray.direction_in_world;
  row.source = MarkerSource::kBinocular;
  row.cameras = cameras;
  row.centroids.clear();
  ASSERT_GT((row.position_mm - truth.Position(frame, rank)).norm(), 15.0);

  const Evaluation e = Evaluate(result, truth, &fx.sim.truth_centroids, &fx.sim.capture,
                                EvaluationOptions{});
  EXPECT_EQ(e.overall.ghost, 1);
  EXPECT_EQ(e.overall.wrong, 0);
  // Its cameras not known either: only the re-projection onto ghosts in two
  // cameras could tell, and one is not enough.
  row.cameras.clear();
  const Evaluation blind = Evaluate(result, truth, &fx.sim.truth_centroids,
                                    &fx.sim.capture, EvaluationOptions{});
  EXPECT_EQ(blind.overall.ghost, 0);
  EXPECT_EQ(blind.overall.wrong, 1);
}

TEST(Evaluation, ScoresACalibrationModelAgainstSubjectTruth) {
  const nlohmann::json truth = {
      {"bones",
       {{{"name", "pelvis->lumbar"}, {"length_mm", 157.5}},
        {{"name", "l_hip->l_knee"}, {"length_mm", 428.75}}}},
      {"markers",
       {{{"label", "LKNE"},
         {"joint", "l_knee"},
         {"segment", "l_thigh"},
         {"distance_to_joint_mm", 52.24},
         {"offset_from_segment_origin_mm", {0.0, 52.0, -423.75}}},
        {{"label", "LTHI"},
         {"joint", "l_hip"},
         {"segment", "l_thigh"},
         {"offset_from_segment_origin_mm", {15.0, 75.0, -250.0}}},
        {{"label", "LTHB"},
         {"joint", "l_hip"},
         {"segment", "l_thigh"},
         {"offset_from_segment_origin_mm", {-60.0, 20.0, -300.0}}}}}};
  const nlohmann::json model = {
      {"format", "skeltrack-model"},
      {"skeleton",
       {{"bone_lengths_mm", {{"pelvis->lumbar", 160.5}, {"l_hip->l_knee", 427.75}}}}},
      {"markers",
       {{{"label", "male:LKNE"},
         {"distance_to_joint_mm", 50.24},
         {"offset_in_segment_mm", {3.0, 48.0, -423.75}}},
        // The thigh's origin (the hip) 5 mm off: every offset shifted alike.
        {{"label", "LTHI"}, {"offset_in_segment_mm", {18.0, 71.0, -250.0}}},
        {{"label", "LTHB"}, {"offset_in_segment_mm", {-57.0, 16.0, -300.0}}}}}};
  const ModelEvaluation m = EvaluateModel(model, truth);
  ASSERT_TRUE(m.available) << m.note;
  ASSERT_EQ(m.bones.size(), 2u);
  EXPECT_NEAR(m.bone_max_mm, 3.0, 1e-9);
  EXPECT_NEAR(m.bone_rms_mm, std::sqrt((9.0 + 1.0) / 2.0), 1e-9);
  EXPECT_NEAR(m.marker_distance_max_mm, 2.0, 1e-9);
  EXPECT_EQ(m.joint_centre_samples, 1);
  EXPECT_NEAR(m.joint_centre_rms_mm, 5.0, 1e-9);
  EXPECT_FALSE(EvaluateModel(nlohmann::json::object(), truth).available);
}

}  // namespace
}  // namespace skeltrack
