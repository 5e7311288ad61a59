#pragma once

#include <string>
#include <vector>

namespace skeltrack {

// A minimal SVG chart writer for the calibration report (no dependency; the
// output opens in any browser and in Qt's QSvgRenderer). All text is escaped.

// One category of a grouped bar chart: a label and one value per series.
struct BarGroup {
  std::string label;
  std::vector<double> values;  // NaN: no bar
};

// A grouped bar chart, e.g. bone lengths fitted vs anthropometric prior.
struct BarChart {
  std::string title;
  std::string y_label;                    // with its unit, e.g. "length (mm)"
  std::vector<std::string> series_names;  // legend, one per value of a group
  std::vector<BarGroup> groups;
};

// Renders a bar chart as a standalone SVG document (width x height px).
std::string RenderBarChart(const BarChart& chart, int width_px = 900,
                           int height_px = 420);

// A histogram of samples in `num_bins` equal bins between the samples' min
// and max (or [min_value, max_value] when min_value < max_value).
struct Histogram {
  std::string title;
  std::string x_label;  // with unit
  std::vector<double> samples;
  int num_bins = 30;
  double min_value = 0.0;
  double max_value = 0.0;
  std::vector<double> markers;  // vertical reference lines (e.g. the median)
};

// Renders a histogram as a standalone SVG document.
std::string RenderHistogram(const Histogram& histogram, int width_px = 420,
                            int height_px = 260);

// Several small SVG charts side by side on a grid, as one SVG document.
std::string RenderGrid(const std::vector<std::string>& svgs, int columns,
                       int cell_width_px, int cell_height_px);

// Escapes &, <, >, " for SVG text and attributes.
std::string SvgEscape(const std::string& text);

}  // namespace skeltrack
