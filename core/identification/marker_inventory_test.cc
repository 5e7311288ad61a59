#include "core/identification/marker_inventory.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "core/identification/inventory_geometry.h"
#include "core/identification/test_rig.h"
#include "core/reconstruction/reconstructor.h"

namespace skeltrack {
namespace {

MarkerAnchor Anchor(int joint, const Eigen::Vector3d& joint_in_world,
                    double distance_mm) {
  MarkerAnchor anchor;
  anchor.joint = joint;
  anchor.segment = joint;
  anchor.joint_in_world_mm = joint_in_world;
  anchor.distance_mm = distance_mm;
  anchor.distance_spread_mm = 0.0;
  return anchor;
}

LabelEstimate Observed(const Eigen::Vector3d& position, MarkerSource source,
                       int cameras) {
  LabelEstimate estimate;
  estimate.found = true;
  estimate.position_in_world_mm = position;
  estimate.source = source;
  for (int c = 0; c < cameras; ++c) estimate.centroids.push_back({c, 0});
  return estimate;
}

// Pushes `frames` copies of the given label positions into a history.
void PushFrames(const std::vector<std::vector<Eigen::Vector3d>>& frames,
                const std::vector<Eigen::Vector3d>& joints, LabelHistory* history) {
  for (const auto& positions : frames) {
    std::vector<LabelEstimate> labels;
    for (const auto& p : positions)
      labels.push_back(Observed(p, MarkerSource::kTrinocular, 3));
    history->Push(labels, joints);
  }
}

TEST(MarkerInventoryTest, MonocularPicksTheRayPointOnTheJointSphere) {
  const std::vector<Camera> cameras = testing::RingRig(4);
  const Eigen::Vector3d joint(0.0, 0.0, 1000.0);
  // Two markers 60 mm from one joint, turning about it; each seen by one camera.
  auto marker = [&](int label, int frame) {
    const double a = (label == 0 ? 0.0 : M_PI) + 0.02 * frame;
    return Eigen::Vector3d(joint + 60.0 * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0));
  };
  BodyState body;
  body.valid = true;
  body.anchors = {Anchor(0, joint, 60.0), Anchor(0, joint, 60.0)};
  body.joint_in_world_mm = {joint};
  body.joint_parent = {-1};
  LabelHistory history(2);
  PushFrames({{marker(0, 0), marker(1, 0)},
              {marker(0, 1), marker(1, 1)},
              {marker(0, 2), marker(1, 2)}},
             {joint, joint}, &history);
  // Frame 3: marker 0 only in cam_0, marker 1 only in cam_2, plus a ghost in
  // cam_0 well away from marker 0's image.
  auto frame = testing::Centroids(cameras, {marker(0, 3), marker(1, 3)}, {{0}, {2}});
  frame[0].push_back(frame[0][0] + Eigen::Vector2d(40.0, 25.0));
  const FrameObservations obs = MakeFrameObservations(cameras, frame, 3);
  CentroidOwners owners = obs.EmptyOwners();
  std::vector<LabelEstimate> labels(2);

  const MarkerInventory inventory(cameras, InventoryOptions{});
  EXPECT_EQ(inventory.Monocular(obs, body, history, &owners, &labels), 2);
  for (int l = 0; l < 2; ++l) {
    ASSERT_TRUE(labels[l].found);
    EXPECT_EQ(labels[l].source, MarkerSource::kMonocular);
    EXPECT_NEAR((labels[l].position_in_world_mm - marker(l, 3)).norm(), 0.0, 0.05);
    EXPECT_NEAR(labels[l].residual_px, 0.0, 1e-3);
    ASSERT_EQ(labels[l].centroids.size(), 1u);
  }
  EXPECT_EQ(labels[0].centroids[0].camera, 0);
  EXPECT_EQ(labels[1].centroids[0].camera, 2);
  EXPECT_EQ(owners[0][0], kMonocularOwner);
  EXPECT_EQ(owners[0][1], -1);  // the ghost stays free
  EXPECT_EQ(owners[2][0], kMonocularOwner);

  // Without a posture, nothing is reconstructed monocularly.
  BodyState no_body;
  std::vector<LabelEstimate> none(2);
  CentroidOwners fresh = obs.EmptyOwners();
  EXPECT_EQ(inventory.Monocular(obs, no_body, history, &fresh, &none), 0);
}

// Markers placed without a point (predicted) that cameras see: one camera
// moves the placement across its ray only, two cameras fix it; an ambiguous
// image, a ray beyond the gate and a found marker's unused image are left.
TEST(MarkerInventoryTest, PlacedMarkersMoveOntoTheRaysOfTheCamerasThatSeeThem) {
  const std::vector<Camera> cameras = testing::RingRig(4);
  const Eigen::Vector3d joint(0.0, 0.0, 1000.0);
  const std::vector<Eigen::Vector3d> truth = {
      {-300.0, 0.0, 1000.0}, {300.0, 0.0, 1000.0}, {0.0, 300.0, 1000.0},
      {0.0, -300.0, 1000.0}, {0.0, 0.0, 1300.0},   {30.0, 30.0, 1600.0},
      {0.0, 0.0, 700.0}};
  // Label 4 found on a point; label 5 unseen, placed 10 mm beside label 4's
  // line of sight in cam_1, whose image of label 4 no point used; label 6
  // seen by cam_2 but never measured before.
  auto frame = testing::Centroids(
      cameras, {truth[0], truth[1], truth[2], truth[3], truth[4], truth[6]},
      {{0}, {1, 2}, {3}, {0}, {1}, {2}});
  frame[3].push_back(frame[3][0] + Eigen::Vector2d(2.0, 0.0));  // a ghost beside label 2
  const FrameObservations obs = MakeFrameObservations(cameras, frame, 0);
  auto sight = [&](int camera, const Eigen::Vector3d& p) {
    return Eigen::Vector3d((p - cameras[camera].CenterInWorld()).normalized());
  };
  auto across = [&](int camera, const Eigen::Vector3d& p) {
    return Eigen::Vector3d(sight(camera, p).cross(Eigen::Vector3d::UnitZ()).normalized());
  };
  BodyState body;
  body.valid = true;
  body.joint_in_world_mm = {joint};
  body.joint_parent = {-1};
  std::vector<LabelEstimate> labels;
  const std::vector<Eigen::Vector3d> placed_at = {
      truth[0] + Eigen::Vector3d(5.0, -6.0, 4.0),
      truth[1] + Eigen::Vector3d(-4.0, 3.0, 5.0),
      truth[2] + Eigen::Vector3d(3.0, 3.0, 3.0),
      truth[3] + 40.0 * across(0, truth[3]),
      truth[4],
      truth[4] + 10.0 * across(1, truth[4]),
      truth[6] + Eigen::Vector3d(3.0, -3.0, 3.0)};
  LabelHistory history(7);
  std::vector<LabelEstimate> seen;
  for (int l = 0; l < 7; ++l) {
    MarkerAnchor anchor = Anchor(0, joint, (truth[l] - joint).norm());
    anchor.offset_reliable = true;
    anchor.has_segment_frame = true;
    anchor.segment_origin_in_world_mm = joint;
    body.anchors.push_back(anchor);
    labels.push_back(Observed(placed_at[l], MarkerSource::kPredicted, 0));
    seen.push_back(Observed(truth[l], MarkerSource::kTrinocular, 3));
  }
  seen[6] = LabelEstimate{};  // label 6: never measured
  history.Push(seen, body);
  // Label 1's calibrated offset is unreliable: its local position seen in
  // this capture places it all the same.
  body.anchors[1].offset_reliable = false;
  labels[4] = Observed(truth[4], MarkerSource::kTrinocular, 3);
  labels[4].point = 0;
  CentroidOwners owners = obs.EmptyOwners();
  const MarkerInventory inventory(cameras, InventoryOptions{});
  const std::vector<int> placed = {0, 1, 2, 3, 5, 6};
  std::vector<LabelEstimate> before = labels;
  EXPECT_EQ(inventory.PlaceOnRays(obs, body, history, nullptr, placed, &owners, &labels),
            2);
  // One camera: only the error along its line of sight is left (the joint
  // sphere, exact here, does not set the depth).
  ASSERT_EQ(labels[0].source, MarkerSource::kMonocular);
  const Eigen::Vector3d error = labels[0].position_in_world_mm - truth[0];
  EXPECT_LT(error.cross(sight(0, truth[0])).norm(), 1e-3);
  const double along = std::abs((placed_at[0] - truth[0]).dot(sight(0, truth[0])));
  ASSERT_GT(along, 4.0);
  EXPECT_NEAR(error.norm(), along, 1e-3);
  EXPECT_TRUE(labels[0].placed_on_rays);
  ASSERT_EQ(labels[0].centroids.size(), 1u);
  EXPECT_EQ(owners[0][0], kMonocularOwner);
  // Two cameras: their intersection.
  ASSERT_EQ(labels[1].source, MarkerSource::kMonocular);
  EXPECT_LT((labels[1].position_in_world_mm - truth[1]).norm(), 0.05);
  EXPECT_TRUE(labels[1].placed_on_rays);
  EXPECT_EQ(labels[1].centroids.size(), 2u);
  EXPECT_NEAR(labels[1].residual_px, 0.0, 1e-3);
  // Ambiguous, beyond the gate, label 4's image, never measured: left where
  // they were.
  for (const int l : {2, 3, 5, 6}) {
    EXPECT_EQ(labels[l].source, MarkerSource::kPredicted) << l;
    EXPECT_EQ(labels[l].position_in_world_mm, placed_at[l]) << l;
  }
  EXPECT_EQ(owners[1][1], -1);  // label 4's image in cam_1 stays free
  EXPECT_EQ(owners[3][0], -1);
  EXPECT_EQ(owners[2][1], -1);  // label 6's
  // A centroid 2-D tracking links to another label is not taken: label 0's
  // image linked to label 3.
  {
    std::vector<LabelEstimate> again = before;
    CentroidOwners free_owners = obs.EmptyOwners();
    CentroidLabels linked(cameras.size());
    for (int c = 0; c < 4; ++c) linked[c].assign(obs.NumCentroids(c), -1);
    linked[0][0] = 3;
    EXPECT_EQ(
        inventory.PlaceOnRays(obs, body, history, &linked, placed, &free_owners, &again),
        1);
    EXPECT_EQ(again[0].source, MarkerSource::kPredicted);
    EXPECT_EQ(again[1].source, MarkerSource::kMonocular);
  }
  // Measured, but with no local position recorded (a history without the
  // posture): only the reliable offset's placement is moved.
  {
    LabelHistory no_locals(7);
    std::vector<Eigen::Vector3d> joints(7, joint);
    no_locals.Push(seen, joints);
    std::vector<LabelEstimate> again = before;
    CentroidOwners free_owners = obs.EmptyOwners();
    EXPECT_EQ(inventory.PlaceOnRays(obs, body, no_locals, nullptr, placed, &free_owners,
                                    &again),
              1);
    EXPECT_EQ(again[0].source, MarkerSource::kMonocular);
    EXPECT_EQ(again[1].source, MarkerSource::kPredicted);
  }
  // Switched off: nothing moves.
  InventoryOptions off;
  off.ray_placement = false;
  CentroidOwners fresh = obs.EmptyOwners();
  EXPECT_EQ(MarkerInventory(cameras, off)
                .PlaceOnRays(obs, body, history, nullptr, placed, &fresh, &before),
            0);
}

// A placement far from its ray needs a clearer lead over the next ray: a
// marker placed 16 mm beside its image's ray, a ghost's ray on the other
// side, 11 mm farther. The fixed 8 mm margin takes the nearer; the margin of
// 0.75 times the distance (12 mm) leaves the marker where it was.
// A ring of four cameras around one joint and a marker 300 mm from it;
// `across`: a unit step across cam_0's line of sight to the marker.
struct OneMarkerRing {
  std::vector<Camera> cameras = testing::RingRig(4);
  Eigen::Vector3d joint{0.0, 0.0, 1000.0};
  Eigen::Vector3d truth{-300.0, 0.0, 1000.0};
  Eigen::Vector3d across = Eigen::Vector3d((truth - cameras[0].CenterInWorld())
                                               .normalized()
                                               .cross(Eigen::Vector3d::UnitZ()))
                               .normalized();
  // A valid posture with `labels` markers on the joint, reliable offsets.
  BodyState Body(int labels) const {
    BodyState body;
    body.valid = true;
    body.joint_in_world_mm = {joint};
    body.joint_parent = {-1};
    MarkerAnchor anchor = Anchor(0, joint, (truth - joint).norm());
    anchor.offset_reliable = true;
    anchor.has_segment_frame = true;
    anchor.segment_origin_in_world_mm = joint;
    body.anchors.assign(labels, anchor);
    return body;
  }
};

TEST(MarkerInventoryTest, AFarRayNeedsAClearerLeadOverTheNext) {
  const OneMarkerRing ring;
  const std::vector<Camera>& cameras = ring.cameras;
  const Eigen::Vector3d& truth = ring.truth;
  const Eigen::Vector3d& across = ring.across;
  const Eigen::Vector3d placed_at = truth + 16.0 * across;
  auto frame = testing::Centroids(cameras, {truth, truth - 11.0 * across}, {{0}, {0}});
  const FrameObservations obs = MakeFrameObservations(cameras, frame, 0);
  const BodyState body = ring.Body(1);
  LabelHistory history(1);
  history.Push({Observed(truth, MarkerSource::kTrinocular, 3)}, body);
  auto place = [&](double ratio) {
    InventoryOptions options;
    options.ray_ambiguity_ratio = ratio;
    std::vector<LabelEstimate> labels = {
        Observed(placed_at, MarkerSource::kPredicted, 0)};
    CentroidOwners owners = obs.EmptyOwners();
    MarkerInventory(cameras, options)
        .PlaceOnRays(obs, body, history, nullptr, {0}, &owners, &labels);
    return labels[0];
  };
  const LabelEstimate fixed_margin = place(0.0);
  EXPECT_EQ(fixed_margin.source, MarkerSource::kMonocular);
  EXPECT_LT((fixed_margin.position_in_world_mm - truth).norm(), 1.0);
  const LabelEstimate relative_margin = place(InventoryOptions{}.ray_ambiguity_ratio);
  EXPECT_EQ(relative_margin.source, MarkerSource::kPredicted);
  EXPECT_EQ(relative_margin.position_in_world_mm, placed_at);
}

// A placement farther from its image's ray than the gate (a hand whose
// markers were all lost) takes the free image nearest its projection when
// the image's 2-D track lasted, nothing else free is near, and no other
// missing label projects as near.
TEST(MarkerInventoryTest, AFarPlacementAcquiresALastingImageNearItsProjection) {
  const OneMarkerRing ring;
  const std::vector<Camera>& cameras = ring.cameras;
  const Eigen::Vector3d& truth = ring.truth;
  const Eigen::Vector3d& across = ring.across;
  const Eigen::Vector3d placed_at = truth + 36.0 * across;
  const InventoryOptions defaults;
  InventoryOptions used = defaults;
  const double pixels =
      (*cameras[0].Project(placed_at) - *cameras[0].Project(truth)).norm();
  ASSERT_GT(36.0, defaults.ray_gate_mm);
  ASSERT_LT(pixels, defaults.ray_acquire_px);
  const BodyState body = ring.Body(2);
  LabelHistory history(2);
  history.Push(
      {Observed(truth, MarkerSource::kTrinocular, 3),
       Observed(truth + Eigen::Vector3d(0.0, 0.0, 300.0), MarkerSource::kTrinocular, 3)},
      body);
  // `extra`: more centroids of cam_0; `rival`: label 1's placement.
  struct Result {
    LabelEstimate estimate;
    int moved = 0;
  };
  auto place = [&](int track_frames, const std::vector<Eigen::Vector3d>& extra,
                   const Eigen::Vector3d& rival, bool with_tracks = true,
                   MarkerSource rival_source = MarkerSource::kPredicted) {
    std::vector<Eigen::Vector3d> points = {truth};
    std::vector<std::vector<int>> seen_by = {{0}};
    for (const Eigen::Vector3d& e : extra) {
      points.push_back(e);
      seen_by.push_back({0});
    }
    const FrameObservations obs =
        MakeFrameObservations(cameras, testing::Centroids(cameras, points, seen_by), 0);
    CentroidLabels tracks(cameras.size());
    for (int c = 0; c < 4; ++c) tracks[c].assign(obs.NumCentroids(c), 1);
    tracks[0][0] = track_frames;
    std::vector<LabelEstimate> labels = {Observed(placed_at, MarkerSource::kPredicted, 0),
                                         Observed(rival, rival_source, 0)};
    CentroidOwners owners = obs.EmptyOwners();
    Result r;
    r.moved = MarkerInventory(cameras, used)
                  .PlaceOnRays(obs, body, history, nullptr, {0}, &owners, &labels,
                               nullptr, nullptr, with_tracks ? &tracks : nullptr);
    r.estimate = labels[0];
    return r;
  };
  const Eigen::Vector3d far_rival = truth + Eigen::Vector3d(0.0, 0.0, 300.0);
  const Result acquired = place(3, {}, far_rival);
  EXPECT_EQ(acquired.moved, 1);
  EXPECT_EQ(acquired.estimate.source, MarkerSource::kMonocular);
  EXPECT_TRUE(acquired.estimate.placed_on_rays);
  // On the image's ray: only the error along the line of sight is left.
  const Eigen::Vector3d sight = (truth - cameras[0].CenterInWorld()).normalized();
  EXPECT_LT((acquired.estimate.position_in_world_mm - truth).cross(sight).norm(), 1e-3);
  // Without 2-D tracks, with a track of one frame (a ghost's), with another
  // free image within 1.5 times the distance, or with another missing label
  // projecting within the gate of the image: left where it was.
  EXPECT_EQ(place(3, {}, far_rival, false).estimate.source, MarkerSource::kPredicted);
  EXPECT_EQ(place(1, {}, far_rival).estimate.source, MarkerSource::kPredicted);
  EXPECT_EQ(place(3, {placed_at + 45.0 * across}, far_rival).estimate.source,
            MarkerSource::kPredicted);
  EXPECT_EQ(place(3, {placed_at + 120.0 * across}, far_rival).estimate.source,
            MarkerSource::kMonocular);
  // 1.9 times as far from the image as the placement, inside the gate: a
  // missing label may be the image's marker, one found elsewhere is not.
  const double rival_px =
      (*cameras[0].Project(truth - 70.0 * across) - *cameras[0].Project(truth)).norm();
  ASSERT_GT(rival_px, defaults.ray_acquire_ratio * pixels);
  ASSERT_LT(rival_px, defaults.ray_acquire_px);
  EXPECT_EQ(place(3, {}, truth - 70.0 * across).estimate.source,
            MarkerSource::kPredicted);
  EXPECT_EQ(
      place(3, {}, truth - 70.0 * across, true, MarkerSource::kMonocular).estimate.source,
      MarkerSource::kMonocular);
  // Switched off.
  used.ray_acquire_px = 0.0;
  EXPECT_EQ(used.Check(), "");
  EXPECT_EQ(place(3, {}, far_rival).estimate.source, MarkerSource::kPredicted);
}

// Shoulder (joint 0) and elbow (joint 1, 300 mm below); label 0 on the
// shoulder (50 mm), label 1 on the elbow (40 mm).
class ClosestLimbTest : public ::testing::Test {
 protected:
  void SetUp() override {
    shoulder_ = Eigen::Vector3d(0, 0, 1400);
    elbow_ = Eigen::Vector3d(0, 0, 1100);
    body_.valid = true;
    body_.anchors = {Anchor(0, shoulder_, 50.0), Anchor(1, elbow_, 40.0)};
    body_.joint_in_world_mm = {shoulder_, elbow_};
    body_.joint_parent = {-1, 0};
    history_ = LabelHistory(2);
    const Eigen::Vector3d elbow_marker(20, 0, 1080);  // 28 mm from the elbow
    PushFrames({{shoulder_ + Eigen::Vector3d(50, 0, 0), elbow_marker},
                {shoulder_ + Eigen::Vector3d(50, 0, 0), elbow_marker},
                {shoulder_ + Eigen::Vector3d(50, 0, 0), elbow_marker}},
               {shoulder_, elbow_}, &history_);
  }

  ReconstructedPoint Point(const Eigen::Vector3d& p) const {
    ReconstructedPoint point;
    point.position_in_world_mm = p;
    point.centroids = {{0, 0}, {1, 0}};
    point.residual_px = 0.2;
    point.origin = PointOrigin::kBinocular;
    return point;
  }

  Eigen::Vector3d shoulder_;
  Eigen::Vector3d elbow_;
  BodyState body_;
  LabelHistory history_;
};

TEST_F(ClosestLimbTest, AcceptsAPointOnTheJointSphereNearTheTrack) {
  const MarkerInventory inventory({}, InventoryOptions{});
  std::vector<ReconstructedPoint> points = {Point(Eigen::Vector3d(38, 0, 1090))};
  std::vector<int> point_label = {-1};
  std::vector<LabelEstimate> labels(2);
  labels[0] =
      Observed(shoulder_ + Eigen::Vector3d(50, 0, 0), MarkerSource::kTrinocular, 3);
  InventoryStepStats stats;
  EXPECT_EQ(inventory.ClosestLimb(points, body_, history_, nullptr, &point_label, &labels,
                                  &stats),
            1);
  EXPECT_EQ(point_label[0], 1);
  EXPECT_EQ(labels[1].source, MarkerSource::kClosestLimb);
  EXPECT_EQ(labels[1].point, 0);
  EXPECT_TRUE(labels[1].flags & kFlagBinocularOnly);
  EXPECT_EQ(stats.rigidity_failures, 0);
}

TEST_F(ClosestLimbTest, RigidityTestRejectsAWrongCandidate) {
  const MarkerInventory inventory({}, InventoryOptions{});
  // The shoulder marker really sits 80 mm above its joint (the posture is
  // off); a reflection 40 mm below the elbow fits the elbow sphere and the
  // track, but is 420 mm from the shoulder marker: more than 300 + 50 + 40 + 10.
  std::vector<ReconstructedPoint> points = {Point(Eigen::Vector3d(0, 0, 1060))};
  std::vector<int> point_label = {-1};
  std::vector<LabelEstimate> labels(2);
  labels[0] = Observed(Eigen::Vector3d(0, 0, 1480), MarkerSource::kTrinocular, 3);
  InventoryStepStats stats;
  EXPECT_EQ(inventory.ClosestLimb(points, body_, history_, nullptr, &point_label, &labels,
                                  &stats),
            0);
  EXPECT_EQ(stats.rigidity_failures, 1);
  EXPECT_FALSE(labels[1].found);
  EXPECT_TRUE(labels[1].flags & kFlagRigidityFailure);
  EXPECT_EQ(point_label[0], -1);
  // Without the shoulder marker nothing contradicts it.
  std::vector<LabelEstimate> alone(2);
  EXPECT_EQ(inventory.ClosestLimb(points, body_, history_, nullptr, &point_label, &alone,
                                  &stats),
            1);
}

TEST_F(ClosestLimbTest, TwoDimensionalTrackingMustNotContradict) {
  const MarkerInventory inventory({}, InventoryOptions{});
  std::vector<ReconstructedPoint> points = {Point(Eigen::Vector3d(38, 0, 1090))};
  std::vector<int> point_label = {-1};
  std::vector<LabelEstimate> labels(2);
  // cam_1's centroid continues a centroid label 0 had in the frame before.
  CentroidLabels linked = {{-1}, {0}};
  InventoryStepStats stats;
  EXPECT_EQ(inventory.ClosestLimb(points, body_, history_, &linked, &point_label, &labels,
                                  &stats),
            0);
  EXPECT_EQ(stats.agreement_failures, 1);
  linked = {{1}, {-1}};  // agrees
  EXPECT_EQ(inventory.ClosestLimb(points, body_, history_, &linked, &point_label, &labels,
                                  &stats),
            1);
}

TEST_F(ClosestLimbTest, FarPointsAndOffSphereTracksNeverGetALabel) {
  const MarkerInventory inventory({}, InventoryOptions{});
  // A point 200 mm from the elbow: off every sphere.
  std::vector<ReconstructedPoint> points = {Point(Eigen::Vector3d(200, 0, 1100))};
  std::vector<int> point_label = {-1};
  std::vector<LabelEstimate> labels(2);
  EXPECT_EQ(inventory.ClosestLimb(points, body_, history_, nullptr, &point_label, &labels,
                                  nullptr),
            0);
  // Tracking handed label 1 that point: the guard takes it away.
  labels[1].SetFromPoint(points[0], 0, MarkerSource::kTracked);
  point_label[0] = 1;
  EXPECT_EQ(inventory.RejectOffBody(body_, &labels, &point_label), 1);
  EXPECT_FALSE(labels[1].found);
  EXPECT_TRUE(labels[1].flags & kFlagEnvelope);
  EXPECT_EQ(point_label[0], -1);
}

TEST(MarkerInventoryTest, BindingPullsAStrayMarkerAndLeavesReliableOnes) {
  const Eigen::Vector3d joint(0, 0, 1000);
  BodyState body;
  body.valid = true;
  body.anchors = {Anchor(0, joint, 60.0), Anchor(0, joint, 60.0), Anchor(0, joint, 60.0)};
  body.joint_in_world_mm = {joint};
  body.joint_parent = {-1};
  std::vector<LabelEstimate> labels = {
      Observed(joint + Eigen::Vector3d(90, 0, 0), MarkerSource::kBinocular, 2),
      Observed(joint + Eigen::Vector3d(0, 90, 0), MarkerSource::kTrinocular, 3),
      Observed(joint + Eigen::Vector3d(0, 0, 65), MarkerSource::kBinocular, 2)};
  InventoryOptions on;
  on.binding = true;
  const MarkerInventory inventory({}, on);
  EXPECT_EQ(inventory.Bind(body, &labels), 1);
  EXPECT_EQ(labels[0].source, MarkerSource::kBound);
  EXPECT_TRUE(labels[0].flags & kFlagBound);
  EXPECT_NEAR(
      (labels[0].position_in_world_mm - (joint + Eigen::Vector3d(60, 0, 0))).norm(), 0.0,
      1e-9);
  EXPECT_EQ(labels[1].source, MarkerSource::kTrinocular);
  EXPECT_NEAR(labels[1].position_in_world_mm.y(), 90.0, 1e-12);
  EXPECT_EQ(labels[2].source, MarkerSource::kBinocular);
  InventoryOptions off;
  off.binding = false;
  labels[0] = Observed(joint + Eigen::Vector3d(90, 0, 0), MarkerSource::kBinocular, 2);
  EXPECT_EQ(MarkerInventory({}, off).Bind(body, &labels), 0);
  EXPECT_EQ(labels[0].source, MarkerSource::kBinocular);
}

// One rigid segment at `origin` (identity rotation) carrying markers on one
// joint with reliable local offsets `offsets` (also their model positions).
BodyState RigidSegment(const Eigen::Vector3d& origin,
                       const std::vector<Eigen::Vector3d>& offsets) {
  BodyState body;
  body.valid = true;
  body.joint_in_world_mm = {origin};
  body.joint_parent = {-1};
  for (const Eigen::Vector3d& offset : offsets) {
    MarkerAnchor anchor = Anchor(0, origin, offset.norm());
    anchor.offset_reliable = true;
    anchor.offset_spread_mm = 1.0;
    anchor.model_in_world_mm = origin + offset;
    anchor.has_segment_frame = true;
    anchor.segment_origin_in_world_mm = origin;
    body.anchors.push_back(anchor);
  }
  return body;
}

// Labels found on points 0..n-1 at `positions`.
std::vector<LabelEstimate> OnPoints(const std::vector<Eigen::Vector3d>& positions) {
  std::vector<LabelEstimate> labels;
  for (size_t i = 0; i < positions.size(); ++i) {
    labels.push_back(Observed(positions[i], MarkerSource::kTrinocular, 3));
    labels.back().point = static_cast<int>(i);
  }
  return labels;
}

const std::vector<Eigen::Vector3d> kOffsets = {
    {100, 0, 0}, {0, 60, 0}, {0, 0, 120}, {-80, -40, 30}};

TEST(MarkerInventoryTest, FitCheckDropsASwapButKeepsMarkersThatMovedTogether) {
  const Eigen::Vector3d origin(0, 0, 1000);
  const BodyState before = RigidSegment(origin, kOffsets);
  std::vector<Eigen::Vector3d> seen;
  for (const Eigen::Vector3d& o : kOffsets) seen.push_back(origin + o);
  LabelHistory history(4);
  history.Push(OnPoints(seen), before);
  const MarkerInventory inventory({}, InventoryOptions{});

  // The segment moved 5 mm; tracking swapped labels 0 and 1.
  const Eigen::Vector3d step(5, 0, 0);
  const BodyState fitted = RigidSegment(origin + step, kOffsets);
  std::vector<Eigen::Vector3d> now = {seen[1] + step, seen[0] + step, seen[2] + step,
                                      seen[3] + step};
  std::vector<LabelEstimate> labels = OnPoints(now);
  std::vector<int> point_label = {0, 1, 2, 3};
  int vetoed = -1;
  EXPECT_EQ(inventory.RejectByFit(fitted, history, &labels, &point_label, &vetoed), 2);
  EXPECT_EQ(vetoed, 0);
  EXPECT_FALSE(labels[0].found);
  EXPECT_FALSE(labels[1].found);
  EXPECT_TRUE(labels[0].flags & kFlagFitRejected);
  EXPECT_TRUE(labels[2].found);
  EXPECT_TRUE(labels[3].found);
  EXPECT_EQ(point_label, (std::vector<int>{-1, -1, 2, 3}));

  // The fitted skeleton 60 mm off while every marker kept its distances to
  // the others: the fit is wrong, the labels stay.
  const BodyState wrong_fit = RigidSegment(origin + Eigen::Vector3d(0, 60, 0), kOffsets);
  std::vector<Eigen::Vector3d> moved;
  for (const Eigen::Vector3d& p : seen) moved.push_back(p + step);
  labels = OnPoints(moved);
  point_label = {0, 1, 2, 3};
  EXPECT_EQ(inventory.RejectByFit(wrong_fit, history, &labels, &point_label, &vetoed), 0);
  EXPECT_EQ(vetoed, 4);
  for (const LabelEstimate& l : labels) EXPECT_TRUE(l.found);

  InventoryOptions off;
  off.fit_check = false;
  labels = OnPoints(now);
  EXPECT_EQ(MarkerInventory({}, off).RejectByFit(fitted, history, &labels, &point_label),
            0);
}

// The fitted segment 60 mm off four markers tracking offers again and again
// in the same place (creeping 3 mm a frame), none measured the frame before:
// the fit rejects them three frames in a row, keeps them the fourth (counted
// as vetoed); a point 40 mm from the one rejected before starts afresh.
TEST(MarkerInventoryTest, AFitThatRejectsAPointInOnePlaceFrameAfterFrameGivesWay) {
  const Eigen::Vector3d origin(0, 0, 1000);
  const BodyState wrong_fit = RigidSegment(origin + Eigen::Vector3d(0, 60, 0), kOffsets);
  const LabelHistory history(4);
  const InventoryOptions options;
  ASSERT_EQ(options.fit_insist_frames, 3);
  const MarkerInventory inventory({}, options);
  FitRejectionStreaks streaks(4, options.fit_insist_frames, options.fit_insist_mm);
  auto frame = [&](const Eigen::Vector3d& shift, int* vetoed) {
    std::vector<Eigen::Vector3d> at;
    for (const Eigen::Vector3d& o : kOffsets) at.push_back(origin + o + shift);
    std::vector<LabelEstimate> labels = OnPoints(at);
    std::vector<int> point_label = {0, 1, 2, 3};
    const std::vector<uint8_t> insistent = streaks.Before(labels);
    const int dropped = inventory.RejectByFit(wrong_fit, history, &labels, &point_label,
                                              vetoed, nullptr, &insistent);
    streaks.After(labels);
    return dropped;
  };
  int vetoed = -1;
  for (int f = 0; f < 3; ++f) {
    EXPECT_EQ(frame(Eigen::Vector3d(3.0 * f, 0, 0), &vetoed), 4) << f;
    EXPECT_EQ(vetoed, 0);
    EXPECT_EQ(streaks.Streak(0), f + 1);
  }
  EXPECT_EQ(frame(Eigen::Vector3d(9, 0, 0), &vetoed), 0);
  EXPECT_EQ(vetoed, 4);
  EXPECT_EQ(streaks.Streak(0), 0);
  // Judged afresh: rejected again, the streak restarts.
  EXPECT_EQ(frame(Eigen::Vector3d(12, 0, 0), &vetoed), 4);
  EXPECT_EQ(streaks.Streak(0), 1);
  // Jumps of 40 mm never build a streak.
  for (int f = 0; f < 4; ++f) {
    EXPECT_EQ(frame(Eigen::Vector3d(12.0 + 40.0 * (f + 1), 0, 0), &vetoed), 4);
    EXPECT_EQ(streaks.Streak(0), 1);
  }
  // Off: never insistent.
  FitRejectionStreaks off(4, 0, options.fit_insist_mm);
  const std::vector<LabelEstimate> offered = OnPoints({origin, origin, origin, origin});
  const std::vector<LabelEstimate> rejected(4);
  for (int f = 0; f < 5; ++f) {
    EXPECT_EQ(off.Before(offered), (std::vector<uint8_t>(4, 0)));
    off.After(rejected);
  }
  EXPECT_EQ(off.Streak(0), 5);
}

TEST(MarkerInventoryTest, TheSegmentsChiralityExchangesTwoMirroredLabels) {
  // Labels 0 and 1 are mirror images across the segment's xz plane, as far
  // from its origin and from label 2 as each other: no distance tells them
  // apart, the rigid fit of the four points does.
  const Eigen::Vector3d origin(0, 0, 1000);
  const std::vector<Eigen::Vector3d> offsets = {{100, 60, 0}, {100, -60, 0}, {0, 0, 150}};
  const BodyState body = RigidSegment(origin, offsets);
  const MarkerInventory inventory({}, InventoryOptions{});
  std::vector<Eigen::Vector3d> at = {origin + offsets[0], origin + offsets[1],
                                     origin + offsets[2]};
  std::vector<LabelEstimate> labels = OnPoints(at);
  std::vector<int> point_label = {0, 1, 2};
  EXPECT_EQ(inventory.ResolveSegmentSwaps(body, &labels, &point_label), 0);
  // Tracking exchanged them (each on the other's point).
  labels = OnPoints({at[1], at[0], at[2]});
  labels[0].flags = kFlagBinocularOnly;
  point_label = {0, 1, 2};
  EXPECT_EQ(inventory.ResolveSegmentSwaps(body, &labels, &point_label), 1);
  EXPECT_NEAR((labels[0].position_in_world_mm - at[0]).norm(), 0.0, 1e-9);
  EXPECT_NEAR((labels[1].position_in_world_mm - at[1]).norm(), 0.0, 1e-9);
  EXPECT_EQ(labels[0].point, 1);
  EXPECT_EQ(point_label, (std::vector<int>{1, 0, 2}));
  EXPECT_EQ(labels[0].flags, kFlagBinocularOnly);  // each label keeps its flags
  EXPECT_EQ(labels[1].flags, kFlagNone);
  // With two of the three measured it cannot tell; nor with the check off.
  labels = OnPoints({at[1], at[0], at[2]});
  labels[2].source = MarkerSource::kMonocular;
  EXPECT_EQ(inventory.ResolveSegmentSwaps(body, &labels, &point_label), 0);
  labels = OnPoints({at[1], at[0], at[2]});
  InventoryOptions off;
  off.segment_swap_check = false;
  EXPECT_EQ(MarkerInventory({}, off).ResolveSegmentSwaps(body, &labels, &point_label), 0);
}

TEST(MarkerInventoryTest, AWristBarsExchangeIsFoundWithUnreliableOffsets) {
  // A forearm's wrist bar (two markers 150 mm apart) and a forearm marker
  // whose offsets spread 15 mm over calibration (the forearm twists): too
  // unreliable to place them, still enough to tell the bar's ends apart.
  const Eigen::Vector3d origin(0, 0, 1000);
  const std::vector<Eigen::Vector3d> offsets = {
      {75, 20, -280}, {-75, -10, -285}, {-35, -25, -120}};
  BodyState body = RigidSegment(origin, offsets);
  for (MarkerAnchor& anchor : body.anchors) {
    anchor.offset_reliable = false;
    anchor.offset_spread_mm = 15.0;
  }
  // The points as the twisted forearm holds them: 10 mm off the offsets.
  const std::vector<Eigen::Vector3d> at = {
      origin + offsets[0] + Eigen::Vector3d(0, 8, 6),
      origin + offsets[1] + Eigen::Vector3d(0, -8, 6),
      origin + offsets[2] + Eigen::Vector3d(6, 0, 8)};
  const MarkerInventory inventory({}, InventoryOptions{});
  std::vector<LabelEstimate> labels = OnPoints(at);
  std::vector<int> point_label = {0, 1, 2};
  EXPECT_EQ(inventory.ResolveSegmentSwaps(body, &labels, &point_label), 0);
  labels = OnPoints({at[1], at[0], at[2]});
  EXPECT_EQ(inventory.ResolveSegmentSwaps(body, &labels, &point_label), 1);
  EXPECT_EQ(point_label, (std::vector<int>{1, 0, 2}));
  EXPECT_NEAR((labels[0].position_in_world_mm - at[0]).norm(), 0.0, 1e-9);
  // Offsets spreading more than segment_swap_max_spread_mm take no part.
  InventoryOptions strict;
  strict.segment_swap_max_spread_mm = 10.0;
  labels = OnPoints({at[1], at[0], at[2]});
  point_label = {0, 1, 2};
  EXPECT_EQ(MarkerInventory({}, strict).ResolveSegmentSwaps(body, &labels, &point_label),
            0);
}

TEST(MarkerInventoryTest, CalibratedDistancesExchangeLabelsOfTwoSegments) {
  // A wrist bar (labels 0 and 1, 150 mm apart) on the forearm and a finger
  // marker (label 2) on the hand, 97 mm from the bar's end 0, as the
  // calibration motion kept them; the finger's distance to the bar's end 1
  // changes with the wrist, so no segment's chirality and no pair ties them.
  const std::vector<std::vector<RigidPartner>> partners = {
      {{1, 150.0, 1.5}, {2, 97.0, 4.0}}, {{0, 150.0, 1.5}}, {{0, 97.0, 4.0}}};
  const std::vector<Eigen::Vector3d> at = {
      {0, 0, 1000}, {150, 0, 1000}, {60, 76.2, 1000}};  // |at[2] - at[0]| = 97
  const MarkerInventory inventory({}, InventoryOptions{});
  std::vector<LabelEstimate> labels = OnPoints(at);
  std::vector<int> point_label = {0, 1, 2};
  EXPECT_EQ(inventory.ResolvePairSwaps(partners, &labels, &point_label), 0);
  // Tracking exchanged the bar's end 1 and the finger.
  labels = OnPoints({at[0], at[2], at[1]});
  labels[2].flags = kFlagBinocularOnly;
  EXPECT_EQ(inventory.ResolvePairSwaps(partners, &labels, &point_label), 1);
  EXPECT_NEAR((labels[1].position_in_world_mm - at[1]).norm(), 0.0, 1e-9);
  EXPECT_NEAR((labels[2].position_in_world_mm - at[2]).norm(), 0.0, 1e-9);
  EXPECT_EQ(point_label, (std::vector<int>{0, 2, 1}));
  EXPECT_EQ(labels[2].flags, kFlagBinocularOnly);  // each label keeps its flags
  // With the bar's end 0 not measured nothing tells; nor with the check off.
  labels = OnPoints({at[0], at[2], at[1]});
  labels[0].source = MarkerSource::kPredicted;
  point_label = {0, 1, 2};
  EXPECT_EQ(inventory.ResolvePairSwaps(partners, &labels, &point_label), 0);
  InventoryOptions off;
  off.pair_swap_check = false;
  labels = OnPoints({at[0], at[2], at[1]});
  EXPECT_EQ(MarkerInventory({}, off).ResolvePairSwaps(partners, &labels, &point_label),
            0);
}

TEST(MarkerInventoryTest, ADistancesDriftPastTheirToleranceIsNoSwap) {
  // HDM05 bd's left wrist bar, frame 1001 of frames 4200-: its ends A (label
  // 0) and B (1) nearly as far from the forearm's marker R (2) and the elbow
  // E (3), whose calibrated distances the forearm's twist in this motion
  // takes just past their tolerance. Exchanged they all hold, but hardly
  // better: the RMS miss falls 12.3 -> 10.6 mm, which is no swap.
  const std::vector<std::vector<RigidPartner>> partners = {
      {{1, 133.4, 0.85}, {2, 131.6, 1.6}, {3, 249.4, 4.2}},
      {{0, 133.4, 0.85}, {2, 122.2, 2.2}, {3, 255.1, 3.2}},
      {{0, 131.6, 1.6}, {1, 122.2, 2.2}},
      {{0, 249.4, 4.2}, {1, 255.1, 3.2}}};
  // The point at distances `da` from A and `db` from B, on one side of AB.
  const double base = 129.7;
  auto apex = [&](double da, double db, double side) {
    const double x = (da * da - db * db + base * base) / (2.0 * base);
    return Eigen::Vector3d(x, side * std::sqrt(da * da - x * x), 1000.0);
  };
  const std::vector<Eigen::Vector3d> at = {
      {0, 0, 1000}, {base, 0, 1000}, apex(118.2, 139.3, 1.0), apex(242.1, 263.7, -1.0)};
  std::vector<LabelEstimate> labels = OnPoints(at);
  std::vector<int> point_label = {0, 1, 2, 3};
  EXPECT_EQ(MarkerInventory({}, InventoryOptions{})
                .ResolvePairSwaps(partners, &labels, &point_label),
            0);
  EXPECT_EQ(labels[0].position_in_world_mm, at[0]);
  // Without the gain asked, the two misses past tolerance exchange them.
  InventoryOptions no_gain;
  no_gain.pair_swap_gain = 0.0;
  EXPECT_EQ(
      MarkerInventory({}, no_gain).ResolvePairSwaps(partners, &labels, &point_label), 1);
  EXPECT_EQ(labels[0].position_in_world_mm, at[1]);
}

TEST(MarkerInventoryTest, ALostBarEndAndItsPartnersTakeThePointsTheirDistancesFit) {
  // Wrist bar ends A (label 0) and B (1), finger F (2); the calibration kept
  // A-B at 150 mm and A-F at 97 mm. A is lost (the skeleton expects it 40 mm
  // off), F took A's point and B took F's; B's own point is anonymous.
  const std::vector<std::vector<RigidPartner>> partners = {
      {{1, 150.0, 1.5}, {2, 97.0, 4.0}}, {{0, 150.0, 1.5}}, {{0, 97.0, 4.0}}};
  const Eigen::Vector3d a(0, 0, 1000), b(150, 0, 1000), f(60, 76.2, 1000);
  std::vector<ReconstructedPoint> points(3);
  const std::vector<Eigen::Vector3d> at = {a, b, f};
  for (int i = 0; i < 3; ++i) {
    points[i].position_in_world_mm = at[i];
    for (int c = 0; c < 2 + i % 2; ++c) points[i].centroids.push_back({c, i});
  }
  const Eigen::Vector3d origin(0, 0, 900);
  auto body_expecting_a_at = [&](const Eigen::Vector3d& expected) {
    return RigidSegment(origin, {expected - origin, b - origin, f - origin});
  };
  auto swapped = [&](std::vector<int>* point_label) {
    std::vector<LabelEstimate> labels(3);
    labels[1].SetFromPoint(points[2], 2, MarkerSource::kTrinocular);
    labels[2].SetFromPoint(points[0], 0, MarkerSource::kTracked);
    labels[2].flags = kFlagBinocularOnly;
    *point_label = {2, -1, 1};
    return labels;
  };
  const LabelHistory history(3);
  const MarkerInventory inventory({}, InventoryOptions{});
  std::vector<int> point_label;
  std::vector<LabelEstimate> labels = swapped(&point_label);
  EXPECT_EQ(inventory.ReassignByPairs(
                points, partners, body_expecting_a_at(a + Eigen::Vector3d(30, 25, 10)),
                history, &labels, &point_label),
            3);
  EXPECT_EQ(point_label, (std::vector<int>{0, 1, 2}));
  for (int l = 0; l < 3; ++l) {
    EXPECT_TRUE(labels[l].found);
    EXPECT_EQ(labels[l].point, l);
    EXPECT_NEAR((labels[l].position_in_world_mm - at[l]).norm(), 0.0, 1e-9);
  }
  EXPECT_EQ(labels[0].source, MarkerSource::kTracked);      // F's estimate moved to A
  EXPECT_EQ(labels[1].source, MarkerSource::kClosestLimb);  // an anonymous point
  EXPECT_EQ(labels[2].source, MarkerSource::kTrinocular);
  EXPECT_EQ(labels[2].flags, kFlagBinocularOnly);  // each label keeps its flags
  EXPECT_EQ(labels[0].flags, kFlagNone);
  // Nothing when A's point is farther than the gate from where it is
  // expected, nor with the reassignment off.
  labels = swapped(&point_label);
  EXPECT_EQ(inventory.ReassignByPairs(points, partners,
                                      body_expecting_a_at(a + Eigen::Vector3d(0, 0, 90)),
                                      history, &labels, &point_label),
            0);
  EXPECT_EQ(point_label, (std::vector<int>{2, -1, 1}));
  InventoryOptions off;
  off.pair_reassign = false;
  EXPECT_EQ(MarkerInventory({}, off).ReassignByPairs(
                points, partners, body_expecting_a_at(a), history, &labels, &point_label),
            0);
  // A distance met only loosely (A's point 16 mm off the finger's 97 mm) is
  // no evidence to move labels by.
  std::vector<ReconstructedPoint> loose = points;
  loose[0].position_in_world_mm = a + Eigen::Vector3d(0, -20, 0);
  labels = swapped(&point_label);
  labels[2].position_in_world_mm = loose[0].position_in_world_mm;
  EXPECT_EQ(inventory.ReassignByPairs(loose, partners, body_expecting_a_at(a), history,
                                      &labels, &point_label),
            0);
}

TEST(MarkerInventoryTest, CalibratedDistancesThisCaptureConfirmsRefineAPlacement) {
  // Label 0 lost, its offset unreliable (the skeleton places it 25 mm off);
  // labels 1 and 2 measured, 100 mm from it in the calibration.
  const Eigen::Vector3d truth(0, 0, 1000);
  const std::vector<Eigen::Vector3d> partner_at = {truth + Eigen::Vector3d(100, 0, 0),
                                                   truth + Eigen::Vector3d(0, 100, 0)};
  BodyState body =
      RigidSegment(Eigen::Vector3d(0, 0, 900),
                   {truth + Eigen::Vector3d(25, 0, 0) - Eigen::Vector3d(0, 0, 900),
                    partner_at[0] - Eigen::Vector3d(0, 0, 900),
                    partner_at[1] - Eigen::Vector3d(0, 0, 900)});
  body.anchors[0].offset_reliable = false;
  body.anchors[0].offset_spread_mm = 15.0;
  std::vector<std::vector<RigidPartner>> pairs = {
      {{1, 100.0, 1.0}, {2, 100.0, 1.0}}, {{0, 100.0, 1.0}}, {{0, 100.0, 1.0}}};
  InventoryOptions on;
  on.calibrated_placement_sigma_mm = 4.0;
  const MarkerInventory inventory({}, on);
  const LabelHistory history(3);
  auto placed_error = [&]() {
    std::vector<LabelEstimate> labels = OnPoints({truth, partner_at[0], partner_at[1]});
    labels[0] = LabelEstimate{};
    EXPECT_EQ(inventory.PlaceFromModel(body, history, {0}, &labels, nullptr, &pairs), 1);
    return (labels[0].position_in_world_mm - truth).norm();
  };
  // Not measured in this capture yet: the skeleton's placement stands.
  EXPECT_NEAR(placed_error(), 25.0, 1e-6);
  // Ten frames measured the pairs at their calibrated distances.
  for (int f = 0; f < 10; ++f)
    UpdateRigidPartners(OnPoints({truth, partner_at[0], partner_at[1]}), &pairs);
  EXPECT_EQ(pairs[0][0].seen, 10);
  EXPECT_NEAR(pairs[0][0].seen_mean_mm, 100.0, 1e-9);
  EXPECT_LT(placed_error(), 5.0);
  // Measured 17 mm longer than calibrated (the calibration's motion did not
  // show this one's): not used.
  for (std::vector<RigidPartner>& of_label : pairs)
    for (RigidPartner& p : of_label) p.seen = 0;
  for (int f = 0; f < 10; ++f) {
    UpdateRigidPartners(
        OnPoints({truth + Eigen::Vector3d(0, 0, 60), partner_at[0], partner_at[1]}),
        &pairs);
  }
  EXPECT_TRUE(pairs[0][0].Contradicted(10, 6.0));
  EXPECT_NEAR(placed_error(), 25.0, 1e-6);
  // Nor with the refinement off (the default).
  const InventoryOptions off;
  for (std::vector<RigidPartner>& of_label : pairs)
    for (RigidPartner& p : of_label) p.seen = 0;
  for (int f = 0; f < 10; ++f)
    UpdateRigidPartners(OnPoints({truth, partner_at[0], partner_at[1]}), &pairs);
  std::vector<LabelEstimate> labels = OnPoints({truth, partner_at[0], partner_at[1]});
  labels[0] = LabelEstimate{};
  MarkerInventory({}, off).PlaceFromModel(body, history, {0}, &labels, nullptr, &pairs);
  EXPECT_NEAR((labels[0].position_in_world_mm - truth).norm(), 25.0, 1e-6);
}

TEST(MarkerInventoryTest, FitIdentifiesAnonymousPointsNearModelPositions) {
  const Eigen::Vector3d origin(0, 0, 1000);
  const BodyState fitted = RigidSegment(origin, kOffsets);
  const LabelHistory history(4);
  const MarkerInventory inventory({}, InventoryOptions{});
  auto point = [](const Eigen::Vector3d& p, int cameras) {
    ReconstructedPoint q;
    q.position_in_world_mm = p;
    for (int c = 0; c < cameras; ++c) q.centroids.push_back({c, 0});
    return q;
  };
  // Label 0 missing, label 1 predicted, labels 2 and 3 found on points 0, 1.
  std::vector<LabelEstimate> labels(4);
  labels[1].found = true;
  labels[1].source = MarkerSource::kPredicted;
  labels[1].flags = kFlagPredicted;
  labels[2] = Observed(origin + kOffsets[2], MarkerSource::kTrinocular, 3);
  labels[2].point = 0;
  labels[3] = Observed(origin + kOffsets[3], MarkerSource::kTrinocular, 3);
  labels[3].point = 1;
  const std::vector<ReconstructedPoint> points = {
      point(origin + kOffsets[2], 3), point(origin + kOffsets[3], 3),
      point(origin + kOffsets[0] + Eigen::Vector3d(4, 3, 0), 3),  // label 0's
      point(origin + kOffsets[1] + Eigen::Vector3d(0, 2, 0), 2),  // two cameras
      point(origin + Eigen::Vector3d(0, 0, 500), 4)};             // far from all
  std::vector<int> point_label = {2, 3, -1, -1, -1};
  EXPECT_EQ(inventory.IdentifyByFit(points, fitted, history, &point_label, &labels), 1);
  EXPECT_TRUE(labels[0].found);
  EXPECT_EQ(labels[0].point, 2);
  EXPECT_EQ(labels[0].source, MarkerSource::kClosestLimb);
  EXPECT_EQ(point_label[2], 0);
  // A two-camera point is no one's; label 1 stays predicted.
  EXPECT_EQ(labels[1].source, MarkerSource::kPredicted);
  EXPECT_EQ(point_label[3], -1);
  EXPECT_EQ(point_label[4], -1);

  // A point halfway between two labels' model positions is ambiguous.
  const BodyState close = RigidSegment(origin, {{30, 0, 0}, {-30, 0, 0}});
  std::vector<LabelEstimate> two(2);
  std::vector<int> free = {-1};
  EXPECT_EQ(inventory.IdentifyByFit({point(origin + Eigen::Vector3d(0, 1, 0), 3)}, close,
                                    LabelHistory(2), &free, &two),
            0);
  EXPECT_FALSE(two[0].found);
  EXPECT_FALSE(two[1].found);
}

TEST(MarkerInventoryTest, FitLeavesAPointAnotherMissingLabelNearlyAsNearWants) {
  // Label 0's model position 18 mm from the point (within its 23 mm gate),
  // label 1's 26 mm (beyond its own gate, and beyond the 5 mm of ambiguity,
  // but within 1.6 times 18): a toe and a fifth metatarsal the fitted foot
  // turned; the point is nobody's.
  const Eigen::Vector3d origin(0, 0, 1000);
  const BodyState fitted = RigidSegment(origin, {{0, 0, 0}, {44, 0, 0}});
  auto point = [&](double x) {
    ReconstructedPoint q;
    q.position_in_world_mm = origin + Eigen::Vector3d(x, 0, 0);
    q.centroids = {{0, 0}, {1, 0}, {2, 0}};
    return q;
  };
  auto identify = [&](const InventoryOptions& options, double x) {
    std::vector<LabelEstimate> labels(2);
    std::vector<int> free = {-1};
    MarkerInventory({}, options)
        .IdentifyByFit({point(x)}, fitted, LabelHistory(2), &free, &labels);
    return free[0];
  };
  InventoryOptions options;
  EXPECT_EQ(identify(options, 18.0), -1);
  // Nearer label 0 than 1.6 times: it is label 0's.
  EXPECT_EQ(identify(options, 10.0), 0);
  options.fit_rival_ratio = 0.0;
  EXPECT_EQ(identify(options, 18.0), 0);
}

TEST_F(ClosestLimbTest, ALabelCarriedOnFromAPlacedPositionMustKeepTheLimbRigid) {
  const MarkerInventory inventory({}, InventoryOptions{});
  // f-1: the shoulder marker measured, the elbow marker placed by the model.
  std::vector<LabelEstimate> before(2);
  before[0] =
      Observed(shoulder_ + Eigen::Vector3d(50, 0, 0), MarkerSource::kTrinocular, 3);
  before[1].found = true;
  before[1].position_in_world_mm = Eigen::Vector3d(20, 0, 1080);
  before[1].source = MarkerSource::kPredicted;
  history_.Push(before, {shoulder_, elbow_});
  // 3-D tracking carried the elbow label on from there onto a neighbour's
  // point 420 mm from the shoulder marker (more than 300 + 50 + 40 + 10).
  std::vector<ReconstructedPoint> points = {Point(Eigen::Vector3d(0, 0, 1480)),
                                            Point(Eigen::Vector3d(0, 0, 1060))};
  std::vector<LabelEstimate> labels(2);
  labels[0].SetFromPoint(points[0], 0, MarkerSource::kTracked);
  labels[0].position_in_world_mm = Eigen::Vector3d(0, 0, 1480);
  labels[1].SetFromPoint(points[1], 1, MarkerSource::kTracked);
  std::vector<int> point_label = {0, 1};
  EXPECT_EQ(inventory.CheckReacquired(body_, history_, &labels, &point_label), 1);
  EXPECT_TRUE(labels[0].found);  // measured in f-1: not a re-acquisition
  EXPECT_FALSE(labels[1].found);
  EXPECT_TRUE(labels[1].flags & kFlagRigidityFailure);
  EXPECT_EQ(point_label, (std::vector<int>{0, -1}));

  // A point the rigidity allows stays; so does everything with the check off.
  labels[1] = LabelEstimate{};
  points[1] = Point(Eigen::Vector3d(38, 0, 1090));
  labels[1].SetFromPoint(points[1], 1, MarkerSource::kTracked);
  point_label = {0, 1};
  EXPECT_EQ(inventory.CheckReacquired(body_, history_, &labels, &point_label), 0);
  EXPECT_TRUE(labels[1].found);
  points[1] = Point(Eigen::Vector3d(0, 0, 1060));
  labels[1].SetFromPoint(points[1], 1, MarkerSource::kTracked);
  InventoryOptions off;
  off.reacquisition_check = false;
  EXPECT_EQ(
      MarkerInventory({}, off).CheckReacquired(body_, history_, &labels, &point_label),
      0);
  EXPECT_TRUE(labels[1].found);
  // The shoulder label judges only when it was tracked on from a measured
  // point: placed in f-1 too, it does not.
  before[0].source = MarkerSource::kPredicted;
  history_.Push(before, {shoulder_, elbow_});
  EXPECT_EQ(inventory.CheckReacquired(body_, history_, &labels, &point_label), 0);
}

// A wrist bar's end not in the seed (never measured in the capture) is first
// carried from its placed position onto the hand marker's point: 70 mm from
// the bar's other end, where the calibration motion kept 150 +- 2 mm. The
// segment rigidity test allows it (both within 160 mm of their joint); the
// calibrated distance does not.
TEST(MarkerInventoryTest, AnUnseededLabelsFirstPointKeepsItsCalibratedDistances) {
  const Eigen::Vector3d origin(0, 0, 1000);
  const std::vector<Eigen::Vector3d> offsets = {{75, 0, 0}, {-75, 0, 0}, {0, 0, -100}};
  BodyState body = RigidSegment(origin, offsets);
  for (MarkerAnchor& anchor : body.anchors) anchor.offset_reliable = false;
  std::vector<std::vector<RigidPartner>> calibrated(3);
  calibrated[0].push_back({1, 150.0, 2.0});
  calibrated[1].push_back({0, 150.0, 2.0});
  std::vector<Eigen::Vector3d> at = {origin + offsets[0], origin + offsets[1],
                                     origin + offsets[2]};
  // f-1: the bar's end placed, the other two measured.
  std::vector<LabelEstimate> before = OnPoints(at);
  before[0].source = MarkerSource::kPredicted;
  before[0].point = -1;
  before[0].centroids.clear();
  LabelHistory history(3);
  history.Push(before, body);
  const MarkerInventory inventory({}, InventoryOptions{});
  auto carried_to = [&](const Eigen::Vector3d& p) {
    std::vector<Eigen::Vector3d> now = at;
    now[0] = p;
    std::vector<LabelEstimate> labels = OnPoints(now);
    labels[0].source = MarkerSource::kTracked;
    return labels;
  };
  const Eigen::Vector3d on_hand = origin + Eigen::Vector3d(-33, 0, -56);  // 70 mm from 1
  ASSERT_NEAR((on_hand - at[1]).norm(), 70.0, 1.0);
  std::vector<LabelEstimate> labels = carried_to(on_hand);
  std::vector<int> point_label = {0, 1, 2};
  EXPECT_EQ(inventory.CheckReacquired(body, history, &labels, &point_label, &calibrated),
            1);
  EXPECT_FALSE(labels[0].found);
  EXPECT_TRUE(labels[0].flags & kFlagRigidityFailure);
  EXPECT_EQ(point_label, (std::vector<int>{-1, 1, 2}));
  // Without the calibrated distances, or with no slack asked, it stays; so
  // does the end on its own place, 150 mm from the other.
  labels = carried_to(on_hand);
  point_label = {0, 1, 2};
  EXPECT_EQ(inventory.CheckReacquired(body, history, &labels, &point_label), 0);
  InventoryOptions not_asked;
  not_asked.first_sighting_slack_mm = 0.0;
  EXPECT_EQ(MarkerInventory({}, not_asked)
                .CheckReacquired(body, history, &labels, &point_label, &calibrated),
            0);
  labels = carried_to(at[0]);
  EXPECT_EQ(inventory.CheckReacquired(body, history, &labels, &point_label, &calibrated),
            0);
  // Measured once in the capture, its own record decides (the segment
  // rigidity test only): the calibrated distance is not asked again.
  LabelHistory seen_once(3);
  seen_once.Push(OnPoints(at), body);
  seen_once.Push(before, body);
  labels = carried_to(on_hand);
  point_label = {0, 1, 2};
  EXPECT_EQ(
      inventory.CheckReacquired(body, seen_once, &labels, &point_label, &calibrated), 0);
}

TEST(MarkerInventoryTest, ModelPositionRidesTheSegmentUnlessItLeftTheModel) {
  const Eigen::Vector3d origin(0, 0, 1000);
  const BodyState body = RigidSegment(origin, kOffsets);
  const MarkerInventory inventory({}, InventoryOptions{});
  // No history: the model position.
  LabelHistory history(4);
  EXPECT_NEAR(
      (*inventory.ModelPosition(0, body, history) - (origin + kOffsets[0])).norm(), 0.0,
      1e-9);
  // Seen 10 mm off the model: where the segment carries it.
  std::vector<Eigen::Vector3d> seen;
  for (const Eigen::Vector3d& o : kOffsets) seen.push_back(origin + o);
  seen[0] += Eigen::Vector3d(0, 10, 0);
  seen[1] += Eigen::Vector3d(0, 0, 80);  // a wrong point, far off the model
  history.Push(OnPoints(seen), body);
  const BodyState moved = RigidSegment(origin + Eigen::Vector3d(50, 0, 0), kOffsets);
  EXPECT_NEAR((*inventory.ModelPosition(0, moved, history) -
               (seen[0] + Eigen::Vector3d(50, 0, 0)))
                  .norm(),
              0.0, 1e-9);
  EXPECT_NEAR(
      (*inventory.ModelPosition(1, moved, history) - moved.anchors[1].model_in_world_mm)
          .norm(),
      0.0, 1e-9);
}

TEST(MarkerInventoryTest, AnUnreliableOffsetStillBoundsADriftingLabel) {
  const Eigen::Vector3d origin(0, 0, 1000);
  BodyState body = RigidSegment(origin, kOffsets);
  // Label 0's offset is unreliable (spread 10 mm > the 8 mm of the tracker),
  // but known: a label far off it sits on a wrong point.
  body.anchors[0].offset_reliable = false;
  body.anchors[0].offset_spread_mm = 10.0;
  const MarkerInventory inventory({}, InventoryOptions{});
  std::vector<Eigen::Vector3d> seen;
  for (const Eigen::Vector3d& o : kOffsets) seen.push_back(origin + o);
  // Recorded 30 mm off its offset: where the segment carries it.
  LabelHistory history(4);
  seen[0] += Eigen::Vector3d(0, 30, 0);
  history.Push(OnPoints(seen), body);
  EXPECT_NEAR((*inventory.ModelPosition(0, body, history) - seen[0]).norm(), 0.0, 1e-9);
  std::vector<LabelEstimate> labels = OnPoints(seen);
  std::vector<int> point_label = {0, 1, 2, 3};
  EXPECT_EQ(inventory.RejectByFit(body, history, &labels, &point_label), 0);
  // A wrong point drifted 160 mm away in small steps, each within the
  // frame-to-frame check, while the segment's other markers were unseen:
  // beyond 2 x 45 + 3 x 10 mm of the offset, the label is dropped and the
  // model no longer carries the drifted local position.
  LabelHistory drifted(4);
  for (int step = 1; step <= 16; ++step) {
    seen[0] = origin + kOffsets[0] + Eigen::Vector3d(0, 10.0 * step, 0);
    labels = OnPoints(seen);
    for (int l = 1; l < 4; ++l) labels[l] = LabelEstimate{};
    point_label = {0, -1, -1, -1};
    const int dropped = inventory.RejectByFit(body, drifted, &labels, &point_label);
    EXPECT_EQ(dropped, 10.0 * step > 120.0 ? 1 : 0) << "step " << step;
    labels = OnPoints(seen);
    for (int l = 1; l < 4; ++l) labels[l] = LabelEstimate{};
    drifted.Push(labels, body);
  }
  EXPECT_NEAR(
      (*inventory.ModelPosition(0, body, drifted) - body.anchors[0].model_in_world_mm)
          .norm(),
      0.0, 1e-9);
}

// The whole skeleton's fit left a segment off its measured markers (turned
// 0.3 rad and shifted 25 mm): a placed label follows the rigid motion of
// its segment's other markers, as a rigid-body fill would, not the fit.
TEST(MarkerInventoryTest, APlacedLabelFollowsItsSegmentsMeasuredMarkers) {
  const Eigen::Vector3d origin(0, 0, 1000);
  const BodyState fitted = RigidSegment(origin, kOffsets);
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).matrix();
  const Eigen::Vector3d shift(20, -10, 12);
  auto truth = [&](int l) {
    return Eigen::Vector3d(turn * (origin + kOffsets[l]) + shift);
  };
  std::vector<Eigen::Vector3d> seen;
  for (int l = 0; l < 4; ++l) seen.push_back(truth(l));
  std::vector<LabelEstimate> labels = OnPoints(seen);
  labels[0] = LabelEstimate{};
  const MarkerInventory inventory({}, InventoryOptions{});
  const std::optional<Eigen::Vector3d> filled =
      inventory.SegmentFilled(0, fitted, labels);
  ASSERT_TRUE(filled.has_value());
  EXPECT_NEAR((*filled - truth(0)).norm(), 0.0, 1e-6);
  EXPECT_EQ(
      inventory.PlaceFromModel(fitted, LabelHistory(4), {0}, &labels, nullptr, nullptr),
      1);
  EXPECT_EQ(labels[0].source, MarkerSource::kPredicted);
  EXPECT_NEAR((labels[0].position_in_world_mm - truth(0)).norm(), 0.0, 1e-6);

  // Switched off: the fitted skeleton's position, 28 mm away.
  InventoryOptions off;
  off.segment_fill = false;
  labels[0] = LabelEstimate{};
  EXPECT_FALSE(MarkerInventory({}, off).SegmentFilled(0, fitted, labels).has_value());
  MarkerInventory({}, off).PlaceFromModel(fitted, LabelHistory(4), {0}, &labels, nullptr,
                                          nullptr);
  EXPECT_NEAR((labels[0].position_in_world_mm - (origin + kOffsets[0])).norm(), 0.0,
              1e-9);
  EXPECT_GT((truth(0) - (origin + kOffsets[0])).norm(), 25.0);

  // Two measured markers do not tell the segment's motion; a measured one
  // 10 mm off its place (a wrong point) fails the rigid fit.
  labels[0] = LabelEstimate{};
  std::vector<LabelEstimate> two = labels;
  two[3] = LabelEstimate{};
  EXPECT_FALSE(inventory.SegmentFilled(0, fitted, two).has_value());
  std::vector<LabelEstimate> wrong = labels;
  wrong[2].position_in_world_mm += Eigen::Vector3d(0, 10, 0);
  EXPECT_FALSE(inventory.SegmentFilled(0, fitted, wrong).has_value());
  // A placed or monocular label is no measured marker of the segment.
  std::vector<LabelEstimate> monocular = labels;
  monocular[1].source = MarkerSource::kMonocular;
  EXPECT_FALSE(inventory.SegmentFilled(0, fitted, monocular).has_value());

  // The fitted skeleton identifies the label's anonymous point by the same
  // expected position: 28 mm from the fit's, beyond its 20 + 3 x 1 mm gate.
  auto points = [&]() {
    std::vector<ReconstructedPoint> out(4);
    for (int i = 0; i < 4; ++i) {
      out[i].position_in_world_mm = seen[i];
      for (int c = 0; c < 3; ++c) out[i].centroids.push_back({c, i});
    }
    return out;
  };
  for (const bool fill : {true, false}) {
    InventoryOptions options;
    options.segment_fill = fill;
    std::vector<LabelEstimate> found = labels;
    found[0] = LabelEstimate{};
    std::vector<int> point_label = {-1, 1, 2, 3};
    EXPECT_EQ(MarkerInventory({}, options)
                  .IdentifyByFit(points(), fitted, LabelHistory(4), &point_label, &found),
              fill ? 1 : 0);
    EXPECT_EQ(point_label[0], fill ? 0 : -1);
  }

  // Its own local position seen in this capture rides the fitted segment as
  // before when it is within 30 mm of the fill (here 28 mm: the model
  // offsets may be biased where the capture's are not).
  LabelHistory history(4);
  std::vector<Eigen::Vector3d> before;
  for (const Eigen::Vector3d& o : kOffsets) before.push_back(origin + o);
  before[0] += Eigen::Vector3d(0, 6, 0);
  history.Push(OnPoints(before), fitted);
  inventory.PlaceFromModel(fitted, history, {0}, &labels, nullptr, nullptr);
  EXPECT_NEAR((labels[0].position_in_world_mm - before[0]).norm(), 0.0, 1e-9);
  // ... unless the fitted segment carries it farther than 30 mm from the
  // fill: the fit is then off the segment's markers (here 50 mm more).
  const BodyState fitted_off =
      RigidSegment(origin + Eigen::Vector3d(-50, 0, 0), kOffsets);
  labels[0] = LabelEstimate{};
  inventory.PlaceFromModel(fitted_off, history, {0}, &labels, nullptr, nullptr);
  EXPECT_NEAR((labels[0].position_in_world_mm - truth(0)).norm(), 0.0, 1e-6);
}

// A joint walking and bobbing; a marker 60 mm from it turning slowly about it.
struct Walk {
  static Eigen::Vector3d Joint(int f) {
    return Eigen::Vector3d(8.0 * f, 300.0 * std::sin(0.05 * f),
                           1000.0 + 40.0 * std::sin(0.15 * f));
  }
  static Eigen::Vector3d Marker(int f) {
    const double a = 0.003 * f;
    return Joint(f) + 60.0 * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
  }
};

// Runs frames 0..39 with the marker observed in 0..9 only; returns the worst
// error over the occluded frames.
double RunOcclusion(bool offset_reliable, std::vector<LabelEstimate>* last,
                    bool segment_frames = false) {
  const MarkerInventory inventory({}, InventoryOptions{});
  LabelHistory history(1);
  double worst_mm = 0.0;
  for (int f = 0; f < 40; ++f) {
    BodyState body;
    body.valid = true;
    body.anchors = {Anchor(0, Walk::Joint(f), 60.0)};
    body.anchors[0].offset_reliable = offset_reliable;
    body.anchors[0].offset_spread_mm = 1.0;
    body.anchors[0].model_in_world_mm = Walk::Marker(f);
    body.joint_in_world_mm = {Walk::Joint(f)};
    body.joint_parent = {-1};
    if (segment_frames) {
      // The segment turns with the marker about the joint.
      body.anchors[0].has_segment_frame = true;
      body.anchors[0].world_from_segment =
          Eigen::AngleAxisd(0.003 * f, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      body.anchors[0].segment_origin_in_world_mm = Walk::Joint(f);
    }
    std::vector<LabelEstimate> labels(1);
    if (f < 10) {
      labels[0] = Observed(Walk::Marker(f), MarkerSource::kTrinocular, 3);
    } else {
      std::vector<int> deferred;
      inventory.Predict(body, history, &labels, &deferred);
      inventory.PlaceFromModel(body, history, deferred, &labels);
      EXPECT_TRUE(labels[0].found);
      EXPECT_EQ(labels[0].source, MarkerSource::kPredicted);
      EXPECT_TRUE(labels[0].flags & kFlagPredicted);
      EXPECT_LE((labels[0].position_in_world_mm - Walk::Joint(f)).norm(),
                1.5 * 60.0 + 1e-9);
      worst_mm =
          std::max(worst_mm, (labels[0].position_in_world_mm - Walk::Marker(f)).norm());
    }
    if (segment_frames) {
      history.Push(labels, body);
    } else {
      history.Push(labels, {Walk::Joint(f)});
    }
    *last = labels;
  }
  return worst_mm;
}

TEST(MarkerInventoryTest, PredictionKeepsAMarkerThroughALongOcclusion) {
  std::vector<LabelEstimate> last;
  // With a reliable local offset the fitted skeleton places it (exactly here).
  EXPECT_LT(RunOcclusion(true, &last), 0.5);
  // Without one it rides along with its joint: the slow turn (0.09 rad over
  // the gap) is what it misses.
  const double worst = RunOcclusion(false, &last);
  EXPECT_LT(worst, 6.0);
  // Where the marker was last seen in its segment's frame, it rides with the
  // segment (exactly, once past the first frames of kinematic prediction).
  EXPECT_LT(RunOcclusion(false, &last, true), 0.2);
  // Plain constant-acceleration extrapolation over the same gap goes astray.
  Eigen::Vector3d p3 = Walk::Marker(7), p2 = Walk::Marker(8), p1 = Walk::Marker(9);
  double naive_worst = 0.0;
  for (int f = 10; f < 40; ++f) {
    const Eigen::Vector3d p = PredictConstantAcceleration(p3, p2, p1);
    naive_worst = std::max(naive_worst, (p - Walk::Marker(f)).norm());
    p3 = p2;
    p2 = p1;
    p1 = p;
  }
  EXPECT_GT(naive_worst, 3.0 * worst);
}

TEST(MarkerInventoryTest, AMarkerWithoutAnchorIsPredictedOnlyBriefly) {
  // Calibration never saw the marker: no joint sphere binds its prediction.
  // Seen accelerating for three frames, then lost: extrapolated for
  // unbound_prediction_frames, then missing rather than metres away.
  InventoryOptions options;
  options.unbound_prediction_frames = 3;
  const MarkerInventory inventory({}, options);
  LabelHistory history(1);
  const Eigen::Vector3d joint = Eigen::Vector3d::Zero();
  for (double x : {0.0, 10.0, 30.0}) {
    history.Push({Observed(Eigen::Vector3d(x, 0, 0), MarkerSource::kTrinocular, 3)},
                 {joint});
  }
  const BodyState no_model;  // not valid: no anchors
  std::vector<bool> found;
  for (int f = 0; f < 8; ++f) {
    std::vector<LabelEstimate> labels(1);
    std::vector<int> deferred;
    inventory.Predict(no_model, history, &labels, &deferred);
    EXPECT_TRUE(deferred.empty());
    found.push_back(labels[0].found);
    if (labels[0].found) {
      EXPECT_EQ(labels[0].source, MarkerSource::kPredicted);
      EXPECT_TRUE(labels[0].flags & kFlagPredicted);
    }
    history.Push(labels, {joint});
  }
  EXPECT_EQ(found,
            (std::vector<bool>{true, true, true, false, false, false, false, false}));
}

TEST(MarkerInventoryTest, HistoryPredictsFromUpToThreeFrames) {
  LabelHistory history(1);
  EXPECT_FALSE(history.Predict(0).has_value());
  const Eigen::Vector3d j = Eigen::Vector3d::Zero();
  auto push = [&](const Eigen::Vector3d& p) {
    history.Push({Observed(p, MarkerSource::kTrinocular, 3)}, {j});
  };
  push(Eigen::Vector3d(0, 0, 0));
  EXPECT_NEAR((*history.Predict(0) - Eigen::Vector3d(0, 0, 0)).norm(), 0.0, 1e-12);
  push(Eigen::Vector3d(1, 0, 0));
  EXPECT_NEAR((*history.Predict(0) - Eigen::Vector3d(2, 0, 0)).norm(), 0.0, 1e-12);
  push(Eigen::Vector3d(3, 0, 0));  // accelerating: 0, 1, 3 -> 6
  EXPECT_NEAR((*history.Predict(0) - Eigen::Vector3d(6, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_EQ(history.GapFrames(0), 0);
  history.Push({LabelEstimate{}}, {j});
  EXPECT_EQ(history.Depth(0), 0);
  EXPECT_EQ(history.GapFrames(0), 1);
}

TEST(MarkerInventoryTest, FlagsToStringNamesEachBit) {
  EXPECT_EQ(FlagsToString(kFlagNone), "");
  EXPECT_EQ(FlagsToString(kFlagFitRejected | kFlagDiscovered), "fit_rejected;discovered");
  EXPECT_EQ(FlagsToString(kFlagBinocularOnly | kFlagBound), "binocular_only;bound");
}

}  // namespace
}  // namespace skeltrack
