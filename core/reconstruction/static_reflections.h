#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/reconstruction/frame_observations.h"
#include "core/reconstruction/reconstructed_point.h"
#include "core/util/option_registry.h"

namespace skeltrack {

// Thresholds of the static-reflection mask.
struct StaticReflectionOptions {
  // Learn the mask and keep its centroids out of two-camera points and
  // single-camera rays. Switchable.
  bool enabled = true;
  // A centroid within this distance of a spot's mean position sits on the
  // spot. Above the centroid noise (0.1-0.4 px), below a marker's motion
  // between frames. px, > 0.
  double radius_px = 1.5;
  // A spot becomes a static reflection once centroids sat on it in this many
  // frames... frames, >= 2.
  int min_frames = 60;
  // ... and labels explained it in at most this share of the frames tested
  // (its image was a label's point's, or a label without an image in that
  // camera lay within the explain radius of its ray): a marker standing
  // still keeps its label there; a marker passing slowly over a reflection
  // explains it for a while (CMU 135_02, 8 cameras rig 3: RFRM on cam_4's
  // reflection in 37 of its first 340 frames). [0, 1].
  double max_explained_share = 0.3;
  // A label without an image in the spot's camera whose position projects
  // this close to the spot's centroid explains it: a label on images of
  // other cameras, px, >= 0; ...
  double explain_radius_px = 10.0;
  // ... one placed without an image (some tens of mm off). px, >= 0.
  double explain_radius_placed_px = 30.0;
  // A spot no centroid sat on for this many frames is forgotten (a
  // reflection the body hides that long is learned again). frames, >= 1.
  int forget_after_frames = 30;
  // A placed marker acquiring a free image near its projection
  // (InventoryOptions::ray_acquire_px) leaves those on a spot centroids sat
  // on in min_frames frames, reflection or not (CMU 135_02 8 cameras rig 3:
  // LWRA, placed 40 mm off, on cam_4's reflection that RFRM's passes had
  // cleared). Switchable.
  bool hold_spots_from_acquisition = true;

  // Readable message naming the first bad field, or "" when valid.
  std::string Check() const;
  // The fields, for the CLI and the option panels.
  static const OptionRegistry<StaticReflectionOptions>& Registry();
};

// Beyond the paper (its inventory says that ghosts and static reflections
// never receive a label, not how): learns, per camera, the image spots where
// a centroid stays put frame after frame and that no label explains (the
// caller says which labels did: SkeletonTracker's StaticReflectionStep), the
// images of reflective spots fixed in the room. A three-camera point with
// such an image is still a point (a marker standing on the spot); a point of
// two cameras, or one camera's ray, made with it is a false match: a marker's
// image paired with the reflection's (HDM05 mm, 6 cameras rig 11: LFRM on a
// reflection cam_0 saw at the same pixel for the whole take).
// Commercial systems mask such spots from a recording of the empty volume;
// this learns them from the capture itself, frame by frame.
class StaticReflections {
 public:
  explicit StaticReflections(const StaticReflectionOptions& options);

  // The centroids of `camera`, in the frame last given to Update, that sit on
  // a spot centroids sat on in at least `min_frames` frames (the spots worth
  // explaining).
  void SpotImages(int camera, int min_frames, std::vector<int>* indices) const;
  // Whether centroid `index` of `camera` (in the frame last given to Update)
  // sits on a reflection whose verdict is settled: hundreds of frames, and
  // labels explained it in under half the share that would clear it. Its
  // explanation by labels' positions is not worth testing any more.
  bool SettledReflection(int camera, int index) const;
  // Records that a label's point used centroid `index` of `camera` in the
  // frame last given to Update (call before the next Update): a marker's
  // image, whose 2-D track starts no spot (a spot it sits on continues).
  void MarkLabelled(int camera, int index);
  // Records whether a label explains the spot of centroid `index` of
  // `camera` in the frame last given to Update (its position projects near;
  // call once a frame, before the next Update; later calls are ignored). The
  // frames tested may be a sample: the share is of those tested.
  void RecordExplanation(int camera, int index, bool explained);
  // Takes the next frame's centroids: each joins the spot it sits on, or,
  // once its 2-D track (`links_to_previous[camera][i]`: the centroid of the
  // frame last given to Update it continues, -1 for none; empty at the
  // start) stayed within the radius for a few frames, starts one; spots not
  // seen for a while are forgotten.
  void Update(const FrameObservations& current,
              const std::vector<std::vector<int>>& links_to_previous);
  // After Update: whether centroid `index` of `camera` sits on a static
  // reflection.
  bool IsReflection(int camera, int index) const;
  // After Update: the centroids on static reflections.
  const std::vector<CentroidRef>& ReflectionImages() const { return reflection_images_; }

  const StaticReflectionOptions& options() const { return options_; }

 private:
  struct Spot {
    Eigen::Vector2d mean_px = Eigen::Vector2d::Zero();
    int frames = 0;       // frames a centroid sat on it
    int tested = 0;       // of them, frames tested for a label's explanation
    int explained = 0;    // of those, frames a label projected near it
    int last_seen = 0;    // the Update count when last sat on
    int last_tested = 0;  // the Update count when last tested
    int index = -1;       // its centroid in the last frame, -1 for none
  };
  // A centroid's 2-D track while it stays put, not yet on a spot.
  struct Still {
    Eigen::Vector2d anchor_px = Eigen::Vector2d::Zero();  // where it stood
    Eigen::Vector2d sum_px = Eigen::Vector2d::Zero();     // of its positions
    int frames = 0;
    bool labelled = false;  // a label's point used it
  };
  int SpotOf(int camera, int index) const;  // -1 for none
  bool Reflection(const Spot& spot) const;

  StaticReflectionOptions options_;
  int updates_ = 0;
  std::vector<std::vector<Spot>> spots_;   // [camera]
  std::vector<std::vector<int>> spot_of_;  // [camera][centroid of the last frame]
  std::vector<std::vector<Still>> still_;  // [camera][centroid of the last frame]
  std::vector<Still> still_before_;        // reused buffers
  std::vector<int> next_of_last_;
  std::vector<CentroidRef> reflection_images_;
};

}  // namespace skeltrack
