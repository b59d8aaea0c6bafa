// SPDX-License-Identifier: AGPL-3.0-or-later
#include "apps/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace tet {
namespace {

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
  }
  return out;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

// Decade range [10^lo, 10^hi] covering [minV, maxV].
std::pair<int, int> decades(double minV, double maxV) {
  int lo = int(std::floor(std::log10(minV))), hi = int(std::ceil(std::log10(maxV)));
  if (hi <= lo) hi = lo + 1;
  return {lo, hi};
}

std::string decadeLabel(int e) {
  if (e >= -2 && e <= 3) {
    std::ostringstream s;
    s << std::pow(10.0, e);
    return s.str();
  }
  return "1e" + std::to_string(e);
}

}  // namespace

std::string renderSvg(const LogLogPlot& plot, int width, int height) {
  double xMin = INFINITY, xMax = -INFINITY, yMin = INFINITY, yMax = -INFINITY;
  for (const auto& s : plot.series) {
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!(s.x[i] > 0.0) || !(s.y[i] > 0.0)) continue;
      xMin = std::min(xMin, s.x[i]), xMax = std::max(xMax, s.x[i]);
      yMin = std::min(yMin, s.y[i]), yMax = std::max(yMax, s.y[i]);
    }
  }
  for (const auto& m : plot.floorMarks)
    if (m.first > 0.0) xMin = std::min(xMin, m.first), xMax = std::max(xMax, m.first);
  for (const auto& l : plot.yLines)
    if (l.first > 0.0) yMin = std::min(yMin, l.first), yMax = std::max(yMax, l.first);
  if (!(xMin <= xMax)) xMin = 1.0, xMax = 10.0;
  if (!(yMin <= yMax)) yMin = 1.0, yMax = 10.0;
  // Plain variables, not structured bindings: clang 14 (the fuzz build) cannot capture
  // those in a lambda.
  const std::pair<int, int> xDecades = decades(xMin, xMax), yDecades = decades(yMin, yMax);
  const int xLo = xDecades.first, xHi = xDecades.second;
  const int yLo = yDecades.first, yHi = yDecades.second;
  const double left = 80, right = width - 200, top = 50, bottom = height - 70;
  auto px = [&](double x) { return left + (std::log10(x) - xLo) / (xHi - xLo) * (right - left); };
  auto py = [&](double y) { return bottom - (std::log10(y) - yLo) / (yHi - yLo) * (bottom - top); };

  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" viewBox=\"0 0 " << width << " " << height
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  svg << "<text x=\"" << width / 2 << "\" y=\"28\" text-anchor=\"middle\" font-size=\"15\">"
      << escape(plot.title) << "</text>\n";
  // Grid and ticks: decades labelled, 2..9 as faint lines.
  for (int e = xLo; e <= xHi; ++e) {
    for (int k = 1; k <= (e < xHi ? 9 : 1); ++k) {
      const double x = px(k * std::pow(10.0, e));
      svg << "<line x1=\"" << number(x) << "\" y1=\"" << top << "\" x2=\"" << number(x)
          << "\" y2=\"" << bottom << "\" stroke=\"" << (k == 1 ? "#bbb" : "#eee") << "\"/>\n";
    }
    svg << "<text x=\"" << number(px(std::pow(10.0, e))) << "\" y=\"" << bottom + 18
        << "\" text-anchor=\"middle\">" << decadeLabel(e) << "</text>\n";
  }
  for (int e = yLo; e <= yHi; ++e) {
    for (int k = 1; k <= (e < yHi ? 9 : 1); ++k) {
      const double y = py(k * std::pow(10.0, e));
      svg << "<line x1=\"" << left << "\" y1=\"" << number(y) << "\" x2=\"" << right << "\" y2=\""
          << number(y) << "\" stroke=\"" << (k == 1 ? "#bbb" : "#eee") << "\"/>\n";
    }
    svg << "<text x=\"" << left - 8 << "\" y=\"" << number(py(std::pow(10.0, e)) + 4)
        << "\" text-anchor=\"end\">" << decadeLabel(e) << "</text>\n";
  }
  svg << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << right - left << "\" height=\""
      << bottom - top << "\" fill=\"none\" stroke=\"black\"/>\n";
  svg << "<text x=\"" << number((left + right) / 2) << "\" y=\"" << height - 25
      << "\" text-anchor=\"middle\">" << escape(plot.xLabel) << "</text>\n";
  svg << "<text transform=\"translate(22," << number((top + bottom) / 2)
      << ") rotate(-90)\" text-anchor=\"middle\">" << escape(plot.yLabel) << "</text>\n";
  for (const auto& [y, label] : plot.yLines) {
    if (!(y > 0.0)) continue;
    svg << "<line x1=\"" << left << "\" y1=\"" << number(py(y)) << "\" x2=\"" << right << "\" y2=\""
        << number(py(y)) << "\" stroke=\"#888\" stroke-dasharray=\"6,4\"/>\n"
        << "<text x=\"" << right - 4 << "\" y=\"" << number(py(y) - 5)
        << "\" text-anchor=\"end\" fill=\"#555\">" << escape(label) << "</text>\n";
  }
  double legendY = top + 10;
  for (const auto& s : plot.series) {
    std::ostringstream points;
    for (size_t i = 0; i < s.x.size(); ++i)
      if (s.x[i] > 0.0 && s.y[i] > 0.0)
        points << number(px(s.x[i])) << "," << number(py(s.y[i])) << " ";
    svg << "<polyline fill=\"none\" stroke=\"" << s.color << "\" stroke-width=\"2\" points=\""
        << points.str() << "\"/>\n";
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!(s.x[i] > 0.0 && s.y[i] > 0.0)) continue;
      svg << "<circle cx=\"" << number(px(s.x[i])) << "\" cy=\"" << number(py(s.y[i]))
          << "\" r=\"4\" fill=\"" << s.color << "\"/>\n";
      if (i < s.labels.size())
        svg << "<text x=\"" << number(px(s.x[i]) + 6) << "\" y=\"" << number(py(s.y[i]) - 6)
            << "\" fill=\"" << s.color << "\" font-size=\"10\">" << escape(s.labels[i])
            << "</text>\n";
    }
    svg << "<line x1=\"" << right + 15 << "\" y1=\"" << legendY << "\" x2=\"" << right + 40
        << "\" y2=\"" << legendY << "\" stroke=\"" << s.color << "\" stroke-width=\"2\"/>\n"
        << "<text x=\"" << right + 46 << "\" y=\"" << legendY + 4 << "\">" << escape(s.name)
        << "</text>\n";
    legendY += 20;
  }
  for (const auto& [x, label] : plot.floorMarks) {
    if (!(x > 0.0)) continue;
    svg << "<path d=\"M" << number(px(x)) << "," << bottom << " l-6,-11 h12 z\" fill=\"black\"/>\n"
        << "<text x=\"" << number(px(x)) << "\" y=\"" << bottom - 16
        << "\" text-anchor=\"middle\" font-size=\"10\">" << escape(label) << "</text>\n";
  }
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace tet
