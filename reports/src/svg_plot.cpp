#include "stoft/reports/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

namespace stoft::reports::svg {
namespace {

constexpr double kWidth = 820.0;
constexpr double kRightMargin = 30.0;
constexpr double kTopMargin = 46.0;
constexpr double kBottomMargin = 56.0;
constexpr double kNoteHeight = 17.0;
constexpr double kNumericPlotHeight = 360.0;
constexpr double kRowHeight = 56.0;
constexpr double kNumericLeftMargin = 70.0;
constexpr double kRowLeftMargin = 130.0;

std::string number(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2f", x);
  return buffer;
}

std::string shortest(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", x);
  return buffer;
}

std::string escaped(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

double transformed(const Axis& a, double x) {
  switch (a.scale) {
    case Scale::log10:
      return std::log10(std::max(x, 1e-300));
    case Scale::symlog:
      return std::copysign(std::log10(1.0 + std::abs(x) / a.linear_width), x);
    case Scale::linear:
      break;
  }
  return x;
}

std::vector<double> linear_ticks(double lo, double hi) {
  const double raw = (hi - lo) / 6.0;
  if (!(raw > 0.0)) return {lo};
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10.0 * magnitude;
  for (double m : {1.0, 2.0, 5.0}) {
    if (m * magnitude >= raw) {
      step = m * magnitude;
      break;
    }
  }
  std::vector<double> ticks;
  for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * step; t += step) {
    ticks.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  }
  return ticks;
}

std::vector<double> log_ticks(double lo, double hi) {
  const int first = static_cast<int>(std::floor(std::log10(lo)));
  const int last = static_cast<int>(std::ceil(std::log10(hi)));
  // Few decades: 1-2-5 steps, so the axis still has a handful of labels.
  const bool fine = last - first <= 2;
  std::vector<double> ticks;
  for (int k = first; k <= last; ++k) {
    for (double m : {1.0, 2.0, 5.0}) {
      if (m != 1.0 && !fine) continue;
      const double t = m * std::pow(10.0, k);
      if (t >= lo * (1 - 1e-9) && t <= hi * (1 + 1e-9)) ticks.push_back(t);
    }
  }
  return ticks;
}

std::vector<double> symlog_ticks(double lo, double hi, double width) {
  std::vector<double> ticks;
  for (double t = width * std::pow(10.0, std::floor(std::log10(std::max(-lo, width) / width)));
       t >= width; t /= 10.0) {
    if (-t >= lo) ticks.push_back(-t);
  }
  if (lo <= 0.0 && hi >= 0.0) ticks.push_back(0.0);
  for (double t = width; t <= hi; t *= 10.0) ticks.push_back(t);
  return ticks;
}

std::vector<double> ticks_of(const Axis& a) {
  if (!a.ticks.empty()) return a.ticks;
  switch (a.scale) {
    case Scale::log10:
      return log_ticks(a.min, a.max);
    case Scale::symlog:
      return symlog_ticks(a.min, a.max, a.linear_width);
    case Scale::linear:
      break;
  }
  return linear_ticks(a.min, a.max);
}

std::string tick_text(const Axis& a, double t) { return a.tick_label ? a.tick_label(t) : shortest(t); }

void text(std::string& out, double x, double y, const std::string& content, const char* anchor,
          int size, const char* extra = "") {
  out += "<text x=\"" + number(x) + "\" y=\"" + number(y) + "\" text-anchor=\"" + anchor +
         "\" font-size=\"" + std::to_string(size) + "\"" + extra + ">" + escaped(content) +
         "</text>\n";
}

void line(std::string& out, double x1, double y1, double x2, double y2, const std::string& stroke,
          double width, const char* extra = "") {
  out += "<line x1=\"" + number(x1) + "\" y1=\"" + number(y1) + "\" x2=\"" + number(x2) +
         "\" y2=\"" + number(y2) + "\" stroke=\"" + stroke + "\" stroke-width=\"" + number(width) +
         "\"" + extra + "/>\n";
}

}  // namespace

std::string colour(int index) {
  // Distinct at a glance and in greyscale print order; chosen for this project.
  static constexpr const char* kPalette[] = {"#1f5fa8", "#d1495b", "#2a9d5c", "#e0a100",
                                             "#7b4fb0", "#00a0b0", "#8c5a2b", "#555555"};
  constexpr int n = sizeof kPalette / sizeof kPalette[0];
  return kPalette[((index % n) + n) % n];
}

Chart::Chart(std::string title, Axis x, Axis y)
    : title_(std::move(title)), x_(std::move(x)), y_(std::move(y)) {}

Chart::Chart(std::string title, Axis x, std::vector<std::string> rows)
    : title_(std::move(title)), x_(std::move(x)), rows_(std::move(rows)), row_chart_(true) {}

void Chart::add_steps(int series, const std::string& label, const std::vector<Point>& points) {
  steps_.push_back({series, label, points});
}

void Chart::add_line(int series, const std::string& label, const std::vector<Point>& points,
                     bool dashed) {
  steps_.push_back({series, label, points, true, dashed});
}

void Chart::add_points(int series, const std::string& label, const std::vector<Point>& points) {
  Steps s{series, label, points};
  s.markers = true;
  steps_.push_back(std::move(s));
}

void Chart::add_interval(int row, double from, double to, int series, const std::string& label) {
  intervals_.push_back({row, from, to, series, label});
}

void Chart::add_vertical_line(double x, const std::string& label) { markers_.push_back({x, label}); }

void Chart::add_box(int row, const Box& box) { boxes_.push_back({row, box}); }

void Chart::add_strip(int row, const std::vector<double>& values, const std::vector<bool>& hollow) {
  strips_.push_back({row, values, hollow});
}

void Chart::add_note(const std::string& text) {
  // Wrapped at word boundaries to the chart's width (about 6 px per character at 11 px).
  constexpr std::size_t kLineLength = 128;
  std::string line;
  std::size_t begin = 0;
  while (begin < text.size()) {
    std::size_t end = text.find(' ', begin);
    if (end == std::string::npos) end = text.size();
    const std::string word = text.substr(begin, end - begin);
    if (!line.empty() && line.size() + 1 + word.size() > kLineLength) {
      notes_.push_back(line);
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
    begin = end + 1;
  }
  if (!line.empty()) notes_.push_back(line);
}

double Chart::plot_height() const {
  return row_chart_ ? kRowHeight * static_cast<double>(std::max<std::size_t>(rows_.size(), 1))
                    : kNumericPlotHeight;
}

double Chart::x_pixel(double x) const {
  const double left = row_chart_ ? kRowLeftMargin : kNumericLeftMargin;
  const double width = kWidth - left - kRightMargin;
  const double lo = transformed(x_, x_.min);
  const double hi = transformed(x_, x_.max);
  const double t = transformed(x_, std::clamp(x, x_.min, x_.max));
  return left + (hi > lo ? (t - lo) / (hi - lo) : 0.5) * width;
}

double Chart::y_pixel(double y) const {
  const double lo = transformed(y_, y_.min);
  const double hi = transformed(y_, y_.max);
  const double t = transformed(y_, std::clamp(y, y_.min, y_.max));
  return kTopMargin + plot_height() * (hi > lo ? 1.0 - (t - lo) / (hi - lo) : 0.5);
}

double Chart::row_centre(int row) const { return kTopMargin + kRowHeight * (row + 0.5); }

void Chart::render_axes(std::string& out) const {
  const double top = kTopMargin;
  const double bottom = kTopMargin + plot_height();
  const double left = x_pixel(x_.min);
  const double right = x_pixel(x_.max);
  for (double t : ticks_of(x_)) {
    const double px = x_pixel(t);
    line(out, px, top, px, bottom, "#e3e3e3", 1.0);
    text(out, px, bottom + 16.0, tick_text(x_, t), "middle", 11);
  }
  text(out, 0.5 * (left + right), bottom + 36.0, x_.label, "middle", 12);
  if (row_chart_) {
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      const double cy = row_centre(static_cast<int>(r));
      if (r > 0) line(out, left, cy - 0.5 * kRowHeight, right, cy - 0.5 * kRowHeight, "#eeeeee", 1.0);
      text(out, left - 10.0, cy + 4.0, rows_[r], "end", 12);
    }
  } else {
    for (double t : ticks_of(y_)) {
      const double py = y_pixel(t);
      line(out, left, py, right, py, "#e3e3e3", 1.0);
      text(out, left - 6.0, py + 4.0, tick_text(y_, t), "end", 11);
    }
    const double cy = 0.5 * (top + bottom);
    text(out, 16.0, cy, y_.label, "middle", 12,
         (" transform=\"rotate(-90 16 " + number(cy) + ")\"").c_str());
  }
  out += "<rect x=\"" + number(left) + "\" y=\"" + number(top) + "\" width=\"" +
         number(right - left) + "\" height=\"" + number(bottom - top) +
         "\" fill=\"none\" stroke=\"#333333\" stroke-width=\"1\"/>\n";
}

void Chart::render_data(std::string& out) const {
  const double bottom = kTopMargin + plot_height();
  const double band = 0.5 * kRowHeight;
  for (const Interval& i : intervals_) {
    const double x1 = x_pixel(i.from), x2 = x_pixel(i.to);
    out += "<rect x=\"" + number(x1) + "\" y=\"" + number(row_centre(i.row) - 0.7 * band) +
           "\" width=\"" + number(std::max(x2 - x1, 0.5)) + "\" height=\"" + number(1.4 * band) +
           "\" fill=\"" + colour(i.series) + "\" fill-opacity=\"0.8\"/>\n";
  }
  for (const Strip& s : strips_) {
    const std::string c = colour(s.row);
    for (std::size_t i = 0; i < s.values.size(); ++i) {
      // Golden-ratio offsets spread the dots evenly over the band whatever their number.
      const double spread = std::fmod(0.6180339887498949 * static_cast<double>(i), 1.0) - 0.5;
      const double cy = row_centre(s.row) + 0.8 * band * spread;
      const bool hollow = i < s.hollow.size() && s.hollow[i];
      out += "<circle cx=\"" + number(x_pixel(s.values[i])) + "\" cy=\"" + number(cy) +
             "\" r=\"2.4\" " +
             (hollow ? "fill=\"none\" stroke=\"" + c + "\" stroke-width=\"1\""
                     : "fill=\"" + c + "\" fill-opacity=\"0.45\"") +
             "/>\n";
    }
  }
  for (const RowBox& b : boxes_) {
    const double cy = row_centre(b.row);
    const double h = 0.55 * band;
    const double x1 = x_pixel(b.box.q1);
    const double x3 = x_pixel(b.box.q3);
    const std::string stroke = "#222222";
    line(out, x_pixel(b.box.whisker_low), cy, x1, cy, stroke, 1.2);
    line(out, x3, cy, x_pixel(b.box.whisker_high), cy, stroke, 1.2);
    for (double w : {b.box.whisker_low, b.box.whisker_high}) {
      line(out, x_pixel(w), cy - 0.5 * h, x_pixel(w), cy + 0.5 * h, stroke, 1.2);
    }
    out += "<rect x=\"" + number(x1) + "\" y=\"" + number(cy - h) + "\" width=\"" +
           number(std::max(x3 - x1, 0.5)) + "\" height=\"" + number(2.0 * h) +
           "\" fill=\"none\" stroke=\"" + stroke + "\" stroke-width=\"1.2\"/>\n";
    const double xm = x_pixel(b.box.median);
    line(out, xm, cy - h, xm, cy + h, stroke, 2.5);
  }

  for (const Marker& m : markers_) {
    const double px = x_pixel(m.x);
    line(out, px, kTopMargin, px, bottom, "#444444", 1.2, " stroke-dasharray=\"5,4\"");
    text(out, px + 4.0, kTopMargin + 13.0, m.label, "start", 11);
  }
  const char* kDash = " stroke-dasharray=\"6,3\"";
  for (const Steps& s : steps_) {
    if (s.points.empty() || !s.polyline) continue;
    std::string path;
    for (const Point& p : s.points) {
      const double y = std::clamp(p.y, std::min(y_.min, y_.max), std::max(y_.min, y_.max));
      path.append(path.empty() ? "M" : " L").append(number(x_pixel(p.x))).append(" ").append(number(y_pixel(y)));
    }
    out += "<path d=\"" + path + "\" fill=\"none\" stroke=\"" + colour(s.series) +
           "\" stroke-width=\"1.5\"" + (s.dashed ? kDash : "") + "/>\n";
  }
  for (const Steps& s : steps_) {
    if (!s.markers) continue;
    for (const Point& p : s.points) {
      out += "<circle cx=\"" + number(x_pixel(p.x)) + "\" cy=\"" + number(y_pixel(p.y)) +
             "\" r=\"2.6\" fill=\"" + colour(s.series) + "\" fill-opacity=\"0.6\"/>\n";
    }
  }
  for (const Steps& s : steps_) {
    if (s.points.empty() || s.polyline || s.markers) continue;
    // Appended piece by piece: GCC 12 reports a false -Wrestrict on "literal" + std::string.
    std::string path("M");
    path.append(number(x_pixel(x_.min))).append(" ").append(number(y_pixel(y_.min)));
    for (const Point& p : s.points) {
      path.append(" H").append(number(x_pixel(p.x))).append(" V").append(number(y_pixel(p.y)));
    }
    path.append(" H").append(number(x_pixel(x_.max)));
    out += "<path d=\"" + path + "\" fill=\"none\" stroke=\"" + colour(s.series) +
           "\" stroke-width=\"1.8\"/>\n";
  }
}

void Chart::render_legend(std::string& out) const {
  const double bottom = kTopMargin + plot_height();
  const bool legend_below = legend_corner_ == Corner::below;
  const char* kDash = " stroke-dasharray=\"6,3\"";
  // The legend: one entry per curve, then one per interval label.
  struct Entry {
    int series;
    std::string label;
    char kind;  // 'l' line, 'd' dashed line, 'm' marker, 's' swatch
  };
  std::vector<Entry> entries;
  for (const Steps& s : steps_) entries.push_back({s.series, s.label, s.markers ? 'm' : s.dashed ? 'd' : 'l'});
  for (const Interval& i : intervals_) {
    bool seen = false;
    for (const Entry& e : entries) seen = seen || (e.kind == 's' && e.label == i.label);
    if (!seen) entries.push_back({i.series, i.label, 's'});
  }
  const auto sample_of = [&](const Entry& e, double sample, double y) {
    if (e.kind == 'm') {
      out += "<circle cx=\"" + number(sample + 11.0) + "\" cy=\"" + number(y - 4.0) +
             "\" r=\"3\" fill=\"" + colour(e.series) + "\"/>\n";
    } else if (e.kind == 's') {
      out += "<rect x=\"" + number(sample) + "\" y=\"" + number(y - 10.0) +
             "\" width=\"22\" height=\"11\" fill=\"" + colour(e.series) + "\" fill-opacity=\"0.8\"/>\n";
    } else {
      line(out, sample, y - 4.0, sample + 22.0, y - 4.0, colour(e.series), 2.5, e.kind == 'd' ? kDash : "");
    }
    text(out, sample + 28.0, y, e.label, "start", 11);
  };
  if (legend_below) {
    double x = 12.0;
    const double y = bottom + kBottomMargin + 6.0;
    for (const Entry& e : entries) {
      sample_of(e, x, y);
      x += 40.0 + 6.0 * static_cast<double>(e.label.size());
    }
  } else if (!entries.empty()) {
    std::size_t longest = 0;
    for (const Entry& e : entries) longest = std::max(longest, e.label.size());
    // About 6.2 px per character at 11 px, after the 38 px of the sample.
    const double width = std::max(160.0, 44.0 + 6.2 * static_cast<double>(longest));
    const double rows = static_cast<double>(entries.size());
    const bool right_side = legend_corner_ == Corner::lower_right || legend_corner_ == Corner::upper_right;
    const bool lower = legend_corner_ == Corner::lower_right || legend_corner_ == Corner::lower_left;
    const double right = right_side ? x_pixel(x_.max) - 10.0 : x_pixel(x_.min) + 12.0 + width;
    double y = lower ? bottom - 12.0 - 16.0 * (rows - 1.0) : kTopMargin + 24.0;
    out += "<rect x=\"" + number(right - width + 2.0) + "\" y=\"" + number(y - 16.0) +
           "\" width=\"" + shortest(width) + "\" height=\"" + number(16.0 * rows + 8.0) +
           "\" fill=\"white\" fill-opacity=\"0.85\" stroke=\"#cccccc\"/>\n";
    const double sample = right - width + 10.0;
    for (const Entry& e : entries) {
      sample_of(e, sample, y);
      y += 16.0;
    }
  }
}

std::string Chart::render() const {
  const double bottom = kTopMargin + plot_height();
  const bool legend_below = legend_corner_ == Corner::below;
  const double legend_height = legend_below ? 22.0 : 0.0;
  const double height =
      bottom + kBottomMargin + legend_height + kNoteHeight * static_cast<double>(notes_.size());
  std::string out = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + number(kWidth) +
                    "\" height=\"" + number(height) + "\" viewBox=\"0 0 " + number(kWidth) + " " +
                    number(height) + "\" font-family=\"Helvetica, Arial, sans-serif\">\n";
  out += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  text(out, 0.5 * kWidth, 26.0, title_, "middle", 15, " font-weight=\"bold\"");
  render_axes(out);

  render_data(out);
  render_legend(out);

  double note_y = bottom + kBottomMargin + legend_height;
  for (const std::string& n : notes_) {
    text(out, 12.0, note_y, n, "start", 11, " fill=\"#444444\"");
    note_y += kNoteHeight;
  }
  out += "</svg>\n";
  return out;
}

}  // namespace stoft::reports::svg
