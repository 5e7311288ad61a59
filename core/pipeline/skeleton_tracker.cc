#include "core/pipeline/skeleton_tracker.h"

#include <fmt/format.h>
#include <glog/logging.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/identification/body_state_builder.h"
#include "core/identification/label_state.h"
#include "core/skeleton/forward_kinematics.h"
#include "core/tracking/track_steps.h"
#include "core/util/atomic_file.h"

namespace skeltrack {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The source the baseline writes for a point (TrackController::WriteFrame).
MarkerSource PointSource(const ReconstructedPoint& point) {
  if (point.NumCameras() >= 3) return MarkerSource::kTrinocular;
  if (point.origin == PointOrigin::kBinocular) return MarkerSource::kBinocular;
  return MarkerSource::kTracked;
}

FitterOptions PlainFitterOptions(FitterOptions options) {
  options.loss = RobustLoss::kNone;
  return options;
}

}  // namespace

std::string SkeletonTrackerOptions::Check() const {
  for (const std::string& problem :
       {Registry().Check(*this), controller.Check(), visibility.Check(),
        inventory.Check(), discovery.Check(), static_reflections.Check(),
        gap_fill.Check(), fitter.Check(), body_solids.Check()}) {
    if (!problem.empty()) return problem;
  }
  return "";
}

const OptionRegistry<SkeletonTrackerOptions>& SkeletonTrackerOptions::Registry() {
  using O = SkeletonTrackerOptions;
  static const OptionRegistry<O> registry{{
      {"reliable-offset-spread",
       "A marker's local offset places it when its spread is at most this", "mm",
       &O::reliable_offset_spread_mm, 0.0, 1000.0},
      {"unreliable-fit-weight",
       "Weight in the skeleton fit of a marker not reliably reconstructed", "",
       &O::unreliable_fit_weight, 1e-3, 1.0},
      {"fit-monocular-rays",
       "A monocular marker enters the skeleton fit as its camera ray, not its sphere "
       "point",
       "", &O::fit_monocular_rays, 0.0, 1.0},
      {"tracking-margins",
       "The fit may take a DOF past its limits by the skeleton's tracking margin "
       "(the shoulder's internal rotation)",
       "", &O::tracking_margins, 0.0, 1.0},
      {"binocular-for-missing",
       "Binocular reconstruction also while a label was not measured in the previous "
       "frame",
       "", &O::binocular_for_missing, 0.0, 1.0},
      {"min-fit-markers",
       "Fewer identified markers than this: the posture is extrapolated", "",
       &O::min_fit_markers, 1.0, 1000.0},
      {"fit-interval", "Fit the skeleton at least every this many frames", "frames",
       &O::fit_interval_frames, 1.0, 1e6},
      {"warm-start-gain",
       "Share of the last fits' step the next fit starts from (DOF no marker "
       "constrains keep this share of their velocity per frame)",
       "", &O::warm_start_gain, 0.0, 1.0},
      {"max-trusted-fit-rms",
       "A posture whose fit RMS exceeds this does not judge points (visibility, "
       "off-body)",
       "mm", &O::max_trusted_fit_rms_mm, 0.0, 1e6},
  }};
  return registry;
}

// Everything the skeleton-based steps share over one run.
struct SkeletonTracker::Loop {
  Loop(const Capture& capture, const SkeletonDefinition& given,
       const CalibrationModel& model, const SkeletonTrackerOptions& options)
      : capture(capture),
        skeleton(options.tracking_margins ? given.WithTrackingMargins() : given),
        calibrated_marker_model(model.marker_model),
        marker_model(model.marker_model),
        bone_lengths_mm(model.BoneLengths(skeleton)),
        options(options),
        num_labels(model.marker_model.NumMarkers()),
        fitter(skeleton, options.fitter),
        plain_fitter(skeleton, PlainFitterOptions(options.fitter)),
        visibility(capture.cameras, options.visibility),
        inventory(capture.cameras, options.inventory),
        history(model.marker_model.NumMarkers()),
        partners(model.marker_model.NumMarkers(), options.inventory.partner_min_samples,
                 options.inventory.partner_max_spread_mm),
        discovery({}, options.discovery) {
    for (int l = 0; l < num_labels; ++l) model_of_label.push_back(l);
    calibrated_pairs.resize(num_labels);
    for (const MarkerPairStatistics& q : model.marker_pairs) {
      const int a = model.marker_model.Find(q.a), b = model.marker_model.Find(q.b);
      if (a < 0 || b < 0 || a == b) continue;
      calibrated_pairs[a].push_back({b, q.distance_mm, q.spread_mm});
      calibrated_pairs[b].push_back({a, q.distance_mm, q.spread_mm});
    }
  }

  // Resets the per-run state.
  void Start(int num_frames) {
    // Spheres discovered in a run are that run's.
    marker_model = calibrated_marker_model;
    std::vector<int> to_discover(num_labels, -1);
    for (int l = 0; l < num_labels; ++l) {
      const MarkerAttachment& m = marker_model.markers[model_of_label[l]];
      if (!m.has_distance) to_discover[l] = m.joint;
    }
    discovery = MarkerDiscovery(std::move(to_discover), options.discovery);
    discovered_earlier.clear();
    history = LabelHistory(num_labels);
    partners = PartnerDistances(num_labels, options.inventory.partner_min_samples,
                                options.inventory.partner_max_spread_mm);
    rejection_streaks = FitRejectionStreaks(
        num_labels, options.inventory.fit_insist_frames, options.inventory.fit_insist_mm);
    for (std::vector<RigidPartner>& of_label : calibrated_pairs) {
      for (RigidPartner& p : of_label)
        p.seen = 0, p.seen_mean_mm = p.seen_variance_mm2 = 0.0;
    }
    last_fit.reset();
    before_last_fit.reset();
    spot_images.clear();
    stats = SkeletonTrackStats{};
    stats.num_labels = num_labels;
    for (int d = 0; d < skeleton.NumDofs(); ++d)
      stats.dof_names.push_back(skeleton.DofName(d));
    stats.dofs.assign(num_frames, Eigen::VectorXd());
    stats.fitted.assign(num_frames, 0);
    stats.fit_rms_mm.assign(num_frames, std::numeric_limits<double>::quiet_NaN());
    stats.flags.assign(static_cast<size_t>(num_frames) * num_labels, kFlagNone);
    stats.stereo_scored = !truth_marker.empty();
    sources.assign(static_cast<size_t>(num_frames) * num_labels, MarkerSource::kMissing);
  }

  // The DOF expected in `frame`: linear extrapolation of the last two fits
  // over short spans (their step times `gain`), else the last fit.
  Eigen::VectorXd ExtrapolatedDofs(int frame, double gain = 1.0) const {
    Eigen::VectorXd dofs = last_fit->dofs;
    if (before_last_fit && last_fit->frame - before_last_fit->frame <= 3 &&
        frame - last_fit->frame <= 3) {
      const double scale = static_cast<double>(frame - last_fit->frame) /
                           (last_fit->frame - before_last_fit->frame);
      Eigen::VectorXd step = last_fit->dofs - before_last_fit->dofs;
      // A rotation vector jumping (near pi) does not extrapolate, nor does a
      // joint angle jumping between equivalent solutions (a shoulder near
      // gimbal lock swaps flexion for internal rotation from one fit to the next).
      constexpr double kMaxStepRad = 0.3;
      if (step.segment<3>(3).norm() > kMaxStepRad) step.segment<3>(3).setZero();
      for (int d = 6; d < step.size(); ++d) {
        if (std::abs(step[d]) > kMaxStepRad) step[d] = 0.0;
      }
      dofs += gain * scale * step;
    }
    return ClampToLimits(skeleton, dofs);
  }

  // Initial root from the identified markers (RootDofsFromMarkers).
  Eigen::VectorXd InitialDofs(const std::vector<MarkerObservation>& observations) const {
    return RootDofsFromMarkers(skeleton, marker_model, observations);
  }

  // True when the last fit follows its markers well enough to judge points
  // by the posture (visibility tests, off-body guard).
  bool PostureTrusted() const {
    return last_fit && last_fit_rms_mm <= options.max_trusted_fit_rms_mm;
  }

  // The marker a centroid came from by the truth (-1: a ghost, a merged
  // blob, or no truth).
  int TruthMarker(int frame, int camera, int index) const {
    if (frame < 0 || frame >= static_cast<int>(truth_marker.size())) return -1;
    const auto& cameras = truth_marker[frame];
    return camera < static_cast<int>(cameras.size()) &&
                   index < static_cast<int>(cameras[camera].size())
               ? cameras[camera][index]
               : -1;
  }

  // Counts a frame's points that are correct stereo matches (Fig. 8).
  void ScoreMatches(int frame, const std::vector<ReconstructedPoint>& points,
                    StereoMatchCounts* counts) const {
    if (truth_marker.empty() || frame >= static_cast<int>(truth_marker.size())) return;
    for (const ReconstructedPoint& point : points) {
      if (point.NumCameras() < 2) continue;
      ++counts->points;
      int marker = -2;
      bool correct = true;
      for (const CentroidRef& ref : point.centroids) {
        const int m = TruthMarker(frame, ref.camera, ref.index);
        if (m < 0 || (marker != -2 && m != marker)) correct = false;
        marker = m;
      }
      if (correct) ++counts->correct;
    }
  }

  const Capture& capture;
  const SkeletonDefinition skeleton;  // with its tracking margins
  const MarkerModel& calibrated_marker_model;
  MarkerModel marker_model;  // the calibrated one plus the spheres discovered
  Eigen::VectorXd bone_lengths_mm;
  SkeletonTrackerOptions options;
  int num_labels = 0;
  std::vector<int> model_of_label;
  // Per label, the distances the calibration motion kept (its rigid pairs),
  // with this run's measurements of them.
  std::vector<std::vector<RigidPartner>> calibrated_pairs;
  // This frame's centroids on a spot images sat on for the static
  // reflections' min_frames or more (StaticReflections::SpotImages),
  // reflection or not: [camera] -> indices. No placement acquires them.
  std::vector<std::vector<int>> spot_images;
  SkeletonFitter fitter;
  SkeletonFitter plain_fitter;  // the same without the robust loss
  VisibilityTester visibility;
  MarkerInventory inventory;
  // truth_marker[frame][camera][centroid]: the marker (index into the truth's
  // own label list) a centroid came from, -1 for ghosts and merged blobs.
  std::vector<std::vector<std::vector<int>>> truth_marker;

  struct Fit {
    int frame = -1;
    Eigen::VectorXd dofs;
  };
  std::optional<Fit> last_fit, before_last_fit;
  double last_fit_rms_mm = 0.0;
  SkeletonState state;

  // This frame.
  int frame = -1;
  Pose predicted_pose;
  BodyState body;  // predicted posture (invalid before the first fit)
  BodySolids solids;
  std::vector<ExpectedMarker> expected;
  std::vector<LabelEstimate> labels;
  std::vector<int> deferred;
  // The fit's rejections in a row per label (fit_insist_frames).
  FitRejectionStreaks rejection_streaks{0, 0, 1.0};
  bool fitted_this_frame = false;
  BodyState fitted_body;
  LabelHistory history;
  PartnerDistances partners;  // learned in this run
  MarkerDiscovery discovery;  // markers no seed labelled and calibration never saw
  // The runs of discovered markers before their discovery: (label, sighting).
  std::vector<std::pair<int, MarkerDiscovery::Sighting>> discovered_earlier;

  SkeletonTrackStats stats;
  std::vector<MarkerSource> sources;  // [frame * num_labels + label]
};

namespace {

using Loop = SkeletonTracker::Loop;

// The predicted posture of this frame: body state, solids, expected markers.
class PostureStep : public TrackStep {
 public:
  explicit PostureStep(Loop& loop) : loop_(loop) {}
  std::string_view Name() const override { return "posture"; }
  int Run(TrackContext& context) override {
    Loop& L = loop_;
    L.frame = context.current.frame;
    L.inventory.SetFloor(context.reconstructor.floor());
    L.labels.assign(L.num_labels, LabelEstimate{});
    L.deferred.clear();
    L.fitted_this_frame = false;
    L.expected.clear();
    if (!L.last_fit) {
      L.body = BodyState{};
      return 0;
    }
    const Eigen::VectorXd dofs = L.ExtrapolatedDofs(L.frame);
    L.stats.dofs[L.frame] = dofs;
    L.predicted_pose = ComputePose(L.skeleton, dofs, L.bone_lengths_mm);
    L.body = MakeBodyState(L.skeleton, L.predicted_pose, L.marker_model, L.model_of_label,
                           L.options.reliable_offset_spread_mm);
    if (L.options.visibility.enabled) {
      L.solids = BuildBodySolids(L.skeleton, L.predicted_pose, L.marker_model,
                                 L.options.body_solids);
      for (int l = 0; l < L.num_labels; ++l) {
        const MarkerAnchor& anchor = L.body.anchors[l];
        if (anchor.joint < 0) continue;
        const std::optional<Eigen::Vector3d> reference =
            L.inventory.Reference(l, L.body, L.history);
        if (!reference) continue;
        L.expected.push_back({l, *reference,
                              SkinNormal(L.skeleton, L.predicted_pose, anchor.segment,
                                         anchor.joint, *reference),
                              anchor.segment, anchor.joint});
      }
    }
    return 1;
  }

 private:
  Loop& loop_;
};

// Visibility and occlusion tests of the candidate points (Herda 2.2.3).
// Count: points dropped.
class VisibilityStep : public TrackStep {
 public:
  explicit VisibilityStep(Loop& loop) : loop_(loop) {}
  std::string_view Name() const override { return "visibility_rejected"; }
  int Run(TrackContext& context) override {
    Loop& L = loop_;
    FrameState& current = context.current;
    L.ScoreMatches(current.frame, current.points, &L.stats.without_tests);
    int rejected = 0;
    if (L.body.valid && !L.expected.empty() && L.PostureTrusted()) {
      const OcclusionQuery occlusion = [&L](const Eigen::Vector3d& from,
                                            const Eigen::Vector3d& to, int segment,
                                            int joint) {
        return Occludes(L.skeleton, L.solids, from, to, segment, joint);
      };
      std::vector<int> old_to_new;
      const VisibilityStats stats = L.visibility.FilterPoints(
          context.reconstructor, current.observations, L.expected, occlusion,
          &current.points, &current.owners, &old_to_new);
      L.stats.visibility += stats;
      rejected = stats.points_rejected;
      current.RemapPoints(old_to_new);
    }
    L.ScoreMatches(current.frame, current.points, &L.stats.with_tests);
    return rejected;
  }

 private:
  Loop& loop_;
};

// Herda 2.4 step 1, binocular reconstruction while trinocular points are
// fewer than the markers worn, and (binocular_for_missing) while a label
// measured before was not measured in f-1 (one never measured, not in the
// seed, is left to MarkerDiscovery's points of three cameras: an unseeded
// LFIN took a two-camera point with a ghost's centroid). Count: points
// added.
class SkeletonBinocularStep : public BinocularStep {
 public:
  explicit SkeletonBinocularStep(const Loop& loop) : loop_(loop) {}

 protected:
  bool Wanted(const TrackContext&) const override {
    const Loop& L = loop_;
    if (!L.options.binocular_for_missing || L.history.NumLabels() != L.num_labels)
      return false;
    for (int l = 0; l < L.num_labels; ++l) {
      if (L.history.EverMeasured(l) && !L.history.Measured(l, 1)) return true;
    }
    return false;
  }

 private:
  const Loop& loop_;
};

// Two-camera points one of whose centroids is another marker's image
// (Reconstructor::DropForeignPairs). Count: points dropped.
class ForeignPairStep : public TrackStep {
 public:
  std::string_view Name() const override { return "foreign_pairs"; }
  int Run(TrackContext& context) override {
    FrameState& current = context.current;
    std::vector<int> old_to_new;
    const int removed = context.reconstructor.DropForeignPairs(
        current.observations, &current.points, &current.owners, &old_to_new);
    if (removed > 0) current.RemapPoints(old_to_new);
    return removed;
  }
};

// Takes `images` (reflections' images) out of the frame: the two-camera
// points they made are dropped (their count added to `points_dropped`, may
// be null) and the free ones are held (kReflectionOwner) from the rays of
// the inventory's later steps; returns the images held, which `on_held`
// (may be empty) sees one by one.
int HoldReflectionImages(const std::vector<CentroidRef>& images, FrameState* current,
                         int64_t* points_dropped,
                         const std::function<void(const CentroidRef&)>& on_held = {}) {
  std::vector<uint8_t> on_reflection;
  for (const CentroidRef& ref : images) {
    const int owner = current->owners[ref.camera][ref.index];
    if (owner < 0 || current->points[owner].centroids.size() != 2) continue;
    on_reflection.resize(current->points.size(), 0);
    on_reflection[owner] = 1;
  }
  if (!on_reflection.empty()) {
    std::vector<int> old_to_new;
    const int dropped =
        RemovePoints(on_reflection, &current->points, &current->owners, &old_to_new);
    if (points_dropped != nullptr) *points_dropped += dropped;
    current->RemapPoints(old_to_new);
  }
  int held = 0;
  for (const CentroidRef& ref : images) {
    int& owner = current->owners[ref.camera][ref.index];
    if (owner != -1) continue;
    owner = kReflectionOwner;
    ++held;
    if (on_held) on_held(ref);
  }
  return held;
}

// Beyond the paper: the images of static reflections (StaticReflections)
// leave the two-camera points they made and are held from the rays of the
// inventory's later steps; the labels of the frame before tell which spots a
// marker explains. Count: centroids held.
class StaticReflectionStep : public TrackStep {
 public:
  explicit StaticReflectionStep(Loop& loop)
      : loop_(loop), reflections_(loop.options.static_reflections) {}
  std::string_view Name() const override { return "static_reflections"; }
  int Run(TrackContext& context) override {
    if (!reflections_.options().enabled) return 0;
    FrameState& current = context.current;
    if (context.previous != nullptr) {
      const FrameState& previous = *context.previous;
      for (const int p : previous.point_of_label) {
        if (p < 0 || p >= static_cast<int>(previous.points.size())) continue;
        for (const CentroidRef& ref : previous.points[p].centroids)
          reflections_.MarkLabelled(ref.camera, ref.index);
      }
      Explain(previous);
    }
    reflections_.Update(current.observations, current.links_to_previous);
    if (reflections_.options().hold_spots_from_acquisition) {
      loop_.spot_images.resize(current.observations.NumCameras());
      for (int c = 0; c < current.observations.NumCameras(); ++c)
        reflections_.SpotImages(c, reflections_.options().min_frames,
                                &loop_.spot_images[c]);
    }
    const std::vector<CentroidRef>& images = reflections_.ReflectionImages();
    ReflectionMaskCounts& counts = loop_.stats.reflections;
    const int held = HoldReflectionImages(
        images, &current, &counts.points_dropped, [&](const CentroidRef& ref) {
          if (loop_.TruthMarker(current.frame, ref.camera, ref.index) >= 0)
            ++counts.marker_images_held;
        });
    counts.images_held += held;
    return held;
  }

 private:
  // Whether a label explains each spot of the frame before: its point's
  // image in that camera, or, for a label without one there, its position
  // near the spot's ray (a marker standing still that this camera sees but
  // whose point does not use the image, or placed near it: a foot in stance
  // one camera sees, placed 20-40 mm off). Every kExplainEvery-th frame (the
  // share is of the frames tested), spots some frames old that are not
  // settled reflections.
  void Explain(const FrameState& previous) {
    constexpr int kExplainEvery = 4;
    constexpr int kMinFramesToExplain = 10;
    if (previous.frame % kExplainEvery != 0) return;
    const StaticReflectionOptions& options = reflections_.options();
    const FrameObservations& obs = previous.observations;
    std::vector<int> images, spots;  // of one camera; those with no label's point
    for (int c = 0; c < obs.NumCameras(); ++c) {
      reflections_.SpotImages(c, kMinFramesToExplain, &images);
      spots.clear();
      for (const int i : images) {
        const int owner = previous.owners[c][i];
        if (owner >= 0 && owner < static_cast<int>(previous.label_of_point.size()) &&
            previous.label_of_point[owner] >= 0) {
          reflections_.RecordExplanation(c, i, true);
        } else if (!reflections_.SettledReflection(c, i)) {
          spots.push_back(i);
        }
      }
      if (spots.empty()) continue;
      std::vector<bool> explained(spots.size(), false);
      const Camera& camera = loop_.capture.cameras[c];
      const double focal_px = 0.5 * (camera.K(0, 0) + camera.K(1, 1));
      for (const int p : previous.point_of_label) {
        if (p < 0 || p >= static_cast<int>(previous.points.size())) continue;
        const ReconstructedPoint& point = previous.points[p];
        if (std::any_of(point.centroids.begin(), point.centroids.end(),
                        [c](const CentroidRef& ref) { return ref.camera == c; }))
          continue;
        const Eigen::Vector3d in_camera =
            camera.WorldToCamera(point.position_in_world_mm);
        if (in_camera.z() <= 0.0) continue;
        const double radius_px = point.centroids.empty()
                                     ? options.explain_radius_placed_px
                                     : options.explain_radius_px;
        // The label's offset from the spot's ray against the radius at its depth.
        const double reach = radius_px * in_camera.z() / focal_px;
        for (size_t k = 0; k < spots.size(); ++k) {
          const Eigen::Vector2d& n = obs.normalized[c][spots[k]];
          const Eigen::Vector3d ray(n.x(), n.y(), 1.0);
          if (in_camera.cross(ray).squaredNorm() <= reach * reach * ray.squaredNorm())
            explained[k] = true;
        }
      }
      for (size_t k = 0; k < spots.size(); ++k)
        reflections_.RecordExplanation(c, spots[k], explained[k]);
    }
  }

  Loop& loop_;
  StaticReflections reflections_;
};

// Beyond the paper: once a shiny floor is known (FloorLearner, in the
// controller), the mirror images of the markers near it: each point of two
// or more cameras up to 300 mm above the floor, and each label's kinematic
// prediction there (the markers no two cameras reconstruct now), mirrored
// below it, projects near its image (2 and 3 px) in a camera that sees the
// reflection; that centroid leaves
// the two-camera point it made and is held from the rays of the inventory's
// later steps (a toe's label went onto its reflection's ray). Count:
// centroids held.
class FloorMirrorStep : public TrackStep {
 public:
  explicit FloorMirrorStep(Loop& loop) : loop_(loop) {}
  std::string_view Name() const override { return "floor_mirrors"; }
  int Run(TrackContext& context) override {
    const std::optional<FloorPlane>& floor = context.reconstructor.floor();
    if (!floor) return 0;
    FrameState& current = context.current;
    const FrameObservations& obs = current.observations;
    constexpr double kNearFloorMm = 300.0;
    constexpr int kMinCameras = 2;
    constexpr double kImagePx = 2.0;
    // A label's kinematic prediction is further off than a point: its
    // mirror's image is looked for this much wider.
    constexpr double kPredictedImagePx = 3.0;
    std::vector<CentroidRef> mirrors;
    auto mirror = [&](const Eigen::Vector3d& p, double image_px) {
      const double height = floor->HeightOf(p);
      if (height <= 0.0 || height > kNearFloorMm) return;
      const Eigen::Vector3d mirrored = floor->Mirror(p);
      for (int c = 0; c < obs.NumCameras() && c < context.reconstructor.NumCameras();
           ++c) {
        const std::optional<Eigen::Vector2d> pixel =
            context.reconstructor.camera(c).Project(mirrored);
        if (!pixel) continue;
        const double radius = image_px * context.reconstructor.ToleranceScale(c);
        const int j =
            obs.pixel_index[c].Nearest(*pixel, radius, [](int) { return true; });
        if (j >= 0) mirrors.push_back({c, j});
      }
    };
    for (const ReconstructedPoint& point : current.points) {
      if (point.NumCameras() >= kMinCameras) mirror(point.position_in_world_mm, kImagePx);
    }
    // The markers no two cameras reconstruct now: where their labels go.
    const LabelHistory& history = loop_.history;
    for (int l = 0; l < history.NumLabels(); ++l) {
      if (history.Depth(l) < 2) continue;
      if (const std::optional<Eigen::Vector3d> predicted = history.Predict(l))
        mirror(*predicted, kPredictedImagePx);
    }
    return HoldReflectionImages(mirrors, &current, nullptr);
  }

 private:
  Loop& loop_;
};

// Takes the labels tracking gave into the inventory and drops those off the
// body (ghosts) and those carried on from an unmeasured position onto a point
// their limb's rigidity rules out. Count: dropped.
class OffBodyStep : public TrackStep {
 public:
  explicit OffBodyStep(Loop& loop) : loop_(loop) {}
  std::string_view Name() const override { return "off_body_rejected"; }
  int Run(TrackContext& context) override {
    Loop& L = loop_;
    FrameState& current = context.current;
    for (int l = 0; l < L.num_labels; ++l) {
      const int p = current.point_of_label[l];
      if (p >= 0)
        L.labels[l].SetFromPoint(current.points[p], p, PointSource(current.points[p]));
    }
    // A predicted posture that does not follow its markers well (a poor
    // fit, a joint near gimbal lock) would drop the right points of a whole
    // limb; the fitted skeleton checks the labels again after the fit.
    const int rejected =
        L.PostureTrusted() || !L.options.inventory.fit_check
            ? L.inventory.RejectOffBody(L.body, &L.labels, &current.label_of_point)
            : 0;
    // Labels carried on from an unmeasured position must keep the rigidity
    // of their limb, as a closest-limb candidate must.
    const int unfounded = L.inventory.CheckReacquired(
        L.body, L.history, &L.labels, &current.label_of_point, &L.calibrated_pairs);
    for (int l = 0; l < L.num_labels; ++l) {
      if (!L.labels[l].found) current.point_of_label[l] = -1;
    }
    L.stats.inventory.envelope_rejected += rejected;
    L.stats.inventory.rigidity_failures += unfounded;
    return rejected + unfounded;
  }

 private:
  Loop& loop_;
};

// Beyond the paper: the learned distances between rigid partners resolve
// swaps, drop labels on a wrong point and identify lost labels on
// anonymous points of three or more cameras. Count: labels changed.
class PartnerStep : public TrackStep {
 public:
  explicit PartnerStep(Loop& loop) : loop_(loop) {}
  std::string_view Name() const override { return "partners"; }
  int Run(TrackContext& context) override {
    Loop& L = loop_;
    FrameState& current = context.current;
    int swapped = 0;
    const int dropped = L.inventory.CheckByPartners(L.partners, &L.labels,
                                                    &current.label_of_point, &swapped);
    for (int l = 0; l < L.num_labels; ++l) {
      if (!L.labels[l].found) current.point_of_label[l] = -1;
    }
    const int taken =
        L.inventory.IdentifyByPartners(current.points, L.body, L.history, L.partners,
                                       &current.label_of_point, &L.labels);
    L.stats.inventory.fit_rejected += dropped;
    L.stats.inventory.fit_identified += taken;
    return swapped + dropped + taken;
  }

 private:
  Loop& loop_;
};

// Herda 2.4 step 3. Count: markers reconstructed from one camera.
class MonocularStep : public TrackStep {
 public:
  explicit MonocularStep(Loop& loop) : loop_(loop) {}
  std::string_view Name() const override { return "monocular"; }
  int Run(TrackContext& context) override {
    const int n = loop_.inventory.Monocular(context.current.observations, loop_.body,
                                            loop_.history, &context.current.owners,
                                            &loop_.labels, &loop_.partners);
    loop_.stats.inventory.monocular += n;
    return n;
  }

 private:
  Loop& loop_;
};

// A centroid a 3-D point holds.
struct HeldImage {
  int camera = -1;
  int index = -1;
  int point = -1;
};

// Frees in `owners` the images of the two-camera points no label took (a
// stereo match of a marker's image with another marker's or a ghost's: a
// marker one camera sees loses its only image to it); returns them so that
// those no ray takes go back to their points. A point of three or more
// cameras keeps its images (a marker whose label is lost, more likely).
std::vector<HeldImage> FreeUnclaimedPairs(const std::vector<ReconstructedPoint>& points,
                                          const std::vector<LabelEstimate>& labels,
                                          CentroidOwners* owners) {
  std::vector<bool> kept(points.size());
  for (size_t p = 0; p < points.size(); ++p) kept[p] = points[p].centroids.size() > 2;
  for (const LabelEstimate& estimate : labels) {
    if (estimate.found && estimate.point >= 0 &&
        estimate.point < static_cast<int>(kept.size()))
      kept[estimate.point] = true;
  }
  std::vector<HeldImage> freed;
  for (int c = 0; c < static_cast<int>(owners->size()); ++c) {
    for (int i = 0; i < static_cast<int>((*owners)[c].size()); ++i) {
      int& owner = (*owners)[c][i];
      if (owner >= 0 && owner < static_cast<int>(kept.size()) && !kept[owner]) {
        freed.push_back({c, i, owner});
        owner = -1;
      }
    }
  }
  return freed;
}

// 2-D tracking's word: the label a centroid's link leads to in f-1 (-1 for
// none). False when the frame has no links.
bool LinkedLabels(const TrackContext& context, CentroidLabels* linked) {
  const FrameState& current = context.current;
  if (context.previous == nullptr || current.links_to_previous.empty()) return false;
  const FrameState& previous = *context.previous;
  linked->resize(current.links_to_previous.size());
  for (size_t c = 0; c < current.links_to_previous.size(); ++c) {
    (*linked)[c].assign(current.links_to_previous[c].size(), -1);
    for (size_t k = 0; k < current.links_to_previous[c].size(); ++k) {
      const int i = current.links_to_previous[c][k];
      if (i < 0) continue;
      const int owner = previous.owners[c][i];
      if (owner >= 0 && owner < static_cast<int>(previous.label_of_point.size())) {
        (*linked)[c][k] = previous.label_of_point[owner];
      }
    }
  }
  return true;
}

// Herda 2.4 step 4. Count: markers identified by the closest limb.
class ClosestLimbStep : public TrackStep {
 public:
  explicit ClosestLimbStep(Loop& loop) : loop_(loop) {}
  std::string_view Name() const override { return "closest_limb"; }
  int Run(TrackContext& context) override {
    Loop& L = loop_;
    FrameState& current = context.current;
    CentroidLabels linked;
    const bool has_links = LinkedLabels(context, &linked);
    const int n = L.inventory.ClosestLimb(
        current.points, L.body, L.history, has_links ? &linked : nullptr,
        &current.label_of_point, &L.labels, &L.stats.inventory);
    L.stats.inventory.closest_limb += n;
    return n;
  }

 private:
  Loop& loop_;
};

// Herda 2.4 step 5. Count: markers bound.
class BindStep : public TrackStep {
 public:
  explicit BindStep(Loop& loop) : loop_(loop) {}
  std::string_view Name() const override { return "bound"; }
  int Run(TrackContext&) override {
    const int n = loop_.inventory.Bind(loop_.body, &loop_.labels);
    loop_.stats.inventory.bound += n;
    return n;
  }

 private:
  Loop& loop_;
};

// Herda 2.4 step 6 (kinematic part). Count: markers predicted.
class PredictStep : public TrackStep {
 public:
  explicit PredictStep(Loop& loop) : loop_(loop) {}
  std::string_view Name() const override { return "predicted"; }
  int Run(TrackContext&) override {
    const int n = loop_.inventory.Predict(loop_.body, loop_.history, &loop_.labels,
                                          &loop_.deferred);
    loop_.stats.inventory.predicted += n;
    return n;
  }

 private:
  Loop& loop_;
};

// The skeleton fit to the identified markers (core/fitting): the posture
// for model placement and the next frame. Count: 1 when a fit ran.
class FitStep : public TrackStep {
 public:
  explicit FitStep(Loop& loop) : loop_(loop) {}
  std::string_view Name() const override { return "fit"; }
  int Run(TrackContext& context) override {
    Loop& L = loop_;
    const Clock::time_point start = Clock::now();
    std::vector<MarkerObservation> observations =
        Observations(context.current.observations);
    bool all_reliable = L.deferred.empty();
    for (int l = 0; l < L.num_labels; ++l) {
      all_reliable = all_reliable && MarkerInventory::Reliable(L.labels[l]);
    }
    if (static_cast<int>(observations.size()) < L.options.min_fit_markers) return 0;
    if (L.last_fit && all_reliable &&
        L.frame - L.last_fit->frame < L.options.fit_interval_frames) {
      return 0;
    }
    if (!L.last_fit) {
      L.state.bone_lengths_mm = L.bone_lengths_mm;
      L.state.dofs = L.InitialDofs(observations);
      // A first fit from a rough start: the trunk and limbs' main joints
      // first, then everything.
      SkeletonFitter coarse(L.skeleton, L.options.fitter);
      coarse.UseFewObservationActiveJoints();
      coarse.FitMarkers(L.marker_model, observations, &L.state);
    } else {
      // A damped warm start: DOF no marker constrains (a hand whose only
      // marker is lost) would otherwise keep their last velocity for ever.
      L.state.dofs = L.ExtrapolatedDofs(L.frame, L.options.warm_start_gain);
    }
    FitSummary summary = L.fitter.FitMarkers(L.marker_model, observations, &L.state);
    if (!summary.usable) {
      L.stats.fit_seconds += SecondsSince(start);
      return 0;
    }
    // The fitted skeleton checks the labels tracking carried and identifies
    // the points they leave; the posture is refitted when anything changed.
    if (L.options.inventory.fit_check) {
      const BodyState checked = FittedBody();
      FrameState& current = context.current;
      int vetoed = 0;
      const int exchanged =
          L.inventory.ResolvePairSwaps(L.calibrated_pairs, &L.labels,
                                       &current.label_of_point) +
          L.inventory.ReassignByPairs(current.points, L.calibrated_pairs, checked,
                                      L.history, &L.labels, &current.label_of_point) +
          L.inventory.ResolveSegmentSwaps(checked, &L.labels, &current.label_of_point);
      const std::vector<uint8_t>& insistent = L.rejection_streaks.Before(L.labels);
      const int rejected =
          L.inventory.RejectByFit(checked, L.history, &L.labels, &current.label_of_point,
                                  &vetoed, &L.partners, &insistent);
      L.rejection_streaks.After(L.labels);
      const int taken = L.inventory.IdentifyByFit(current.points, checked, L.history,
                                                  &current.label_of_point, &L.labels);
      L.stats.inventory.fit_rejected += rejected;
      L.stats.inventory.fit_identified += taken;
      // Labels left without a position are placed by the fitted skeleton.
      for (int l = 0; l < L.num_labels; ++l) {
        if (!L.labels[l].found &&
            std::find(L.deferred.begin(), L.deferred.end(), l) == L.deferred.end()) {
          L.deferred.push_back(l);
        }
      }
      if (exchanged + rejected + taken + vetoed > 0) {
        observations = Observations(context.current.observations);
        if (static_cast<int>(observations.size()) >= L.options.min_fit_markers) {
          // Labels that moved together but off the fit: the robust loss
          // took them for outliers; a plain fit follows them.
          const FitSummary refit =
              (vetoed > 0 ? L.plain_fitter : L.fitter)
                  .FitMarkers(L.marker_model, observations, &L.state);
          if (refit.usable) summary = refit;
        }
      }
    }
    L.stats.fit_seconds += SecondsSince(start);
    L.before_last_fit = L.last_fit;
    L.last_fit = Loop::Fit{L.frame, L.state.dofs};
    L.last_fit_rms_mm = summary.rms_residual_mm;
    L.fitted_body = FittedBody();
    L.fitted_this_frame = true;
    L.stats.dofs[L.frame] = L.state.dofs;
    L.stats.fitted[L.frame] = 1;
    L.stats.fit_rms_mm[L.frame] = summary.rms_residual_mm;
    return 1;
  }

 private:
  // The found labels (not predicted) as fit observations; with
  // fit_monocular_rays, a monocular one of a marker with a local offset as
  // its camera ray (the joint sphere's depth along it is the model's guess).
  std::vector<MarkerObservation> Observations(const FrameObservations& frame) const {
    const Loop& L = loop_;
    std::vector<MarkerObservation> observations;
    for (int l = 0; l < L.num_labels; ++l) {
      const LabelEstimate& estimate = L.labels[l];
      if (!estimate.found || estimate.source == MarkerSource::kPredicted) continue;
      MarkerObservation o{
          L.model_of_label[l], estimate.position_in_world_mm,
          MarkerInventory::Reliable(estimate) ? 1.0 : L.options.unreliable_fit_weight};
      if (L.options.fit_monocular_rays && estimate.source == MarkerSource::kMonocular &&
          estimate.centroids.size() == 1 &&
          L.marker_model.markers[L.model_of_label[l]].has_offset) {
        const CentroidRef& ref = estimate.centroids[0];
        const Ray3 ray = L.capture.cameras[ref.camera].BackProject(
            frame.pixels[ref.camera][ref.index]);
        o.position_in_world_mm = ray.origin_in_world;
        o.ray_direction_in_world = ray.direction_in_world;
      }
      observations.push_back(o);
    }
    return observations;
  }

  // The inventory's view of the posture in L.state.
  BodyState FittedBody() const {
    const Loop& L = loop_;
    const Pose pose = ComputePose(L.skeleton, L.state.dofs, L.bone_lengths_mm);
    return MakeBodyState(L.skeleton, pose, L.marker_model, L.model_of_label,
                         L.options.reliable_offset_spread_mm);
  }

  Loop& loop_;
};

// Beyond the paper: a marker no seed labelled and calibration never measured
// is found as the anonymous point that keeps its distance to the marker's
// joint (MarkerDiscovery); that distance becomes its sphere for the rest of
// the run. Count: markers discovered.
class DiscoverStep : public TrackStep {
 public:
  explicit DiscoverStep(Loop& loop) : loop_(loop) {}
  std::string_view Name() const override { return "discovered"; }
  int Run(TrackContext& context) override {
    Loop& L = loop_;
    if (!L.discovery.Active()) return 0;
    FrameState& current = context.current;
    const BodyState& body = L.fitted_this_frame ? L.fitted_body : L.body;
    const std::vector<MarkerDiscovery::Found> found = L.discovery.Update(
        L.frame, current.points, current.label_of_point, L.labels, body);
    for (const MarkerDiscovery::Found& f : found) {
      MarkerAttachment& m = L.marker_model.markers[L.model_of_label[f.label]];
      m.has_distance = true;
      m.distance_to_joint_mm = f.distance_mm;
      m.distance_spread_mm = f.spread_mm;
      LabelEstimate& estimate = L.labels[f.label];
      estimate = LabelEstimate{};
      estimate.SetFromPoint(current.points[f.point], f.point, MarkerSource::kClosestLimb);
      // A label the engine found by itself is for the technician to confirm.
      estimate.flags |= kFlagDiscovered;
      current.label_of_point[f.point] = f.label;
      L.stats.discovered.push_back({f.label, L.frame,
                                    f.earlier.empty() ? L.frame : f.earlier.front().frame,
                                    f.distance_mm, f.spread_mm});
      for (const MarkerDiscovery::Sighting& s : f.earlier)
        L.discovered_earlier.push_back({f.label, s});
      LOG(INFO) << "frame " << L.frame << ": discovered " << m.label << ", "
                << f.distance_mm << " mm from its joint";
    }
    return static_cast<int>(found.size());
  }

 private:
  Loop& loop_;
};

// Herda 2.4 step 6 (placement by the fitted skeleton), then the labels are
// written back into the frame. Count: markers placed by the model.
class PlaceStep : public TrackStep {
 public:
  explicit PlaceStep(Loop& loop) : loop_(loop) {}
  std::string_view Name() const override { return "model_placed"; }
  int Run(TrackContext& context) override {
    Loop& L = loop_;
    FrameState& current = context.current;
    const BodyState& body = L.fitted_this_frame ? L.fitted_body : L.body;
    // A monocular point of a marker the fitted skeleton can place (a
    // reliable offset, or its local position seen in this capture): the
    // skeleton places it, then its own ray (PlaceOnRays) fixes it across;
    // its joint sphere's depth is kept only when the ray disagrees.
    std::vector<std::pair<int, LabelEstimate>> monocular;
    if (L.options.inventory.ray_placement && body.valid) {
      for (int l = 0; l < L.num_labels; ++l) {
        LabelEstimate& estimate = L.labels[l];
        const MarkerAnchor& anchor = body.anchors[l];
        if (!estimate.found || estimate.source != MarkerSource::kMonocular ||
            estimate.point >= 0 || anchor.joint < 0 ||
            (!anchor.offset_reliable && !L.history.LastLocal(l))) {
          continue;
        }
        monocular.emplace_back(l, estimate);
        for (const CentroidRef& ref : estimate.centroids) {
          if (current.owners[ref.camera][ref.index] == kMonocularOwner)
            current.owners[ref.camera][ref.index] = -1;
        }
        estimate.Clear();  // keeps the flags
        L.deferred.push_back(l);
      }
    }
    const int placed = L.inventory.PlaceFromModel(body, L.history, L.deferred, &L.labels,
                                                  &L.partners, &L.calibrated_pairs);
    std::vector<int> without_point;
    for (int l = 0; l < L.num_labels; ++l) {
      if (L.labels[l].found && L.labels[l].source == MarkerSource::kPredicted)
        without_point.push_back(l);
    }
    CentroidLabels linked;
    const bool has_links = LinkedLabels(context, &linked);
    const std::vector<HeldImage> freed =
        L.options.inventory.ray_takes_unclaimed_pairs
            ? FreeUnclaimedPairs(current.points, L.labels, &current.owners)
            : std::vector<HeldImage>{};
    const int on_rays = L.inventory.PlaceOnRays(
        current.observations, body, L.history, has_links ? &linked : nullptr,
        without_point, &current.owners, &L.labels, &L.partners, &L.calibrated_pairs,
        current.track_frames.empty() ? nullptr : &AcquirableTracks(current));
    for (const HeldImage& image : freed) {
      int& owner = current.owners[image.camera][image.index];
      if (owner == -1) owner = image.point;
    }
    // A monocular point whose ray disagrees with the skeleton keeps its
    // sphere's depth (when its centroid was not taken meanwhile).
    int stayed_placed = 0;
    for (auto& [l, saved] : monocular) {
      if (L.labels[l].source == MarkerSource::kMonocular) continue;
      bool free = true;
      for (const CentroidRef& ref : saved.centroids)
        free = free && current.owners[ref.camera][ref.index] == -1;
      if (!free) {
        ++stayed_placed;
        continue;
      }
      for (const CentroidRef& ref : saved.centroids)
        current.owners[ref.camera][ref.index] = kMonocularOwner;
      L.labels[l] = saved;
    }
    L.stats.inventory.model_placed +=
        placed - static_cast<int>(monocular.size()) + stayed_placed;
    L.stats.inventory.ray_placed += on_rays;
    // Back into the frame: points for labels found without one.
    std::vector<Eigen::Vector3d> joints(L.num_labels);
    for (int l = 0; l < L.num_labels; ++l) {
      LabelEstimate& estimate = L.labels[l];
      joints[l] = body.valid && body.anchors[l].joint >= 0
                      ? body.anchors[l].joint_in_world_mm
                      : estimate.position_in_world_mm;
      const size_t at = static_cast<size_t>(L.frame) * L.num_labels + l;
      L.stats.flags[at] = estimate.flags;
      current.flagged[l] = estimate.flags != kFlagNone;
      if (!estimate.found) {
        current.point_of_label[l] = -1;
        ++L.stats.inventory.still_missing;
        continue;
      }
      L.sources[at] = estimate.source;
      if (estimate.point >= 0) {
        current.points[estimate.point].position_in_world_mm =
            estimate.position_in_world_mm;
        current.point_of_label[l] = estimate.point;
        current.label_of_point[estimate.point] = l;
        continue;
      }
      ReconstructedPoint point;
      point.position_in_world_mm = estimate.position_in_world_mm;
      point.centroids = estimate.centroids;
      point.residual_px = estimate.residual_px;
      point.origin = PointOrigin::kTracked;
      for (const CentroidRef& ref : point.centroids) {
        if (current.owners[ref.camera][ref.index] == kMonocularOwner) {
          current.owners[ref.camera][ref.index] = -1;
        }
      }
      const int p = current.AddPoint(std::move(point), -1);
      current.point_of_label[l] = p;
      current.label_of_point[p] = l;
    }
    L.history.Push(L.labels, body);
    if (L.options.inventory.partners)
      L.partners.Update(L.labels, body, L.options.inventory.partner_tolerance_mm);
    UpdateRigidPartners(L.labels, &L.calibrated_pairs);
    return placed;
  }

 private:
  // The frames each centroid's 2-D track lasted as the image acquisition
  // counts them: 0 for one sitting on a spot images sat on for the static
  // reflections' min_frames (a reflection labels explain often enough to
  // clear it, or a marker standing still, which its label would hold).
  const CentroidLabels& AcquirableTracks(const FrameState& current) {
    acquirable_tracks_ = current.track_frames;
    for (size_t c = 0; c < loop_.spot_images.size() && c < acquirable_tracks_.size();
         ++c) {
      for (const int i : loop_.spot_images[c]) {
        if (i < static_cast<int>(acquirable_tracks_[c].size()))
          acquirable_tracks_[c][i] = 0;
      }
    }
    return acquirable_tracks_;
  }

  Loop& loop_;
  CentroidLabels acquirable_tracks_;
};

}  // namespace

SkeletonTracker::SkeletonTracker(const Capture& capture,
                                 const SkeletonDefinition& skeleton,
                                 const CalibrationModel& model,
                                 const SkeletonTrackerOptions& options)
    : capture_(capture), options_(options) {
  const std::string problem = options_.Check();
  CHECK(problem.empty()) << problem;
  for (const MarkerAttachment& marker : model.marker_model.markers) {
    labels_.push_back(marker.label);
  }
  loop_ = std::make_unique<Loop>(capture, skeleton, model, options_);
}

SkeletonTracker::~SkeletonTracker() = default;

const SkeletonTrackStats& SkeletonTracker::stats() const { return loop_->stats; }

void SkeletonTracker::SetTruthCentroids(const TruthCentroids& truth) {
  std::vector<int> camera_of_truth(truth.camera_names.size(), -1);
  for (size_t c = 0; c < truth.camera_names.size(); ++c) {
    camera_of_truth[c] = capture_.CameraIndex(truth.camera_names[c]);
  }
  std::vector<std::string> names;
  auto marker_index = [&names](const std::string& label) {
    for (size_t i = 0; i < names.size(); ++i) {
      if (names[i] == label) return static_cast<int>(i);
    }
    names.push_back(label);
    return static_cast<int>(names.size()) - 1;
  };
  auto& table = loop_->truth_marker;
  table.assign(capture_.NumFrames(),
               std::vector<std::vector<int>>(capture_.NumCameras()));
  for (const TruthCentroid& row : truth.rows) {
    if (row.frame < 0 || row.frame >= capture_.NumFrames()) continue;
    const int camera =
        row.camera >= 0 && row.camera < static_cast<int>(camera_of_truth.size())
            ? camera_of_truth[row.camera]
            : -1;
    if (camera < 0) continue;
    const TruthCentroidLabel label = ParseTruthCentroidLabel(row.label);
    table[row.frame][camera].push_back(
        label.kind == TruthCentroidKind::kMarker ? marker_index(label.markers[0]) : -1);
  }
}

TrackResult SkeletonTracker::Run(const std::vector<SeedMarker>& seed,
                                 const TrackProgressCallback& progress,
                                 const std::atomic<bool>* stop) {
  Loop& L = *loop_;
  L.Start(capture_.NumFrames());
  TrackController controller(capture_, labels_, options_.controller);
  std::vector<std::unique_ptr<TrackStep>> steps;
  steps.push_back(std::make_unique<PostureStep>(L));
  steps.push_back(std::make_unique<Track2dStep>());
  steps.push_back(std::make_unique<LinkedReconstructionStep>());
  steps.push_back(std::make_unique<PredictedReconstructionStep>());
  steps.push_back(std::make_unique<TrinocularStep>());
  steps.push_back(std::make_unique<SkeletonBinocularStep>(L));
  steps.push_back(std::make_unique<VisibilityStep>(L));
  steps.push_back(std::make_unique<MergeDuplicatesStep>());
  steps.push_back(std::make_unique<ForeignPairStep>());
  steps.push_back(std::make_unique<StaticReflectionStep>(L));
  steps.push_back(std::make_unique<FloorMirrorStep>(L));
  steps.push_back(std::make_unique<SeedStep>());
  steps.push_back(std::make_unique<IdentifyStep>(1));
  steps.push_back(std::make_unique<IdentifyStep>(2));
  steps.push_back(std::make_unique<OffBodyStep>(L));
  steps.push_back(std::make_unique<PartnerStep>(L));
  steps.push_back(std::make_unique<MonocularStep>(L));
  steps.push_back(std::make_unique<ClosestLimbStep>(L));
  steps.push_back(std::make_unique<BindStep>(L));
  steps.push_back(std::make_unique<PredictStep>(L));
  steps.push_back(std::make_unique<FitStep>(L));
  steps.push_back(std::make_unique<DiscoverStep>(L));
  steps.push_back(std::make_unique<PlaceStep>(L));
  controller.SetSteps(std::move(steps));

  TrackResult result = controller.Run(seed, progress, stop);
  report_ = controller.report();
  report_.mode = "skeleton";
  AppendSettings(SkeletonTrackerOptions::Registry(), options_, &report_.settings);
  AppendSettings(VisibilityOptions::Registry(), options_.visibility, &report_.settings);
  AppendSettings(InventoryOptions::Registry(), options_.inventory, &report_.settings);
  AppendSettings(DiscoveryOptions::Registry(), options_.discovery, &report_.settings);
  AppendSettings(StaticReflectionOptions::Registry(), options_.static_reflections,
                 &report_.settings);
  AppendSettings(GapFillOptions::Registry(), options_.gap_fill, &report_.settings);
  AppendSettings(FitterOptions::Registry(), options_.fitter, &report_.settings);

  // The inventory's sources and flags (the controller writes points only).
  for (int f = 0; f < result.num_frames; ++f) {
    for (int l = 0; l < result.NumLabels(); ++l) {
      const size_t at = static_cast<size_t>(f) * L.num_labels + l;
      LabelledPoint& out = result.At(f, l);
      switch (L.sources[at]) {
        case MarkerSource::kMonocular:
        case MarkerSource::kClosestLimb:
        case MarkerSource::kBound:
        case MarkerSource::kPredicted:
          out.source = L.sources[at];
          break;
        default:
          break;
      }
      if (L.stats.flags[at] != kFlagNone) out.flagged = true;
    }
  }
  // A discovered marker's run before its discovery was the same marker,
  // unlabelled then: labelled after the fact where nothing else was.
  for (const auto& [l, sighting] : L.discovered_earlier) {
    if (sighting.frame < 0 || sighting.frame >= result.num_frames) continue;
    LabelledPoint& out = result.At(sighting.frame, l);
    if (out.source != MarkerSource::kMissing) continue;
    out.position_mm = sighting.position_in_world_mm;
    out.source = MarkerSource::kClosestLimb;
    out.residual_px = sighting.residual_px;
    out.cameras.clear();
    out.centroids.clear();
    for (const CentroidRef& ref : sighting.centroids) {
      out.cameras.push_back(ref.camera);
      out.centroids.emplace_back(ref.camera, ref.index);
    }
    out.flagged = true;
    L.stats.flags[static_cast<size_t>(sighting.frame) * L.num_labels + l] |=
        kFlagDiscovered;
  }
  // Frames never reached keep no posture.
  L.stats.dofs.resize(result.num_frames);
  L.stats.fitted.resize(result.num_frames);
  L.stats.fit_rms_mm.resize(result.num_frames);
  L.stats.flags.resize(static_cast<size_t>(result.num_frames) * L.num_labels);

  // The placed runs filled from their measured sides, the correction turning
  // with the label's fitted segment.
  std::vector<Pose> poses(result.num_frames);
  auto segment_rotation = [&](int f, int l, Eigen::Matrix3d* rotation) {
    const Eigen::VectorXd& dofs = L.stats.dofs[f];
    if (dofs.size() != L.skeleton.NumDofs() || l >= L.num_labels) return false;
    if (poses[f].world_from_joint.empty()) {
      poses[f] = ComputePose(L.skeleton, dofs, L.bone_lengths_mm);
    }
    *rotation = SegmentRotation(L.skeleton, poses[f], L.marker_model.markers[l]);
    return true;
  };
  // Then the placed frames a free image's ray passes near go onto it, and
  // the runs between those are filled again.
  std::vector<uint8_t> filled(result.points.size(), 0);
  std::vector<uint8_t> snapped(result.points.size(), 0);
  const std::optional<FloorPlane> floor = controller.floor();
  L.stats.gap_fill = FillPlacedRuns(options_.gap_fill, capture_.cameras, capture_.frames,
                                    &result, segment_rotation, &filled, &snapped,
                                    floor ? &*floor : nullptr, report_.floor_frame);
  for (size_t at = 0; at < filled.size(); ++at) {
    if (filled[at]) L.stats.flags[at] |= kFlagGapFilled;
    if (snapped[at]) L.stats.flags[at] |= kFlagRaySnapped;
  }
  return result;
}

void WriteSkeletonTrackReportJson(const std::filesystem::path& path,
                                  const TrackReport& report,
                                  const SkeletonTrackStats& stats,
                                  const std::vector<std::string>& labels) {
  WriteTrackReportJson(path, report);
  nlohmann::json json = nlohmann::json::parse(ReadFileToString(path));
  nlohmann::json skeleton;
  const VisibilityStats& v = stats.visibility;
  skeleton["visibility"] = {
      {"points_tested", v.points_tested},
      {"points_untested", v.points_untested},
      {"points_accepted", v.points_accepted},
      {"points_replaced", v.points_replaced},
      {"points_rejected", v.points_rejected},
      {"views_tested", v.views_tested},
      {"views_accepted", v.views_accepted},
      {"views_rejected_visibility", v.views_rejected_visibility},
      {"views_rejected_occlusion", v.views_rejected_occlusion},
  };
  if (stats.stereo_scored) {
    auto score = [](const StereoMatchCounts& c) {
      return nlohmann::json{
          {"points", c.points},
          {"correct", c.correct},
          {"fraction", c.points > 0 ? double(c.correct) / c.points : 0.0}};
    };
    skeleton["stereo_matches"] = {{"without_tests", score(stats.without_tests)},
                                  {"with_tests", score(stats.with_tests)}};
  }
  skeleton["static_reflections"] = {{"images_held", stats.reflections.images_held},
                                    {"points_dropped", stats.reflections.points_dropped}};
  if (stats.stereo_scored)
    skeleton["static_reflections"]["marker_images_held"] =
        stats.reflections.marker_images_held;
  const InventoryStepStats& s = stats.inventory;
  skeleton["inventory"] = {
      {"off_body_rejected", s.envelope_rejected},
      {"monocular", s.monocular},
      {"closest_limb", s.closest_limb},
      {"rigidity_failures", s.rigidity_failures},
      {"agreement_failures", s.agreement_failures},
      {"bound", s.bound},
      {"predicted", s.predicted},
      {"model_placed", s.model_placed},
      {"ray_placed", s.ray_placed},
      {"still_missing", s.still_missing},
      {"fit_rejected", s.fit_rejected},
      {"fit_identified", s.fit_identified},
  };
  nlohmann::json discovered = nlohmann::json::array();
  for (const SkeletonTrackStats::Discovered& d : stats.discovered) {
    discovered.push_back({{"label", labels[d.label]},
                          {"frame", d.frame},
                          {"labelled_from_frame", d.first_frame},
                          {"distance_to_joint_mm", d.distance_mm},
                          {"distance_spread_mm", d.spread_mm}});
  }
  skeleton["discovered"] = std::move(discovered);
  skeleton["gap_fill"] = {{"runs_interpolated", stats.gap_fill.runs_interpolated},
                          {"runs_corrected", stats.gap_fill.runs_corrected},
                          {"runs_rigid", stats.gap_fill.runs_rigid},
                          {"frames_filled", stats.gap_fill.frames_filled},
                          {"frames_kept_apart", stats.gap_fill.frames_kept_apart},
                          {"frames_snapped", stats.gap_fill.frames_snapped},
                          {"runs_refilled", stats.gap_fill.runs_refilled}};
  skeleton["fit_seconds"] = stats.fit_seconds;
  skeleton["dof_names"] = stats.dof_names;
  nlohmann::json dofs = nlohmann::json::array();
  nlohmann::json rms = nlohmann::json::array();
  for (size_t f = 0; f < stats.dofs.size(); ++f) {
    nlohmann::json row = nlohmann::json::array();
    for (int d = 0; d < stats.dofs[f].size(); ++d) row.push_back(stats.dofs[f][d]);
    dofs.push_back(std::move(row));
    if (std::isfinite(stats.fit_rms_mm[f])) {
      rms.push_back(stats.fit_rms_mm[f]);
    } else {
      rms.push_back(nullptr);
    }
  }
  skeleton["dofs"] = std::move(dofs);  // Fig. 12: [frame][dof], mm and rad
  skeleton["fitted"] = stats.fitted;
  skeleton["fit_rms_mm"] = std::move(rms);
  // Doubtful labels per frame: {frame, label, flags}.
  nlohmann::json flagged = nlohmann::json::array();
  for (size_t at = 0; at < stats.flags.size(); ++at) {
    if (stats.flags[at] == kFlagNone || stats.num_labels == 0) continue;
    const size_t f = at / stats.num_labels;
    const size_t l = at % stats.num_labels;
    flagged.push_back({{"frame", f},
                       {"label", l < labels.size() ? labels[l] : std::to_string(l)},
                       {"flags", FlagsToString(stats.flags[at])}});
  }
  skeleton["flagged"] = std::move(flagged);
  json["skeleton"] = std::move(skeleton);
  WriteFileAtomically(path, json.dump(2) + "\n");
}

}  // namespace skeltrack
