#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry/camera.h"
#include "core/reconstruction/epipolar_index.h"
#include "core/reconstruction/floor.h"
#include "core/reconstruction/frame_observations.h"
#include "core/reconstruction/reconstructed_point.h"
#include "core/util/option_registry.h"

namespace skeltrack {

// Thresholds of 3-D reconstruction from 2-D centroids (Herda et al. 2.2).
struct ReconstructionOptions {
  // Half-width of the epipolar band: a centroid of camera b farther than this
  // from the epipolar line of a centroid of camera a is not a match. px, > 0.
  double epipolar_band_px = 2.0;
  // A point re-projected into a further camera collects the nearest free
  // centroid within this distance. px, > 0.
  double reprojection_tolerance_px = 2.0;
  // Largest accepted mean reprojection residual of a 3-D point. px, > 0.
  double max_residual_px = 1.5;
  // Two points closer than this are the same marker found twice and merge
  // (marker centres are at least a diameter, ~14 mm, apart). mm.
  double merge_distance_mm = 8.0;
  // A triangulated point must lie at least this far in front of every camera
  // that sees it. mm.
  double min_depth_mm = 100.0;
  // A two-camera point one of whose centroids lies within this of the image
  // of a point of three or more cameras that does not use that camera is a
  // false match (DropForeignPairs). px, 0 = off.
  double foreign_pair_px = 2.0;
  // Once a shiny floor is found (FloorLearner: markers' mirror images below
  // it), a point lower than this below it is a mirror image, not a marker (a
  // marker's centre is at least its radius above the floor). mm, 0 = no
  // floor test.
  double floor_margin_mm = 10.0;
  // The pixel tolerances above are for cameras of this focal length or
  // longer (1.3 MP sensors over a few metres: 700-900 px). A camera with a
  // shorter one (a 640 x 480 sensor: ~400 px) sees the same spacing of
  // markers in fewer pixels, and its tolerances shrink in proportion, to
  // half at most (the centroid noise is no smaller): a CMU 85_02 capture on
  // 7 VGA cameras 94.5 -> 98.7 % (tests/bench/RESULTS.md). px, 0 = off.
  double tolerance_focal_px = 650.0;

  // Readable message naming the first bad field, or "" when valid.
  std::string Check() const;
  // The fields, for the CLI and the option panels.
  static const OptionRegistry<ReconstructionOptions>& Registry();
};

// What one stereo-matching pass did (for report.json and the benchmark).
struct StereoStats {
  int pair_queries = 0;     // centroids of a tested against an epipolar index
  int band_candidates = 0;  // (a, b) centroid pairs found inside a band
  int immediate = 0;        // points from a non-ambiguous match
  int resolved = 0;         // points from the ambiguity resolution
  int dropped = 0;          // candidates lost to a better one
  int merged = 0;           // duplicates merged
};

// Triangulation, stereo matching, re-projection and the prediction-driven
// shortcuts of reconstruction, over a fixed rig. Plain object, no state per
// frame: every call takes the frame's observations and centroid owners.
class Reconstructor {
 public:
  Reconstructor(std::vector<Camera> cameras, const ReconstructionOptions& options);

  const std::vector<Camera>& cameras() const { return cameras_; }
  const ReconstructionOptions& options() const { return options_; }
  int NumCameras() const { return static_cast<int>(cameras_.size()); }
  const Camera& camera(int c) const { return cameras_[c]; }

  // N-view linear triangulation of the given centroids (>= 2, one per camera)
  // in normalised coordinates, reweighted by depth so that it minimises
  // image-plane error (HZ 12.2); residual = mean distorted-pixel reprojection
  // error. nullopt when the point is not in front of every camera.
  std::optional<ReconstructedPoint> Triangulate(const FrameObservations& obs,
                                                const CentroidList& refs) const;

  // Triangulates `refs`, drops the worst camera while the residual exceeds the
  // limit (never below two), swaps a camera's centroid for a free one nearer
  // the re-projection, then re-projects into every other camera and
  // takes the nearest free centroid within the tolerance (Herda 2.2: "the
  // point is re-projected to collect its further 2-D centroids").
  std::optional<ReconstructedPoint> BuildPoint(const FrameObservations& obs,
                                               CentroidList refs,
                                               const CentroidOwners& owners) const;

  // Reconstruction from a 3-D prediction (used by tracking and its f+2
  // look-ahead): projects `predicted_in_world_mm` into every camera, takes the
  // nearest free centroid within the image of `radius_mm`, and builds a point
  // from them. nullopt when fewer than two cameras have a centroid there or
  // the point lands farther than radius_mm from the prediction.
  std::optional<ReconstructedPoint> ReconstructNear(
      const FrameObservations& obs, const Eigen::Vector3d& predicted_in_world_mm,
      double radius_mm, const CentroidOwners& owners) const;

  // Pairwise stereo matching over all camera pairs on the free centroids,
  // bucketed along epipolar lines (EpipolarIndex). Trinocular pass
  // (binocular = false): a match must re-project onto >= 1 more camera.
  // Binocular pass: matches of two cameras are accepted too, marked
  // kBinocular. A non-ambiguous match is accepted at once; ambiguous ones are
  // ranked by camera count then residual and accepted greedily, each centroid
  // used once. New points are appended to `points` and own their centroids
  // in `owners` (hot-loop buffers, hence pointers).
  StereoStats MatchStereo(const FrameObservations& obs, bool binocular,
                          std::vector<ReconstructedPoint>* points,
                          CentroidOwners* owners) const;

  // Merges points closer than merge_distance_mm (the same marker found by
  // several pairs): union of their centroids, one per camera, re-triangulated,
  // and rewrites `owners`. Returns the old-to-new index map (every old index
  // maps to the point it ended in); `merged_count` gets the number merged away.
  std::vector<int> MergeDuplicates(const FrameObservations& obs,
                                   std::vector<ReconstructedPoint>* points,
                                   CentroidOwners* owners, int* merged_count) const;

  // Removes the two-camera points one of whose centroids is another
  // marker's image: a point of three or more cameras that does not use that
  // camera re-projects within foreign_pair_px of it (a marker's blob on the
  // epipolar line of another marker's; the pair is not the marker the
  // cameras see). Their centroids are freed in `owners` (the marker's own
  // image then remains for monocular reconstruction); `old_to_new` gets -1
  // for a removed point and the new index of every other. Returns the count
  // removed; no-op when foreign_pair_px is 0.
  int DropForeignPairs(const FrameObservations& obs,
                       std::vector<ReconstructedPoint>* points, CentroidOwners* owners,
                       std::vector<int>* old_to_new) const;

  // Appends a point and marks its centroids as owned by it; returns its index.
  static int AddPoint(ReconstructedPoint point, std::vector<ReconstructedPoint>* points,
                      CentroidOwners* owners);

  // Focal length of a camera (mean of fx, fy), px.
  double FocalPx(int camera) const { return focal_px_[camera]; }
  // Points lower than floor_margin_mm below `floor` are not reconstructed
  // (nullopt: no floor test).
  void SetFloor(std::optional<FloorPlane> floor) { floor_ = floor; }
  const std::optional<FloorPlane>& floor() const { return floor_; }
  // The factor, in (0.5, 1], of a camera's pixel tolerances
  // (tolerance_focal_px).
  double ToleranceScale(int camera) const { return tolerance_scale_[camera]; }
  // The largest accepted mean residual of a point made of these centroids:
  // max_residual_px scaled by its cameras' mean ToleranceScale.
  double ResidualLimitPx(const CentroidList& refs) const;

 private:
  // The nearest free centroid of every camera not yet in `point`: when any is
  // found, `extended` gets the point's centroids plus them (sorted by camera)
  // and true is returned; otherwise `extended` is left alone.
  bool CollectFurther(const FrameObservations& obs, const CentroidOwners& owners,
                      const ReconstructedPoint& point, CentroidList* extended) const;
  // In each camera of the point, takes the free centroid nearest its
  // re-projection when nearer than the one it has (undoes a 2-D link swap
  // where two marker images cross), then re-triangulates.
  std::optional<ReconstructedPoint> SwapToNearest(const FrameObservations& obs,
                                                  const CentroidOwners& owners,
                                                  ReconstructedPoint point) const;
  // Triangulate, plus the largest single-camera residual (px, divided by its
  // camera's ToleranceScale) and its index in the sorted centroids (either
  // pointer may be null).
  std::optional<ReconstructedPoint> TriangulateWithWorst(const FrameObservations& obs,
                                                         const CentroidList& refs,
                                                         double* worst_px,
                                                         size_t* worst_index) const;
  // Triangulates `refs` and drops the worst camera until the mean residual is
  // within max_residual_px and every camera within reprojection_tolerance_px,
  // or two remain; nullopt when the residual is still above the limit.
  std::optional<ReconstructedPoint> TriangulatePruned(const FrameObservations& obs,
                                                      CentroidList refs) const;

  std::vector<Camera> cameras_;
  ReconstructionOptions options_;
  std::vector<double> focal_px_;
  std::vector<double> tolerance_scale_;
  std::optional<FloorPlane> floor_;
  std::vector<CameraPairGeometry> pairs_;  // a < b
};

// Removes the points flagged in `remove` (one entry per point), frees their
// centroids in `owners` and renumbers the others' there; `old_to_new` gets
// -1 for a removed point and the new index of every other. Returns the count
// removed.
int RemovePoints(const std::vector<uint8_t>& remove,
                 std::vector<ReconstructedPoint>* points, CentroidOwners* owners,
                 std::vector<int>* old_to_new);

}  // namespace skeltrack
