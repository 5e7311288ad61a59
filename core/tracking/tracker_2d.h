#pragma once

#include <string>
#include <vector>

#include "core/reconstruction/frame_observations.h"
#include "core/util/option_registry.h"

namespace skeltrack {

// Thresholds of 2-D tracking of centroids in each camera (Herda et al. 2.3,
// four-frame window of Malik, Dracos & Papantoniou).
struct Tracking2dOptions {
  // Neighbourhood radius around the prediction segment of a centroid linked
  // into the frame before. px, > 0.
  double search_radius_px = 6.0;
  // Radius for a centroid with no link and no linked neighbour (default
  // displacement: zero). px, > 0.
  double default_radius_px = 12.0;
  // Radius at the first link of a trial (the seed frame into the next), where
  // no centroid has a history: the seed frame may be in the middle of a fast
  // movement, and the f+1 look-ahead chooses among the candidates. px, > 0.
  double start_radius_px = 40.0;
  // Linked centroids within this distance lend their motion to an unlinked
  // one (Malik's correlation neighbourhood). px, >= 0.
  double correlation_radius_px = 80.0;

  // Readable message naming the first bad field, or "" when valid.
  std::string Check() const;
  // The fields, for the CLI and the option panels.
  static const OptionRegistry<Tracking2dOptions>& Registry();
};

// 2-D links of one frame into the one before: links[camera][i] is the
// centroid of frame f-1 that centroid i of frame f continues, or -1.
using Links2d = std::vector<std::vector<int>>;

// What one linking step did.
struct Tracking2dStats {
  int links = 0;      // centroids of f linked into f-1
  int ambiguous = 0;  // links decided by the f+1 look-ahead
};

// Per-camera 2-D tracking over the four-frame window: predict f from f-2,
// f-1; search the neighbourhood of the segment from zero displacement to the
// prediction; resolve several candidates by extending each into f+1 and
// choosing the smoothest acceleration; each centroid linked at most once.
// Plain object, no state between calls.
class Tracker2d {
 public:
  explicit Tracker2d(const Tracking2dOptions& options);

  // Links `current` (f) into `previous` (f-1). `before_previous` (f-2) with
  // `previous_links` (f-1 into f-2) give velocities; either may be empty
  // (nullptr / {}) at the start. `next` (f+1) is the look-ahead, nullptr at
  // the end of the trial.
  Links2d Link(const FrameObservations* before_previous, const Links2d& previous_links,
               const FrameObservations& previous, const FrameObservations& current,
               const FrameObservations* next, Tracking2dStats* stats = nullptr) const;

  const Tracking2dOptions& options() const { return options_; }

 private:
  Tracking2dOptions options_;
};

}  // namespace skeltrack
