#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/tracking/track_controller.h"

namespace skeltrack {

// Options of the re-attachment of markers that tracking without a skeleton
// lost (issue 5 step 1: Herda et al. 3.1 let the user re-attach them; this
// does it where the data allows).
struct ReattachOptions {
  // A free point within this distance of the marker's predicted position is a
  // candidate, mm, (0, 500].
  double gate_mm = 20.0;
  // The next candidate (another point for the marker, or another lost marker
  // for the point) must be this many times farther, [1, 100].
  double ambiguity_ratio = 2.0;
  // Neighbours predicting a lost marker: at most this many of the labelled
  // markers nearest to it when it was last seen, [3, 40].
  int max_neighbours = 6;
  // ... within this distance of it then, mm, (0, 5000].
  double neighbour_radius_mm = 800.0;
  // The neighbours must have moved rigidly since (RMS of their Kabsch fit,
  // worst ones dropped down to 3), mm, (0, 100].
  double max_neighbour_rms_mm = 5.0;
  // Anchors kept per marker: its labelled surroundings every this many frames
  // it was seen (the newest is its last frame seen), [1, 10000] ...
  int anchor_spacing_frames = 50;
  // ... at most this many (the oldest dropped), [1, 1000]. A calibration
  // motion returns to rest between joints, so a marker lost while one joint
  // moves is predicted from an anchor taken before.
  int max_anchors = 24;
  // Returns "" when valid, else a readable message.
  std::string Check() const;
};

// What the re-attachment did, per label of the track run.
struct ReattachLog {
  std::vector<std::string> labels;
  std::vector<int> reattached_frames;       // frames where the label was re-attached
  std::vector<int> first_reattached_frame;  // -1 when never
};

// A track step (after IdentifyStep pass 2) that re-identifies a lost marker
// when a free point (or one reconstructed from free centroids near it)
// reappears at its predicted position. The prediction carries the marker's
// position when last seen along with the labelled markers around it then
// that are still labelled and moved rigidly since (Kabsch, Arun et al. 1987):
// the rigid-neighbourhood assumption of a calibration motion, where one
// joint moves at a time. An ambiguous candidate (a second point, or a second
// lost marker, within ambiguity_ratio x the distance) is left alone.
// Count: labels re-attached.
class ReattachStep : public TrackStep {
 public:
  ReattachStep(const ReattachOptions& options, std::shared_ptr<ReattachLog> log);
  std::string_view Name() const override { return "reattached"; }
  int Run(TrackContext& context) override;

 private:
  using Snapshot = std::vector<std::optional<Eigen::Vector3d>>;
  ReattachOptions options_;
  std::shared_ptr<ReattachLog> log_;
  // The lost `label` carried from `anchor` to `now` by its rigid neighbours;
  // `rms_mm` receives their fit RMS.
  std::optional<Eigen::Vector3d> PredictFromAnchor(
      const Snapshot& anchor, const std::vector<std::optional<Eigen::Vector3d>>& now,
      int label, double* rms_mm) const;
  // Per label: the labelled positions of frames it was seen in, oldest first.
  std::vector<std::vector<std::shared_ptr<const Snapshot>>> anchor_;
  std::vector<int> seen_since_anchor_;
};

// The baseline no-skeleton steps (MakeBaselineSteps) followed by a
// ReattachStep writing into `log`.
std::vector<std::unique_ptr<TrackStep>> MakeCalibrationTrackSteps(
    const ReattachOptions& options, std::shared_ptr<ReattachLog> log);

}  // namespace skeltrack
