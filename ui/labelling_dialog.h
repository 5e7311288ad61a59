#pragma once

#include <QDialog>
#include <QFutureWatcher>
#include <filesystem>
#include <memory>
#include <optional>

#include "ui/labelling_model.h"
#include "ui/studio_data.h"

class QLabel;
class QTableWidget;

namespace skeltrack::ui {

class CameraGrid;
class SceneView;
class SkeletonSketch;

// First-frame labelling: the reconstructed markers of the capture's first
// frame, each given a label of the marker set by clicking it in the 3-D view
// or a camera view while that label is current; the current label then
// advances to the next unlabelled one (as Nexus and Motive do). The label's
// joint is shown on a skeleton sketch. Works with a marker set file or one
// built in the dialog; writes the seed.csv the CLI takes (WriteSeed).
// Reconstruction runs on a worker thread; Ready() says when it is done.
class LabellingDialog : public QDialog {
  Q_OBJECT

 public:
  LabellingDialog(std::shared_ptr<const CaptureSnapshot> capture,
                  std::optional<MarkerSet> marker_set, QWidget* parent = nullptr);
  ~LabellingDialog() override;

  // Null until the first frame is reconstructed.
  LabellingModel* model() const { return model_.get(); }
  // Writes seed.csv (atomically, through core/io); returns "" or the error.
  QString WriteSeedFile(const std::filesystem::path& path);
  // Gives the current label to a point, as a click on it does.
  void PickPoint(int point);
  // Replaces the marker set (keeping assignments of labels it still has).
  void SetMarkerSet(MarkerSet marker_set);

 signals:
  void Ready();
  void SeedWritten(const QString& path);

 private:
  void OnReconstructed();
  void Refresh();
  void OnCentroidClicked(int camera, int centroid);
  void LoadMarkerSetDialog();
  void AddMarkerDialog();
  void SaveMarkerSetDialog();
  void WriteSeedDialog();
  void ConfirmBinocularDialog();

  std::shared_ptr<const CaptureSnapshot> capture_;
  std::optional<MarkerSet> initial_set_;
  std::unique_ptr<LabellingModel> model_;
  QFutureWatcher<FramePoints>* watcher_ = nullptr;

  SceneView* scene_ = nullptr;
  CameraGrid* cameras_ = nullptr;
  SkeletonSketch* sketch_ = nullptr;
  QTableWidget* table_ = nullptr;
  QLabel* current_ = nullptr;
  QLabel* progress_ = nullptr;
};

}  // namespace skeltrack::ui
