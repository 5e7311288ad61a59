#include "core/tracking/track_controller.h"

#include <glog/logging.h>

#include <fmt/format.h>
#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>

#include "core/tracking/track_steps.h"

namespace skeltrack {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace

CameraRefinement RefineCaptureCameras(const TrackControllerOptions& options,
                                      Capture* capture) {
  CameraRefinement refinement =
      RefineCameraPoses(capture->cameras, capture->frames, options.reconstruction,
                        options.camera_refinement);
  if (refinement.applied) capture->cameras = refinement.cameras;
  return refinement;
}

std::string TrackControllerOptions::Check() const {
  for (const std::string& problem :
       {Registry().Check(*this), reconstruction.Check(), tracking_2d.Check(),
        tracking_3d.Check(), camera_refinement.Check()}) {
    if (!problem.empty()) return problem;
  }
  return "";
}

const OptionRegistry<TrackControllerOptions>& TrackControllerOptions::Registry() {
  using O = TrackControllerOptions;
  static const OptionRegistry<O> registry{{
      {"seed-tolerance",
       "A seed marker attaches to the nearest reconstructed marker within this distance",
       "mm", &O::seed_tolerance_mm, 0.01, 10000.0},
      {"use-2d-links", "Build 3-D points directly from 2-D links into the frame", "",
       &O::use_2d_links, 0.0, 1.0},
      {"use-prediction", "Build 3-D points near the tracking prediction before matching",
       "", &O::use_prediction, 0.0, 1.0},
      {"binocular-fallback",
       "Binocular reconstruction when 3-D points are fewer than the markers worn", "",
       &O::binocular_fallback, 0.0, 1.0},
  }};
  return registry;
}

int FrameState::AddPoint(ReconstructedPoint point, int hint) {
  const int index = Reconstructor::AddPoint(std::move(point), &points, &owners);
  hint_label.resize(points.size(), -1);
  hint_label[index] = hint;
  label_of_point.resize(points.size(), -1);
  return index;
}

void FrameState::SyncSizes() {
  hint_label.resize(points.size(), -1);
  label_of_point.resize(points.size(), -1);
}

void FrameState::RemapPoints(const std::vector<int>& old_to_new) {
  const size_t n = points.size();
  std::vector<int> new_hint(n, -1), new_label(n, -1);
  for (size_t old = 0; old < old_to_new.size(); ++old) {
    const int p = old_to_new[old];
    if (p < 0) continue;  // removed
    if (old < hint_label.size() && hint_label[old] >= 0) {
      // Two hints merged into one point cancel: neither is certain.
      new_hint[p] =
          (new_hint[p] < 0 || new_hint[p] == hint_label[old]) ? hint_label[old] : -1;
    }
    if (old < label_of_point.size() && label_of_point[old] >= 0) {
      new_label[p] = label_of_point[old];
    }
  }
  hint_label = std::move(new_hint);
  label_of_point = std::move(new_label);
  for (int& p : point_of_label) {
    if (p >= 0) p = old_to_new[p];
  }
}

TrackController::TrackController(const Capture& capture, std::vector<std::string> labels,
                                 const TrackControllerOptions& options)
    : capture_(capture),
      labels_(std::move(labels)),
      options_(options),
      reconstructor_(capture.cameras, options.reconstruction),
      tracker_2d_(options.tracking_2d),
      steps_(MakeBaselineSteps()) {
  const std::string problem = options_.Check();
  CHECK(problem.empty()) << problem;
}

void TrackController::SetSteps(std::vector<std::unique_ptr<TrackStep>> steps) {
  steps_ = std::move(steps);
}

FrameState TrackController::MakeFrameState(int frame,
                                           FrameObservations observations) const {
  FrameState state;
  state.frame = frame;
  state.observations = std::move(observations);
  state.owners = state.observations.EmptyOwners();
  state.point_of_label.assign(labels_.size(), -1);
  state.flagged.assign(labels_.size(), false);
  return state;
}

void TrackController::WriteFrame(const FrameState& state, TrackResult* result) const {
  for (int label = 0; label < static_cast<int>(labels_.size()); ++label) {
    LabelledPoint& out = result->At(state.frame, label);
    const int p = state.point_of_label[label];
    if (p < 0) continue;  // missing
    const ReconstructedPoint& point = state.points[p];
    out.position_mm = point.position_in_world_mm;
    out.residual_px = point.residual_px;
    // Source: >= 3 cameras is trinocular however the point was found; two
    // cameras are binocular (stereo fallback, to confirm) or tracked.
    if (point.NumCameras() >= 3) {
      out.source = MarkerSource::kTrinocular;
    } else if (point.origin == PointOrigin::kBinocular) {
      out.source = MarkerSource::kBinocular;
    } else {
      out.source = MarkerSource::kTracked;
    }
    out.flagged = state.flagged[label] || point.NumCameras() < 3;
    // One allocation each instead of the growth steps of push_back.
    out.cameras.reserve(point.centroids.size());
    out.centroids.reserve(point.centroids.size());
    for (const CentroidRef& ref : point.centroids) {
      out.cameras.push_back(ref.camera);
      out.centroids.emplace_back(ref.camera, ref.index);
    }
  }
}

void TrackController::SampleResiduals(const FrameState& state,
                                      std::vector<std::vector<float>>* samples) const {
  // Leave one out: each camera of a point against the point the others make
  // (a camera off by a few pixels still joins points, and within the point
  // its own error is shared out among the cameras).
  struct Line {
    int camera, index;
    Eigen::Matrix3d across;  // I - d d^T
    Eigen::Vector3d pull;    // across * origin
  };
  std::vector<Line> lines;
  for (size_t p = 0; p < state.points.size(); ++p) {
    const ReconstructedPoint& point = state.points[p];
    if (point.NumCameras() < 3 || p >= state.label_of_point.size() ||
        state.label_of_point[p] < 0)
      continue;
    lines.clear();
    Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (const CentroidRef& ref : point.centroids) {
      const Camera& camera = capture_.cameras[ref.camera];
      const Eigen::Vector2d& n = state.observations.normalized[ref.camera][ref.index];
      const Eigen::Vector3d d = (camera.cam_from_world_rotation.transpose() *
                                 Eigen::Vector3d(n.x(), n.y(), 1.0))
                                    .normalized();
      Line line{ref.camera, ref.index, Eigen::Matrix3d::Identity() - d * d.transpose(),
                Eigen::Vector3d::Zero()};
      line.pull = line.across * camera.CenterInWorld();
      a += line.across;
      b += line.pull;
      lines.push_back(line);
    }
    // A camera the point does not use but whose nearest image lies close to
    // its projection: too far off to join points (a camera moved by more
    // than the tolerances) it would otherwise show nothing.
    for (int c = 0; c < static_cast<int>(capture_.cameras.size()); ++c) {
      std::vector<float>& of = (*samples)[c];
      if (of.size() >= kMaxResidualSamples ||
          std::any_of(point.centroids.begin(), point.centroids.end(),
                      [c](const CentroidRef& r) { return r.camera == c; }))
        continue;
      const std::optional<Eigen::Vector2d> at =
          capture_.cameras[c].Project(point.position_in_world_mm);
      if (!at || !capture_.cameras[c].InImage(*at)) continue;
      const int nearest = state.observations.pixel_index[c].Nearest(
          *at, kUnusedImagePx, [](int) { return true; });
      if (nearest >= 0) {
        of.push_back(
            static_cast<float>((*at - state.observations.pixels[c][nearest]).norm()));
      }
    }
    for (const Line& left_out : lines) {
      std::vector<float>& of = (*samples)[left_out.camera];
      if (of.size() >= kMaxResidualSamples) continue;
      const Eigen::Vector3d x = (a - left_out.across).ldlt().solve(b - left_out.pull);
      const std::optional<Eigen::Vector2d> at =
          capture_.cameras[left_out.camera].Project(x);
      if (at && at->allFinite()) {
        of.push_back(static_cast<float>(
            (*at - state.observations.pixels[left_out.camera][left_out.index]).norm()));
      }
    }
  }
}

TrackResult TrackController::Run(const std::vector<SeedMarker>& seed,
                                 const TrackProgressCallback& progress,
                                 const std::atomic<bool>* stop) {
  const Clock::time_point start = Clock::now();
  const int num_frames = capture_.NumFrames();
  const int num_labels = static_cast<int>(labels_.size());
  Tracker3d tracker_3d(num_labels, options_.tracking_3d);

  // A shiny floor mirrors the markers near it: once their mirror images
  // give its height, points below it are not reconstructed.
  reconstructor_.SetFloor(std::nullopt);
  std::optional<FloorLearner> floor_learner;
  if (options_.reconstruction.floor_margin_mm > 0.0) {
    if (const std::optional<Eigen::Vector3d> up = WorldUpFromCameras(capture_.cameras))
      floor_learner.emplace(*up);
  }
  report_ = TrackReport{};
  for (const Camera& camera : capture_.cameras)
    report_.camera_names.push_back(camera.name);
  report_.mode = "no-skeleton";
  report_.num_frames = num_frames;
  for (const auto& step : steps_) report_.step_names.emplace_back(step->Name());
  report_.step_seconds.assign(steps_.size(), 0.0);
  AppendSettings(TrackControllerOptions::Registry(), options_, &report_.settings);
  AppendSettings(ReconstructionOptions::Registry(), options_.reconstruction,
                 &report_.settings);
  AppendSettings(Tracking2dOptions::Registry(), options_.tracking_2d, &report_.settings);
  AppendSettings(Tracking3dOptions::Registry(), options_.tracking_3d, &report_.settings);
  AppendSettings(CameraRefinementOptions::Registry(), options_.camera_refinement,
                 &report_.settings);
  for (const std::string& label : labels_) {
    bool seeded = false;
    for (const SeedMarker& s : seed) seeded = seeded || s.label == label;
    if (!seeded) report_.labels_not_seeded.push_back(label);
  }

  TrackResult result;
  result.labels = labels_;
  for (const Camera& camera : capture_.cameras)
    result.camera_names.push_back(camera.name);
  result.frame_rate_hz = capture_.frame_rate_hz;
  result.Resize(num_frames);

  // The window: f-2, f-1, f and the look-ahead f+1 (observations only).
  std::vector<std::vector<float>> residual_samples(capture_.cameras.size());
  std::unique_ptr<FrameState> before_previous, previous;
  std::unique_ptr<FrameObservations> next;
  int done = 0;
  for (int f = 0; f < num_frames; ++f) {
    if (stop != nullptr && stop->load()) {
      report_.stopped = true;
      break;
    }
    // The look-ahead prepared in the previous iteration becomes the frame.
    auto current = std::make_unique<FrameState>(MakeFrameState(
        f, next != nullptr
               ? std::move(*next)
               : MakeFrameObservations(capture_.cameras, capture_.frames[f], f)));
    next.reset();
    if (f + 1 < num_frames) {
      next = std::make_unique<FrameObservations>(
          MakeFrameObservations(capture_.cameras, capture_.frames[f + 1], f + 1));
    }
    TrackContext context{reconstructor_, tracker_2d_, tracker_3d, options_,
                         num_labels,     labels_,     seed,       before_previous.get(),
                         previous.get(), *current,    next.get(), report_};
    std::vector<int> counts(steps_.size(), 0);
    for (size_t s = 0; s < steps_.size(); ++s) {
      const Clock::time_point step_start = Clock::now();
      counts[s] = steps_[s]->Run(context);
      current->SyncSizes();
      report_.step_seconds[s] += SecondsSince(step_start);
    }
    int identified = 0, flagged = 0;
    for (int label = 0; label < num_labels; ++label) {
      const int p = current->point_of_label[label];
      if (p < 0) continue;
      ++identified;
      tracker_3d.Record(label, f, current->points[p].position_in_world_mm);
      if (current->flagged[label] || current->points[p].NumCameras() < 3) ++flagged;
    }
    for (int label : tracker_3d.EndFrame(f)) report_.lost.emplace_back(labels_[label], f);
    if (floor_learner && !floor_learner->Floor()) {
      floor_learner->Observe(current->points);
      if (const std::optional<FloorPlane>& floor = floor_learner->Floor()) {
        reconstructor_.SetFloor(floor);
        report_.floor_frame = f;
        report_.floor_height_mm = floor->height_mm;
        LOG(INFO) << "frame " << f << ": a shiny floor at " << floor->height_mm
                  << " mm mirrors markers; points below it are left out";
      }
    }
    if (f % kResidualSampleFrames == 0) SampleResiduals(*current, &residual_samples);
    report_.counts.push_back(std::move(counts));
    report_.centroids.push_back(current->observations.TotalCentroids());
    report_.points.push_back(static_cast<int>(current->points.size()));
    report_.identified.push_back(identified);
    report_.flagged.push_back(flagged);
    WriteFrame(*current, &result);
    before_previous = std::move(previous);
    previous = std::move(current);
    ++done;
    if (progress) progress(done, num_frames);
  }
  report_.frames_processed = done;
  {
    std::vector<std::string> names;
    for (const Camera& camera : capture_.cameras) names.push_back(camera.name);
    report_.camera_residuals = SummariseCameraResiduals(names, &residual_samples);
    for (const std::string& note : SuspectCameraNotes(report_)) LOG(WARNING) << note;
  }
  if (done < num_frames) {
    // Keep only what was done.
    result.num_frames = done;
    result.points.resize(static_cast<size_t>(done) * labels_.size());
  }
  report_.total_seconds = SecondsSince(start);
  return result;
}

}  // namespace skeltrack
