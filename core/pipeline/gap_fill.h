#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/geometry/camera.h"
#include "core/io/capture.h"
#include "core/io/track_result.h"
#include "core/reconstruction/floor.h"
#include "core/util/option_registry.h"

namespace skeltrack {

// Options of filling, once the whole trial is tracked, the frames where a
// label was placed by the model (source `predicted`) from the frames on
// either side where it was measured.
struct GapFillOptions {
  // Fill the placed runs. Switchable.
  bool enabled = true;
  // A run of at most this many placed frames with a measured frame on each
  // side is interpolated linearly between them: over a few frames a marker
  // moves nearly straight, and the two measurements are nearer the truth
  // than the fitted skeleton's placement (the 19 tuning captures: 48 % of
  // such frames within 15 mm placed, 77 % interpolated). frames, >= 0.
  int max_interpolated_frames = 5;
  // A longer run measured on both sides, of at most this many frames, is
  // filled the way motion-capture editors' rigid-body fill does when three or
  // more other labels are measured in every frame from side to side and kept
  // their distance to this one at both sides (within rigid_tolerance_mm): the
  // rigid motion of those donors from each side to a frame carries that
  // side's measured position, blended across the run. Over longer runs the
  // donors' motion is no longer the marker's (the 32 suite captures: 100,
  // 200 and no limit 98.819 / 98.835 / 98.835 % on the 19, 98.860 / 98.873 /
  // 98.865 % on the 13). 0: off. frames, >= 0.
  int rigid_max_frames = 200;
  // A donor's distance to the label at the two sides may differ by this
  // much (plus a tenth of the distance: near donors first). mm, > 0.
  double rigid_tolerance_mm = 60.0;
  // A longer run keeps the placement's motion, corrected so that it meets
  // the measured frames: the gap between where the measured side continues
  // to (its position plus its last velocity) and the placement's first (and
  // last) frame, blended linearly across the run, one side's alone where the
  // other has no measurement. Such a gap larger than this is not trusted
  // (the measured frame or the placement went wrong): that side corrects
  // nothing. mm, > 0.
  double max_correction_mm = 200.0;
  // A filled position nearer than this to another label's point in its
  // frame (where the placement was not) stays placed: two markers are
  // seldom that close, and such a fill is on the other's marker (CMU 135_02,
  // 6 cameras rig 7: LWRB's fill on LFIN's point). mm, >= 0.
  double min_separation_mm = 25.0;
  // Once filled, a placed frame whose position a free centroid's camera
  // ray passes within this distance of (uniquely: the next such ray of that
  // camera lies further by ray_snap_ambiguity) moves onto that ray, the
  // depth along it kept: the image holds the marker across the ray, the
  // fill along it. The tracker's own ray placement (InventoryOptions) tries
  // this frame by frame with the unfilled placement, which is further off.
  // 0: off. mm, >= 0.
  double ray_snap_gate_mm = 25.0;
  // A ray is taken only when no other ray of its camera, and no other
  // label's point, lies within the larger of this and 0.75 times its
  // distance beyond it. mm, >= 0.
  double ray_snap_ambiguity_mm = 8.0;
  // Rounds of fill then snap (FillPlacedRuns): each fill meets the frames
  // the round before snapped, each snap starts from a nearer fill. The 32
  // suite captures gain 0.03 % with the second round; a third labels ghosts.
  // >= 1.
  int rounds = 2;
  // "" when valid, else a readable message naming the field.
  std::string Check() const;
  // The fields, for the CLI and the option panels.
  static const OptionRegistry<GapFillOptions>& Registry();
};

// What a fill changed.
struct GapFillStats {
  int64_t runs_interpolated = 0;
  int64_t runs_corrected = 0;
  int64_t runs_rigid = 0;  // filled by their donors' rigid motion
  int64_t frames_filled = 0;
  int64_t frames_kept_apart = 0;  // left placed by min_separation_mm
  int64_t frames_snapped = 0;     // moved onto a free centroid's ray
  int64_t runs_refilled = 0;      // filled again between snapped frames
};

// The rotation of `label`'s segment in `frame` (segment to world) when the
// fitted skeleton gives it, else false: a run's correction then turns with
// the segment (a hand turning over during its gap).
using SegmentRotationFn =
    std::function<bool(int frame, int label, Eigen::Matrix3d* rotation)>;

// Beyond the paper (Herda et al. track forward, frame by frame, and place a
// lost marker by the fitted skeleton): the offline fill of model-placed
// runs, the way motion-capture editors fill gaps: interpolated when short,
// by the rigid motion of donor labels measured through the run where there
// are such, else with the model's placement giving the motion (corrected
// to meet the measured sides). A run is the frames of one label with source
// kPredicted; its measured sides are the frames next to it with any other
// source than kPredicted and kMissing. Positions change, sources and flags
// do not (the frames stay placed, for review); `filled`, when given (one per
// result point), marks the points filled. Without `segment_rotation`, the
// correction is in world coordinates.
GapFillStats FillPlacedGaps(const GapFillOptions& options, TrackResult* result,
                            const SegmentRotationFn& segment_rotation = {},
                            std::vector<uint8_t>* filled = nullptr);

// After the fill: every placed frame (source kPredicted) that a free
// centroid's ray passes near (ray_snap_gate_mm) moves onto it, the depth
// along the ray kept, and becomes kMonocular with that camera and centroid.
// A centroid is free when no label's point in the result used it. `frames`
// are the capture's centroids (frames[f][c]), `cameras` in the result's
// camera order; `snapped`, when given (one per result point), marks the
// points moved. Returns the frames moved.
// With `floor` (may be null), from frame `floor_from` on no frame moves to a
// point lower than 3 mm above it (a mirror image's ray).
int64_t SnapPlacedToRays(const GapFillOptions& options,
                         const std::vector<Camera>& cameras,
                         const std::vector<std::vector<CameraCentroids>>& frames,
                         TrackResult* result, std::vector<uint8_t>* snapped = nullptr,
                         const FloorPlane* floor = nullptr, int floor_from = 0);

// The whole offline pass SkeletonTracker runs: `rounds` times
// FillPlacedGaps, then SnapPlacedToRays on the filled positions; each later
// fill meets the frames snapped before (their filled positions taken as the
// placement). `filled` and `snapped` as above, each optional; the stats'
// frame counts count each point once, the run counts are the first fill's.
GapFillStats FillPlacedRuns(const GapFillOptions& options,
                            const std::vector<Camera>& cameras,
                            const std::vector<std::vector<CameraCentroids>>& frames,
                            TrackResult* result,
                            const SegmentRotationFn& segment_rotation = {},
                            std::vector<uint8_t>* filled = nullptr,
                            std::vector<uint8_t>* snapped = nullptr,
                            const FloorPlane* floor = nullptr, int floor_from = 0);

}  // namespace skeltrack
