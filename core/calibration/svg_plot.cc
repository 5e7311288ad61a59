#include "core/calibration/svg_plot.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace skeltrack {
namespace {

constexpr const char* kPalette[] = {"#4C72B0", "#DD8452", "#55A868", "#C44E52",
                                    "#8172B3"};

std::string Header(int width, int height) {
  return fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" "
      "viewBox=\"0 0 {0} {1}\" font-family=\"sans-serif\" font-size=\"11\">\n"
      "<rect width=\"{0}\" height=\"{1}\" fill=\"white\"/>\n",
      width, height);
}

// A "nice" tick step for a range (1, 2 or 5 times a power of ten).
double NiceStep(double range, int target_ticks) {
  if (!(range > 0.0)) return 1.0;
  const double raw = range / target_ticks;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * power >= raw) return m * power;
  }
  return 10.0 * power;
}

std::string FormatTick(double v) {
  if (std::abs(v) >= 100.0 || v == std::round(v)) return fmt::format("{:.0f}", v);
  return fmt::format("{:.3g}", v);
}

}  // namespace

std::string SvgEscape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string RenderBarChart(const BarChart& chart, int width_px, int height_px) {
  const double left = 60.0;
  const double right = 20.0;
  const double top = 40.0;
  const double bottom = 90.0;
  const double plot_w = width_px - left - right;
  const double plot_h = height_px - top - bottom;
  double max_value = 0.0;
  for (const BarGroup& g : chart.groups) {
    for (double v : g.values) {
      if (std::isfinite(v)) max_value = std::max(max_value, v);
    }
  }
  const double step = NiceStep(max_value, 5);
  const double y_max = max_value > 0.0 ? std::ceil(max_value / step) * step : 1.0;
  auto y_of = [&](double v) { return top + plot_h * (1.0 - v / y_max); };

  std::string svg = Header(width_px, height_px);
  svg += fmt::format(
      "<text x=\"{}\" y=\"20\" font-size=\"14\" text-anchor=\"middle\">{}</text>\n",
      width_px / 2, SvgEscape(chart.title));
  for (double v = 0.0; v <= y_max + 1e-9; v += step) {
    svg += fmt::format(
        "<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" "
        "stroke=\"#ddd\"/>\n"
        "<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\">{}</text>\n",
        left, y_of(v), left + plot_w, y_of(v), left - 4, y_of(v) + 4, FormatTick(v));
  }
  svg += fmt::format(
      "<text transform=\"translate(14,{:.1f}) rotate(-90)\" "
      "text-anchor=\"middle\">{}</text>\n",
      top + plot_h / 2, SvgEscape(chart.y_label));
  const size_t num_groups = std::max<size_t>(chart.groups.size(), 1);
  const size_t num_series = std::max<size_t>(chart.series_names.size(), 1);
  const double group_w = plot_w / num_groups;
  const double bar_w = 0.8 * group_w / num_series;
  for (size_t g = 0; g < chart.groups.size(); ++g) {
    const double x0 = left + g * group_w + 0.1 * group_w;
    for (size_t s = 0; s < chart.groups[g].values.size() && s < num_series; ++s) {
      const double v = chart.groups[g].values[s];
      if (!std::isfinite(v)) continue;
      const double y = y_of(std::max(0.0, v));
      svg += fmt::format(
          "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" "
          "fill=\"{}\">"
          "<title>{} {}: {:.1f}</title></rect>\n",
          x0 + s * bar_w, y, bar_w, top + plot_h - y, kPalette[s % 5],
          SvgEscape(chart.groups[g].label),
          SvgEscape(s < chart.series_names.size() ? chart.series_names[s] : ""), v);
    }
    const double cx = left + (g + 0.5) * group_w;
    svg += fmt::format(
        "<text transform=\"translate({:.1f},{:.1f}) rotate(-45)\" "
        "text-anchor=\"end\">{}</text>\n",
        cx, top + plot_h + 12, SvgEscape(chart.groups[g].label));
  }
  svg += fmt::format(
      "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{2:.1f}\" y2=\"{1:.1f}\" "
      "stroke=\"black\"/>\n",
      left, top + plot_h, left + plot_w);
  for (size_t s = 0; s < chart.series_names.size(); ++s) {
    const double x = left + 10 + 150.0 * s;
    svg += fmt::format(
        "<rect x=\"{:.1f}\" y=\"28\" width=\"10\" height=\"10\" fill=\"{}\"/>"
        "<text x=\"{:.1f}\" y=\"37\">{}</text>\n",
        x, kPalette[s % 5], x + 14, SvgEscape(chart.series_names[s]));
  }
  svg += "</svg>\n";
  return svg;
}

std::string RenderHistogram(const Histogram& histogram, int width_px, int height_px) {
  const double left = 45.0;
  const double right = 15.0;
  const double top = 30.0;
  const double bottom = 40.0;
  const double plot_w = width_px - left - right;
  const double plot_h = height_px - top - bottom;
  double lo = histogram.min_value;
  double hi = histogram.max_value;
  if (!(lo < hi)) {
    lo = std::numeric_limits<double>::infinity();
    hi = -std::numeric_limits<double>::infinity();
    for (double v : histogram.samples) {
      if (!std::isfinite(v)) continue;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    if (!std::isfinite(lo)) {
      lo = 0.0;
      hi = 1.0;
    }
    if (!(hi > lo)) {
      lo -= 0.5;
      hi += 0.5;
    }
  }
  const int bins = std::max(1, histogram.num_bins);
  std::vector<int> counts(bins, 0);
  for (double v : histogram.samples) {
    if (!std::isfinite(v) || v < lo || v > hi) continue;
    const int b = std::min(bins - 1, static_cast<int>((v - lo) / (hi - lo) * bins));
    ++counts[b];
  }
  const int max_count = std::max(1, *std::max_element(counts.begin(), counts.end()));
  auto x_of = [&](double v) { return left + plot_w * (v - lo) / (hi - lo); };
  std::string svg = Header(width_px, height_px);
  svg += fmt::format(
      "<text x=\"{}\" y=\"18\" font-size=\"12\" text-anchor=\"middle\">{}</text>\n",
      width_px / 2, SvgEscape(histogram.title));
  const double bin_w = plot_w / bins;
  for (int b = 0; b < bins; ++b) {
    const double h = plot_h * counts[b] / max_count;
    svg += fmt::format(
        "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" "
        "fill=\"#4C72B0\"/>\n",
        left + b * bin_w, top + plot_h - h, std::max(0.5, bin_w - 1.0), h);
  }
  for (double m : histogram.markers) {
    if (!std::isfinite(m) || m < lo || m > hi) continue;
    svg += fmt::format(
        "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" "
        "stroke=\"#C44E52\" "
        "stroke-width=\"1.5\"/>\n",
        x_of(m), top, top + plot_h);
  }
  const double step = NiceStep(hi - lo, 5);
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9; v += step) {
    svg +=
        fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{}</text>\n",
                    x_of(v), top + plot_h + 14, FormatTick(v));
  }
  svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\">{}</text>\n",
                     left - 4, top + 8, max_count);
  svg += fmt::format(
      "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{2:.1f}\" y2=\"{1:.1f}\" "
      "stroke=\"black\"/>\n",
      left, top + plot_h, left + plot_w);
  svg += fmt::format("<text x=\"{:.1f}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n",
                     left + plot_w / 2, height_px - 6, SvgEscape(histogram.x_label));
  svg += "</svg>\n";
  return svg;
}

std::string RenderGrid(const std::vector<std::string>& svgs, int columns,
                       int cell_width_px, int cell_height_px) {
  columns = std::max(1, columns);
  const int rows = static_cast<int>((svgs.size() + columns - 1) / columns);
  std::string svg = Header(columns * cell_width_px, std::max(1, rows) * cell_height_px);
  for (size_t i = 0; i < svgs.size(); ++i) {
    // Nested <svg> elements keep each chart's own coordinate system.
    std::string inner = svgs[i];
    const size_t pos = inner.find("<svg ");
    if (pos == std::string::npos) continue;
    inner.insert(pos + 5, fmt::format("x=\"{}\" y=\"{}\" ", (i % columns) * cell_width_px,
                                      (i / columns) * cell_height_px));
    svg += inner;
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace skeltrack
