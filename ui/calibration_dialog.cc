#include "ui/calibration_dialog.h"

#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPointer>
#include <QProgressBar>
#include <QPushButton>
#include <QSlider>
#include <QSplitter>
#include <QTabWidget>
#include <QTableWidget>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrent>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/calibration/calibration_report.h"
#include "core/io/trajectory_io.h"
#include "core/io/truth.h"
#include "core/skeleton/bvh.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "ui/chart_widget.h"
#include "ui/colors.h"
#include "ui/options_form.h"
#include "ui/scene_view.h"

namespace skeltrack::ui {
namespace {

namespace fs = std::filesystem;

constexpr int kReviewColumn = 6;

QTableWidget* MakeTable(const QStringList& headers, QWidget* parent) {
  auto* table = new QTableWidget(0, headers.size(), parent);
  table->setHorizontalHeaderLabels(headers);
  table->verticalHeader()->setVisible(false);
  table->verticalHeader()->setDefaultSectionSize(20);
  table->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table->setSelectionBehavior(QAbstractItemView::SelectRows);
  table->horizontalHeader()->setStretchLastSection(true);
  return table;
}

QTableWidgetItem* Number(double value, int decimals = 1) {
  auto* item = new QTableWidgetItem(QString::number(value, 'f', decimals));
  item->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
  return item;
}

QTableWidgetItem* Text(const std::string& text) {
  return new QTableWidgetItem(QString::fromStdString(text));
}

// The verdict, and the one the model was built with (`in_model`).
QString ReviewText(const JointReview& review, const std::string& in_model) {
  QString text;
  if (review.rerun) {
    text = QStringLiteral("re-run: %1, %2 mm, %3 deg")
               .arg(QString::fromStdString(ToString(review.rerun->method)))
               .arg(review.rerun->residual_mm, 0, 'f', 2)
               .arg(review.rerun->coverage_deg, 0, 'f', 1);
  } else if (review.rerun_options) {
    text = QStringLiteral("re-run (min coverage %1 deg, max residual %2 mm)")
               .arg(review.rerun_options->min_coverage_deg, 0, 'f', 1)
               .arg(review.rerun_options->max_residual_mm, 0, 'f', 1);
  }
  if (review.rejected) {
    text = QStringLiteral("rejected: fallback centre");
  } else if (review.accepted) {
    text = QStringLiteral("accepted") + (text.isEmpty() ? "" : "; ") + text;
  }
  if (!in_model.empty()) {
    text += (text.isEmpty() ? QString() : QStringLiteral("; ")) +
            QStringLiteral("in the model: ") + QString::fromStdString(in_model);
  }
  return text;
}

// The calibration motion's labelled trajectories, read as calibrate reads
// them: truth/markers.csv (no source column) as truth, else by extension.
MarkerTrajectories ReadCalibrationTrajectories(const fs::path& path) {
  if (LowerExtension(path) == ".csv") {
    const std::string header = ReadFileToString(path).substr(0, 200);
    if (header.substr(0, header.find('\n')).find("source") == std::string::npos) {
      return ReadTruthMarkers(path);
    }
  }
  return ReadTrajectories(path);
}

}  // namespace

MarkerSet MarkerSetOfModel(const CalibrationModel& model) {
  const SkeletonDefinition& skeleton = DefaultSkeleton();
  MarkerSet set;
  for (const MarkerAttachment& m : model.marker_model.markers) {
    MarkerDefinition d;
    d.label = m.label;
    if (m.joint >= 0 && m.joint < skeleton.NumJoints())
      d.joint = skeleton.joint(m.joint).name;
    if (m.segment >= 0 && m.segment < skeleton.NumSegments())
      d.segment = skeleton.segments()[m.segment].name;
    set.markers.push_back(d);
  }
  return set;
}

std::optional<JointCentreEstimate> ReestimateJointCentre(
    const MarkerTrajectories& trajectories, const CalibrationModel& model,
    const std::string& joint, const JointCentreOptions& options) {
  if (const std::string problem = options.Check(); !problem.empty()) {
    throw InputError("", 0, "joint_centres", problem);
  }
  // The joints before it in the list (its parents' and the pelvis's) with
  // the calibration's default options, `joint` with `options`.
  JointCentreOptions o;
  o.joints = options.joints;
  const auto it = std::find(o.joints.begin(), o.joints.end(), joint);
  if (it == o.joints.end()) return std::nullopt;
  o.joints.erase(it + 1, o.joints.end());
  std::vector<JointCentreEstimate> estimates =
      EstimateJointCentres(trajectories, MarkerSetOfModel(model), DefaultSkeleton(), o,
                           {}, JointCentreOverrides{{joint, options}});
  for (JointCentreEstimate& e : estimates) {
    if (e.joint != joint) continue;
    e.position_in_world.clear();
    return std::move(e);
  }
  return std::nullopt;
}

JointCentreReviews ReviewsOf(const std::vector<JointReview>& review) {
  JointCentreReviews out;
  for (const JointReview& r : review) {
    if (r.rejected) {
      out[r.joint] = {JointVerdict::kRejected, JointCentreOptions{}};
    } else if (r.rerun_options) {
      out[r.joint] = {JointVerdict::kRerun, *r.rerun_options};
    } else if (r.accepted) {
      out[r.joint] = {JointVerdict::kAccepted, JointCentreOptions{}};
    }
  }
  return out;
}

RebuildOutcome RebuildCalibration(const fs::path& model_path,
                                  const CalibrationModel& model,
                                  const MarkerTrajectories& trajectories,
                                  const CalibrationOptions& options,
                                  const fs::path& bvh_path,
                                  const CalibrationProgressCallback& progress,
                                  const std::atomic<bool>* stop) {
  RebuildOutcome out;
  try {
    if (const std::string problem = options.Check(); !problem.empty()) {
      throw InputError("", 0, "calibration", problem);
    }
    const SkeletonDefinition& skeleton = DefaultSkeleton();
    const CalibrationResult result =
        Calibrate(trajectories, MarkerSetOfModel(model), skeleton, options, model.source,
                  model_path.string(), progress, stop);
    if (result.stopped) {
      out.stopped = true;
      return out;
    }
    if (result.fit_frames.empty()) {
      out.error = QStringLiteral("no frame shows the pelvis and both hips: not rebuilt");
      return out;
    }
    // The fitted motion for the 3-D view, about 500 frames of it.
    const int stride = std::max(1, trajectories.num_frames / 500);
    if (progress) progress({"motion fit", 0, 1});
    const MotionFit motion =
        FitMotion(trajectories, skeleton, result, options.per_frame_fit, stride, stop,
                  options.restarts);
    if (motion.stopped) {
      out.stopped = true;
      return out;
    }
    // Nothing was written so far: a stopped or failed rebuild leaves the
    // files as they were. The previous model is kept.
    const fs::path backup = model_path.string() + ".bak";
    std::error_code ec;
    if (fs::is_regular_file(model_path, ec)) {
      fs::copy_file(model_path, backup, fs::copy_options::overwrite_existing);
    }
    WriteFileAtomically(model_path, ModelToJson(skeleton, result.model));
    QStringList log;
    if (model.source_frames > 0 && model.source_frames != trajectories.num_frames) {
      log << QStringLiteral(
                 "the model was calibrated on %1 frames; rebuilt from all %2 "
                 "of its motion")
                 .arg(model.source_frames)
                 .arg(trajectories.num_frames);
    }
    log << QStringLiteral("wrote %1 (previous model in %2)")
               .arg(QString::fromStdString(model_path.string()),
                    QString::fromStdString(backup.string()));
    // The report beside the model, when there is one, follows the new model.
    const fs::path report_dir = model_path.parent_path() / "report";
    if (fs::is_regular_file(report_dir / "report.json", ec)) {
      nlohmann::json reviews = nlohmann::json::object();
      for (const auto& [joint, review] : options.joint_reviews)
        reviews[joint] = ToString(review.verdict);
      WriteCalibrationReport(report_dir, skeleton, result, motion,
                             {{"rebuilt_with_reviews", reviews}});
      log << QStringLiteral("rewrote the report in %1")
                 .arg(QString::fromStdString(report_dir.string()));
    }
    fs::path bvh = bvh_path;
    if (bvh.empty()) bvh = model_path.parent_path() / "report" / "skeleton.bvh";
    if (!motion.dofs.empty()) {
      fs::create_directories(bvh.parent_path());
      const double rate_hz =
          trajectories.frame_rate_hz > 0.0 ? trajectories.frame_rate_hz : 100.0;
      WriteBvh(bvh, skeleton, result.bone_lengths_mm, motion.dofs, stride / rate_hz);
      log << QStringLiteral("wrote %1 (%2 frames, marker RMS %3 mm)")
                 .arg(QString::fromStdString(bvh.string()))
                 .arg(motion.dofs.size())
                 .arg(motion.marker_rms_mm, 0, 'f', 2);
    }
    out.loaded.model = std::make_shared<const CalibrationModel>(LoadModel(model_path));
    out.loaded.motion = LoadCalibrationMotion(model_path, *out.loaded.model);
    out.log = log.join(QStringLiteral("; "));
  } catch (const std::exception& e) {
    out.error = QString::fromStdString(e.what());
    out.loaded.model.reset();
  }
  return out;
}

CalibrationMotion LoadCalibrationMotion(const fs::path& model_path,
                                        const CalibrationModel& model) {
  CalibrationMotion motion;
  QStringList notes;
  const fs::path model_dir = model_path.parent_path();
  std::error_code ec;
  fs::path source = model.source;
  if (!source.empty() && source.is_relative() && !fs::is_regular_file(source, ec)) {
    source = model_dir / source;
  }
  if (!source.empty() && fs::is_regular_file(source, ec)) {
    try {
      motion.trajectories =
          std::make_shared<const MarkerTrajectories>(ReadCalibrationTrajectories(source));
    } catch (const std::exception& e) {
      notes << QStringLiteral("calibration motion not read: ") + e.what();
    }
  } else {
    notes << QStringLiteral(
                 "the calibration motion (%1) is not a trajectories file: no "
                 "markers in 3-D")
                 .arg(QString::fromStdString(model.source));
  }
  std::optional<BvhMotion> bvh;
  for (const fs::path& candidate :
       {model_dir / "report" / "skeleton.bvh", model_dir / "skeleton.bvh"}) {
    if (!fs::is_regular_file(candidate, ec)) continue;
    try {
      bvh = ReadBvh(candidate);
      motion.bvh_path = candidate;
      break;
    } catch (const std::exception& e) {
      notes << QStringLiteral("skeleton not read: ") + e.what();
    }
  }
  if (!bvh)
    notes << QStringLiteral("no skeleton.bvh beside the model: no skeleton in 3-D");
  const double rate_hz = motion.trajectories
                             ? motion.trajectories->frame_rate_hz
                             : (model.frame_rate_hz > 0 ? model.frame_rate_hz : 100.0);
  int frames = motion.trajectories ? motion.trajectories->num_frames : 0;
  if (bvh && frames == 0) {
    frames =
        static_cast<int>(std::lround(bvh->NumFrames() * bvh->frame_time_s * rate_hz));
  }
  motion.bodies.resize(std::max(0, frames));
  if (bvh && bvh->NumFrames() > 0) {
    // skeleton.bvh holds every motion-stride-th frame: each trajectory frame
    // shows the nearest fitted one.
    std::vector<std::shared_ptr<const BodyPose>> fitted(bvh->NumFrames());
    for (int b = 0; b < bvh->NumFrames(); ++b) {
      fitted[b] = std::make_shared<const BodyPose>(BodyPoseFromBvh(*bvh, b));
    }
    for (int f = 0; f < frames; ++f) {
      const int b = static_cast<int>(std::lround(f / rate_hz / bvh->frame_time_s));
      motion.bodies[f] = fitted[std::clamp(b, 0, bvh->NumFrames() - 1)];
    }
  }
  auto scene = std::make_shared<CaptureSnapshot>();
  scene->dir = model_dir;
  scene->capture.name = "calibration";
  scene->capture.frame_rate_hz = rate_hz;
  MarkerTrajectories joints;  // the skeleton's joints frame the view without markers
  if (!motion.trajectories && !motion.bodies.empty() && motion.bodies.front()) {
    const BodyPose& body = *motion.bodies.front();
    for (size_t j = 0; j < body.joints_in_world.size(); ++j)
      joints.labels.push_back("j" + std::to_string(j));
    joints.descriptions.resize(joints.labels.size());
    joints.Resize(1);
    for (size_t j = 0; j < body.joints_in_world.size(); ++j) {
      joints.positions_mm[joints.Index(0, static_cast<int>(j))] = body.joints_in_world[j];
      joints.valid[joints.Index(0, static_cast<int>(j))] = 1;
    }
  }
  scene->scene = EstimateSceneFrame(
      scene->capture, nullptr, motion.trajectories ? motion.trajectories.get() : &joints);
  motion.scene = std::move(scene);
  notes.prepend(QStringLiteral("%1 frames of the calibration motion%2")
                    .arg(frames)
                    .arg(bvh ? QStringLiteral(", skeleton from ") +
                                   QString::fromStdString(motion.bvh_path.string())
                             : QString()));
  motion.note = notes.join(QStringLiteral("; "));
  return motion;
}

CalibrationDialog::CalibrationDialog(const std::filesystem::path& model_path,
                                     QWidget* parent)
    : QDialog(parent), path_(model_path) {
  setWindowTitle(QStringLiteral("Calibration: ") +
                 QString::fromStdString(path_.string()));
  resize(1200, 760);
  auto* layout = new QVBoxLayout(this);
  summary_ = new QLabel(QStringLiteral("reading the model..."), this);
  summary_->setWordWrap(true);
  layout->addWidget(summary_);
  auto* tabs = new QTabWidget(this);
  layout->addWidget(tabs, 1);
  auto page = [&](const QString& name, QTableWidget* table, ChartWidget* chart) {
    auto* splitter = new QSplitter(Qt::Horizontal, tabs);
    splitter->addWidget(table);
    splitter->addWidget(chart);
    splitter->setSizes({520, 680});
    tabs->addTab(splitter, name);
  };
  bones_ = MakeTable(
      {"Bone", "Fitted mm", "Prior mm", "Fitted - prior", "Initial mm", "Source"}, this);
  bone_chart_ = new ChartWidget(this);
  page(QStringLiteral("Bones"), bones_, bone_chart_);
  joints_ = MakeTable({"Joint", "Method", "Residual mm", "Coverage deg", "Frames",
                       "Fit RMS mm", "Review", "Note"},
                      this);
  joint_chart_ = new ChartWidget(this);
  {
    // Per joint: accept, or re-run its centre with the options below.
    auto* left = new QWidget(this);
    auto* column = new QVBoxLayout(left);
    column->setContentsMargins(0, 0, 0, 0);
    column->addWidget(joints_, 1);
    auto* form = new QFormLayout;
    AddNumberRow(form, QStringLiteral("min-coverage"),
                 QStringLiteral("Coverage below which a joint uses its fallback centre"),
                 &joint_options_.min_coverage_deg, 0.0, 180.0, QStringLiteral("deg"));
    AddNumberRow(form, QStringLiteral("max-residual"),
                 QStringLiteral("Sphere-fit residual above which the fallback is used"),
                 &joint_options_.max_residual_mm, 0.1, 1000.0, QStringLiteral("mm"));
    AddNumberRow(
        form, QStringLiteral("rigid-range"),
        QStringLiteral("Largest distance range of markers counted as one rigid set"),
        &joint_options_.rigid.max_distance_range_mm, 0.1, 1000.0, QStringLiteral("mm"));
    column->addLayout(form);
    auto* buttons = new QHBoxLayout;
    auto* accept = new QPushButton(QStringLiteral("&Accept joint"), left);
    auto* reject = new QPushButton(QStringLiteral("Re&ject joint"), left);
    reject->setToolTip(
        QStringLiteral("Drop the functional centre: the joint's marker midpoint, else "
                       "the anthropometric table"));
    auto* rerun = new QPushButton(QStringLiteral("&Re-run joint centre"), left);
    buttons->addWidget(accept);
    buttons->addWidget(reject);
    buttons->addWidget(rerun);
    buttons->addStretch(1);
    column->addLayout(buttons);
    // Calibrate again with the verdicts: progress, cancel, MODEL.json rewritten.
    auto* rebuild_row = new QHBoxLayout;
    rebuild_button_ = new QPushButton(QStringLiteral("Re&build model"), left);
    rebuild_button_->setToolTip(
        QStringLiteral("Calibrate again with the verdicts; MODEL.json is rewritten (the "
                       "previous one kept as MODEL.json.bak)"));
    cancel_rebuild_button_ = new QPushButton(QStringLiteral("Cancel"), left);
    cancel_rebuild_button_->setEnabled(false);
    rebuild_bar_ = new QProgressBar(left);
    rebuild_bar_->setRange(0, 1);
    rebuild_bar_->setValue(0);
    rebuild_bar_->setTextVisible(false);
    rebuild_label_ = new QLabel(left);
    rebuild_label_->setWordWrap(true);
    rebuild_row->addWidget(rebuild_button_);
    rebuild_row->addWidget(cancel_rebuild_button_);
    rebuild_row->addWidget(rebuild_bar_, 1);
    column->addLayout(rebuild_row);
    column->addWidget(rebuild_label_);
    connect(rebuild_button_, &QPushButton::clicked, this, [this] { RebuildModel(); });
    connect(cancel_rebuild_button_, &QPushButton::clicked, this,
            [this] { CancelRebuild(); });
    auto selected_joint = [this]() -> std::string {
      const int row = joints_->currentRow();
      if (!model_ || row < 0 || row >= static_cast<int>(model_->joints.size())) return {};
      return model_->joints[row].joint;
    };
    connect(accept, &QPushButton::clicked, this, [this, selected_joint] {
      if (const std::string j = selected_joint(); !j.empty()) AcceptJoint(j);
    });
    connect(reject, &QPushButton::clicked, this, [this, selected_joint] {
      if (const std::string j = selected_joint(); !j.empty()) RejectJoint(j);
    });
    connect(rerun, &QPushButton::clicked, this, [this, selected_joint] {
      if (const std::string j = selected_joint(); !j.empty()) RerunJoint(j);
    });
    auto* splitter = new QSplitter(Qt::Horizontal, tabs);
    splitter->addWidget(left);
    splitter->addWidget(joint_chart_);
    splitter->setSizes({760, 440});
    tabs->addTab(splitter, QStringLiteral("Joint centres"));
  }
  markers_ =
      MakeTable({"Marker", "Median mm", "5 %", "95 %", "Fit RMS mm", "Frames"}, this);
  marker_chart_ = new ChartWidget(this);
  page(QStringLiteral("Marker distances"), markers_, marker_chart_);
  sets_ = MakeTable({"Marker set", "Rigidity mm", "Worst pair mm", "Markers"}, this);
  set_chart_ = new ChartWidget(this);
  page(QStringLiteral("Marker sets"), sets_, set_chart_);
  connect(markers_, &QTableWidget::currentCellChanged, this,
          [this](int row, int, int, int) { ShowMarker(row); });
  {
    // The fitted skeleton over the calibration motion.
    auto* page3d = new QWidget(tabs);
    auto* column = new QVBoxLayout(page3d);
    scene_ = new SceneView(page3d);
    column->addWidget(scene_, 1);
    auto* row = new QHBoxLayout;
    frame_slider_ = new QSlider(Qt::Horizontal, page3d);
    frame_slider_->setRange(0, 0);
    frame_label_ = new QLabel(QStringLiteral("frame 0"), page3d);
    frame_label_->setMinimumWidth(120);
    row->addWidget(frame_slider_, 1);
    row->addWidget(frame_label_);
    column->addLayout(row);
    connect(frame_slider_, &QSlider::valueChanged, this,
            [this](int frame) { ShowMotionFrame(frame); });
    tabs->addTab(page3d, QStringLiteral("Skeleton 3-D"));
    skeleton_page_ = page3d;
    tabs_ = tabs;
  }
  rerun_watcher_ = new QFutureWatcher<Rerun>(this);
  connect(rerun_watcher_, &QFutureWatcher<Rerun>::finished, this, [this] {
    const Rerun done = rerun_watcher_->result();
    const int row = JointRow(done.joint);
    if (row < 0) return;
    if (!done.error.isEmpty() || !done.estimate) {
      summary_->setText(
          QStringLiteral("re-run of %1 failed: %2")
              .arg(QString::fromStdString(done.joint),
                   done.error.isEmpty() ? QStringLiteral("no estimate") : done.error));
      emit JointRerun(QString::fromStdString(done.joint), false);
      return;
    }
    review_[row].rerun = done.estimate;
    review_[row].rerun_options = done.options;
    review_[row].accepted = false;
    review_[row].rejected = false;
    ShowReview(row);
    SaveReview();
    emit JointRerun(QString::fromStdString(done.joint), true);
  });

  rebuild_watcher_ = new QFutureWatcher<RebuildOutcome>(this);
  connect(rebuild_watcher_, &QFutureWatcher<RebuildOutcome>::finished, this,
          &CalibrationDialog::OnRebuilt);

  watcher_ = new QFutureWatcher<LoadedModel>(this);
  connect(watcher_, &QFutureWatcher<LoadedModel>::finished, this,
          &CalibrationDialog::OnLoaded);
  watcher_->setFuture(QtConcurrent::run([path = path_] {
    LoadedModel loaded;
    try {
      loaded.model = std::make_shared<const CalibrationModel>(LoadModel(path));
      loaded.motion = LoadCalibrationMotion(path, *loaded.model);
    } catch (const std::exception& e) {
      loaded.error = QString::fromStdString(e.what());
    }
    return loaded;
  }));
}

CalibrationDialog::~CalibrationDialog() {
  watcher_->disconnect(this);
  watcher_->waitForFinished();
  rerun_watcher_->disconnect(this);
  rerun_watcher_->waitForFinished();
  rebuild_stop_ = true;
  rebuild_watcher_->disconnect(this);
  rebuild_watcher_->waitForFinished();
}

std::filesystem::path CalibrationDialog::BackupFile() const {
  return path_.string() + ".bak";
}

bool CalibrationDialog::rebuilding() const { return rebuild_watcher_->isRunning(); }

std::filesystem::path CalibrationDialog::ReviewFile() const {
  return path_.parent_path() / (path_.stem().string() + ".review.json");
}

int CalibrationDialog::JointRow(const std::string& joint) const {
  for (size_t i = 0; i < review_.size(); ++i) {
    if (review_[i].joint == joint) return static_cast<int>(i);
  }
  return -1;
}

void CalibrationDialog::ShowReview(int row) {
  const std::string in_model = model_ && row < static_cast<int>(model_->joints.size())
                                   ? model_->joints[row].review
                                   : std::string();
  joints_->setItem(row, kReviewColumn,
                   new QTableWidgetItem(ReviewText(review_[row], in_model)));
}

void CalibrationDialog::SaveReview() {
  // The file `calibrate --review` reads (core/calibration/joint_review.h),
  // with the studio's re-run summaries beside the verdicts.
  nlohmann::json doc = JointReviewsToJson(ReviewsOf(review_), path_.filename().string());
  for (nlohmann::json& entry : doc["joints"]) {
    const int row = JointRow(entry["joint"].get<std::string>());
    if (row < 0) continue;
    const JointReview& r = review_[row];
    entry["accepted"] = r.accepted;
    if (r.rerun) {
      entry["rerun"] = {{"method", ToString(r.rerun->method)},
                        {"note", r.rerun->note},
                        {"residual_mm", r.rerun->residual_mm},
                        {"coverage_deg", r.rerun->coverage_deg},
                        {"frames_used", r.rerun->frames_used}};
    }
  }
  try {
    WriteFileAtomically(ReviewFile(), doc.dump(2) + "\n");
  } catch (const std::exception& e) {
    summary_->setText(QStringLiteral("review not saved: ") + e.what());
  }
}

void CalibrationDialog::AcceptJoint(const std::string& joint) {
  const int row = JointRow(joint);
  if (row < 0) return;
  review_[row].accepted = true;
  review_[row].rejected = false;
  ShowReview(row);
  SaveReview();
}

void CalibrationDialog::RejectJoint(const std::string& joint) {
  const int row = JointRow(joint);
  if (row < 0) return;
  review_[row].rejected = true;
  review_[row].accepted = false;
  review_[row].rerun_options.reset();
  ShowReview(row);
  SaveReview();
}

void CalibrationDialog::RestoreReview() {
  std::error_code ec;
  if (!fs::is_regular_file(ReviewFile(), ec)) return;
  try {
    const JointCentreReviews saved = LoadJointReviews(ReviewFile(), JointCentreOptions{});
    for (const auto& [joint, verdict] : saved) {
      const int row = JointRow(joint);
      if (row < 0) continue;
      JointReview& r = review_[row];
      r.accepted = verdict.verdict == JointVerdict::kAccepted;
      r.rejected = verdict.verdict == JointVerdict::kRejected;
      if (verdict.verdict == JointVerdict::kRerun) r.rerun_options = verdict.options;
    }
  } catch (const std::exception& e) {
    summary_->setText(summary_->text() + QStringLiteral("\nreview file not read: ") +
                      e.what());
  }
}

void CalibrationDialog::RebuildModel() {
  if (!model_ || !motion_.trajectories) {
    last_rebuild_ = RebuildOutcome{};
    last_rebuild_.error = model_ ? QStringLiteral("cannot rebuild: ") + motion_.note
                                 : QStringLiteral("cannot rebuild: no model loaded");
    rebuild_label_->setText(last_rebuild_.error);
    emit Rebuilt(false);
    return;
  }
  if (rebuilding()) return;
  CalibrationOptions options = rebuild_options_;
  options.joint_reviews = ReviewsOf(review_);
  if (const std::string problem = options.Check(); !problem.empty()) {
    last_rebuild_ = RebuildOutcome{};
    last_rebuild_.error = QString::fromStdString(problem);
    rebuild_label_->setText(QStringLiteral("cannot rebuild: ") + last_rebuild_.error);
    emit Rebuilt(false);
    return;
  }
  SaveReview();
  rebuild_stop_ = false;
  rebuild_button_->setEnabled(false);
  cancel_rebuild_button_->setEnabled(true);
  rebuild_bar_->setRange(0, 0);
  rebuild_label_->setText(
      QStringLiteral("rebuilding with %1 verdicts...").arg(options.joint_reviews.size()));
  QPointer<CalibrationDialog> self(this);
  // Published to the GUI thread as values, at most every ~50 ms and at every
  // phase change; the worker never waits for the GUI.
  auto last_phase = std::make_shared<std::string>();
  auto last_time = std::make_shared<std::chrono::steady_clock::time_point>();
  const CalibrationProgressCallback progress = [self, last_phase,
                                                last_time](const CalibrationProgress& p) {
    const auto now = std::chrono::steady_clock::now();
    if (p.phase == *last_phase && now - *last_time < std::chrono::milliseconds(50))
      return;
    *last_phase = p.phase;
    *last_time = now;
    QMetaObject::invokeMethod(
        self.data(),
        [self, p] {
          if (self) self->OnRebuildProgress(p);
        },
        Qt::QueuedConnection);
  };
  rebuild_watcher_->setFuture(QtConcurrent::run(
      [path = path_, model = model_, trajectories = motion_.trajectories, options,
       bvh = motion_.bvh_path, progress, stop = &rebuild_stop_] {
        return RebuildCalibration(path, *model, *trajectories, options, bvh, progress,
                                  stop);
      }));
}

void CalibrationDialog::CancelRebuild() {
  if (!rebuilding()) return;
  rebuild_stop_ = true;
  rebuild_label_->setText(QStringLiteral("stopping..."));
}

void CalibrationDialog::OnRebuildProgress(const CalibrationProgress& progress) {
  if (!rebuilding()) return;
  if (progress.total > 0) {
    rebuild_bar_->setRange(0, progress.total);
    rebuild_bar_->setValue(progress.done);
  } else {
    rebuild_bar_->setRange(0, 0);
  }
  rebuild_label_->setText(QStringLiteral("rebuilding: %1 %2 / %3")
                              .arg(QString::fromStdString(progress.phase))
                              .arg(progress.done)
                              .arg(progress.total));
}

void CalibrationDialog::OnRebuilt() {
  last_rebuild_ = rebuild_watcher_->result();
  rebuild_button_->setEnabled(true);
  cancel_rebuild_button_->setEnabled(false);
  rebuild_bar_->setRange(0, 1);
  rebuild_bar_->setValue(last_rebuild_.loaded.model ? 1 : 0);
  if (!last_rebuild_.loaded.model) {
    rebuild_label_->setText(
        last_rebuild_.stopped ? QStringLiteral("rebuild stopped: MODEL.json unchanged")
                              : QStringLiteral("rebuild failed: ") + last_rebuild_.error);
    emit Rebuilt(false);
    return;
  }
  Populate(last_rebuild_.loaded);
  rebuild_label_->setText(QStringLiteral("rebuilt: ") + last_rebuild_.log);
  emit Rebuilt(true);
}

void CalibrationDialog::RerunJoint(const std::string& joint) {
  if (!model_ || JointRow(joint) < 0) {
    emit JointRerun(QString::fromStdString(joint), false);
    return;
  }
  if (!motion_.trajectories) {
    summary_->setText(QStringLiteral("cannot re-run %1: %2")
                          .arg(QString::fromStdString(joint), motion_.note));
    emit JointRerun(QString::fromStdString(joint), false);
    return;
  }
  if (rerun_watcher_->isRunning()) return;
  rerun_watcher_->setFuture(
      QtConcurrent::run([trajectories = motion_.trajectories, model = model_, joint,
                         options = joint_options_] {
        Rerun rerun;
        rerun.joint = joint;
        rerun.options = options;
        try {
          rerun.estimate = ReestimateJointCentre(*trajectories, *model, joint, options);
        } catch (const std::exception& e) {
          rerun.error = QString::fromStdString(e.what());
        }
        return rerun;
      }));
}

void CalibrationDialog::ShowSkeletonPage() { tabs_->setCurrentWidget(skeleton_page_); }

void CalibrationDialog::ShowJointsPage() { tabs_->setCurrentIndex(1); }

int CalibrationDialog::ShowMotionFrame(int frame) {
  const int frames = static_cast<int>(motion_.bodies.size());
  if (frames == 0) return -1;
  frame = std::clamp(frame, 0, frames - 1);
  SceneView::PointsLayer layer;
  if (motion_.trajectories && frame < motion_.trajectories->num_frames) {
    const MarkerTrajectories& t = *motion_.trajectories;
    for (int m = 0; m < t.NumMarkers(); ++m) {
      if (!t.Valid(frame, m)) continue;
      layer.positions_mm.push_back(t.Position(frame, m));
      layer.colors.push_back(LabelColor(m));
    }
  }
  scene_->ShowPoints(layer, motion_.bodies[frame]);
  frame_label_->setText(QStringLiteral("frame %1 / %2").arg(frame).arg(frames - 1));
  if (frame_slider_->value() != frame) {
    const QSignalBlocker block(frame_slider_);
    frame_slider_->setValue(frame);
  }
  return frame;
}

void CalibrationDialog::OnLoaded() {
  const LoadedModel loaded = watcher_->result();
  if (!loaded.model) {
    summary_->setText(QStringLiteral("error: ") + loaded.error);
    emit Ready(false);
    return;
  }
  Populate(loaded);
  emit Ready(true);
}

void CalibrationDialog::Populate(const LoadedModel& loaded) {
  model_ = loaded.model;
  review_.clear();
  motion_ = loaded.motion;
  const CalibrationModel& m = *model_;
  QString summary =
      QStringLiteral(
          "Skeleton %1, height %2 mm; %3 of %4 frames fitted; marker residual RMS "
          "%5 mm (median %6, 95 % %7).")
          .arg(QString::fromStdString(m.skeleton_name))
          .arg(m.height_mm, 0, 'f', 0)
          .arg(m.fitted_frames)
          .arg(m.source_frames)
          .arg(m.marker_rms_mm, 0, 'f', 1)
          .arg(m.marker_median_mm, 0, 'f', 1)
          .arg(m.marker_p95_mm, 0, 'f', 1);
  if (!m.unattached_markers.empty()) {
    QStringList names;
    for (const std::string& label : m.unattached_markers)
      names << QString::fromStdString(label);
    summary += QStringLiteral(" Not attached: ") + names.join(QStringLiteral(", "));
  }
  summary_->setText(summary + QStringLiteral("\n") + motion_.note);

  bones_->setRowCount(static_cast<int>(m.bones.size()));
  std::vector<std::string> bone_names;
  ChartSeries fitted{QStringLiteral("fitted"), {}, {}, QColor(52, 152, 219), true};
  ChartSeries prior{
      QStringLiteral("anthropometric prior"), {}, {}, QColor(230, 126, 34), true};
  for (int i = 0; i < static_cast<int>(m.bones.size()); ++i) {
    const BoneStatistics& b = m.bones[i];
    bones_->setItem(i, 0, Text(b.name));
    bones_->setItem(i, 1, Number(b.fitted_mm));
    bones_->setItem(i, 2, Number(b.prior_mm));
    bones_->setItem(i, 3, Number(b.fitted_mm - b.prior_mm));
    bones_->setItem(i, 4, Number(b.initial_mm));
    bones_->setItem(i, 5, Text(b.source));
    bone_names.push_back(b.name);
    fitted.x.push_back(i);
    fitted.y.push_back(b.fitted_mm);
    prior.x.push_back(i);
    prior.y.push_back(b.prior_mm);
  }
  bones_->resizeColumnsToContents();
  bone_chart_->SetSeries(QStringLiteral("Bone lengths: fitted vs prior"), QString(),
                         QStringLiteral("mm"), {fitted, prior}, bone_names);

  joints_->setRowCount(static_cast<int>(m.joints.size()));
  std::vector<std::string> joint_names;
  ChartSeries residual{
      QStringLiteral("centre residual mm"), {}, {}, QColor(231, 76, 60), true};
  ChartSeries coverage{
      QStringLiteral("coverage deg / 10"), {}, {}, QColor(46, 204, 64), true};
  for (int i = 0; i < static_cast<int>(m.joints.size()); ++i) {
    const JointStatistics& j = m.joints[i];
    joints_->setItem(i, 0, Text(j.joint));
    joints_->setItem(i, 1, Text(j.method));
    joints_->setItem(i, 2, Number(j.residual_mm));
    joints_->setItem(i, 3, Number(j.coverage_deg));
    joints_->setItem(i, 4, Number(j.frames_used, 0));
    joints_->setItem(i, 5, Number(j.skeleton_fit_rms_mm));
    joints_->setItem(i, 7, Text(j.note + (j.weak_direction ? " (weak direction)" : "")));
    review_.push_back({j.joint, false, false, std::nullopt, std::nullopt});
    joint_names.push_back(j.joint);
    residual.x.push_back(i);
    residual.y.push_back(j.residual_mm);
    coverage.x.push_back(i);
    coverage.y.push_back(j.coverage_deg / 10.0);
  }
  RestoreReview();
  for (int i = 0; i < static_cast<int>(review_.size()); ++i) ShowReview(i);
  joints_->resizeColumnsToContents();
  joint_chart_->SetSeries(QStringLiteral("Centre of rotation: residual and coverage"),
                          QString(), QString(), {residual, coverage}, joint_names);

  markers_->setRowCount(static_cast<int>(m.marker_statistics.size()));
  for (int i = 0; i < static_cast<int>(m.marker_statistics.size()); ++i) {
    const MarkerStatistics& s = m.marker_statistics[i];
    const auto& q = s.distance_quantiles_mm;
    markers_->setItem(i, 0, Text(s.label));
    markers_->setItem(i, 1, Number(q.size() > 2 ? q[2] : 0.0));
    markers_->setItem(i, 2, Number(q.size() > 0 ? q[0] : 0.0));
    markers_->setItem(i, 3, Number(q.size() > 4 ? q[4] : 0.0));
    markers_->setItem(i, 4, Number(s.fit_residual_rms_mm));
    markers_->setItem(i, 5, Number(s.frames, 0));
  }
  markers_->resizeColumnsToContents();
  if (!m.marker_statistics.empty()) {
    markers_->selectRow(0);
    ShowMarker(0);
  }

  sets_->setRowCount(static_cast<int>(m.marker_sets.size()));
  std::vector<std::string> set_names;
  ChartSeries rigidity{QStringLiteral("rigidity mm"), {}, {}, QColor(155, 89, 182), true};
  for (int i = 0; i < static_cast<int>(m.marker_sets.size()); ++i) {
    const MarkerSetStatistics& s = m.marker_sets[i];
    QStringList names;
    for (const std::string& label : s.markers) names << QString::fromStdString(label);
    sets_->setItem(i, 0, Text(s.name));
    sets_->setItem(i, 1, Number(s.rigidity_mm, 2));
    sets_->setItem(i, 2, Number(s.max_distance_std_mm, 2));
    sets_->setItem(i, 3, new QTableWidgetItem(names.join(QStringLiteral(" "))));
    set_names.push_back(s.name);
    rigidity.x.push_back(i);
    rigidity.y.push_back(s.rigidity_mm);
  }
  sets_->resizeColumnsToContents();
  set_chart_->SetSeries(QStringLiteral("Rigidity of the marker sets"), QString(),
                        QStringLiteral("mm"), {rigidity}, set_names);
  if (motion_.scene) {
    scene_->SetCapture(motion_.scene);
    frame_slider_->setRange(0, std::max(0, static_cast<int>(motion_.bodies.size()) - 1));
    ShowMotionFrame(std::clamp(frame_slider_->value(), 0,
                               std::max(0, static_cast<int>(motion_.bodies.size()) - 1)));
  }
}

void CalibrationDialog::ShowMarker(int row) {
  if (!model_ || row < 0 || row >= static_cast<int>(model_->marker_statistics.size()))
    return;
  const MarkerStatistics& s = model_->marker_statistics[row];
  ChartSeries histogram{QStringLiteral("frames"), {}, {}, QColor(52, 152, 219), true};
  for (size_t i = 0; i < s.histogram_counts.size(); ++i) {
    histogram.x.push_back(s.histogram_min_mm + (i + 0.5) * s.histogram_bin_mm);
    histogram.y.push_back(s.histogram_counts[i]);
  }
  marker_chart_->SetSeries(
      QStringLiteral("Marker-to-joint distance of ") + QString::fromStdString(s.label),
      QStringLiteral("mm"), QStringLiteral("frames"), {histogram});
}

}  // namespace skeltrack::ui
