#include "core/identification/partner_distances.h"

#include <glog/logging.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace skeltrack {

PartnerDistances::PartnerDistances(int num_labels, int min_samples, double max_spread_mm)
    : num_labels_(num_labels),
      min_samples_(min_samples),
      max_spread_mm_(max_spread_mm),
      rigid_(num_labels),
      related_(num_labels),
      stats_(static_cast<size_t>(num_labels) * num_labels),
      snapshots_(num_labels) {}

bool PartnerDistances::Measured(const LabelEstimate& estimate) {
  return estimate.found && estimate.point >= 0 && estimate.centroids.size() >= 2 &&
         (estimate.source == MarkerSource::kTrinocular ||
          estimate.source == MarkerSource::kTracked);
}

void PartnerDistances::Update(const std::vector<LabelEstimate>& labels,
                              const BodyState& body, double gate_mm) {
  CHECK_EQ(static_cast<int>(labels.size()), num_labels_);
  if (!pairs_ready_) {
    if (!body.valid || body.NumLabels() != num_labels_) return;
    for (int a = 0; a < num_labels_; ++a) {
      for (int b = a + 1; b < num_labels_; ++b) {
        const MarkerAnchor& x = body.anchors[a];
        const MarkerAnchor& y = body.anchors[b];
        const bool same_segment = x.segment >= 0 && x.segment == y.segment;
        const bool same_joint = x.joint >= 0 && x.joint == y.joint;
        if (!same_segment && !body.Related(a, b)) continue;
        // Markers at the two ends of a bone are rigid only while the joint
        // between them is still, and the learned spread of such a pair is
        // small exactly then: they need half the spread.
        const bool across = !same_segment && !same_joint;
        // Two markers of one joint on two segments (a pelvis marker and a
        // thigh marker of the hip) move apart with it all the same.
        const bool two_segments =
            !same_segment && (across || (x.segment >= 0 && y.segment >= 0));
        for (const size_t i : {static_cast<size_t>(a) * num_labels_ + b,
                               static_cast<size_t>(b) * num_labels_ + a}) {
          stats_[i].across_joint = across;
          stats_[i].two_segments = two_segments;
        }
        pairs_.emplace_back(a, b);
        related_[a].push_back(b);
        related_[b].push_back(a);
      }
    }
    pairs_ready_ = true;
  }
  std::vector<bool> reliable(num_labels_);
  for (int l = 0; l < num_labels_; ++l) reliable[l] = Measured(labels[l]);
  for (const auto& [a, b] : pairs_) {
    if (!reliable[a] || !reliable[b]) continue;
    const double d =
        (labels[a].position_in_world_mm - labels[b].position_in_world_mm).norm();
    Stat& s = stats_[static_cast<size_t>(a) * num_labels_ + b];
    if (s.samples >= min_samples_ &&
        std::abs(d - s.mean_mm) > gate_mm + 3.0 * s.spread_mm) {
      // A distance that stays off for long changed for real: learnt anew.
      if (++s.rejected_in_row < kRelearnFrames) {
        stats_[static_cast<size_t>(b) * num_labels_ + a] = s;
        continue;
      }
      s = Stat{.across_joint = s.across_joint, .two_segments = s.two_segments};
    }
    s.rejected_in_row = 0;
    ++s.samples;
    // Running mean and variance over the samples, exponentially weighted
    // once the window is full (skin offsets drift with the posture).
    const double alpha = 1.0 / std::min(s.samples, kWindow);
    const double delta = d - s.mean_mm;
    s.mean_mm += alpha * delta;
    s.variance_mm2 = (1.0 - alpha) * (s.variance_mm2 + alpha * delta * delta);
    s.spread_mm = std::sqrt(s.variance_mm2);
    stats_[static_cast<size_t>(b) * num_labels_ + a] = s;
  }
  for (int l = 0; l < num_labels_; ++l) {
    if (!reliable[l]) continue;
    // A label off its rigid partners (a wrong point drifting away with it)
    // keeps the snapshot of its last good sighting.
    bool off = false;
    for (int n : rigid_[l]) {
      const Stat& s = Get(l, n);
      if (!reliable[n]) continue;
      const double d =
          (labels[l].position_in_world_mm - labels[n].position_in_world_mm).norm();
      if (std::abs(d - s.mean_mm) > gate_mm + 3.0 * s.spread_mm) off = true;
    }
    if (off) continue;
    Snapshot& snapshot = snapshots_[l];
    snapshot.valid = true;
    snapshot.self_in_world_mm = labels[l].position_in_world_mm;
    const std::vector<int>& related = related_[l];
    snapshot.partner_in_world_mm.resize(related.size());
    snapshot.partner_valid.resize(related.size());
    for (size_t i = 0; i < related.size(); ++i) {
      snapshot.partner_valid[i] = reliable[related[i]] ? 1 : 0;
      snapshot.partner_in_world_mm[i] = labels[related[i]].position_in_world_mm;
    }
  }
  for (int l = 0; l < num_labels_; ++l) {
    rigid_[l].clear();
    for (int n : related_[l]) {
      const Stat& s = Get(l, n);
      const double max_spread_mm = s.across_joint ? 0.5 * max_spread_mm_ : max_spread_mm_;
      if (s.samples >= min_samples_ && s.spread_mm <= max_spread_mm)
        rigid_[l].push_back(n);
    }
  }
}

std::vector<int> PartnerDistances::Partners(int label, int min_samples,
                                            double max_spread_mm) const {
  std::vector<int> partners;
  if (label < 0 || label >= num_labels_) return partners;
  for (int n : related_[label]) {
    const Stat& s = Get(label, n);
    if (s.samples >= min_samples && s.spread_mm <= max_spread_mm) partners.push_back(n);
  }
  return partners;
}

std::optional<Eigen::Vector3d> PartnerDistances::Carried(
    int label, const std::vector<int>& partners,
    const std::vector<Eigen::Vector3d>& now_in_world_mm,
    const std::vector<bool>& found_now, double min_spread_mm) const {
  if (label < 0 || label >= num_labels_ || !snapshots_[label].valid) return std::nullopt;
  const Snapshot& snapshot = snapshots_[label];
  std::vector<int> used;   // labels
  std::vector<size_t> at;  // their index in the snapshot
  const std::vector<int>& related = related_[label];
  for (int n : partners) {
    if (n < 0 || n >= num_labels_ || !found_now[n]) continue;
    const auto it = std::find(related.begin(), related.end(), n);
    if (it == related.end()) continue;
    const size_t i = static_cast<size_t>(it - related.begin());
    if (i >= snapshot.partner_valid.size() || !snapshot.partner_valid[i]) continue;
    used.push_back(n);
    at.push_back(i);
  }
  if (used.size() < 3) return std::nullopt;
  Eigen::Matrix3Xd then(3, used.size()), now(3, used.size());
  for (size_t i = 0; i < used.size(); ++i) {
    then.col(i) = snapshot.partner_in_world_mm[at[i]];
    now.col(i) = now_in_world_mm[used[i]];
  }
  const Eigen::Matrix3Xd centred = then.colwise() - then.rowwise().mean();
  const Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(centred);
  // Singular values of the centred points: sqrt(sum of squared spreads).
  if (svd.singularValues()[1] < min_spread_mm) return std::nullopt;
  const Eigen::Matrix4d now_from_then = Eigen::umeyama(then, now, false);
  return (now_from_then * snapshot.self_in_world_mm.homogeneous()).head<3>();
}

Eigen::Vector3d RefineByPartnerDistances(
    const Eigen::Vector3d& prior_in_world_mm, double prior_sigma_mm,
    const std::vector<Eigen::Vector3d>& partner_in_world_mm,
    const std::vector<double>& distance_mm, const std::vector<double>& sigma_mm) {
  CHECK_GT(prior_sigma_mm, 0.0);
  return RefineByPartnerDistances(
      prior_in_world_mm, Eigen::Matrix3d::Identity() / (prior_sigma_mm * prior_sigma_mm),
      partner_in_world_mm, distance_mm, sigma_mm);
}

Eigen::Vector3d RefineByPartnerDistances(
    const Eigen::Vector3d& prior_in_world_mm, const Eigen::Matrix3d& prior_information,
    const std::vector<Eigen::Vector3d>& partner_in_world_mm,
    const std::vector<double>& distance_mm, const std::vector<double>& sigma_mm) {
  CHECK_EQ(partner_in_world_mm.size(), distance_mm.size());
  CHECK_EQ(partner_in_world_mm.size(), sigma_mm.size());
  Eigen::Vector3d p = prior_in_world_mm;
  constexpr int kIterations = 8;
  for (int iteration = 0; iteration < kIterations; ++iteration) {
    Eigen::Matrix3d normal = prior_information;
    Eigen::Vector3d rhs = prior_information * (prior_in_world_mm - p);
    for (size_t i = 0; i < partner_in_world_mm.size(); ++i) {
      const Eigen::Vector3d offset = p - partner_in_world_mm[i];
      const double length = offset.norm();
      if (length < 1e-6) continue;
      const Eigen::Vector3d jacobian = offset / length;
      const double weight = 1.0 / (sigma_mm[i] * sigma_mm[i]);
      normal += weight * jacobian * jacobian.transpose();
      rhs += weight * jacobian * (distance_mm[i] - length);
    }
    const Eigen::Vector3d step = normal.ldlt().solve(rhs);
    p += step;
    if (step.norm() < 1e-3) break;
  }
  return p;
}

}  // namespace skeltrack
