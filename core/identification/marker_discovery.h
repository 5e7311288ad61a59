#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/identification/body_state.h"
#include "core/identification/label_state.h"
#include "core/reconstruction/reconstructed_point.h"
#include "core/util/option_registry.h"

namespace skeltrack {

// Thresholds of MarkerDiscovery.
struct DiscoveryOptions {
  bool enabled = true;
  // A candidate is taken after this many frames in a row, >= 2.
  int min_frames = 20;
  // ... with its distance to the joint spreading by at most this. mm, > 0.
  double max_distance_spread_mm = 4.0;
  // ... while the joint moved at least this far (a still joint makes any
  // static reflection keep its distance). mm, >= 0.
  double min_joint_travel_mm = 100.0;
  // Points farther than this from the joint are no candidates. mm, > 0.
  double max_reach_mm = 250.0;
  // A candidate continues onto the point nearest its constant-velocity
  // prediction within this. mm, > 0.
  double track_gate_mm = 25.0;
  // A candidate point keeps at least this distance from every other label
  // (found or placed) in every frame of its run. mm, >= 0.
  double min_separation_mm = 20.0;
  // Points of at least this many cameras only, >= 2.
  int min_cameras = 3;

  // "" when valid, else a readable message naming the first bad field.
  std::string Check() const;
  // The numeric fields, for the CLI and the option panels.
  static const OptionRegistry<DiscoveryOptions>& Registry();
};

// Beyond the paper (its first frame labels every marker): finds a marker that
// no seed labelled and calibration never measured (hidden in both first
// frames), so that the marker model has no sphere for it. Its marker set
// still names its joint; an anonymous point of three or more cameras that
// keeps its distance to that joint while the joint moves, for min_frames
// frames in a row, away from every other label, while every measured marker
// of that joint is found on another point, is that marker. The distance it
// kept becomes its sphere (MarkerAttachment::distance_to_joint_mm). Plain
// data, per run.
class MarkerDiscovery {
 public:
  // A frame of a candidate's run: its point there.
  struct Sighting {
    int frame = -1;
    Eigen::Vector3d position_in_world_mm = Eigen::Vector3d::Zero();
    CentroidList centroids;
    double residual_px = 0.0;
  };
  // A label found: the point it takes, the sphere it kept, and the frames of
  // its run before this one (oldest first, at most kMaxEarlier): the same
  // marker, for the caller to label after the fact.
  struct Found {
    int label = -1;
    int point = -1;
    double distance_mm = 0.0;
    double spread_mm = 0.0;
    std::vector<Sighting> earlier;
  };
  static constexpr int kMaxEarlier = 200;

  // `joint_of_label[l]`: the joint label l is attached to by the marker set
  // for a label to discover, -1 for every other.
  MarkerDiscovery(std::vector<int> joint_of_label, const DiscoveryOptions& options);

  // True while some label is still to be discovered.
  bool Active() const;
  // One frame (`frame`, increasing): the points, which label holds each (-1
  // anonymous), the labels (found or placed) and the body fitted to them
  // (joints). Returns the labels discovered in this frame (at most one per
  // point); they are no longer looked for.
  std::vector<Found> Update(int frame, const std::vector<ReconstructedPoint>& points,
                            const std::vector<int>& label_of_point,
                            const std::vector<LabelEstimate>& labels,
                            const BodyState& body);

 private:
  // A run of one anonymous point through consecutive frames.
  struct Run {
    Eigen::Vector3d last_in_world_mm = Eigen::Vector3d::Zero();
    Eigen::Vector3d velocity_mm = Eigen::Vector3d::Zero();  // per frame
    Eigen::Vector3d joint_start_in_world_mm = Eigen::Vector3d::Zero();
    double joint_travel_mm = 0.0;  // farthest the joint got from its start
    int frames = 0;
    double mean_mm = 0.0;             // distance to the joint
    double m2_mm2 = 0.0;              // Welford's sum of squared deviations
    int point = -1;                   // this frame's point
    std::vector<Sighting> sightings;  // the last kMaxEarlier + 1 frames
  };

  std::vector<int> joint_of_label_;
  DiscoveryOptions options_;
  std::vector<std::vector<Run>> runs_;  // per label
};

}  // namespace skeltrack
