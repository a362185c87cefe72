#pragma once
// The configuration of `stoft sim` and `stoft sweep`: one tree (config/schema.h) over the
// scenario, the whole robot's episode (which holds the lab's) and the sweep's own settings.
//
//   scenario.name                 foot-kick | kick
//   sweep.trials, sweep.seed, sweep.planners, sweep.grid
//   angle, scenario.*, planner.*, limits.*, solver.*, ball.*, noise.*, contact.*,
//   strategy.*, placement.*, baseline.*, robot.*, controller.*, mpc.*   (config/tables.h)
//
// Precedence, lowest first: the defaults in the structs, --config FILE, --set KEY=VALUE (in
// order, a key once), the command's own flags. A file is a YAML/JSON mapping of these keys,
// nested or dotted; a run.json written by a sweep is one too (its "config" member), so a run
// reruns from its record.
//
// Why a library of its own, above sim/ and below cli/: the tree spans every layer's structs,
// and keeping it out of them leaves planners/control/solvers/model free of JSON and the
// layers unchanged; file parsing (YAML) stays in cli/, which hands this library JSON.

#include <cstdint>
#include <string>
#include <vector>

#include "stoft/config/schema.h"
#include "stoft/sim/robot_kick.h"

namespace stoft::config {

struct SweepSettings {
  int trials = 10;          // episodes per cell and planner
  std::uint64_t seed = 1;   // base seed of every episode's derived seed
  std::vector<std::string> planners = {"stoft", "baseline"};
  // "KEY=V1,V2,..." or "KEY=START:STOP:STEP" per swept key (config/grid.h), in sweep order.
  std::vector<std::string> grid = {"angle=-90:90:10"};
};

struct RunConfig {
  std::string scenario = "foot-kick";  // foot-kick (the floating-foot lab) or kick (the robot)
  SweepSettings sweep;
  // The whole robot's episode; robot.kick is the lab's, which scenario foot-kick runs alone.
  sim::RobotKickConfig robot;
};

// The tree's table (every key, the checks of every struct).
const Table<RunConfig>& run_schema();

// Applies a configuration document (a mapping; or a run.json, whose "config" member is used;
// null for none) and then the --set KEY=VALUE texts (later sources win; a key set twice by
// --set is refused) onto *config, and runs every check. False with the dotted key in *why;
// *config is then unchanged.
bool load(const Json& document, const std::vector<std::string>& sets, RunConfig* config,
          std::string* why);

// The keys a grid may sweep: every key but scenario.name, scenario.planner, scenario.seed and
// sweep.*.
bool sweepable(const std::string& key);

}  // namespace stoft::config
