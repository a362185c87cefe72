#pragma once
// `stoft report kicks`: the paper's kick experiments on the whole robot
// (sim/robot_kick_experiments.h), each run once and written as its log, its episode and the
// figures of the paper's Fig. 3 (foot position and velocity, reference and actual, in the kick
// frame at the kicking hip; the body's velocity; the foot's Euler angles; the hit marked).
//
//   stoft report kicks [--out DIR] [--only NAME[,NAME...]]
//
// Files in DIR (default reports/robot-kicks): report.md; per experiment NAME.csv (the
// `stoft sim --scenario kick --log` columns), NAME.json (its `stoft sim` object) and
// NAME-foot-position.svg, NAME-foot-velocity.svg, NAME-body-velocity.svg, NAME-foot-euler.svg.
// Exit codes: 0 written (the report says how each kick went); 2 bad input (one line naming the
// flag, nothing written). Every file appears when all are complete.

#include <string>

namespace CLI {
class App;
}  // namespace CLI

namespace stoft::cli {

class KickReportCommand {
 public:
  // Adds `kicks` to the `report` subcommand; the object must outlive the parse.
  explicit KickReportCommand(CLI::App& report);
  KickReportCommand(const KickReportCommand&) = delete;
  KickReportCommand& operator=(const KickReportCommand&) = delete;

  bool parsed() const;
  int run() const;

 private:
  CLI::App* command_ = nullptr;
  std::string out_ = "reports/robot-kicks";
  std::string only_;
};

}  // namespace stoft::cli
