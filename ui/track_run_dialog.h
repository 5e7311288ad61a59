#pragma once

#include <QDialog>
#include <QFutureWatcher>
#include <atomic>
#include <filesystem>
#include <memory>

#include "app/commands/calibrate.h"
#include "core/pipeline/skeleton_tracker.h"
#include "core/tracking/track_controller.h"
#include "ui/studio_data.h"

class QLabel;
class QLineEdit;
class QPlainTextEdit;
class QProgressBar;
class QPushButton;

namespace skeltrack::ui {

// What the run dialog runs.
enum class RunKind {
  kTrack,       // `track --no-skeleton`: core/tracking TrackController
  kTrackModel,  // `track --model`: core/pipeline SkeletonTracker
  kCalibrate,   // `calibrate`: tracked without skeleton, then core/calibration
};
std::string ToString(RunKind kind);

// What a run needs: the capture, the marker set and seed, where to write, and
// the engine's options.
struct TrackRunRequest {
  RunKind kind = RunKind::kTrack;
  std::filesystem::path markerset;
  std::filesystem::path seed;
  // kTrack, kTrackModel: markers.csv, labelled.c3d, report.json (and
  // skeleton.bvh) here. kCalibrate: OUT/track (the tracked calibration
  // motion), OUT/MODEL.json and OUT/report.
  std::filesystem::path output_dir;
  std::filesystem::path model;  // kTrackModel: MODEL.json
  TrackControllerOptions options;
  SkeletonTrackerOptions skeleton;    // kTrackModel (its controller is `options`)
  CalibrateCommandOptions calibrate;  // kCalibrate: frames and calibration options
};

// Progress published by the worker (a value, sent through a queued call).
struct TrackRunProgress {
  int frames_done = 0;
  int num_frames = 0;  // 0: a phase without frame counts (busy)
  double frames_per_s = 0.0;
  QString phase;  // "tracking", "calibrating", ...
};

// What a finished run produced: the result snapshot (also written to
// output_dir as markers.csv, labelled.c3d and report.json), or the error.
struct TrackRunOutcome {
  std::shared_ptr<const ResultSnapshot> result;
  bool stopped = false;
  int frames_done = 0;
  double seconds = 0.0;
  QString log;    // the engine's summary (seeds not found, lost markers)
  QString error;  // non-empty on failure
  std::filesystem::path model_path;  // kCalibrate: the MODEL.json written
};

// Runs core's TrackController (no skeleton, Herda 2.2-2.3) over a capture
// and writes its outputs; safe on a worker thread. `progress` is called from
// that thread at most every ~50 ms; `stop` ends the run between frames.
TrackRunOutcome RunTrackJob(std::shared_ptr<const CaptureSnapshot> capture,
                            const TrackRunRequest& request,
                            const std::function<void(const TrackRunProgress&)>& progress,
                            const std::atomic<bool>* stop);

// Runs `track --model` (app/commands RunTrackWithModel: core's
// SkeletonTracker, Herda et al. 2.2.3 and 2.4) and loads what it wrote; safe
// on a worker thread, progress and stop as RunTrackJob.
TrackRunOutcome RunModelTrackJob(
    std::shared_ptr<const CaptureSnapshot> capture, const TrackRunRequest& request,
    const std::function<void(const TrackRunProgress&)>& progress,
    const std::atomic<bool>* stop);

// Runs `calibrate` on a capture: tracked without a skeleton (RunTrackJob into
// OUT/track, progress and stop per frame) and calibrated from those
// trajectories (app/commands RunCalibrate --markers: Herda et al. 3.1-3.3)
// into OUT/MODEL.json and OUT/report. `stop` ends the tracking between
// frames and the calibration between joints, frames and solver iterations
// (core Calibrate's stop flag); a stopped run writes no MODEL.json.
TrackRunOutcome RunCalibrateJob(
    std::shared_ptr<const CaptureSnapshot> capture, const TrackRunRequest& request,
    const std::function<void(const TrackRunProgress&)>& progress,
    const std::atomic<bool>* stop);

// The job of request.kind.
TrackRunOutcome RunJob(std::shared_ptr<const CaptureSnapshot> capture,
                       const TrackRunRequest& request,
                       const std::function<void(const TrackRunProgress&)>& progress,
                       const std::atomic<bool>* stop);

// The run dialog for `track`, `track --model` and `calibrate`: the options
// of the engine stages involved from their registries, the files, a progress
// bar with frames/s, Cancel (the controller's stop flag) and a log pane.
// Finished() hands a track result to the main window, Calibrated() a model.
class TrackRunDialog : public QDialog {
  Q_OBJECT

 public:
  TrackRunDialog(std::shared_ptr<const CaptureSnapshot> capture,
                 RunKind kind = RunKind::kTrack, QWidget* parent = nullptr);
  ~TrackRunDialog() override;

  // Starts the run (as the Run button does).
  void Start();
  void Cancel();
  bool running() const;
  TrackRunRequest& request() { return request_; }
  // The last run's outcome (tests read it after Done()).
  const TrackRunOutcome& outcome() const { return outcome_; }

 signals:
  void Finished(std::shared_ptr<const ResultSnapshot> result);
  void Calibrated(const QString& model_path);
  // Any run ended (ok: no error).
  void Done(bool ok);
  // The run entered a phase ("tracking", "calibrating: global fit", ...).
  void PhaseChanged(const QString& phase);

 private:
  void OnProgress(const TrackRunProgress& progress);
  void OnFinished();
  void Log(const QString& line);

  std::shared_ptr<const CaptureSnapshot> capture_;
  TrackRunRequest request_;
  TrackRunOutcome outcome_;
  std::atomic<bool> stop_{false};
  QFutureWatcher<TrackRunOutcome>* watcher_ = nullptr;
  QLineEdit* markerset_edit_ = nullptr;
  QLineEdit* seed_edit_ = nullptr;
  QLineEdit* output_edit_ = nullptr;
  QProgressBar* bar_ = nullptr;
  QLabel* rate_ = nullptr;
  QPlainTextEdit* log_ = nullptr;
  QPushButton* run_ = nullptr;
  QPushButton* cancel_ = nullptr;
  QString phase_;  // the last phase reported
};

}  // namespace skeltrack::ui
