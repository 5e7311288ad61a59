#include "core/tracking/track_steps.h"

#include <glog/logging.h>

#include <algorithm>

namespace skeltrack {

std::vector<std::unique_ptr<TrackStep>> MakeBaselineSteps() {
  std::vector<std::unique_ptr<TrackStep>> steps;
  steps.push_back(std::make_unique<Track2dStep>());
  steps.push_back(std::make_unique<LinkedReconstructionStep>());
  steps.push_back(std::make_unique<PredictedReconstructionStep>());
  steps.push_back(std::make_unique<TrinocularStep>());
  steps.push_back(std::make_unique<BinocularStep>());
  steps.push_back(std::make_unique<MergeDuplicatesStep>());
  steps.push_back(std::make_unique<SeedStep>());
  steps.push_back(std::make_unique<IdentifyStep>(1));
  steps.push_back(std::make_unique<IdentifyStep>(2));
  return steps;
}

int Track2dStep::Run(TrackContext& context) {
  FrameState& current = context.current;
  const int num_cameras = current.observations.NumCameras();
  current.track_frames.resize(num_cameras);
  for (int c = 0; c < num_cameras; ++c)
    current.track_frames[c].assign(current.observations.NumCentroids(c), 1);
  if (context.previous == nullptr) {
    current.links_to_previous.assign(num_cameras, {});
    for (int c = 0; c < num_cameras; ++c) {
      current.links_to_previous[c].assign(current.observations.NumCentroids(c), -1);
    }
    return 0;
  }
  Tracking2dStats stats;
  const FrameState& previous = *context.previous;
  current.links_to_previous = context.tracker_2d.Link(
      context.before_previous != nullptr ? &context.before_previous->observations
                                         : nullptr,
      previous.links_to_previous, previous.observations, current.observations,
      context.next, &stats);
  const int linked_cameras =
      std::min({num_cameras, static_cast<int>(previous.track_frames.size()),
                static_cast<int>(current.links_to_previous.size())});
  for (int c = 0; c < linked_cameras; ++c) {
    const std::vector<int>& before = previous.track_frames[c];
    for (size_t k = 0; k < current.links_to_previous[c].size(); ++k) {
      const int i = current.links_to_previous[c][k];
      if (i >= 0 && i < static_cast<int>(before.size()))
        current.track_frames[c][k] = before[i] + 1;
    }
  }
  return stats.links;
}

int LinkedReconstructionStep::Run(TrackContext& context) {
  if (!context.options.use_2d_links || context.previous == nullptr) return 0;
  FrameState& current = context.current;
  const FrameState& previous = *context.previous;
  if (current.links_to_previous.empty()) return 0;
  // Forward links: centroid of f-1 -> centroid of f.
  const int num_cameras = current.observations.NumCameras();
  std::vector<std::vector<int>> forward(num_cameras);
  for (int c = 0; c < num_cameras; ++c) {
    forward[c].assign(previous.observations.NumCentroids(c), -1);
    for (int k = 0; k < static_cast<int>(current.links_to_previous[c].size()); ++k) {
      const int i = current.links_to_previous[c][k];
      if (i >= 0) forward[c][i] = k;
    }
  }
  int built = 0;
  for (int label = 0; label < context.num_labels; ++label) {
    const int p = previous.point_of_label[label];
    if (p < 0 || !context.tracker_3d.Active(label)) continue;
    CentroidList refs;
    for (const CentroidRef& ref : previous.points[p].centroids) {
      const int k = forward[ref.camera][ref.index];
      if (k >= 0 && current.owners[ref.camera][k] < 0) refs.push_back({ref.camera, k});
    }
    if (refs.size() < 2) continue;
    std::optional<ReconstructedPoint> point = context.reconstructor.BuildPoint(
        current.observations, std::move(refs), current.owners);
    if (!point) continue;
    point->origin = PointOrigin::kTracked;
    current.AddPoint(std::move(*point), label);
    ++built;
  }
  return built;
}

int PredictedReconstructionStep::Run(TrackContext& context) {
  if (!context.options.use_prediction || context.previous == nullptr) return 0;
  FrameState& current = context.current;
  // Labels whose point the 2-D links already built.
  std::vector<bool> has_point(context.num_labels, false);
  for (int hint : current.hint_label) {
    if (hint >= 0) has_point[hint] = true;
  }
  int built = 0;
  for (int label = 0; label < context.num_labels; ++label) {
    if (has_point[label] || !context.tracker_3d.Active(label)) continue;
    const PredictionSegment3d segment = context.tracker_3d.Predict(label, current.frame);
    const Eigen::Vector3d middle = 0.5 * (segment.start + segment.end);
    const double radius = 0.5 * (segment.end - segment.start).norm() + segment.radius;
    std::optional<ReconstructedPoint> point = context.reconstructor.ReconstructNear(
        current.observations, middle, radius, current.owners);
    if (!point || !segment.Contains(point->position_in_world_mm)) continue;
    // No hint: the nearest centroids are no evidence of identity, only a
    // cheap way to make the point; identification decides.
    current.AddPoint(std::move(*point), -1);
    ++built;
  }
  return built;
}

int TrinocularStep::Run(TrackContext& context) {
  FrameState& current = context.current;
  const size_t before = current.points.size();
  context.reconstructor.MatchStereo(current.observations, /*binocular=*/false,
                                    &current.points, &current.owners);
  current.SyncSizes();
  return static_cast<int>(current.points.size() - before);
}

int BinocularStep::Run(TrackContext& context) {
  FrameState& current = context.current;
  if (!context.options.binocular_fallback) return 0;
  if (static_cast<int>(current.points.size()) >= context.num_labels && !Wanted(context))
    return 0;
  const size_t before = current.points.size();
  context.reconstructor.MatchStereo(current.observations, /*binocular=*/true,
                                    &current.points, &current.owners);
  current.SyncSizes();
  return static_cast<int>(current.points.size() - before);
}

int MergeDuplicatesStep::Run(TrackContext& context) {
  FrameState& current = context.current;
  int merged = 0;
  const std::vector<int> old_to_new = context.reconstructor.MergeDuplicates(
      current.observations, &current.points, &current.owners, &merged);
  if (merged > 0) current.RemapPoints(old_to_new);
  return merged;
}

int SeedStep::Run(TrackContext& context) {
  FrameState& current = context.current;
  if (context.previous != nullptr) return 0;
  const std::vector<std::string> not_found = AttachSeed(
      context.seed, context.labels, context.options.seed_tolerance_mm, &current);
  context.report.seeds_not_found = not_found;
  int attached = 0;
  for (int p : current.point_of_label) attached += p >= 0 ? 1 : 0;
  return attached;
}

int IdentifyStep::Run(TrackContext& context) {
  if (context.previous == nullptr) return 0;
  FrameState& current = context.current;
  const double factor = pass_ == 1 ? 1.0 : context.options.tracking_3d.second_pass_factor;
  LookAhead3d lookahead;
  if (context.next != nullptr) {
    const FrameObservations* next = context.next;
    const Reconstructor* reconstructor = &context.reconstructor;
    const CentroidOwners free_owners = next->EmptyOwners();
    lookahead = [next, reconstructor, free_owners](const Eigen::Vector3d& predicted_mm,
                                                   double radius_mm) {
      std::optional<Eigen::Vector3d> result;
      if (const auto point = reconstructor->ReconstructNear(*next, predicted_mm,
                                                            radius_mm, free_owners)) {
        result = point->position_in_world_mm;
      }
      return result;
    };
  }
  const std::vector<int> before = current.point_of_label;
  const IdentifyStats stats = context.tracker_3d.Identify(
      current.frame, current.points, current.hint_label, factor, lookahead,
      &current.point_of_label, &current.label_of_point);
  // A label found only with the expanded neighbourhood is doubtful.
  if (pass_ != 1) {
    for (int label = 0; label < context.num_labels; ++label) {
      if (before[label] < 0 && current.point_of_label[label] >= 0) {
        current.flagged[label] = true;
      }
    }
  }
  return stats.assigned;
}

std::vector<std::string> AttachSeed(const std::vector<SeedMarker>& seed,
                                    const std::vector<std::string>& labels,
                                    double tolerance_mm, FrameState* state) {
  struct Pairing {
    double distance_mm;
    int seed_index;
    int point;
  };
  std::vector<Pairing> pairings;
  std::vector<int> label_of_seed(seed.size(), -1);
  for (size_t s = 0; s < seed.size(); ++s) {
    const auto it = std::find(labels.begin(), labels.end(), seed[s].label);
    if (it == labels.end()) continue;
    label_of_seed[s] = static_cast<int>(it - labels.begin());
    for (size_t p = 0; p < state->points.size(); ++p) {
      const double d =
          (state->points[p].position_in_world_mm - seed[s].position_mm).norm();
      if (d <= tolerance_mm)
        pairings.push_back({d, static_cast<int>(s), static_cast<int>(p)});
    }
  }
  std::sort(pairings.begin(), pairings.end(), [](const Pairing& x, const Pairing& y) {
    return x.distance_mm < y.distance_mm;
  });
  std::vector<bool> seed_done(seed.size(), false);
  for (const Pairing& pairing : pairings) {
    const int label = label_of_seed[pairing.seed_index];
    if (seed_done[pairing.seed_index] || state->label_of_point[pairing.point] >= 0 ||
        state->point_of_label[label] >= 0) {
      continue;
    }
    seed_done[pairing.seed_index] = true;
    state->label_of_point[pairing.point] = label;
    state->point_of_label[label] = pairing.point;
  }
  std::vector<std::string> not_found;
  for (size_t s = 0; s < seed.size(); ++s) {
    if (!seed_done[s]) not_found.push_back(seed[s].label);
  }
  return not_found;
}

}  // namespace skeltrack
