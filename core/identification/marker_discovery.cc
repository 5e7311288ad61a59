#include "core/identification/marker_discovery.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace skeltrack {

std::string DiscoveryOptions::Check() const { return Registry().Check(*this); }

const OptionRegistry<DiscoveryOptions>& DiscoveryOptions::Registry() {
  using O = DiscoveryOptions;
  static const OptionRegistry<O> registry{{
      {"discovery",
       "Find markers no seed labelled and calibration never measured, by the distance "
       "they keep to their joint",
       "", &O::enabled, 0.0, 1.0},
      {"discovery-frames", "Frames in a row a discovered marker must keep its distance",
       "frames", &O::min_frames, 2.0, 1e6},
      {"discovery-spread", "Largest spread of that distance", "mm",
       &O::max_distance_spread_mm, 0.01, 100.0},
      {"discovery-joint-travel", "The joint must move at least this far meanwhile", "mm",
       &O::min_joint_travel_mm, 0.0, 1e5},
      {"discovery-reach", "Farthest a discovered marker may be from its joint", "mm",
       &O::max_reach_mm, 1.0, 2000.0},
      {"discovery-gate", "A candidate follows the point this close to its prediction",
       "mm", &O::track_gate_mm, 0.1, 500.0},
      {"discovery-separation", "A candidate keeps this far from every other label", "mm",
       &O::min_separation_mm, 0.0, 500.0},
      {"discovery-cameras", "Cameras a candidate point needs", "", &O::min_cameras, 2.0,
       64.0},
  }};
  return registry;
}

MarkerDiscovery::MarkerDiscovery(std::vector<int> joint_of_label,
                                 const DiscoveryOptions& options)
    : joint_of_label_(std::move(joint_of_label)),
      options_(options),
      runs_(joint_of_label_.size()) {
  const std::string problem = options_.Check();
  CHECK(problem.empty()) << problem;
}

bool MarkerDiscovery::Active() const {
  return options_.enabled && std::any_of(joint_of_label_.begin(), joint_of_label_.end(),
                                         [](int j) { return j >= 0; });
}

std::vector<MarkerDiscovery::Found> MarkerDiscovery::Update(
    int frame, const std::vector<ReconstructedPoint>& points,
    const std::vector<int>& label_of_point, const std::vector<LabelEstimate>& labels,
    const BodyState& body) {
  std::vector<Found> found;
  if (!Active()) return found;
  CHECK_EQ(labels.size(), joint_of_label_.size());
  CHECK_EQ(points.size(), label_of_point.size());
  const int num_labels = static_cast<int>(labels.size());
  // Anonymous points of enough cameras away from every label.
  std::vector<int> free;
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    if (label_of_point[i] != -1 || points[i].NumCameras() < options_.min_cameras)
      continue;
    const Eigen::Vector3d& p = points[i].position_in_world_mm;
    bool apart = true;
    for (const LabelEstimate& e : labels) {
      if (e.found && (e.position_in_world_mm - p).norm() < options_.min_separation_mm)
        apart = false;
    }
    if (apart) free.push_back(i);
  }
  std::vector<Found> qualified;
  for (int l = 0; l < num_labels; ++l) {
    const int joint = joint_of_label_[l];
    if (joint < 0) continue;
    std::vector<Run>& runs = runs_[l];
    // Found some other way (a seed, a later step): nothing to discover.
    if (labels[l].found) {
      joint_of_label_[l] = -1;
      runs.clear();
      continue;
    }
    if (!body.valid || joint >= static_cast<int>(body.joint_in_world_mm.size())) {
      runs.clear();
      continue;
    }
    const Eigen::Vector3d& joint_in_world = body.joint_in_world_mm[joint];
    std::vector<int> near;
    for (int i : free) {
      if ((points[i].position_in_world_mm - joint_in_world).norm() <=
          options_.max_reach_mm)
        near.push_back(i);
    }
    // Each run continues onto the free point nearest its prediction.
    std::vector<bool> used(points.size(), false);
    std::vector<Run> next;
    for (Run& run : runs) {
      const Eigen::Vector3d predicted = run.last_in_world_mm + run.velocity_mm;
      int best = -1;
      double best_mm = options_.track_gate_mm;
      for (int i : near) {
        const double d = (points[i].position_in_world_mm - predicted).norm();
        if (!used[i] && d <= best_mm) {
          best = i;
          best_mm = d;
        }
      }
      if (best < 0) continue;
      used[best] = true;
      const Eigen::Vector3d& p = points[best].position_in_world_mm;
      run.velocity_mm = p - run.last_in_world_mm;
      run.last_in_world_mm = p;
      run.point = best;
      run.joint_travel_mm = std::max(
          run.joint_travel_mm, (joint_in_world - run.joint_start_in_world_mm).norm());
      ++run.frames;
      const double d = (p - joint_in_world).norm();
      const double delta = d - run.mean_mm;
      run.mean_mm += delta / run.frames;
      run.m2_mm2 += delta * (d - run.mean_mm);
      run.sightings.push_back(
          {frame, p, points[best].centroids, points[best].residual_px});
      if (static_cast<int>(run.sightings.size()) > kMaxEarlier + 1)
        run.sightings.erase(run.sightings.begin());
      next.push_back(std::move(run));
    }
    for (int i : near) {
      if (used[i]) continue;
      Run run;
      run.last_in_world_mm = points[i].position_in_world_mm;
      run.joint_start_in_world_mm = joint_in_world;
      run.frames = 1;
      run.mean_mm = (points[i].position_in_world_mm - joint_in_world).norm();
      run.point = i;
      run.sightings.push_back({frame, points[i].position_in_world_mm, points[i].centroids,
                               points[i].residual_px});
      next.push_back(std::move(run));
    }
    runs = std::move(next);
    // The markers the model knows on this joint must all be found on their
    // own points now (else the candidate may be one of them, lost).
    bool mates_found = true;
    for (int n = 0; n < num_labels; ++n) {
      if (n == l || n >= body.NumLabels() || body.anchors[n].joint != joint) continue;
      const LabelEstimate& e = labels[n];
      if (!e.found || e.point < 0 || e.source == MarkerSource::kPredicted)
        mates_found = false;
    }
    int candidates = 0;
    Found best;
    for (const Run& run : runs) {
      if (run.frames < options_.min_frames ||
          run.joint_travel_mm < options_.min_joint_travel_mm)
        continue;
      const double spread = std::sqrt(run.m2_mm2 / (run.frames - 1));
      if (spread > options_.max_distance_spread_mm) continue;
      ++candidates;
      best = {l, run.point, run.mean_mm, spread,
              std::vector<Sighting>(run.sightings.begin(), run.sightings.end() - 1)};
    }
    if (candidates == 1 && mates_found) qualified.push_back(best);
  }
  // A point two labels qualify for is nobody's (yet).
  for (const Found& f : qualified) {
    const bool shared = std::any_of(
        qualified.begin(), qualified.end(),
        [&](const Found& g) { return g.label != f.label && g.point == f.point; });
    if (shared) continue;
    found.push_back(f);
    joint_of_label_[f.label] = -1;
    runs_[f.label].clear();
  }
  return found;
}

}  // namespace skeltrack
