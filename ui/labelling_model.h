#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/io/capture.h"
#include "core/io/markerset.h"
#include "core/reconstruction/reconstructed_point.h"
#include "core/reconstruction/reconstructor.h"

namespace skeltrack::ui {

// The reconstructed 3-D points of one frame, as the first-frame labelling
// dialog shows them (Herda et al. 2.2 via core's Reconstructor).
struct FramePoints {
  int frame = 0;
  std::vector<ReconstructedPoint> points;
};

// Trinocular matching, then binocular for what is left, then duplicate
// merging, on frame `frame` of a capture: the engine's reconstruction steps,
// called as the track loop calls them. Runs on a worker thread.
FramePoints ReconstructFramePoints(const Capture& capture, int frame,
                                   const ReconstructionOptions& options = {});

// Label assignment of the first-frame labelling dialog: each reconstructed
// point gets at most one label of the marker set and each label at most one
// point. After an assignment the current label advances to the next
// unlabelled one, in marker-set order, as Nexus and Motive do. Plain data
// (no Qt): the dialog and its test drive it.
class LabellingModel {
 public:
  LabellingModel(FramePoints points, MarkerSet marker_set);

  int NumPoints() const { return static_cast<int>(points_.points.size()); }
  int NumLabels() const { return marker_set_.NumMarkers(); }
  const FramePoints& points() const { return points_; }
  const MarkerSet& marker_set() const { return marker_set_; }
  int current_label() const { return current_label_; }
  void SetCurrentLabel(int label);

  // Gives the current label to `point` (taking it from any point that had it,
  // and freeing the point's previous label), then advances. Returns false
  // (nothing changes) when there is no current label or the point is rejected.
  bool AssignCurrent(int point);
  // Gives `label` to `point` without advancing.
  bool Assign(int label, int point);
  void ClearLabel(int label);
  // Skips the current label (it stays unlabelled), to the next unlabelled one.
  void Skip();
  int LabelOfPoint(int point) const { return label_of_point_[point]; }
  int PointOfLabel(int label) const { return point_of_label_[label]; }
  // The first unlabelled label after `label` (cyclic), or -1 when every label
  // has a point.
  int NextUnlabelled(int label) const;
  int NumAssigned() const;

  // A point the binocular confirmation rejected takes no label (its label,
  // if any, is freed); a point moved to another candidate gets the new one.
  void RejectPoint(int point);
  bool Rejected(int point) const { return rejected_[point]; }
  void ReplacePoint(int point, const ReconstructedPoint& replacement);

  // Building the marker set in the dialog. Labels must be unique and
  // non-empty; returns false otherwise.
  bool AddMarker(const MarkerDefinition& marker);
  void RemoveMarker(int label);
  // Replaces the marker set, keeping assignments of labels it still has.
  void SetMarkerSet(MarkerSet marker_set);

  // The seed.csv rows: every assigned label at its point's position.
  std::vector<SeedMarker> Seed() const;

 private:
  FramePoints points_;
  MarkerSet marker_set_;
  std::vector<int> label_of_point_;
  std::vector<int> point_of_label_;
  std::vector<bool> rejected_;
  int current_label_ = 0;
};

}  // namespace skeltrack::ui
