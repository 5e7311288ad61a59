#include "ui/plots_dialog.h"

#include <nlohmann/json.hpp>

#include <QComboBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QTabWidget>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrent>
#include <cmath>
#include <set>

#include "core/evaluation/evaluation.h"
#include "core/io/markerset.h"
#include "ui/colors.h"

namespace skeltrack::ui {
namespace {

const MarkerSource kSources[] = {
    MarkerSource::kTrinocular, MarkerSource::kBinocular,   MarkerSource::kTracked,
    MarkerSource::kMonocular,  MarkerSource::kClosestLimb, MarkerSource::kBound,
    MarkerSource::kPredicted,  MarkerSource::kEdited,      MarkerSource::kMissing};

QString Name(std::string_view text) {
  return QString::fromUtf8(text.data(), static_cast<int>(text.size()));
}

// Per-frame counts of report.json that are not identification steps.
bool IsStepCount(const std::string& key) {
  static const std::set<std::string> kNotSteps = {"centroids", "points", "links_2d",
                                                  "merged", "flagged"};
  return kNotSteps.count(key) == 0;
}

}  // namespace

PlotData BuildPlotData(std::shared_ptr<const CaptureSnapshot> capture,
                       std::shared_ptr<const ResultSnapshot> result) {
  PlotData data;
  const TrackResult& track = *result->result;
  const int n = track.num_frames;
  data.frames.resize(n);
  for (int f = 0; f < n; ++f) data.frames[f] = f;

  for (MarkerSource source : kSources) {
    std::vector<double> counts(n, 0.0);
    for (int f = 0; f < n; ++f) {
      for (int l = 0; l < track.NumLabels(); ++l)
        counts[f] += track.At(f, l).source == source;
    }
    data.source_counts.emplace_back(source, std::move(counts));
  }
  data.residual_mean_px.assign(n, 0.0);
  data.residual_max_px.assign(n, 0.0);
  for (int f = 0; f < n; ++f) {
    double sum = 0.0;
    int count = 0;
    for (int l = 0; l < track.NumLabels(); ++l) {
      const double r = track.At(f, l).residual_px;
      if (std::isnan(r)) continue;
      sum += r;
      ++count;
      data.residual_max_px[f] = std::max(data.residual_max_px[f], r);
    }
    data.residual_mean_px[f] = count > 0 ? sum / count : 0.0;
  }
  // Unbroken since frame 0: a label counts until its first missing frame.
  std::vector<int> first_break(track.NumLabels(), n);
  for (int l = 0; l < track.NumLabels(); ++l) {
    for (int f = 0; f < n; ++f) {
      if (track.At(f, l).source == MarkerSource::kMissing) {
        first_break[l] = f;
        break;
      }
    }
  }
  data.unbroken_present.assign(n, 0.0);
  for (int f = 0; f < n; ++f) {
    int unbroken = 0;
    for (int l = 0; l < track.NumLabels(); ++l) unbroken += first_break[l] > f;
    data.unbroken_present[f] =
        track.NumLabels() > 0 ? double(unbroken) / track.NumLabels() : 0.0;
  }
  try {
    if (capture && capture->truth) {
      const Evaluation evaluation = Evaluate(track, *capture->truth, nullptr,
                                             &capture->capture, EvaluationOptions{});
      data.unbroken_correct = evaluation.unbroken_curve;
      data.accuracy = evaluation.accuracy;
    }
    if (!result->report_json.empty()) {
      const nlohmann::json report = nlohmann::json::parse(result->report_json);
      if (report.contains("per_frame") && report["per_frame"].is_object()) {
        for (const auto& [key, values] : report["per_frame"].items()) {
          if (!IsStepCount(key) || !values.is_array()) continue;
          std::vector<double> counts;
          for (const auto& v : values)
            counts.push_back(v.is_number() ? v.get<double>() : 0.0);
          data.step_counts.emplace_back(key, std::move(counts));
        }
      }
      if (report.contains("skeleton") && report["skeleton"].contains("dofs")) {
        const auto& skeleton = report["skeleton"];
        for (const auto& name : skeleton.value("dof_names", nlohmann::json::array())) {
          data.dof_names.push_back(name.get<std::string>());
        }
        data.dofs.assign(data.dof_names.size(), std::vector<double>(n, std::nan("")));
        const auto& dofs = skeleton["dofs"];
        for (size_t f = 0; f < dofs.size() && static_cast<int>(f) < n; ++f) {
          for (size_t d = 0; d < dofs[f].size() && d < data.dofs.size(); ++d) {
            if (dofs[f][d].is_number()) data.dofs[d][f] = dofs[f][d].get<double>();
          }
        }
      }
    }
  } catch (const std::exception& e) {
    data.error = QString::fromStdString(e.what());
  }
  return data;
}

PlotsDialog::PlotsDialog(std::shared_ptr<const CaptureSnapshot> capture,
                         std::shared_ptr<const ResultSnapshot> result, QWidget* parent)
    : QDialog(parent), capture_(std::move(capture)), result_(std::move(result)) {
  setWindowTitle(QStringLiteral("Plots"));
  resize(1100, 700);
  auto* layout = new QVBoxLayout(this);
  summary_ = new QLabel(QStringLiteral("computing..."), this);
  layout->addWidget(summary_);
  tabs_ = new QTabWidget(this);
  layout->addWidget(tabs_, 1);
  const char* titles[] = {"Identification per step (Fig. 11)", "Sources",
                          "Unbroken trajectories (Fig. 9/10)", "Residuals"};
  for (const char* title : titles) {
    auto* chart = new ChartWidget(tabs_);
    tabs_->addTab(chart, QString::fromLatin1(title));
    charts_.push_back(chart);
  }
  auto* dof_page = new QWidget(tabs_);
  auto* dof_layout = new QVBoxLayout(dof_page);
  auto* row = new QHBoxLayout;
  row->addWidget(new QLabel(QStringLiteral("Joint:"), dof_page));
  joint_box_ = new QComboBox(dof_page);
  row->addWidget(joint_box_, 1);
  dof_layout->addLayout(row);
  dof_chart_ = new ChartWidget(dof_page);
  dof_sources_chart_ = new ChartWidget(dof_page);
  dof_layout->addWidget(dof_chart_, 3);
  dof_layout->addWidget(dof_sources_chart_, 2);
  tabs_->addTab(dof_page, QStringLiteral("DOF curves (Fig. 12)"));
  connect(joint_box_, &QComboBox::currentTextChanged, this, &PlotsDialog::ShowDofs);

  watcher_ = new QFutureWatcher<PlotData>(this);
  connect(watcher_, &QFutureWatcher<PlotData>::finished, this, &PlotsDialog::OnData);
  watcher_->setFuture(QtConcurrent::run(
      [capture = capture_, result = result_] { return BuildPlotData(capture, result); }));
}

PlotsDialog::~PlotsDialog() {
  watcher_->disconnect(this);
  watcher_->waitForFinished();
}

void PlotsDialog::OnData() {
  data_ = watcher_->result();
  QString summary = QStringLiteral("%1 frames, %2 labels")
                        .arg(result_->result->num_frames)
                        .arg(result_->result->NumLabels());
  if (data_.accuracy >= 0) {
    summary += QStringLiteral(", %1 % correct against the simulator's truth")
                   .arg(100.0 * data_.accuracy, 0, 'f', 2);
  }
  if (!data_.error.isEmpty())
    summary += QStringLiteral("  (") + data_.error + QStringLiteral(")");
  summary_->setText(summary);

  std::vector<ChartSeries> steps;
  int i = 0;
  for (const auto& [name, counts] : data_.step_counts) {
    steps.push_back(
        {QString::fromStdString(name), data_.frames, counts, LabelColor(3 * i++)});
  }
  charts_[0]->SetSeries(QStringLiteral("Markers identified by each step"),
                        QStringLiteral("frame"), QStringLiteral("markers"), steps);
  std::vector<ChartSeries> sources;
  for (const auto& [source, counts] : data_.source_counts) {
    const bool any =
        std::any_of(counts.begin(), counts.end(), [](double c) { return c > 0; });
    if (any)
      sources.push_back(
          {Name(ToString(source)), data_.frames, counts, SourceColor(source)});
  }
  for (ChartSeries& s : sources) {
    if (s.name == QStringLiteral("missing")) s.color = QColor(200, 200, 200);
  }
  charts_[1]->SetSeries(QStringLiteral("Markers per source"), QStringLiteral("frame"),
                        QStringLiteral("markers"), sources);
  std::vector<ChartSeries> unbroken = {{QStringLiteral("present, unbroken"), data_.frames,
                                        data_.unbroken_present, QColor(52, 152, 219)}};
  if (!data_.unbroken_correct.empty()) {
    unbroken.push_back({QStringLiteral("correct, unbroken (truth)"), data_.frames,
                        data_.unbroken_correct, QColor(46, 204, 64)});
  }
  charts_[2]->SetSeries(QStringLiteral("Fraction of markers with an unbroken trajectory"),
                        QStringLiteral("frame"), QStringLiteral("fraction"), unbroken);
  charts_[3]->SetSeries(QStringLiteral("Reprojection residual"), QStringLiteral("frame"),
                        QStringLiteral("px"),
                        {{QStringLiteral("mean"), data_.frames, data_.residual_mean_px,
                          QColor(52, 152, 219)},
                         {QStringLiteral("max"), data_.frames, data_.residual_max_px,
                          QColor(231, 76, 60)}});
  // DOFs grouped by joint: names "<joint>_<axis>" or "<joint>.<axis>".
  std::vector<QString> joints;
  for (const std::string& name : data_.dof_names) {
    QString joint = QString::fromStdString(name);
    const int cut = std::max(joint.lastIndexOf('.'), joint.lastIndexOf('_'));
    if (cut > 0) joint = joint.left(cut);
    if (std::find(joints.begin(), joints.end(), joint) == joints.end())
      joints.push_back(joint);
  }
  joint_box_->clear();
  for (const QString& j : joints) joint_box_->addItem(j);
  if (joints.empty()) {
    dof_chart_->SetSeries(
        QStringLiteral("No skeleton DOFs in report.json (track --model)"),
        QStringLiteral("frame"), QString(), {});
  }
  emit Ready();
}

void PlotsDialog::ShowDofs(const QString& joint) {
  if (joint.isEmpty()) return;
  std::vector<ChartSeries> series;
  for (size_t d = 0; d < data_.dof_names.size(); ++d) {
    const QString name = QString::fromStdString(data_.dof_names[d]);
    if (!name.startsWith(joint)) continue;
    std::vector<double> x;
    std::vector<double> y;
    for (size_t f = 0; f < data_.dofs[d].size(); ++f) {
      if (std::isnan(data_.dofs[d][f])) continue;
      x.push_back(static_cast<double>(f));
      y.push_back(data_.dofs[d][f]);
    }
    series.push_back({name, x, y, LabelColor(static_cast<int>(3 * series.size()))});
  }
  dof_chart_->SetSeries(QStringLiteral("DOF of ") + joint, QStringLiteral("frame"),
                        QStringLiteral("mm / rad"), series);
  // Provenance of the joint's markers underneath: how many are measured.
  std::vector<ChartSeries> provenance;
  const TrackResult& track = *result_->result;
  const std::string joint_name = joint.toStdString();
  std::vector<int> labels;
  if (capture_ && capture_->marker_set) {
    for (int l = 0; l < track.NumLabels(); ++l) {
      const int m = capture_->marker_set->Find(track.labels[l]);
      if (m >= 0 &&
          joint_name.find(capture_->marker_set->markers[m].joint) != std::string::npos) {
        labels.push_back(l);
      }
    }
  }
  for (MarkerSource source : kSources) {
    std::vector<double> counts(track.num_frames, 0.0);
    bool any = false;
    for (int f = 0; f < track.num_frames; ++f) {
      for (int l : labels) counts[f] += track.At(f, l).source == source;
      any = any || counts[f] > 0;
    }
    if (any)
      provenance.push_back(
          {Name(ToString(source)), data_.frames, counts, SourceColor(source)});
  }
  dof_sources_chart_->SetSeries(QStringLiteral("Sources of the markers on ") + joint,
                                QStringLiteral("frame"), QStringLiteral("markers"),
                                provenance);
}

}  // namespace skeltrack::ui
