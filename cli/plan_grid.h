#pragma once
// `stoft plan --grid KEY=V1,V2,... [--grid ...] --out FILE.csv` and `stoft plan --set KEY=VALUE`:
// grids over (and settings of) a problem's own keys, the dotted keys of a problem file
// (cli/problem_io.h: `rho`, `limits.v_max`, `kick_pos`, `start.p`, `weights.velocity`, ...).
// A number key takes V1,V2,... or START:STOP:STEP; a vector key ';'-separated X,Y,Z vectors; a
// text key (mode, penalty_shape) its words. `other_leg` is not swept (a list of capsules).
// One CSV row per cell (the first axis slowest): the cell's values, the plan's status, the
// durations, cost and solve time (the only column that depends on the machine).

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "stoft/planners/stoft.h"
#include "stoft/solvers/options.h"

namespace stoft::cli {

struct PlanAxis {
  std::string key;
  std::vector<nlohmann::json> values;
};

// Parses "KEY=VALUES" against the problem document `problem` (problem_to_json of the base
// spec): the key must name one of its leaves. *why names the key.
bool parse_plan_axis(const nlohmann::json& problem, const std::string& text, bool single,
                     PlanAxis* axis, std::string* why);

// Sets the dotted key of `problem` to `value`.
void set_problem_key(nlohmann::json* problem, const std::string& key, const nlohmann::json& value);

// Plans every cell of the grid from `base` (refused cells get status invalid_input and the
// reason) into CSV text.
std::string run_plan_grid(const planners::SwingSpec& base, const solvers::Options& options,
                          const std::vector<PlanAxis>& axes);

}  // namespace stoft::cli
