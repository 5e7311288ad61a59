#pragma once

#include <QDialog>
#include <QFutureWatcher>
#include <filesystem>
#include <memory>

#include "core/calibration/calibration_model.h"

class QLabel;
class QTableWidget;

namespace skeltrack::ui {

class ChartWidget;

// A MODEL.json read on a worker (or the error).
struct LoadedModel {
  std::shared_ptr<const CalibrationModel> model;
  QString error;
};

// Calibration inspection (after `calibrate`, or opening MODEL.json): tables
// and VTK charts of the bone lengths fitted against the anthropometric prior,
// per joint the centre-of-rotation residual and coverage, per marker the
// marker-to-joint distance distribution, and the rigidity of each marker set.
class CalibrationDialog : public QDialog {
  Q_OBJECT

 public:
  explicit CalibrationDialog(const std::filesystem::path& model_path,
                             QWidget* parent = nullptr);
  ~CalibrationDialog() override;
  std::shared_ptr<const CalibrationModel> model() const { return model_; }

 signals:
  void Ready(bool ok);

 private:
  void OnLoaded();
  void ShowMarker(int row);

  std::filesystem::path path_;
  std::shared_ptr<const CalibrationModel> model_;
  QFutureWatcher<LoadedModel>* watcher_ = nullptr;
  QLabel* summary_ = nullptr;
  QTableWidget* bones_ = nullptr;
  QTableWidget* joints_ = nullptr;
  QTableWidget* markers_ = nullptr;
  QTableWidget* sets_ = nullptr;
  ChartWidget* bone_chart_ = nullptr;
  ChartWidget* joint_chart_ = nullptr;
  ChartWidget* marker_chart_ = nullptr;
  ChartWidget* set_chart_ = nullptr;
};

}  // namespace skeltrack::ui
