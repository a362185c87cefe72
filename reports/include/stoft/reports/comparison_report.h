#pragma once
// The files `stoft compare` writes from a Comparison: solver-comparison.md (how it was
// produced, a table per solver, findings), solver-comparison.csv (one row per problem and
// solver) and two SVG figures (svg_plot.h): solve-time.svg and cost-gap.svg.

#include <array>
#include <string>
#include <vector>

#include "stoft/reports/solver_comparison.h"

namespace stoft::reports {

inline constexpr const char* kSolveTimeFigure = "solve-time.svg";
inline constexpr const char* kCostGapFigure = "cost-gap.svg";

// The machine a run was measured on, read from the system.
struct MachineInfo {
  std::string cpu_model;  // "model name" of /proc/cpuinfo; "unknown" when absent
  int cores = 0;          // online (nproc)
};
MachineInfo machine_info();
// 1, 5 and 15 minute load averages (getloadavg); negative when unavailable.
std::array<double, 3> load_average();
// The current time as "YYYY-MM-DD HH:MM:SS UTC".
std::string utc_now();

// What the Markdown says about how the run was made.
struct RunContext {
  std::string command_line;
  std::string config_line;  // report.md's pointer to config.json (config_record.h); "": none
  std::string problems_file;
  std::string reference_file;  // empty: no reference file was read
  std::string reference_settings;
  std::string date_utc;
  MachineInfo machine;
  std::array<double, 3> load_start{};
  std::array<double, 3> load_end{};
  double elapsed_s = 0.0;
};

std::string comparison_csv(const Comparison& comparison);
std::string comparison_markdown(const Comparison& comparison,
                                const std::vector<SolverSummary>& summaries,
                                const RunContext& context);
// Generated sentences: which solver is fastest, the acceptance target for lbfgs, where another
// solver wins.
std::string comparison_findings(const Comparison& comparison,
                                const std::vector<SolverSummary>& summaries);
std::string solve_time_svg(const Comparison& comparison);
std::string cost_gap_svg(const Comparison& comparison);

}  // namespace stoft::reports
