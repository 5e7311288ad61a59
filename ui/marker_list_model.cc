#include "ui/marker_list_model.h"

#include <cmath>

#include "ui/colors.h"

namespace skeltrack::ui {

MarkerListModel::MarkerListModel(QObject* parent) : QAbstractTableModel(parent) {}

void MarkerListModel::SetResult(std::shared_ptr<const ResultSnapshot> result,
                                std::optional<MarkerSet> marker_set) {
  beginResetModel();
  result_ = std::move(result);
  marker_set_ = std::move(marker_set);
  endResetModel();
}

void MarkerListModel::SetFrame(int frame) {
  if (frame == frame_) return;
  frame_ = frame;
  if (rowCount() > 0) {
    emit dataChanged(index(0, kSource), index(rowCount() - 1, kResidual),
                     {Qt::DisplayRole, Qt::DecorationRole});
  }
}

int MarkerListModel::rowCount(const QModelIndex& parent) const {
  if (parent.isValid() || !result_) return 0;
  return result_->result->NumLabels();
}

int MarkerListModel::columnCount(const QModelIndex& parent) const {
  return parent.isValid() ? 0 : kNumColumns;
}

QVariant MarkerListModel::data(const QModelIndex& index, int role) const {
  if (!result_ || !index.isValid()) return {};
  const TrackResult& track = *result_->result;
  const int label = index.row();
  if (label >= track.NumLabels()) return {};
  const bool in_range = frame_ >= 0 && frame_ < track.num_frames;
  const LabelledPoint* point = in_range ? &track.At(frame_, label) : nullptr;
  if (role == Qt::DisplayRole) {
    switch (index.column()) {
      case kLabel:
        return QString::fromStdString(track.labels[label]);
      case kJoint: {
        if (!marker_set_) return QString();
        const int m = marker_set_->Find(track.labels[label]);
        return m >= 0 ? QString::fromStdString(marker_set_->markers[m].joint)
                      : QString("?");
      }
      case kSource:
        if (point == nullptr) return QString();
        return QString::fromLatin1(ToString(point->source).data(),
                                   static_cast<int>(ToString(point->source).size())) +
               (point->flagged ? QStringLiteral(" !") : QString());
      case kResidual:
        if (point == nullptr || std::isnan(point->residual_px)) return QString();
        return QString::number(point->residual_px, 'f', 2);
      case kFlagged:
        return result_->flagged_count_of_label[label];
    }
  } else if (role == Qt::DecorationRole) {
    if (index.column() == kLabel) return LabelColor(label);
    if (index.column() == kSource && point != nullptr) return SourceColor(point->source);
  } else if (role == Qt::TextAlignmentRole) {
    if (index.column() == kResidual || index.column() == kFlagged) {
      return static_cast<int>(Qt::AlignRight | Qt::AlignVCenter);
    }
  }
  return {};
}

QVariant MarkerListModel::headerData(int section, Qt::Orientation orientation,
                                     int role) const {
  if (orientation != Qt::Horizontal || role != Qt::DisplayRole) return {};
  switch (section) {
    case kLabel:
      return QStringLiteral("Label");
    case kJoint:
      return QStringLiteral("Joint");
    case kSource:
      return QStringLiteral("Source");
    case kResidual:
      return QStringLiteral("Resid. px");
    case kFlagged:
      return QStringLiteral("Flagged");
  }
  return {};
}

}  // namespace skeltrack::ui
