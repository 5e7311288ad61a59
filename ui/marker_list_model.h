#pragma once

#include <QAbstractTableModel>
#include <memory>
#include <optional>

#include "core/io/markerset.h"
#include "ui/studio_data.h"

namespace skeltrack::ui {

// The marker list: every label of the result with its joint (from the marker
// set), its source in the current frame, its residual and how many frames are
// flagged. A Qt item model over an immutable ResultSnapshot.
class MarkerListModel : public QAbstractTableModel {
  Q_OBJECT

 public:
  enum Column { kLabel, kJoint, kSource, kResidual, kFlagged, kNumColumns };

  explicit MarkerListModel(QObject* parent = nullptr);

  void SetResult(std::shared_ptr<const ResultSnapshot> result,
                 std::optional<MarkerSet> marker_set);
  void SetFrame(int frame);
  int frame() const { return frame_; }

  int rowCount(const QModelIndex& parent = QModelIndex()) const override;
  int columnCount(const QModelIndex& parent = QModelIndex()) const override;
  QVariant data(const QModelIndex& index, int role) const override;
  QVariant headerData(int section, Qt::Orientation orientation, int role) const override;

 private:
  std::shared_ptr<const ResultSnapshot> result_;
  std::optional<MarkerSet> marker_set_;
  int frame_ = 0;
};

}  // namespace skeltrack::ui
