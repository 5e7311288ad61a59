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

#include "core/io/c3d.h"
#include "core/io/trajectory_io.h"
#include "core/tracking/track_report.h"
#include "core/util/atomic_file.h"
#include "ui/options_form.h"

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
    const std::vector<SeedMarker> seed = LoadSeed(request.seed);
    std::vector<std::string> labels;
    for (const MarkerDefinition& m : set.markers) labels.push_back(m.label);
    TrackController controller(capture->capture, labels, request.options);
    auto last_report = start;
    auto result = std::make_shared<const TrackResult>(controller.Run(
        seed,
        [&](int done, int total) {
          const auto now = std::chrono::steady_clock::now();
          if (done < total && now - last_report < std::chrono::milliseconds(50)) return;
          last_report = now;
          const double s = std::chrono::duration<double>(now - start).count();
          if (progress) progress({done, total, s > 0 ? done / s : 0.0});
        },
        stop));
    const TrackReport& report = controller.report();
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

TrackRunDialog::TrackRunDialog(std::shared_ptr<const CaptureSnapshot> capture,
                               QWidget* parent)
    : QDialog(parent), capture_(std::move(capture)) {
  setWindowTitle(QStringLiteral("Track (no skeleton)"));
  resize(760, 820);
  request_.markerset = capture_->marker_set_path;
  request_.seed = capture_->seed_path;
  request_.output_dir = capture_->dir / "out";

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
  output_edit_ = add_path(QStringLiteral("Output folder"), &request_.output_dir, true);
  layout->addLayout(files);

  auto* options_widget = new QWidget;
  auto* form = new QFormLayout(options_widget);
  AddOptionRows(form, QStringLiteral("Tracking loop"), TrackControllerOptions::Registry(),
                &request_.options);
  AddOptionRows(form, QStringLiteral("Reconstruction"), ReconstructionOptions::Registry(),
                &request_.options.reconstruction);
  AddOptionRows(form, QStringLiteral("2-D tracking"), Tracking2dOptions::Registry(),
                &request_.options.tracking_2d);
  AddOptionRows(form, QStringLiteral("3-D tracking"), Tracking3dOptions::Registry(),
                &request_.options.tracking_3d);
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
  run_->setEnabled(false);
  cancel_->setEnabled(true);
  bar_->setValue(0);
  Log(QStringLiteral("tracking %1 into %2")
          .arg(QString::fromStdString(capture_->dir.string()),
               QString::fromStdString(request_.output_dir.string())));
  QPointer<TrackRunDialog> self(this);
  watcher_->setFuture(
      QtConcurrent::run([self, capture = capture_, request = request_, stop = &stop_] {
        return RunTrackJob(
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
  bar_->setMaximum(std::max(1, progress.num_frames));
  bar_->setValue(progress.frames_done);
  const double remaining_s =
      progress.frames_per_s > 0
          ? (progress.num_frames - progress.frames_done) / progress.frames_per_s
          : 0.0;
  rate_->setText(QStringLiteral("%1 frames/s, %2 s left")
                     .arg(progress.frames_per_s, 0, 'f', 0)
                     .arg(remaining_s, 0, 'f', 1));
}

void TrackRunDialog::OnFinished() {
  const TrackRunOutcome outcome = watcher_->result();
  run_->setEnabled(true);
  cancel_->setEnabled(false);
  if (!outcome.error.isEmpty()) {
    Log(QStringLiteral("error: ") + outcome.error);
    rate_->setText(QStringLiteral("failed"));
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
  Log(QStringLiteral("wrote markers.csv, labelled.c3d, report.json to ") +
      QString::fromStdString(request_.output_dir.string()));
  emit Finished(outcome.result);
}

void TrackRunDialog::Log(const QString& line) {
  log_->appendPlainText(QTime::currentTime().toString(QStringLiteral("HH:mm:ss  ")) +
                        line);
}

}  // namespace skeltrack::ui
