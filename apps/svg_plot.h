// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <string>
#include <vector>

namespace tet {

/// One curve of a plot: points joined in order, each with an optional label.
struct PlotSeries {
  std::string name;
  std::string color;  ///< any SVG colour, e.g. "#1f77b4"
  std::vector<double> x, y;
  std::vector<std::string> labels;  ///< empty, or one per point
};

/// A log–log line plot.
struct LogLogPlot {
  std::string title, xLabel, yLabel;
  std::vector<PlotSeries> series;
  /// Horizontal reference lines (y value, label), drawn dashed.
  std::vector<std::pair<double, std::string>> yLines;
  /// Points that cannot sit on a log axis (error 0): drawn as markers on the bottom edge
  /// at their x, with their label.
  std::vector<std::pair<double, std::string>> floorMarks;
};

/// The plot as a standalone SVG document (our own small writer: axes with decade ticks,
/// polylines, point labels, legend). Non-positive values are left out of the curves.
std::string renderSvg(const LogLogPlot& plot, int width = 800, int height = 560);

}  // namespace tet
