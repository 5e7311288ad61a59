#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry/camera.h"
#include "core/identification/body_state.h"
#include "core/identification/label_state.h"
#include "core/identification/partner_distances.h"
#include "core/reconstruction/floor.h"
#include "core/reconstruction/frame_observations.h"
#include "core/reconstruction/reconstructed_point.h"
#include "core/util/option_registry.h"

namespace skeltrack {

// Owner value of a centroid taken by a monocular reconstruction (CentroidOwners
// otherwise holds -1 for free or a 3-D point index).
inline constexpr int kMonocularOwner = -2;

// Thresholds of the skeleton-based marker inventory (Herda et al. 2.4,
// steps 3-6; steps 1-2 are reconstruction's and tracking's).
struct InventoryOptions {
  // Step 3, monocular reconstruction.
  bool monocular = true;
  // A free centroid within this distance of the image of a missing marker's
  // reference position is a monocular candidate. px, > 0.
  double monocular_search_px = 6.0;
  // The ray/sphere point must lie within this of the reference position. mm.
  double monocular_gate_mm = 25.0;
  // A ray missing the joint sphere by at most this still gives a point. mm.
  double monocular_near_miss_mm = 3.0;
  // A ray meeting the sphere at a grazing angle fixes the depth badly: the
  // cosine between ray and sphere normal at the point must reach this, [0, 1].
  double monocular_min_incidence = 0.2;
  // The chosen intersection must be nearer the expected position than the
  // other one by at least this (else the depth is ambiguous). mm, >= 0.
  double monocular_min_separation_mm = 15.0;
  // Labels unseen for longer than this (their expected position is only a
  // prediction) are reconstructed from one camera only when their local
  // offset is reliable. frames, >= 1.
  int monocular_max_gap_frames = 3;

  // Step 4, identification by closest limb.
  bool closest_limb = true;
  // An anonymous point fits a marker when its distance to the marker's joint
  // differs from the model distance by at most this plus spread_factor
  // spreads. mm, > 0.
  double closest_limb_tolerance_mm = 8.0;
  // 3-D tracking must agree: the point within this of the marker's
  // kinematic prediction (or of its model position without history). mm.
  double closest_limb_gate_mm = 40.0;
  // A label unseen for longer than model_placement_after_frames has only an
  // uncertain expected position: its gate is this wide, and it takes a point
  // only after the labels seen recently and when no other such label wants
  // it as much. mm.
  double closest_limb_lost_gate_mm = 150.0;
  // Slack of the segment rigidity test (bone length +- both distances). mm.
  double rigidity_tolerance_mm = 10.0;
  // Beyond the paper: a label that 3-D tracking carried on from a position
  // that was not measured in f-1 (placed by the model, predicted, monocular)
  // has only that uncertain position behind it, as a closest-limb candidate
  // has; it must pass the same rigidity test (CheckReacquired). Switchable.
  bool reacquisition_check = true;
  // ... and a label's first point in the capture keeps its calibrated
  // distances within this much more than the pair check's tolerance
  // (CheckReacquired; 0: not asked). mm, >= 0.
  double first_sighting_slack_mm = 20.0;
  // Beyond the paper: two labels of one segment exchanged (the toe and fifth
  // metatarsal markers, equally far from the heel) are found by the chirality
  // of the segment: its origin and three or more reliable offsets fit the
  // points rigidly only in the right assignment (ResolveSegmentSwaps).
  bool segment_swap_check = true;
  // ... an assignment fits when the rigid fit's RMS is at most this; an
  // exchange is made when the present one does not, the exchanged one does
  // and is three times better. mm, > 0.
  double segment_swap_min_rms_mm = 12.0;
  // ... offsets count when their calibrated spread is at most this (an
  // unreliable offset still tells two markers a bar's width apart); the
  // RMS bound grows by the RMS of the members' spreads. mm, >= 0.
  double segment_swap_max_spread_mm = 25.0;
  // Beyond the paper: a placed label, and the expected position by which
  // the fitted skeleton identifies one, follow the rigid motion of its
  // segment's measured markers (SegmentFilled). Switchable.
  bool segment_fill = true;
  // ... when that motion fits them within this RMS (a trunk's scapula
  // marker fits at 5-7 mm and is no rigid member). mm, > 0.
  double segment_fill_rms_mm = 3.0;
  // ... and a label's local position seen in this capture, carried by the
  // fitted segment (ModelPosition), yields to the fill only when they are
  // farther apart than this (the fitted segment is then off its markers; a
  // closer difference is the model offsets' bias: a headband's 17-20 mm). mm.
  double segment_fill_over_local_mm = 30.0;
  // Beyond the paper: two labels exchanged across segments (a hand marker
  // and a wrist bar's end: no segment's chirality sees it) are found by the
  // distances the calibration motion kept (RigidPartner, ResolvePairSwaps).
  bool pair_swap_check = true;
  // A calibrated distance holds when it is met within this plus
  // spread_factor spreads. mm, > 0.
  double pair_swap_tolerance_mm = 8.0;
  // Labels farther apart than this are not looked at as a swap. mm, > 0.
  double pair_swap_reach_mm = 300.0;
  // ... and the exchange must bring the RMS miss of their other calibrated
  // distances down by this factor (1: any fall; 0: not asked). >= 0.
  double pair_swap_gain = 2.0;
  // ... and a lost label whose calibrated partners carry the wrong points
  // is given a point with them (ReassignByPairs).
  bool pair_reassign = true;
  // ... on distances held within this plus two spreads (a ghost's point
  // met the wrist bar's 150 mm and the finger's 115 mm within the swap
  // check's tolerance, 5 and 19 mm off). mm, > 0.
  double pair_reassign_tolerance_mm = 4.0;
  // A label given a point by ReassignByPairs takes one within this of where
  // it is placed now (predicted, monocular) or the fitted skeleton expects
  // it; its partners may move farther. Less than half a wrist bar (130-150
  // mm), or the bar's two ends fit both ways round (HDM05 bd: 80 mm gave
  // RWRA the point of RWRB and RWRB a ghost's). mm, > 0.
  double pair_reassign_gate_mm = 60.0;

  // Step 5, position correction (binding to the joint sphere); switchable.
  // Off by default: with a model calibrated on real data the sphere's radius
  // is a few mm off in other motions, and binding moved right positions off
  // (HDM05 bd, 6 cameras: 97.3 % with it, 98.8 % without).
  bool binding = false;
  // A marker not reliably reconstructed is bound when it lies farther than
  // its distance plus this plus spread_factor spreads from its joint. mm.
  double binding_tolerance_mm = 12.0;

  // Step 6, prediction of still-missing markers.
  bool prediction = true;
  // A predicted marker stays within this factor of its marker-to-joint
  // distance from the joint. >= 1.
  double prediction_joint_factor = 1.5;
  // Gaps longer than this many frames are placed by the fitted skeleton
  // through the marker's local offset, where that offset is reliable
  // (fit first, then place). frames, >= 0.
  int model_placement_after_frames = 2;
  // A label without a model anchor (calibration never saw the marker, so no
  // joint sphere binds it) is extrapolated kinematically for at most this
  // many frames of gap, then left missing: unbound constant acceleration runs
  // away (metres off within a second). frames, >= 0.
  int unbound_prediction_frames = 5;

  // Beyond the paper: a marker placed without a 3-D point (predicted, placed
  // by the fitted skeleton, or monocular on its sphere) that one or two
  // cameras see near where it is placed is moved onto their rays
  // (PlaceOnRays): the depth comes from the skeleton, the rest from the
  // images. Switchable.
  bool ray_placement = true;
  // A free centroid whose ray passes within this of the placed position is
  // the marker's image (20 mm missed the rays of most one-camera markers
  // placed 20-50 mm off; 30 with the ratio below was better on all 19
  // captures measured). mm, > 0.
  double ray_gate_mm = 30.0;
  // ... unless another free centroid of that camera, or another found
  // marker, lies within this of being as near the ray. mm, >= 0.
  double ray_ambiguity_mm = 8.0;
  // ... or within this fraction of the nearest ray's distance (a ray 28 mm
  // off needs the next one 21 mm farther). >= 0.
  double ray_ambiguity_ratio = 0.75;
  // Rays of two cameras agree when both pass within this of the point they
  // give; else only the nearer is used. mm, > 0.
  double ray_consistency_mm = 6.0;
  // A label on one ray takes its depth along it from its rigid partners'
  // distances (PartnerDistances, learned in this capture; a pair across a
  // joint only when the model's marker_pairs list it, if the model lists
  // any). Switchable.
  bool ray_partner_depth = true;
  // A placed marker's ray may take an image a two-camera point no label
  // took holds (that point a stereo match of the marker's image with another
  // marker's or a ghost's; the image goes back to it when no ray takes it).
  // Switchable.
  bool ray_takes_unclaimed_pairs = true;
  // A placed marker no ray within ray_gate_mm passes takes the free centroid
  // nearest its image within this many pixels when that centroid's 2-D track
  // lasted ray_acquire_track_frames frames (a ghost's lasts one), the next
  // free centroid lies ray_acquire_ratio times as far or farther, and no
  // other label without an image in that camera projects that near it (a
  // label placed without any image: nor within this many pixels; its
  // placement is as far off as its gap made it). CMU 135_02 6 cameras rig 2:
  // the hands' markers placed 30-60 mm off for hundreds of frames while one
  // camera saw them (tests/bench/RESULTS.md). px, 0 = off.
  double ray_acquire_px = 25.0;
  double ray_acquire_ratio = 1.5;
  int ray_acquire_track_frames = 3;

  // Beyond the paper: a placed marker whose offset is unreliable is refined
  // by its calibrated distances (RigidPartner) to the partners measured now
  // that this capture confirmed (measured 10 times or more, their mean
  // within pair_reassign_tolerance_mm + 2 spreads of the calibration's,
  // their spread within 2 mm + 2 spreads), each weighing as a sigma of this
  // plus two spreads (0: not used). mm, >= 0. Off by default since a ray's
  // depth comes from the rigid partners (ray_partner_depth): on 32 captures
  // it then lost more than it mended (RESULTS.md, 2026-12-21); 4 before.
  double calibrated_placement_sigma_mm = 0.0;

  // Ghost guard: a point farther than its label's joint sphere by more than
  // this (plus spread_factor spreads) never carries the label. mm, > 0.
  double envelope_tolerance_mm = 35.0;
  // Spreads of the marker model added to the tolerances above, >= 0.
  double spread_factor = 3.0;

  // Beyond the paper (its identities come from 3-D tracking alone): the
  // skeleton fitted to this frame's labels checks them and identifies the
  // points they left. Switchable.
  bool fit_check = true;
  // A label whose point lies farther than this (plus spread_factor offset
  // spreads) from its model position in the fitted skeleton is dropped. mm.
  double fit_reject_mm = 45.0;
  // A label without a point takes the anonymous point nearest its model
  // position in the fitted skeleton within this (plus spread_factor offset
  // spreads). mm.
  double fit_take_mm = 20.0;
  // ... unless another label's model position is within this of being as
  // near to that point (the identity is then ambiguous). mm, >= 0.
  double fit_ambiguity_mm = 5.0;
  // ... or another label without a point, beyond its own gate, whose model
  // position is within this factor of the taker's distance from the point
  // (HDM05 mm: RTOE, unseen, took RMT5's point by a turned foot, 30.0 mm
  // against RMT5's 46.6). >= 1, 0 = off.
  double fit_rival_ratio = 1.6;
  // A label the fit disagrees with is kept when its distances to at least
  // two thirds (and two or more) of its rigid partners (BodyState::Related),
  // all measured in f-1 and f, changed by at most this since f-1: the points
  // moved together, so the fit, not the labels, is wrong. mm, >= 0.
  double fit_consistency_mm = 8.0;

  // Beyond the paper: the distances between related markers learned in this
  // capture (PartnerDistances) check the tracked labels (swaps of two labels
  // of one segment, a label on a wrong point) and identify lost labels on
  // anonymous points of three or more cameras; a placed marker rides with
  // them. Switchable.
  bool partners = true;
  // A related pair whose learned distance spreads by at most this is a
  // rigid pair. mm, > 0.
  double partner_max_spread_mm = 8.0;
  // ... once learned from at least this many frames, >= 1.
  int partner_min_samples = 20;
  // A distance agrees when within this (plus spread_factor learned spreads)
  // of the learned one. mm, > 0.
  double partner_tolerance_mm = 10.0;
  // A lost label takes a point only when at least this many rigid partners
  // (reliably found now) agree and none disagrees, >= 1.
  int partner_min_agreeing = 2;
  // A label the fit rejected (RejectByFit) this many frames in a row, each
  // time on a point within fit_insist_mm of the one rejected the frame
  // before, keeps the next such point (FitRejectionStreaks): a point that
  // tracking, closest limb or the partners offer again and again in the
  // same place is the marker, and the fit is what is wrong (a 4-camera rig's
  // upper arm fitted off its two-camera points; the serve's arm after the
  // swing). The 32 suite captures: 98.857 % on the 19 as before, 98.893 ->
  // 98.912 on the 13; lab 90.56 -> 93.51, 4 cameras 89.58 -> 90.93 %
  // (2 frames: 98.863 / 98.901 / 89.22 / 90.07; 4 at 20 mm: 98.852 / 98.903 /
  // 88.58 / 89.49). 0: off. frames, >= 0.
  int fit_insist_frames = 3;
  // (10 mm: lab 91.95 %, 20: 92.85, 15: 93.51.) mm, > 0.
  double fit_insist_mm = 15.0;

  // "" when valid, else a readable message naming the first bad field.
  std::string Check() const;
  // The numeric fields, for the CLI and the option panels.
  static const OptionRegistry<InventoryOptions>& Registry();
};

// Per label, the frames in a row the fit rejected a point, each within
// distance_mm of the one rejected the frame before (InventoryOptions::
// fit_insist_frames): RejectByFit keeps the labels Before names.
class FitRejectionStreaks {
 public:
  FitRejectionStreaks(int num_labels, int frames, double distance_mm);
  // Before RejectByFit, with the labels it is given: per label, whether its
  // point continues a streak of `frames` or more rejections (all 0 when
  // frames <= 0), for RejectByFit's `insistent`.
  const std::vector<uint8_t>& Before(const std::vector<LabelEstimate>& labels);
  // After it, with what it left: a label rejected now continues or starts
  // its streak; any other ends it (also one kept by its streak: the next
  // frame is judged afresh, by then the label was measured in f-1 and the
  // fit's other vetoes apply; holding the streak instead: lab 93.5 -> 91.4 %).
  void After(const std::vector<LabelEstimate>& labels);
  int Streak(int label) const { return streak_[label]; }

 private:
  bool Continues(int label, const Eigen::Vector3d& p) const;
  int frames_;
  double distance_mm_;
  std::vector<int> streak_;
  std::vector<Eigen::Vector3d> rejected_at_;
  // What Before saw: a point, where, and the verdict.
  std::vector<uint8_t> offered_;
  std::vector<Eigen::Vector3d> offered_at_;
  std::vector<uint8_t> insistent_;
};

// 2-D tracking's word on this frame: for each camera and centroid, the label
// whose centroid of f-1 its 2-D link leads to, or -1. [camera][centroid].
using CentroidLabels = std::vector<std::vector<int>>;

// What the inventory did in one frame (the paper's Fig. 11 counts come from
// the labels' final sources; these are the decisions behind them).
struct InventoryStepStats {
  int envelope_rejected = 0;   // tracked points dropped as off the body
  int monocular = 0;           // step 3 successes
  int closest_limb = 0;        // step 4 successes
  int rigidity_failures = 0;   // step 4 candidates the rigidity test rejected
  int agreement_failures = 0;  // step 4 candidates 2-D tracking contradicted
  int bound = 0;               // step 5 corrections
  int predicted = 0;           // step 6 kinematic predictions
  int model_placed = 0;        // step 6 placements by the fitted skeleton
  int ray_placed = 0;          // placed markers moved onto their cameras' rays
  int still_missing = 0;       // labels left missing at the end
  int fit_rejected = 0;        // labels the fitted skeleton disagreed with
  int fit_identified = 0;      // points identified by the fitted skeleton

  InventoryStepStats& operator+=(const InventoryStepStats& other);
};

// A label's partner in a distance that the calibration motion kept (a rigid
// pair of CalibrationModel::marker_pairs, on one segment or not).
struct RigidPartner {
  int label = -1;
  double distance_mm = 0.0;
  double spread_mm = 0.0;
  // This capture's measurements of the pair (both labels Measured): how many
  // and their running mean over about the last kWindow (UpdateRigidPartners).
  int seen = 0;
  double seen_mean_mm = 0.0;
  double seen_variance_mm2 = 0.0;
  static constexpr int kWindow = 50;
  // The capture measured the pair at least `min_seen` times, on average
  // farther than `tolerance_mm` from the calibrated distance (the
  // calibration's motion did not show what this one does: a shoulder marker
  // riding a raised shoulder girdle).
  bool Contradicted(int min_seen, double tolerance_mm) const {
    return seen >= min_seen && std::abs(seen_mean_mm - distance_mm) > tolerance_mm;
  }
  // ... and measured at least `min_seen` times, near the calibrated distance
  // and about as steady as in the calibration (within `spread_mm`).
  bool Confirmed(int min_seen, double tolerance_mm, double spread_mm) const {
    return seen >= min_seen && !Contradicted(min_seen, tolerance_mm) &&
           seen_variance_mm2 <= spread_mm * spread_mm;
  }
};

// Adds a finished frame's measured pairs to every RigidPartner's record.
void UpdateRigidPartners(const std::vector<LabelEstimate>& labels,
                         std::vector<std::vector<RigidPartner>>* partners);

// The skeleton-based marker inventory of Herda et al. 2.4, steps 3-6, and a
// guard that keeps ghosts off the labels. Plain object without per-frame
// state: the caller (core/pipeline/skeleton_tracker.h) owns the frame's
// points, centroid owners, label estimates and history, and runs
// reconstruction (step 1), tracking (step 2) and the skeleton fit between
// these calls.
class MarkerInventory {
 public:
  MarkerInventory(std::vector<Camera> cameras, const InventoryOptions& options);

  const InventoryOptions& options() const { return options_; }
  // A shiny floor (FloorLearner): no label goes onto a camera's ray at a
  // point lower than 3 mm above it (a mirror image's ray). nullopt: no floor.
  void SetFloor(const std::optional<FloorPlane>& floor) { floor_ = floor; }

  // Where a label is expected in this frame: its kinematic prediction from
  // the history, else its model position (reliable offset), else nullopt.
  std::optional<Eigen::Vector3d> Reference(int label, const BodyState& body,
                                           const LabelHistory& history) const;

  // Ghost guard: a found label whose point lies off its joint sphere by more
  // than the envelope tolerance is dropped (flag kFlagEnvelope; its point
  // becomes anonymous again in `point_label`). Returns the count.
  int RejectOffBody(const BodyState& body, std::vector<LabelEstimate>* labels,
                    std::vector<int>* point_label) const;

  // Step 3: for each still-missing label, the free centroids near the image
  // of its reference position; each one's camera ray against the label's
  // joint sphere (MonocularOnSphere); the hits nearest their references are
  // accepted greedily, one centroid and one label each. Taken centroids get
  // kMonocularOwner in `owners`. Returns the count.
  // With `partners` (may be null), a hit whose distance to a rigid partner
  // measured now disagrees with the learned one (CountPartnerAgreement) is
  // no candidate: the centroid is most likely a neighbour's.
  int Monocular(const FrameObservations& obs, const BodyState& body,
                const LabelHistory& history, CentroidOwners* owners,
                std::vector<LabelEstimate>* labels,
                const PartnerDistances* partners = nullptr) const;

  // Step 4: anonymous points (point_label[i] == -1) matched to still-missing
  // labels by distance to their joints against the marker model; accepted
  // when 3-D tracking agrees (within the gate of the reference), 2-D
  // tracking does not contradict (`linked_labels` may be null) and the
  // segment rigidity test holds against every found label of the same
  // segment. Returns the count; failures are counted in `stats`.
  int ClosestLimb(const std::vector<ReconstructedPoint>& points, const BodyState& body,
                  const LabelHistory& history, const CentroidLabels* linked_labels,
                  std::vector<int>* point_label, std::vector<LabelEstimate>* labels,
                  InventoryStepStats* stats) const;

  // Beyond the paper: each found label with a point whose estimate of f-1
  // was not measured (LabelHistory::Measured: placed, predicted or
  // monocular; 3-D tracking carried it on from that uncertain position, and
  // a lost wrist marker so catches its neighbour's point) must pass the
  // segment rigidity test of step 4 (RigidWithFound) against the labels
  // tracked on from a measured point of f-1 and measured now; else it is
  // dropped (flag kFlagRigidityFailure, its point anonymous in
  // `point_label`) and left to the identification steps, which weigh every
  // lost label's claim. With `calibrated` (may be null), a label never
  // measured in this capture (not in the seed, or its seed not found) has no
  // distance of its own to go by: its first point must also keep the
  // distances the calibration motion kept to those labels within
  // pair_swap_tolerance_mm plus spread_factor spreads plus
  // first_sighting_slack_mm (a wrist bar's unseeded end on the hand's
  // marker, 70 mm from the other end instead of 150). Returns the count;
  // no-op when reacquisition_check is off.
  int CheckReacquired(
      const BodyState& body, const LabelHistory& history,
      std::vector<LabelEstimate>* labels, std::vector<int>* point_label,
      const std::vector<std::vector<RigidPartner>>* calibrated = nullptr) const;

  // Beyond the paper: for each segment of `fitted_body` with three or more
  // labels of reliable offset on measured points, the rigid motion of its
  // origin and model positions onto the origin and the points (Umeyama); when
  // its RMS exceeds segment_swap_min_rms_mm and exchanging two of the labels
  // brings it under that and three times lower, they are exchanged (each
  // keeps its flags; `point_label` follows). Returns the exchanges made.
  int ResolveSegmentSwaps(const BodyState& fitted_body,
                          std::vector<LabelEstimate>* labels,
                          std::vector<int>* point_label) const;
  // Beyond the paper: `partners[l]`, the calibrated rigid partners of label l
  // (same size as `labels`). Two measured labels (PartnerDistances::Measured)
  // within pair_swap_reach_mm are exchanged when two or more of the
  // calibrated distances that involve them fail now, none fails after the
  // exchange, and two or more hold there; the exchange that mends most goes
  // first, then the next. Each keeps its flags; `point_label` follows.
  // Returns the exchanges made.
  int ResolvePairSwaps(const std::vector<std::vector<RigidPartner>>& partners,
                       std::vector<LabelEstimate>* labels,
                       std::vector<int>* point_label) const;
  // Beyond the paper: a label without a measured point (missing or
  // predicted; a monocular one is left, its ray being the likelier mistake)
  // whose two or three measured calibrated partners may carry the wrong
  // points (a wrist bar's end lost, the finger on the bar's end and the
  // bar's other end on the finger). The label and those partners are given,
  // among the partners' points and the anonymous points of two or more
  // cameras within pair_swap_reach_mm of them (the label's within
  // pair_reassign_gate_mm of where it is placed or `fitted_body` expects
  // it), the assignment under which two or more more calibrated distances
  // hold within pair_reassign_tolerance_mm + 2 spreads, none fails beyond
  // the swap check's tolerance, and no other assignment does as well (ties
  // broken by the label's point nearest its place); a partner may lose its
  // point. A point that was anonymous is taken as kClosestLimb, moved
  // estimates keep their source, every label its flags. Returns the labels
  // that took a point.
  int ReassignByPairs(const std::vector<ReconstructedPoint>& points,
                      const std::vector<std::vector<RigidPartner>>& partners,
                      const BodyState& fitted_body, const LabelHistory& history,
                      std::vector<LabelEstimate>* labels,
                      std::vector<int>* point_label) const;

  // Step 5: binds found labels that are not reliably reconstructed (fewer
  // than three cameras, or monocular / closest-limb) and stray beyond their
  // joint sphere back onto it (source kBound, flag kFlagBound). No-op when
  // binding is off. Returns the count.
  int Bind(const BodyState& body, std::vector<LabelEstimate>* labels) const;

  // Step 6, first part: kinematic prediction (constant acceleration from
  // f-3, f-2, f-1, bound to the joint within prediction_joint_factor of the
  // distance) for still-missing labels with a short gap whose last positions
  // were measured; every other missing label with an anchor is returned in
  // `deferred` for PlaceFromModel after the skeleton fit; one without an
  // anchor is extrapolated for up to unbound_prediction_frames, then stays
  // missing. Returns the number predicted.
  int Predict(const BodyState& body, const LabelHistory& history,
              std::vector<LabelEstimate>* labels, std::vector<int>* deferred) const;

  // Step 6, second part: places deferred labels with the skeleton fitted to
  // this frame's found markers: where the label was last seen in its
  // segment's frame (it rides with the segment), else at its model position
  // (reliable local offset), else moved with its joint from its last
  // position, else (never seen) at its unreliable local offset; bound within
  // prediction_joint_factor of the distance. Returns the count.
  // With `partners` (may be null), a label with three or more rigid
  // partners found reliably now, not on one line, rides with them from its
  // last reliable sighting (PartnerDistances::Carried) instead; with two or
  // more, the position is then moved to match their learned distances
  // (RefineByPartnerDistances, the first position as the prior). With
  // `calibrated` (may be null) and an unreliable offset, last its confirmed
  // calibrated distances to the partners measured now refine it the same way
  // (calibrated_placement_sigma_mm; one is enough: a prior-weighted step
  // onto its sphere). A label the partners do not carry is filled in by its
  // segment's measured markers where they can (SegmentFilled), unless its
  // local position seen in this capture is within segment_fill_over_local_mm
  // of the fill.
  int PlaceFromModel(
      const BodyState& fitted_body, const LabelHistory& history,
      const std::vector<int>& deferred, std::vector<LabelEstimate>* labels,
      const PartnerDistances* partners = nullptr,
      const std::vector<std::vector<RigidPartner>>* calibrated = nullptr) const;

  // Beyond the paper: each label in `placed` found without a 3-D point
  // (source kPredicted or kMonocular) with an anchor and a placement worth
  // moving (a reliable local offset, or the label's local position seen in
  // this capture, LabelHistory::LastLocal): in every camera the
  // free centroids (owner -1) whose rays pass within ray_gate_mm of its
  // position; a camera whose second such centroid is within
  // ray_ambiguity_mm (or ray_ambiguity_ratio of the nearest ray's distance,
  // if more) of being as near is ambiguous and skipped, as is a
  // centroid whose ray passes as near (within that margin) another
  // label with a position (its unused image), or that 2-D tracking links to
  // another label's centroid of f-1 (`linked_labels`, may be null). Only
  // labels measured by stereo in this capture before
  // (LabelHistory::EverMeasured) qualify: a marker never measured has no
  // identity to carry onto a lone image (an unseeded finger marker took a
  // ghost's). Assigned
  // greedily, nearest first, one centroid and one camera per label; the
  // label then lies at the point of its rays nearest its position (one ray:
  // moved across the ray only, its depth the skeleton's, not the joint
  // sphere's, which is further off in a motion calibration did not see; two
  // rays that agree within ray_consistency_mm and meet within half the gate
  // of the position: their intersection), source kMonocular,
  // placed_on_rays, its
  // centroids kMonocularOwner in `owners`. Returns the labels moved; no-op
  // when ray_placement is off.
  // With `partners` (may be null), a label on one ray takes its depth along
  // it from the distances to its rigid partners measured now, as far as they
  // tell it (RefineByPartnerDistances, the skeleton's depth as the prior);
  // `calibrated` (may be null: every rigid pair counts) admits the pairs
  // across a joint. With `track_frames` (FrameState::track_frames; may be
  // null: none), a label no ray within the gate passes may acquire an image
  // by its 2-D distance (ray_acquire_px), after every ray within the gate.
  int PlaceOnRays(const FrameObservations& obs, const BodyState& body,
                  const LabelHistory& history, const CentroidLabels* linked_labels,
                  const std::vector<int>& placed, CentroidOwners* owners,
                  std::vector<LabelEstimate>* labels,
                  const PartnerDistances* partners = nullptr,
                  const std::vector<std::vector<RigidPartner>>* calibrated = nullptr,
                  const CentroidLabels* track_frames = nullptr) const;

  // Beyond the paper: two found labels that are rigid partners of each
  // other and whose points fit their other rigid partners' learned
  // distances far better exchanged (a swap of a wrist bar's two markers)
  // exchange them; then a found label whose distances to two or more rigid
  // partners (found reliably) all disagree by twice the tolerance and that
  // no partner agrees with is dropped (flag kFlagFitRejected, its point
  // anonymous). Counts the swaps resolved in `swapped` (may be null).
  // Returns the count dropped; no-op when partners is off.
  int CheckByPartners(const PartnerDistances& partners,
                      std::vector<LabelEstimate>* labels, std::vector<int>* point_label,
                      int* swapped = nullptr) const;

  // Beyond the paper: each missing label (or predicted) takes the anonymous
  // point of three or more cameras whose distances to its rigid partners
  // found reliably now agree with the learned ones (partner_min_agreeing
  // or more, none disagreeing), within closest_limb_lost_gate_mm of its
  // reference (Reference, else ModelPosition in `body`); only when that
  // point is the label's single candidate and no other label wants it.
  // Then three lost labels that are rigid partners of each other take the
  // one assignment of three anonymous points of three or more cameras that
  // keeps their three learned distances, contradicted by no measured
  // partner (IdentifyLostTriples: a limb's wrist bar and hand marker, all
  // lost, found again together). Source kClosestLimb. Returns the count.
  int IdentifyByPartners(const std::vector<ReconstructedPoint>& points,
                         const BodyState& body, const LabelHistory& history,
                         const PartnerDistances& partners, std::vector<int>* point_label,
                         std::vector<LabelEstimate>* labels) const;

  // Beyond the paper: the fitted skeleton checks the labels. A found label
  // with a point (not predicted) is dropped (flag kFlagFitRejected; its point
  // anonymous in `point_label`) when it lies farther than fit_reject_mm from
  // where its segment in `fitted_body` carries its last seen local position
  // (LabelHistory::LastLocal: a marker's own skin offset, also where the
  // calibrated offset is biased in this motion); without one, farther than
  // fit_reject_mm plus spread_factor offset spreads from its model position
  // (reliable local offset), else off its joint sphere by that much. A jump
  // from where it rides is a mislabel (a swap, a ghost, a neighbour's point);
  // a steady bias is not. A label drifting slowly away is dropped once it is
  // twice fit_reject_mm plus the spreads from its model position (also for
  // an unreliable offset, with its wide spread). A label
  // that kept its distances to its rigid partners since f-1
  // (fit_consistency_mm) is kept all the same and counted in `vetoed` (may
  // be null): then the fit is what went wrong. Returns the count dropped;
  // no-op when fit_check is off.
  // With `partners` (may be null), a label whose point agrees with two or
  // more rigid partners measured now (PartnerDistances) and disagrees with
  // none is kept and counted as vetoed the same way.
  // With `insistent` (one per label, may be null; FitRejectionStreaks), a
  // label marked there is kept and counted as vetoed too.
  int RejectByFit(const BodyState& fitted_body, const LabelHistory& history,
                  std::vector<LabelEstimate>* labels, std::vector<int>* point_label,
                  int* vetoed = nullptr, const PartnerDistances* partners = nullptr,
                  const std::vector<uint8_t>* insistent = nullptr) const;

  // How many rigid partners (PartnerDistances::Partners) measured now agree
  // with `label` at `position_in_world_mm` (within partner_tolerance_mm plus
  // spread_factor learned spreads) and how many disagree (beyond twice that).
  void CountPartnerAgreement(int label, const Eigen::Vector3d& position_in_world_mm,
                             const PartnerDistances& partners,
                             const std::vector<LabelEstimate>& labels, int* agree,
                             int* disagree) const;

  // Identification by the fitted skeleton (Herda et al. 2.4 step 4 with the
  // posture fitted to this frame rather than predicted): each label without
  // a point (missing or predicted) and with a reliable local offset takes the
  // anonymous point of three or more cameras nearest its ModelPosition in
  // `fitted_body` (its segment's fill where PlaceFromModel would take that)
  // within fit_take_mm plus spread_factor offset spreads, greedily by distance, one
  // point each, unless another such label is within fit_ambiguity_mm of
  // being as near. Source kClosestLimb. Returns the count.
  int IdentifyByFit(const std::vector<ReconstructedPoint>& points,
                    const BodyState& fitted_body, const LabelHistory& history,
                    std::vector<int>* point_label,
                    std::vector<LabelEstimate>* labels) const;

  // Where the skeleton in `body` puts a label: its segment carrying the
  // label's last seen local position (LabelHistory::LastLocal) when that
  // agrees with the model's local offset within fit_reject_mm plus
  // spread_factor offset spreads (twice fit_reject_mm for an unreliable
  // offset; any position without an offset), else the offset's model
  // position (a local position recorded from a wrong point that drifted
  // away is not carried on), else, without a local position, the model
  // position of a reliable offset, else nullopt.
  // `carried_local` (may be null) tells whether it is the last seen local
  // position.
  std::optional<Eigen::Vector3d> ModelPosition(int label, const BodyState& body,
                                               const LabelHistory& history,
                                               bool* carried_local = nullptr) const;

  // Beyond the paper, a segment's rigid-body fill: the model position of
  // `label` (a reliable offset) moved by the rigid motion (Umeyama, no scale)
  // that takes the fitted model positions of three or more other labels of
  // its segment, with reliable offsets and measured now
  // (PartnerDistances::Measured), onto their points, when that motion fits
  // them within segment_fill_rms_mm. The whole skeleton's least-squares fit
  // trades one segment against the rest (a pelvis 25-85 mm off its three
  // measured markers in a deep squat); the segment's own markers do not.
  // nullopt when the segment cannot tell.
  std::optional<Eigen::Vector3d> SegmentFilled(
      int label, const BodyState& body, const std::vector<LabelEstimate>& labels) const;

  // True when a label's estimate is reliable enough to stay untouched by
  // binding and to anchor the rigidity test: >= 3 cameras, trinocular or tracked.
  static bool Reliable(const LabelEstimate& estimate);

 private:
  // FloorPlane::TooLowForAMarker of the floor, if any.
  bool BelowFloor(const Eigen::Vector3d& p) const;
  std::optional<FloorPlane> floor_;
  // SegmentFilled in place of `position` (ModelPosition's; `carried_local`:
  // a local position this capture saw), unless that local position is within
  // segment_fill_over_local_mm of the fill. nullopt: keep `position`.
  std::optional<Eigen::Vector3d> FilledInstead(
      int label, const Eigen::Vector3d& position, bool carried_local,
      const BodyState& body, const std::vector<LabelEstimate>& labels) const;

  // The segment rigidity test of step 4 for `label` at `point_in_world_mm`
  // against every found, not predicted label related to it for which
  // `counts` holds: bone length +- both marker-to-joint distances
  // (SegmentRigidityHolds, rigidity_tolerance_mm), and on one segment with
  // reliable local offsets their model distance (plus spread_factor spreads).
  bool RigidWithFound(int label, const Eigen::Vector3d& point_in_world_mm,
                      const BodyState& body, const std::vector<LabelEstimate>& labels,
                      const std::function<bool(int)>& counts) const;

  // PlaceOnRays' acquisition of an image by its 2-D distance (ray_acquire_px):
  // the centroid of `camera` `label` takes at its projection `pixel`, or -1.
  int Acquire(const FrameObservations& obs, const std::vector<LabelEstimate>& labels,
              const CentroidLabels* track_frames, const CentroidLabels* linked_labels,
              const CentroidOwners& owners, int label, int camera,
              const Eigen::Vector2d& pixel) const;

  // The triples part of IdentifyByPartners.
  int IdentifyLostTriples(const std::vector<ReconstructedPoint>& points,
                          const PartnerDistances& partners, std::vector<int>* point_label,
                          std::vector<LabelEstimate>* labels) const;

  std::vector<Camera> cameras_;
  InventoryOptions options_;
};

}  // namespace skeltrack
