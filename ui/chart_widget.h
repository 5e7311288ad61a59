#pragma once

#include <QVTKOpenGLNativeWidget.h>
#include <QColor>
#include <QString>
#include <memory>
#include <string>
#include <vector>

namespace skeltrack::ui {

// One curve (or bar series) of a chart.
struct ChartSeries {
  QString name;
  std::vector<double> x;
  std::vector<double> y;
  QColor color = Qt::white;
  bool bars = false;
};

// A 2-D chart drawn with VTK's charts (vtkChartXY in a vtkContextView) inside
// a QVTKOpenGLNativeWidget: lines or bars, axis titles, a legend.
class ChartWidget : public QVTKOpenGLNativeWidget {
  Q_OBJECT

 public:
  explicit ChartWidget(QWidget* parent = nullptr);
  ~ChartWidget() override;

  // Replaces the chart's content. `x_labels` (optional) names bar positions
  // 0, 1, 2, ... on the x axis.
  void SetSeries(const QString& title, const QString& x_title, const QString& y_title,
                 const std::vector<ChartSeries>& series,
                 const std::vector<std::string>& x_labels = {});
  int NumSeries() const;

 protected:
  bool event(QEvent* event) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skeltrack::ui
