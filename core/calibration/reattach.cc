#include "core/calibration/reattach.h"

#include <algorithm>
#include <limits>

#include "core/calibration/rigid_transform.h"
#include "core/tracking/track_steps.h"

namespace skeltrack {

std::string ReattachOptions::Check() const {
  if (!(gate_mm > 0.0 && gate_mm <= 500.0)) return "gate_mm must be in (0, 500]";
  if (!(ambiguity_ratio >= 1.0 && ambiguity_ratio <= 100.0)) {
    return "ambiguity_ratio must be in [1, 100]";
  }
  if (max_neighbours < 3 || max_neighbours > 40)
    return "max_neighbours must be in [3, 40]";
  if (!(neighbour_radius_mm > 0.0 && neighbour_radius_mm <= 5000.0)) {
    return "neighbour_radius_mm must be in (0, 5000]";
  }
  if (!(max_neighbour_rms_mm > 0.0 && max_neighbour_rms_mm <= 100.0)) {
    return "max_neighbour_rms_mm must be in (0, 100]";
  }
  if (anchor_spacing_frames < 1 || anchor_spacing_frames > 10000) {
    return "anchor_spacing_frames must be in [1, 10000]";
  }
  if (max_anchors < 1 || max_anchors > 1000) return "max_anchors must be in [1, 1000]";
  return "";
}

ReattachStep::ReattachStep(const ReattachOptions& options,
                           std::shared_ptr<ReattachLog> log)
    : options_(options), log_(std::move(log)) {}

std::optional<Eigen::Vector3d> ReattachStep::PredictFromAnchor(
    const Snapshot& anchor, const std::vector<std::optional<Eigen::Vector3d>>& now,
    int label, double* rms_mm) const {
  const Eigen::Vector3d& was = *anchor[label];
  std::vector<std::pair<double, int>> near;
  for (size_t n = 0; n < now.size(); ++n) {
    if (static_cast<int>(n) == label || !anchor[n] || !now[n]) continue;
    const double d = (*anchor[n] - was).norm();
    if (d <= options_.neighbour_radius_mm) near.push_back({d, static_cast<int>(n)});
  }
  std::sort(near.begin(), near.end());
  if (near.size() > static_cast<size_t>(options_.max_neighbours)) {
    near.resize(options_.max_neighbours);
  }
  std::vector<int> used;
  for (const auto& [d, n] : near) used.push_back(n);
  // Drop the neighbour that moved most until the rest moved rigidly.
  while (used.size() >= 3) {
    std::vector<Eigen::Vector3d> a, b;
    for (int n : used) {
      a.push_back(*anchor[n]);
      b.push_back(*now[n]);
    }
    const std::optional<Eigen::Isometry3d> now_from_anchor =
        FitRigidTransform(a, b, rms_mm);
    if (!now_from_anchor) return std::nullopt;
    if (*rms_mm <= options_.max_neighbour_rms_mm) return *now_from_anchor * was;
    size_t worst = 0;
    double worst_error = -1.0;
    for (size_t i = 0; i < used.size(); ++i) {
      const double e = (*now_from_anchor * a[i] - b[i]).norm();
      if (e > worst_error) {
        worst_error = e;
        worst = i;
      }
    }
    used.erase(used.begin() + static_cast<std::ptrdiff_t>(worst));
  }
  return std::nullopt;
}

int ReattachStep::Run(TrackContext& context) {
  const int num_labels = context.num_labels;
  if (log_->labels.empty()) {
    log_->labels = context.labels;
    log_->reattached_frames.assign(num_labels, 0);
    log_->first_reattached_frame.assign(num_labels, -1);
  }
  anchor_.resize(num_labels);
  seen_since_anchor_.resize(num_labels, 0);
  // The previous frame's final labelling becomes the anchor of its labels.
  if (context.previous != nullptr) {
    auto snapshot = std::make_shared<Snapshot>(num_labels);
    bool any = false;
    for (int l = 0; l < num_labels; ++l) {
      const int p = context.previous->point_of_label[l];
      if (p < 0) continue;
      (*snapshot)[l] = context.previous->points[p].position_in_world_mm;
      any = true;
    }
    if (any) {
      for (int l = 0; l < num_labels; ++l) {
        if (!(*snapshot)[l]) continue;
        std::vector<std::shared_ptr<const Snapshot>>& anchors = anchor_[l];
        // The newest anchor is replaced until it is anchor_spacing_frames old.
        if (!anchors.empty() && seen_since_anchor_[l] < options_.anchor_spacing_frames) {
          anchors.back() = snapshot;
        } else {
          anchors.push_back(snapshot);
          seen_since_anchor_[l] = 0;
          if (anchors.size() > static_cast<size_t>(options_.max_anchors)) {
            anchors.erase(anchors.begin());
          }
        }
        ++seen_since_anchor_[l];
      }
    }
  }
  FrameState& current = context.current;
  std::vector<std::optional<Eigen::Vector3d>> now(num_labels);
  for (int l = 0; l < num_labels; ++l) {
    const int p = current.point_of_label[l];
    if (p >= 0) now[l] = current.points[p].position_in_world_mm;
  }

  // Predicted positions of the lost labels: from the newest anchor whose
  // neighbours moved rigidly since and that puts the marker on a free point
  // (or on free centroids, reconstructed there); older anchors serve when
  // the neighbourhood of newer ones deformed (a joint moved meanwhile).
  auto free_point_near = [&](const Eigen::Vector3d& x) {
    for (size_t p = 0; p < current.points.size(); ++p) {
      if (current.label_of_point[p] < 0 &&
          (current.points[p].position_in_world_mm - x).norm() <= options_.gate_mm) {
        return true;
      }
    }
    return false;
  };
  std::vector<std::optional<Eigen::Vector3d>> predicted(num_labels);
  for (int l = 0; l < num_labels; ++l) {
    if (now[l]) continue;
    for (auto it = anchor_[l].rbegin(); it != anchor_[l].rend(); ++it) {
      double rms = 0.0;
      const std::optional<Eigen::Vector3d> p = PredictFromAnchor(**it, now, l, &rms);
      if (!p) continue;
      if (free_point_near(*p)) {
        predicted[l] = p;
        break;
      }
      if (std::optional<ReconstructedPoint> point = context.reconstructor.ReconstructNear(
              current.observations, *p, options_.gate_mm, current.owners)) {
        current.AddPoint(std::move(*point), l);
        predicted[l] = p;
        break;
      }
    }
  }

  // Unambiguous pairs, nearest first.
  const double inf = std::numeric_limits<double>::infinity();
  const size_t num_points = current.points.size();
  std::vector<double> best_of_point(num_points, inf), second_of_point(num_points, inf);
  struct Pair {
    double distance_mm;
    int label;
    int point;
  };
  std::vector<Pair> pairs;
  std::vector<double> second_of_label(num_labels, inf);
  for (int l = 0; l < num_labels; ++l) {
    if (!predicted[l]) continue;
    double best = inf;
    int best_point = -1;
    for (size_t p = 0; p < num_points; ++p) {
      if (current.label_of_point[p] >= 0) continue;
      const double d = (current.points[p].position_in_world_mm - *predicted[l]).norm();
      if (d < best) {
        second_of_label[l] = best;
        best = d;
        best_point = static_cast<int>(p);
      } else if (d < second_of_label[l]) {
        second_of_label[l] = d;
      }
      if (d < best_of_point[p]) {
        second_of_point[p] = best_of_point[p];
        best_of_point[p] = d;
      } else if (d < second_of_point[p]) {
        second_of_point[p] = d;
      }
    }
    if (best_point >= 0 && best <= options_.gate_mm)
      pairs.push_back({best, l, best_point});
  }
  std::sort(pairs.begin(), pairs.end(),
            [](const Pair& x, const Pair& y) { return x.distance_mm < y.distance_mm; });
  int attached = 0;
  for (const Pair& pair : pairs) {
    const double margin = options_.ambiguity_ratio * std::max(pair.distance_mm, 1.0);
    if (second_of_label[pair.label] < margin || second_of_point[pair.point] < margin) {
      continue;
    }
    if (current.label_of_point[pair.point] >= 0) continue;
    current.label_of_point[pair.point] = pair.label;
    current.point_of_label[pair.label] = pair.point;
    current.flagged[pair.label] = true;
    ++log_->reattached_frames[pair.label];
    if (log_->first_reattached_frame[pair.label] < 0) {
      log_->first_reattached_frame[pair.label] = current.frame;
    }
    ++attached;
  }
  return attached;
}

std::vector<std::unique_ptr<TrackStep>> MakeCalibrationTrackSteps(
    const ReattachOptions& options, std::shared_ptr<ReattachLog> log) {
  std::vector<std::unique_ptr<TrackStep>> steps = MakeBaselineSteps();
  steps.push_back(std::make_unique<ReattachStep>(options, std::move(log)));
  return steps;
}

}  // namespace skeltrack
