#pragma once
// Heatmaps for the grid sweeps' reports (`stoft sweep --grid`): one or more panels of coloured
// cells over two categorical axes (the values of two swept keys), each cell labelled with its
// value, with a shared colour scale. Beside cli/svg_plot.h's charts and, like them, text that
// depends on the numbers alone (figures regenerate byte for byte).

#include <string>
#include <vector>

namespace stoft::reports::svg {

struct HeatmapPanel {
  std::string title;                       // above the panel (e.g. the planner)
  std::vector<std::vector<double>> values;  // [row][column]; NaN draws an empty (grey) cell
};

struct Heatmap {
  std::string title;
  std::string x_label, y_label;            // axis names (the swept keys)
  std::vector<std::string> columns, rows;  // tick labels: columns left to right, rows top down
  double min = 0.0, max = 1.0;             // colour scale range (values clamp to it)
  std::string value_unit;                  // legend label
  int decimals = 0;                        // cell labels: value * label_scale, this many decimals
  double label_scale = 1.0;
  bool high_is_good = true;                // colour direction: true green at max, false at min
  std::vector<HeatmapPanel> panels;
  std::string render() const;
};

}  // namespace stoft::reports::svg
