#include "ui/camera_view.h"

#include <QGridLayout>
#include <QHelpEvent>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QToolTip>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>

#include "ui/colors.h"

namespace skeltrack::ui {
namespace {

constexpr double kPickRadiusPx = 8.0;  // widget px
constexpr double kMinZoom = 0.25;
constexpr double kMaxZoom = 64.0;

// Where the subject's centroids fall in camera c over the trial: the 2 % to
// 98 % quantiles of x and y over a sample of frames (ghosts scattered over
// the image do not widen it), padded, kept inside the image.
QRectF ContentBox(const Capture& capture, int c) {
  const Camera& camera = capture.cameras[c];
  const QRectF full(-0.5, -0.5, camera.width_px, camera.height_px);
  std::vector<double> xs;
  std::vector<double> ys;
  const int step = std::max(1, capture.NumFrames() / 300);
  for (int f = 0; f < capture.NumFrames(); f += step) {
    for (const Eigen::Vector2d& p : capture.frames[f][c]) {
      xs.push_back(p.x());
      ys.push_back(p.y());
    }
  }
  if (xs.size() < 4) return full;
  auto quantile = [](std::vector<double>& v, double q) {
    const size_t k = static_cast<size_t>(q * (v.size() - 1));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[k];
  };
  const double x0 = quantile(xs, 0.02);
  const double x1 = quantile(xs, 0.98);
  const double y0 = quantile(ys, 0.02);
  const double y1 = quantile(ys, 0.98);
  const double pad = 0.25 * std::max(x1 - x0, y1 - y0) + 20.0;
  QRectF box(QPointF(x0 - pad, y0 - pad), QPointF(x1 + pad, y1 + pad));
  box = box.intersected(full);
  // Not closer than a quarter of the image: the context stays readable.
  const double min_size = 0.25 * std::max(camera.width_px, camera.height_px);
  if (box.width() < min_size || box.height() < min_size) {
    const QPointF center = box.center();
    box.setSize(
        QSizeF(std::max(box.width(), min_size), std::max(box.height(), min_size)));
    box.moveCenter(center);
  }
  return box.isValid() ? box : full;
}

}  // namespace

CameraView::CameraView(int camera_index, const Camera& camera, QWidget* parent)
    : QWidget(parent), camera_index_(camera_index), camera_(camera) {
  box_ = home_box_ =
      QRectF(-0.5, -0.5, std::max(1, camera_.width_px), std::max(1, camera_.height_px));
  setMouseTracking(true);
  setAttribute(Qt::WA_OpaquePaintEvent);
  setFocusPolicy(Qt::NoFocus);
  setToolTip(QString::fromStdString(camera_.name));
}

void CameraView::SetFrame(std::shared_ptr<const FrameView> frame,
                          std::shared_ptr<const std::vector<std::string>> labels,
                          std::shared_ptr<const ResultSnapshot> result,
                          const DisplayState& state) {
  frame_ = std::move(frame);
  labels_ = std::move(labels);
  result_ = std::move(result);
  state_ = state;
  update();
}

void CameraView::SetEpipolarCurves(std::vector<std::vector<Eigen::Vector2d>> curves) {
  epipolar_curves_ = std::move(curves);
  update();
}

void CameraView::ResetZoom() {
  box_ =
      QRectF(-0.5, -0.5, std::max(1, camera_.width_px), std::max(1, camera_.height_px));
  update();
}

void CameraView::SetHomeBox(const QRectF& box) {
  home_box_ = box;
  box_ = box;
  update();
}

void CameraView::GoHome() {
  box_ = home_box_;
  update();
}

double CameraView::Scale() const {
  return std::min((width() - 4) / std::max(1e-6, box_.width()),
                  (height() - 4) / std::max(1e-6, box_.height()));
}

// OpenCV pixel centres: pixel (0,0) covers [-0.5, 0.5]; the box is in the
// same coordinates, its centre at the widget's centre.
QPointF CameraView::ToWidget(const Eigen::Vector2d& pixel) const {
  const double s = Scale();
  const QPointF center(0.5 * width(), 0.5 * height());
  return center + (QPointF(pixel.x(), pixel.y()) - box_.center()) * s;
}

Eigen::Vector2d CameraView::ToImage(const QPointF& point) const {
  const double s = Scale();
  const QPointF center(0.5 * width(), 0.5 * height());
  const QPointF p = box_.center() + (point - center) / s;
  return Eigen::Vector2d(p.x(), p.y());
}

int CameraView::CentroidAt(const QPointF& point, double radius) const {
  if (!frame_ || camera_index_ >= static_cast<int>(frame_->cameras.size())) return -1;
  const auto& centroids = frame_->cameras[camera_index_].centroids;
  int best = -1;
  double best_d = radius;
  for (int i = 0; i < static_cast<int>(centroids.size()); ++i) {
    const QPointF d = ToWidget(centroids[i].pixel) - point;
    const double dist = std::hypot(d.x(), d.y());
    if (dist < best_d) {
      best_d = dist;
      best = i;
    }
  }
  return best;
}

int CameraView::ProjectionAt(const QPointF& point, double radius) const {
  if (!frame_ || camera_index_ >= static_cast<int>(frame_->cameras.size())) return -1;
  const auto& projections = frame_->cameras[camera_index_].projections;
  int best = -1;
  double best_d = radius;
  for (const MarkerProjection& p : projections) {
    const QPointF d = ToWidget(p.pixel) - point;
    const double dist = std::hypot(d.x(), d.y());
    if (dist < best_d) {
      best_d = dist;
      best = p.label;
    }
  }
  return best;
}

void CameraView::paintEvent(QPaintEvent*) {
  QPainter painter(this);
  painter.fillRect(rect(), QColor(18, 18, 22));
  painter.setRenderHint(QPainter::Antialiasing, true);

  // The image area.
  const QPointF top_left = ToWidget(Eigen::Vector2d(-0.5, -0.5));
  const QPointF bottom_right =
      ToWidget(Eigen::Vector2d(camera_.width_px - 0.5, camera_.height_px - 0.5));
  const QRectF image_rect(top_left, bottom_right);
  painter.fillRect(image_rect, QColor(32, 33, 40));
  painter.setPen(QPen(QColor(80, 82, 95), 1.0));
  painter.drawRect(image_rect);

  const CameraFrameView* view = nullptr;
  if (frame_ && camera_index_ < static_cast<int>(frame_->cameras.size())) {
    view = &frame_->cameras[camera_index_];
  }

  // Epipolar curves of the selected centroid of another camera.
  painter.setPen(QPen(QColor(255, 214, 10, 200), 1.2));
  for (const auto& curve : epipolar_curves_) {
    if (curve.size() < 2) continue;
    QPainterPath path(ToWidget(curve.front()));
    for (size_t i = 1; i < curve.size(); ++i) path.lineTo(ToWidget(curve[i]));
    painter.drawPath(path);
  }

  const TrackResult* result = result_ ? result_->result.get() : nullptr;
  auto color_of_label = [&](int label) {
    if (state_.color_by_source && result != nullptr &&
        state_.frame < result->num_frames) {
      return SourceColor(result->At(state_.frame, label).source);
    }
    return LabelColor(label);
  };

  if (view != nullptr) {
    // Crosshairs: the result's 3-D markers back-projected.
    for (const MarkerProjection& p : view->projections) {
      const QPointF c = ToWidget(p.pixel);
      const double arm = (p.label == state_.selected_label) ? 9.0 : 5.5;
      QPen pen(color_of_label(p.label), p.label == state_.selected_label ? 2.0 : 1.2);
      if (!p.seen) pen.setStyle(Qt::DotLine);
      painter.setPen(pen);
      painter.drawLine(c - QPointF(arm, 0), c + QPointF(arm, 0));
      painter.drawLine(c - QPointF(0, arm), c + QPointF(0, arm));
    }
    // Centroids, coloured by what they became.
    for (int i = 0; i < static_cast<int>(view->centroids.size()); ++i) {
      const CentroidView& centroid = view->centroids[i];
      const QPointF c = ToWidget(centroid.pixel);
      const double r = std::clamp(2.0 + 2.0 * Scale(), 2.5, 6.0);
      switch (centroid.role) {
        case CentroidRole::kLabelled:
          painter.setPen(Qt::NoPen);
          painter.setBrush(color_of_label(centroid.label));
          break;
        case CentroidRole::kGhost:
          painter.setPen(QPen(GhostCentroidColor(), 1.5));
          painter.setBrush(Qt::NoBrush);
          break;
        case CentroidRole::kUnused:
          painter.setPen(QPen(UnusedCentroidColor(), 1.2));
          painter.setBrush(Qt::NoBrush);
          break;
      }
      painter.drawEllipse(c, r, r);
      const bool selected =
          (state_.selected_camera == camera_index_ && state_.selected_centroid == i) ||
          (centroid.label >= 0 && centroid.label == state_.selected_label);
      if (selected) {
        painter.setPen(QPen(Qt::white, 1.5));
        painter.setBrush(Qt::NoBrush);
        painter.drawEllipse(c, r + 4, r + 4);
      }
    }
    // The selected label's name beside its crosshair.
    if (state_.selected_label >= 0 && labels_ &&
        state_.selected_label < static_cast<int>(labels_->size())) {
      for (const MarkerProjection& p : view->projections) {
        if (p.label != state_.selected_label) continue;
        painter.setPen(Qt::white);
        painter.drawText(ToWidget(p.pixel) + QPointF(10, -8),
                         QString::fromStdString((*labels_)[p.label]));
      }
    }
  }

  // Caption: camera name and centroid counts.
  int labelled = 0;
  int total = 0;
  if (view != nullptr) {
    total = static_cast<int>(view->centroids.size());
    for (const CentroidView& c : view->centroids)
      labelled += c.role == CentroidRole::kLabelled;
  }
  const QString caption = QStringLiteral("%1  %2/%3")
                              .arg(QString::fromStdString(camera_.name))
                              .arg(labelled)
                              .arg(total);
  QFont font = painter.font();
  font.setPointSizeF(8.5);
  painter.setFont(font);
  const QRectF text_rect(6, 4, width() - 12, 16);
  painter.setPen(Qt::NoPen);
  painter.setBrush(QColor(0, 0, 0, 150));
  painter.drawRoundedRect(
      QRectF(3, 3, painter.fontMetrics().horizontalAdvance(caption) + 10, 17), 3, 3);
  painter.setPen(QColor(220, 220, 230));
  painter.drawText(text_rect, Qt::AlignLeft | Qt::AlignVCenter, caption);
}

void CameraView::wheelEvent(QWheelEvent* event) {
  const QPointF cursor = event->position();
  const Eigen::Vector2d anchor = ToImage(cursor);
  const double full = std::max(camera_.width_px, camera_.height_px);
  double factor = std::pow(1.0015, event->angleDelta().y());
  const double size = std::max(box_.width(), box_.height()) / factor;
  if (size > full / kMinZoom)
    factor = std::max(box_.width(), box_.height()) / (full / kMinZoom);
  if (size < full / kMaxZoom)
    factor = std::max(box_.width(), box_.height()) / (full / kMaxZoom);
  // Shrink the box about the image point under the cursor, which stays put.
  const QPointF a(anchor.x(), anchor.y());
  const QPointF top_left = a + (box_.topLeft() - a) / factor;
  box_ = QRectF(top_left, box_.size() / factor);
  update();
  event->accept();
}

void CameraView::mousePressEvent(QMouseEvent* event) {
  press_point_ = event->pos();
  press_center_ = box_.center();
  dragging_ = false;
  event->accept();
}

void CameraView::mouseMoveEvent(QMouseEvent* event) {
  if (event->buttons() & (Qt::LeftButton | Qt::MiddleButton | Qt::RightButton)) {
    const QPointF delta = event->pos() - press_point_;
    if (dragging_ || std::hypot(delta.x(), delta.y()) > 4.0) {
      dragging_ = true;
      box_.moveCenter(press_center_ - delta / Scale());
      update();
    }
  }
}

void CameraView::mouseReleaseEvent(QMouseEvent* event) {
  if (!dragging_ && event->button() == Qt::LeftButton) {
    const int centroid = CentroidAt(event->pos(), kPickRadiusPx);
    if (centroid >= 0) {
      emit CentroidClicked(camera_index_, centroid);
      const CentroidView& c = frame_->cameras[camera_index_].centroids[centroid];
      if (c.label >= 0) emit LabelClicked(c.label);
    } else {
      const int label = ProjectionAt(event->pos(), kPickRadiusPx);
      if (label >= 0)
        emit LabelClicked(label);
      else
        emit CentroidClicked(camera_index_, -1);
    }
  }
  dragging_ = false;
}

void CameraView::mouseDoubleClickEvent(QMouseEvent*) {
  // Toggle between the subject and the whole image.
  const QRectF full(-0.5, -0.5, camera_.width_px, camera_.height_px);
  if (box_ == home_box_ && home_box_ != full) {
    ResetZoom();
  } else {
    GoHome();
  }
}

bool CameraView::event(QEvent* event) {
  if (event->type() == QEvent::ToolTip) {
    auto* help = static_cast<QHelpEvent*>(event);
    QString text = QString::fromStdString(camera_.name);
    const int centroid = CentroidAt(help->pos(), kPickRadiusPx);
    if (centroid >= 0) {
      const CentroidView& c = frame_->cameras[camera_index_].centroids[centroid];
      text += QStringLiteral("\ncentroid %1 at (%2, %3) px")
                  .arg(centroid)
                  .arg(c.pixel.x(), 0, 'f', 1)
                  .arg(c.pixel.y(), 0, 'f', 1);
      if (c.role == CentroidRole::kLabelled && labels_ &&
          c.label < static_cast<int>(labels_->size())) {
        text += QStringLiteral("\nlabel ") + QString::fromStdString((*labels_)[c.label]);
      } else {
        text += c.role == CentroidRole::kGhost ? QStringLiteral("\nghost")
                                               : QStringLiteral("\nunused");
      }
    } else {
      const Eigen::Vector2d p = ToImage(help->pos());
      text += QStringLiteral("\n(%1, %2) px").arg(p.x(), 0, 'f', 1).arg(p.y(), 0, 'f', 1);
    }
    QToolTip::showText(help->globalPos(), text, this);
    return true;
  }
  return QWidget::event(event);
}

CameraGrid::CameraGrid(QWidget* parent) : QWidget(parent) {
  layout_ = new QGridLayout(this);
  layout_->setContentsMargins(0, 0, 0, 0);
  layout_->setSpacing(2);
}

void CameraGrid::SetCapture(std::shared_ptr<const CaptureSnapshot> capture) {
  for (CameraView* view : views_) delete view;
  views_.clear();
  capture_ = std::move(capture);
  if (!capture_) return;
  const Capture& rig = capture_->capture;
  for (int c = 0; c < rig.NumCameras(); ++c) {
    auto* view = new CameraView(c, rig.cameras[c], this);
    connect(view, &CameraView::CentroidClicked, this, &CameraGrid::CentroidClicked);
    connect(view, &CameraView::LabelClicked, this, &CameraGrid::LabelClicked);
    view->SetHomeBox(ContentBox(rig, c));
    views_.push_back(view);
  }
  columns_ = 0;
  Relayout();
}

void CameraGrid::SetLabelNames(std::shared_ptr<const std::vector<std::string>> names) {
  external_labels_ = std::move(names);
}

void CameraGrid::GoHome() {
  for (CameraView* view : views_) view->GoHome();
}

void CameraGrid::resizeEvent(QResizeEvent* event) {
  QWidget::resizeEvent(event);
  Relayout();
}

void CameraGrid::Relayout() {
  if (views_.empty() || !capture_) return;
  const int count = static_cast<int>(views_.size());
  const Camera& first = capture_->capture.cameras.front();
  const double aspect =
      static_cast<double>(std::max(1, first.width_px)) / std::max(1, first.height_px);
  int best_columns = 1;
  double best_scale = 0.0;
  for (int columns = 1; columns <= count; ++columns) {
    const int rows = (count + columns - 1) / columns;
    const double cell_w = static_cast<double>(width()) / columns;
    const double cell_h = static_cast<double>(height()) / rows;
    const double scale = std::min(cell_w / aspect, cell_h);
    if (scale > best_scale * 1.01) {
      best_scale = scale;
      best_columns = columns;
    }
  }
  if (best_columns == columns_) return;
  columns_ = best_columns;
  for (CameraView* view : views_) layout_->removeWidget(view);
  for (int c = 0; c < count; ++c)
    layout_->addWidget(views_[c], c / columns_, c % columns_);
}

void CameraGrid::ShowFrame(std::shared_ptr<const FrameView> frame,
                           std::shared_ptr<const ResultSnapshot> result,
                           const DisplayState& state) {
  if (!capture_) return;
  const TrackResult* track = result ? result->result.get() : nullptr;
  if (track == nullptr && external_labels_) {
    labels_ = external_labels_;
    labels_of_ = nullptr;
  } else if (track != labels_of_ || !labels_) {
    labels_ = std::make_shared<const std::vector<std::string>>(
        track ? track->labels : std::vector<std::string>{});
    labels_of_ = track;
  }
  const Capture& capture = capture_->capture;
  for (CameraView* view : views_) {
    std::vector<std::vector<Eigen::Vector2d>> curves;
    const int from = state.selected_camera;
    if (from >= 0 && from < capture.NumCameras() && from != view->camera_index() &&
        frame && state.selected_centroid >= 0 &&
        state.selected_centroid <
            static_cast<int>(frame->cameras[from].centroids.size())) {
      curves.push_back(EpipolarCurve(
          capture.cameras[from],
          frame->cameras[from].centroids[state.selected_centroid].pixel,
          capture.cameras[view->camera_index()], 50.0, 4.0 * capture_->scene.radius_mm));
    }
    view->SetEpipolarCurves(std::move(curves));
    view->SetFrame(frame, labels_, result, state);
  }
}

}  // namespace skeltrack::ui
