#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/io/marker_trajectories.h"

namespace skeltrack {

// Mean and standard deviation of every inter-marker distance over the frames
// where both markers are valid: the rigidity measure of Herda et al. 3.2
// ("markers that move rigidly keep their mutual distances").
struct PairwiseDistances {
  Eigen::MatrixXd mean_mm;  // symmetric, NumMarkers x NumMarkers
  Eigen::MatrixXd std_mm;   // symmetric; +inf where the pair is never seen together
  // Robust range of the distance: its 97.5th minus its 2.5th percentile
  // (+inf where never seen together). A joint that moves in only part of the
  // motion still gives a large range, where the std stays small.
  Eigen::MatrixXd range_mm;
  Eigen::MatrixXi common_frames;  // frames in which both were valid
  int NumMarkers() const { return static_cast<int>(mean_mm.rows()); }
};

// Computes PairwiseDistances over every `frame_stride`-th frame.
PairwiseDistances ComputePairwiseDistances(const MarkerTrajectories& trajectories,
                                           int frame_stride = 1);

// Options of the rigid partition.
struct RigidClusterOptions {
  // Two sets are merged only if every inter-marker distance of the union has a
  // robust range (PairwiseDistances::range_mm) below this, mm, (0, 1000]. A
  // rigid pair shows only noise and skin motion (a few mm to ~15 mm); a pair
  // across a joint that moves shows tens of mm.
  double max_distance_range_mm = 20.0;
  // A pair seen together in fewer frames counts as not rigid, [1, 1e9].
  int min_common_frames = 10;
  // Returns "" when valid, else a readable message.
  std::string Check() const;
};

// A set of markers that moves (nearly) rigidly.
struct RigidCluster {
  std::vector<int> markers;  // indices into the trajectories' labels
  double rigidity_mm = 0.0;  // RMS over pairs of the distance std, mm (0 for one marker)
  double max_distance_std_mm = 0.0;  // worst pair, mm
};

// Partitions the markers into rigid sets by complete-linkage agglomerative
// clustering on the robust distance ranges (the paper's marker-set
// partition, Herda et al. 3.2). `seed_group[m]` (same size as the markers, or
// empty) restricts clusters to markers of one group (e.g. one segment of the
// marker set); -1 leaves a marker free to join only other ungrouped markers.
// Clusters come out largest first.
std::vector<RigidCluster> FindRigidClusters(const PairwiseDistances& distances,
                                            const RigidClusterOptions& options,
                                            const std::vector<int>& seed_group = {});

// The rigidity (RMS and max distance std) of an arbitrary set of markers.
RigidCluster MeasureRigidity(const PairwiseDistances& distances,
                             const std::vector<int>& markers);

}  // namespace skeltrack
