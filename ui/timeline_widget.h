#pragma once

#include <QImage>
#include <QWidget>
#include <memory>

#include "ui/studio_data.h"

namespace skeltrack::ui {

// The trial's time axis: a ruler with the current frame, a lane of flagged
// frames, and one lane per marker coloured by provenance (trinocular,
// binocular, tracked, ... missing). Clicking or dragging scrubs.
class TimelineWidget : public QWidget {
  Q_OBJECT

 public:
  explicit TimelineWidget(QWidget* parent = nullptr);

  void SetRange(int num_frames, double frame_rate_hz);
  // Rebuilds the lane image from a result (null clears the lanes).
  void SetResult(std::shared_ptr<const ResultSnapshot> result);
  void SetFrame(int frame);
  void SetSelectedLabel(int label);
  int frame() const { return frame_; }

  QSize sizeHint() const override { return QSize(800, 220); }
  QSize minimumSizeHint() const override { return QSize(200, 60); }

 signals:
  // The user scrubbed to a frame.
  void FrameRequested(int frame);
  // A marker lane was clicked.
  void LabelClicked(int label);

 protected:
  void paintEvent(QPaintEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  bool event(QEvent* event) override;

 private:
  QRectF LanesRect() const;
  int FrameAt(double x) const;
  int LabelAt(double y) const;
  double XOfFrame(double frame) const;

  int num_frames_ = 0;
  double frame_rate_hz_ = 100.0;
  int frame_ = 0;
  int selected_label_ = -1;
  std::shared_ptr<const ResultSnapshot> result_;
  QImage lanes_;  // num_frames x num_labels, one pixel per (frame, label)
};

}  // namespace skeltrack::ui
