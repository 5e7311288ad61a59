#pragma once

#include <QElapsedTimer>
#include <QFutureWatcher>
#include <QMainWindow>
#include <QString>
#include <filesystem>
#include <functional>
#include <memory>

#include "core/pipeline/session.h"
#include "ui/display_state.h"
#include "ui/review_session.h"
#include "ui/skeleton_motion.h"
#include "ui/studio_data.h"
#include "ui/track_run_dialog.h"

class QAction;
class QDialog;
class QLabel;
class QListWidget;
class QMenu;
class QPlainTextEdit;
class QTableView;
class QTimer;
class QUndoStack;

namespace skeltrack::ui {

class CameraGrid;
class MarkerListModel;
class SceneView;
class TimelineWidget;

// What a background load produced: snapshots, or the error to show.
struct LoadOutcome {
  std::shared_ptr<const CaptureSnapshot> capture;
  std::shared_ptr<const ResultSnapshot> result;    // edit log replayed
  std::shared_ptr<const SkeletonMotion> skeleton;  // the result's fitted skeleton
  QString skeleton_note;                           // what was loaded, or why not
  Session session;                     // what was opened (edits: the log replayed)
  std::filesystem::path session_file;  // empty: a default beside the result
  QString error;
};

// The studio's main window: the camera views in a grid and the 3-D view side
// by side, the timeline and the marker list docked. Loading and every engine
// call run on worker threads; their results arrive as immutable snapshots,
// and the views redraw on a timer when something changed.
class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  // Opens a capture directory (with an optional track output) in the
  // background; Loaded() or LoadFailed() follows.
  void OpenCapture(const std::filesystem::path& capture_dir,
                   const std::filesystem::path& result_dir = {});
  // Opens what the command line names: a capture directory, or a session
  // (a session.json file, or a directory holding one).
  void OpenPath(const std::filesystem::path& path,
                const std::filesystem::path& result_dir = {});
  // Loads a track output (OUT/markers.csv + report.json) beside the capture.
  void OpenResult(const std::filesystem::path& result_dir);
  // Opens a session (session.json or a directory holding one): capture,
  // track output, and the edit log replayed on it.
  void OpenSession(const std::filesystem::path& path);
  // Replaces the shown result (from a run, an edit or a test).
  void SetResult(std::shared_ptr<const ResultSnapshot> result);
  // Opens a dialog, non-modal: "labelling", "track", "track-model",
  // "calibrate", "plots", or "calibration:<MODEL.json>" (also
  // "calibration-joints:" and "calibration-3d:" open on those pages). Returns
  // it (null when it cannot open yet).
  QDialog* OpenNamedDialog(const QString& name);
  // Tracks the open capture in the background with its marker set and seed
  // (the demo's first run), with the skeleton model when a MODEL.json is
  // found beside it (FindModelFile), writing to capture/out (or a cache
  // folder when that is read-only); TrackFinished() follows.
  void TrackInBackground();
  // Computes `edit` on a worker and pushes it on the undo stack when done;
  // EditApplied() or EditFailed() follows.
  void RequestEdit(const TrackEdit& edit);
  QUndoStack* undo_stack() const { return undo_stack_; }
  ReviewSession* review() const { return review_.get(); }

  // Current state, for tests and the screenshot mode.
  const DisplayState& display_state() const { return state_; }
  std::shared_ptr<const CaptureSnapshot> capture() const { return capture_; }
  std::shared_ptr<const ResultSnapshot> result() const { return result_; }
  std::shared_ptr<const SkeletonMotion> skeleton() const { return skeleton_; }
  // Installs the fitted skeleton of the shown result (null: none).
  void SetSkeleton(std::shared_ptr<const SkeletonMotion> skeleton);
  SceneView* scene_view() const { return scene_view_; }
  CameraGrid* camera_grid() const { return camera_grid_; }
  bool loading() const { return loading_; }

  // Moves to a frame (clamped) and redraws on the next timer tick.
  void SetFrame(int frame);
  void StepFrames(int delta);
  void SelectLabel(int label);
  void SetPlaying(bool playing);
  bool playing() const { return playing_; }
  // Redraws now (the timer does it otherwise); returns the time it took, ms.
  double RedrawNow();
  // Appends a line to the log pane.
  void Log(const QString& line);
  // Writes the current result on a worker: labelled .c3d, .trc, markers.csv
  // (core/io writers) or .bvh (the fitted skeleton's motion, core/skeleton);
  // Exported() follows.
  void ExportTo(const std::filesystem::path& path);
  // Fills the selected label's gap around the current frame with the
  // skeleton prediction (the model's placement on the fitted postures), as
  // an undoable edit; EditApplied() or EditFailed() follows.
  void FillGapFromSkeleton(int label, int frame);

 signals:
  void Loaded();
  void LoadFailed(const QString& message);
  void FrameShown(int frame);
  void EditApplied();
  void TrackFinished(bool ok);
  void EditFailed(const QString& message);
  // The fitted skeleton of the result was loaded (or found absent: null).
  void SkeletonLoaded(bool present);
  // An export finished: `error` is empty on success.
  void Exported(const QString& path, const QString& error);

 private:
  void BuildActions();
  void BuildDocks();
  void OnLoadFinished();
  void Redraw();
  void MarkDirty() { dirty_ = true; }
  void OnPlayTick();
  void UpdateFlaggedQueue();
  void UpdateTitle();
  void OpenDialog();
  void LoadResultDialog();
  void ExportMarkersCsv();
  void BuildEditMenu(QMenu* edit);
  void StartLoad(std::function<LoadOutcome()> work, const QString& what);
  void OnEditPrepared();
  void OnReviewResult(std::shared_ptr<const TrackResult> result);
  void SaveSessionAs();
  void OpenLabellingDialog();
  void OpenTrackDialog();
  // Installs a result made in the studio (a run) and its review session.
  void AdoptRunResult(std::shared_ptr<const ResultSnapshot> result);
  // The selected label's name, or "" (with a status message) when none.
  std::string SelectedLabelName();
  // A label other than the selected one, asked from the user ("" if cancelled).
  std::string AskOtherLabel(const QString& title);

  // Views.
  CameraGrid* camera_grid_ = nullptr;
  SceneView* scene_view_ = nullptr;
  TimelineWidget* timeline_ = nullptr;
  QTableView* marker_table_ = nullptr;
  MarkerListModel* marker_model_ = nullptr;
  QPlainTextEdit* log_ = nullptr;
  QListWidget* flagged_list_ = nullptr;
  QLabel* status_frame_ = nullptr;
  QLabel* status_timing_ = nullptr;
  QAction* play_action_ = nullptr;
  QAction* color_by_source_action_ = nullptr;
  QAction* show_truth_action_ = nullptr;
  QAction* all_labels_action_ = nullptr;
  QUndoStack* undo_stack_ = nullptr;

  // Data (immutable snapshots) and what the user looks at.
  std::shared_ptr<const CaptureSnapshot> capture_;
  std::shared_ptr<const ResultSnapshot> result_;
  std::shared_ptr<const SkeletonMotion> skeleton_;
  QAction* show_skeleton_action_ = nullptr;
  QFutureWatcher<LoadOutcome>* skeleton_watcher_ = nullptr;
  DisplayState state_;
  bool dirty_ = false;

  // Review edits of the current result, persisted in the session file.
  std::unique_ptr<ReviewSession> review_;

  // Background work.
  QFutureWatcher<LoadOutcome>* load_watcher_ = nullptr;
  QFutureWatcher<PreparedEdit>* edit_watcher_ = nullptr;
  QFutureWatcher<TrackRunOutcome>* track_watcher_ = nullptr;
  bool loading_ = false;

  // Playback at the capture rate: the frame follows the wall clock.
  QTimer* play_timer_ = nullptr;
  QTimer* redraw_timer_ = nullptr;
  QElapsedTimer play_clock_;
  int play_start_frame_ = 0;
  bool playing_ = false;
};

}  // namespace skeltrack::ui
