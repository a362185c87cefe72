#pragma once
// The pieces `stoft report paper` is made of (paper_report.cpp runs them in order,
// paper_experiments.cpp and paper_robot.cpp hold the experiments): an experiment is a table of
// the paper's claims beside our measurements, the command that reproduces it, and figures.

#include <cmath>
#include <ostream>
#include <string>
#include <vector>

#include "stoft/reports/atomic_output.h"
#include "stoft/reports/paper_report.h"

namespace stoft::reports::paper {

// One claim of the paper beside our measurement.
struct Row {
  std::string claim;  // what is compared
  std::string paper;  // the paper's figure and where it says so
  double value = std::nan("");  // ours, in `unit` (the number the report's test checks)
  std::string unit;             // "%", "m/s", "ms", "s", "cm", "deg", "1"
  std::string ours;             // ours as the reader sees it
  // Whether the paper has a figure to hold ours against; when not, the verdict says "n/a".
  bool comparable = true;
  bool as_good = false;  // at least as good as the paper's
  std::string why;       // the reason where ours falls short, or how the verdict was judged
};

struct Figure {
  std::string file;  // relative to the report folder
  std::string caption;
};

struct Experiment {
  std::string id;     // section anchor and the test's handle
  std::string title;
  std::string paper;  // where in the paper (section, figure, lines of stoft-paper.tex)
  std::string text;   // what was run, a paragraph
  std::vector<std::string> commands;  // what reproduces it alone
  std::vector<Row> rows;
  std::vector<Figure> figures;
};

struct Context {
  PaperReportOptions options;
  std::string dir;  // options.out with a trailing slash
  std::ostream* progress = nullptr;
  AtomicFiles* files = nullptr;  // the report's own files, committed at the end
};

// Each runs one experiment (or a group sharing their runs) and appends to *out. False with *why
// when it could not run.
bool trajectory_shape(Context& c, std::vector<Experiment>* out, std::string* why);
bool robot_kicks(Context& c, std::vector<Experiment>* out, std::string* why);
bool accuracy(Context& c, std::vector<Experiment>* out, std::string* why);
bool planning_time(Context& c, std::vector<Experiment>* out, std::string* why);
bool solver_comparison(Context& c, std::vector<Experiment>* out, std::string* why);
bool calibration(Context& c, std::vector<Experiment>* out, std::string* why);

// Fixed-point text ("-" for a non-finite number).
std::string fixed(double x, int digits);
// A row whose verdict is computed: as_good = ok.
Row row(std::string claim, std::string paper, double value, std::string unit, std::string ours,
        bool ok, std::string why);
// A row the paper has no figure for.
Row extra_row(std::string claim, std::string paper, double value, std::string unit, std::string ours,
              std::string why);

}  // namespace stoft::reports::paper
