#include "ui/labelling_dialog.h"

#include <QComboBox>
#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QPushButton>
#include <QShortcut>
#include <QSplitter>
#include <QTableWidget>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrent>
#include <set>

#include "ui/binocular_dialog.h"
#include "ui/camera_view.h"
#include "ui/colors.h"
#include "ui/scene_view.h"
#include "ui/skeleton_sketch.h"

namespace skeltrack::ui {
namespace {

const char* const kJointNames[] = {"pelvis",     "lumbar",  "neck",    "l_shoulder",
                                   "r_shoulder", "l_elbow", "r_elbow", "l_wrist",
                                   "r_wrist",    "l_hip",   "r_hip",   "l_knee",
                                   "r_knee",     "l_ankle", "r_ankle"};

QColor UnlabelledPointColor() { return QColor(200, 200, 200); }
QColor BinocularPointColor() { return QColor(255, 220, 60); }

}  // namespace

LabellingDialog::LabellingDialog(std::shared_ptr<const CaptureSnapshot> capture,
                                 std::optional<MarkerSet> marker_set, QWidget* parent)
    : QDialog(parent), capture_(std::move(capture)), initial_set_(std::move(marker_set)) {
  setWindowTitle(QStringLiteral("First-frame labelling"));
  resize(1500, 900);

  auto* views = new QSplitter(Qt::Vertical, this);
  scene_ = new SceneView(views);
  cameras_ = new CameraGrid(views);
  views->addWidget(scene_);
  views->addWidget(cameras_);
  views->setSizes({520, 380});

  auto* side = new QWidget(this);
  auto* side_layout = new QVBoxLayout(side);
  current_ = new QLabel(side);
  QFont big = current_->font();
  big.setPointSizeF(big.pointSizeF() * 1.5);
  big.setBold(true);
  current_->setFont(big);
  current_->setWordWrap(true);
  progress_ = new QLabel(QStringLiteral("reconstructing the first frame..."), side);
  table_ = new QTableWidget(0, 3, side);
  table_->setHorizontalHeaderLabels(
      {QStringLiteral("Label"), QStringLiteral("Joint"), QStringLiteral("Point")});
  table_->verticalHeader()->setVisible(false);
  table_->verticalHeader()->setDefaultSectionSize(20);
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->setSelectionMode(QAbstractItemView::SingleSelection);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->horizontalHeader()->setStretchLastSection(true);
  connect(table_, &QTableWidget::cellClicked, this, [this](int row, int) {
    if (!model_) return;
    model_->SetCurrentLabel(row);
    Refresh();
  });
  sketch_ = new SkeletonSketch(side);

  auto* skip = new QPushButton(QStringLiteral("Skip"), side);
  skip->setToolTip(QStringLiteral("Leave the current label unlabelled (Tab)"));
  connect(skip, &QPushButton::clicked, this, [this] {
    if (!model_) return;
    model_->Skip();
    Refresh();
  });
  auto* clear = new QPushButton(QStringLiteral("Clear"), side);
  clear->setToolTip(QStringLiteral("Take the current label off its point (Backspace)"));
  connect(clear, &QPushButton::clicked, this, [this] {
    if (!model_) return;
    model_->ClearLabel(model_->current_label());
    Refresh();
  });
  new QShortcut(QKeySequence(Qt::Key_Tab), this, [skip] { skip->click(); });
  new QShortcut(QKeySequence(Qt::Key_Backspace), this, [clear] { clear->click(); });
  auto* row1 = new QHBoxLayout;
  row1->addWidget(skip);
  row1->addWidget(clear);

  auto* load_set = new QPushButton(QStringLiteral("Load marker set..."), side);
  connect(load_set, &QPushButton::clicked, this, &LabellingDialog::LoadMarkerSetDialog);
  auto* add_marker = new QPushButton(QStringLiteral("Add marker..."), side);
  connect(add_marker, &QPushButton::clicked, this, &LabellingDialog::AddMarkerDialog);
  auto* remove_marker = new QPushButton(QStringLiteral("Remove marker"), side);
  connect(remove_marker, &QPushButton::clicked, this, [this] {
    if (!model_ || model_->current_label() < 0) return;
    model_->RemoveMarker(model_->current_label());
    Refresh();
  });
  auto* save_set = new QPushButton(QStringLiteral("Save marker set..."), side);
  connect(save_set, &QPushButton::clicked, this, &LabellingDialog::SaveMarkerSetDialog);
  auto* row2 = new QHBoxLayout;
  row2->addWidget(load_set);
  row2->addWidget(add_marker);
  auto* row3 = new QHBoxLayout;
  row3->addWidget(remove_marker);
  row3->addWidget(save_set);
  auto* binocular = new QPushButton(QStringLiteral("Confirm binocular matches..."), side);
  connect(binocular, &QPushButton::clicked, this,
          &LabellingDialog::ConfirmBinocularDialog);
  auto* write_seed = new QPushButton(QStringLiteral("Write seed.csv..."), side);
  write_seed->setDefault(true);
  connect(write_seed, &QPushButton::clicked, this, &LabellingDialog::WriteSeedDialog);
  auto* close = new QPushButton(QStringLiteral("Close"), side);
  connect(close, &QPushButton::clicked, this, &QDialog::accept);

  side_layout->addWidget(current_);
  side_layout->addWidget(progress_);
  side_layout->addWidget(table_, 3);
  side_layout->addWidget(sketch_, 2);
  side_layout->addLayout(row1);
  side_layout->addLayout(row2);
  side_layout->addLayout(row3);
  side_layout->addWidget(binocular);
  side_layout->addWidget(write_seed);
  side_layout->addWidget(close);

  auto* splitter = new QSplitter(Qt::Horizontal, this);
  splitter->addWidget(views);
  splitter->addWidget(side);
  splitter->setSizes({1100, 400});
  auto* layout = new QHBoxLayout(this);
  layout->setContentsMargins(4, 4, 4, 4);
  layout->addWidget(splitter);

  connect(scene_, &SceneView::PointPicked, this, &LabellingDialog::PickPoint);
  connect(cameras_, &CameraGrid::CentroidClicked, this,
          &LabellingDialog::OnCentroidClicked);

  scene_->SetCapture(capture_);
  cameras_->SetCapture(capture_);
  watcher_ = new QFutureWatcher<FramePoints>(this);
  connect(watcher_, &QFutureWatcher<FramePoints>::finished, this,
          &LabellingDialog::OnReconstructed);
  watcher_->setFuture(QtConcurrent::run(
      [capture = capture_] { return ReconstructFramePoints(capture->capture, 0); }));
}

LabellingDialog::~LabellingDialog() {
  watcher_->disconnect(this);
  watcher_->waitForFinished();
}

void LabellingDialog::OnReconstructed() {
  FramePoints points = watcher_->result();
  int binocular = 0;
  for (const ReconstructedPoint& p : points.points)
    binocular += p.origin == PointOrigin::kBinocular;
  progress_->setText(QStringLiteral("frame 0: %1 markers reconstructed (%2 binocular)")
                         .arg(points.points.size())
                         .arg(binocular));
  model_ = std::make_unique<LabellingModel>(std::move(points),
                                            initial_set_ ? *initial_set_ : MarkerSet{});
  Refresh();
  emit Ready();
}

void LabellingDialog::SetMarkerSet(MarkerSet marker_set) {
  if (!model_) {
    initial_set_ = std::move(marker_set);
    return;
  }
  model_->SetMarkerSet(std::move(marker_set));
  Refresh();
}

void LabellingDialog::PickPoint(int point) {
  if (!model_ || point < 0 || point >= model_->NumPoints()) return;
  if (model_->current_label() < 0) {
    progress_->setText(QStringLiteral("add markers to the marker set first"));
    return;
  }
  if (!model_->AssignCurrent(point)) {
    progress_->setText(QStringLiteral("that point was rejected as a binocular match"));
  }
  Refresh();
}

void LabellingDialog::OnCentroidClicked(int camera, int centroid) {
  if (!model_ || centroid < 0) return;
  for (int p = 0; p < model_->NumPoints(); ++p) {
    for (const CentroidRef& ref : model_->points().points[p].centroids) {
      if (ref.camera == camera && ref.index == centroid) {
        PickPoint(p);
        return;
      }
    }
  }
  progress_->setText(QStringLiteral("that centroid made no 3-D point"));
}

void LabellingDialog::Refresh() {
  if (!model_) return;
  const MarkerSet& set = model_->marker_set();
  const int current = model_->current_label();
  // Table.
  table_->setRowCount(set.NumMarkers());
  for (int l = 0; l < set.NumMarkers(); ++l) {
    auto* label = new QTableWidgetItem(QString::fromStdString(set.markers[l].label));
    label->setData(Qt::DecorationRole, LabelColor(l));
    table_->setItem(l, 0, label);
    table_->setItem(l, 1,
                    new QTableWidgetItem(QString::fromStdString(set.markers[l].joint)));
    const int p = model_->PointOfLabel(l);
    table_->setItem(
        l, 2, new QTableWidgetItem(p >= 0 ? QStringLiteral("#%1").arg(p) : QString()));
  }
  if (current >= 0) table_->selectRow(current);
  // Current label and the sketch.
  if (current >= 0) {
    const MarkerDefinition& m = set.markers[current];
    current_->setText(
        QStringLiteral("Click the marker %1  (%2)")
            .arg(QString::fromStdString(m.label), QString::fromStdString(m.joint)));
    sketch_->SetHighlight(m.joint, LabelColor(current));
  } else {
    current_->setText(QStringLiteral("Build or load a marker set"));
    sketch_->SetHighlight("", Qt::white);
  }
  std::set<std::string> done;
  std::set<std::string> pending;
  for (int l = 0; l < set.NumMarkers(); ++l) {
    (model_->PointOfLabel(l) >= 0 ? done : pending).insert(set.markers[l].joint);
  }
  for (const std::string& j : pending) done.erase(j);
  sketch_->SetDoneJoints(done);
  if (model_->NumAssigned() == set.NumMarkers() && set.NumMarkers() > 0) {
    current_->setText(
        QStringLiteral("All %1 labels placed: write seed.csv").arg(set.NumMarkers()));
  }

  // 3-D points.
  SceneView::PointsLayer layer;
  auto names = std::make_shared<std::vector<std::string>>();
  for (const MarkerDefinition& m : set.markers) names->push_back(m.label);
  FrameView frame;
  frame.frame = model_->points().frame;
  const Capture& capture = capture_->capture;
  frame.cameras.resize(capture.cameras.size());
  for (int c = 0; c < capture.NumCameras(); ++c) {
    for (const Eigen::Vector2d& pixel : capture.frames[frame.frame][c]) {
      frame.cameras[c].centroids.push_back({pixel, CentroidRole::kUnused, -1});
    }
  }
  for (int p = 0; p < model_->NumPoints(); ++p) {
    const ReconstructedPoint& point = model_->points().points[p];
    const int l = model_->LabelOfPoint(p);
    const bool binocular = point.origin == PointOrigin::kBinocular;
    QColor color = l >= 0      ? LabelColor(l)
                   : binocular ? BinocularPointColor()
                               : UnlabelledPointColor();
    if (model_->Rejected(p)) color = QColor(90, 60, 60);
    layer.positions_mm.push_back(point.position_in_world_mm);
    layer.colors.push_back(color);
    layer.texts.push_back(l >= 0      ? set.markers[l].label
                          : binocular ? std::string("2 cams")
                                      : "");
    for (const CentroidRef& ref : point.centroids) {
      if (ref.camera < 0 || ref.camera >= capture.NumCameras()) continue;
      auto& centroids = frame.cameras[ref.camera].centroids;
      if (ref.index < 0 || ref.index >= static_cast<int>(centroids.size())) continue;
      if (l >= 0) {
        centroids[ref.index].role = CentroidRole::kLabelled;
        centroids[ref.index].label = l;
      }
    }
    if (l < 0) continue;
    for (int c = 0; c < capture.NumCameras(); ++c) {
      const auto pixel = capture.cameras[c].Project(point.position_in_world_mm);
      if (!pixel || !capture.cameras[c].InImage(*pixel)) continue;
      bool seen = false;
      for (const CentroidRef& ref : point.centroids) seen = seen || ref.camera == c;
      frame.cameras[c].projections.push_back(
          {l, *pixel, seen, MarkerSource::kTrinocular});
    }
  }
  scene_->ShowPoints(layer);
  cameras_->SetLabelNames(names);
  DisplayState state;
  state.selected_label = current;
  cameras_->ShowFrame(std::make_shared<const FrameView>(std::move(frame)), nullptr,
                      state);
}

void LabellingDialog::LoadMarkerSetDialog() {
  const QString path =
      QFileDialog::getOpenFileName(this, QStringLiteral("Marker set"), QString(),
                                   QStringLiteral("Marker set (*.toml)"));
  if (path.isEmpty()) return;
  try {
    SetMarkerSet(LoadMarkerSet(path.toStdString()));
  } catch (const std::exception& e) {
    QMessageBox::warning(this, QStringLiteral("Marker set"),
                         QString::fromStdString(e.what()));
  }
}

void LabellingDialog::AddMarkerDialog() {
  if (!model_) return;
  QDialog dialog(this);
  dialog.setWindowTitle(QStringLiteral("Add marker"));
  auto* form = new QFormLayout(&dialog);
  auto* label = new QLineEdit(&dialog);
  auto* joint = new QComboBox(&dialog);
  for (const char* name : kJointNames) joint->addItem(QString::fromLatin1(name));
  auto* segment = new QLineEdit(&dialog);
  form->addRow(QStringLiteral("Label"), label);
  form->addRow(QStringLiteral("Joint"), joint);
  form->addRow(QStringLiteral("Segment (optional)"), segment);
  auto* buttons =
      new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, &dialog);
  form->addRow(buttons);
  connect(buttons, &QDialogButtonBox::accepted, &dialog, &QDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
  if (dialog.exec() != QDialog::Accepted) return;
  const MarkerDefinition marker{label->text().trimmed().toStdString(),
                                joint->currentText().toStdString(),
                                segment->text().trimmed().toStdString()};
  if (!model_->AddMarker(marker)) {
    QMessageBox::warning(this, QStringLiteral("Add marker"),
                         QStringLiteral("The label must be new and not empty."));
    return;
  }
  model_->SetCurrentLabel(model_->NumLabels() - 1);
  Refresh();
}

void LabellingDialog::SaveMarkerSetDialog() {
  if (!model_) return;
  const QString path = QFileDialog::getSaveFileName(
      this, QStringLiteral("Save marker set"), QStringLiteral("markerset.toml"),
      QStringLiteral("Marker set (*.toml)"));
  if (path.isEmpty()) return;
  try {
    WriteMarkerSet(path.toStdString(), model_->marker_set());
  } catch (const std::exception& e) {
    QMessageBox::warning(this, QStringLiteral("Marker set"),
                         QString::fromStdString(e.what()));
  }
}

QString LabellingDialog::WriteSeedFile(const std::filesystem::path& path) {
  if (!model_) return QStringLiteral("the first frame is not reconstructed yet");
  try {
    WriteSeed(path, model_->Seed());
  } catch (const std::exception& e) {
    return QString::fromStdString(e.what());
  }
  emit SeedWritten(QString::fromStdString(path.string()));
  return {};
}

void LabellingDialog::WriteSeedDialog() {
  const QString path = QFileDialog::getSaveFileName(
      this, QStringLiteral("Write seed.csv"),
      QString::fromStdString((capture_->dir / "seed.csv").string()),
      QStringLiteral("Seed (*.csv)"));
  if (path.isEmpty()) return;
  const QString error = WriteSeedFile(path.toStdString());
  if (!error.isEmpty()) QMessageBox::warning(this, QStringLiteral("seed.csv"), error);
}

void LabellingDialog::ConfirmBinocularDialog() {
  if (!model_) return;
  BinocularDialog dialog(capture_, model_.get(), this);
  dialog.exec();
  Refresh();
}

}  // namespace skeltrack::ui
