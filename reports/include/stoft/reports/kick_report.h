#pragma once
// `stoft report kicks`: the paper's kick experiments on the whole robot
// (sim/robot_kick_experiments.h), each run once and written as its log, its episode and the
// figures of the paper's Fig. 3 (foot position and velocity, reference and actual, in the kick
// frame at the kicking hip; the body's velocity; the foot's Euler angles; the hit marked).
//
// Files in `out`: report.md; per experiment NAME.csv (the `stoft sim --scenario kick --log`
// columns, the rows the figures show), NAME.json (its `stoft sim` object) and
// NAME-foot-position.svg, NAME-foot-velocity.svg, NAME-body-velocity.svg, NAME-foot-euler.svg.
// Every file appears when all are complete.

#include <ostream>
#include <string>

namespace stoft::reports {

struct KickReportOptions {
  std::string out = "reports/robot-kicks";  // output folder, created when missing
  std::string only;                         // comma-separated experiment names; empty: all
};

// Runs the experiments and writes the files, one progress line per kick on `progress`.
// 0 written (the report says how each kick went); 2 refused, nothing written, *why one line
// naming the option ("--only: ...", "--out: ...").
int write_kick_report(const KickReportOptions& options, std::ostream& progress, std::string* why);

}  // namespace stoft::reports
