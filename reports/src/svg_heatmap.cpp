#include "stoft/reports/svg_heatmap.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "stoft/reports/number_text.h"

namespace stoft::reports::svg {
namespace {

std::string escaped(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// A diverging red-yellow-green ramp on t in [0, 1] (0 red, 1 green), legible in grey print.
std::string ramp(double t) {
  t = std::clamp(t, 0.0, 1.0);
  const double stops[3][3] = {{0.84, 0.19, 0.15}, {0.99, 0.88, 0.55}, {0.10, 0.60, 0.31}};
  const int i = t < 0.5 ? 0 : 1;
  const double u = t < 0.5 ? t / 0.5 : (t - 0.5) / 0.5;
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, "#%02x%02x%02x",
                static_cast<int>(std::lround(255 * (stops[i][0] + u * (stops[i + 1][0] - stops[i][0])))),
                static_cast<int>(std::lround(255 * (stops[i][1] + u * (stops[i + 1][1] - stops[i][1])))),
                static_cast<int>(std::lround(255 * (stops[i][2] + u * (stops[i + 1][2] - stops[i][2])))));
  return buffer;
}

}  // namespace

std::string Heatmap::render() const {
  const double cell_w = std::clamp(360.0 / std::max<std::size_t>(columns.size(), 1), 34.0, 90.0);
  const double cell_h = std::clamp(300.0 / std::max<std::size_t>(rows.size(), 1), 22.0, 60.0);
  const double left = 90, top = 70, gap = 60, legend = 90, bottom = 60;
  const double panel_w = cell_w * static_cast<double>(columns.size());
  const double panel_h = cell_h * static_cast<double>(rows.size());
  // Wide enough for the panels and for the title (about 7.5 px per character at 15 px).
  const double width = std::max(
      left + static_cast<double>(panels.size()) * (panel_w + gap) - gap + legend + 20,
      7.5 * static_cast<double>(title.size()) + 40.0);
  const double height = top + std::max(panel_h, 100.0) + bottom;
  const double span = max > min ? max - min : 1.0;
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << fixed(width, 0) << "\" height=\""
    << fixed(height, 0) << "\" viewBox=\"0 0 " << fixed(width, 0) << ' ' << fixed(height, 0)
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << fixed(width / 2, 1) << "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">"
    << escaped(title) << "</text>\n";
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const double x0 = left + static_cast<double>(p) * (panel_w + gap);
    const HeatmapPanel& panel = panels[p];
    s << "<text x=\"" << fixed(x0 + panel_w / 2, 1) << "\" y=\"" << fixed(top - 28, 1)
      << "\" text-anchor=\"middle\" font-size=\"13\">" << escaped(panel.title) << "</text>\n";
    for (std::size_t r = 0; r < rows.size(); ++r) {
      for (std::size_t c = 0; c < columns.size(); ++c) {
        const double v = r < panel.values.size() && c < panel.values[r].size()
                             ? panel.values[r][c]
                             : std::nan("");
        const double x = x0 + cell_w * static_cast<double>(c);
        const double y = top + cell_h * static_cast<double>(r);
        const double t = (v - min) / span;
        const std::string fill = std::isfinite(v) ? ramp(high_is_good ? t : 1.0 - t) : "#dddddd";
        s << "<rect x=\"" << fixed(x, 1) << "\" y=\"" << fixed(y, 1) << "\" width=\""
          << fixed(cell_w, 1) << "\" height=\"" << fixed(cell_h, 1) << "\" fill=\"" << fill
          << "\" stroke=\"white\"><title>" << escaped(rows[r]) << ", " << escaped(columns[c])
          << ": " << (std::isfinite(v) ? fixed(v * label_scale, decimals) : "-") << "</title></rect>\n"
          << "<text x=\"" << fixed(x + cell_w / 2, 1) << "\" y=\"" << fixed(y + cell_h / 2 + 4, 1)
          << "\" text-anchor=\"middle\">" << (std::isfinite(v) ? fixed(v * label_scale, decimals) : "-")
          << "</text>\n";
      }
    }
    for (std::size_t c = 0; c < columns.size(); ++c) {
      s << "<text x=\"" << fixed(x0 + cell_w * (static_cast<double>(c) + 0.5), 1) << "\" y=\""
        << fixed(top + panel_h + 16, 1) << "\" text-anchor=\"middle\">" << escaped(columns[c])
        << "</text>\n";
    }
    if (p == 0) {
      for (std::size_t r = 0; r < rows.size(); ++r) {
        s << "<text x=\"" << fixed(x0 - 6, 1) << "\" y=\""
          << fixed(top + cell_h * (static_cast<double>(r) + 0.5) + 4, 1)
          << "\" text-anchor=\"end\">" << escaped(rows[r]) << "</text>\n";
      }
    }
    s << "<text x=\"" << fixed(x0 + panel_w / 2, 1) << "\" y=\"" << fixed(top + panel_h + 36, 1)
      << "\" text-anchor=\"middle\">" << escaped(x_label) << "</text>\n";
  }
  s << "<text transform=\"translate(16 " << fixed(top + panel_h / 2, 1)
    << ") rotate(-90)\" text-anchor=\"middle\">" << escaped(y_label) << "</text>\n";
  // Colour legend: a vertical bar from max (top) to min.
  const double lx = width - legend + 10, steps = 20, bar_h = std::max(panel_h, 100.0);
  for (int k = 0; k < steps; ++k) {
    const double t = 1.0 - (k + 0.5) / steps;
    s << "<rect x=\"" << fixed(lx, 1) << "\" y=\"" << fixed(top + bar_h * k / steps, 1)
      << "\" width=\"14\" height=\"" << fixed(bar_h / steps + 0.5, 1) << "\" fill=\""
      << ramp(high_is_good ? t : 1.0 - t) << "\"/>\n";
  }
  s << "<text x=\"" << fixed(lx + 18, 1) << "\" y=\"" << fixed(top + 10, 1) << "\">"
    << fixed(max * label_scale, decimals) << "</text>\n"
    << "<text x=\"" << fixed(lx + 18, 1) << "\" y=\"" << fixed(top + bar_h, 1) << "\">"
    << fixed(min * label_scale, decimals) << "</text>\n"
    << "<text x=\"" << fixed(lx, 1) << "\" y=\"" << fixed(top - 10, 1) << "\">"
    << escaped(value_unit) << "</text>\n"
    << "</svg>\n";
  return s.str();
}

}  // namespace stoft::reports::svg
