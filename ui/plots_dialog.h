#pragma once

#include <QDialog>
#include <QFutureWatcher>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "ui/chart_widget.h"
#include "ui/studio_data.h"

class QComboBox;
class QTabWidget;
class QLabel;

namespace skeltrack::ui {

// The curves of the plots dialog, computed on a worker from a result, its
// report.json and (for simulated captures) the truth.
struct PlotData {
  std::vector<double> frames;
  // Herda et al. Fig. 11: what each step of the loop found, per frame.
  std::vector<std::pair<std::string, std::vector<double>>> step_counts;
  // Markers per source per frame.
  std::vector<std::pair<MarkerSource, std::vector<double>>> source_counts;
  // Fig. 9/10: fraction of labels present without a break since frame 0, and
  // (with truth) correct without a break (core/evaluation).
  std::vector<double> unbroken_present;
  std::vector<double> unbroken_correct;  // empty without truth
  double accuracy = -1.0;                // correct / scored, -1 without truth
  // Reprojection residuals per frame, px: mean and max over the labels.
  std::vector<double> residual_mean_px;
  std::vector<double> residual_max_px;
  // Fig. 12: skeleton DOF curves when report.json has them.
  std::vector<std::string> dof_names;
  std::vector<std::vector<double>> dofs;  // [dof][frame]
  QString error;
};

PlotData BuildPlotData(std::shared_ptr<const CaptureSnapshot> capture,
                       std::shared_ptr<const ResultSnapshot> result);

// Plots of a track result with VTK charts: identification per inventory step
// (Fig. 11), sources over the trial, the unbroken-trajectory curve (Fig. 9/10),
// reprojection residuals, and DOF curves of a chosen joint (Fig. 12) with the
// provenance of its markers below.
class PlotsDialog : public QDialog {
  Q_OBJECT

 public:
  PlotsDialog(std::shared_ptr<const CaptureSnapshot> capture,
              std::shared_ptr<const ResultSnapshot> result, QWidget* parent = nullptr);
  ~PlotsDialog() override;
  // For tests: the charts once Ready() was emitted.
  const std::vector<ChartWidget*>& charts() const { return charts_; }
  const PlotData& data() const { return data_; }

 signals:
  void Ready();

 private:
  void OnData();
  void ShowDofs(const QString& joint);

  std::shared_ptr<const CaptureSnapshot> capture_;
  std::shared_ptr<const ResultSnapshot> result_;
  PlotData data_;
  QFutureWatcher<PlotData>* watcher_ = nullptr;
  QTabWidget* tabs_ = nullptr;
  std::vector<ChartWidget*> charts_;
  ChartWidget* dof_chart_ = nullptr;
  ChartWidget* dof_sources_chart_ = nullptr;
  QComboBox* joint_box_ = nullptr;
  QLabel* summary_ = nullptr;
};

}  // namespace skeltrack::ui
