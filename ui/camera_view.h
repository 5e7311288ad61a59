#pragma once

#include <QPointF>
#include <QRectF>
#include <QWidget>
#include <memory>
#include <string>
#include <vector>

#include "core/geometry/camera.h"
#include "ui/display_state.h"
#include "ui/studio_data.h"

class QGridLayout;

namespace skeltrack::ui {

// One camera's image plane: the centroids of the current frame coloured by
// what they became, the result's markers back-projected as crosshairs, and the
// epipolar curves of a centroid selected in another view. Wheel zooms about
// the cursor, dragging pans, a double click resets. Painted with QPainter from
// an immutable FrameView; it holds no engine state.
class CameraView : public QWidget {
  Q_OBJECT

 public:
  CameraView(int camera_index, const Camera& camera, QWidget* parent = nullptr);

  // Shows `frame` (shared with the other views) with `labels` for tool tips.
  void SetFrame(std::shared_ptr<const FrameView> frame,
                std::shared_ptr<const std::vector<std::string>> labels,
                std::shared_ptr<const ResultSnapshot> result, const DisplayState& state);
  // Epipolar curves to draw (pixels of this camera); empty for none.
  void SetEpipolarCurves(std::vector<std::vector<Eigen::Vector2d>> curves);
  // Shows the whole image.
  void ResetZoom();
  // Shows `box` (image px), e.g. where the subject's centroids fall.
  void SetHomeBox(const QRectF& box);
  // Back to the home box (the whole image when none was set).
  void GoHome();
  int camera_index() const { return camera_index_; }

  QSize sizeHint() const override { return QSize(360, 288); }
  QSize minimumSizeHint() const override { return QSize(120, 96); }

 signals:
  // A centroid was clicked (camera index, centroid index in its frame list).
  void CentroidClicked(int camera, int centroid);
  // A labelled centroid or crosshair was clicked.
  void LabelClicked(int label);

 protected:
  void paintEvent(QPaintEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseDoubleClickEvent(QMouseEvent* event) override;
  bool event(QEvent* event) override;

 private:
  // Image pixel -> widget point and back, with the current zoom and pan.
  QPointF ToWidget(const Eigen::Vector2d& pixel) const;
  Eigen::Vector2d ToImage(const QPointF& point) const;
  double Scale() const;
  // Nearest centroid / crosshair to a widget point within `radius` widget px.
  int CentroidAt(const QPointF& point, double radius) const;
  int ProjectionAt(const QPointF& point, double radius) const;

  int camera_index_ = 0;
  Camera camera_;
  std::shared_ptr<const FrameView> frame_;
  std::shared_ptr<const std::vector<std::string>> labels_;
  std::shared_ptr<const ResultSnapshot> result_;
  DisplayState state_;
  std::vector<std::vector<Eigen::Vector2d>> epipolar_curves_;
  // The part of the image shown (image px); zoom and pan change it.
  QRectF box_;
  QRectF home_box_;
  QPointF press_point_;
  QPointF press_center_;
  bool dragging_ = false;
};

// Every camera of a capture in a grid (columns ~ sqrt(count)), any count.
class CameraGrid : public QWidget {
  Q_OBJECT

 public:
  explicit CameraGrid(QWidget* parent = nullptr);

  // Replaces the views with one per camera of `capture`.
  void SetCapture(std::shared_ptr<const CaptureSnapshot> capture);
  // Redraws every view for the display state.
  void ShowFrame(std::shared_ptr<const FrameView> frame,
                 std::shared_ptr<const ResultSnapshot> result, const DisplayState& state);
  const std::vector<CameraView*>& views() const { return views_; }
  // Names for the label indices of FrameViews shown without a result (the
  // labelling dialog's marker set).
  void SetLabelNames(std::shared_ptr<const std::vector<std::string>> names);
  // Every view back to where the subject's centroids fall.
  void GoHome();

 protected:
  void resizeEvent(QResizeEvent* event) override;

 signals:
  void CentroidClicked(int camera, int centroid);
  void LabelClicked(int label);

 private:
  // Re-grids the views so that each image is as large as possible.
  void Relayout();

  QGridLayout* layout_ = nullptr;
  int columns_ = 0;
  std::shared_ptr<const CaptureSnapshot> capture_;
  std::vector<CameraView*> views_;
  std::shared_ptr<const std::vector<std::string>> labels_;
  const TrackResult* labels_of_ = nullptr;
  std::shared_ptr<const std::vector<std::string>> external_labels_;
};

}  // namespace skeltrack::ui
