#pragma once

#include <QDialog>
#include <QFutureWatcher>
#include <atomic>
#include <filesystem>
#include <memory>

#include "core/tracking/track_controller.h"
#include "ui/studio_data.h"

class QLabel;
class QLineEdit;
class QPlainTextEdit;
class QProgressBar;
class QPushButton;

namespace skeltrack::ui {

// What a track run needs: the capture, the marker set and seed, where to
// write, and the engine's options.
struct TrackRunRequest {
  std::filesystem::path markerset;
  std::filesystem::path seed;
  std::filesystem::path output_dir;
  TrackControllerOptions options;
};

// Progress published by the worker (a value, sent through a queued call).
struct TrackRunProgress {
  int frames_done = 0;
  int num_frames = 0;
  double frames_per_s = 0.0;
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
};

// Runs core's TrackController (no skeleton, Herda 2.2-2.3) over a capture
// and writes its outputs; safe on a worker thread. `progress` is called from
// that thread at most every ~50 ms; `stop` ends the run between frames.
TrackRunOutcome RunTrackJob(std::shared_ptr<const CaptureSnapshot> capture,
                            const TrackRunRequest& request,
                            const std::function<void(const TrackRunProgress&)>& progress,
                            const std::atomic<bool>* stop);

// The Track run dialog: the controller's, reconstruction's and trackers'
// options from their registries, the files, a progress bar with frames/s,
// Cancel (the controller's stop flag) and a log pane. Finished() hands the
// result to the main window.
class TrackRunDialog : public QDialog {
  Q_OBJECT

 public:
  TrackRunDialog(std::shared_ptr<const CaptureSnapshot> capture,
                 QWidget* parent = nullptr);
  ~TrackRunDialog() override;

  // Starts the run (as the Run button does).
  void Start();
  void Cancel();
  bool running() const;
  TrackRunRequest& request() { return request_; }

 signals:
  void Finished(std::shared_ptr<const ResultSnapshot> result);

 private:
  void OnProgress(const TrackRunProgress& progress);
  void OnFinished();
  void Log(const QString& line);

  std::shared_ptr<const CaptureSnapshot> capture_;
  TrackRunRequest request_;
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
};

}  // namespace skeltrack::ui
