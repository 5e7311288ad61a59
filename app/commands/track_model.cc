#include "app/commands/track_model.h"

#include <fmt/format.h>

#include <filesystem>
#include <ostream>

#include "app/commands/option_flags.h"
#include "core/calibration/calibration_model.h"
#include "core/io/c3d.h"
#include "core/io/capture.h"
#include "core/io/markerset.h"
#include "core/io/trajectory_io.h"
#include "core/io/truth.h"
#include "core/skeleton/bvh.h"
#include "core/util/error.h"

namespace skeltrack {

int RunTrackWithModel(const TrackCommandOptions& options, std::ostream& out,
                      std::ostream& err, const std::atomic<bool>* stop,
                      const TrackProgressCallback& progress) {
  if (options.model.empty()) {
    throw InputError("", 0, "--model", "MODEL.json is required without --no-skeleton");
  }
  const SkeletonDefinition& skeleton = DefaultSkeleton();
  const CalibrationModel model = LoadModel(options.model, skeleton);
  if (model.marker_model.NumMarkers() == 0) {
    throw InputError(options.model, 0, "markers", "the model has no markers");
  }
  Capture capture = LoadCapture(options.capture);
  if (capture.NumFrames() == 0) {
    throw InputError(options.capture, 0, "centroids", "the capture has no frames");
  }
  SkeletonTrackerOptions tracker_options = options.skeleton;
  tracker_options.controller = options.tracking;
  if (const std::string problem = tracker_options.Check(); !problem.empty()) {
    throw InputError("", 0, "", problem);
  }
  const CameraRefinement refinement = RefineCaptureCameras(options.tracking, &capture);
  for (const std::string& note : CameraRefinementNotes(refinement, capture.cameras))
    err << "skeltrack track: " << note << "\n";
  SkeletonTracker tracker(capture, skeleton, model, tracker_options);
  const std::vector<std::string>& labels = tracker.labels();
  // A simulated capture's truth scores the stereo matches (Herda et al.
  // Fig. 8) and the static-reflection mask in report.json; nothing else
  // reads it.
  const std::filesystem::path truth_centroids =
      std::filesystem::path(options.capture) / "truth" / "centroids.csv";
  if (std::filesystem::exists(truth_centroids)) {
    std::vector<std::string> names;
    for (const Camera& c : capture.cameras) names.push_back(c.name);
    tracker.SetTruthCentroids(ReadTruthCentroids(truth_centroids, names));
  }

  if (!options.markerset.empty()) {
    const MarkerSet markerset = LoadMarkerSet(options.markerset);
    for (const std::string& label : labels) {
      if (markerset.Find(label) < 0) {
        throw InputError(
            options.markerset, 0, "markers",
            fmt::format("the model's marker '{}' is not in the marker set", label));
      }
    }
  }
  std::string seed_note;
  std::vector<SeedMarker> seed =
      LoadSeedForCapture(options.seed, capture.mm_per_unit, &seed_note);
  if (!seed_note.empty()) err << "skeltrack track: warning: " << seed_note << "\n";
  for (size_t s = 0; s < seed.size(); ++s) {
    const int m = model.marker_model.Find(seed[s].label);
    if (m < 0) {
      throw InputError(
          options.seed, static_cast<int>(s) + 2, "label",
          fmt::format("'{}' is not a marker of {}", seed[s].label, options.model));
    }
    seed[s].label = labels[m];
  }

  const TrackResult result = tracker.Run(seed, progress, stop);
  TrackReport report = tracker.report();
  report.camera_refinement = refinement;
  const SkeletonTrackStats& stats = tracker.stats();
  for (const std::string& label : report.seeds_not_found) {
    err << fmt::format(
        "skeltrack track: seed {}: no reconstructed marker within {} mm in frame 0; the "
        "skeleton inventory looks for it from then on\n",
        label, tracker_options.controller.seed_tolerance_mm);
  }

  for (const std::string& note : SuspectCameraNotes(report))
    err << "skeltrack track: warning: " << note << "\n";
  for (const SkeletonTrackStats::Discovered& d : stats.discovered) {
    err << fmt::format(
        "skeltrack track: {} (in no seed, never measured by calibration) found in frame "
        "{} ({:.1f} mm from its joint), labelled from frame {}; flagged for review\n",
        labels[d.label], d.frame, d.distance_mm, d.first_frame);
  }

  const std::filesystem::path dir(options.output);
  std::filesystem::create_directories(dir);
  WriteMarkersCsv(dir / "markers.csv", result);
  WriteC3d(dir / "labelled.c3d", TrajectoriesFromTrackResult(result));
  WriteSkeletonTrackReportJson(dir / "report.json", report, stats, labels);
  if (refinement.applied) WriteRefinedCalibration(dir, capture);
  // The fitted motion; frames before the first fit hold the first fitted posture.
  std::vector<Eigen::VectorXd> motion = stats.dofs;
  Eigen::VectorXd first;
  for (const Eigen::VectorXd& dofs : motion) {
    if (dofs.size() > 0) {
      first = dofs;
      break;
    }
  }
  if (first.size() == 0) first = RestDofs(skeleton);
  for (Eigen::VectorXd& dofs : motion) {
    if (dofs.size() == 0) dofs = first;
    first = dofs;
  }
  WriteBvh(dir / "skeleton.bvh", skeleton, model.BoneLengths(skeleton), motion,
           1.0 / capture.frame_rate_hz);

  long long placed = 0, flagged = 0;
  for (const LabelledPoint& point : result.points) {
    if (point.source != MarkerSource::kMissing) ++placed;
    if (point.flagged) ++flagged;
  }
  const long long total = static_cast<long long>(result.num_frames) * labels.size();
  const InventoryStepStats& inventory = stats.inventory;
  out << fmt::format(
      "tracked {} of {} frames ({}) with the skeleton, {} labels: {:.2f} % of "
      "label-frames "
      "placed, {:.2f} % flagged (monocular {}, closest limb {}, bound {}, predicted {}, "
      "placed by the model {}); {:.2f} s ({:.0f} frames/s); wrote {}\n",
      report.frames_processed, report.num_frames, report.stopped ? "stopped" : "complete",
      labels.size(), total > 0 ? 100.0 * placed / total : 0.0,
      total > 0 ? 100.0 * flagged / total : 0.0, inventory.monocular,
      inventory.closest_limb, inventory.bound, inventory.predicted,
      inventory.model_placed, report.total_seconds,
      report.total_seconds > 0 ? report.frames_processed / report.total_seconds : 0.0,
      dir.string());
  return report.stopped ? 130 : 0;
}

void AddSkeletonTrackOptions(CLI::App* sub, SkeletonTrackerOptions* options) {
  AddRegistryOptions(sub, SkeletonTrackerOptions::Registry(), options,
                     "Skeleton tracking");
  AddRegistryOptions(sub, VisibilityOptions::Registry(), &options->visibility,
                     "Visibility and occlusion tests");
  AddRegistryOptions(sub, InventoryOptions::Registry(), &options->inventory,
                     "Marker inventory");
  AddRegistryOptions(sub, DiscoveryOptions::Registry(), &options->discovery,
                     "Discovery of unlabelled markers");
  AddRegistryOptions(sub, StaticReflectionOptions::Registry(),
                     &options->static_reflections, "Static reflections");
  AddRegistryOptions(sub, GapFillOptions::Registry(), &options->gap_fill,
                     "Filling placed runs");
  AddRegistryOptions(sub, FitterOptions::Registry(), &options->fitter, "Skeleton fit");
}

}  // namespace skeltrack
