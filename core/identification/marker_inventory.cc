#include "core/identification/marker_inventory.h"

#include <glog/logging.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>

#include "core/geometry/intersection.h"
#include "core/identification/inventory_geometry.h"

namespace skeltrack {
namespace {

// A (label, something) pairing with a cost; greedy assignment sorts these.
struct Candidate {
  double cost = 0.0;
  int label = -1;
  int camera = -1;
  int index = -1;  // centroid index (monocular) or point index (closest limb)
  Eigen::Vector3d point_in_world_mm = Eigen::Vector3d::Zero();
};

// The label 2-D tracking links centroid `index` of `camera` to (its
// centroid's of f-1), or -1; `linked` may be null.
int LinkedLabel(const CentroidLabels* linked, int camera, int index) {
  if (linked == nullptr || camera >= static_cast<int>(linked->size()) ||
      index >= static_cast<int>((*linked)[camera].size()))
    return -1;
  return (*linked)[camera][index];
}

// The nearest and second nearest of the distances offered, and the index
// of the nearest (-1 before any).
struct NearestTwo {
  double best = std::numeric_limits<double>::infinity();
  double second = std::numeric_limits<double>::infinity();
  int index = -1;
  void Offer(double d, int i) {
    if (d < best) {
      second = best;
      best = d;
      index = i;
    } else if (d < second) {
      second = d;
    }
  }
};

// Cost offset of candidates decided after all the better-founded ones.
constexpr double kLostCost = 1e6;
// ... and of images acquired by their 2-D distance (PlaceOnRays), after the
// rays within the gate.
constexpr double kAcquireCost = 1e3;

void SortCandidates(std::vector<Candidate>* candidates) {
  std::sort(candidates->begin(), candidates->end(),
            [](const Candidate& a, const Candidate& b) {
              if (a.cost != b.cost) return a.cost < b.cost;
              if (a.label != b.label) return a.label < b.label;
              if (a.camera != b.camera) return a.camera < b.camera;
              return a.index < b.index;
            });
}

// RefineByPartnerDistances for a placement: the placement's prior, and each
// learned partner distance about as heavy (tighter distances made placements
// worse: HDM05 bd 8 cameras 99.35 -> 99.26 %). mm.
constexpr double kPlacementPriorSigmaMm = 30.0;
constexpr double kLearnedDistanceSigmaMm = 10.0;

// The learned distances of `label` to those of its rigid partners `use`
// admits, at their positions in `labels`: RefineByPartnerDistances' terms.
struct PartnerTerms {
  std::vector<Eigen::Vector3d> at;
  std::vector<double> distance, sigma;
};
PartnerTerms LearnedPartnerTerms(const PartnerDistances& partners, int label,
                                 const std::vector<LabelEstimate>& labels,
                                 const std::function<bool(int)>& use) {
  PartnerTerms terms;
  for (const int n : partners.Rigid(label)) {
    if (!use(n)) continue;
    const PartnerDistances::Stat& stat = partners.Get(label, n);
    terms.at.push_back(labels[n].position_in_world_mm);
    terms.distance.push_back(stat.mean_mm);
    terms.sigma.push_back(kLearnedDistanceSigmaMm + stat.spread_mm);
  }
  return terms;
}

// Whether a learned rigid pair may place label l at `expected` (where the
// fitted skeleton or the placement puts it) from partner n at `partner`: a
// pair on two segments was learned while the joint between them stayed
// still; where the model lists the pairs the calibration motion kept rigid,
// an unlisted one places the label only while the skeleton agrees the joint
// still keeps the distance (a pelvis marker learned with the chest or the
// thigh while the subject stood is not carried along when the trunk bends or
// the hip flexes). A pair of one segment always may.
class AdmittedPairs {
 public:
  AdmittedPairs(const PartnerDistances* partners,
                const std::vector<std::vector<RigidPartner>>* calibrated, int num_labels)
      : partners_(partners),
        calibrated_(calibrated),
        lists_pairs_(calibrated != nullptr &&
                     static_cast<int>(calibrated->size()) == num_labels &&
                     std::any_of(calibrated->begin(), calibrated->end(),
                                 [](const std::vector<RigidPartner>& of) {
                                   return !of.empty();
                                 })) {}
  // Without the skeleton's say: a pair on two bones' ends only if listed.
  bool operator()(int l, int n) const {
    return !lists_pairs_ || !partners_->Get(l, n).across_joint || Listed(l, n);
  }
  bool operator()(int l, int n, const Eigen::Vector3d& expected,
                  const Eigen::Vector3d& partner) const {
    const PartnerDistances::Stat& stat = partners_->Get(l, n);
    if (!lists_pairs_ || !stat.two_segments || Listed(l, n)) return true;
    return std::abs((expected - partner).norm() - stat.mean_mm) <=
           kUnlistedPairGateSigmas * kLearnedDistanceSigmaMm + 2.0 * stat.spread_mm;
  }

 private:
  bool Listed(int l, int n) const {
    return std::any_of((*calibrated_)[l].begin(), (*calibrated_)[l].end(),
                       [n](const RigidPartner& p) { return p.label == n; });
  }
  static constexpr double kUnlistedPairGateSigmas = 3.0;
  const PartnerDistances* partners_;
  const std::vector<std::vector<RigidPartner>>* calibrated_;
  bool lists_pairs_;
};

bool HasAnchor(const BodyState& body, int label) {
  return body.valid && label < body.NumLabels() && body.anchors[label].joint >= 0;
}

// Clears the `dropped` labels (`flag`, kFlagFitRejected by default) and frees
// their points; returns how many.
int DropRejectedLabels(const std::vector<int>& dropped, std::vector<int>* point_label,
                       std::vector<LabelEstimate>* labels,
                       uint32_t flag = kFlagFitRejected) {
  for (int l : dropped) {
    LabelEstimate& estimate = (*labels)[l];
    if (point_label != nullptr && estimate.point >= 0 &&
        estimate.point < static_cast<int>(point_label->size()) &&
        (*point_label)[estimate.point] == l) {
      (*point_label)[estimate.point] = -1;
    }
    estimate.Clear();
    estimate.flags |= flag;
  }
  return static_cast<int>(dropped.size());
}

// Labels a and b exchange their estimates (each keeps its own flags);
// `point_label` (may be null) follows.
void ExchangeLabels(int a, int b, std::vector<LabelEstimate>* labels,
                    std::vector<int>* point_label) {
  LabelEstimate& x = (*labels)[a];
  LabelEstimate& y = (*labels)[b];
  std::swap(x, y);
  std::swap(x.flags, y.flags);
  if (point_label != nullptr) {
    if (x.point >= 0) (*point_label)[x.point] = a;
    if (y.point >= 0) (*point_label)[y.point] = b;
  }
}

}  // namespace

void UpdateRigidPartners(const std::vector<LabelEstimate>& labels,
                         std::vector<std::vector<RigidPartner>>* partners) {
  if (partners->size() != labels.size()) return;
  for (size_t l = 0; l < labels.size(); ++l) {
    if (!PartnerDistances::Measured(labels[l])) continue;
    for (RigidPartner& p : (*partners)[l]) {
      if (!PartnerDistances::Measured(labels[p.label])) continue;
      const double d =
          (labels[l].position_in_world_mm - labels[p.label].position_in_world_mm).norm();
      p.seen += 1;
      const double w = 1.0 / std::min(p.seen, RigidPartner::kWindow);
      const double step = d - p.seen_mean_mm;
      p.seen_mean_mm += w * step;
      p.seen_variance_mm2 = (1.0 - w) * (p.seen_variance_mm2 + w * step * step);
    }
  }
}

std::string InventoryOptions::Check() const { return Registry().Check(*this); }

const OptionRegistry<InventoryOptions>& InventoryOptions::Registry() {
  using O = InventoryOptions;
  static const OptionRegistry<O> registry{{
      {"monocular", "Monocular reconstruction: a camera ray against a joint sphere", "",
       &O::monocular, 0.0, 1.0},
      {"monocular-search",
       "Free centroids this close to the image of a missing marker's expected position "
       "are monocular candidates",
       "px", &O::monocular_search_px, 0.1, 200.0},
      {"monocular-gate",
       "A monocular point must lie this close to the marker's expected position", "mm",
       &O::monocular_gate_mm, 0.1, 1000.0},
      {"monocular-near-miss", "A ray missing the joint sphere by this much still counts",
       "mm", &O::monocular_near_miss_mm, 0.0, 100.0},
      {"closest-limb", "Identify anonymous points by the closest limb", "",
       &O::closest_limb, 0.0, 1.0},
      {"closest-limb-tolerance",
       "Allowed difference between a point's distance to a joint and the model distance",
       "mm", &O::closest_limb_tolerance_mm, 0.1, 500.0},
      {"closest-limb-gate",
       "A closest-limb point must lie this close to the marker's expected position", "mm",
       &O::closest_limb_gate_mm, 0.1, 2000.0},
      {"closest-limb-lost-gate",
       "Closest-limb gate of a label unseen for longer than model-placement-after", "mm",
       &O::closest_limb_lost_gate_mm, 0.1, 5000.0},
      {"rigidity-tolerance", "Slack of the segment rigidity test", "mm",
       &O::rigidity_tolerance_mm, 0.0, 500.0},
      {"segment-swap-check",
       "Exchange two labels of one segment when the exchange fits the segment's "
       "calibrated offsets rigidly and the present labels do not",
       "", &O::segment_swap_check, 0.0, 1.0},
      {"segment-swap-rms",
       "A segment's labels fit its offsets when the rigid fit's RMS is at most this",
       "mm", &O::segment_swap_min_rms_mm, 0.1, 500.0},
      {"segment-swap-spread",
       "Offsets whose calibrated spread is at most this take part in the segment swap "
       "check (its RMS bound grows by their spreads)",
       "mm", &O::segment_swap_max_spread_mm, 0.0, 500.0},
      {"first-sighting-slack",
       "A label's first point in the capture keeps its calibrated distances within this "
       "much more than the pair check's tolerance (0: not asked)",
       "mm", &O::first_sighting_slack_mm, 0.0, 1000.0},
      {"segment-fill",
       "Place a label, and identify one by the fitted skeleton, where the rigid motion "
       "of its segment's measured markers puts it",
       "", &O::segment_fill, 0.0, 1.0},
      {"segment-fill-rms",
       "The segment's measured markers fill in when their rigid fit's RMS is at most "
       "this",
       "mm", &O::segment_fill_rms_mm, 0.1, 500.0},
      {"segment-fill-over-local",
       "A local position this capture saw yields to the segment's fill when they are "
       "farther apart than this",
       "mm", &O::segment_fill_over_local_mm, 0.0, 10000.0},
      {"pair-swap-check",
       "Exchange two measured labels when the distances the calibration motion kept "
       "fail for them and hold after the exchange",
       "", &O::pair_swap_check, 0.0, 1.0},
      {"pair-swap-tolerance",
       "A calibrated distance holds within this plus spread-factor spreads", "mm",
       &O::pair_swap_tolerance_mm, 0.1, 500.0},
      {"pair-swap-reach", "Labels farther apart are not looked at as a swap", "mm",
       &O::pair_swap_reach_mm, 0.1, 5000.0},
      {"pair-swap-gain",
       "Exchanged, the RMS miss of the two labels' other calibrated distances must "
       "fall by this factor",
       "", &O::pair_swap_gain, 0.0, 100.0},
      {"calibrated-placement-sigma",
       "A placed marker with an unreliable offset is refined by the calibrated "
       "distances this capture confirmed, each with this plus two spreads as its sigma "
       "(0: off)",
       "mm", &O::calibrated_placement_sigma_mm, 0.0, 1000.0},
      {"pair-reassign",
       "A lost label and its calibrated partners take the points under which most of "
       "their calibrated distances hold",
       "", &O::pair_reassign, 0.0, 1.0},
      {"pair-reassign-tolerance",
       "A calibrated distance supports a reassignment within this plus two spreads", "mm",
       &O::pair_reassign_tolerance_mm, 0.1, 500.0},
      {"pair-reassign-gate",
       "A lost label given a point by its calibrated partners takes one this close to "
       "where it is placed or the fitted skeleton expects it",
       "mm", &O::pair_reassign_gate_mm, 0.1, 5000.0},
      {"reacquisition-check",
       "A label 3-D tracking carried on from a placed or predicted position must pass "
       "the segment rigidity test against the labels tracked on from measured points",
       "", &O::reacquisition_check, 0.0, 1.0},
      {"binding", "Bind markers straying beyond their joint sphere back onto it", "",
       &O::binding, 0.0, 1.0},
      {"binding-tolerance",
       "A marker farther than its distance plus this from its joint is bound", "mm",
       &O::binding_tolerance_mm, 0.0, 500.0},
      {"prediction", "Predict markers no camera found", "", &O::prediction, 0.0, 1.0},
      {"prediction-joint-factor",
       "A predicted marker stays within this factor of its distance from its joint", "",
       &O::prediction_joint_factor, 1.0, 100.0},
      {"model-placement-after",
       "Gaps longer than this are placed by the fitted skeleton (reliable local offsets)",
       "frames", &O::model_placement_after_frames, 0.0, 1e6},
      {"unbound-prediction",
       "A marker the model has no joint sphere for is extrapolated this many frames, "
       "then "
       "missing",
       "frames", &O::unbound_prediction_frames, 0.0, 1e6},
      {"ray-placement",
       "A placed marker one or two cameras see near where it is placed is moved onto "
       "their rays",
       "", &O::ray_placement, 0.0, 1.0},
      {"ray-gate",
       "A free centroid whose ray passes this close to a placed marker is its image",
       "mm", &O::ray_gate_mm, 0.1, 1000.0},
      {"ray-ambiguity",
       "... unless another centroid or found marker is within this of being as near",
       "mm", &O::ray_ambiguity_mm, 0.0, 1000.0},
      {"ray-ambiguity-ratio",
       "... or within this fraction of the nearest ray's distance from the marker", "",
       &O::ray_ambiguity_ratio, 0.0, 100.0},
      {"ray-partner-depth",
       "A marker on one camera's ray takes its depth from its rigid partners' distances",
       "", &O::ray_partner_depth, 0.0, 1.0},
      {"ray-unclaimed-pairs",
       "A placed marker's ray may take an image only a two-camera point no label took "
       "holds",
       "", &O::ray_takes_unclaimed_pairs, 0.0, 1.0},
      {"ray-acquire",
       "A placed marker no ray passes near takes the lasting free image this near its "
       "projection (0 = off)",
       "px", &O::ray_acquire_px, 0.0, 1000.0},
      {"ray-acquire-ratio",
       "... when the next free image and every other label without an image there are "
       "this many times as far",
       "", &O::ray_acquire_ratio, 1.0, 100.0},
      {"ray-acquire-track", "... and the image's 2-D track lasted this many frames",
       "frames", &O::ray_acquire_track_frames, 1.0, 1000.0},
      {"ray-consistency",
       "Two cameras' rays agree when both pass this close to their point", "mm",
       &O::ray_consistency_mm, 0.1, 1000.0},
      {"envelope-tolerance",
       "A point farther than this off its label's joint sphere never carries the label",
       "mm", &O::envelope_tolerance_mm, 0.1, 1000.0},
      {"spread-factor", "Spreads of the marker model added to the tolerances", "",
       &O::spread_factor, 0.0, 100.0},
      {"fit-check", "The fitted skeleton checks the labels and identifies left points",
       "", &O::fit_check, 0.0, 1.0},
      {"fit-reject",
       "A label this far from its model position in the fitted skeleton is dropped", "mm",
       &O::fit_reject_mm, 0.1, 1000.0},
      {"fit-take",
       "A label without a point takes an anonymous point this close to its model "
       "position",
       "mm", &O::fit_take_mm, 0.1, 1000.0},
      {"fit-consistency",
       "A label the fit disagrees with is kept when its distances to its rigid "
       "partners changed by at most this since the last frame",
       "mm", &O::fit_consistency_mm, 0.0, 1000.0},
      {"partners",
       "Check tracked labels and find lost ones by the learned distances to their "
       "rigid partners",
       "", &O::partners, 0.0, 1.0},
      {"partner-max-spread",
       "A related pair whose learned distance spreads by at most this is rigid", "mm",
       &O::partner_max_spread_mm, 0.1, 1000.0},
      {"partner-min-samples", "Frames a rigid pair's distance is learned from first",
       "frames", &O::partner_min_samples, 1.0, 1e6},
      {"partner-tolerance",
       "A distance to a rigid partner agrees within this of the learned one", "mm",
       &O::partner_tolerance_mm, 0.1, 1000.0},
      {"partner-min-agreeing",
       "Rigid partners that must agree before a lost label takes a point", "",
       &O::partner_min_agreeing, 1.0, 1000.0},
      {"fit-insist",
       "A label the fit rejected this many frames in a row, each time on a point near "
       "the last one, keeps the next such point: the fit is what is wrong (0 = off)",
       "frames", &O::fit_insist_frames, 0.0, 1000.0},
      {"fit-insist-distance",
       "... near: within this of the point rejected the frame before", "mm",
       &O::fit_insist_mm, 0.1, 1000.0},
      {"fit-ambiguity",
       "A point about as near (within this) to two labels' model positions is left", "mm",
       &O::fit_ambiguity_mm, 0.0, 1000.0},
      {"fit-rival-ratio",
       "... or nearer than this factor of its distance to another missing label's model "
       "position beyond that label's gate (0 = off)",
       "", &O::fit_rival_ratio, 0.0, 100.0},
  }};
  return registry;
}

InventoryStepStats& InventoryStepStats::operator+=(const InventoryStepStats& o) {
  envelope_rejected += o.envelope_rejected;
  monocular += o.monocular;
  closest_limb += o.closest_limb;
  rigidity_failures += o.rigidity_failures;
  agreement_failures += o.agreement_failures;
  bound += o.bound;
  predicted += o.predicted;
  model_placed += o.model_placed;
  ray_placed += o.ray_placed;
  still_missing += o.still_missing;
  fit_rejected += o.fit_rejected;
  fit_identified += o.fit_identified;
  return *this;
}

MarkerInventory::MarkerInventory(std::vector<Camera> cameras,
                                 const InventoryOptions& options)
    : cameras_(std::move(cameras)), options_(options) {
  const std::string problem = options_.Check();
  CHECK(problem.empty()) << problem;
}

bool MarkerInventory::BelowFloor(const Eigen::Vector3d& p) const {
  return floor_ && floor_->TooLowForAMarker(p);
}

bool MarkerInventory::Reliable(const LabelEstimate& estimate) {
  return estimate.found && estimate.centroids.size() >= 3 &&
         (estimate.source == MarkerSource::kTrinocular ||
          estimate.source == MarkerSource::kTracked);
}

std::optional<Eigen::Vector3d> MarkerInventory::ModelPosition(int label,
                                                              const BodyState& body,
                                                              const LabelHistory& history,
                                                              bool* carried_local) const {
  if (carried_local != nullptr) *carried_local = false;
  if (!HasAnchor(body, label)) return std::nullopt;
  const MarkerAnchor& anchor = body.anchors[label];
  const std::optional<Eigen::Vector3d> local =
      label < history.NumLabels() ? history.LastLocal(label) : std::nullopt;
  // An unreliable offset (its spread finite but wide) still bounds where
  // the marker can be: a local position recorded from a wrong point that
  // drifted away is not carried on.
  const bool has_offset = std::isfinite(anchor.offset_spread_mm);
  if (local && anchor.has_segment_frame) {
    const Eigen::Vector3d carried =
        anchor.segment_origin_in_world_mm + anchor.world_from_segment * *local;
    const double bound = (anchor.offset_reliable ? 1.0 : 2.0) * options_.fit_reject_mm +
                         options_.spread_factor * anchor.offset_spread_mm;
    if (!has_offset || (carried - anchor.model_in_world_mm).norm() <= bound) {
      if (carried_local != nullptr) *carried_local = true;
      return carried;
    }
    return anchor.model_in_world_mm;
  }
  if (anchor.offset_reliable) return anchor.model_in_world_mm;
  return std::nullopt;
}

std::optional<Eigen::Vector3d> MarkerInventory::SegmentFilled(
    int label, const BodyState& body, const std::vector<LabelEstimate>& labels) const {
  if (!options_.segment_fill || !HasAnchor(body, label)) return std::nullopt;
  const int segment = body.anchors[label].segment;
  if (segment < 0 || !body.anchors[label].offset_reliable) return std::nullopt;
  constexpr int kMaxMembers = 16;
  int members[kMaxMembers];
  int n = 0;
  const int num_labels = std::min(body.NumLabels(), static_cast<int>(labels.size()));
  for (int l = 0; l < num_labels && n < kMaxMembers; ++l) {
    const MarkerAnchor& anchor = body.anchors[l];
    if (l == label || anchor.segment != segment || anchor.joint < 0 ||
        !anchor.offset_reliable || !PartnerDistances::Measured(labels[l]))
      continue;
    members[n++] = l;
  }
  if (n < 3) return std::nullopt;
  Eigen::Matrix3Xd model(3, n), seen(3, n);
  for (int i = 0; i < n; ++i) {
    model.col(i) = body.anchors[members[i]].model_in_world_mm;
    seen.col(i) = labels[members[i]].position_in_world_mm;
  }
  const Eigen::Matrix4d seen_from_model = Eigen::umeyama(model, seen, false);
  const Eigen::Matrix3d rotation = seen_from_model.topLeftCorner<3, 3>();
  const Eigen::Vector3d translation = seen_from_model.topRightCorner<3, 1>();
  const double rms = std::sqrt(
      ((rotation * model).colwise() + translation - seen).colwise().squaredNorm().mean());
  if (!std::isfinite(rms) || rms > options_.segment_fill_rms_mm) return std::nullopt;
  return rotation * body.anchors[label].model_in_world_mm + translation;
}

std::optional<Eigen::Vector3d> MarkerInventory::FilledInstead(
    int label, const Eigen::Vector3d& position, bool carried_local, const BodyState& body,
    const std::vector<LabelEstimate>& labels) const {
  const std::optional<Eigen::Vector3d> filled = SegmentFilled(label, body, labels);
  if (!filled) return std::nullopt;
  if (carried_local && (*filled - position).norm() <= options_.segment_fill_over_local_mm)
    return std::nullopt;
  return filled;
}

std::optional<Eigen::Vector3d> MarkerInventory::Reference(
    int label, const BodyState& body, const LabelHistory& history) const {
  if (std::optional<Eigen::Vector3d> predicted = history.Predict(label)) {
    if (HasAnchor(body, label)) {
      const MarkerAnchor& anchor = body.anchors[label];
      return ClampToJointDistance(*predicted, anchor.joint_in_world_mm,
                                  options_.prediction_joint_factor * anchor.distance_mm);
    }
    return predicted;
  }
  if (HasAnchor(body, label) && body.anchors[label].offset_reliable) {
    return body.anchors[label].model_in_world_mm;
  }
  return std::nullopt;
}

int MarkerInventory::RejectOffBody(const BodyState& body,
                                   std::vector<LabelEstimate>* labels,
                                   std::vector<int>* point_label) const {
  if (!body.valid) return 0;
  int rejected = 0;
  for (int l = 0; l < static_cast<int>(labels->size()); ++l) {
    LabelEstimate& estimate = (*labels)[l];
    if (!estimate.found || !HasAnchor(body, l)) continue;
    const MarkerAnchor& anchor = body.anchors[l];
    const double off =
        std::abs((estimate.position_in_world_mm - anchor.joint_in_world_mm).norm() -
                 anchor.distance_mm);
    const double limit = options_.envelope_tolerance_mm +
                         options_.spread_factor * anchor.distance_spread_mm;
    if (off <= limit) continue;
    if (estimate.point >= 0 && point_label != nullptr &&
        estimate.point < static_cast<int>(point_label->size())) {
      (*point_label)[estimate.point] = -1;
    }
    estimate.Clear();
    estimate.flags |= kFlagEnvelope;
    ++rejected;
  }
  return rejected;
}

int MarkerInventory::Monocular(const FrameObservations& obs, const BodyState& body,
                               const LabelHistory& history, CentroidOwners* owners,
                               std::vector<LabelEstimate>* labels,
                               const PartnerDistances* partners) const {
  if (!options_.monocular || !body.valid) return 0;
  const bool use_partners = partners != nullptr && options_.partners &&
                            partners->NumLabels() == static_cast<int>(labels->size());
  std::vector<Candidate> candidates;
  for (int l = 0; l < static_cast<int>(labels->size()); ++l) {
    if ((*labels)[l].found || !HasAnchor(body, l)) continue;
    if (history.GapFrames(l) + 1 > options_.monocular_max_gap_frames &&
        !body.anchors[l].offset_reliable) {
      continue;
    }
    const std::optional<Eigen::Vector3d> reference = Reference(l, body, history);
    if (!reference) continue;
    const MarkerAnchor& anchor = body.anchors[l];
    const double near_miss = options_.monocular_near_miss_mm +
                             options_.spread_factor * anchor.distance_spread_mm;
    for (int c = 0; c < obs.NumCameras() && c < static_cast<int>(cameras_.size()); ++c) {
      const std::optional<Eigen::Vector2d> pixel = cameras_[c].Project(*reference);
      if (!pixel) continue;
      obs.pixel_index[c].ForEachWithin(
          *pixel, options_.monocular_search_px, [&](int index, double) {
            if ((*owners)[c][index] != -1) return;
            const Ray3 ray = cameras_[c].BackProject(obs.pixels[c][index]);
            const MonocularHit hit = MonocularOnSphere(
                ray, anchor.joint_in_world_mm, anchor.distance_mm, *reference, near_miss);
            if (!hit.ok || BelowFloor(hit.point_in_world_mm) ||
                hit.distance_to_reference_mm > options_.monocular_gate_mm ||
                hit.other_distance_to_reference_mm - hit.distance_to_reference_mm <
                    options_.monocular_min_separation_mm) {
              return;
            }
            // Depth from a grazing ray is unreliable (a small radius error
            // moves the point far along the ray).
            const Eigen::Vector3d radial =
                hit.point_in_world_mm - anchor.joint_in_world_mm;
            if (hit.num_intersections > 0 &&
                std::abs(radial.dot(ray.direction_in_world)) <
                    options_.monocular_min_incidence * radial.norm()) {
              return;
            }
            if (use_partners) {
              int agree = 0, disagree = 0;
              CountPartnerAgreement(l, hit.point_in_world_mm, *partners, *labels, &agree,
                                    &disagree);
              if (disagree > 0) return;
            }
            candidates.push_back(
                {hit.distance_to_reference_mm, l, c, index, hit.point_in_world_mm});
          });
    }
  }
  SortCandidates(&candidates);
  int accepted = 0;
  for (const Candidate& k : candidates) {
    LabelEstimate& estimate = (*labels)[k.label];
    if (estimate.found || (*owners)[k.camera][k.index] != -1) continue;
    (*owners)[k.camera][k.index] = kMonocularOwner;
    estimate.found = true;
    estimate.position_in_world_mm = k.point_in_world_mm;
    estimate.source = MarkerSource::kMonocular;
    estimate.point = -1;
    estimate.centroids = {CentroidRef{k.camera, k.index}};
    const std::optional<Eigen::Vector2d> reprojected =
        cameras_[k.camera].Project(k.point_in_world_mm);
    estimate.residual_px = reprojected
                               ? (*reprojected - obs.pixels[k.camera][k.index]).norm()
                               : std::numeric_limits<double>::quiet_NaN();
    ++accepted;
  }
  return accepted;
}

int MarkerInventory::Acquire(const FrameObservations& obs,
                             const std::vector<LabelEstimate>& labels,
                             const CentroidLabels* track_frames,
                             const CentroidLabels* linked_labels,
                             const CentroidOwners& owners, int label, int camera,
                             const Eigen::Vector2d& pixel) const {
  if (options_.ray_acquire_px <= 0.0 || track_frames == nullptr ||
      camera >= static_cast<int>(track_frames->size()))
    return -1;
  const std::vector<int>& frames = (*track_frames)[camera];
  NearestTwo nearest;
  obs.pixel_index[camera].ForEachWithin(
      pixel, options_.ray_acquire_ratio * options_.ray_acquire_px,
      [&](int index, double) {
        const int linked = LinkedLabel(linked_labels, camera, index);
        if (owners[camera][index] != -1 || (linked >= 0 && linked != label)) return;
        nearest.Offer((obs.pixels[camera][index] - pixel).norm(), index);
      });
  const double best = nearest.best, second = nearest.second;
  const int best_index = nearest.index;
  if (best_index < 0 || best > options_.ray_acquire_px ||
      second < options_.ray_acquire_ratio * best ||
      best_index >= static_cast<int>(frames.size()) ||
      frames[best_index] < options_.ray_acquire_track_frames)
    return -1;
  // No other label without an image in this camera is as near the image.
  const Eigen::Vector2d& image = obs.pixels[camera][best_index];
  const Camera& cam = cameras_[camera];
  for (int n = 0; n < static_cast<int>(labels.size()); ++n) {
    const LabelEstimate& other = labels[n];
    if (n == label || !other.found) continue;
    if (std::any_of(other.centroids.begin(), other.centroids.end(),
                    [camera](const CentroidRef& r) { return r.camera == camera; }))
      continue;
    const std::optional<Eigen::Vector2d> at = cam.Project(other.position_in_world_mm);
    // A missing label's placement is as far off as its gap made it: one
    // projecting anywhere within the gate may be the image's marker.
    const double reach =
        other.source == MarkerSource::kPredicted
            ? std::max(options_.ray_acquire_ratio * best, options_.ray_acquire_px)
            : options_.ray_acquire_ratio * best;
    if (at && (*at - image).norm() < reach) return -1;
  }
  return best_index;
}

int MarkerInventory::PlaceOnRays(const FrameObservations& obs, const BodyState& body,
                                 const LabelHistory& history,
                                 const CentroidLabels* linked_labels,
                                 const std::vector<int>& placed, CentroidOwners* owners,
                                 std::vector<LabelEstimate>* labels,
                                 const PartnerDistances* partners,
                                 const std::vector<std::vector<RigidPartner>>* calibrated,
                                 const CentroidLabels* track_frames) const {
  if (!options_.ray_placement || !body.valid) return 0;
  const int num_labels = static_cast<int>(labels->size());
  const int num_cameras = std::min(obs.NumCameras(), static_cast<int>(cameras_.size()));
  // The labels whose images must not be taken: every other label with a
  // position (a placed neighbour's centroid is as likely as a found one's).
  std::vector<int> found;
  for (int n = 0; n < num_labels; ++n) {
    if ((*labels)[n].found) found.push_back(n);
  }
  std::vector<Candidate> candidates;
  for (const int l : placed) {
    const LabelEstimate& estimate = (*labels)[l];
    if (!estimate.found || estimate.point >= 0 || !HasAnchor(body, l) ||
        l >= history.NumLabels() || !history.EverMeasured(l) ||
        (!body.anchors[l].offset_reliable && !history.LastLocal(l)) ||
        (estimate.source != MarkerSource::kPredicted &&
         estimate.source != MarkerSource::kMonocular)) {
      continue;
    }
    const Eigen::Vector3d& position = estimate.position_in_world_mm;
    for (int c = 0; c < num_cameras; ++c) {
      const Camera& camera = cameras_[c];
      const std::optional<Eigen::Vector2d> pixel = camera.Project(position);
      if (!pixel || !camera.InImage(*pixel)) continue;
      // The gate in pixels at this depth: the image of a step across the
      // line of sight.
      const std::optional<double> gate_px =
          PixelsAcrossSight(camera, position, *pixel, options_.ray_gate_mm);
      if (!gate_px) continue;
      const double radius_px = *gate_px;
      NearestTwo nearest;
      obs.pixel_index[c].ForEachWithin(*pixel, radius_px, [&](int index, double) {
        if ((*owners)[c][index] != -1) return;
        // 2-D tracking links the centroid to another label's of f-1.
        const int linked = LinkedLabel(linked_labels, c, index);
        if (linked >= 0 && linked != l) return;
        nearest.Offer(
            PointLineDistanceMm(position, camera.BackProject(obs.pixels[c][index])),
            index);
      });
      const double best = nearest.best, second = nearest.second;
      const int best_index = nearest.index;
      // A far ray needs a clearer lead: the placement is that uncertain.
      const double margin =
          std::max(options_.ray_ambiguity_mm, options_.ray_ambiguity_ratio * best);
      if (best_index >= 0 && best <= options_.ray_gate_mm && second < best + margin)
        continue;  // ambiguous
      if (best_index < 0 || best > options_.ray_gate_mm) {
        const int acquired =
            Acquire(obs, *labels, track_frames, linked_labels, *owners, l, c, *pixel);
        if (acquired >= 0) {
          candidates.push_back({kAcquireCost + (obs.pixels[c][acquired] - *pixel).norm(),
                                l, c, acquired, position});
        }
        continue;
      }
      const Ray3 ray = camera.BackProject(obs.pixels[c][best_index]);
      bool theirs = false;
      for (const int n : found) {
        if (n != l &&
            PointLineDistanceMm((*labels)[n].position_in_world_mm, ray) < best + margin) {
          theirs = true;
          break;
        }
      }
      if (!theirs) candidates.push_back({best, l, c, best_index, position});
    }
  }
  SortCandidates(&candidates);
  // Per label, the rays it took (camera, centroid).
  std::vector<std::vector<CentroidRef>> taken(num_labels);
  for (const Candidate& k : candidates) {
    if ((*owners)[k.camera][k.index] != -1) continue;
    (*owners)[k.camera][k.index] = kMonocularOwner;
    taken[k.label].push_back(CentroidRef{k.camera, k.index});
  }
  const bool use_partner_depth = partners != nullptr && options_.ray_partner_depth &&
                                 partners->NumLabels() == num_labels;
  const AdmittedPairs admitted_pair(partners, calibrated, num_labels);
  auto admitted = [&](int l, int n) {
    return PartnerDistances::Measured((*labels)[n]) && admitted_pair(l, n);
  };
  // Across the ray the image holds the point; along it, the placement's prior.
  constexpr double kAcrossSigmaMm = 0.5;
  int moved = 0;
  for (int l = 0; l < num_labels; ++l) {
    std::vector<CentroidRef>& refs = taken[l];
    if (refs.empty()) continue;
    LabelEstimate& estimate = (*labels)[l];
    const Eigen::Vector3d prior = estimate.position_in_world_mm;
    // The point nearest the rays, with a faint pull to the prior that fixes
    // the depth along a single ray.
    auto nearest = [&](const std::vector<CentroidRef>& use) {
      std::vector<Ray3> rays;
      for (const CentroidRef& ref : use)
        rays.push_back(
            cameras_[ref.camera].BackProject(obs.pixels[ref.camera][ref.index]));
      return NearestPointToLines(rays, prior, 1e-6);
    };
    Eigen::Vector3d point = nearest(refs);
    if (refs.size() > 1) {
      // The rays meet near each other and, in depth too, near the placement
      // (a ghost's ray that happens to cross the marker's does not move it
      // far along the other).
      bool agree = (point - prior).norm() <= 0.5 * options_.ray_gate_mm;
      for (const CentroidRef& ref : refs) {
        const Ray3 ray =
            cameras_[ref.camera].BackProject(obs.pixels[ref.camera][ref.index]);
        agree = agree && PointLineDistanceMm(point, ray) <= options_.ray_consistency_mm;
      }
      if (!agree) {
        // Keep the ray nearest the prior (the candidates came sorted).
        for (size_t i = 1; i < refs.size(); ++i)
          (*owners)[refs[i].camera][refs[i].index] = -1;
        refs.resize(1);
        point = nearest(refs);
      }
    }
    if (refs.size() == 1 && use_partner_depth) {
      // One ray: across it the image fixes the point; along it, the
      // distances to the rigid partners measured now, the skeleton's depth
      // as the prior.
      const PartnerTerms terms = LearnedPartnerTerms(
          *partners, l, *labels, [&](int n) { return admitted(l, n); });
      if (!terms.at.empty()) {
        const Eigen::Vector3d along =
            cameras_[refs[0].camera]
                .BackProject(obs.pixels[refs[0].camera][refs[0].index])
                .direction_in_world;
        const Eigen::Matrix3d information =
            (Eigen::Matrix3d::Identity() - along * along.transpose()) /
                (kAcrossSigmaMm * kAcrossSigmaMm) +
            along * along.transpose() / (kPlacementPriorSigmaMm * kPlacementPriorSigmaMm);
        point = RefineByPartnerDistances(point, information, terms.at, terms.distance,
                                         terms.sigma);
      }
    }
    if (BelowFloor(point)) {
      // A mirror image's ray: the image is not the marker's.
      for (const CentroidRef& ref : refs) (*owners)[ref.camera][ref.index] = -1;
      continue;
    }
    if (estimate.source == MarkerSource::kMonocular) {
      for (const CentroidRef& ref : estimate.centroids) {
        if ((*owners)[ref.camera][ref.index] == kMonocularOwner)
          (*owners)[ref.camera][ref.index] = -1;
      }
    }
    estimate.position_in_world_mm = point;
    estimate.source = MarkerSource::kMonocular;
    // Not a 3-D point tracked from the label's: it does not teach the label's
    // local position (a wrong image would be carried on as its depth).
    estimate.placed_on_rays = true;
    estimate.centroids.clear();
    double worst_px = 0.0;
    for (const CentroidRef& ref : refs) {
      estimate.centroids.push_back(ref);
      const std::optional<Eigen::Vector2d> reprojected =
          cameras_[ref.camera].Project(point);
      worst_px =
          std::max(worst_px,
                   reprojected ? (*reprojected - obs.pixels[ref.camera][ref.index]).norm()
                               : std::numeric_limits<double>::quiet_NaN());
    }
    estimate.residual_px = worst_px;
    ++moved;
  }
  return moved;
}

bool MarkerInventory::RigidWithFound(int label, const Eigen::Vector3d& point_in_world_mm,
                                     const BodyState& body,
                                     const std::vector<LabelEstimate>& labels,
                                     const std::function<bool(int)>& counts) const {
  const MarkerAnchor& anchor = body.anchors[label];
  for (int n = 0; n < static_cast<int>(labels.size()); ++n) {
    const LabelEstimate& other = labels[n];
    if (n == label || !other.found || other.source == MarkerSource::kPredicted) continue;
    if (!HasAnchor(body, n) || !body.Related(label, n) || !counts(n)) continue;
    const MarkerAnchor& other_anchor = body.anchors[n];
    if (!SegmentRigidityHolds(point_in_world_mm, anchor.distance_mm,
                              other.position_in_world_mm, other_anchor.distance_mm,
                              body.JointDistanceMm(label, n),
                              options_.rigidity_tolerance_mm)) {
      return false;
    }
    // Beyond the paper: with reliable local offsets on one segment, the two
    // markers keep their model distance.
    if (anchor.offset_reliable && other_anchor.offset_reliable &&
        anchor.segment == other_anchor.segment && anchor.segment >= 0) {
      const double model_distance =
          (anchor.model_in_world_mm - other_anchor.model_in_world_mm).norm();
      const double distance = (point_in_world_mm - other.position_in_world_mm).norm();
      const double slack = options_.rigidity_tolerance_mm +
                           options_.spread_factor *
                               (anchor.offset_spread_mm + other_anchor.offset_spread_mm);
      if (std::abs(distance - model_distance) > slack) return false;
    }
  }
  return true;
}

int MarkerInventory::CheckReacquired(
    const BodyState& body, const LabelHistory& history,
    std::vector<LabelEstimate>* labels, std::vector<int>* point_label,
    const std::vector<std::vector<RigidPartner>>* calibrated) const {
  if (!options_.reacquisition_check || !body.valid) return 0;
  const int num_labels = static_cast<int>(labels->size());
  if (history.NumLabels() != num_labels) return 0;
  // Carried from a placed, predicted or monocular position in f-1.
  auto reacquired = [&](int l) {
    const LabelEstimate& e = (*labels)[l];
    return e.found && e.point >= 0 && history.Depth(l) >= 1 && !history.Measured(l, 1);
  };
  // A label tracked on from a measured point of f-1, measured again now.
  auto continuing = [&](int n) {
    return history.Depth(n) >= 1 && history.Measured(n, 1) && !reacquired(n) &&
           PartnerDistances::Measured((*labels)[n]);
  };
  std::vector<int> dropped;
  for (int l = 0; l < num_labels; ++l) {
    if (!reacquired(l) || !HasAnchor(body, l)) continue;
    const Eigen::Vector3d& at = (*labels)[l].position_in_world_mm;
    if (!RigidWithFound(l, at, body, *labels, continuing)) {
      dropped.push_back(l);
      continue;
    }
    if (calibrated == nullptr || static_cast<int>(calibrated->size()) != num_labels ||
        history.EverMeasured(l) || options_.first_sighting_slack_mm <= 0.0)
      continue;
    for (const RigidPartner& p : (*calibrated)[l]) {
      if (!continuing(p.label)) continue;
      const double miss =
          std::abs((at - (*labels)[p.label].position_in_world_mm).norm() - p.distance_mm);
      if (miss > options_.pair_swap_tolerance_mm + options_.spread_factor * p.spread_mm +
                     options_.first_sighting_slack_mm) {
        dropped.push_back(l);
        break;
      }
    }
  }
  return DropRejectedLabels(dropped, point_label, labels, kFlagRigidityFailure);
}

int MarkerInventory::ClosestLimb(const std::vector<ReconstructedPoint>& points,
                                 const BodyState& body, const LabelHistory& history,
                                 const CentroidLabels* linked_labels,
                                 std::vector<int>* point_label,
                                 std::vector<LabelEstimate>* labels,
                                 InventoryStepStats* stats) const {
  if (!options_.closest_limb || !body.valid) return 0;
  const int num_labels = static_cast<int>(labels->size());
  std::vector<std::optional<Eigen::Vector3d>> references(num_labels);
  for (int l = 0; l < num_labels; ++l) {
    if (!(*labels)[l].found && HasAnchor(body, l))
      references[l] = Reference(l, body, history);
  }
  // Labels unseen for long have an uncertain reference: a wide gate, after
  // the recently seen ones (their cost is offset), and never when another
  // lost label wants the same point about as much.
  constexpr double kLostCostOffset = 1e6;
  constexpr double kLostAmbiguityMm = 5.0;
  std::vector<Candidate> candidates;
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    if ((*point_label)[i] != -1) continue;
    const Eigen::Vector3d& p = points[i].position_in_world_mm;
    for (int l = 0; l < num_labels; ++l) {
      if ((*labels)[l].found || !references[l]) continue;
      const MarkerAnchor& anchor = body.anchors[l];
      const double sphere_off =
          std::abs((p - anchor.joint_in_world_mm).norm() - anchor.distance_mm);
      if (sphere_off > options_.closest_limb_tolerance_mm +
                           options_.spread_factor * anchor.distance_spread_mm) {
        continue;
      }
      const bool lost = history.GapFrames(l) + 1 > options_.model_placement_after_frames;
      const double distance = (p - *references[l]).norm();
      if (distance >
          (lost ? options_.closest_limb_lost_gate_mm : options_.closest_limb_gate_mm)) {
        continue;
      }
      if (linked_labels != nullptr) {
        bool contradicted = false;
        for (const CentroidRef& ref : points[i].centroids) {
          const int linked = LinkedLabel(linked_labels, ref.camera, ref.index);
          if (linked >= 0 && linked != l) contradicted = true;
        }
        if (contradicted) {
          if (stats != nullptr) ++stats->agreement_failures;
          continue;
        }
      }
      const double cost =
          lost ? kLostCostOffset + sphere_off + 0.25 * distance : distance + sphere_off;
      candidates.push_back({cost, l, -1, i, p});
    }
  }
  for (Candidate& a : candidates) {
    if (a.cost < kLostCostOffset) continue;
    for (const Candidate& b : candidates) {
      if (b.index == a.index && b.label != a.label && b.cost >= kLostCostOffset &&
          std::abs(b.cost - a.cost) < kLostAmbiguityMm) {
        a.label = -1;
        break;
      }
    }
  }
  std::erase_if(candidates, [](const Candidate& c) { return c.label < 0; });
  SortCandidates(&candidates);
  int accepted = 0;
  for (const Candidate& k : candidates) {
    LabelEstimate& estimate = (*labels)[k.label];
    if (estimate.found || (*point_label)[k.index] != -1) continue;
    const bool rigid = RigidWithFound(k.label, k.point_in_world_mm, body, *labels,
                                      [](int) { return true; });
    if (!rigid) {
      estimate.flags |= kFlagRigidityFailure;
      if (stats != nullptr) ++stats->rigidity_failures;
      continue;
    }
    estimate.SetFromPoint(points[k.index], k.index, MarkerSource::kClosestLimb);
    (*point_label)[k.index] = k.label;
    ++accepted;
  }
  return accepted;
}

int MarkerInventory::Bind(const BodyState& body,
                          std::vector<LabelEstimate>* labels) const {
  if (!options_.binding || !body.valid) return 0;
  int bound = 0;
  for (int l = 0; l < static_cast<int>(labels->size()); ++l) {
    LabelEstimate& estimate = (*labels)[l];
    if (!estimate.found || Reliable(estimate) || !HasAnchor(body, l)) continue;
    if (estimate.source == MarkerSource::kPredicted) continue;
    const MarkerAnchor& anchor = body.anchors[l];
    const BindResult result = BindToJointSphere(
        estimate.position_in_world_mm, anchor.joint_in_world_mm, anchor.distance_mm,
        options_.binding_tolerance_mm +
            options_.spread_factor * anchor.distance_spread_mm);
    if (!result.moved) continue;
    estimate.position_in_world_mm = result.position_in_world_mm;
    estimate.source = MarkerSource::kBound;
    estimate.flags |= kFlagBound;
    ++bound;
  }
  return bound;
}

int MarkerInventory::Predict(const BodyState& body, const LabelHistory& history,
                             std::vector<LabelEstimate>* labels,
                             std::vector<int>* deferred) const {
  if (!options_.prediction) return 0;
  int predicted = 0;
  for (int l = 0; l < static_cast<int>(labels->size()); ++l) {
    LabelEstimate& estimate = (*labels)[l];
    if (estimate.found) continue;
    const bool anchored = HasAnchor(body, l);
    // Frames unseen including this one.
    const int gap = std::min(history.GapFrames(l), 1 << 20) + 1;
    const int depth = std::min(history.Depth(l), LabelHistory::kDepth);
    std::optional<Eigen::Vector3d> position;
    if (gap <= options_.model_placement_after_frames && depth >= 2 &&
        history.Measured(l, depth)) {
      position = history.Predict(l);
    } else if (anchored) {
      if (deferred != nullptr) deferred->push_back(l);
      continue;
    } else if (gap <= options_.unbound_prediction_frames) {
      position = history.Predict(l);
    }
    if (!position) continue;
    if (anchored) {
      const MarkerAnchor& anchor = body.anchors[l];
      *position =
          ClampToJointDistance(*position, anchor.joint_in_world_mm,
                               options_.prediction_joint_factor * anchor.distance_mm);
    }
    estimate.found = true;
    estimate.position_in_world_mm = *position;
    estimate.source = MarkerSource::kPredicted;
    estimate.point = -1;
    estimate.centroids.clear();
    estimate.residual_px = std::numeric_limits<double>::quiet_NaN();
    estimate.flags |= kFlagPredicted;
    ++predicted;
  }
  return predicted;
}

int MarkerInventory::PlaceFromModel(
    const BodyState& fitted_body, const LabelHistory& history,
    const std::vector<int>& deferred, std::vector<LabelEstimate>* labels,
    const PartnerDistances* partners,
    const std::vector<std::vector<RigidPartner>>* calibrated) const {
  int placed = 0;
  constexpr int kMinSeen = 10;
  constexpr double kSteadyMm = 2.0;
  const bool use_calibrated = calibrated != nullptr &&
                              options_.calibrated_placement_sigma_mm > 0.0 &&
                              calibrated->size() == labels->size();
  const bool use_partners = partners != nullptr && options_.partners &&
                            partners->NumLabels() == static_cast<int>(labels->size());
  const AdmittedPairs admitted_pair(partners, calibrated,
                                    static_cast<int>(labels->size()));
  std::vector<Eigen::Vector3d> now_in_world_mm;
  std::vector<bool> reliable_now;
  if (use_partners || use_calibrated) {
    for (const LabelEstimate& estimate : *labels) {
      now_in_world_mm.push_back(estimate.position_in_world_mm);
      reliable_now.push_back(PartnerDistances::Measured(estimate));
    }
  }
  for (int l : deferred) {
    LabelEstimate& estimate = (*labels)[l];
    if (estimate.found || !HasAnchor(fitted_body, l)) continue;
    const MarkerAnchor& anchor = fitted_body.anchors[l];
    bool carried_local = false;
    std::optional<Eigen::Vector3d> position =
        ModelPosition(l, fitted_body, history, &carried_local);
    if (!position && history.Depth(l) >= 1) {
      position =
          history.Position(l, 1) + (anchor.joint_in_world_mm - history.Joint(l, 1));
    }
    // Never seen (not in the seed) and its offset not reliable: the offset
    // all the same, rather than no position at all.
    if (!position && std::isfinite(anchor.offset_spread_mm)) {
      position = anchor.model_in_world_mm;
    }
    if (!position) continue;
    *position =
        ClampToJointDistance(*position, anchor.joint_in_world_mm,
                             options_.prediction_joint_factor * anchor.distance_mm);
    // Where rigid partners learned in this capture cannot carry it, its
    // segment's measured markers may (the model's offsets, SegmentFilled);
    // a local position this capture saw, carried by the fitted segment, is
    // kept unless the two are far apart (the fitted segment off its
    // markers).
    auto fill = [&]() {
      if (const std::optional<Eigen::Vector3d> moved =
              FilledInstead(l, *position, carried_local, fitted_body, *labels))
        *position = *moved;
    };
    if (use_partners) {
      // The marker's rigid partners seen now place it better than the
      // fitted skeleton where they can (the model's offsets are biased in
      // postures calibration did not show).
      const Eigen::Vector3d fitted = *position;
      auto usable = [&](int n) {
        return reliable_now[n] && admitted_pair(l, n, fitted, now_in_world_mm[n]);
      };
      std::vector<int> rigid;
      for (const int n : partners->Rigid(l))
        if (usable(n)) rigid.push_back(n);
      constexpr double kMinPartnerSpreadMm = 15.0;
      if (const std::optional<Eigen::Vector3d> carried = partners->Carried(
              l, rigid, now_in_world_mm, reliable_now, kMinPartnerSpreadMm)) {
        position = carried;
      } else {
        fill();
      }
      // The measured labels are not moved by this loop: their positions in
      // `labels` are those of now.
      const PartnerTerms terms = LearnedPartnerTerms(*partners, l, *labels, usable);
      if (terms.at.size() >= 2)
        *position = RefineByPartnerDistances(*position, kPlacementPriorSigmaMm, terms.at,
                                             terms.distance, terms.sigma);
    } else {
      fill();
    }
    if (use_calibrated && !anchor.offset_reliable) {
      // The distances the calibration motion kept, to the partners measured
      // now: a wrist bar's end 150 +- 4 mm from the other.
      std::vector<Eigen::Vector3d> at;
      std::vector<double> distance, sigma;
      for (const RigidPartner& p : (*calibrated)[l]) {
        if (!reliable_now[p.label]) continue;
        // Not where this capture measured the pair otherwise (a shoulder
        // marker rides the shoulder girdle, which the calibration's motion
        // may not have raised).
        if (!p.Confirmed(kMinSeen,
                         options_.pair_reassign_tolerance_mm + 2.0 * p.spread_mm,
                         kSteadyMm + 2.0 * p.spread_mm))
          continue;
        at.push_back(now_in_world_mm[p.label]);
        distance.push_back(p.distance_mm);
        sigma.push_back(options_.calibrated_placement_sigma_mm + 2.0 * p.spread_mm);
      }
      if (!at.empty())
        *position = RefineByPartnerDistances(*position, kPlacementPriorSigmaMm, at,
                                             distance, sigma);
    }
    estimate.found = true;
    estimate.position_in_world_mm = *position;
    estimate.source = MarkerSource::kPredicted;
    estimate.point = -1;
    estimate.centroids.clear();
    estimate.residual_px = std::numeric_limits<double>::quiet_NaN();
    estimate.flags |= kFlagPredicted;
    ++placed;
  }
  return placed;
}

int MarkerInventory::ResolveSegmentSwaps(const BodyState& fitted_body,
                                         std::vector<LabelEstimate>* labels,
                                         std::vector<int>* point_label) const {
  if (!options_.segment_swap_check || !fitted_body.valid) return 0;
  const int num_labels = static_cast<int>(labels->size());
  // Per segment, its labels with a reliable offset found on a measured point.
  std::vector<std::vector<int>> on_segment;
  for (int l = 0; l < num_labels && l < fitted_body.NumLabels(); ++l) {
    const MarkerAnchor& anchor = fitted_body.anchors[l];
    const bool offset_usable =
        anchor.offset_reliable ||
        (std::isfinite(anchor.offset_spread_mm) &&
         anchor.offset_spread_mm <= options_.segment_swap_max_spread_mm);
    if (anchor.joint < 0 || anchor.segment < 0 || !offset_usable ||
        !anchor.has_segment_frame || !PartnerDistances::Measured((*labels)[l]))
      continue;
    if (anchor.segment >= static_cast<int>(on_segment.size()))
      on_segment.resize(anchor.segment + 1);
    on_segment[anchor.segment].push_back(l);
  }
  // RMS of the rigid motion (Umeyama, no scale) of the segment's origin and
  // model positions onto the origin and the labels' points, with labels a and
  // b exchanged when a >= 0.
  auto residual = [&](const std::vector<int>& members, int a, int b) {
    const int n = static_cast<int>(members.size()) + 1;
    Eigen::Matrix3Xd model(3, n), seen(3, n);
    const MarkerAnchor& first = fitted_body.anchors[members[0]];
    model.col(0) = seen.col(0) = first.segment_origin_in_world_mm;
    for (int i = 0; i < n - 1; ++i) {
      int l = members[i];
      model.col(i + 1) = fitted_body.anchors[l].model_in_world_mm;
      if (l == a) {
        l = b;
      } else if (l == b) {
        l = a;
      }
      seen.col(i + 1) = (*labels)[l].position_in_world_mm;
    }
    const Eigen::Matrix4d seen_from_model = Eigen::umeyama(model, seen, false);
    const Eigen::Matrix3Xd moved =
        (seen_from_model.topLeftCorner<3, 3>() * model).colwise() +
        seen_from_model.topRightCorner<3, 1>();
    return std::sqrt((moved - seen).colwise().squaredNorm().mean());
  };
  int swapped = 0;
  for (const std::vector<int>& members : on_segment) {
    // Three markers and the origin: four points, so a mirrored layout (two
    // markers exchanged) is no rigid motion of the model.
    if (members.size() < 3) continue;
    double spread_sq = 0.0;
    for (int l : members) {
      const MarkerAnchor& anchor = fitted_body.anchors[l];
      if (!anchor.offset_reliable)
        spread_sq += anchor.offset_spread_mm * anchor.offset_spread_mm;
    }
    const double fits_mm =
        options_.segment_swap_min_rms_mm + std::sqrt(spread_sq / members.size());
    const double now = residual(members, -1, -1);
    if (now <= fits_mm) continue;
    double best = now;
    int best_a = -1, best_b = -1;
    for (size_t i = 0; i < members.size(); ++i) {
      for (size_t j = i + 1; j < members.size(); ++j) {
        const double r = residual(members, members[i], members[j]);
        if (r < best) {
          best = r;
          best_a = members[i];
          best_b = members[j];
        }
      }
    }
    constexpr double kSwapGain = 3.0;
    if (best_a < 0 || best * kSwapGain > now || best > fits_mm) continue;
    ExchangeLabels(best_a, best_b, labels, point_label);
    ++swapped;
  }
  return swapped;
}

int MarkerInventory::ResolvePairSwaps(
    const std::vector<std::vector<RigidPartner>>& partners,
    std::vector<LabelEstimate>* labels, std::vector<int>* point_label) const {
  const int num_labels = static_cast<int>(labels->size());
  if (!options_.pair_swap_check || static_cast<int>(partners.size()) != num_labels)
    return 0;
  auto measured = [&](int l) { return PartnerDistances::Measured((*labels)[l]); };
  // The calibrated distances of label l placed at `at` to its measured
  // partners (`other` placed at `other_at`): held and failed.
  // `squared` (may be null) sums the squared misses of the distances to
  // labels other than `other` (the pair's own is the same either way round).
  auto count = [&](int l, const Eigen::Vector3d& at, int other,
                   const Eigen::Vector3d& other_at, int* held, int* failed,
                   double* squared) {
    for (const RigidPartner& p : partners[l]) {
      if (!measured(p.label)) continue;
      const Eigen::Vector3d& q =
          p.label == other ? other_at : (*labels)[p.label].position_in_world_mm;
      const double tolerance =
          options_.pair_swap_tolerance_mm + options_.spread_factor * p.spread_mm;
      const double miss = std::abs((at - q).norm() - p.distance_mm);
      if (squared != nullptr && p.label != other) *squared += miss * miss;
      if (miss <= tolerance) {
        ++*held;
      } else {
        ++*failed;
      }
    }
  };
  // Only labels with a failing distance start an exchange (most frames: none).
  std::vector<int> doubtful;
  for (int l = 0; l < num_labels; ++l) {
    if (!measured(l)) continue;
    int held = 0, failed = 0;
    count(l, (*labels)[l].position_in_world_mm, -1, Eigen::Vector3d::Zero(), &held,
          &failed, nullptr);
    if (failed > 0) doubtful.push_back(l);
  }
  int exchanged = 0;
  for (int round = 0; round < num_labels && !doubtful.empty(); ++round) {
    int best_a = -1, best_b = -1, best_mended = 0;
    for (int a : doubtful) {
      const Eigen::Vector3d& pa = (*labels)[a].position_in_world_mm;
      for (int b = 0; b < num_labels; ++b) {
        if (b == a || !measured(b)) continue;
        const Eigen::Vector3d& pb = (*labels)[b].position_in_world_mm;
        if ((pa - pb).norm() > options_.pair_swap_reach_mm) continue;
        int held_now = 0, failed_now = 0, held_after = 0, failed_after = 0;
        double squared_now = 0.0, squared_after = 0.0;
        count(a, pa, b, pb, &held_now, &failed_now, &squared_now);
        count(b, pb, a, pa, &held_now, &failed_now, &squared_now);
        if (failed_now < 2) continue;
        count(a, pb, b, pa, &held_after, &failed_after, &squared_after);
        count(b, pa, a, pb, &held_after, &failed_after, &squared_after);
        if (failed_after > 0 || held_after < 2) continue;
        // Exchanged, the distances must fit clearly better, not only within
        // their tolerance: a wrist bar's two ends lie nearly as far from the
        // forearm's marker, and a forearm's twist in another motion takes
        // both distances just past it (HDM05 bd: LFRM-LWRA 13.4 mm and
        // LFRM-LWRB 17.2 mm off, exchanged 7.7 and 4.0, the elbow's 8.6 ->
        // 13 and 7.3 -> 14.3: RMS 12.3 -> 10.6 mm).
        const double gain = options_.pair_swap_gain;
        if (gain * gain * squared_after > squared_now) continue;
        if (failed_now > best_mended) {
          best_mended = failed_now;
          best_a = a;
          best_b = b;
        }
      }
    }
    if (best_a < 0) break;
    ExchangeLabels(best_a, best_b, labels, point_label);
    ++exchanged;
    doubtful.erase(std::remove_if(doubtful.begin(), doubtful.end(),
                                  [&](int l) { return l == best_a || l == best_b; }),
                   doubtful.end());
  }
  return exchanged;
}

int MarkerInventory::ReassignByPairs(
    const std::vector<ReconstructedPoint>& points,
    const std::vector<std::vector<RigidPartner>>& partners, const BodyState& fitted_body,
    const LabelHistory& history, std::vector<LabelEstimate>* labels,
    std::vector<int>* point_label) const {
  const int num_labels = static_cast<int>(labels->size());
  if (!options_.pair_reassign || static_cast<int>(partners.size()) != num_labels ||
      static_cast<int>(point_label->size()) != static_cast<int>(points.size()))
    return 0;
  auto measured = [&](int l) { return PartnerDistances::Measured((*labels)[l]); };
  constexpr int kMaxCandidates = 7;
  constexpr double kNearMarginMm = 20.0;
  int taken = 0;
  for (int a = 0; a < num_labels; ++a) {
    // Placed somewhere (predicted, monocular), or expected by the fitted
    // skeleton; not measured.
    // A monocular or closest-limb label whose distances fail is more likely
    // on a wrong ray than its measured partners on wrong points.
    const LabelEstimate& lost = (*labels)[a];
    if (lost.found && lost.source != MarkerSource::kPredicted) continue;
    const std::optional<Eigen::Vector3d> expected =
        lost.found ? std::optional<Eigen::Vector3d>(lost.position_in_world_mm)
                   : ModelPosition(a, fitted_body, history);
    if (!expected) continue;
    const Eigen::Vector3d placed = *expected;
    const double gate = options_.pair_reassign_gate_mm;
    // The group: the label and its measured calibrated partners.
    std::vector<int> group = {a};
    for (const RigidPartner& p : partners[a])
      if (measured(p.label)) group.push_back(p.label);
    const int n = static_cast<int>(group.size());
    if (n < 3 || n > 4) continue;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (int i = 1; i < n; ++i) centre += (*labels)[group[i]].position_in_world_mm;
    centre /= n - 1;
    // Candidates: the partners' points, then the nearest anonymous ones.
    std::vector<int> candidates;
    for (int i = 1; i < n; ++i) candidates.push_back((*labels)[group[i]].point);
    std::vector<std::pair<double, int>> free;
    for (int i = 0; i < static_cast<int>(points.size()); ++i) {
      if ((*point_label)[i] != -1 && (*point_label)[i] != a) continue;
      if (points[i].NumCameras() < 2) continue;
      const double d = (points[i].position_in_world_mm - centre).norm();
      if (d <= options_.pair_swap_reach_mm) free.push_back({d, i});
    }
    std::sort(free.begin(), free.end());
    for (const auto& [d, i] : free) {
      if (static_cast<int>(candidates.size()) >= kMaxCandidates) break;
      candidates.push_back(i);
    }
    const int num_candidates = static_cast<int>(candidates.size());
    if (num_candidates < n) continue;
    // The label's own point (a monocular label has none) and the points it
    // could take.
    int own = -1;
    bool reachable = false;
    for (int c = 0; c < num_candidates; ++c) {
      if (candidates[c] == (*labels)[a].point) own = c;
      reachable = reachable ||
                  (points[candidates[c]].position_in_world_mm - placed).norm() <= gate;
    }
    if (!reachable) continue;
    // Held and failed calibrated distances of the group's labels placed at
    // `at` (index into candidates, -1: no position), partners outside the
    // group where they are when measured.
    std::vector<int> at(n, -1);
    auto position_of = [&](int l, const Eigen::Vector3d** out) {
      for (int g = 0; g < n; ++g) {
        if (group[g] != l) continue;
        if (at[g] < 0) return false;
        *out = &points[candidates[at[g]]].position_in_world_mm;
        return true;
      }
      if (!measured(l)) return false;
      *out = &(*labels)[l].position_in_world_mm;
      return true;
    };
    auto score = [&](int* held, int* failed) {
      *held = *failed = 0;
      for (int g = 0; g < n; ++g) {
        const Eigen::Vector3d* p = nullptr;
        if (!position_of(group[g], &p)) continue;
        for (const RigidPartner& q : partners[group[g]]) {
          // A pair inside the group counts once.
          const auto in_group = std::find(group.begin(), group.begin() + g, q.label);
          if (in_group != group.begin() + g) continue;
          const Eigen::Vector3d* other = nullptr;
          if (!position_of(q.label, &other)) continue;
          // Held closely (evidence to move labels), or failed beyond the
          // swap check's tolerance; in between neither.
          const double deviation = std::abs((*p - *other).norm() - q.distance_mm);
          if (deviation <= options_.pair_reassign_tolerance_mm + 2.0 * q.spread_mm) {
            ++*held;
          } else if (deviation > options_.pair_swap_tolerance_mm +
                                     options_.spread_factor * q.spread_mm) {
            ++*failed;
          }
        }
      }
    };
    // The present assignment.
    at[0] = own;
    for (int g = 1; g < n; ++g) at[g] = g - 1;
    const std::vector<int> present = at;
    int held_now = 0, failed_now = 0;
    score(&held_now, &failed_now);
    // Every assignment of the group to distinct candidates (the label takes
    // one, a partner may lose its point) under which no distance fails,
    // ranked by the distances held, then by how near the label's point is to
    // where it is placed (a single distance holds both ways round).
    int best_held = -1, second_held = -1;
    double best_near = 0.0, second_near = 0.0;
    std::vector<int> best;
    std::vector<uint8_t> used(num_candidates, 0);
    std::function<void(int)> assign = [&](int g) {
      if (g == n) {
        int held = 0, failed = 0;
        score(&held, &failed);
        if (failed > 0) return;
        const double near =
            (points[candidates[at[0]]].position_in_world_mm - placed).norm();
        if (held > best_held || (held == best_held && near < best_near)) {
          second_held = best_held;
          second_near = best_near;
          best_held = held;
          best_near = near;
          best = at;
        } else if (held > second_held || (held == second_held && near < second_near)) {
          second_held = held;
          second_near = near;
        }
        return;
      }
      // A partner may lose its point (the point the label's, its own unseen).
      if (g > 0) {
        at[g] = -1;
        assign(g + 1);
      }
      for (int c = 0; c < num_candidates; ++c) {
        if (used[c]) continue;
        if (g == 0 && (points[candidates[c]].position_in_world_mm - placed).norm() > gate)
          continue;
        used[c] = 1;
        at[g] = c;
        assign(g + 1);
        used[c] = 0;
      }
      at[g] = -1;
    };
    assign(0);
    if (best.empty() || best == present || best_held < held_now + 2 ||
        (second_held == best_held && second_near < best_near + kNearMarginMm))
      continue;
    // Apply: estimates of the partners' points move with the points.
    std::vector<LabelEstimate> before(n);
    for (int g = 0; g < n; ++g) before[g] = (*labels)[group[g]];
    for (int g = 0; g < n; ++g) {
      LabelEstimate& estimate = (*labels)[group[g]];
      if (estimate.point >= 0 && (*point_label)[estimate.point] == group[g])
        (*point_label)[estimate.point] = -1;
    }
    for (int g = 0; g < n; ++g) {
      LabelEstimate& estimate = (*labels)[group[g]];
      const uint32_t flags = before[g].flags;
      const int c = best[g];
      if (c < 0) {
        estimate.Clear();
        estimate.flags = flags | kFlagFitRejected;
        continue;
      }
      if (c < n - 1) {
        estimate = before[c + 1];  // candidate c is partner group[c + 1]'s point
      } else {
        estimate.SetFromPoint(points[candidates[c]], candidates[c],
                              MarkerSource::kClosestLimb);
      }
      estimate.flags = flags;
      (*point_label)[candidates[c]] = group[g];
      if (candidates[c] != before[g].point) ++taken;
    }
  }
  return taken;
}

int MarkerInventory::RejectByFit(const BodyState& fitted_body,
                                 const LabelHistory& history,
                                 std::vector<LabelEstimate>* labels,
                                 std::vector<int>* point_label, int* vetoed,
                                 const PartnerDistances* partners,
                                 const std::vector<uint8_t>* insistent) const {
  if (vetoed != nullptr) *vetoed = 0;
  if (!options_.fit_check || !fitted_body.valid) return 0;
  const int num_labels = static_cast<int>(labels->size());
  // Measured in f-1 and found with a point in f.
  auto measured = [&](int l) {
    return l < history.NumLabels() && history.Measured(l, 1) && (*labels)[l].found &&
           (*labels)[l].point >= 0;
  };
  auto kept_its_distances = [&](int l) {
    if (!measured(l)) return false;
    int partners = 0, consistent = 0;
    for (int n = 0; n < num_labels; ++n) {
      if (n == l || !measured(n) || !HasAnchor(fitted_body, n) ||
          !fitted_body.Related(l, n))
        continue;
      ++partners;
      const double now =
          ((*labels)[l].position_in_world_mm - (*labels)[n].position_in_world_mm).norm();
      const double before = (history.Position(l, 1) - history.Position(n, 1)).norm();
      if (std::abs(now - before) <= options_.fit_consistency_mm) ++consistent;
    }
    return partners >= 2 && consistent >= 2 && 3 * consistent >= 2 * partners;
  };
  std::vector<int> off_labels;
  for (int l = 0; l < num_labels; ++l) {
    const LabelEstimate& estimate = (*labels)[l];
    if (!estimate.found || estimate.point < 0 || !HasAnchor(fitted_body, l)) continue;
    const MarkerAnchor& anchor = fitted_body.anchors[l];
    const double spread = options_.spread_factor * anchor.offset_spread_mm;
    bool off = false;
    const std::optional<Eigen::Vector3d> local =
        l < history.NumLabels() ? history.LastLocal(l) : std::nullopt;
    if (local && anchor.has_segment_frame) {
      const Eigen::Vector3d carried =
          anchor.segment_origin_in_world_mm + anchor.world_from_segment * *local;
      off = (estimate.position_in_world_mm - carried).norm() > options_.fit_reject_mm;
    }
    if (anchor.offset_reliable) {
      const double limit = (local ? 2.0 : 1.0) * options_.fit_reject_mm + spread;
      off = off ||
            (estimate.position_in_world_mm - anchor.model_in_world_mm).norm() > limit;
    } else if (local && std::isfinite(anchor.offset_spread_mm)) {
      // An unreliable offset still bounds a slow drift with its wide spread.
      const double limit = 2.0 * options_.fit_reject_mm + spread;
      off = off ||
            (estimate.position_in_world_mm - anchor.model_in_world_mm).norm() > limit;
    } else if (!local) {
      off = std::abs((estimate.position_in_world_mm - anchor.joint_in_world_mm).norm() -
                     anchor.distance_mm) >
            options_.fit_reject_mm + options_.spread_factor * anchor.distance_spread_mm;
    }
    if (off) off_labels.push_back(l);
  }
  // Decided on the labels as tracking gave them, then dropped.
  std::vector<int> dropped;
  auto partners_agree = [&](int l) {
    if (partners == nullptr || !options_.partners || partners->NumLabels() != num_labels)
      return false;
    int agree = 0, disagree = 0;
    CountPartnerAgreement(l, (*labels)[l].position_in_world_mm, *partners, *labels,
                          &agree, &disagree);
    return agree >= options_.partner_min_agreeing && disagree == 0;
  };
  for (int l : off_labels) {
    const bool insists = insistent != nullptr &&
                         l < static_cast<int>(insistent->size()) && (*insistent)[l];
    if (insists || kept_its_distances(l) || partners_agree(l)) {
      if (vetoed != nullptr) ++*vetoed;
    } else {
      dropped.push_back(l);
    }
  }
  return DropRejectedLabels(dropped, point_label, labels);
}

FitRejectionStreaks::FitRejectionStreaks(int num_labels, int frames, double distance_mm)
    : frames_(frames),
      distance_mm_(distance_mm),
      streak_(num_labels, 0),
      rejected_at_(num_labels, Eigen::Vector3d::Zero()),
      offered_(num_labels, 0),
      offered_at_(num_labels, Eigen::Vector3d::Zero()),
      insistent_(num_labels, 0) {}

bool FitRejectionStreaks::Continues(int label, const Eigen::Vector3d& p) const {
  return streak_[label] > 0 && (p - rejected_at_[label]).norm() <= distance_mm_;
}

const std::vector<uint8_t>& FitRejectionStreaks::Before(
    const std::vector<LabelEstimate>& labels) {
  for (size_t l = 0; l < streak_.size(); ++l) {
    const bool has_point = l < labels.size() && labels[l].found && labels[l].point >= 0;
    offered_[l] = has_point;
    if (has_point) offered_at_[l] = labels[l].position_in_world_mm;
    insistent_[l] = frames_ > 0 && has_point && streak_[l] >= frames_ &&
                    Continues(static_cast<int>(l), offered_at_[l]);
  }
  return insistent_;
}

void FitRejectionStreaks::After(const std::vector<LabelEstimate>& labels) {
  for (size_t l = 0; l < streak_.size(); ++l) {
    const bool rejected = offered_[l] && l < labels.size() && !labels[l].found;
    if (!rejected) {
      streak_[l] = 0;
      continue;
    }
    streak_[l] = Continues(static_cast<int>(l), offered_at_[l]) ? streak_[l] + 1 : 1;
    rejected_at_[l] = offered_at_[l];
  }
}

int MarkerInventory::IdentifyByFit(const std::vector<ReconstructedPoint>& points,
                                   const BodyState& fitted_body,
                                   const LabelHistory& history,
                                   std::vector<int>* point_label,
                                   std::vector<LabelEstimate>* labels) const {
  if (!options_.fit_check || !fitted_body.valid) return 0;
  const int num_labels = static_cast<int>(labels->size());
  std::vector<Candidate> candidates;
  std::vector<Candidate> rivals;  // beyond their gate, within the rival ratio's reach
  for (int l = 0; l < num_labels; ++l) {
    const LabelEstimate& estimate = (*labels)[l];
    if (estimate.found && estimate.source != MarkerSource::kPredicted) continue;
    if (!HasAnchor(fitted_body, l)) continue;
    const MarkerAnchor& anchor = fitted_body.anchors[l];
    bool carried_local = false;
    std::optional<Eigen::Vector3d> expected =
        ModelPosition(l, fitted_body, history, &carried_local);
    if (expected) {
      if (const std::optional<Eigen::Vector3d> filled =
              FilledInstead(l, *expected, carried_local, fitted_body, *labels))
        expected = filled;
    }
    const double gate =
        options_.fit_take_mm + options_.spread_factor * anchor.offset_spread_mm;
    // A label lost for long whose offset is unreliable (its expected
    // position may be far off): a point on its joint sphere within the lost
    // gate, after every label with a model position.
    const bool lost = history.GapFrames(l) + 1 > options_.model_placement_after_frames;
    const double sphere_tolerance = options_.closest_limb_tolerance_mm +
                                    options_.spread_factor * anchor.distance_spread_mm;
    for (int i = 0; i < static_cast<int>(points.size()); ++i) {
      // Two-camera points are where ghosts come from: left to closest limb,
      // which 2-D tracking and rigidity check.
      if ((*point_label)[i] != -1 || points[i].NumCameras() < 3) continue;
      const Eigen::Vector3d& p = points[i].position_in_world_mm;
      if (anchor.offset_reliable && expected) {
        const double distance = (p - *expected).norm();
        if (distance <= gate) {
          candidates.push_back({distance, l, -1, i, p});
        } else if (options_.fit_rival_ratio > 0.0 &&
                   distance < options_.fit_rival_ratio * gate) {
          rivals.push_back({distance, l, -1, i, p});
        }
        continue;
      }
      if (!lost) continue;
      const double sphere_off =
          std::abs((p - anchor.joint_in_world_mm).norm() - anchor.distance_mm);
      const Eigen::Vector3d& near =
          expected ? *expected
                   : (history.Depth(l) >= 1 ? history.Position(l, 1)
                                            : anchor.joint_in_world_mm);
      if (sphere_off <= sphere_tolerance &&
          (p - near).norm() <= options_.closest_limb_lost_gate_mm) {
        candidates.push_back({kLostCost + sphere_off, l, -1, i, p});
      }
    }
  }
  // A point two labels want about as much is nobody's.
  for (Candidate& a : candidates) {
    for (const Candidate& b : candidates) {
      if (b.index == a.index && b.label != a.label &&
          b.cost < a.cost + options_.fit_ambiguity_mm &&
          a.cost < b.cost + options_.fit_ambiguity_mm) {
        a.label = -1;
        break;
      }
    }
    if (a.label < 0 || a.cost >= kLostCost) continue;
    for (const Candidate& b : rivals) {
      if (b.index == a.index && b.label != a.label &&
          b.cost < options_.fit_rival_ratio * a.cost) {
        a.label = -1;
        break;
      }
    }
  }
  std::erase_if(candidates, [](const Candidate& c) { return c.label < 0; });
  SortCandidates(&candidates);
  int accepted = 0;
  std::vector<bool> taken(num_labels, false);
  for (const Candidate& k : candidates) {
    if (taken[k.label] || (*point_label)[k.index] != -1) continue;
    LabelEstimate& estimate = (*labels)[k.label];
    const uint32_t flags = estimate.flags & ~kFlagPredicted;
    estimate = LabelEstimate{};
    estimate.flags = flags;
    estimate.SetFromPoint(points[k.index], k.index, MarkerSource::kClosestLimb);
    (*point_label)[k.index] = k.label;
    taken[k.label] = true;
    ++accepted;
  }
  return accepted;
}

namespace {

// Normalised squared deviation of a position's distance to a partner from
// the learned one.
double PartnerCost(const Eigen::Vector3d& p, const Eigen::Vector3d& partner,
                   const PartnerDistances::Stat& stat, double tolerance_mm) {
  const double deviation = ((p - partner).norm() - stat.mean_mm) / tolerance_mm;
  return deviation * deviation;
}

}  // namespace

void MarkerInventory::CountPartnerAgreement(int label,
                                            const Eigen::Vector3d& position_in_world_mm,
                                            const PartnerDistances& partners,
                                            const std::vector<LabelEstimate>& labels,
                                            int* agree, int* disagree) const {
  *agree = 0;
  *disagree = 0;
  for (int n : partners.Rigid(label)) {
    if (!PartnerDistances::Measured(labels[n])) continue;
    const PartnerDistances::Stat& stat = partners.Get(label, n);
    const double tolerance =
        options_.partner_tolerance_mm + options_.spread_factor * stat.spread_mm;
    const double deviation = std::abs(
        (position_in_world_mm - labels[n].position_in_world_mm).norm() - stat.mean_mm);
    if (deviation <= tolerance) ++*agree;
    if (deviation > 2.0 * tolerance) ++*disagree;
  }
}

int MarkerInventory::CheckByPartners(const PartnerDistances& partners,
                                     std::vector<LabelEstimate>* labels,
                                     std::vector<int>* point_label, int* swapped) const {
  if (swapped != nullptr) *swapped = 0;
  const int num_labels = static_cast<int>(labels->size());
  if (!options_.partners || partners.NumLabels() != num_labels) return 0;
  auto tolerance = [&](const PartnerDistances::Stat& stat) {
    return options_.partner_tolerance_mm + options_.spread_factor * stat.spread_mm;
  };
  auto measured = [&](int n) { return PartnerDistances::Measured((*labels)[n]); };
  auto has_point = [&](int n) { return (*labels)[n].found && (*labels)[n].point >= 0; };
  // Cost of label l at p against its rigid partners measured now, not
  // counting `skip`; `terms` counts the partners used.
  auto cost_at = [&](int l, const Eigen::Vector3d& p, int skip, int* terms) {
    double cost = 0.0;
    for (int n : partners.Rigid(l)) {
      if (n == skip || !measured(n)) continue;
      const PartnerDistances::Stat& stat = partners.Get(l, n);
      cost += PartnerCost(p, (*labels)[n].position_in_world_mm, stat, tolerance(stat));
      ++*terms;
    }
    return cost;
  };
  // Only labels some partner disagrees with are looked at (most frames: none).
  std::vector<uint8_t> doubtful(num_labels, 0);
  bool any = false;
  for (int l = 0; l < num_labels; ++l) {
    if (!has_point(l)) continue;
    const Eigen::Vector3d& p = (*labels)[l].position_in_world_mm;
    for (int n : partners.Rigid(l)) {
      if (!measured(n)) continue;
      const PartnerDistances::Stat& stat = partners.Get(l, n);
      if (PartnerCost(p, (*labels)[n].position_in_world_mm, stat, tolerance(stat)) >
          1.0) {
        doubtful[l] = 1;
        any = true;
        break;
      }
    }
  }
  if (!any) return 0;
  // Swaps of two partners (each carries the other's point).
  constexpr double kSwapGain = 4.0;
  for (int a = 0; a < num_labels; ++a) {
    if (!doubtful[a]) continue;
    for (int b : partners.Rigid(a)) {
      if (!has_point(a) || !has_point(b)) continue;
      LabelEstimate& x = (*labels)[a];
      LabelEstimate& y = (*labels)[b];
      int terms = 0, swapped_terms = 0;
      const double now = cost_at(a, x.position_in_world_mm, b, &terms) +
                         cost_at(b, y.position_in_world_mm, a, &terms);
      const double exchanged = cost_at(a, y.position_in_world_mm, b, &swapped_terms) +
                               cost_at(b, x.position_in_world_mm, a, &swapped_terms);
      // The present assignment must be wrong (beyond tolerance on average)
      // and the exchanged one right.
      if (terms < 2 || now <= terms || exchanged * kSwapGain >= now ||
          exchanged > swapped_terms) {
        continue;
      }
      ExchangeLabels(a, b, labels, point_label);
      doubtful[a] = doubtful[b] = 0;
      if (swapped != nullptr) ++*swapped;
      break;
    }
  }
  // A label on the point of a partner that has none (the wrist bar's other
  // marker, lost): the point moves to the partner when it fits the other
  // partners far better there (two or more on each side: one partner's
  // distance matches by chance); the label is then missing.
  for (int a = 0; a < num_labels; ++a) {
    if (!doubtful[a] || !has_point(a)) continue;
    LabelEstimate& x = (*labels)[a];
    for (int b : partners.Rigid(a)) {
      LabelEstimate& y = (*labels)[b];
      if (y.found && y.source != MarkerSource::kPredicted) continue;
      int terms = 0, moved_terms = 0;
      const double now = cost_at(a, x.position_in_world_mm, b, &terms);
      const double moved = cost_at(b, x.position_in_world_mm, a, &moved_terms);
      if (terms < 2 || moved_terms < 2 || now <= terms || moved * kSwapGain >= now ||
          moved > moved_terms) {
        continue;
      }
      const uint32_t flags = y.flags & ~kFlagPredicted;
      y = x;
      y.flags = flags;
      x.Clear();
      x.flags |= kFlagFitRejected;
      if (point_label != nullptr) (*point_label)[y.point] = b;
      doubtful[a] = 0;
      if (swapped != nullptr) ++*swapped;
      break;
    }
  }
  // Labels on a wrong point: every partner disagrees, by far.
  std::vector<int> dropped;
  for (int l = 0; l < num_labels; ++l) {
    if (!doubtful[l] || !has_point(l)) continue;
    int agree = 0, disagree = 0;
    CountPartnerAgreement(l, (*labels)[l].position_in_world_mm, partners, *labels, &agree,
                          &disagree);
    if (agree == 0 && disagree >= 2) dropped.push_back(l);
  }
  return DropRejectedLabels(dropped, point_label, labels);
}

int MarkerInventory::IdentifyByPartners(const std::vector<ReconstructedPoint>& points,
                                        const BodyState& body,
                                        const LabelHistory& history,
                                        const PartnerDistances& partners,
                                        std::vector<int>* point_label,
                                        std::vector<LabelEstimate>* labels) const {
  const int num_labels = static_cast<int>(labels->size());
  if (!options_.partners || partners.NumLabels() != num_labels) return 0;
  std::vector<Candidate> candidates;
  for (int l = 0; l < num_labels; ++l) {
    const LabelEstimate& estimate = (*labels)[l];
    if (estimate.found && estimate.source != MarkerSource::kPredicted) continue;
    std::optional<Eigen::Vector3d> reference = Reference(l, body, history);
    if (!reference) reference = ModelPosition(l, body, history);
    if (!reference) continue;
    struct Used {
      Eigen::Vector3d at;
      PartnerDistances::Stat stat;
    };
    std::vector<Used> used;
    for (int n : partners.Rigid(l)) {
      if (PartnerDistances::Measured((*labels)[n]))
        used.push_back({(*labels)[n].position_in_world_mm, partners.Get(l, n)});
    }
    if (used.empty()) continue;
    // A label with fewer partners only contends (makes a point ambiguous).
    const bool contender = static_cast<int>(used.size()) < options_.partner_min_agreeing;
    const size_t first = candidates.size();
    for (int i = 0; i < static_cast<int>(points.size()); ++i) {
      if ((*point_label)[i] != -1 || points[i].NumCameras() < 3) continue;
      const Eigen::Vector3d& p = points[i].position_in_world_mm;
      // The partners place the point; the reference (a prediction, perhaps
      // from placed positions) only bounds the search.
      if ((p - *reference).norm() > 2.0 * options_.closest_limb_lost_gate_mm) continue;
      double cost = 0.0;
      bool agrees = true;
      for (const Used& u : used) {
        const double tolerance =
            options_.partner_tolerance_mm + options_.spread_factor * u.stat.spread_mm;
        const double c = PartnerCost(p, u.at, u.stat, tolerance);
        if (c > 1.0) {
          agrees = false;
          break;
        }
        cost += c;
      }
      if (agrees) candidates.push_back({cost / used.size(), l, contender ? 1 : 0, i, p});
    }
    // One candidate point per label, or none.
    if (!contender && candidates.size() - first > 1) candidates.resize(first);
  }
  // A point two labels want is nobody's, unless one fits it far better
  // (two wrist-bar markers lost together have similar distances to the
  // other partners, but not equal ones).
  constexpr double kClearlyBetter = 4.0;
  constexpr double kCostFloor = 0.05;
  std::vector<uint8_t> loses(candidates.size(), 0);
  for (size_t i = 0; i < candidates.size(); ++i) {
    const Candidate& a = candidates[i];
    for (const Candidate& b : candidates) {
      if (b.index == a.index && b.label != a.label &&
          b.cost <= kClearlyBetter * a.cost + kCostFloor) {
        loses[i] = 1;
        break;
      }
    }
  }
  for (size_t i = 0; i < candidates.size(); ++i) {
    if (loses[i]) candidates[i].label = -1;
  }
  int accepted = 0;
  for (const Candidate& k : candidates) {
    // (camera marks a contender's candidate.)
    if (k.label < 0 || k.camera != 0 || (*point_label)[k.index] != -1) continue;
    LabelEstimate& estimate = (*labels)[k.label];
    const uint32_t flags = estimate.flags & ~kFlagPredicted;
    estimate = LabelEstimate{};
    estimate.flags = flags;
    estimate.SetFromPoint(points[k.index], k.index, MarkerSource::kClosestLimb);
    (*point_label)[k.index] = k.label;
    ++accepted;
  }
  return accepted + IdentifyLostTriples(points, partners, point_label, labels);
}

int MarkerInventory::IdentifyLostTriples(const std::vector<ReconstructedPoint>& points,
                                         const PartnerDistances& partners,
                                         std::vector<int>* point_label,
                                         std::vector<LabelEstimate>* labels) const {
  const int num_labels = static_cast<int>(labels->size());
  auto lost = [&](int l) {
    return !(*labels)[l].found || (*labels)[l].source == MarkerSource::kPredicted;
  };
  std::vector<int> free_points;
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    if ((*point_label)[i] == -1 && points[i].NumCameras() >= 3) free_points.push_back(i);
  }
  // Few anonymous points in any sane frame; a cloud of ghosts is left alone.
  constexpr size_t kMaxFreePoints = 24;
  if (free_points.size() < 3 || free_points.size() > kMaxFreePoints) return 0;
  auto fits = [&](int a, int b, int i, int j) {
    const PartnerDistances::Stat& stat = partners.Get(a, b);
    const double tolerance =
        options_.partner_tolerance_mm + options_.spread_factor * stat.spread_mm;
    return PartnerCost(points[i].position_in_world_mm, points[j].position_in_world_mm,
                       stat, tolerance) <= 1.0;
  };
  // No measured partner of the label may disagree with the point.
  auto not_contradicted = [&](int l, int i) {
    int agree = 0, disagree = 0;
    CountPartnerAgreement(l, points[i].position_in_world_mm, partners, *labels, &agree,
                          &disagree);
    return disagree == 0;
  };
  auto rigid_pair = [&](int a, int b) {
    const std::vector<int>& r = partners.Rigid(a);
    return std::find(r.begin(), r.end(), b) != r.end();
  };
  int accepted = 0;
  for (int a = 0; a < num_labels; ++a) {
    if (!lost(a)) continue;
    for (int b : partners.Rigid(a)) {
      if (b <= a || !lost(b)) continue;
      for (int c : partners.Rigid(a)) {
        if (c <= b || !lost(c) || !rigid_pair(b, c)) continue;
        // The one assignment of three free points to (a, b, c) that keeps
        // all three learned distances, or none.
        int matches = 0;
        std::array<int, 3> found{};
        for (int i : free_points) {
          if ((*point_label)[i] != -1 || !not_contradicted(a, i)) continue;
          for (int j : free_points) {
            if (j == i || (*point_label)[j] != -1 || !fits(a, b, i, j)) continue;
            for (int k : free_points) {
              if (k == i || k == j || (*point_label)[k] != -1 || !fits(a, c, i, k) ||
                  !fits(b, c, j, k)) {
                continue;
              }
              if (!not_contradicted(b, j) || !not_contradicted(c, k)) continue;
              ++matches;
              found = {i, j, k};
            }
          }
        }
        if (matches != 1) continue;
        const std::array<int, 3> group = {a, b, c};
        for (int g = 0; g < 3; ++g) {
          LabelEstimate& estimate = (*labels)[group[g]];
          const uint32_t flags = estimate.flags & ~kFlagPredicted;
          estimate = LabelEstimate{};
          estimate.flags = flags;
          estimate.SetFromPoint(points[found[g]], found[g], MarkerSource::kClosestLimb);
          (*point_label)[found[g]] = group[g];
        }
        accepted += 3;
      }
    }
  }
  return accepted;
}

}  // namespace skeltrack
