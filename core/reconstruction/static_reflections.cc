#include "core/reconstruction/static_reflections.h"

#include <glog/logging.h>

#include <algorithm>

namespace skeltrack {
namespace {

// Frames a spot that is not yet a reflection survives unseen (a reflection
// flickers off now and then).
constexpr int kYoungSpotGrace = 2;
// Frames a centroid's 2-D track stays within the radius of where it stood
// before it starts a spot.
constexpr int kStillFramesToStart = 5;
// Frames after which a reflection's verdict can be settled.
constexpr int kSettledFrames = 300;

}  // namespace

std::string StaticReflectionOptions::Check() const { return Registry().Check(*this); }

const OptionRegistry<StaticReflectionOptions>& StaticReflectionOptions::Registry() {
  using O = StaticReflectionOptions;
  static const OptionRegistry<O> registry{{
      {"static-reflections",
       "Learn the image spots of static reflections (a centroid that stays put and no "
       "label explains) and keep them out of two-camera points and single-camera rays",
       "", &O::enabled, 0.0, 1.0},
      {"static-radius", "A centroid this close to a spot's mean position sits on it",
       "px", &O::radius_px, 0.01, 100.0},
      {"static-min-frames",
       "A spot is a static reflection once centroids sat on it in this many frames",
       "frames", &O::min_frames, 2.0, 1e6},
      {"static-explained-share",
       "... and labels explained it in at most this share of the frames tested (its "
       "image "
       "a label's point's, or a label without an image there near its ray)",
       "", &O::max_explained_share, 0.0, 1.0},
      {"static-explain-radius",
       "A label without an image in the spot's camera, on images of others, explains the "
       "spot when it projects this close to it",
       "px", &O::explain_radius_px, 0.0, 1000.0},
      {"static-explain-radius-placed", "... a label placed without any image, this close",
       "px", &O::explain_radius_placed_px, 0.0, 1000.0},
      {"static-forget-after",
       "A spot no centroid sat on for this many frames is forgotten", "frames",
       &O::forget_after_frames, 1.0, 1e6},
      {"static-hold-acquisition",
       "A placed marker acquiring an image near its projection leaves those on a spot "
       "(reflection or not)",
       "", &O::hold_spots_from_acquisition, 0.0, 1.0},
  }};
  return registry;
}

StaticReflections::StaticReflections(const StaticReflectionOptions& options)
    : options_(options) {
  const std::string problem = options_.Check();
  CHECK(problem.empty()) << problem;
}

int StaticReflections::SpotOf(int camera, int index) const {
  if (camera < 0 || camera >= static_cast<int>(spot_of_.size())) return -1;
  const std::vector<int>& of_camera = spot_of_[camera];
  if (index < 0 || index >= static_cast<int>(of_camera.size())) return -1;
  return of_camera[index];
}

void StaticReflections::SpotImages(int camera, int min_frames,
                                   std::vector<int>* indices) const {
  indices->clear();
  if (camera < 0 || camera >= static_cast<int>(spots_.size())) return;
  for (const Spot& spot : spots_[camera]) {
    if (spot.index >= 0 && spot.frames >= min_frames) indices->push_back(spot.index);
  }
}

bool StaticReflections::SettledReflection(int camera, int index) const {
  const int s = SpotOf(camera, index);
  if (s < 0) return false;
  const Spot& spot = spots_[camera][s];
  return spot.frames >= std::max(kSettledFrames, options_.min_frames) &&
         spot.explained <= 0.5 * options_.max_explained_share * spot.tested;
}

void StaticReflections::MarkLabelled(int camera, int index) {
  if (camera < 0 || camera >= static_cast<int>(still_.size())) return;
  std::vector<Still>& still = still_[camera];
  if (index >= 0 && index < static_cast<int>(still.size())) still[index].labelled = true;
}

void StaticReflections::RecordExplanation(int camera, int index, bool explained) {
  const int s = SpotOf(camera, index);
  if (s < 0) return;
  Spot& spot = spots_[camera][s];
  if (spot.last_tested == updates_) return;
  spot.last_tested = updates_;
  ++spot.tested;
  if (explained) ++spot.explained;
}

bool StaticReflections::Reflection(const Spot& spot) const {
  return spot.frames >= options_.min_frames &&
         spot.explained <= options_.max_explained_share * spot.tested;
}

void StaticReflections::Update(const FrameObservations& current,
                               const std::vector<std::vector<int>>& links_to_previous) {
  ++updates_;
  const int num_cameras = current.NumCameras();
  spots_.resize(num_cameras);
  spot_of_.resize(num_cameras);
  still_.resize(num_cameras);
  for (int c = 0; c < num_cameras; ++c) {
    std::vector<Spot>& spots = spots_[c];
    // A spot that has not yet become a reflection is forgotten as soon as
    // its centroid moves on (a marker moving slowly leaves one every few
    // frames); one that has, after a longer absence.
    std::erase_if(spots, [&](const Spot& s) {
      const int unseen = updates_ - s.last_seen;
      return unseen > options_.forget_after_frames ||
             (s.frames < options_.min_frames && unseen > kYoungSpotGrace);
    });
    const std::vector<Eigen::Vector2d>& pixels = current.pixels[c];
    std::vector<int>& spot_of = spot_of_[c];
    spot_of.assign(pixels.size(), -1);
    const std::vector<int>* links =
        c < static_cast<int>(links_to_previous.size()) ? &links_to_previous[c] : nullptr;
    // The centroid of this frame that continues each of the last frame's.
    std::vector<int>& next = next_of_last_;
    next.assign(still_[c].size(), -1);
    if (links != nullptr) {
      for (int i = 0; i < static_cast<int>(links->size()); ++i) {
        const int j = (*links)[i];
        if (j >= 0 && j < static_cast<int>(next.size())) next[j] = i;
      }
    }
    const double radius_sq = options_.radius_px * options_.radius_px;
    // Each spot takes the centroid that continues its last one, when within
    // the radius, else the nearest free one within it.
    for (size_t s = 0; s < spots.size(); ++s) {
      Spot& spot = spots[s];
      int i = spot.index >= 0 && spot.index < static_cast<int>(next.size())
                  ? next[spot.index]
                  : -1;
      if (i < 0 || i >= static_cast<int>(pixels.size()) || spot_of[i] >= 0 ||
          (pixels[i] - spot.mean_px).squaredNorm() > radius_sq) {
        i = current.pixel_index[c].Nearest(spot.mean_px, options_.radius_px,
                                           [&](int k) { return spot_of[k] < 0; });
      }
      spot.index = i;
      if (i < 0) continue;
      spot_of[i] = static_cast<int>(s);
      ++spot.frames;
      spot.mean_px += (pixels[i] - spot.mean_px) / spot.frames;
      spot.last_seen = updates_;
    }
    // A centroid on no spot that has stayed within the radius of where its
    // 2-D track stood kStillFramesToStart frames ago starts one (a marker
    // creeping a fraction of a pixel a frame does not).
    std::vector<Still>& still = still_[c];
    std::vector<Still>& before = still_before_;
    before.swap(still);
    still.assign(pixels.size(), Still{});
    for (int i = 0; i < static_cast<int>(pixels.size()); ++i) {
      if (spot_of[i] >= 0) continue;
      const int j =
          links != nullptr && i < static_cast<int>(links->size()) ? (*links)[i] : -1;
      if (j >= 0 && j < static_cast<int>(before.size()) && before[j].labelled) continue;
      Still& s = still[i];
      s.anchor_px = pixels[i];
      s.sum_px = pixels[i];
      s.frames = 1;
      if (j >= 0 && j < static_cast<int>(before.size()) && before[j].frames > 0 &&
          (pixels[i] - before[j].anchor_px).squaredNorm() <= radius_sq) {
        s.anchor_px = before[j].anchor_px;
        s.sum_px = before[j].sum_px + pixels[i];
        s.frames = before[j].frames + 1;
      }
      if (s.frames < kStillFramesToStart) continue;
      spot_of[i] = static_cast<int>(spots.size());
      Spot spot;
      spot.mean_px = s.sum_px / s.frames;
      spot.frames = s.frames;
      spot.last_seen = updates_;
      spot.index = i;
      spots.push_back(spot);
      s = Still{};
    }
  }
  reflection_images_.clear();
  if (!options_.enabled) return;
  for (int c = 0; c < num_cameras; ++c) {
    for (const Spot& spot : spots_[c]) {
      if (spot.index >= 0 && Reflection(spot))
        reflection_images_.push_back({c, spot.index});
    }
  }
}

bool StaticReflections::IsReflection(int camera, int index) const {
  if (!options_.enabled) return false;
  const int s = SpotOf(camera, index);
  return s >= 0 && Reflection(spots_[camera][s]);
}

}  // namespace skeltrack
