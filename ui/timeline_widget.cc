#include "ui/timeline_widget.h"

#include <QHelpEvent>
#include <QMouseEvent>
#include <QPainter>
#include <QToolTip>
#include <algorithm>
#include <cmath>

#include "ui/colors.h"

namespace skeltrack::ui {
namespace {

constexpr int kGutterPx = 64;  // label names
constexpr int kRulerPx = 20;
constexpr int kFlagLanePx = 10;
constexpr int kMarginPx = 4;

}  // namespace

TimelineWidget::TimelineWidget(QWidget* parent) : QWidget(parent) {
  setMouseTracking(true);
  setFocusPolicy(Qt::NoFocus);
}

void TimelineWidget::SetRange(int num_frames, double frame_rate_hz) {
  num_frames_ = num_frames;
  frame_rate_hz_ = frame_rate_hz > 0 ? frame_rate_hz : 100.0;
  frame_ = std::clamp(frame_, 0, std::max(0, num_frames_ - 1));
  update();
}

void TimelineWidget::SetResult(std::shared_ptr<const ResultSnapshot> result) {
  result_ = std::move(result);
  lanes_ = QImage();
  if (result_ && result_->result->num_frames > 0 && result_->result->NumLabels() > 0) {
    const TrackResult& track = *result_->result;
    lanes_ = QImage(track.num_frames, track.NumLabels(), QImage::Format_RGB32);
    for (int l = 0; l < track.NumLabels(); ++l) {
      auto* row = reinterpret_cast<QRgb*>(lanes_.scanLine(l));
      for (int f = 0; f < track.num_frames; ++f) {
        row[f] = SourceColor(track.At(f, l).source).rgb();
      }
    }
  }
  update();
}

void TimelineWidget::SetFrame(int frame) {
  if (frame == frame_) return;
  frame_ = frame;
  update();
}

void TimelineWidget::SetSelectedLabel(int label) {
  if (label == selected_label_) return;
  selected_label_ = label;
  update();
}

QRectF TimelineWidget::LanesRect() const {
  const double top = kRulerPx + kFlagLanePx + 2;
  return QRectF(kGutterPx, top, std::max(10, width() - kGutterPx - kMarginPx),
                std::max(4.0, height() - top - kMarginPx));
}

double TimelineWidget::XOfFrame(double frame) const {
  const QRectF lanes = LanesRect();
  return lanes.left() + (frame / std::max(1, num_frames_)) * lanes.width();
}

int TimelineWidget::FrameAt(double x) const {
  const QRectF lanes = LanesRect();
  const int frame = static_cast<int>(
      std::floor((x - lanes.left()) / lanes.width() * std::max(1, num_frames_)));
  return std::clamp(frame, 0, std::max(0, num_frames_ - 1));
}

int TimelineWidget::LabelAt(double y) const {
  if (!result_) return -1;
  const QRectF lanes = LanesRect();
  const int count = result_->result->NumLabels();
  if (count == 0 || y < lanes.top() || y >= lanes.bottom()) return -1;
  return std::clamp(static_cast<int>((y - lanes.top()) / lanes.height() * count), 0,
                    count - 1);
}

void TimelineWidget::paintEvent(QPaintEvent*) {
  QPainter painter(this);
  painter.fillRect(rect(), QColor(26, 27, 32));
  const QRectF lanes = LanesRect();

  // Ruler: ticks every second (or more sparsely on long trials).
  painter.setPen(QColor(170, 170, 180));
  QFont font = painter.font();
  font.setPointSizeF(7.5);
  painter.setFont(font);
  if (num_frames_ > 0) {
    const double seconds = num_frames_ / frame_rate_hz_;
    const double px_per_s = lanes.width() / std::max(1e-9, seconds);
    double step_s = 1.0;
    for (double candidate : {0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 30.0, 60.0}) {
      step_s = candidate;
      if (candidate * px_per_s >= 60.0) break;
    }
    for (double t = 0.0; t <= seconds + 1e-9; t += step_s) {
      const double x = XOfFrame(t * frame_rate_hz_);
      painter.drawLine(QPointF(x, kRulerPx - 6), QPointF(x, kRulerPx));
      painter.drawText(QPointF(x + 2, kRulerPx - 8),
                       QStringLiteral("%1 s").arg(t, 0, 'g', 4));
    }
  }
  painter.drawText(
      QRectF(2, 0, kGutterPx - 4, kRulerPx), Qt::AlignVCenter | Qt::AlignLeft,
      QStringLiteral("%1 / %2").arg(frame_).arg(std::max(0, num_frames_ - 1)));

  // Flag lane.
  const QRectF flag_lane(lanes.left(), kRulerPx + 1, lanes.width(), kFlagLanePx);
  painter.fillRect(flag_lane, QColor(40, 40, 46));
  painter.setPen(QColor(170, 170, 180));
  painter.drawText(QRectF(2, flag_lane.top(), kGutterPx - 4, flag_lane.height()),
                   Qt::AlignVCenter | Qt::AlignLeft, QStringLiteral("flagged"));
  if (result_) {
    painter.setPen(FlaggedColor());
    for (int f : result_->flagged_frames) {
      const double x = XOfFrame(f + 0.5);
      painter.drawLine(QPointF(x, flag_lane.top()), QPointF(x, flag_lane.bottom()));
    }
  }

  // Marker lanes.
  if (!lanes_.isNull()) {
    painter.drawImage(lanes, lanes_);
    const int count = lanes_.height();
    const double lane_h = lanes.height() / count;
    if (lane_h >= 8.0) {
      font.setPointSizeF(std::min(8.0, lane_h * 0.7));
      painter.setFont(font);
      for (int l = 0; l < count; ++l) {
        const QRectF r(2, lanes.top() + l * lane_h, kGutterPx - 4, lane_h);
        painter.setPen(l == selected_label_ ? Qt::white : LabelColor(l));
        painter.drawText(r, Qt::AlignVCenter | Qt::AlignLeft,
                         QString::fromStdString(result_->result->labels[l]));
      }
    }
    if (selected_label_ >= 0 && selected_label_ < count) {
      painter.setPen(QPen(Qt::white, 1.0));
      painter.setBrush(Qt::NoBrush);
      painter.drawRect(QRectF(lanes.left(), lanes.top() + selected_label_ * lane_h,
                              lanes.width() - 1, lane_h));
    }
  } else {
    painter.setPen(QColor(120, 120, 130));
    painter.drawText(
        lanes, Qt::AlignCenter,
        QStringLiteral("no track result: File > Load result, or Run > Track"));
  }

  // Current frame cursor.
  if (num_frames_ > 0) {
    const double x = XOfFrame(frame_ + 0.5);
    painter.setPen(QPen(QColor(255, 255, 255, 220), 1.5));
    painter.drawLine(QPointF(x, 0), QPointF(x, height()));
  }
}

void TimelineWidget::mousePressEvent(QMouseEvent* event) {
  if (event->button() != Qt::LeftButton) return;
  if (event->pos().x() < kGutterPx) {
    const int label = LabelAt(event->pos().y());
    if (label >= 0) emit LabelClicked(label);
    return;
  }
  emit FrameRequested(FrameAt(event->pos().x()));
}

void TimelineWidget::mouseMoveEvent(QMouseEvent* event) {
  if ((event->buttons() & Qt::LeftButton) && event->pos().x() >= kGutterPx) {
    emit FrameRequested(FrameAt(event->pos().x()));
  }
}

bool TimelineWidget::event(QEvent* event) {
  if (event->type() == QEvent::ToolTip && result_) {
    auto* help = static_cast<QHelpEvent*>(event);
    const int label = LabelAt(help->pos().y());
    if (label >= 0 && help->pos().x() >= kGutterPx) {
      const int frame = FrameAt(help->pos().x());
      const LabelledPoint& p = result_->result->At(frame, label);
      QToolTip::showText(
          help->globalPos(),
          QStringLiteral("%1, frame %2: %3%4")
              .arg(QString::fromStdString(result_->result->labels[label]))
              .arg(frame)
              .arg(QString::fromUtf8(ToString(p.source).data(),
                                     static_cast<int>(ToString(p.source).size())))
              .arg(p.flagged ? QStringLiteral(" (flagged)") : QString()),
          this);
      return true;
    }
  }
  return QWidget::event(event);
}

}  // namespace skeltrack::ui
