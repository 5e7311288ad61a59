#include "ui/main_window.h"

#include <fmt/format.h>
#include <unistd.h>
#include <QAction>
#include <QApplication>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QHeaderView>
#include <QInputDialog>
#include <QLabel>
#include <QListWidget>
#include <QMenuBar>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QSplitter>
#include <QStandardPaths>
#include <QStatusBar>
#include <QTableView>
#include <QTime>
#include <QTimer>
#include <QToolBar>
#include <QUndoStack>
#include <QtConcurrent/QtConcurrent>

#include <algorithm>
#include <chrono>

#include "core/io/trajectory_io.h"
#include "core/pipeline/gap_prediction.h"
#include "core/skeleton/bvh.h"
#include "core/util/error.h"
#include "ui/calibration_dialog.h"
#include "ui/camera_view.h"
#include "ui/labelling_dialog.h"
#include "ui/marker_list_model.h"
#include "ui/plots_dialog.h"
#include "ui/scene_view.h"
#include "ui/timeline_widget.h"

namespace skeltrack::ui {
namespace {

namespace fs = std::filesystem;

constexpr int kRedrawIntervalMs = 16;

QString ToQString(const fs::path& path) { return QString::fromStdString(path.string()); }

// The track output that belongs to a capture, when one sits beside it.
fs::path FindResultBeside(const fs::path& capture_dir) {
  const std::vector<fs::path> candidates = {capture_dir / "out", capture_dir / "track",
                                            fs::path(capture_dir.string() + "_out")};
  for (const fs::path& candidate : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(candidate / "markers.csv", ec)) return candidate;
  }
  return {};
}

// The result's fitted skeleton, when it has one (a skeleton-based run).
void LoadSkeletonInto(LoadOutcome* outcome, const fs::path& model_hint) {
  if (!outcome->result || !outcome->capture) return;
  try {
    std::string note;
    outcome->skeleton =
        LoadSkeletonMotion(*outcome->result, outcome->capture->dir, model_hint, &note);
    outcome->skeleton_note = QString::fromStdString(note);
  } catch (const std::exception& e) {
    outcome->skeleton_note = QStringLiteral("skeleton not loaded: ") + e.what();
  }
}

LoadOutcome LoadInBackground(const fs::path& capture_dir, const fs::path& result_dir,
                             const std::vector<TrackEdit>& edits = {},
                             const fs::path& model_hint = {}) {
  LoadOutcome outcome;
  outcome.session.capture_dir = capture_dir;
  outcome.session.edits = edits;
  try {
    outcome.capture = LoadCaptureSnapshot(capture_dir);
    const fs::path dir = result_dir.empty() ? FindResultBeside(capture_dir) : result_dir;
    outcome.session.result_dir = dir;
    if (!dir.empty()) {
      outcome.result = LoadResultSnapshot(dir, outcome.capture->capture);
      if (!edits.empty()) {
        // Reopening a session: replay its edit log on the track output.
        outcome.result = MakeResultSnapshot(
            std::make_shared<const TrackResult>(
                ReplayEdits(*outcome.result->result, edits)),
            outcome.capture->capture, dir, outcome.result->report_json);
      }
      // The scene frame is better estimated with markers.
      auto capture = std::make_shared<CaptureSnapshot>(*outcome.capture);
      capture->scene = EstimateSceneFrame(capture->capture, outcome.result->result.get(),
                                          capture->truth ? &*capture->truth : nullptr);
      outcome.capture = std::move(capture);
      LoadSkeletonInto(&outcome, model_hint);
    }
  } catch (const std::exception& e) {
    outcome.error = QString::fromStdString(e.what());
  }
  return outcome;
}

LoadOutcome LoadSessionInBackground(const fs::path& path) {
  LoadOutcome outcome;
  try {
    const Session session = LoadSession(path);
    outcome = LoadInBackground(session.capture_dir, session.result_dir, session.edits,
                               session.model);
    outcome.session.marker_set = session.marker_set;
    outcome.session.model = session.model;
    outcome.session.frame = session.frame;
    outcome.session_file = SessionFile(path);
  } catch (const std::exception& e) {
    outcome.error = QString::fromStdString(e.what());
  }
  return outcome;
}

// markers.csv keeps every source; C3D and TRC keep positions and residuals;
// BVH is the fitted skeleton's motion (frames before the first fit hold the
// first fitted posture, as `track --model` writes it).
void ExportTrackResult(const fs::path& path, const TrackResult& result,
                       const SkeletonMotion* skeleton, double frame_rate_hz) {
  const std::string extension = LowerExtension(path);
  if (extension == ".csv") {
    WriteMarkersCsv(path, result);
  } else if (extension == ".bvh") {
    if (skeleton == nullptr || !skeleton->model) {
      throw InputError(path.string(), 0, "",
                       "BVH export needs the fitted skeleton (a track --model result "
                       "with its MODEL.json)");
    }
    const SkeletonDefinition& definition = DefaultSkeleton();
    std::vector<Eigen::VectorXd> motion;
    Eigen::VectorXd last;
    for (size_t f = 0; f < skeleton->poses.size(); ++f) {
      if (f < skeleton->dofs.size() && skeleton->dofs[f].size() > 0) {
        last = skeleton->dofs[f];
      }
      motion.push_back(last);
    }
    Eigen::VectorXd first = RestDofs(definition);
    for (const Eigen::VectorXd& d : motion) {
      if (d.size() > 0) {
        first = d;
        break;
      }
    }
    for (Eigen::VectorXd& d : motion) {
      if (d.size() == 0) d = first;
    }
    WriteBvh(path, definition, skeleton->model->BoneLengths(definition), motion,
             1.0 / frame_rate_hz);
  } else {
    WriteTrajectories(path, TrajectoriesFromTrackResult(result));
  }
}

// Where a session is autosaved when the user has not chosen a file: beside
// the track output it reviews.
fs::path DefaultSessionFile(const fs::path& result_dir) {
  if (result_dir.empty()) return {};
  const fs::path dir = fs::absolute(result_dir).lexically_normal();
  return dir.parent_path() / (dir.filename().string() + ".session.json");
}

}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  setWindowTitle(QStringLiteral("skeltrack studio"));
  undo_stack_ = new QUndoStack(this);

  auto* splitter = new QSplitter(Qt::Horizontal, this);
  camera_grid_ = new CameraGrid(splitter);
  scene_view_ = new SceneView(splitter);
  splitter->addWidget(camera_grid_);
  splitter->addWidget(scene_view_);
  splitter->setStretchFactor(0, 1);
  splitter->setStretchFactor(1, 1);
  splitter->setSizes({600, 600});
  setCentralWidget(splitter);

  BuildDocks();
  BuildActions();

  status_frame_ = new QLabel(this);
  status_timing_ = new QLabel(this);
  statusBar()->addWidget(status_frame_, 1);
  statusBar()->addPermanentWidget(status_timing_);

  load_watcher_ = new QFutureWatcher<LoadOutcome>(this);
  connect(load_watcher_, &QFutureWatcher<LoadOutcome>::finished, this,
          &MainWindow::OnLoadFinished);
  edit_watcher_ = new QFutureWatcher<PreparedEdit>(this);
  connect(edit_watcher_, &QFutureWatcher<PreparedEdit>::finished, this,
          &MainWindow::OnEditPrepared);
  track_watcher_ = new QFutureWatcher<TrackRunOutcome>(this);
  connect(track_watcher_, &QFutureWatcher<TrackRunOutcome>::finished, this, [this] {
    const TrackRunOutcome outcome = track_watcher_->result();
    statusBar()->clearMessage();
    if (!outcome.error.isEmpty()) {
      Log(QStringLiteral("track failed: ") + outcome.error);
      emit TrackFinished(false);
      return;
    }
    if (!outcome.log.isEmpty()) Log(outcome.log.trimmed());
    Log(QStringLiteral("tracked %1 frames in %2 s")
            .arg(outcome.frames_done)
            .arg(outcome.seconds, 0, 'f', 2));
    AdoptRunResult(outcome.result);
    emit TrackFinished(true);
  });
  skeleton_watcher_ = new QFutureWatcher<LoadOutcome>(this);
  connect(skeleton_watcher_, &QFutureWatcher<LoadOutcome>::finished, this, [this] {
    const LoadOutcome outcome = skeleton_watcher_->result();
    // A newer result replaced the one this skeleton belongs to.
    if (outcome.result != result_) return;
    if (!outcome.skeleton_note.isEmpty()) Log(outcome.skeleton_note);
    SetSkeleton(outcome.skeleton);
  });
  connect(undo_stack_, &QUndoStack::cleanChanged, this, [this] { UpdateTitle(); });

  play_timer_ = new QTimer(this);
  play_timer_->setTimerType(Qt::PreciseTimer);
  connect(play_timer_, &QTimer::timeout, this, &MainWindow::OnPlayTick);
  redraw_timer_ = new QTimer(this);
  connect(redraw_timer_, &QTimer::timeout, this, [this] {
    if (dirty_) Redraw();
  });
  redraw_timer_->start(kRedrawIntervalMs);

  connect(camera_grid_, &CameraGrid::CentroidClicked, this,
          [this](int camera, int centroid) {
            state_.selected_camera = centroid >= 0 ? camera : -1;
            state_.selected_centroid = centroid;
            MarkDirty();
          });
  connect(camera_grid_, &CameraGrid::LabelClicked, this, &MainWindow::SelectLabel);
  connect(scene_view_, &SceneView::MarkerPicked, this, &MainWindow::SelectLabel);
  connect(scene_view_, &SceneView::MarkerHovered, this, [this](int label) {
    state_.hovered_label = label;
    MarkDirty();
  });
  connect(timeline_, &TimelineWidget::FrameRequested, this, &MainWindow::SetFrame);
  connect(timeline_, &TimelineWidget::LabelClicked, this, &MainWindow::SelectLabel);
  resize(1600, 1000);
  UpdateTitle();
}

MainWindow::~MainWindow() {
  // A load still running finishes into a watcher that no longer listens.
  load_watcher_->disconnect(this);
  load_watcher_->waitForFinished();
  edit_watcher_->disconnect(this);
  edit_watcher_->waitForFinished();
  track_watcher_->disconnect(this);
  track_watcher_->waitForFinished();
  skeleton_watcher_->disconnect(this);
  skeleton_watcher_->waitForFinished();
  // The commands point into the review session: drop them first.
  undo_stack_->clear();
}

void MainWindow::BuildDocks() {
  timeline_ = new TimelineWidget(this);
  auto* timeline_dock = new QDockWidget(QStringLiteral("Timeline"), this);
  timeline_dock->setObjectName(QStringLiteral("timeline"));
  timeline_dock->setWidget(timeline_);
  addDockWidget(Qt::BottomDockWidgetArea, timeline_dock);

  marker_model_ = new MarkerListModel(this);
  marker_table_ = new QTableView(this);
  marker_table_->setModel(marker_model_);
  marker_table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  marker_table_->setSelectionMode(QAbstractItemView::SingleSelection);
  marker_table_->verticalHeader()->setVisible(false);
  marker_table_->verticalHeader()->setDefaultSectionSize(20);
  marker_table_->horizontalHeader()->setStretchLastSection(true);
  marker_table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  connect(marker_table_->selectionModel(), &QItemSelectionModel::currentRowChanged, this,
          [this](const QModelIndex& current) {
            if (current.isValid() && current.row() != state_.selected_label) {
              SelectLabel(current.row());
            }
          });
  auto* marker_dock = new QDockWidget(QStringLiteral("Markers"), this);
  marker_dock->setObjectName(QStringLiteral("markers"));
  marker_dock->setWidget(marker_table_);
  addDockWidget(Qt::RightDockWidgetArea, marker_dock);

  flagged_list_ = new QListWidget(this);
  connect(flagged_list_, &QListWidget::itemActivated, this,
          [this](QListWidgetItem* item) { SetFrame(item->data(Qt::UserRole).toInt()); });
  connect(flagged_list_, &QListWidget::itemClicked, this,
          [this](QListWidgetItem* item) { SetFrame(item->data(Qt::UserRole).toInt()); });
  auto* flagged_dock = new QDockWidget(QStringLiteral("Flagged frames"), this);
  flagged_dock->setObjectName(QStringLiteral("flagged"));
  flagged_dock->setWidget(flagged_list_);
  addDockWidget(Qt::RightDockWidgetArea, flagged_dock);
  tabifyDockWidget(marker_dock, flagged_dock);
  marker_dock->raise();

  log_ = new QPlainTextEdit(this);
  log_->setReadOnly(true);
  log_->setMaximumBlockCount(5000);
  auto* log_dock = new QDockWidget(QStringLiteral("Log"), this);
  log_dock->setObjectName(QStringLiteral("log"));
  log_dock->setWidget(log_);
  addDockWidget(Qt::BottomDockWidgetArea, log_dock);
  tabifyDockWidget(timeline_dock, log_dock);
  timeline_dock->raise();
  resizeDocks({marker_dock}, {380}, Qt::Horizontal);
  resizeDocks({timeline_dock}, {230}, Qt::Vertical);
}

void MainWindow::BuildActions() {
  QMenu* file = menuBar()->addMenu(QStringLiteral("&File"));
  QAction* open =
      file->addAction(QStringLiteral("&Open capture..."), this, &MainWindow::OpenDialog);
  open->setShortcut(QKeySequence::Open);
  file->addAction(QStringLiteral("Open &session..."), this, [this] {
    const QString path =
        QFileDialog::getOpenFileName(this, QStringLiteral("Open session"), QString(),
                                     QStringLiteral("Session (*.json)"));
    if (!path.isEmpty()) OpenSession(path.toStdString());
  });
  file->addAction(QStringLiteral("Load track &result..."), this,
                  &MainWindow::LoadResultDialog);
  file->addAction(QStringLiteral("Save session &as..."), this,
                  &MainWindow::SaveSessionAs);
  file->addSeparator();
  file->addAction(QStringLiteral("&Export (labelled C3D, TRC, BVH, markers.csv)..."),
                  this, &MainWindow::ExportMarkersCsv);
  file->addSeparator();
  QAction* quit = file->addAction(QStringLiteral("&Quit"), this, &QWidget::close);
  quit->setShortcut(QKeySequence::Quit);

  QMenu* edit = menuBar()->addMenu(QStringLiteral("&Edit"));
  QAction* undo = undo_stack_->createUndoAction(this, QStringLiteral("&Undo"));
  undo->setShortcut(QKeySequence(QStringLiteral("Ctrl+Z")));
  QAction* redo = undo_stack_->createRedoAction(this, QStringLiteral("&Redo"));
  redo->setShortcuts({QKeySequence(QStringLiteral("Ctrl+Shift+Z")),
                      QKeySequence(QStringLiteral("Ctrl+Y"))});
  edit->addAction(undo);
  edit->addAction(redo);
  BuildEditMenu(edit);

  QMenu* run = menuBar()->addMenu(QStringLiteral("&Run"));
  run->addAction(QStringLiteral("&Label first frame..."), this,
                 &MainWindow::OpenLabellingDialog);
  run->addAction(QStringLiteral("&Track (no skeleton)..."), this,
                 &MainWindow::OpenTrackDialog);
  run->addAction(QStringLiteral("&Calibrate the skeleton model..."), this,
                 [this] { OpenNamedDialog(QStringLiteral("calibrate")); });
  run->addAction(QStringLiteral("Track with the skeleton &model..."), this,
                 [this] { OpenNamedDialog(QStringLiteral("track-model")); });
  run->addSeparator();
  run->addAction(QStringLiteral("&Inspect a calibration (MODEL.json)..."), this, [this] {
    const QString path =
        QFileDialog::getOpenFileName(this, QStringLiteral("Open MODEL.json"), QString(),
                                     QStringLiteral("Model (*.json)"));
    if (!path.isEmpty()) OpenNamedDialog(QStringLiteral("calibration:") + path);
  });

  QMenu* view = menuBar()->addMenu(QStringLiteral("&View"));
  color_by_source_action_ = view->addAction(QStringLiteral("Colour by &source"));
  color_by_source_action_->setCheckable(true);
  color_by_source_action_->setShortcut(QKeySequence(Qt::Key_C));
  connect(color_by_source_action_, &QAction::toggled, this, [this](bool on) {
    state_.color_by_source = on;
    MarkDirty();
  });
  all_labels_action_ = view->addAction(QStringLiteral("All &labels in 3-D"));
  all_labels_action_->setCheckable(true);
  all_labels_action_->setShortcut(QKeySequence(Qt::Key_L));
  connect(all_labels_action_, &QAction::toggled, this, [this](bool on) {
    state_.show_all_labels = on;
    MarkDirty();
  });
  show_truth_action_ =
      view->addAction(QStringLiteral("Show &truth (simulated captures)"));
  show_truth_action_->setCheckable(true);
  show_truth_action_->setShortcut(QKeySequence(Qt::Key_T));
  connect(show_truth_action_, &QAction::toggled, this, [this](bool on) {
    state_.show_truth = on;
    MarkDirty();
  });
  show_skeleton_action_ = view->addAction(QStringLiteral("Show s&keleton"));
  show_skeleton_action_->setCheckable(true);
  show_skeleton_action_->setChecked(true);
  show_skeleton_action_->setShortcut(QKeySequence(Qt::Key_K));
  connect(show_skeleton_action_, &QAction::toggled, this, [this](bool on) {
    scene_view_->SetSkeletonVisible(on);
    MarkDirty();
  });
  QAction* trails = view->addAction(QStringLiteral("T&rails"));
  trails->setCheckable(true);
  trails->setChecked(true);
  connect(trails, &QAction::toggled, this, [this](bool on) {
    state_.trail_frames = on ? 15 : 0;
    MarkDirty();
  });
  view->addSeparator();
  QAction* reset = view->addAction(QStringLiteral("Reset 3-D &view"), this, [this] {
    scene_view_->ResetView();
    camera_grid_->GoHome();
  });
  reset->setShortcut(QKeySequence(Qt::Key_R));

  QMenu* play = menuBar()->addMenu(QStringLiteral("&Playback"));
  play_action_ = play->addAction(QStringLiteral("&Play / pause"));
  play_action_->setShortcut(QKeySequence(Qt::Key_Space));
  play_action_->setCheckable(true);
  connect(play_action_, &QAction::toggled, this, &MainWindow::SetPlaying);
  auto add_step = [&](const QString& name, const QKeySequence& key, int delta) {
    QAction* a = play->addAction(name, this, [this, delta] { StepFrames(delta); });
    a->setShortcut(key);
    a->setAutoRepeat(true);
  };
  add_step(QStringLiteral("Step &forward"), QKeySequence(Qt::Key_Right), 1);
  add_step(QStringLiteral("Step &back"), QKeySequence(Qt::Key_Left), -1);
  add_step(QStringLiteral("Forward 10"), QKeySequence(QStringLiteral("Shift+Right")), 10);
  add_step(QStringLiteral("Back 10"), QKeySequence(QStringLiteral("Shift+Left")), -10);
  QAction* first =
      play->addAction(QStringLiteral("First frame"), this, [this] { SetFrame(0); });
  first->setShortcut(QKeySequence(Qt::Key_Home));
  QAction* last = play->addAction(QStringLiteral("Last frame"), this,
                                  [this] { SetFrame(std::numeric_limits<int>::max()); });
  last->setShortcut(QKeySequence(Qt::Key_End));
  play->addSeparator();
  QAction* next_flag =
      play->addAction(QStringLiteral("&Next flagged frame"), this, [this] {
        if (!result_) return;
        if (auto f = NextFlaggedFrame(*result_, state_.frame)) SetFrame(*f);
      });
  next_flag->setShortcut(QKeySequence(Qt::Key_N));
  QAction* prev_flag =
      play->addAction(QStringLiteral("&Previous flagged frame"), this, [this] {
        if (!result_) return;
        if (auto f = PreviousFlaggedFrame(*result_, state_.frame)) SetFrame(*f);
      });
  prev_flag->setShortcut(QKeySequence(Qt::Key_P));

  QToolBar* toolbar = addToolBar(QStringLiteral("Main"));
  toolbar->setObjectName(QStringLiteral("main_toolbar"));
  toolbar->setMovable(false);
  toolbar->addAction(open);
  toolbar->addSeparator();
  toolbar->addAction(play_action_);
  toolbar->addAction(prev_flag);
  toolbar->addAction(next_flag);
  toolbar->addSeparator();
  toolbar->addAction(undo);
  toolbar->addAction(redo);
  toolbar->addSeparator();
  toolbar->addAction(color_by_source_action_);
  toolbar->addAction(all_labels_action_);
  toolbar->addAction(show_truth_action_);
  toolbar->addAction(show_skeleton_action_);
  toolbar->addAction(reset);
}

void MainWindow::StartLoad(std::function<LoadOutcome()> work, const QString& what) {
  if (loading_) return;
  loading_ = true;
  SetPlaying(false);
  Log(QStringLiteral("loading %1").arg(what));
  statusBar()->showMessage(QStringLiteral("Loading %1 ...").arg(what));
  load_watcher_->setFuture(QtConcurrent::run(std::move(work)));
}

void MainWindow::OpenCapture(const fs::path& capture_dir, const fs::path& result_dir) {
  StartLoad(
      [capture_dir, result_dir] { return LoadInBackground(capture_dir, result_dir); },
      ToQString(capture_dir));
}

void MainWindow::OpenSession(const fs::path& path) {
  StartLoad([path] { return LoadSessionInBackground(path); }, ToQString(path));
}

void MainWindow::OpenPath(const fs::path& path, const fs::path& result_dir) {
  std::error_code ec;
  if (fs::is_directory(path, ec) && fs::is_regular_file(path / "capture.toml", ec)) {
    OpenCapture(path, result_dir);
    return;
  }
  if ((fs::is_regular_file(path, ec) && path.extension() == ".json") ||
      fs::is_regular_file(path / "session.json", ec)) {
    OpenSession(path);
    return;
  }
  const QString message =
      QStringLiteral("%1: neither a capture directory (capture.toml) nor a session")
          .arg(ToQString(path));
  Log(QStringLiteral("error: ") + message);
  QTimer::singleShot(0, this, [this, message] { emit LoadFailed(message); });
}

void MainWindow::OpenResult(const fs::path& result_dir) {
  if (!capture_) {
    Log(QStringLiteral("open a capture before its track result"));
    return;
  }
  OpenCapture(capture_->dir, result_dir);
}

void MainWindow::OnLoadFinished() {
  loading_ = false;
  LoadOutcome outcome = load_watcher_->result();
  statusBar()->clearMessage();
  if (!outcome.error.isEmpty()) {
    Log(QStringLiteral("error: ") + outcome.error);
    emit LoadFailed(outcome.error);
    return;
  }
  capture_ = outcome.capture;
  const Capture& capture = capture_->capture;
  Log(QStringLiteral("capture %1: %2 cameras, %3 frames at %4 Hz")
          .arg(QString::fromStdString(capture.name))
          .arg(capture.NumCameras())
          .arg(capture.NumFrames())
          .arg(capture.frame_rate_hz));
  camera_grid_->SetCapture(capture_);
  scene_view_->SetCapture(capture_);
  timeline_->SetRange(capture.NumFrames(), capture.frame_rate_hz);
  undo_stack_->clear();
  state_ = DisplayState{.color_by_source = state_.color_by_source,
                        .show_truth = state_.show_truth,
                        .show_all_labels = state_.show_all_labels,
                        .trail_frames = state_.trail_frames};
  review_.reset();
  if (outcome.result) {
    const fs::path session_file = outcome.session_file.empty()
                                      ? DefaultSessionFile(outcome.session.result_dir)
                                      : outcome.session_file;
    if (!outcome.session.edits.empty()) {
      Log(QStringLiteral("session %1: replayed %2 edits")
              .arg(ToQString(session_file))
              .arg(outcome.session.edits.size()));
    }
    review_ = std::make_unique<ReviewSession>(
        outcome.session, outcome.result->result, session_file,
        [this](std::shared_ptr<const TrackResult> result) {
          OnReviewResult(std::move(result));
        });
    Log(QStringLiteral("track result %1: %2 labels, %3 flagged frames")
            .arg(ToQString(outcome.result->dir))
            .arg(outcome.result->result->NumLabels())
            .arg(outcome.result->flagged_frames.size()));
  } else if (capture_->truth) {
    // Nothing tracked yet: show the simulator's truth so the scene is not empty.
    show_truth_action_->setChecked(true);
  }
  SetResult(outcome.result);
  if (!outcome.skeleton_note.isEmpty()) Log(outcome.skeleton_note);
  SetSkeleton(outcome.skeleton);
  if (outcome.session.frame > 0) SetFrame(outcome.session.frame);
  UpdateTitle();
  Redraw();
  emit Loaded();
}

void MainWindow::SetResult(std::shared_ptr<const ResultSnapshot> result) {
  result_ = std::move(result);
  scene_view_->SetResult(result_);
  timeline_->SetResult(result_);
  marker_model_->SetResult(result_, capture_ ? capture_->marker_set : std::nullopt);
  marker_table_->resizeColumnsToContents();
  UpdateFlaggedQueue();
  if (result_ && state_.selected_label >= result_->result->NumLabels()) {
    state_.selected_label = -1;
  }
  MarkDirty();
}

void MainWindow::SetSkeleton(std::shared_ptr<const SkeletonMotion> skeleton) {
  skeleton_ = std::move(skeleton);
  if (skeleton_ && review_ && !skeleton_->model_path.empty()) {
    try {
      review_->SetModel(skeleton_->model_path);
    } catch (const std::exception& e) {
      Log(QStringLiteral("error: session not saved: ") +
          QString::fromStdString(e.what()));
    }
  }
  scene_view_->SetSkeleton(skeleton_);
  MarkDirty();
  emit SkeletonLoaded(skeleton_ != nullptr);
}

void MainWindow::UpdateFlaggedQueue() {
  flagged_list_->clear();
  if (!result_) return;
  const TrackResult& track = *result_->result;
  for (int f : result_->flagged_frames) {
    QStringList labels;
    for (int l = 0; l < track.NumLabels(); ++l) {
      if (track.At(f, l).flagged) labels << QString::fromStdString(track.labels[l]);
    }
    auto* item = new QListWidgetItem(
        QStringLiteral("frame %1: %2").arg(f).arg(labels.join(QStringLiteral(", "))),
        flagged_list_);
    item->setData(Qt::UserRole, f);
  }
}

void MainWindow::UpdateTitle() {
  QString title = QStringLiteral("skeltrack studio");
  if (capture_) {
    title += QStringLiteral(" - ") + QString::fromStdString(capture_->capture.name);
    if (result_ && !result_->dir.empty())
      title += QStringLiteral(" [%1]").arg(ToQString(result_->dir.filename()));
    if (!undo_stack_->isClean()) title += QStringLiteral(" *");
  }
  setWindowTitle(title);
}

void MainWindow::SetFrame(int frame) {
  if (!capture_) return;
  const int last = std::max(0, capture_->capture.NumFrames() - 1);
  frame = std::clamp(frame, 0, last);
  if (frame == state_.frame && !dirty_) return;
  state_.frame = frame;
  // A centroid selection belongs to its frame.
  state_.selected_camera = -1;
  state_.selected_centroid = -1;
  MarkDirty();
}

void MainWindow::StepFrames(int delta) {
  SetPlaying(false);
  SetFrame(state_.frame + delta);
}

void MainWindow::SelectLabel(int label) {
  if (result_ && label >= result_->result->NumLabels()) label = -1;
  state_.selected_label = label;
  if (label >= 0 && marker_table_->currentIndex().row() != label) {
    marker_table_->selectRow(label);
  }
  timeline_->SetSelectedLabel(label);
  MarkDirty();
}

void MainWindow::SetPlaying(bool playing) {
  if (playing == playing_) return;
  playing_ = playing;
  if (play_action_->isChecked() != playing) play_action_->setChecked(playing);
  if (playing && capture_) {
    if (state_.frame >= capture_->capture.NumFrames() - 1) state_.frame = 0;
    play_start_frame_ = state_.frame;
    play_clock_.start();
    play_timer_->start(
        std::max(4, static_cast<int>(1000.0 / capture_->capture.frame_rate_hz)));
  } else {
    play_timer_->stop();
  }
}

void MainWindow::OnPlayTick() {
  if (!capture_) return;
  // Frames follow the wall clock so playback keeps the capture's rate even
  // when a redraw takes longer than a frame period.
  const int frame = play_start_frame_ + static_cast<int>(play_clock_.elapsed() * 1e-3 *
                                                         capture_->capture.frame_rate_hz);
  if (frame >= capture_->capture.NumFrames()) {
    SetFrame(capture_->capture.NumFrames() - 1);
    SetPlaying(false);
    return;
  }
  if (frame != state_.frame) {
    state_.frame = frame;
    MarkDirty();
  }
}

double MainWindow::RedrawNow() {
  const auto start = std::chrono::steady_clock::now();
  Redraw();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() -
                                                   start)
      .count();
}

void MainWindow::Redraw() {
  dirty_ = false;
  if (!capture_) return;
  const auto start = std::chrono::steady_clock::now();
  auto frame_view = std::make_shared<const FrameView>(
      BuildFrameView(*capture_, result_.get(), state_.frame));
  const auto t1 = std::chrono::steady_clock::now();
  camera_grid_->ShowFrame(frame_view, result_, state_);
  const auto t2 = std::chrono::steady_clock::now();
  scene_view_->ShowFrame(state_);
  const auto t3 = std::chrono::steady_clock::now();
  if (qEnvironmentVariableIsSet("SKELTRACK_STUDIO_TIMING")) {
    qInfo("frame view %.2f ms, cameras %.2f ms, 3-D %.2f ms",
          std::chrono::duration<double, std::milli>(t1 - start).count(),
          std::chrono::duration<double, std::milli>(t2 - t1).count(),
          std::chrono::duration<double, std::milli>(t3 - t2).count());
  }
  timeline_->SetFrame(state_.frame);
  marker_model_->SetFrame(state_.frame);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
          .count();
  const double seconds = state_.frame / capture_->capture.frame_rate_hz;
  QString text = QStringLiteral("frame %1 / %2   t = %3 s")
                     .arg(state_.frame)
                     .arg(capture_->capture.NumFrames() - 1)
                     .arg(seconds, 0, 'f', 2);
  if (result_ && state_.selected_label >= 0) {
    const TrackResult& track = *result_->result;
    const LabelledPoint& p =
        track.At(std::min(state_.frame, track.num_frames - 1), state_.selected_label);
    text += QStringLiteral("   %1: %2")
                .arg(QString::fromStdString(track.labels[state_.selected_label]),
                     QString::fromLatin1(ToString(p.source).data(),
                                         static_cast<int>(ToString(p.source).size())));
    if (p.source != MarkerSource::kMissing) {
      text += QStringLiteral(" (%1, %2, %3) mm")
                  .arg(p.position_mm.x(), 0, 'f', 1)
                  .arg(p.position_mm.y(), 0, 'f', 1)
                  .arg(p.position_mm.z(), 0, 'f', 1);
    }
  }
  status_frame_->setText(text);
  status_timing_->setText(QStringLiteral("redraw %1 ms").arg(ms, 0, 'f', 1));
  emit FrameShown(state_.frame);
}

void MainWindow::Log(const QString& line) {
  log_->appendPlainText(QTime::currentTime().toString(QStringLiteral("HH:mm:ss  ")) +
                        line);
}

void MainWindow::OpenDialog() {
  const QString dir =
      QFileDialog::getExistingDirectory(this, QStringLiteral("Open capture"));
  if (!dir.isEmpty()) OpenCapture(dir.toStdString());
}

void MainWindow::LoadResultDialog() {
  const QString dir =
      QFileDialog::getExistingDirectory(this, QStringLiteral("Load track output (OUT/)"));
  if (!dir.isEmpty()) OpenResult(dir.toStdString());
}

void MainWindow::ExportMarkersCsv() {
  if (!result_) return;
  const QString path = QFileDialog::getSaveFileName(
      this, QStringLiteral("Export"), QStringLiteral("labelled.c3d"),
      QStringLiteral("Labelled C3D (*.c3d);;TRC (*.trc);;BVH of the fitted skeleton "
                     "(*.bvh);;markers.csv (*.csv)"));
  if (!path.isEmpty()) ExportTo(path.toStdString());
}

void MainWindow::ExportTo(const fs::path& path) {
  if (!result_ || !capture_) {
    emit Exported(ToQString(path), QStringLiteral("no track result to export"));
    return;
  }
  // Written on a worker from the immutable snapshots; the message comes back.
  auto* watcher = new QFutureWatcher<QString>(this);
  const QString name = ToQString(path);
  connect(watcher, &QFutureWatcher<QString>::finished, this, [this, watcher, name] {
    const QString error = watcher->result();
    Log(error.isEmpty() ? QStringLiteral("wrote ") + name
                        : QStringLiteral("export failed: ") + error);
    watcher->deleteLater();
    emit Exported(name, error);
  });
  watcher->setFuture(
      QtConcurrent::run([result = result_->result, skeleton = skeleton_,
                         rate = capture_->capture.frame_rate_hz, path]() -> QString {
        try {
          ExportTrackResult(path, *result, skeleton.get(), rate);
          return QString();
        } catch (const std::exception& e) {
          return QString::fromStdString(e.what());
        }
      }));
}

void MainWindow::FillGapFromSkeleton(int label, int frame) {
  if (!result_ || label < 0 || label >= result_->result->NumLabels()) {
    emit EditFailed(QStringLiteral("select a marker first"));
    return;
  }
  const TrackResult& track = *result_->result;
  frame = std::clamp(frame, 0, track.num_frames - 1);
  const QString name = QString::fromStdString(track.labels[label]);
  if (track.At(frame, label).source != MarkerSource::kMissing) {
    const QString message = QStringLiteral("%1 is not missing in this frame").arg(name);
    statusBar()->showMessage(message, 3000);
    emit EditFailed(message);
    return;
  }
  if (!skeleton_ || !skeleton_->model) {
    const QString message = QStringLiteral(
        "no fitted skeleton with its MODEL.json: track with the skeleton model first");
    Log(message);
    emit EditFailed(message);
    return;
  }
  int first = frame;
  int last = frame;
  while (first > 0 && track.At(first - 1, label).source == MarkerSource::kMissing)
    --first;
  while (last + 1 < track.num_frames &&
         track.At(last + 1, label).source == MarkerSource::kMissing)
    ++last;
  // The prediction re-run over the gap on a worker (core/pipeline
  // PredictGapFromSkeleton, the skeleton tracker's "fit first, then place":
  // the skeleton fitted to the other markers found in each frame, warm-started
  // from the run's postures, then the label placed on it). Frames it cannot
  // fit, and the whole gap without a capture, take the model's placement on
  // the run's fitted posture (PredictLabel). The edit's note says which.
  struct Filled {
    TrackEdit edit;
    int placed = 0;
    QString message;
  };
  auto* watcher = new QFutureWatcher<Filled>(this);
  connect(watcher, &QFutureWatcher<Filled>::finished, this, [this, watcher] {
    const Filled filled = watcher->result();
    watcher->deleteLater();
    Log(filled.message);
    if (filled.placed == 0) {
      emit EditFailed(filled.message);
      return;
    }
    RequestEdit(filled.edit);
  });
  watcher->setFuture(QtConcurrent::run([result = result_->result, skeleton = skeleton_,
                                        have_capture = capture_ != nullptr, label, first,
                                        last]() {
    Filled out;
    const TrackResult& track = *result;
    out.edit = TrackEdit{EditKind::kFillPredicted, track.labels[label], "", first, last};
    const std::vector<std::optional<Eigen::Vector3d>> fitted =
        PredictLabel(*skeleton, label, first, last);
    std::vector<std::optional<Eigen::Vector3d>> rerun(fitted.size());
    QString why;
    if (have_capture) {
      try {
        rerun = PredictGapFromSkeleton(track, label, first, last, DefaultSkeleton(),
                                       *skeleton->model, GapPredictionOptions{},
                                       &skeleton->dofs)
                    .positions_mm;
        out.edit.note = "skeleton prediction re-run over the gap";
      } catch (const std::exception& e) {
        why = QStringLiteral(" (re-run impossible: %1)").arg(e.what());
      }
    } else {
      why = QStringLiteral(" (no capture loaded: no re-run)");
    }
    int from_rerun = 0;
    int from_fitted = 0;
    for (size_t i = 0; i < fitted.size(); ++i) {
      const std::optional<Eigen::Vector3d>& p = rerun[i] ? rerun[i] : fitted[i];
      from_rerun += rerun[i].has_value();
      from_fitted += !rerun[i] && fitted[i];
      out.edit.positions_mm.push_back(
          p ? *p : Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
    }
    out.placed = from_rerun + from_fitted;
    if (from_fitted > 0) {
      out.edit.note = from_rerun > 0 ? fmt::format(
                                           "skeleton prediction re-run over the gap; {} "
                                           "frames from the run's fitted postures",
                                           from_fitted)
                                     : std::string("from the run's fitted postures");
    }
    const QString name = QString::fromStdString(track.labels[label]);
    if (out.placed == 0) {
      out.message = QStringLiteral("the model has no placement for %1 in frames %2..%3%4")
                        .arg(name)
                        .arg(first)
                        .arg(last)
                        .arg(why);
    } else {
      out.message = QStringLiteral(
                        "fill %1 in frames %2..%3: %4 frames by the re-run "
                        "prediction, %5 from the run's fitted postures%6")
                        .arg(name)
                        .arg(first)
                        .arg(last)
                        .arg(from_rerun)
                        .arg(from_fitted)
                        .arg(why);
    }
    return out;
  }));
}

void MainWindow::SaveSessionAs() {
  if (!review_) {
    Log(QStringLiteral("no track result to review: nothing to save"));
    return;
  }
  const QString path = QFileDialog::getSaveFileName(this, QStringLiteral("Save session"),
                                                    QStringLiteral("session.json"),
                                                    QStringLiteral("Session (*.json)"));
  if (path.isEmpty()) return;
  try {
    review_->SetSessionFile(path.toStdString());
    Log(QStringLiteral("session saved to ") + path);
  } catch (const std::exception& e) {
    Log(QStringLiteral("error: ") + QString::fromStdString(e.what()));
  }
}

std::string MainWindow::SelectedLabelName() {
  if (!result_ || state_.selected_label < 0) {
    statusBar()->showMessage(QStringLiteral("Select a marker first"), 3000);
    return {};
  }
  return result_->result->labels[state_.selected_label];
}

std::string MainWindow::AskOtherLabel(const QString& title) {
  QStringList labels;
  for (int l = 0; l < result_->result->NumLabels(); ++l) {
    if (l != state_.selected_label)
      labels << QString::fromStdString(result_->result->labels[l]);
  }
  bool ok = false;
  const QString label =
      QInputDialog::getItem(this, title, QStringLiteral("Label:"), labels, 0, false, &ok);
  return ok ? label.toStdString() : std::string();
}

void MainWindow::BuildEditMenu(QMenu* edit) {
  edit->addSeparator();
  auto add = [&](const QString& name, const QKeySequence& key, std::function<void()> fn) {
    QAction* action = edit->addAction(name, this, std::move(fn));
    if (!key.isEmpty()) action->setShortcut(key);
    return action;
  };
  add(QStringLiteral("Relabel selected from this frame on..."), QKeySequence(), [this] {
    const std::string label = SelectedLabelName();
    if (label.empty()) return;
    const std::string other = AskOtherLabel(QStringLiteral("Relabel from this frame on"));
    if (!other.empty()) RequestEdit({EditKind::kRelabel, label, other, state_.frame, -1});
  });
  add(QStringLiteral("Relabel selected in a range..."), QKeySequence(), [this] {
    const std::string label = SelectedLabelName();
    if (label.empty()) return;
    const std::string other = AskOtherLabel(QStringLiteral("Relabel in a range"));
    if (other.empty()) return;
    bool ok = false;
    const int last = QInputDialog::getInt(
        this, QStringLiteral("Relabel in a range"),
        QStringLiteral("From frame %1 to frame:").arg(state_.frame), state_.frame,
        state_.frame, result_->result->num_frames - 1, 1, &ok);
    if (ok) RequestEdit({EditKind::kRelabel, label, other, state_.frame, last});
  });
  add(QStringLiteral("Swap selected with... from this frame on"),
      QKeySequence(QStringLiteral("S")), [this] {
        const std::string label = SelectedLabelName();
        if (label.empty()) return;
        const std::string other =
            AskOtherLabel(QStringLiteral("Swap from this frame on"));
        if (!other.empty())
          RequestEdit({EditKind::kSwap, label, other, state_.frame, -1});
      });
  add(QStringLiteral("Unlabel selected in this frame (ghost)"),
      QKeySequence(QStringLiteral("Delete")), [this] {
        const std::string label = SelectedLabelName();
        if (!label.empty())
          RequestEdit({EditKind::kUnlabel, label, "", state_.frame, state_.frame});
      });
  add(QStringLiteral("Unlabel selected from this frame on"),
      QKeySequence(QStringLiteral("Shift+Delete")), [this] {
        const std::string label = SelectedLabelName();
        if (!label.empty())
          RequestEdit({EditKind::kUnlabel, label, "", state_.frame, -1});
      });
  add(QStringLiteral("Fill gap at this frame (spline)"),
      QKeySequence(QStringLiteral("F")), [this] {
        const std::string label = SelectedLabelName();
        if (label.empty()) return;
        const TrackResult& track = *result_->result;
        const int l = state_.selected_label;
        int first = state_.frame;
        int last = state_.frame;
        if (track.At(first, l).source != MarkerSource::kMissing) {
          statusBar()->showMessage(QStringLiteral("%1 is not missing in this frame")
                                       .arg(QString::fromStdString(label)),
                                   3000);
          return;
        }
        while (first > 0 && track.At(first - 1, l).source == MarkerSource::kMissing)
          --first;
        while (last + 1 < track.num_frames &&
               track.At(last + 1, l).source == MarkerSource::kMissing)
          ++last;
        RequestEdit({EditKind::kFillGap, label, "", first, last});
      });
  add(QStringLiteral("Fill gap at this frame (skeleton prediction)"),
      QKeySequence(QStringLiteral("Shift+F")),
      [this] { FillGapFromSkeleton(state_.selected_label, state_.frame); });
  add(QStringLiteral("Fill every gap of selected (spline)"), QKeySequence(), [this] {
    const std::string label = SelectedLabelName();
    if (!label.empty()) RequestEdit({EditKind::kFillGap, label, "", 0, -1});
  });
  add(QStringLiteral("Confirm selected in this frame"),
      QKeySequence(QStringLiteral("Return")), [this] {
        const std::string label = SelectedLabelName();
        if (!label.empty())
          RequestEdit({EditKind::kConfirm, label, "", state_.frame, state_.frame});
      });
  add(QStringLiteral("Confirm every flag of selected"), QKeySequence(), [this] {
    const std::string label = SelectedLabelName();
    if (!label.empty()) RequestEdit({EditKind::kConfirm, label, "", 0, -1});
  });
}

void MainWindow::OpenLabellingDialog() { OpenNamedDialog(QStringLiteral("labelling")); }

QDialog* MainWindow::OpenNamedDialog(const QString& name) {
  if (!capture_) return nullptr;
  QDialog* dialog = nullptr;
  if (name == QStringLiteral("labelling")) {
    auto* labelling = new LabellingDialog(capture_, capture_->marker_set, this);
    connect(labelling, &LabellingDialog::SeedWritten, this, [this](const QString& path) {
      Log(QStringLiteral("seed written to ") + path);
    });
    dialog = labelling;
  } else if (name == QStringLiteral("track") || name == QStringLiteral("track-model") ||
             name == QStringLiteral("calibrate")) {
    const RunKind kind = name == QStringLiteral("track")         ? RunKind::kTrack
                         : name == QStringLiteral("track-model") ? RunKind::kTrackModel
                                                                 : RunKind::kCalibrate;
    auto* track = new TrackRunDialog(capture_, kind, this);
    connect(track, &TrackRunDialog::Finished, this, &MainWindow::AdoptRunResult);
    connect(track, &TrackRunDialog::Calibrated, this,
            [this, track](const QString& model) {
              Log(QStringLiteral("calibrated: ") + model);
              // A rebuild there calibrates with the options of this run.
              if (auto* inspection = qobject_cast<CalibrationDialog*>(
                      OpenNamedDialog(QStringLiteral("calibration:") + model))) {
                inspection->rebuild_options() = track->request().calibrate.calibration;
              }
            });
    dialog = track;
  } else if (name == QStringLiteral("plots") && result_) {
    dialog = new PlotsDialog(capture_, result_, this);
  } else if (name.startsWith(QStringLiteral("calibration:"))) {
    dialog = new CalibrationDialog(name.mid(12).toStdString(), this);
  } else if (name.startsWith(QStringLiteral("calibration-joints:"))) {
    auto* calibration = new CalibrationDialog(name.mid(19).toStdString(), this);
    calibration->ShowJointsPage();
    dialog = calibration;
  } else if (name.startsWith(QStringLiteral("calibration-3d:"))) {
    auto* calibration = new CalibrationDialog(name.mid(15).toStdString(), this);
    calibration->ShowSkeletonPage();
    connect(calibration, &CalibrationDialog::Ready, calibration, [calibration](bool ok) {
      // A frame in the middle of the motion, where joints move.
      if (ok)
        calibration->ShowMotionFrame(
            static_cast<int>(calibration->motion().bodies.size()) / 3);
    });
    dialog = calibration;
  }
  if (dialog == nullptr) return nullptr;
  dialog->setAttribute(Qt::WA_DeleteOnClose);
  dialog->show();
  return dialog;
}

void MainWindow::OpenTrackDialog() { OpenNamedDialog(QStringLiteral("track")); }

void MainWindow::AdoptRunResult(std::shared_ptr<const ResultSnapshot> result) {
  if (!capture_ || !result) return;
  undo_stack_->clear();
  Session session;
  session.capture_dir = capture_->dir;
  session.result_dir = result->dir;
  review_ = std::make_unique<ReviewSession>(
      session, result->result, DefaultSessionFile(result->dir),
      [this](std::shared_ptr<const TrackResult> r) { OnReviewResult(std::move(r)); });
  auto capture = std::make_shared<CaptureSnapshot>(*capture_);
  capture->scene = EstimateSceneFrame(capture->capture, result->result.get(),
                                      capture->truth ? &*capture->truth : nullptr);
  capture_ = capture;
  show_truth_action_->setChecked(false);
  SetResult(std::move(result));
  SetSkeleton(nullptr);
  UpdateTitle();
  // A skeleton-based run's posture curves and model, read on a worker.
  LoadOutcome job;
  job.capture = capture_;
  job.result = result_;
  skeleton_watcher_->setFuture(QtConcurrent::run([job]() mutable {
    LoadSkeletonInto(&job, {});
    return job;
  }));
}

void MainWindow::TrackInBackground() {
  if (!capture_ || track_watcher_->isRunning()) return;
  if (capture_->marker_set_path.empty() || capture_->seed_path.empty()) {
    Log(QStringLiteral("cannot track: the capture has no markerset.toml or seed.csv"));
    emit TrackFinished(false);
    return;
  }
  TrackRunRequest request;
  request.markerset = capture_->marker_set_path;
  request.seed = capture_->seed_path;
  request.output_dir = capture_->dir / "out";
  std::error_code ec;
  fs::create_directories(request.output_dir, ec);
  if (ec || access(request.output_dir.c_str(), W_OK) != 0) {
    request.output_dir =
        fs::path(QStandardPaths::writableLocation(QStandardPaths::CacheLocation)
                     .toStdString()) /
        (capture_->capture.name + "_out");
  }
  // With a calibrated model beside the capture (the demo's), track with the
  // skeleton; otherwise the baseline.
  request.model = FindModelFile({}, capture_->dir);
  request.kind = request.model.empty() ? RunKind::kTrack : RunKind::kTrackModel;
  Log(QStringLiteral("tracking %1 (%2) into %3")
          .arg(QString::fromStdString(capture_->capture.name),
               request.model.empty()
                   ? QStringLiteral("no skeleton")
                   : QStringLiteral("skeleton model ") + ToQString(request.model),
               ToQString(request.output_dir)));
  statusBar()->showMessage(QStringLiteral("Tracking ..."));
  track_watcher_->setFuture(QtConcurrent::run([capture = capture_, request] {
    return RunJob(capture, request, nullptr, nullptr);
  }));
}

void MainWindow::RequestEdit(const TrackEdit& edit) {
  if (!review_) {
    Log(QStringLiteral("no track result to edit"));
    emit EditFailed(QStringLiteral("no track result"));
    return;
  }
  if (edit_watcher_->isRunning()) {
    statusBar()->showMessage(QStringLiteral("An edit is still being applied"), 2000);
    return;
  }
  edit_watcher_->setFuture(QtConcurrent::run(
      [result = review_->current(), edit] { return PrepareEdit(result, edit); }));
}

void MainWindow::OnEditPrepared() {
  PreparedEdit prepared = edit_watcher_->result();
  if (!prepared.error.empty()) {
    const QString message = QString::fromStdString(prepared.error);
    Log(QStringLiteral("edit refused: ") + message);
    statusBar()->showMessage(message, 4000);
    emit EditFailed(message);
    return;
  }
  Log(QStringLiteral("edit: ") + QString::fromStdString(Describe(prepared.edit)));
  try {
    undo_stack_->push(new TrackEditCommand(review_.get(), std::move(prepared)));
  } catch (const std::exception& e) {
    // The session file could not be written: the edit stands, say so.
    Log(QStringLiteral("error: session not saved: ") + QString::fromStdString(e.what()));
  }
  emit EditApplied();
}

void MainWindow::OnReviewResult(std::shared_ptr<const TrackResult> result) {
  if (!capture_ || !result_) return;
  SetResult(MakeResultSnapshot(std::move(result), capture_->capture, result_->dir,
                               result_->report_json));
  UpdateTitle();
}

}  // namespace skeltrack::ui
