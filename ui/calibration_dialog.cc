#include "ui/calibration_dialog.h"

#include <QHeaderView>
#include <QLabel>
#include <QSplitter>
#include <QTabWidget>
#include <QTableWidget>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrent>

#include "ui/chart_widget.h"

namespace skeltrack::ui {
namespace {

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

}  // namespace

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
  joints_ = MakeTable(
      {"Joint", "Method", "Residual mm", "Coverage deg", "Frames", "Fit RMS mm", "Note"},
      this);
  joint_chart_ = new ChartWidget(this);
  page(QStringLiteral("Joint centres"), joints_, joint_chart_);
  markers_ =
      MakeTable({"Marker", "Median mm", "5 %", "95 %", "Fit RMS mm", "Frames"}, this);
  marker_chart_ = new ChartWidget(this);
  page(QStringLiteral("Marker distances"), markers_, marker_chart_);
  sets_ = MakeTable({"Marker set", "Rigidity mm", "Worst pair mm", "Markers"}, this);
  set_chart_ = new ChartWidget(this);
  page(QStringLiteral("Marker sets"), sets_, set_chart_);
  connect(markers_, &QTableWidget::currentCellChanged, this,
          [this](int row, int, int, int) { ShowMarker(row); });

  watcher_ = new QFutureWatcher<LoadedModel>(this);
  connect(watcher_, &QFutureWatcher<LoadedModel>::finished, this,
          &CalibrationDialog::OnLoaded);
  watcher_->setFuture(QtConcurrent::run([path = path_] {
    LoadedModel loaded;
    try {
      loaded.model = std::make_shared<const CalibrationModel>(LoadModel(path));
    } catch (const std::exception& e) {
      loaded.error = QString::fromStdString(e.what());
    }
    return loaded;
  }));
}

CalibrationDialog::~CalibrationDialog() {
  watcher_->disconnect(this);
  watcher_->waitForFinished();
}

void CalibrationDialog::OnLoaded() {
  const LoadedModel loaded = watcher_->result();
  if (!loaded.model) {
    summary_->setText(QStringLiteral("error: ") + loaded.error);
    emit Ready(false);
    return;
  }
  model_ = loaded.model;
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
  summary_->setText(summary);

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
    joints_->setItem(i, 6, Text(j.note + (j.weak_direction ? " (weak direction)" : "")));
    joint_names.push_back(j.joint);
    residual.x.push_back(i);
    residual.y.push_back(j.residual_mm);
    coverage.x.push_back(i);
    coverage.y.push_back(j.coverage_deg / 10.0);
  }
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
  emit Ready(true);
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
