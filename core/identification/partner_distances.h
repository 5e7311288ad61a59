#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "core/identification/body_state.h"
#include "core/identification/label_state.h"

namespace skeltrack {

// The distances between markers that ride one segment or two ends of one
// bone (BodyState::Related, or one segment), learned from this capture's
// reliably reconstructed frames (Herda et al. 2.4 step 4's segment rigidity
// test, with the distances measured instead of bone length +- both radii:
// a marker's skin offset in another motion is not the calibration's), and
// per label the positions of those partners the last time it was reliably
// seen (to carry it with them while it is unseen). Plain data, per run.
class PartnerDistances {
 public:
  // The learned distance of a pair: an exponentially weighted mean and
  // standard deviation over the last ~kWindow frames both were reliable.
  struct Stat {
    int samples = 0;
    double mean_mm = 0.0;
    double spread_mm = 0.0;  // standard deviation, mm
    double variance_mm2 = 0.0;
    int rejected_in_row = 0;  // consecutive samples the gate turned away
    // On the two ends of one bone (not one segment, not one joint): a rigid
    // pair only with half the spread.
    bool across_joint = false;
    // On two segments (across a joint, or two of one joint's segments): the
    // pair is rigid only while the joint between them is still.
    bool two_segments = false;
  };
  static constexpr int kWindow = 50;
  // Samples in a row off the learned distance after which it is learnt anew.
  static constexpr int kRelearnFrames = 10;

  // A related pair is a rigid pair (Rigid) once learned from at least
  // `min_samples` frames with a spread of at most `max_spread_mm`.
  explicit PartnerDistances(int num_labels = 0, int min_samples = 20,
                            double max_spread_mm = 8.0);

  // True when a label's estimate is measured well enough to learn from and
  // to judge others by: a point of two or more cameras that stereo matching
  // or 3-D tracking gave (not closest limb, monocular or placed).
  static bool Measured(const LabelEstimate& estimate);

  int NumLabels() const { return num_labels_; }
  // Adds a finished frame: every pair of related labels both Measured
  // updates its distance (a learned pair only with a distance within
  // `gate_mm` plus three spreads of its mean: a swap or a wrong point does
  // not teach; kRelearnFrames such frames in a row restart it), every Measured label
  // that no rigid partner puts off by as much records its partners' positions, and the
  // rigid pairs are re-listed. `body` gives the relation (the pairs are fixed at the
  // first valid body).
  void Update(const std::vector<LabelEstimate>& labels, const BodyState& body,
              double gate_mm = std::numeric_limits<double>::infinity());
  // The rigid partners of `label` as of the last Update.
  const std::vector<int>& Rigid(int label) const { return rigid_[label]; }

  // The pair's learned distance (samples 0 when never measured).
  const Stat& Get(int label_a, int label_b) const {
    return stats_[static_cast<size_t>(label_a) * num_labels_ + label_b];
  }
  // Labels related to `label` whose distance to it has at least `min_samples`
  // samples and a spread of at most `max_spread_mm` (the cut of the
  // constructor's thresholds, without Rigid's halving across a joint).
  std::vector<int> Partners(int label, int min_samples, double max_spread_mm) const;
  // Where `label` is when it rides rigidly with those of `partners` found now
  // (`now_in_world_mm`, with `found_now`): the rigid motion (Umeyama without
  // scale) of their positions at the label's last Measured sighting onto
  // their positions now, applied to the label's position then. Needs three
  // such partners not on one line (second singular value of their spread at
  // least `min_spread_mm`); nullopt otherwise.
  std::optional<Eigen::Vector3d> Carried(
      int label, const std::vector<int>& partners,
      const std::vector<Eigen::Vector3d>& now_in_world_mm,
      const std::vector<bool>& found_now, double min_spread_mm) const;

 private:
  struct Snapshot {
    bool valid = false;
    Eigen::Vector3d self_in_world_mm = Eigen::Vector3d::Zero();
    // Parallel to related_[label].
    std::vector<Eigen::Vector3d> partner_in_world_mm;
    std::vector<uint8_t> partner_valid;
  };
  int num_labels_ = 0;
  int min_samples_ = 20;
  double max_spread_mm_ = 8.0;
  std::vector<std::vector<int>> rigid_;  // per label
  bool pairs_ready_ = false;
  std::vector<std::pair<int, int>> pairs_;  // a < b
  std::vector<std::vector<int>> related_;   // per label
  std::vector<Stat> stats_;                 // [a * n + b], symmetric
  std::vector<Snapshot> snapshots_;         // per label
};

// The position nearest `prior_in_world_mm` (weight 1 / prior_sigma_mm^2)
// whose distances to the given partner positions match the wanted distances
// (each weighted by 1 / sigma^2): a few Gauss-Newton steps of the
// trilateration with a prior. Sizes of the three vectors are equal. mm.
Eigen::Vector3d RefineByPartnerDistances(
    const Eigen::Vector3d& prior_in_world_mm, double prior_sigma_mm,
    const std::vector<Eigen::Vector3d>& partner_in_world_mm,
    const std::vector<double>& distance_mm, const std::vector<double>& sigma_mm);
// ... with the prior's weight a matrix (its information, 1/mm^2: a point
// held on a camera ray moves along it only).
Eigen::Vector3d RefineByPartnerDistances(
    const Eigen::Vector3d& prior_in_world_mm, const Eigen::Matrix3d& prior_information,
    const std::vector<Eigen::Vector3d>& partner_in_world_mm,
    const std::vector<double>& distance_mm, const std::vector<double>& sigma_mm);

}  // namespace skeltrack
