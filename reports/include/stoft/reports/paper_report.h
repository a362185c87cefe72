#pragma once
// `stoft report paper`: every experiment of the paper (stoft-paper.tex) regenerated in one run,
// each as a table of the paper's claim beside our measurement with a verdict (at least as
// good, or short and why), the command that reproduces it alone, and SVG figures.
//
// Files in `out`: report.md, the paper report's own figures (trajectory-shape.svg,
// hardware-schedule.svg, planning-time.svg, calibration.svg, accuracy-distance.svg) and one
// folder per reused report, exactly as its own command writes it: robot-kicks/ (`stoft report
// kicks`), robot-accuracy-sweep/ (`stoft sweep --scenario kick`), foot-sweep-2m, -3m, -4m, -8m/
// (`stoft sweep --distance D`), solver-comparison/ (`stoft compare`). --quick runs fewer
// angles, trials, problems and repeats (a few minutes, for CI); the figures and rows are the
// same. Results do not depend on `jobs`; the wall times do.

#include <ostream>
#include <string>

namespace stoft::reports {

struct PaperReportOptions {
  // Output folder, created when missing.
  std::string out = "reports/paper";
  // The reduced study (CI): every experiment, on fewer angles, trials, problems and repeats.
  bool quick = false;
  // Threads for the sweeps and the comparison; results are the same for any value.
  int jobs = 2;
  // The repository root: datasets/ (the problem set, its reference, the calibration logs).
  std::string source_dir = ".";

  bool validate(std::string* why) const;
};

// Runs every experiment and writes the report. 0 written; 1 an experiment could not run (*why
// names it; what was written stays); 2 refused before running (*why names the option).
int write_paper_report(const PaperReportOptions& options, std::ostream& progress, std::string* why);

}  // namespace stoft::reports
