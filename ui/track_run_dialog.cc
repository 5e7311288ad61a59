#include "ui/track_run_dialog.h"

#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QSplitter>
#include <QTime>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrent>
#include <chrono>
#include <optional>

#include <sstream>

#include "app/commands/track.h"
#include "app/commands/track_model.h"
#include "core/io/c3d.h"
#include "core/io/trajectory_io.h"
#include "core/tracking/track_report.h"
#include "core/util/atomic_file.h"
#include "ui/options_form.h"
#include "ui/skeleton_motion.h"

namespace skeltrack::ui {

namespace fs = std::filesystem;

TrackRunOutcome RunTrackJob(std::shared_ptr<const CaptureSnapshot> capture,
                            const TrackRunRequest& request,
                            const std::function<void(const TrackRunProgress&)>& progress,
                            const std::atomic<bool>* stop) {
  TrackRunOutcome outcome;
  const auto start = std::chrono::steady_clock::now();
  try {
    if (const std::string problem = request.options.Check(); !problem.empty()) {
      throw std::runtime_error("options: " + problem);
    }
    const MarkerSet set = LoadMarkerSet(request.markerset);
    std::string seed_note;
    const std::vector<SeedMarker> seed =
        LoadSeedForCapture(request.seed, capture->capture.mm_per_unit, &seed_note);
    if (!seed_note.empty()) outcome.log += QString::fromStdString(seed_note) + "\n";
    std::vector<std::string> labels;
    for (const MarkerDefinition& m : set.markers) labels.push_back(m.label);
    // The cameras' poses refined from the markers; when they are kept, a
    // copy of the capture carries them (the studio's keeps the calibration
    // it loaded).
    const CameraRefinement refinement = RefineCameraPoses(
        capture->capture.cameras, capture->capture.frames, request.options.reconstruction,
        request.options.camera_refinement);
    for (const std::string& note :
         CameraRefinementNotes(refinement, capture->capture.cameras))
      outcome.log += QString::fromStdString(note) + QLatin1Char('\n');
    std::optional<Capture> refined;
    if (refinement.applied) {
      refined = capture->capture;
      refined->cameras = refinement.cameras;
    }
    TrackController controller(refined ? *refined : capture->capture, labels,
                               request.options);
    auto last_report = start;
    auto result = std::make_shared<const TrackResult>(controller.Run(
        seed,
        [&](int done, int total) {
          const auto now = std::chrono::steady_clock::now();
          if (done < total && now - last_report < std::chrono::milliseconds(50)) return;
          last_report = now;
          const double s = std::chrono::duration<double>(now - start).count();
          if (progress)
            progress({done, total, s > 0 ? done / s : 0.0, QStringLiteral("tracking")});
        },
        stop));
    TrackReport report = controller.report();
    report.camera_refinement = refinement;
    fs::create_directories(request.output_dir);
    WriteMarkersCsv(request.output_dir / "markers.csv", *result);
    WriteC3d(request.output_dir / "labelled.c3d", TrajectoriesFromTrackResult(*result));
    WriteTrackReportJson(request.output_dir / "report.json", report);
    outcome.stopped = report.stopped;
    outcome.frames_done = report.frames_processed;
    for (const std::string& label : report.seeds_not_found) {
      outcome.log +=
          QStringLiteral("seed %1: no reconstructed marker near it in frame 0\n")
              .arg(QString::fromStdString(label));
    }
    for (const std::string& note : SuspectCameraNotes(report))
      outcome.log += QString::fromStdString(note) + QLatin1Char('\n');
    for (const auto& [label, frame] : report.lost) {
      outcome.log += QStringLiteral("%1 lost at frame %2\n")
                         .arg(QString::fromStdString(label))
                         .arg(frame);
    }
    outcome.result =
        MakeResultSnapshot(result, capture->capture, request.output_dir,
                           ReadFileToString(request.output_dir / "report.json"));
  } catch (const std::exception& e) {
    outcome.error = QString::fromStdString(e.what());
  }
  outcome.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return outcome;
}

std::string ToString(RunKind kind) {
  switch (kind) {
    case RunKind::kTrack:
      return "track";
    case RunKind::kTrackModel:
      return "track-model";
    case RunKind::kCalibrate:
      return "calibrate";
  }
  return "track";
}

namespace {

// A progress callback for the engine's per-frame loop: at most every ~50 ms
// (and at the end), with frames/s since `start`.
TrackProgressCallback FrameProgress(
    const std::function<void(const TrackRunProgress&)>& progress, const QString& phase) {
  const auto start = std::chrono::steady_clock::now();
  auto last = std::make_shared<std::chrono::steady_clock::time_point>(start);
  return [progress, phase, start, last](int done, int total) {
    const auto now = std::chrono::steady_clock::now();
    if (done < total && now - *last < std::chrono::milliseconds(50)) return;
    *last = now;
    const double s = std::chrono::duration<double>(now - start).count();
    if (progress) progress({done, total, s > 0 ? done / s : 0.0, phase});
  };
}

}  // namespace

TrackRunOutcome RunModelTrackJob(
    std::shared_ptr<const CaptureSnapshot> capture, const TrackRunRequest& request,
    const std::function<void(const TrackRunProgress&)>& progress,
    const std::atomic<bool>* stop) {
  TrackRunOutcome outcome;
  const auto start = std::chrono::steady_clock::now();
  try {
    TrackCommandOptions options;
    options.capture = capture->dir.string();
    options.markerset = request.markerset.string();
    options.seed = request.seed.string();
    options.output = request.output_dir.string();
    options.model = request.model.string();
    options.skeleton = request.skeleton;
    options.tracking = request.options;
    options.progress = 0;
    std::ostringstream out, err;
    const int code = RunTrackWithModel(
        options, out, err, stop, FrameProgress(progress, QStringLiteral("tracking")));
    outcome.stopped = code == 130;
    outcome.log = QString::fromStdString(err.str() + out.str());
    auto loaded = LoadResultSnapshot(request.output_dir, capture->capture);
    auto result = std::make_shared<ResultSnapshot>(*loaded);
    result->model_path = request.model;
    outcome.frames_done = result->result->num_frames;
    if (outcome.stopped) {
      int done = 0;
      for (const Eigen::VectorXd& d :
           DofsFromReportJson(result->report_json, DefaultSkeleton().NumDofs(),
                              (request.output_dir / "report.json").string())) {
        done += d.size() > 0;
      }
      outcome.frames_done = done;
    }
    outcome.result = std::move(result);
  } catch (const std::exception& e) {
    outcome.error = QString::fromStdString(e.what());
  }
  outcome.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return outcome;
}

TrackRunOutcome RunCalibrateJob(
    std::shared_ptr<const CaptureSnapshot> capture, const TrackRunRequest& request,
    const std::function<void(const TrackRunProgress&)>& progress,
    const std::atomic<bool>* stop) {
  const auto start = std::chrono::steady_clock::now();
  TrackRunRequest track = request;
  track.kind = RunKind::kTrack;
  track.output_dir = request.output_dir / "track";
  TrackRunOutcome outcome = RunTrackJob(capture, track, progress, stop);
  outcome.result.reset();
  if (!outcome.error.isEmpty() || outcome.stopped || (stop != nullptr && *stop)) {
    outcome.stopped = outcome.error.isEmpty();
    return outcome;
  }
  if (progress) progress({0, 0, 0.0, QStringLiteral("calibrating")});
  // The calibration's phases (joints, frames, solver iterations) as
  // "calibrating: PHASE", at most every ~50 ms and at every phase change.
  auto last_phase = std::make_shared<std::string>();
  auto last_time = std::make_shared<std::chrono::steady_clock::time_point>();
  const CalibrationProgressCallback calibration_progress =
      [progress, last_phase, last_time](const CalibrationProgress& p) {
        const auto now = std::chrono::steady_clock::now();
        if (p.phase == *last_phase && now - *last_time < std::chrono::milliseconds(50))
          return;
        *last_phase = p.phase;
        *last_time = now;
        if (progress) {
          progress({p.done, p.total, 0.0,
                    QStringLiteral("calibrating: ") + QString::fromStdString(p.phase)});
        }
      };
  CalibrateCommandOptions options = request.calibrate;
  options.capture.clear();
  options.markers = (track.output_dir / "markers.csv").string();
  options.markerset = request.markerset.string();
  options.seed.clear();
  options.output = (request.output_dir / "MODEL.json").string();
  options.report = (request.output_dir / "report").string();
  options.tracking = request.options;
  std::ostringstream out, err;
  const int code = RunCalibrate(options, out, err, stop, calibration_progress);
  outcome.log += QString::fromStdString(out.str() + err.str());
  if (code == 130) {
    outcome.stopped = true;  // MODEL.json is not written by a stopped calibration
  } else if (code != 0) {
    outcome.error = QString::fromStdString(err.str()).trimmed();
    if (outcome.error.isEmpty()) outcome.error = QStringLiteral("calibrate failed");
  } else {
    outcome.model_path = options.output;
  }
  outcome.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return outcome;
}

TrackRunOutcome RunJob(std::shared_ptr<const CaptureSnapshot> capture,
                       const TrackRunRequest& request,
                       const std::function<void(const TrackRunProgress&)>& progress,
                       const std::atomic<bool>* stop) {
  switch (request.kind) {
    case RunKind::kTrackModel:
      return RunModelTrackJob(std::move(capture), request, progress, stop);
    case RunKind::kCalibrate:
      return RunCalibrateJob(std::move(capture), request, progress, stop);
    case RunKind::kTrack:
      break;
  }
  return RunTrackJob(std::move(capture), request, progress, stop);
}

TrackRunDialog::TrackRunDialog(std::shared_ptr<const CaptureSnapshot> capture,
                               RunKind kind, QWidget* parent)
    : QDialog(parent), capture_(std::move(capture)) {
  request_.kind = kind;
  switch (kind) {
    case RunKind::kTrack:
      setWindowTitle(QStringLiteral("Track (no skeleton)"));
      break;
    case RunKind::kTrackModel:
      setWindowTitle(QStringLiteral("Track with the skeleton model"));
      break;
    case RunKind::kCalibrate:
      setWindowTitle(QStringLiteral("Calibrate the skeleton-and-marker model"));
      break;
  }
  resize(760, 820);
  request_.markerset = capture_->marker_set_path;
  request_.seed = capture_->seed_path;
  request_.output_dir =
      kind == RunKind::kCalibrate ? capture_->dir : capture_->dir / "out";
  if (kind == RunKind::kTrackModel) {
    request_.model = FindModelFile(request_.output_dir, capture_->dir);
  }

  auto* layout = new QVBoxLayout(this);
  auto* files = new QFormLayout;
  auto add_path = [&](const QString& name, fs::path* path, bool directory) {
    auto* row = new QHBoxLayout;
    auto* edit = new QLineEdit(QString::fromStdString(path->string()), this);
    auto* browse = new QPushButton(QStringLiteral("..."), this);
    connect(edit, &QLineEdit::textChanged, this,
            [path](const QString& text) { *path = text.toStdString(); });
    connect(browse, &QPushButton::clicked, this, [this, edit, directory, name] {
      const QString chosen = directory ? QFileDialog::getExistingDirectory(this, name)
                                       : QFileDialog::getOpenFileName(this, name);
      if (!chosen.isEmpty()) edit->setText(chosen);
    });
    row->addWidget(edit);
    row->addWidget(browse);
    files->addRow(name, row);
    return edit;
  };
  markerset_edit_ = add_path(QStringLiteral("Marker set"), &request_.markerset, false);
  seed_edit_ = add_path(QStringLiteral("Seed"), &request_.seed, false);
  if (kind == RunKind::kTrackModel) {
    add_path(QStringLiteral("Model (MODEL.json)"), &request_.model, false);
  }
  output_edit_ = add_path(QStringLiteral("Output folder"), &request_.output_dir, true);
  layout->addLayout(files);

  auto* options_widget = new QWidget;
  auto* form = new QFormLayout(options_widget);
  if (kind == RunKind::kTrackModel) {
    AddOptionRows(form, QStringLiteral("Skeleton tracking"),
                  SkeletonTrackerOptions::Registry(), &request_.skeleton);
    AddOptionRows(form, QStringLiteral("Visibility and occlusion tests"),
                  VisibilityOptions::Registry(), &request_.skeleton.visibility);
    AddOptionRows(form, QStringLiteral("Marker inventory"), InventoryOptions::Registry(),
                  &request_.skeleton.inventory);
    AddOptionRows(form, QStringLiteral("Discovery of unlabelled markers"),
                  DiscoveryOptions::Registry(), &request_.skeleton.discovery);
    AddOptionRows(form, QStringLiteral("Static reflections"),
                  StaticReflectionOptions::Registry(),
                  &request_.skeleton.static_reflections);
    AddOptionRows(form, QStringLiteral("Filling placed runs"), GapFillOptions::Registry(),
                  &request_.skeleton.gap_fill);
    AddOptionRows(form, QStringLiteral("Skeleton fit"), FitterOptions::Registry(),
                  &request_.skeleton.fitter);
  } else if (kind == RunKind::kCalibrate) {
    CalibrateCommandOptions& c = request_.calibrate;
    form->addRow(new QLabel(QStringLiteral("<b>Calibration</b>")));
    AddIntRow(form, QStringLiteral("fit-frames"),
              QStringLiteral("Frames in the global fit of bones and marker offsets"),
              &c.calibration.max_fit_frames, 5, 100000);
    AddNumberRow(form, QStringLiteral("min-coverage"),
                 QStringLiteral("Coverage below which a joint uses its fallback centre"),
                 &c.calibration.joint_centres.min_coverage_deg, 0.0, 180.0,
                 QStringLiteral("deg"));
    AddNumberRow(
        form, QStringLiteral("min-coverage-bracketed"),
        QStringLiteral("Coverage below which a joint two markers of the parent's "
                       "segment bracket (a wrist bar) uses their midpoint"),
        &c.calibration.joint_centres.min_coverage_bracketed_deg, 0.0, 180.0,
        QStringLiteral("deg"));
    AddNumberRow(
        form, QStringLiteral("rigid-range"),
        QStringLiteral("Largest distance range of markers counted as one rigid set"),
        &c.calibration.joint_centres.rigid.max_distance_range_mm, 0.1, 1000.0,
        QStringLiteral("mm"));
    AddIntRow(form, QStringLiteral("stride"),
              QStringLiteral("Use every n-th input frame"), &c.frame_stride, 1, 1000);
    AddIntRow(
        form, QStringLiteral("motion-stride"),
        QStringLiteral("Fit every n-th frame for skeleton.bvh and the motion residuals"),
        &c.motion_stride, 1, 1000);
    AddOptionRows(form, QStringLiteral("Per-frame fit"), FitterOptions::Registry(),
                  &c.calibration.per_frame_fit);
  }
  AddOptionRows(form, QStringLiteral("Tracking loop"), TrackControllerOptions::Registry(),
                &request_.options);
  AddOptionRows(form, QStringLiteral("Reconstruction"), ReconstructionOptions::Registry(),
                &request_.options.reconstruction);
  AddOptionRows(form, QStringLiteral("2-D tracking"), Tracking2dOptions::Registry(),
                &request_.options.tracking_2d);
  AddOptionRows(form, QStringLiteral("3-D tracking"), Tracking3dOptions::Registry(),
                &request_.options.tracking_3d);
  AddOptionRows(form, QStringLiteral("Camera refinement"),
                CameraRefinementOptions::Registry(), &request_.options.camera_refinement);
  auto* scroll = new QScrollArea(this);
  scroll->setWidget(options_widget);
  scroll->setWidgetResizable(true);

  log_ = new QPlainTextEdit(this);
  log_->setReadOnly(true);
  auto* splitter = new QSplitter(Qt::Vertical, this);
  splitter->addWidget(scroll);
  splitter->addWidget(log_);
  splitter->setSizes({560, 160});
  layout->addWidget(splitter, 1);

  auto* progress_row = new QHBoxLayout;
  bar_ = new QProgressBar(this);
  bar_->setRange(0, std::max(1, capture_->capture.NumFrames()));
  bar_->setValue(0);
  rate_ = new QLabel(QStringLiteral("idle"), this);
  rate_->setMinimumWidth(220);
  progress_row->addWidget(bar_, 1);
  progress_row->addWidget(rate_);
  layout->addLayout(progress_row);

  auto* buttons = new QHBoxLayout;
  run_ = new QPushButton(QStringLiteral("&Run"), this);
  cancel_ = new QPushButton(QStringLiteral("&Cancel run"), this);
  cancel_->setEnabled(false);
  auto* close = new QPushButton(QStringLiteral("Close"), this);
  buttons->addStretch(1);
  buttons->addWidget(run_);
  buttons->addWidget(cancel_);
  buttons->addWidget(close);
  layout->addLayout(buttons);
  connect(run_, &QPushButton::clicked, this, &TrackRunDialog::Start);
  connect(cancel_, &QPushButton::clicked, this, &TrackRunDialog::Cancel);
  connect(close, &QPushButton::clicked, this, &QDialog::accept);

  watcher_ = new QFutureWatcher<TrackRunOutcome>(this);
  connect(watcher_, &QFutureWatcher<TrackRunOutcome>::finished, this,
          &TrackRunDialog::OnFinished);
}

TrackRunDialog::~TrackRunDialog() {
  stop_ = true;
  watcher_->disconnect(this);
  watcher_->waitForFinished();
}

bool TrackRunDialog::running() const { return watcher_->isRunning(); }

void TrackRunDialog::Start() {
  if (running()) return;
  stop_ = false;
  phase_.clear();
  run_->setEnabled(false);
  cancel_->setEnabled(true);
  bar_->setValue(0);
  Log(QStringLiteral("%1 %2 into %3")
          .arg(QString::fromStdString(ToString(request_.kind)),
               QString::fromStdString(capture_->dir.string()),
               QString::fromStdString(request_.output_dir.string())));
  QPointer<TrackRunDialog> self(this);
  watcher_->setFuture(
      QtConcurrent::run([self, capture = capture_, request = request_, stop = &stop_] {
        return RunJob(
            capture, request,
            [self](const TrackRunProgress& progress) {
              // Published to the GUI thread as a value; the worker never waits.
              QMetaObject::invokeMethod(
                  self.data(),
                  [self, progress] {
                    if (self) self->OnProgress(progress);
                  },
                  Qt::QueuedConnection);
            },
            stop);
      }));
}

void TrackRunDialog::Cancel() {
  if (!running()) return;
  stop_ = true;
  Log(QStringLiteral("stopping after the current frame..."));
}

void TrackRunDialog::OnProgress(const TrackRunProgress& progress) {
  if (progress.phase != phase_) {
    phase_ = progress.phase;
    emit PhaseChanged(phase_);
  }
  if (progress.num_frames <= 0) {
    // A phase without frame counts (the calibration fit): a busy bar.
    bar_->setRange(0, 0);
    rate_->setText(progress.phase + QStringLiteral("..."));
    if (progress.phase == QStringLiteral("calibrating")) {
      Log(
          QStringLiteral("tracked; calibrating (joint centres, per-frame fits, global "
                         "fit); Cancel stops it without writing MODEL.json"));
    }
    return;
  }
  if (progress.phase.startsWith(QStringLiteral("calibrating"))) {
    // Joints, frames or solver iterations: a count, no frame rate.
    bar_->setMinimum(0);
    bar_->setMaximum(std::max(1, progress.num_frames));
    bar_->setValue(progress.frames_done);
    rate_->setText(QStringLiteral("%1: %2 / %3")
                       .arg(progress.phase)
                       .arg(progress.frames_done)
                       .arg(progress.num_frames));
    return;
  }
  bar_->setMinimum(0);
  bar_->setMaximum(std::max(1, progress.num_frames));
  bar_->setValue(progress.frames_done);
  const double remaining_s =
      progress.frames_per_s > 0
          ? (progress.num_frames - progress.frames_done) / progress.frames_per_s
          : 0.0;
  rate_->setText(QStringLiteral("%1: %2 frames/s, %3 s left")
                     .arg(progress.phase)
                     .arg(progress.frames_per_s, 0, 'f', 0)
                     .arg(remaining_s, 0, 'f', 1));
}

void TrackRunDialog::OnFinished() {
  outcome_ = watcher_->result();
  const TrackRunOutcome& outcome = outcome_;
  run_->setEnabled(true);
  cancel_->setEnabled(false);
  bar_->setRange(0, std::max(1, capture_->capture.NumFrames()));
  if (!outcome.error.isEmpty()) {
    Log(QStringLiteral("error: ") + outcome.error);
    rate_->setText(QStringLiteral("failed"));
    emit Done(false);
    return;
  }
  if (!outcome.log.isEmpty()) Log(outcome.log.trimmed());
  const double rate = outcome.seconds > 0 ? outcome.frames_done / outcome.seconds : 0.0;
  bar_->setValue(outcome.frames_done);
  rate_->setText(QStringLiteral("%1 frames in %2 s (%3 frames/s)%4")
                     .arg(outcome.frames_done)
                     .arg(outcome.seconds, 0, 'f', 2)
                     .arg(rate, 0, 'f', 0)
                     .arg(outcome.stopped ? QStringLiteral(", stopped") : QString()));
  if (request_.kind == RunKind::kCalibrate) {
    if (outcome.model_path.empty()) {
      Log(QStringLiteral("stopped: no MODEL.json written"));
    } else {
      Log(QStringLiteral("wrote ") + QString::fromStdString(outcome.model_path.string()) +
          QStringLiteral(" and the report in ") +
          QString::fromStdString((request_.output_dir / "report").string()));
      emit Calibrated(QString::fromStdString(outcome.model_path.string()));
    }
    emit Done(true);
    return;
  }
  Log(QStringLiteral("wrote markers.csv, labelled.c3d, report.json%1 to ")
          .arg(request_.kind == RunKind::kTrackModel ? QStringLiteral(", skeleton.bvh")
                                                     : QString()) +
      QString::fromStdString(request_.output_dir.string()));
  emit Finished(outcome.result);
  emit Done(true);
}

void TrackRunDialog::Log(const QString& line) {
  log_->appendPlainText(QTime::currentTime().toString(QStringLiteral("HH:mm:ss  ")) +
                        line);
}

}  // namespace skeltrack::ui
