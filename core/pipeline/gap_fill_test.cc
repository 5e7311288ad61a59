// The offline fill of model-placed runs: interpolation of short runs, the
// corrected placement of long ones, one-sided runs, the segment's turn, and
// the guards; then the snap of placed frames onto free images' rays, and the
// rounds of both.

#include "core/pipeline/gap_fill.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/identification/test_rig.h"

namespace skeltrack {
namespace {

constexpr int kFrames = 60;

// A marker circling at 1 m/s (100 Hz, radius 200 mm): far from straight over
// a long run, nearly straight over a few frames.
Eigen::Vector3d Truth(int f) {
  const double angle = 0.05 * f;
  return {200.0 * std::cos(angle), 200.0 * std::sin(angle), 1000.0 + 2.0 * f};
}

// One label (and a second one far away) measured in every frame but
// [first, last], where it is placed `bias(f)` off its truth.
template <typename Bias>
TrackResult Scene(int first, int last, Bias bias) {
  TrackResult result;
  result.labels = {"LFIN", "RFIN"};
  result.Resize(kFrames);
  for (int f = 0; f < kFrames; ++f) {
    LabelledPoint& p = result.At(f, 0);
    p.position_mm = Truth(f);
    p.source = MarkerSource::kTrinocular;
    if (f >= first && f <= last) {
      p.position_mm += bias(f);
      p.source = MarkerSource::kPredicted;
      p.flagged = true;
    }
    LabelledPoint& other = result.At(f, 1);
    other.position_mm = Eigen::Vector3d(-1000.0, 0.0, 1000.0);
    other.source = MarkerSource::kTrinocular;
  }
  return result;
}

double MaxError(const TrackResult& result, int first, int last) {
  double worst = 0.0;
  for (int f = first; f <= last; ++f) {
    worst = std::max(worst, (result.At(f, 0).position_mm - Truth(f)).norm());
  }
  return worst;
}

TEST(GapFillTest, AShortRunIsInterpolatedBetweenItsMeasuredFrames) {
  TrackResult result = Scene(20, 23, [](int) { return Eigen::Vector3d(0, 0, 30); });
  std::vector<uint8_t> filled(result.points.size(), 0);
  const GapFillStats stats = FillPlacedGaps({}, &result, {}, &filled);
  EXPECT_EQ(stats.runs_interpolated, 1);
  EXPECT_EQ(stats.runs_corrected, 0);
  EXPECT_EQ(stats.frames_filled, 4);
  for (int f = 20; f <= 23; ++f) {
    const double t = (f - 19) / 5.0;
    EXPECT_LT(
        (result.At(f, 0).position_mm - ((1 - t) * Truth(19) + t * Truth(24))).norm(),
        1e-9);
    // Still placed, for review; marked filled.
    EXPECT_EQ(result.At(f, 0).source, MarkerSource::kPredicted);
    EXPECT_TRUE(result.At(f, 0).flagged);
    EXPECT_EQ(filled[static_cast<size_t>(f) * 2], 1);
  }
  EXPECT_EQ(filled[19 * 2], 0);
  // The chord of 5 frames of the circle is within 2 mm of it; the placement
  // was 30 mm off.
  EXPECT_LT(MaxError(result, 20, 23), 2.0);
}

TEST(GapFillTest, ALongRunKeepsThePlacementsMotionAndMeetsItsMeasuredSides) {
  // The placement's bias drifts from 20 to 35 mm over the run (the fitted
  // skeleton off its markers).
  auto bias = [](int f) { return Eigen::Vector3d(20.0 + 0.5 * (f - 10), -10.0, 5.0); };
  TrackResult result = Scene(10, 40, bias);
  const GapFillStats stats = FillPlacedGaps({}, &result);
  EXPECT_EQ(stats.runs_corrected, 1);
  EXPECT_EQ(stats.frames_filled, 31);
  // The bias is linear in time, the correction too: what remains is the
  // velocity's error from the circle's curvature (0.5 mm a frame).
  EXPECT_LT(MaxError(result, 10, 40), 1.5);

  // Interpolated instead, the 31 frames cut across the circle.
  TrackResult chord = Scene(10, 40, bias);
  GapFillOptions options;
  options.max_interpolated_frames = 100;
  FillPlacedGaps(options, &chord);
  EXPECT_GT(MaxError(chord, 10, 40), 20.0);
}

TEST(GapFillTest, ARunWithOneMeasuredSideTakesThatSidesCorrection) {
  auto bias = [](int) { return Eigen::Vector3d(0, 25, 0); };
  // From the trial's start: only the side after it.
  TrackResult start = Scene(0, 15, bias);
  EXPECT_EQ(FillPlacedGaps({}, &start).runs_corrected, 1);
  EXPECT_LT(MaxError(start, 0, 15), 1.0);
  // To the trial's end: only the side before it.
  TrackResult end = Scene(45, kFrames - 1, bias);
  EXPECT_EQ(FillPlacedGaps({}, &end).runs_corrected, 1);
  EXPECT_LT(MaxError(end, 45, kFrames - 1), 1.0);
}

TEST(GapFillTest, TheCorrectionTurnsWithTheSegment) {
  // The label's segment turns 90 degrees about z over the run; the placement
  // is 30 mm off along the segment's x.
  auto rotation = [](int f) {
    const double angle = std::clamp((f - 10) / 30.0, 0.0, 1.0) * std::numbers::pi / 2;
    return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  };
  auto bias = [&](int f) -> Eigen::Vector3d {
    return rotation(f) * Eigen::Vector3d(30, 0, 0);
  };
  const SegmentRotationFn segment = [&](int f, int label, Eigen::Matrix3d* out) {
    if (label != 0) return false;
    *out = rotation(f);
    return true;
  };
  GapFillOptions one_sided;  // the side after the run is too far to trust
  TrackResult turned = Scene(10, 40, bias);
  turned.At(41, 0).position_mm += Eigen::Vector3d(500, 0, 0);
  FillPlacedGaps(one_sided, &turned, segment);
  EXPECT_LT(MaxError(turned, 10, 40), 2.0);
  // In world, the correction taken at the run's start stays along x.
  TrackResult world = Scene(10, 40, bias);
  world.At(41, 0).position_mm += Eigen::Vector3d(500, 0, 0);
  FillPlacedGaps(one_sided, &world);
  EXPECT_GT(MaxError(world, 10, 40), 30.0);
}

TEST(GapFillTest, ASideFarFromThePlacementCorrectsNothing) {
  auto bias = [](int) { return Eigen::Vector3d(0, 0, 250); };
  TrackResult result = Scene(10, 40, bias);
  const TrackResult before = result;
  const GapFillStats stats = FillPlacedGaps({}, &result);
  EXPECT_EQ(stats.runs_corrected, 0);
  EXPECT_EQ(stats.frames_filled, 0);
  for (int f = 10; f <= 40; ++f) {
    EXPECT_EQ(result.At(f, 0).position_mm, before.At(f, 0).position_mm);
  }
}

TEST(GapFillTest, AFillOntoAnotherLabelsPointStaysPlaced) {
  TrackResult result = Scene(20, 22, [](int) { return Eigen::Vector3d(0, 0, 40); });
  // RFIN sits where LFIN's interpolation puts it in frame 21.
  const Eigen::Vector3d on_it = 0.5 * (Truth(19) + Truth(23));
  result.At(21, 1).position_mm = on_it + Eigen::Vector3d(5, 0, 0);
  const Eigen::Vector3d placed = result.At(21, 0).position_mm;
  const GapFillStats stats = FillPlacedGaps({}, &result);
  EXPECT_EQ(stats.frames_kept_apart, 1);
  EXPECT_EQ(stats.frames_filled, 2);
  EXPECT_EQ(result.At(21, 0).position_mm, placed);
  EXPECT_LT((result.At(20, 0).position_mm - Truth(20)).norm(), 2.0);
}

TEST(GapFillTest, MissingFramesAreNoSideAndNothingIsFilledWhenOff) {
  TrackResult result = Scene(10, 20, [](int) { return Eigen::Vector3d(0, 0, 30); });
  for (int f = 0; f < 10; ++f) result.At(f, 0).source = MarkerSource::kMissing;
  for (int f = 21; f < kFrames; ++f) result.At(f, 0).source = MarkerSource::kMissing;
  TrackResult off = result;
  EXPECT_EQ(FillPlacedGaps({}, &result).frames_filled, 0);
  GapFillOptions disabled;
  disabled.enabled = false;
  off.At(9, 0).source = MarkerSource::kTrinocular;
  EXPECT_EQ(FillPlacedGaps(disabled, &off).frames_filled, 0);
}

TEST(GapFillTest, OptionsAreChecked) {
  EXPECT_EQ(GapFillOptions{}.Check(), "");
  GapFillOptions bad;
  bad.max_interpolated_frames = -1;
  EXPECT_NE(bad.Check().find("gap-interpolate"), std::string::npos);
  bad = {};
  bad.max_correction_mm = 0.0;
  EXPECT_NE(bad.Check().find("gap-max-correction"), std::string::npos);
  bad = {};
  bad.rigid_max_frames = -1;
  EXPECT_NE(bad.Check().find("gap-rigid-max"), std::string::npos);
  bad = {};
  bad.rounds = 0;
  EXPECT_NE(bad.Check().find("gap-rounds"), std::string::npos);
  bad = {};
  bad.ray_snap_gate_mm = -1.0;
  EXPECT_NE(bad.Check().find("gap-ray-snap"), std::string::npos);
}

// The snap: four cameras on a ring; camera 0 alone sees label 0's marker.
struct RayScene {
  std::vector<Camera> cameras = testing::RingRig(4);
  std::vector<std::vector<CameraCentroids>> frames;
  TrackResult result;
};

// Across camera 0's line of sight to p: a unit vector.
Eigen::Vector3d Across(const Camera& camera, const Eigen::Vector3d& p) {
  const Eigen::Vector3d sight = (p - camera.CenterInWorld()).normalized();
  return sight.cross(Eigen::Vector3d::UnitZ()).normalized();
}

double DistanceAcross(const Camera& camera, const Eigen::Vector2d& pixel,
                      const Eigen::Vector3d& p) {
  const Ray3 ray = camera.BackProject(pixel);
  const Eigen::Vector3d d = p - ray.origin_in_world;
  return (d - ray.direction_in_world * ray.direction_in_world.dot(d)).norm();
}

// Label 0 placed `off` across camera 0's ray from its truth in every frame
// of [first, last] and measured elsewhere; label 1 measured far away by
// cameras 1-3, its centroids used. Camera 0 sees label 0 in `seen` frames.
RayScene MakeRayScene(int first, int last, const std::vector<int>& seen, double off_mm) {
  RayScene scene;
  scene.result = Scene(first, last, [](int) { return Eigen::Vector3d::Zero(); });
  const Eigen::Vector3d far(-1000.0, 0.0, 1000.0);
  scene.frames.resize(kFrames);
  for (int f = 0; f < kFrames; ++f) {
    std::vector<Eigen::Vector3d> points = {Truth(f), far};
    const bool sees = std::find(seen.begin(), seen.end(), f) != seen.end();
    scene.frames[f] = testing::Centroids(
        scene.cameras, points,
        {sees ? std::vector<int>{0} : std::vector<int>{}, std::vector<int>{1, 2, 3}});
    LabelledPoint& other = scene.result.At(f, 1);
    for (int c = 1; c <= 3; ++c) other.centroids.emplace_back(c, 0);
    if (f >= first && f <= last) {
      scene.result.At(f, 0).position_mm += off_mm * Across(scene.cameras[0], Truth(f));
    }
  }
  return scene;
}

TEST(GapFillTest, APlacedFrameMovesOntoTheFreeRayItPassesNear) {
  RayScene scene = MakeRayScene(20, 20, {20}, 12.0);
  const Eigen::Vector3d placed = scene.result.At(20, 0).position_mm;
  std::vector<uint8_t> snapped(scene.result.points.size(), 0);
  EXPECT_EQ(SnapPlacedToRays({}, scene.cameras, scene.frames, &scene.result, &snapped),
            1);
  const LabelledPoint& p = scene.result.At(20, 0);
  EXPECT_EQ(p.source, MarkerSource::kMonocular);
  EXPECT_EQ(p.cameras, std::vector<int>{0});
  ASSERT_EQ(p.centroids.size(), 1u);
  EXPECT_EQ(p.centroids[0], std::make_pair(0, 0));
  EXPECT_LT(DistanceAcross(scene.cameras[0], scene.frames[20][0][0], p.position_mm),
            1e-3);
  // Straight across the ray: the fill's depth kept.
  const Eigen::Vector3d sight = (placed - scene.cameras[0].CenterInWorld()).normalized();
  EXPECT_NEAR((p.position_mm - placed).dot(sight), 0.0, 0.2);
  EXPECT_NEAR((p.position_mm - placed).norm(), 12.0, 0.2);
  EXPECT_EQ(snapped[20 * 2], 1);
  EXPECT_EQ(std::count(snapped.begin(), snapped.end(), 1), 1);
  EXPECT_EQ(scene.result.At(20, 1).source, MarkerSource::kTrinocular);
}

TEST(GapFillTest, ARayBeyondTheGateOrWithARivalIsLeft) {
  // Beyond the gate.
  RayScene far = MakeRayScene(20, 20, {20}, 40.0);
  const Eigen::Vector3d placed = far.result.At(20, 0).position_mm;
  EXPECT_EQ(SnapPlacedToRays({}, far.cameras, far.frames, &far.result), 0);
  EXPECT_EQ(far.result.At(20, 0).position_mm, placed);
  EXPECT_EQ(far.result.At(20, 0).source, MarkerSource::kPredicted);
  // Off.
  RayScene off = MakeRayScene(20, 20, {20}, 12.0);
  GapFillOptions no_snap;
  no_snap.ray_snap_gate_mm = 0.0;
  EXPECT_EQ(SnapPlacedToRays(no_snap, off.cameras, off.frames, &off.result), 0);
  // A second free image whose ray passes nearly as near: which is it?
  RayScene rival = MakeRayScene(20, 20, {20}, 12.0);
  const Eigen::Vector3d truth = Truth(20);
  const Eigen::Vector3d beside =
      truth + 2.0 * 12.0 * Across(rival.cameras[0], truth) + Eigen::Vector3d(0, 0, 3.0);
  rival.frames[20][0].push_back(*rival.cameras[0].Project(beside));
  EXPECT_EQ(SnapPlacedToRays({}, rival.cameras, rival.frames, &rival.result), 0);
  // The image is another label's.
  RayScene used = MakeRayScene(20, 20, {20}, 12.0);
  used.result.At(20, 1).centroids.emplace_back(0, 0);
  EXPECT_EQ(SnapPlacedToRays({}, used.cameras, used.frames, &used.result), 0);
  // Another label's point lies on the ray.
  RayScene theirs = MakeRayScene(20, 20, {20}, 12.0);
  const Eigen::Vector3d camera = theirs.cameras[0].CenterInWorld();
  theirs.result.At(20, 1).position_mm = camera + 0.8 * (truth - camera);
  EXPECT_EQ(SnapPlacedToRays({}, theirs.cameras, theirs.frames, &theirs.result), 0);
}

TEST(GapFillTest, RoundsFillAgainBetweenTheSnappedFrames) {
  // A long run placed 20 mm above its truth in the middle, the bias rising
  // from nothing at its ends; camera 0 sees the marker in its middle frame.
  auto bias = [](int f) {
    return Eigen::Vector3d(0, 0, 20.0 * std::sin(std::numbers::pi * (f - 9) / 32.0));
  };
  RayScene scene = MakeRayScene(10, 40, {25}, 0.0);
  for (int f = 10; f <= 40; ++f) scene.result.At(f, 0).position_mm = Truth(f) + bias(f);
  TrackResult once = scene.result;
  FillPlacedGaps({}, &once);
  std::vector<uint8_t> filled(scene.result.points.size(), 0);
  std::vector<uint8_t> snapped(scene.result.points.size(), 0);
  const GapFillStats stats = FillPlacedRuns({}, scene.cameras, scene.frames,
                                            &scene.result, {}, &filled, &snapped);
  EXPECT_EQ(stats.runs_corrected, 1);
  EXPECT_EQ(stats.frames_snapped, 1);
  EXPECT_EQ(stats.runs_refilled, 2);  // the frames either side of the snapped one
  EXPECT_EQ(scene.result.At(25, 0).source, MarkerSource::kMonocular);
  EXPECT_EQ(snapped[25 * 2], 1);
  // The snapped frame is on its image, near its truth; the frames beside it
  // meet it.
  EXPECT_LT((scene.result.At(25, 0).position_mm - Truth(25)).norm(), 4.0);
  EXPECT_GT((once.At(25, 0).position_mm - Truth(25)).norm(), 15.0);
  for (const int f : {23, 24, 26, 27}) {
    EXPECT_LT((scene.result.At(f, 0).position_mm - Truth(f)).norm(),
              0.5 * (once.At(f, 0).position_mm - Truth(f)).norm())
        << f;
  }
  // One round: the snap only.
  RayScene single = MakeRayScene(10, 40, {25}, 0.0);
  for (int f = 10; f <= 40; ++f) single.result.At(f, 0).position_mm = Truth(f) + bias(f);
  GapFillOptions one;
  one.rounds = 1;
  const GapFillStats only =
      FillPlacedRuns(one, single.cameras, single.frames, &single.result);
  EXPECT_EQ(only.frames_snapped, 1);
  EXPECT_EQ(only.runs_refilled, 0);
  EXPECT_EQ(single.result.At(24, 0).position_mm, once.At(24, 0).position_mm);
}

// The rigid-body fill: three donors and the label turning and moving as one
// body (a hand with its wrist bar), the label placed up to 30 mm off in
// [20, 40].
struct RigidScene {
  TrackResult result;
  std::vector<Eigen::Vector3d> local = {{0, 0, 0}, {60, 0, 0}, {0, 50, 0}, {20, 20, 40}};
  static Eigen::Isometry3d Body(int f) {
    Eigen::Isometry3d body = Eigen::Isometry3d::Identity();
    body.translate(Eigen::Vector3d(300.0 * std::cos(0.03 * f), 5.0 * f, 1000.0));
    body.rotate(Eigen::AngleAxisd(0.04 * f, Eigen::Vector3d(0.3, 0.2, 1.0).normalized()));
    return body;
  }
  Eigen::Vector3d Truth(int f, int l) const { return Body(f) * local[l]; }
};

RigidScene MakeRigidScene(const std::vector<Eigen::Vector3d>& local = {}) {
  RigidScene scene;
  if (!local.empty()) scene.local = local;
  scene.result.labels = {"LFIN", "LWRA", "LWRB", "LHND"};
  scene.result.Resize(kFrames);
  for (int f = 0; f < kFrames; ++f) {
    for (int l = 0; l < 4; ++l) {
      LabelledPoint& p = scene.result.At(f, l);
      p.position_mm = scene.Truth(f, l);
      p.source = MarkerSource::kTrinocular;
    }
    if (f >= 20 && f <= 40) {
      // A placement 30 mm off in the middle of the run, on at its ends.
      const double bulge = std::sin(std::numbers::pi * (f - 19) / 22.0);
      scene.result.At(f, 0).position_mm += Eigen::Vector3d(30.0 * bulge, 0.0, 0.0);
      scene.result.At(f, 0).source = MarkerSource::kPredicted;
    }
  }
  return scene;
}

double MaxRigidError(const RigidScene& scene, const TrackResult& result) {
  double worst = 0.0;
  for (int f = 20; f <= 40; ++f)
    worst = std::max(worst, (result.At(f, 0).position_mm - scene.Truth(f, 0)).norm());
  return worst;
}

TEST(GapFillTest, ALongRunFollowsTheRigidMotionOfItsDonors) {
  RigidScene scene = MakeRigidScene();
  TrackResult rigid = scene.result;
  const GapFillStats stats = FillPlacedGaps({}, &rigid);
  EXPECT_EQ(stats.runs_rigid, 1);
  EXPECT_EQ(stats.runs_corrected, 0);
  EXPECT_EQ(stats.frames_filled, 21);
  EXPECT_LT(MaxRigidError(scene, rigid), 1e-6);
  EXPECT_EQ(rigid.At(30, 0).source, MarkerSource::kPredicted);
  // Off: the corrected placement, which does not know the body turns.
  GapFillOptions off;
  off.rigid_max_frames = 0;
  TrackResult corrected = scene.result;
  EXPECT_EQ(FillPlacedGaps(off, &corrected).runs_corrected, 1);
  EXPECT_GT(MaxRigidError(scene, corrected), 20.0);
  // A run longer than the limit is corrected too.
  GapFillOptions short_runs;
  short_runs.rigid_max_frames = 20;
  TrackResult longer = scene.result;
  EXPECT_EQ(FillPlacedGaps(short_runs, &longer).runs_rigid, 0);
}

TEST(GapFillTest, DonorsThatMovedApartOrLostOrInALineAreNone) {
  // A donor placed in one frame of the run is not measured through it: two
  // are left, too few.
  RigidScene lost = MakeRigidScene();
  lost.result.At(30, 3).source = MarkerSource::kPredicted;
  TrackResult r = lost.result;
  EXPECT_EQ(FillPlacedGaps({}, &r).runs_rigid, 0);
  // A donor 100 mm further from the label at the run's end than at its start
  // did not move with it.
  RigidScene apart = MakeRigidScene();
  for (int f = 41; f < kFrames; ++f) apart.result.At(f, 2).position_mm.z() += 100.0;
  r = apart.result;
  EXPECT_EQ(FillPlacedGaps({}, &r).runs_rigid, 0);
  // Three donors on a line leave the turn about it open.
  RigidScene line = MakeRigidScene({{0, 0, 0}, {60, 0, 0}, {120, 0, 0}, {180, 0, 0}});
  r = line.result;
  EXPECT_EQ(FillPlacedGaps({}, &r).runs_rigid, 0);
}

}  // namespace
}  // namespace skeltrack
