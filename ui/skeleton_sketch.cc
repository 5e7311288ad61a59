#include "ui/skeleton_sketch.h"

#include <QPainter>
#include <map>
#include <utility>
#include <vector>

namespace skeltrack::ui {
namespace {

// Joint positions in a unit box (x right, y down), subject facing the viewer.
const std::map<std::string, QPointF>& JointLayout() {
  static const std::map<std::string, QPointF> layout = {
      {"neck", {0.50, 0.17}},       {"lumbar", {0.50, 0.36}},
      {"pelvis", {0.50, 0.50}},     {"r_shoulder", {0.34, 0.20}},
      {"l_shoulder", {0.66, 0.20}}, {"r_elbow", {0.27, 0.36}},
      {"l_elbow", {0.73, 0.36}},    {"r_wrist", {0.22, 0.51}},
      {"l_wrist", {0.78, 0.51}},    {"r_hip", {0.42, 0.53}},
      {"l_hip", {0.58, 0.53}},      {"r_knee", {0.41, 0.73}},
      {"l_knee", {0.59, 0.73}},     {"r_ankle", {0.40, 0.93}},
      {"l_ankle", {0.60, 0.93}},
  };
  return layout;
}

const std::vector<std::pair<const char*, const char*>>& Bones() {
  static const std::vector<std::pair<const char*, const char*>> bones = {
      {"pelvis", "lumbar"},   {"lumbar", "neck"},        {"neck", "r_shoulder"},
      {"neck", "l_shoulder"}, {"r_shoulder", "r_elbow"}, {"l_shoulder", "l_elbow"},
      {"r_elbow", "r_wrist"}, {"l_elbow", "l_wrist"},    {"pelvis", "r_hip"},
      {"pelvis", "l_hip"},    {"r_hip", "r_knee"},       {"l_hip", "l_knee"},
      {"r_knee", "r_ankle"},  {"l_knee", "l_ankle"}};
  return bones;
}

}  // namespace

SkeletonSketch::SkeletonSketch(QWidget* parent) : QWidget(parent) {}

void SkeletonSketch::SetHighlight(const std::string& joint, const QColor& color) {
  highlight_ = joint;
  highlight_color_ = color;
  update();
}

void SkeletonSketch::SetDoneJoints(std::set<std::string> joints) {
  done_ = std::move(joints);
  update();
}

void SkeletonSketch::paintEvent(QPaintEvent*) {
  QPainter painter(this);
  painter.setRenderHint(QPainter::Antialiasing, true);
  painter.fillRect(rect(), QColor(30, 31, 37));
  const double side = std::min(width(), static_cast<int>(height() * 0.75));
  const QRectF box((width() - side) / 2.0, (height() - side / 0.75) / 2.0, side,
                   side / 0.75);
  auto at = [&](const std::string& joint) {
    const QPointF p = JointLayout().at(joint);
    return QPointF(box.left() + p.x() * box.width(), box.top() + p.y() * box.height());
  };
  painter.setPen(QPen(QColor(150, 150, 160), 3.0, Qt::SolidLine, Qt::RoundCap));
  for (const auto& [a, b] : Bones()) painter.drawLine(at(a), at(b));
  // Head above the neck.
  const QPointF neck = at("neck");
  const double head_r = 0.06 * box.height();
  painter.setBrush(Qt::NoBrush);
  painter.drawEllipse(QPointF(neck.x(), neck.y() - head_r * 1.4), head_r * 0.8, head_r);
  QFont font = painter.font();
  font.setPointSizeF(7.0);
  painter.setFont(font);
  for (const auto& [name, unused] : JointLayout()) {
    const QPointF p = at(name);
    const bool highlighted = name == highlight_;
    const bool done = done_.count(name) > 0;
    const double r = highlighted ? 8.0 : 5.0;
    painter.setPen(QPen(highlighted ? Qt::white : QColor(20, 20, 24), 1.5));
    painter.setBrush(highlighted ? highlight_color_
                     : done      ? QColor(46, 204, 64)
                                 : QColor(90, 90, 100));
    painter.drawEllipse(p, r, r);
    if (highlighted) {
      painter.setPen(Qt::white);
      const bool left_half = p.x() < box.center().x();
      const QRectF text(left_half ? p.x() - 110 : p.x() + 10, p.y() - 8, 100, 16);
      painter.drawText(text,
                       (left_half ? Qt::AlignRight : Qt::AlignLeft) | Qt::AlignVCenter,
                       QString::fromStdString(name));
    }
  }
  painter.setPen(QColor(140, 140, 150));
  painter.drawText(QRectF(0, height() - 16, width(), 14), Qt::AlignCenter,
                   QStringLiteral("subject facing you (left on the right)"));
}

}  // namespace skeltrack::ui
