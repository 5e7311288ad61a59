#include "ui/chart_widget.h"

#include <vtkAxis.h>
#include <vtkBrush.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkNew.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkRenderer.h>
#include <vtkStringArray.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>

#include <QEvent>
#include <algorithm>

namespace skeltrack::ui {

struct ChartWidget::Impl {
  vtkNew<vtkGenericOpenGLRenderWindow> window;
  vtkNew<vtkContextView> view;
  vtkNew<vtkChartXY> chart;
  std::vector<vtkSmartPointer<vtkTable>> tables;
};

ChartWidget::ChartWidget(QWidget* parent)
    : QVTKOpenGLNativeWidget(parent), impl_(std::make_unique<Impl>()) {
  impl_->window->SetMultiSamples(0);
  setRenderWindow(impl_->window);
  impl_->view->SetRenderWindow(impl_->window);
  impl_->view->SetInteractor(impl_->window->GetInteractor());
  impl_->view->GetRenderer()->SetBackground(0.12, 0.125, 0.15);
  impl_->view->GetScene()->AddItem(impl_->chart);
  impl_->chart->SetShowLegend(true);
  impl_->chart->GetLegend()->GetLabelProperties()->SetColor(0.9, 0.9, 0.9);
  impl_->chart->GetLegend()->GetBrush()->SetColor(40, 40, 48, 200);
  impl_->chart->GetTitleProperties()->SetColor(0.95, 0.95, 0.95);
  impl_->chart->GetTitleProperties()->SetFontSize(14);
  for (int a : {vtkAxis::LEFT, vtkAxis::BOTTOM}) {
    vtkAxis* axis = impl_->chart->GetAxis(a);
    axis->GetTitleProperties()->SetColor(0.85, 0.85, 0.9);
    axis->GetLabelProperties()->SetColor(0.8, 0.8, 0.85);
    axis->GetGridPen()->SetColor(70, 70, 80);
    axis->GetPen()->SetColor(160, 160, 170);
  }
  setFocusPolicy(Qt::NoFocus);
}

ChartWidget::~ChartWidget() = default;

int ChartWidget::NumSeries() const {
  return static_cast<int>(impl_->chart->GetNumberOfPlots());
}

void ChartWidget::SetSeries(const QString& title, const QString& x_title,
                            const QString& y_title,
                            const std::vector<ChartSeries>& series,
                            const std::vector<std::string>& x_labels) {
  vtkChartXY* chart = impl_->chart;
  chart->ClearPlots();
  impl_->tables.clear();
  chart->SetTitle(title.toStdString());
  chart->GetAxis(vtkAxis::BOTTOM)->SetTitle(x_title.toStdString());
  chart->GetAxis(vtkAxis::LEFT)->SetTitle(y_title.toStdString());
  int bar_series = 0;
  for (const ChartSeries& s : series) bar_series += s.bars;
  chart->SetBarWidthFraction(bar_series > 1 ? 0.8f : 0.6f);
  for (const ChartSeries& s : series) {
    const size_t n = std::min(s.x.size(), s.y.size());
    if (n == 0) continue;
    auto table = vtkSmartPointer<vtkTable>::New();
    vtkNew<vtkDoubleArray> x;
    x->SetName("x");
    vtkNew<vtkDoubleArray> y;
    y->SetName(s.name.toStdString().c_str());
    x->SetNumberOfValues(static_cast<vtkIdType>(n));
    y->SetNumberOfValues(static_cast<vtkIdType>(n));
    for (size_t i = 0; i < n; ++i) {
      x->SetValue(static_cast<vtkIdType>(i), s.x[i]);
      y->SetValue(static_cast<vtkIdType>(i), s.y[i]);
    }
    table->AddColumn(x);
    table->AddColumn(y);
    vtkPlot* plot = chart->AddPlot(s.bars ? vtkChart::BAR : vtkChart::LINE);
    plot->SetInputData(table, 0, 1);
    plot->SetColor(static_cast<unsigned char>(s.color.red()),
                   static_cast<unsigned char>(s.color.green()),
                   static_cast<unsigned char>(s.color.blue()), 255);
    plot->SetWidth(s.bars ? 1.0f : 2.0f);
    plot->SetLabel(s.name.toStdString());
    impl_->tables.push_back(table);
  }
  vtkAxis* bottom = chart->GetAxis(vtkAxis::BOTTOM);
  if (!x_labels.empty()) {
    vtkNew<vtkDoubleArray> positions;
    vtkNew<vtkStringArray> names;
    for (size_t i = 0; i < x_labels.size(); ++i) {
      positions->InsertNextValue(static_cast<double>(i));
      names->InsertNextValue(x_labels[i]);
    }
    bottom->SetCustomTickPositions(positions, names);
    bottom->GetLabelProperties()->SetOrientation(90);
    bottom->GetLabelProperties()->SetJustificationToRight();
    bottom->GetLabelProperties()->SetVerticalJustificationToCentered();
  } else {
    bottom->SetCustomTickPositions(nullptr, nullptr);
    bottom->GetLabelProperties()->SetOrientation(0);
    bottom->GetLabelProperties()->SetJustificationToCentered();
  }
  chart->RecalculateBounds();
  renderWindow()->Render();
}

bool ChartWidget::event(QEvent* event) {
  // Keys belong to the studio; VTK's context interactor would take them.
  if (event->type() == QEvent::KeyPress || event->type() == QEvent::KeyRelease ||
      event->type() == QEvent::ShortcutOverride) {
    return QWidget::event(event);
  }
  return QVTKOpenGLNativeWidget::event(event);
}

}  // namespace skeltrack::ui
