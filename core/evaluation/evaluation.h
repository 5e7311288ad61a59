#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/io/capture.h"
#include "core/io/marker_trajectories.h"
#include "core/io/track_result.h"
#include "core/io/truth.h"
#include "core/util/option_registry.h"

namespace skeltrack {

// How a track result is scored against a simulator's truth.
struct EvaluationOptions {
  // A labelled position within this distance of its marker's truth is correct, mm.
  double tolerance_mm = 15.0;
  // A wrong position that re-projects this close to ghost centroids in at
  // least `ghost_min_cameras` cameras is a ghost row, px.
  double ghost_tolerance_px = 3.0;
  int ghost_min_cameras = 2;

  static const OptionRegistry<EvaluationOptions>& Registry();
  std::string Check() const;
};

// The verdict on one (frame, label) of a track result.
enum class FrameOutcome {
  kCorrect,  // within tolerance of the label's own truth
  kMissing,  // truth exists, the result has no position
  kWrong,    // a position near nothing known
  kSwap,     // a position within tolerance of another marker's truth
  kGhost,    // a position on a ghost reflection
  kNoTruth,  // the result has a position where truth has none (a gap of the trial)
  kAbsent,   // neither has a position (a gap, correctly left empty)
};
std::string_view ToString(FrameOutcome outcome);

// Counts of outcomes.
struct OutcomeCounts {
  int64_t correct = 0;
  int64_t missing = 0;
  int64_t wrong = 0;
  int64_t swap = 0;
  int64_t ghost = 0;
  int64_t no_truth = 0;
  int64_t absent = 0;

  void Add(FrameOutcome outcome);
  // Rows where truth exists (correct + missing + wrong + swap + ghost).
  int64_t Scored() const { return correct + missing + wrong + swap + ghost; }
  // Rows with a position in the result.
  int64_t Placed() const { return correct + wrong + swap + ghost + no_truth; }
};

// Per label of the result.
struct LabelEvaluation {
  std::string label;
  bool in_truth = true;
  OutcomeCounts counts;
  // Frames from frame 0 until the first frame where the label is not correct
  // (frames without truth neither break nor extend it): Herda et al. Fig. 9/10.
  int unbroken_frames = 0;
  double accuracy = 0.0;  // correct / scored
};

// Stereo matching scored on the result's recorded centroids
// (LabelledPoint::centroids) against truth/centroids.csv.
struct StereoEvaluation {
  int64_t points = 0;          // placed points that record their centroids
  int64_t centroids = 0;       // centroid references
  int64_t consistent = 0;      // every centroid from one and the same marker
  int64_t right_marker = 0;    // consistent, and that marker is the point's label
  int64_t mixed = 0;           // centroids from different markers
  int64_t with_ghost = 0;      // at least one ghost centroid
  int64_t with_merged = 0;     // at least one merged blob
  int64_t bad_references = 0;  // a centroid index that does not exist in the capture
  double consistency = 0.0;    // consistent / points
};

// A calibration model scored against truth/subject.json.
struct ModelEvaluation {
  bool available = false;
  std::string note;  // why not, or what was compared
  struct Item {
    std::string name;
    double truth = 0.0;
    double model = 0.0;
    double error = 0.0;  // model - truth (mm)
  };
  std::vector<Item> bones;             // bone lengths, mm
  std::vector<Item> marker_distances;  // marker-to-joint distances, mm
  double bone_rms_mm = 0.0;
  double bone_max_mm = 0.0;
  double marker_distance_rms_mm = 0.0;
  double marker_distance_max_mm = 0.0;
  // Joint-centre error (mm): per segment with 3 or more markers, where the
  // model puts the segment's origin joint once its marker offsets are
  // aligned onto the truth's (SegmentOriginError in model_scoring.h); RMS
  // over segments. Per-frame joint centres: ScoreJointCentres.
  double joint_centre_rms_mm = 0.0;
  int joint_centre_samples = 0;  // segments compared
  // Model markers the calibration never saw (has_distance false), not scored.
  int markers_not_calibrated = 0;
};

// The scores of one track result.
struct Evaluation {
  int num_frames = 0;
  EvaluationOptions options;
  OutcomeCounts overall;
  double accuracy = 0.0;  // correct / scored
  // Indexed by MarkerSource (kTrinocular .. kMissing).
  std::array<OutcomeCounts, 9> by_source{};
  std::vector<LabelEvaluation> labels;
  // unbroken_curve[f]: fraction of labels whose trajectory is unbroken
  // through frame f (Herda et al. Fig. 10).
  std::vector<double> unbroken_curve;
  double mean_unbroken_fraction = 0.0;  // mean of unbroken_frames / num_frames
  std::vector<std::string> truth_labels_not_in_result;
  std::optional<StereoEvaluation> stereo;  // when the result records centroids
  ModelEvaluation model;
};

// Scores `result` against the truth trajectories (frame f of the result is
// frame f of the truth; labels matched after any "subject:" prefix). Ghost
// rows and stereo matches need the truth centroids and the capture's cameras
// (either may be null; then those parts are skipped).
Evaluation Evaluate(const TrackResult& result, const MarkerTrajectories& truth,
                    const TruthCentroids* truth_centroids, const Capture* capture,
                    const EvaluationOptions& options);

// The outcome of one (frame, label) as Evaluate decides it (for tests and the
// studio's review queue).
FrameOutcome ClassifyFrame(const TrackResult& result, int frame, int label,
                           const MarkerTrajectories& truth, int truth_label,
                           const EvaluationOptions& options);

// Scores a calibration MODEL.json (core/calibration) against a subject truth
// (truth/subject.json). Bone lengths are matched by bone name
// (skeleton.bone_lengths_mm), marker-to-joint distances and offsets by label
// (markers[]: distance_to_joint_mm, offset_in_segment_mm from the segment's
// origin joint). Unknown layouts give available = false with a note, never a throw.
ModelEvaluation EvaluateModel(const nlohmann::json& model,
                              const nlohmann::json& subject_truth);

// The evaluation as JSON (evaluation.json).
nlohmann::json ToJson(const Evaluation& evaluation);
// A human-readable table of the headline numbers.
std::string FormatEvaluationTable(const Evaluation& evaluation);

// Several runs on one capture side by side (issue 6: `track --model` against
// `--no-skeleton`): one row per label (labels of the first run, then any the
// others add) and a total row; per run its accuracy, swapped, ghost and
// missing label-frames. `names` label the runs' columns (same size as `runs`).
std::string FormatComparisonTable(const std::vector<std::string>& names,
                                  const std::vector<Evaluation>& runs);

}  // namespace skeltrack
