#include "core/tracking/tracker_3d.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/tracking/assignment.h"

namespace skeltrack {
namespace {

struct Pairing {
  int marker;
  int point;
  double cost;
  double deviation;  // departure from the prediction (+ look-ahead), no penalty
};

// Cost tiers of the greedy assignment: a point built for the marker first,
// then unique candidates, then the look-ahead smoothness.
constexpr double kHintTier = -2e9;
constexpr double kUniqueTier = -1e9;

}  // namespace

std::string Tracking3dOptions::Check() const {
  const std::string problem = Registry().Check(*this);
  if (!problem.empty()) return problem;
  if (min_radius_mm > max_radius_mm) {
    return "min-radius = " + std::to_string(min_radius_mm) +
           " exceeds max-radius = " + std::to_string(max_radius_mm);
  }
  return "";
}

const OptionRegistry<Tracking3dOptions>& Tracking3dOptions::Registry() {
  using O = Tracking3dOptions;
  static const OptionRegistry<O> registry{{
      {"adaptive-neighbourhood",
       "3-D tracking: adapt each marker's neighbourhood to its recent speed and "
       "acceleration (else the fixed search radius)",
       "", &O::adaptive_neighbourhood, 0.0, 1.0},
      {"search-radius", "3-D tracking: fixed neighbourhood radius around the prediction",
       "mm", &O::search_radius_mm, 0.1, 1000.0},
      {"min-radius", "3-D tracking: smallest adaptive neighbourhood radius", "mm",
       &O::min_radius_mm, 0.1, 1000.0},
      {"max-radius", "3-D tracking: largest adaptive neighbourhood radius", "mm",
       &O::max_radius_mm, 0.1, 1000.0},
      {"acceleration-factor",
       "3-D tracking: adaptive radius grows by this times the largest recent "
       "acceleration",
       "", &O::acceleration_factor, 0.0, 100.0},
      {"speed-factor", "3-D tracking: adaptive radius grows by this times the speed", "",
       &O::speed_factor, 0.0, 10.0},
      {"acceleration-prediction",
       "3-D tracking: predict with each marker's last acceleration as well as its "
       "velocity",
       "", &O::acceleration_prediction, 0.0, 1.0},
      {"history-frames", "3-D tracking: frames of history the adaptive radius looks at",
       "frames", &O::history_frames, 3, 1000},
      {"default-radius",
       "3-D tracking: radius for a marker with no link into the previous frame", "mm",
       &O::default_radius_mm, 0.1, 1000.0},
      {"correlation-radius",
       "3-D tracking: linked markers this close lend their motion to an unlinked one",
       "mm", &O::correlation_radius_mm, 0.0, 10000.0},
      {"ambiguity-ratio",
       "3-D tracking: a point another marker also wants (and is left without) is given "
       "only when its owner's cost is below this fraction of the other's",
       "", &O::ambiguity_ratio, 0.01, 1.0},
      {"second-pass-factor",
       "3-D tracking: the second identification pass expands the neighbourhood by this",
       "", &O::second_pass_factor, 1.0, 20.0},
      {"max-gap",
       "3-D tracking: frames a marker may go unseen before it is lost for good", "frames",
       &O::max_gap_frames, 0, 1000},
  }};
  return registry;
}

Tracker3d::Tracker3d(int num_markers, const Tracking3dOptions& options)
    : options_(options), histories_(num_markers) {
  const std::string problem = options_.Check();
  CHECK(problem.empty()) << problem;
}

void Tracker3d::Record(int marker, int frame, const Eigen::Vector3d& position_mm) {
  History& h = histories_[marker];
  CHECK(h.recent.empty() || h.recent.back().first < frame);
  h.recent.emplace_back(frame, position_mm);
  const size_t keep = static_cast<size_t>(options_.history_frames) + 2;
  if (h.recent.size() > keep) h.recent.erase(h.recent.begin());
}

std::vector<int> Tracker3d::EndFrame(int frame) {
  std::vector<int> lost;
  for (int m = 0; m < NumMarkers(); ++m) {
    History& h = histories_[m];
    if (h.lost || h.recent.empty()) continue;
    if (frame - h.recent.back().first > options_.max_gap_frames) {
      h.lost = true;
      lost.push_back(m);
    }
  }
  return lost;
}

bool Tracker3d::Active(int marker) const {
  return !histories_[marker].recent.empty() && !histories_[marker].lost;
}

int Tracker3d::LastFrame(int marker) const {
  const History& h = histories_[marker];
  return h.recent.empty() ? -1 : h.recent.back().first;
}

const Eigen::Vector3d& Tracker3d::LastPosition(int marker) const {
  CHECK(!histories_[marker].recent.empty());
  return histories_[marker].recent.back().second;
}

std::optional<Eigen::Vector3d> Tracker3d::LinkedAcceleration(int marker) const {
  const auto& r = histories_[marker].recent;
  const size_t n = r.size();
  if (n < 3 || r[n - 1].first - r[n - 2].first != 1 ||
      r[n - 2].first - r[n - 3].first != 1) {
    return std::nullopt;
  }
  return r[n - 1].second - 2.0 * r[n - 2].second + r[n - 3].second;
}

std::optional<Eigen::Vector3d> Tracker3d::LinkedVelocity(int marker) const {
  const auto& r = histories_[marker].recent;
  if (r.size() < 2 || r[r.size() - 1].first - r[r.size() - 2].first != 1)
    return std::nullopt;
  return r[r.size() - 1].second - r[r.size() - 2].second;
}

double Tracker3d::AdaptiveRadius(int marker, const Eigen::Vector3d& velocity) const {
  const auto& r = histories_[marker].recent;
  double max_acceleration = 0.0;
  for (size_t k = 2; k < r.size(); ++k) {
    if (r[k].first - r[k - 1].first != 1 || r[k - 1].first - r[k - 2].first != 1)
      continue;
    max_acceleration =
        std::max(max_acceleration,
                 AccelerationNorm(r[k - 2].second, r[k - 1].second, r[k].second));
  }
  const double radius = options_.min_radius_mm +
                        options_.acceleration_factor * max_acceleration +
                        options_.speed_factor * velocity.norm();
  return std::clamp(radius, options_.min_radius_mm, options_.max_radius_mm);
}

PredictionSegment3d Tracker3d::Predict(int marker, int frame,
                                       PredictionCase* which) const {
  CHECK(Active(marker));
  const int last_frame = LastFrame(marker);
  const Eigen::Vector3d& last = LastPosition(marker);
  const int steps = frame - last_frame;  // 1 without a gap
  CHECK_GE(steps, 1);
  PredictionSegment3d segment;
  segment.start = last;
  PredictionCase prediction_case = PredictionCase::kDefault;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  if (const std::optional<Eigen::Vector3d> own = LinkedVelocity(marker)) {
    prediction_case = PredictionCase::kLinked;
    velocity = *own;
  } else if (options_.correlation_radius_mm > 0.0) {
    // Borrow the mean motion of linked neighbours (seen in the same frame).
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (int other = 0; other < NumMarkers(); ++other) {
      if (other == marker || !Active(other) || LastFrame(other) != last_frame) continue;
      if ((LastPosition(other) - last).norm() > options_.correlation_radius_mm) continue;
      if (const std::optional<Eigen::Vector3d> v = LinkedVelocity(other)) {
        sum += *v;
        ++n;
      }
    }
    if (n > 0) {
      prediction_case = PredictionCase::kCorrelated;
      velocity = sum / n;
    }
  }
  segment.end = last + steps * velocity;
  if (prediction_case == PredictionCase::kLinked && options_.acceleration_prediction) {
    if (const std::optional<Eigen::Vector3d> a = LinkedAcceleration(marker)) {
      segment.end += 0.5 * steps * (steps + 1) * *a;
    }
  }
  if (prediction_case != PredictionCase::kLinked) {
    segment.radius = options_.default_radius_mm;
  } else if (options_.adaptive_neighbourhood) {
    segment.radius = AdaptiveRadius(marker, velocity);
  } else {
    segment.radius = options_.search_radius_mm;
  }
  // Uncertainty grows with the gap, up to the largest radius (a wider search
  // after a gap finds a neighbouring marker sooner than the lost one).
  if (steps > 1) {
    segment.radius = std::max(segment.radius,
                              std::min(segment.radius * steps, options_.max_radius_mm));
  }
  if (which != nullptr) *which = prediction_case;
  return segment;
}

IdentifyStats Tracker3d::Identify(int frame,
                                  const std::vector<ReconstructedPoint>& points,
                                  const std::vector<int>& hint_label,
                                  double radius_factor, const LookAhead3d& lookahead,
                                  std::vector<int>* point_of_label,
                                  std::vector<int>* label_of_point) const {
  IdentifyStats stats;
  const int num_points = static_cast<int>(points.size());
  std::vector<Pairing> pairings;
  std::vector<int> count_marker(NumMarkers(), 0), count_point(num_points, 0);
  std::vector<PredictionSegment3d> segments(NumMarkers());
  for (int m = 0; m < NumMarkers(); ++m) {
    if (!Active(m) || (*point_of_label)[m] >= 0) continue;
    segments[m] = Predict(m, frame);
    segments[m].radius *= radius_factor;
    // A point farther from the segment's midpoint than half its length plus
    // the radius is outside the neighbourhood (a cheap exact rejection; the
    // margin keeps it exact under rounding).
    const PredictionSegment3d& segment = segments[m];
    const Eigen::Vector3d middle = 0.5 * (segment.start + segment.end);
    const double reach_mm =
        (0.5 * (segment.end - segment.start).norm() + segment.radius) * (1.0 + 1e-9) +
        1e-9;
    for (int p = 0; p < num_points; ++p) {
      if ((*label_of_point)[p] >= 0) continue;
      if ((points[p].position_in_world_mm - middle).squaredNorm() > reach_mm * reach_mm) {
        continue;
      }
      const double d = segments[m].Distance(points[p].position_in_world_mm);
      if (d <= segments[m].radius) {
        pairings.push_back({m, p, d, d});
        ++count_marker[m];
        ++count_point[p];
      }
    }
  }
  // A hint decides only when its point is also the marker's nearest candidate.
  std::vector<double> best_deviation(NumMarkers(),
                                     std::numeric_limits<double>::infinity());
  for (const Pairing& pairing : pairings) {
    best_deviation[pairing.marker] =
        std::min(best_deviation[pairing.marker], pairing.deviation);
  }
  enum Kind { kHint, kUnique, kAmbiguous };
  std::vector<Kind> kinds(pairings.size());
  for (size_t k = 0; k < pairings.size(); ++k) {
    Pairing& pairing = pairings[k];
    const int m = pairing.marker, p = pairing.point;
    if (hint_label.size() == points.size() && hint_label[p] == m &&
        pairing.deviation <= best_deviation[m]) {
      kinds[k] = kHint;
      pairing.cost += kHintTier;
      continue;
    }
    if (count_marker[m] == 1 && count_point[p] == 1) {
      kinds[k] = kUnique;
      pairing.cost += kUniqueTier;
      continue;
    }
    kinds[k] = kAmbiguous;
    // Extend the candidate into f+1 and score the acceleration (Malik et al.).
    const PredictionSegment3d& s = segments[m];
    const Eigen::Vector3d& candidate = points[p].position_in_world_mm;
    const int steps = frame - LastFrame(m);
    const Eigen::Vector3d velocity = (candidate - s.start) / steps;
    double cost = (candidate - s.end).norm() / steps;
    std::optional<Eigen::Vector3d> next;
    if (lookahead) {
      ++stats.lookahead_calls;
      next = lookahead(candidate + velocity, s.radius);
    }
    cost +=
        next ? AccelerationNorm<Eigen::Vector3d>(candidate - velocity, candidate, *next)
             : 2.0 * s.radius;
    pairing.cost = cost;
  }
  // Hinted and unique pairs first, greedily.
  std::vector<size_t> order;
  for (size_t k = 0; k < pairings.size(); ++k) {
    if (kinds[k] != kAmbiguous) order.push_back(k);
  }
  std::sort(order.begin(), order.end(),
            [&](size_t x, size_t y) { return pairings[x].cost < pairings[y].cost; });
  for (size_t k : order) {
    const Pairing& pairing = pairings[k];
    if ((*point_of_label)[pairing.marker] >= 0 || (*label_of_point)[pairing.point] >= 0) {
      continue;
    }
    (*point_of_label)[pairing.marker] = pairing.point;
    (*label_of_point)[pairing.point] = pairing.marker;
    ++stats.assigned;
    if (kinds[k] == kHint) ++stats.from_hint;
    if (kinds[k] == kUnique) ++stats.unique;
  }
  // The rest: conflict groups (connected markers and points), each solved by
  // minimum-cost assignment.
  std::vector<size_t> rest;
  for (size_t k = 0; k < pairings.size(); ++k) {
    if (kinds[k] == kAmbiguous && (*point_of_label)[pairings[k].marker] < 0 &&
        (*label_of_point)[pairings[k].point] < 0) {
      rest.push_back(k);
    }
  }
  if (rest.empty()) return stats;
  // Union-find over nodes: markers 0..M-1, points M..M+P-1.
  const int num_markers = NumMarkers();
  std::vector<int> parent(num_markers + num_points);
  for (size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (size_t k : rest) {
    parent[find(pairings[k].marker)] = find(num_markers + pairings[k].point);
  }
  std::vector<std::vector<size_t>> groups(parent.size());
  for (size_t k : rest) groups[find(pairings[k].marker)].push_back(k);
  for (const std::vector<size_t>& group : groups) {
    if (group.empty()) continue;
    std::vector<int> markers, group_points;
    for (size_t k : group) {
      if (std::find(markers.begin(), markers.end(), pairings[k].marker) ==
          markers.end()) {
        markers.push_back(pairings[k].marker);
      }
      if (std::find(group_points.begin(), group_points.end(), pairings[k].point) ==
          group_points.end()) {
        group_points.push_back(pairings[k].point);
      }
    }
    Eigen::MatrixXd cost = Eigen::MatrixXd::Constant(
        static_cast<int>(markers.size()), static_cast<int>(group_points.size()),
        std::numeric_limits<double>::infinity());
    Eigen::MatrixXd deviation = cost;
    for (size_t k : group) {
      const int r =
          static_cast<int>(std::find(markers.begin(), markers.end(), pairings[k].marker) -
                           markers.begin());
      const int c = static_cast<int>(
          std::find(group_points.begin(), group_points.end(), pairings[k].point) -
          group_points.begin());
      cost(r, c) = pairings[k].cost;
      deviation(r, c) = pairings[k].deviation;
    }
    // Leaving a marker out costs three radii: more than any lone pair in its
    // neighbourhood (deviation <= r, look-ahead term <= 2r), less than a
    // chain of displaced pairs that would swap markers to seat everyone.
    std::vector<double> unassigned(markers.size());
    for (size_t r = 0; r < markers.size(); ++r) {
      unassigned[r] = 3.0 * segments[markers[r]].radius;
    }
    std::vector<int> assignment = MinCostAssignment(cost, unassigned);
    // Withhold a point that a marker left empty-handed wants nearly as much.
    std::vector<bool> withhold(markers.size(), false);
    for (size_t r = 0; r < markers.size(); ++r) {
      if (assignment[r] < 0) continue;
      for (size_t u = 0; u < markers.size(); ++u) {
        if (assignment[u] >= 0 || !std::isfinite(cost(u, assignment[r]))) continue;
        if (deviation(r, assignment[r]) >=
            options_.ambiguity_ratio * deviation(u, assignment[r])) {
          withhold[r] = true;
        }
      }
    }
    for (size_t r = 0; r < markers.size(); ++r) {
      if (assignment[r] < 0) continue;
      if (withhold[r]) {
        ++stats.withheld;
        continue;
      }
      const int p = group_points[assignment[r]];
      (*point_of_label)[markers[r]] = p;
      (*label_of_point)[p] = markers[r];
      ++stats.assigned;
      ++stats.ambiguous;
    }
  }
  return stats;
}

}  // namespace skeltrack
