#pragma once

#include <QColor>
#include <QWidget>
#include <set>
#include <string>

namespace skeltrack::ui {

// A front-view stick figure of the default skeleton's 15 joints
// (capture-format.md 2), for the labelling dialog: the joint of the label
// being assigned is highlighted, joints whose markers all have a point are
// ticked. The subject faces the viewer, so its left is on the right.
class SkeletonSketch : public QWidget {
  Q_OBJECT

 public:
  explicit SkeletonSketch(QWidget* parent = nullptr);

  void SetHighlight(const std::string& joint, const QColor& color);
  void SetDoneJoints(std::set<std::string> joints);

  QSize sizeHint() const override { return QSize(200, 280); }
  QSize minimumSizeHint() const override { return QSize(120, 170); }

 protected:
  void paintEvent(QPaintEvent* event) override;

 private:
  std::string highlight_;
  QColor highlight_color_ = Qt::yellow;
  std::set<std::string> done_;
};

}  // namespace skeltrack::ui
