#pragma once
// A small SVG chart writer for the generated reports (`stoft compare`, `stoft report ...`).
//
// Why the project's own writer rather than gnuplot (which this machine has): a report must come
// out of one `stoft` run wherever the toolkit builds, with no external program, version or
// terminal driver deciding what a figure looks like or whether it appears at all; the SVG text
// depends on the numbers alone, so tests check it and a committed figure diffs like code. The
// reports need two chart forms (box-and-strip rows, step curves) on linear, log or symmetric-log
// axes, which is less code than driving gnuplot robustly through pipes and temporary files.

#include <functional>
#include <string>
#include <vector>

namespace stoft::reports::svg {

enum class Scale {
  linear,
  log10,   // values > 0 only
  symlog,  // sign(x) log10(1 + |x| / linear_width): linear near 0, logarithmic beyond
};

struct Axis {
  std::string label;
  Scale scale = Scale::linear;
  double min = 0.0;  // shown range; values outside are drawn at its edge
  double max = 1.0;
  double linear_width = 1.0;  // symlog only
  std::vector<double> ticks;  // empty: chosen from the scale and range
  std::function<std::string(double)> tick_label;  // empty: shortest %g form
};

// Five numbers of a box plot, in data units.
struct Box {
  double whisker_low = 0.0;
  double q1 = 0.0;
  double median = 0.0;
  double q3 = 0.0;
  double whisker_high = 0.0;
};

struct Point {
  double x = 0.0;
  double y = 0.0;
};

class Chart {
 public:
  // A chart with a numeric y axis (step curves, vertical markers).
  Chart(std::string title, Axis x, Axis y);
  // A chart with one horizontal band per category, top to bottom (box and strip rows).
  Chart(std::string title, Axis x, std::vector<std::string> rows);

  // Numeric charts: a right-continuous step curve through sorted points (an empirical CDF),
  // drawn in the colour of `series` and named in the legend.
  void add_steps(int series, const std::string& label, const std::vector<Point>& points);
  // Numeric charts: a polyline through points in order (a time series), solid or dashed, in the
  // colour of `series` and named in the legend. Values outside the y range are drawn at its edge.
  void add_line(int series, const std::string& label, const std::vector<Point>& points,
                bool dashed = false);
  // Numeric charts: one marker per point (a scatter), in the colour of `series`, named in the
  // legend.
  void add_points(int series, const std::string& label, const std::vector<Point>& points);
  // A dashed vertical line across the plot, labelled at its top.
  void add_vertical_line(double x, const std::string& label);

  // Row charts: a box in band `row`, and one dot per value spread over the band's height
  // (deterministically, so figures regenerate identically). `hollow[i]` draws value i as an
  // open ring (e.g. a failed solve); an empty `hollow` fills every dot.
  void add_box(int row, const Box& box);
  void add_strip(int row, const std::vector<double>& values, const std::vector<bool>& hollow);

  // Row charts: a filled span [from, to] of band `row` in the colour of `series`; the first
  // span of each label names it in the legend (a Gantt chart, e.g. a gait schedule).
  void add_interval(int row, double from, double to, int series, const std::string& label);
  // Where the legend goes (default: the lower right corner, where a CDF leaves room; `below`:
  // one line under the x axis, outside the plot).
  enum class Corner { lower_right, upper_right, upper_left, lower_left, below };
  void set_legend_corner(Corner corner) { legend_corner_ = corner; }
  // Explanation under the chart, wrapped to its width.
  void add_note(const std::string& text);

  std::string render() const;

 private:
  struct Steps {
    int series;
    std::string label;
    std::vector<Point> points;
    bool polyline = false;
    bool dashed = false;
    bool markers = false;
  };
  struct Interval {
    int row;
    double from, to;
    int series;
    std::string label;
  };
  struct RowBox {
    int row;
    Box box;
  };
  struct Strip {
    int row;
    std::vector<double> values;
    std::vector<bool> hollow;
  };
  struct Marker {
    double x;
    std::string label;
  };

  double x_pixel(double x) const;
  double y_pixel(double y) const;
  double row_centre(int row) const;
  double plot_height() const;
  void render_axes(std::string& out) const;
  void render_data(std::string& out) const;
  void render_legend(std::string& out) const;

  std::string title_;
  Axis x_;
  Axis y_;
  std::vector<std::string> rows_;
  bool row_chart_ = false;
  std::vector<Steps> steps_;
  std::vector<RowBox> boxes_;
  std::vector<Strip> strips_;
  std::vector<Marker> markers_;
  std::vector<Interval> intervals_;
  Corner legend_corner_ = Corner::lower_right;
  std::vector<std::string> notes_;
};

// The colour of series or row `index` (a fixed palette, repeating).
std::string colour(int index);

}  // namespace stoft::reports::svg
