#pragma once
// `stoft plan`'s problem through its schema table (config::problem_table(), which `stoft config
// schema --command plan` lists): the --problem/--config file, --set KEY=VALUE and --grid
// KEY=V1,V2,... [--grid ...] --out FILE.csv all name its dotted keys (`rho`, `limits.v_max`,
// `kick_pos`, `start.p`, `weights.velocity`, ...), typed and range-checked by the table. A number
// key takes V1,V2,... or START:STOP:STEP; a vector key ';'-separated X,Y,Z vectors; a choice
// (mode, penalty_shape) its words; floor_height "none" for no floor. `other_leg` (a list of
// capsules) is read from files only, and a dataset's name/id are bookkeeping.
// One CSV row per cell (the first axis slowest): the cell's values, the plan's status, the
// durations, cost and solve time (the only column that depends on the machine). A cell the
// planner refuses as a whole (SwingSpec::validate) is a row with status invalid_input.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "stoft/config/axis.h"
#include "stoft/planners/stoft.h"
#include "stoft/solvers/options.h"

namespace stoft::cli {

// The problem a document holds (a problem file, or the "problem" of a plan's output) onto
// default_spec(base_mode; else the document's mode; else kick). *why names the dotted key.
bool problem_from_document(const nlohmann::json& document,
                           const std::optional<planners::SwingMode>& base_mode,
                           planners::SwingSpec* spec, std::string* why);

// --set KEY=VALUE texts over *spec (each key once); *why starts "--set KEY: ".
bool apply_problem_sets(const std::vector<std::string>& sets, planners::SwingSpec* spec,
                        std::string* why);

// One --grid "KEY=VALUES" over a problem key; *why starts "--grid KEY: ".
bool parse_plan_axis(const std::string& text, config::GridAxis* axis, std::string* why);

// Plans every cell of the grid from `base` into CSV text.
std::string run_plan_grid(const planners::SwingSpec& base, const solvers::Options& options,
                          const std::vector<config::GridAxis>& axes);

}  // namespace stoft::cli
