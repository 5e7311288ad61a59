#include "core/tracking/tracker_2d.h"

#include <glog/logging.h>

#include <algorithm>

#include "core/tracking/motion_model.h"

namespace skeltrack {
namespace {

struct Candidate {
  int from;  // centroid in f-1
  int to;    // centroid in f
  double cost;
};

}  // namespace

std::string Tracking2dOptions::Check() const { return Registry().Check(*this); }

const OptionRegistry<Tracking2dOptions>& Tracking2dOptions::Registry() {
  using O = Tracking2dOptions;
  static const OptionRegistry<O> registry{{
      {"search-radius-2d",
       "2-D tracking: neighbourhood radius around the prediction segment of a linked "
       "centroid",
       "px", &O::search_radius_px, 0.01, 1000.0},
      {"default-radius-2d",
       "2-D tracking: radius for a centroid with no motion history (zero displacement)",
       "px", &O::default_radius_px, 0.01, 1000.0},
      {"start-radius-2d",
       "2-D tracking: radius at the first link of a trial (no centroid has a history "
       "yet)",
       "px", &O::start_radius_px, 0.01, 1000.0},
      {"correlation-radius-2d",
       "2-D tracking: linked centroids this close lend their motion to an unlinked one",
       "px", &O::correlation_radius_px, 0.0, 10000.0},
  }};
  return registry;
}

Tracker2d::Tracker2d(const Tracking2dOptions& options) : options_(options) {
  const std::string problem = options_.Check();
  CHECK(problem.empty()) << problem;
}

Links2d Tracker2d::Link(const FrameObservations* before_previous,
                        const Links2d& previous_links, const FrameObservations& previous,
                        const FrameObservations& current, const FrameObservations* next,
                        Tracking2dStats* stats) const {
  const int num_cameras = current.NumCameras();
  Links2d links(num_cameras);
  std::vector<PredictionSegment2d> segments;
  std::vector<bool> has_velocity;
  std::vector<Candidate> candidates;
  std::vector<int> count_from, count_to;
  for (int c = 0; c < num_cameras; ++c) {
    links[c].assign(current.NumCentroids(c), -1);
    const std::vector<Eigen::Vector2d>& p = previous.pixels[c];
    const std::vector<Eigen::Vector2d>& q = current.pixels[c];
    if (p.empty() || q.empty()) continue;
    const int np = static_cast<int>(p.size());
    segments.assign(np, {});
    has_velocity.assign(np, false);
    // Case 1: linked into f-2, own velocity.
    const bool history = before_previous != nullptr && !previous_links.empty();
    for (int i = 0; i < np; ++i) {
      segments[i].start = p[i];
      segments[i].end = p[i];
      if (history && previous_links[c][i] >= 0) {
        const Eigen::Vector2d& before = before_previous->pixels[c][previous_links[c][i]];
        segments[i].end = 2.0 * p[i] - before;
        segments[i].radius = options_.search_radius_px;
        has_velocity[i] = true;
      }
    }
    // Cases 2 and 3: borrow the mean motion of linked neighbours, else zero.
    for (int i = 0; i < np; ++i) {
      if (has_velocity[i]) continue;
      Eigen::Vector2d sum = Eigen::Vector2d::Zero();
      int n = 0;
      if (history && options_.correlation_radius_px > 0.0) {
        previous.pixel_index[c].ForEachWithin(
            p[i], options_.correlation_radius_px, [&](int j, double) {
              if (j != i && has_velocity[j]) {
                sum += segments[j].end - segments[j].start;
                ++n;
              }
            });
      }
      if (n > 0) {
        segments[i].end = p[i] + sum / n;
        segments[i].radius = options_.search_radius_px;
      } else {
        segments[i].radius = before_previous == nullptr ? options_.start_radius_px
                                                        : options_.default_radius_px;
      }
    }
    candidates.clear();
    count_from.assign(np, 0);
    count_to.assign(q.size(), 0);
    for (int i = 0; i < np; ++i) {
      const PredictionSegment2d& s = segments[i];
      const Eigen::Vector2d middle = 0.5 * (s.start + s.end);
      const double reach = 0.5 * (s.end - s.start).norm() + s.radius;
      current.pixel_index[c].ForEachWithin(middle, reach, [&](int k, double) {
        const double d = s.Distance(q[k]);
        if (d <= s.radius) {
          candidates.push_back({i, k, d});
          ++count_from[i];
          ++count_to[k];
        }
      });
    }
    // Unique both ways: linked at once. Otherwise the look-ahead decides.
    std::vector<Candidate> contested;
    for (const Candidate& cand : candidates) {
      if (count_from[cand.from] == 1 && count_to[cand.to] == 1) {
        links[c][cand.to] = cand.from;
        if (stats != nullptr) ++stats->links;
        continue;
      }
      Candidate scored = cand;
      const Eigen::Vector2d& x0 = p[cand.from];
      const Eigen::Vector2d& x1 = q[cand.to];
      const double radius = segments[cand.from].radius;
      // Smoothness now: departure from the linear prediction; at the first
      // link nothing predicts, and the look-ahead alone decides.
      double cost =
          before_previous == nullptr ? 0.0 : (x1 - segments[cand.from].end).norm();
      const Eigen::Vector2d extended = 2.0 * x1 - x0;
      int found = -1;
      if (next != nullptr && !next->pixels[c].empty()) {
        found = next->pixel_index[c].Nearest(extended, radius, [](int) { return true; });
      }
      cost +=
          found >= 0 ? AccelerationNorm(x0, x1, next->pixels[c][found]) : 2.0 * radius;
      scored.cost = cost;
      contested.push_back(scored);
    }
    std::sort(contested.begin(), contested.end(),
              [](const Candidate& x, const Candidate& y) { return x.cost < y.cost; });
    std::vector<bool> from_used(np, false);
    for (int k = 0; k < static_cast<int>(q.size()); ++k) {
      if (links[c][k] >= 0) from_used[links[c][k]] = true;
    }
    for (const Candidate& cand : contested) {
      if (links[c][cand.to] >= 0 || from_used[cand.from]) continue;
      links[c][cand.to] = cand.from;
      from_used[cand.from] = true;
      if (stats != nullptr) {
        ++stats->links;
        ++stats->ambiguous;
      }
    }
  }
  return links;
}

}  // namespace skeltrack
