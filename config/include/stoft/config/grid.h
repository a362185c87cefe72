#pragma once
// Grid sweeps over configuration keys: each axis is one key with its values, the cells are the
// Cartesian product (the first axis varies slowest), and a sweep runs every cell for N trials
// per planner. An episode's seed is derived from the base seed, the cell's value index on every
// axis, the trial and the planner (sim::derive_seed), so it depends on where the episode sits in
// the grid and nothing else: the same for any number of threads or shards.
//
// An angle-only grid (`angle`, the sweep's only axis) gives every episode the seed the
// angle-only sweep of sim/sweep.h gives it (angle index, trial, planner).

#include <cstdint>
#include <string>
#include <vector>

#include "stoft/config/axis.h"
#include "stoft/config/run_config.h"

namespace stoft::config {

// "KEY=VALUES" as parse_axis_values (config/axis.h) reads them; the key must be sweepable().
bool parse_axis(const std::string& text, GridAxis* axis, std::string* why);
// Every axis of settings.grid, in order; a key swept twice is refused.
bool parse_grid(const std::vector<std::string>& grid, std::vector<GridAxis>* axes, std::string* why);

// `base` with cell `index`'s values set, every check run; *why names the key and the value.
bool cell_config(const RunConfig& base, const std::vector<GridAxis>& axes, int index,
                 RunConfig* config, std::string* why);

struct GridEpisode {
  int index = 0;  // cell-major, then trial, then planner
  int cell = 0;
  int trial = 0;
  int planner = 0;  // index into the sweep's planners
  std::uint64_t seed = 0;
};
// Every episode of the sweep, in order. `planner_ids` are the planners' indices in
// planners::kKickPlanners (the seed's last component, as in sim/sweep.h).
std::vector<GridEpisode> grid_episodes(const std::vector<GridAxis>& axes, int trials,
                                       const std::vector<int>& planner_ids, std::uint64_t seed);

}  // namespace stoft::config
