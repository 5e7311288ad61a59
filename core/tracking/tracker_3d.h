#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/reconstruction/reconstructed_point.h"
#include "core/tracking/motion_model.h"
#include "core/util/option_registry.h"

namespace skeltrack {

// Thresholds of 3-D tracking and identification (Herda et al. 2.3 and 2.4
// step 2; four-frame window of Malik, Dracos & Papantoniou). Motion is per
// frame: velocities in mm/frame, accelerations in mm/frame^2.
struct Tracking3dOptions {
  // Neighbourhood adapted to each marker's own recent speed and acceleration
  // (beyond the paper, its section 4.3.1); false: the fixed search radius.
  bool adaptive_neighbourhood = true;
  // Fixed neighbourhood radius around the prediction segment. mm, > 0.
  double search_radius_mm = 25.0;
  // Adaptive: radius = min + acceleration_factor * (largest recent |a|) +
  // speed_factor * |v|, clamped to [min, max]. mm.
  double min_radius_mm = 10.0;
  double max_radius_mm = 60.0;
  double acceleration_factor = 3.0;  // unitless, >= 0
  double speed_factor = 0.1;         // unitless, >= 0
  // Predict with the marker's last acceleration too (x + v + a; beyond the
  // paper's constant velocity, for kicks and punches); the segment still
  // starts at zero displacement. false: x + v as Malik et al.
  bool acceleration_prediction = true;
  // Frames of history the adaptive radius looks at. >= 3.
  int history_frames = 8;
  // Radius when a marker has no link into f-1 (correlated or default case). mm.
  double default_radius_mm = 40.0;
  // Linked markers within this distance lend their motion to an unlinked one
  // (Malik's correlation neighbourhood). mm, >= 0.
  double correlation_radius_mm = 300.0;
  // A point wanted by a marker that is left without one goes to no one
  // unless its owner's cost is below this fraction of the other's: when it is
  // unclear which marker a point is, the baseline loses a marker rather than
  // swap two. (0, 1]; 1 disables.
  double ambiguity_ratio = 0.5;
  // Second identification pass: neighbourhood expanded by this factor. >= 1.
  double second_pass_factor = 2.0;
  // A marker unseen for more than this many consecutive frames is lost for
  // good (the no-skeleton baseline); shorter gaps are bridged by prediction
  // with a neighbourhood that grows with the gap up to max_radius_mm. frames, >= 0.
  int max_gap_frames = 3;

  // Readable message naming the first bad field, or "" when valid.
  std::string Check() const;
  // The fields, for the CLI and the option panels.
  static const OptionRegistry<Tracking3dOptions>& Registry();
};

// Look-ahead into f+1 for the ambiguity resolution: a point reconstructed
// near `predicted_mm` within `radius_mm` in the next frame, or nullopt.
using LookAhead3d = std::function<std::optional<Eigen::Vector3d>(
    const Eigen::Vector3d& predicted_mm, double radius_mm)>;

// What one identification pass did.
struct IdentifyStats {
  int assigned = 0;         // markers given a point
  int from_hint = 0;        // ... a point built for them from 2-D links / prediction
  int unique = 0;           // ... the only candidate both ways
  int ambiguous = 0;        // ... decided by the look-ahead smoothness (assignment)
  int withheld = 0;         // assignments dropped as unclear (ambiguity_ratio)
  int lookahead_calls = 0;  // f+1 reconstructions tried
};

// The 3-D tracks of the labelled markers and identification by tracking:
// per marker a short history of positions; the prediction segment and its
// neighbourhood (three cases of Malik et al.); candidates in the
// neighbourhood, several resolved by extending into f+1 and choosing the
// smallest acceleration; each point given to at most one marker.
class Tracker3d {
 public:
  Tracker3d(int num_markers, const Tracking3dOptions& options);

  const Tracking3dOptions& options() const { return options_; }
  int NumMarkers() const { return static_cast<int>(histories_.size()); }

  // Records a marker's position in a frame (frames ascending per marker).
  void Record(int marker, int frame, const Eigen::Vector3d& position_mm);
  // After frame `frame`: markers not seen for more than max_gap_frames become
  // lost for good; returns the markers lost in this frame.
  std::vector<int> EndFrame(int frame);
  // Started (seen once) and not lost.
  bool Active(int marker) const;
  bool Lost(int marker) const { return histories_[marker].lost; }
  // Last frame with a position, or -1.
  int LastFrame(int marker) const;
  // Last recorded position (only when LastFrame >= 0).
  const Eigen::Vector3d& LastPosition(int marker) const;

  // The prediction segment of an active marker for `frame` (Malik et al.'s
  // three cases; the radius adapts unless disabled; a gap widens it).
  PredictionSegment3d Predict(int marker, int frame,
                              PredictionCase* which = nullptr) const;

  // One identification pass in `frame`: every active marker without a point
  // (point_of_label[m] < 0) takes the best free point (label_of_point[p] < 0)
  // within radius_factor x its neighbourhood. hint_label[p] names a marker a
  // point was built for from its 2-D links or prediction (-1: none): such a
  // point in the neighbourhood wins. Markers and points with several
  // candidates are scored by their f+1 extension (Malik et al.) and assigned
  // jointly per conflict group by minimum total cost (a greedy choice would
  // swap markers that share a prediction error, e.g. on one foot). `lookahead`
  // may be empty (last frame).
  IdentifyStats Identify(int frame, const std::vector<ReconstructedPoint>& points,
                         const std::vector<int>& hint_label, double radius_factor,
                         const LookAhead3d& lookahead, std::vector<int>* point_of_label,
                         std::vector<int>* label_of_point) const;

 private:
  struct History {
    std::vector<std::pair<int, Eigen::Vector3d>> recent;  // (frame, position), ascending
    bool lost = false;
  };
  // Velocity (mm/frame) when the last two records are consecutive frames.
  std::optional<Eigen::Vector3d> LinkedVelocity(int marker) const;
  // Acceleration (mm/frame^2) when the last three records are consecutive.
  std::optional<Eigen::Vector3d> LinkedAcceleration(int marker) const;
  double AdaptiveRadius(int marker, const Eigen::Vector3d& velocity) const;

  Tracking3dOptions options_;
  std::vector<History> histories_;
};

}  // namespace skeltrack
