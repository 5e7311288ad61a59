#include "core/identification/partner_distances.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "core/identification/marker_inventory.h"
#include "core/identification/test_rig.h"

namespace skeltrack {
namespace {

// Five markers on one rigid segment (all attached to joint 0), turning and
// moving; frame f's positions.
constexpr int kLabels = 5;
const Eigen::Vector3d kOffsets[kLabels] = {{60.0, 0.0, 0.0},
                                           {0.0, 80.0, 10.0},
                                           {-50.0, 20.0, 40.0},
                                           {10.0, -70.0, -30.0},
                                           {30.0, 40.0, -60.0}};

Eigen::Vector3d MarkerAt(int label, int frame) {
  const Eigen::AngleAxisd turn(0.03 * frame, Eigen::Vector3d(0.2, 0.3, 1.0).normalized());
  return Eigen::Vector3d(5.0 * frame, -2.0 * frame, 1000.0) + turn * kOffsets[label];
}

// The segment's joint rides at the centre of the markers' turn.
Eigen::Vector3d JointAt(int frame) {
  return Eigen::Vector3d(5.0 * frame, -2.0 * frame, 1000.0);
}

BodyState OneSegmentBody(int frame = 0) {
  BodyState body;
  body.valid = true;
  body.joint_in_world_mm = {JointAt(frame)};
  body.joint_parent = {-1};
  for (int l = 0; l < kLabels; ++l) {
    MarkerAnchor anchor;
    anchor.joint = 0;
    anchor.segment = 0;
    anchor.joint_in_world_mm = JointAt(frame);
    anchor.distance_mm = kOffsets[l].norm();
    body.anchors.push_back(anchor);
  }
  return body;
}

LabelEstimate Measured(const Eigen::Vector3d& position, int point) {
  LabelEstimate estimate;
  estimate.found = true;
  estimate.position_in_world_mm = position;
  estimate.source = MarkerSource::kTrinocular;
  estimate.point = point;
  estimate.centroids = {{0, point}, {1, point}, {2, point}};
  return estimate;
}

std::vector<LabelEstimate> FrameLabels(int frame) {
  std::vector<LabelEstimate> labels;
  for (int l = 0; l < kLabels; ++l) labels.push_back(Measured(MarkerAt(l, frame), l));
  return labels;
}

PartnerDistances Learned(int frames) {
  PartnerDistances partners(kLabels);
  const BodyState body = OneSegmentBody();
  for (int f = 0; f < frames; ++f) partners.Update(FrameLabels(f), body);
  return partners;
}

TEST(PartnerDistancesTest, LearnsTheDistancesOfARigidSegment) {
  const PartnerDistances partners = Learned(30);
  for (int a = 0; a < kLabels; ++a) {
    for (int b = 0; b < kLabels; ++b) {
      if (a == b) continue;
      EXPECT_EQ(partners.Get(a, b).samples, 30);
      EXPECT_NEAR(partners.Get(a, b).mean_mm, (kOffsets[a] - kOffsets[b]).norm(), 1e-9);
      EXPECT_NEAR(partners.Get(a, b).spread_mm, 0.0, 1e-6);
    }
    EXPECT_EQ(partners.Partners(a, 20, 1.0).size(), static_cast<size_t>(kLabels - 1));
    EXPECT_TRUE(partners.Partners(a, 31, 1.0).empty());
  }
  // A placed or monocular label is not measured: it teaches nothing.
  LabelEstimate placed = Measured(Eigen::Vector3d::Zero(), -1);
  placed.source = MarkerSource::kPredicted;
  EXPECT_FALSE(PartnerDistances::Measured(placed));
}

TEST(PartnerDistancesTest, CarriesAnUnseenMarkerWithItsPartners) {
  const PartnerDistances partners = Learned(30);
  // Frame 80: label 0 unseen; the others moved on by 50 frames.
  std::vector<Eigen::Vector3d> now;
  std::vector<bool> found;
  for (int l = 0; l < kLabels; ++l) {
    now.push_back(MarkerAt(l, 80));
    found.push_back(l != 0);
  }
  const std::optional<Eigen::Vector3d> carried =
      partners.Carried(0, partners.Partners(0, 20, 1.0), now, found, 15.0);
  ASSERT_TRUE(carried);
  EXPECT_NEAR((*carried - MarkerAt(0, 80)).norm(), 0.0, 1e-6);
  // Two partners do not fix a rigid motion.
  found = {false, true, true, false, false};
  EXPECT_FALSE(partners.Carried(0, partners.Partners(0, 20, 1.0), now, found, 15.0));
}

// Three partners at their exact distances (sigma 1 mm) from `kTruth`.
const Eigen::Vector3d kTruth(100.0, 50.0, 1200.0);
struct Trilateration {
  std::vector<Eigen::Vector3d> at = {
      {160.0, 50.0, 1200.0}, {100.0, 130.0, 1210.0}, {50.0, 70.0, 1240.0}};
  std::vector<double> distance, sigma;
  Trilateration() {
    for (const Eigen::Vector3d& p : at) {
      distance.push_back((p - kTruth).norm());
      sigma.push_back(1.0);
    }
  }
};

TEST(PartnerDistancesTest, RefineMovesAPriorOntoThePartnerDistances) {
  const Trilateration t;
  const Eigen::Vector3d prior = kTruth + Eigen::Vector3d(25.0, -20.0, 10.0);
  const Eigen::Vector3d refined =
      RefineByPartnerDistances(prior, 30.0, t.at, t.distance, t.sigma);
  EXPECT_LT((refined - kTruth).norm(), 2.0);
  EXPECT_GT((prior - kTruth).norm(), 30.0);
}

// A prior held tight across one direction moves along it only.
TEST(PartnerDistancesTest, RefineWithAMatrixPriorMovesAlongItsLooseDirection) {
  const Trilateration t;
  const Eigen::Vector3d loose = Eigen::Vector3d(1.0, 1.0, 0.0).normalized();
  const Eigen::Matrix3d information =
      (Eigen::Matrix3d::Identity() - loose * loose.transpose()) / (0.5 * 0.5) +
      loose * loose.transpose() / (30.0 * 30.0);
  const Eigen::Vector3d prior = kTruth + 25.0 * loose;
  const Eigen::Vector3d refined =
      RefineByPartnerDistances(prior, information, t.at, t.distance, t.sigma);
  EXPECT_LT((refined - kTruth).norm(), 1.0);
  EXPECT_LT((refined - prior).cross(loose).norm(), 0.05);
  // The scalar prior is the identity matrix scaled.
  const Eigen::Vector3d off = kTruth + Eigen::Vector3d(25.0, -20.0, 10.0);
  EXPECT_LT((RefineByPartnerDistances(off, Eigen::Matrix3d::Identity() / 900.0, t.at,
                                      t.distance, t.sigma) -
             RefineByPartnerDistances(off, 30.0, t.at, t.distance, t.sigma))
                .norm(),
            1e-9);
}

// A marker that one camera sees, placed 25 mm too deep along its line of
// sight (and 4 mm beside it, which the ray mends): its rigid partners,
// measured now, give the depth. Without them or with the option off it
// keeps the skeleton's depth; a pair across a joint counts only when the
// calibration lists it (where it lists any pairs), one of a segment always.
TEST(PartnerDistancesTest, ARayPlacementTakesItsDepthFromTheRigidPartners) {
  constexpr int kFrame = 30;
  const std::vector<Camera> cameras = testing::RingRig(4);
  // `across_joint`: label 0 rides a child joint at the segment's origin.
  auto body_at = [](int frame, bool across_joint) {
    BodyState body = OneSegmentBody(frame);
    body.anchors[0].offset_reliable = true;
    if (across_joint) {
      body.joint_in_world_mm.push_back(JointAt(frame));
      body.joint_parent.push_back(0);
      body.anchors[0].joint = 1;
      body.anchors[0].segment = 1;
    }
    return body;
  };
  LabelHistory history(kLabels);
  history.Push(FrameLabels(kFrame - 1),
               std::vector<Eigen::Vector3d>(kLabels, JointAt(kFrame - 1)));
  const Eigen::Vector3d truth = MarkerAt(0, kFrame);
  const Eigen::Vector3d sight = (truth - cameras[0].CenterInWorld()).normalized();
  const Eigen::Vector3d across = sight.cross(Eigen::Vector3d::UnitZ()).normalized();
  std::vector<LabelEstimate> labels = FrameLabels(kFrame);
  labels[0] = LabelEstimate{};
  labels[0].found = true;
  labels[0].source = MarkerSource::kPredicted;
  labels[0].position_in_world_mm = truth + 25.0 * sight + 4.0 * across;
  const FrameObservations obs =
      MakeFrameObservations(cameras, testing::Centroids(cameras, {truth}, {{0}}), 0);
  // The distance of the placement from the truth.
  auto place = [&](const InventoryOptions& options, bool with_partners, bool across_joint,
                   const std::vector<std::vector<RigidPartner>>* calibrated) {
    PartnerDistances partners(kLabels);
    for (int f = 0; f < kFrame; ++f)
      partners.Update(FrameLabels(f), body_at(f, across_joint));
    EXPECT_EQ(partners.Rigid(0).size(), static_cast<size_t>(kLabels - 1));
    EXPECT_EQ(partners.Get(0, 1).across_joint, across_joint);
    std::vector<LabelEstimate> out = labels;
    CentroidOwners owners = obs.EmptyOwners();
    EXPECT_EQ(
        MarkerInventory(cameras, options)
            .PlaceOnRays(obs, body_at(kFrame, across_joint), history, nullptr, {0},
                         &owners, &out, with_partners ? &partners : nullptr, calibrated),
        1);
    EXPECT_EQ(out[0].source, MarkerSource::kMonocular);
    EXPECT_LT((out[0].position_in_world_mm - truth).cross(sight).norm(), 0.05);
    return (out[0].position_in_world_mm - truth).norm();
  };
  const InventoryOptions on;
  EXPECT_NEAR(place(on, false, false, nullptr), 25.0, 0.1);
  EXPECT_LT(place(on, true, false, nullptr), 3.0);
  EXPECT_LT(place(on, true, true, nullptr), 3.0);
  std::vector<std::vector<RigidPartner>> these(kLabels), others(kLabels);
  for (int n = 1; n < kLabels; ++n) {
    these[0].push_back(RigidPartner{n, (kOffsets[0] - kOffsets[n]).norm()});
    these[n].push_back(RigidPartner{0, (kOffsets[0] - kOffsets[n]).norm()});
  }
  others[1].push_back(RigidPartner{2, (kOffsets[1] - kOffsets[2]).norm()});
  others[2].push_back(RigidPartner{1, (kOffsets[1] - kOffsets[2]).norm()});
  EXPECT_LT(place(on, true, true, &these), 3.0);
  EXPECT_NEAR(place(on, true, true, &others), 25.0, 0.1);
  EXPECT_LT(place(on, true, false, &others), 3.0);
  InventoryOptions off;
  off.ray_partner_depth = false;
  EXPECT_NEAR(place(off, true, false, nullptr), 25.0, 0.1);
}

// A marker on the other segment of its joint (a pelvis marker and the
// thigh's of one hip), learned rigid with that segment's markers while the
// joint stood still, where the model lists no such pair: while the skeleton
// agrees the joint is still, the partners place it (the skeleton's placement
// 12 mm off); once the fitted joint has turned it 90 degrees, the partners'
// old distances do not drag it back, the skeleton's placement stands.
TEST(PartnerDistancesTest, APairOnTwoSegmentsOfAJointPlacesOnlyWhileTheSkeletonAgrees) {
  constexpr int kFrame = 30;
  auto body_at = [](int frame, const Eigen::Vector3d& fitted) {
    BodyState body = OneSegmentBody(frame);
    body.anchors[0].segment = 1;  // joint 0's other segment
    for (MarkerAnchor& anchor : body.anchors) {
      anchor.offset_reliable = true;
      anchor.offset_spread_mm = 2.0;
    }
    body.anchors[0].model_in_world_mm = fitted;
    return body;
  };
  PartnerDistances partners(kLabels);
  for (int f = 0; f < kFrame; ++f)
    partners.Update(FrameLabels(f), body_at(f, MarkerAt(0, f)));
  ASSERT_EQ(partners.Rigid(0).size(), static_cast<size_t>(kLabels - 1));
  EXPECT_TRUE(partners.Get(0, 1).two_segments);
  EXPECT_FALSE(partners.Get(0, 1).across_joint);
  EXPECT_FALSE(partners.Get(1, 2).two_segments);
  std::vector<std::vector<RigidPartner>> others(kLabels);
  others[1].push_back(RigidPartner{2, (kOffsets[1] - kOffsets[2]).norm()});
  others[2].push_back(RigidPartner{1, (kOffsets[1] - kOffsets[2]).norm()});
  const LabelHistory history(kLabels);
  auto place = [&](const Eigen::Vector3d& fitted) {
    std::vector<LabelEstimate> labels = FrameLabels(kFrame);
    labels[0] = LabelEstimate{};
    EXPECT_EQ(MarkerInventory({}, InventoryOptions{})
                  .PlaceFromModel(body_at(kFrame, fitted), history, {0}, &labels,
                                  &partners, &others),
              1);
    return labels[0].position_in_world_mm;
  };
  const Eigen::Vector3d still = MarkerAt(0, kFrame);
  EXPECT_LT((place(still + Eigen::Vector3d(0, 0, 12)) - still).norm(), 1.0);
  const Eigen::AngleAxisd turn(0.03 * kFrame,
                               Eigen::Vector3d(0.2, 0.3, 1.0).normalized());
  const Eigen::Vector3d turned =
      JointAt(kFrame) +
      turn * (Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()) * kOffsets[0]);
  EXPECT_GT((turned - still).norm(), 80.0);
  EXPECT_LT((place(turned) - turned).norm(), 1e-6);
}

TEST(PartnerDistancesTest, InventoryResolvesASwapAndDropsAWrongPoint) {
  const PartnerDistances partners = Learned(30);
  const MarkerInventory inventory(testing::RingRig(4), InventoryOptions{});
  // Labels 1 and 2 carry each other's points.
  std::vector<LabelEstimate> labels = FrameLabels(40);
  std::swap(labels[1].position_in_world_mm, labels[2].position_in_world_mm);
  std::swap(labels[1].point, labels[2].point);
  std::vector<int> point_label = {0, 2, 1, 3, 4};
  int swapped = 0;
  EXPECT_EQ(inventory.CheckByPartners(partners, &labels, &point_label, &swapped), 0);
  EXPECT_EQ(swapped, 1);
  for (int l = 0; l < kLabels; ++l) {
    EXPECT_EQ(labels[l].point, l);
    EXPECT_NEAR((labels[l].position_in_world_mm - MarkerAt(l, 40)).norm(), 0.0, 1e-9);
    EXPECT_EQ(point_label[l], l);
  }
  // Label 3 on a point 120 mm off: every partner disagrees; it is dropped.
  labels[3].position_in_world_mm += Eigen::Vector3d(120.0, 0.0, 0.0);
  EXPECT_EQ(inventory.CheckByPartners(partners, &labels, &point_label, &swapped), 1);
  EXPECT_FALSE(labels[3].found);
  EXPECT_TRUE(labels[3].flags & kFlagFitRejected);
  EXPECT_EQ(point_label[3], -1);
  EXPECT_TRUE(labels[0].found && labels[4].found);
}

TEST(PartnerDistancesTest, InventoryFindsALostMarkerByItsPartnersOnly) {
  const PartnerDistances partners = Learned(30);
  const MarkerInventory inventory(testing::RingRig(4), InventoryOptions{});
  const BodyState body = OneSegmentBody(40);
  LabelHistory history(kLabels);
  // Label 0 was last placed 40 mm off (a biased model); its real point
  // and a static ghost are anonymous.
  std::vector<LabelEstimate> labels = FrameLabels(40);
  labels[0] = LabelEstimate{};
  labels[0].found = true;
  labels[0].source = MarkerSource::kPredicted;
  labels[0].position_in_world_mm = MarkerAt(0, 40) + Eigen::Vector3d(0.0, 40.0, 0.0);
  for (int f = 37; f < 40; ++f) {
    std::vector<LabelEstimate> past = FrameLabels(f);
    past[0] = labels[0];
    history.Push(past, std::vector<Eigen::Vector3d>(kLabels, body.joint_in_world_mm[0]));
  }
  std::vector<ReconstructedPoint> points(kLabels + 2);
  for (int l = 0; l < kLabels; ++l)
    points[l].position_in_world_mm = labels[l].position_in_world_mm;
  points[kLabels].position_in_world_mm = MarkerAt(0, 40);
  points[kLabels + 1].position_in_world_mm =
      MarkerAt(0, 40) + Eigen::Vector3d(0, 0, 90.0);
  for (ReconstructedPoint& p : points) p.centroids = {{0, 0}, {1, 0}, {2, 0}};
  std::vector<int> point_label = {-1, 1, 2, 3, 4, -1, -1};
  EXPECT_EQ(inventory.IdentifyByPartners(points, body, history, partners, &point_label,
                                         &labels),
            1);
  EXPECT_EQ(labels[0].point, kLabels);
  EXPECT_EQ(labels[0].source, MarkerSource::kClosestLimb);
  EXPECT_EQ(point_label[kLabels], 0);
  EXPECT_EQ(point_label[kLabels + 1], -1);  // the ghost keeps no label

  // With partners off, nothing is taken.
  InventoryOptions off;
  off.partners = false;
  labels[0] = LabelEstimate{};
  point_label = {-1, 1, 2, 3, 4, -1, -1};
  EXPECT_EQ(
      MarkerInventory(testing::RingRig(4), off)
          .IdentifyByPartners(points, body, history, partners, &point_label, &labels),
      0);
}

TEST(PartnerDistancesTest, InventoryFindsThreeLostPartnersTogether) {
  const PartnerDistances partners = Learned(30);
  const MarkerInventory inventory(testing::RingRig(4), InventoryOptions{});
  const BodyState body = OneSegmentBody(40);
  const LabelHistory history(kLabels);  // no history: nothing to gate by
  // Every label lost; the points of labels 0, 1 and 2 and a ghost are
  // anonymous (listed out of order).
  std::vector<LabelEstimate> labels(kLabels);
  std::vector<ReconstructedPoint> points(4);
  points[0].position_in_world_mm = MarkerAt(2, 40);
  points[1].position_in_world_mm = MarkerAt(0, 40) + Eigen::Vector3d(300.0, 0.0, 0.0);
  points[2].position_in_world_mm = MarkerAt(0, 40);
  points[3].position_in_world_mm = MarkerAt(1, 40);
  for (ReconstructedPoint& p : points) p.centroids = {{0, 0}, {1, 0}, {2, 0}};
  std::vector<int> point_label(points.size(), -1);
  EXPECT_EQ(inventory.IdentifyByPartners(points, body, history, partners, &point_label,
                                         &labels),
            3);
  EXPECT_EQ(labels[0].point, 2);
  EXPECT_EQ(labels[1].point, 3);
  EXPECT_EQ(labels[2].point, 0);
  EXPECT_EQ(point_label[1], -1);  // the ghost
  EXPECT_FALSE(labels[3].found || labels[4].found);
  // Two-camera points are where ghosts come from: not used.
  for (ReconstructedPoint& p : points) p.centroids.pop_back();
  labels.assign(kLabels, LabelEstimate{});
  point_label.assign(points.size(), -1);
  EXPECT_EQ(inventory.IdentifyByPartners(points, body, history, partners, &point_label,
                                         &labels),
            0);
}

}  // namespace
}  // namespace skeltrack
