#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/identification/body_state.h"
#include "core/io/track_result.h"
#include "core/reconstruction/reconstructed_point.h"

namespace skeltrack {

// Why a label's position in a frame is doubtful (the review queue; Herda et
// al. 2.4: binocular only, rigidity failure, prediction, binding). Bits.
enum LabelFlag : uint32_t {
  kFlagNone = 0,
  kFlagBinocularOnly = 1u << 0,    // seen by two cameras only
  kFlagRigidityFailure = 1u << 1,  // a closest-limb candidate failed the rigidity test
  kFlagPredicted = 1u << 2,        // no camera data: predicted or placed by the model
  kFlagBound = 1u << 3,            // pulled back onto its joint sphere
  kFlagEnvelope = 1u << 4,         // the point tracking gave was off the body: dropped
  kFlagFitRejected = 1u << 5,      // the fitted skeleton disagreed with the tracked point
  kFlagDiscovered = 1u << 6,  // found by MarkerDiscovery: no seed, no calibrated sphere
  kFlagGapFilled = 1u << 7,   // placed, then filled from its measured frames (GapFill)
  kFlagRaySnapped = 1u << 8,  // placed, then moved onto a free centroid's ray (GapFill)
};
// "binocular_only;rigidity_failure;..." for report.json and markers.csv.
std::string FlagsToString(uint32_t flags);

// One label in the frame the inventory works on.
struct LabelEstimate {
  bool found = false;
  Eigen::Vector3d position_in_world_mm = Eigen::Vector3d::Zero();
  MarkerSource source = MarkerSource::kMissing;
  int point = -1;  // index into the frame's reconstructed points, -1 when none
  double residual_px = std::numeric_limits<double>::quiet_NaN();
  CentroidList centroids;  // the centroids that made it
  uint32_t flags = kFlagNone;
  // Placed on cameras' rays near where the skeleton placed it
  // (MarkerInventory::PlaceOnRays: with one ray, measured across it, its
  // depth the skeleton's): it does not teach the label's local position
  // (LabelHistory), which would otherwise drift along the ray.
  bool placed_on_rays = false;

  // Marks the label found from a reconstructed point.
  void SetFromPoint(const ReconstructedPoint& p, int point_index, MarkerSource from);
  // Marks the label missing (keeps flags).
  void Clear();
};

// Per label, the positions of the last three frames (Herda et al. 2.4 step 6:
// f-3, f-2, f-1), the joint it is attached to in each, and how many frames
// since a camera last saw it.
class LabelHistory {
 public:
  static constexpr int kDepth = 3;

  explicit LabelHistory(int num_labels = 0);

  // Appends a finished frame: every label's estimate and its joint position
  // at that frame (NaN-free; pass the estimate's own position when unknown).
  void Push(const std::vector<LabelEstimate>& labels,
            const std::vector<Eigen::Vector3d>& joint_in_world_mm);
  // Same, with the posture of that frame: joints from its anchors (the
  // estimate's own position for labels without one), and every label a
  // camera saw remembered in its segment's frame (LastLocal).
  void Push(const std::vector<LabelEstimate>& labels, const BodyState& body);

  int NumLabels() const { return static_cast<int>(entries_.size()); }
  // Consecutive past frames (up to 3) with a position, observed or predicted.
  int Depth(int label) const { return entries_[label].depth; }
  // Position `age` frames back (1 = f-1), age <= Depth(label).
  const Eigen::Vector3d& Position(int label, int age) const;
  // Joint position `age` frames back.
  const Eigen::Vector3d& Joint(int label, int age) const;
  // Frames since a camera last saw the label (0: seen in f-1). Large when never.
  int GapFrames(int label) const { return entries_[label].gap_frames; }
  // Whether the label was found (not predicted) in f-1.
  bool SeenLastFrame(int label) const { return entries_[label].gap_frames == 0; }
  // True when the last `frames` positions (<= Depth) were all measured by
  // stereo (trinocular, binocular, tracked or closest limb), not placed.
  bool Measured(int label, int frames) const;
  // True once the label was measured by stereo in any frame pushed so far.
  bool EverMeasured(int label) const { return entries_[label].ever_measured; }
  // The label's position in its segment's frame the last time a camera saw
  // it (Push with a BodyState), or nullopt.
  std::optional<Eigen::Vector3d> LastLocal(int label) const;

  // Kinematic prediction for this frame: constant acceleration from three
  // frames, constant velocity from two, the last position from one;
  // nullopt when the label has no past position.
  std::optional<Eigen::Vector3d> Predict(int label) const;

 private:
  struct Entry {
    std::array<Eigen::Vector3d, kDepth> position{};  // [0] = f-1
    std::array<Eigen::Vector3d, kDepth> joint{};
    std::array<bool, kDepth> measured{};
    bool ever_measured = false;
    bool has_local = false;
    Eigen::Vector3d local_in_segment_mm = Eigen::Vector3d::Zero();
    int depth = 0;
    int gap_frames = 1 << 20;
  };
  std::vector<Entry> entries_;
};

}  // namespace skeltrack
