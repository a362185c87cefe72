#pragma once
// The files of a grid sweep (`stoft sweep --grid KEY=... [--grid ...] --out DIR`, and `stoft
// merge` of its shards):
//   trials.csv     one row per episode, in episode order: index, cell, one column per swept
//                  key (the angle is the episode's own `angle` column), trial, then the fields
//                  of `stoft sim`'s JSON (the robot's for scenario kick)
//   summary.json   per cell: its values, and per planner the success rate, the impact figures
//                  and the outcomes; the full configuration
//   report.md      success-rate tables per pair of keys (and per key), the figures, outcomes
//                  and the full configuration
//   success-K1-K2.svg, impact-K1-K2.svg   heatmaps over each pair of swept keys
//   success-K.svg                         line plots over each swept key
//   run.json       how the files were made (commands, wall time, jobs) and the configuration
// Every file but run.json is a function of the configuration and the rows alone, so the
// merged shards reproduce the unsharded files byte for byte, and `--config run.json` reruns
// the sweep to the same files.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "stoft/config/grid.h"
#include "stoft/sim/sweep.h"
#include "stoft/reports/sweep_report.h"

namespace stoft::reports {

struct GridTable {
  config::RunConfig config;              // the sweep's configuration (cells' values apart)
  std::vector<config::GridAxis> axes;    // from config.sweep.grid
  std::vector<std::vector<std::string>> rows;  // trials.csv rows (without the header), by index
};

// The trials.csv header of a grid sweep.
std::vector<std::string> grid_columns(const GridTable& table);

// Runs the episodes of `table` (its config and axes set) that `shard` holds (all without one)
// on `jobs` threads into table->rows. False with *why: a cell's configuration refused (the key
// and value named), or an episode the sim could not build.
bool run_grid_sweep(GridTable* table, const std::optional<sim::Shard>& shard, int jobs,
                    const std::function<void(int done, int total)>& progress, std::string* why);

// Writes the files into `dir` (all of them or none).
bool write_grid_sweep(const std::string& dir, const GridTable& table,
                      const std::optional<sim::Shard>& shard, const SweepRun& run, std::string* why);

// The directory holds a grid sweep's summary.json (rather than an angle-only sweep's).
bool is_grid_sweep(const std::string& dir);
// Merges the shards' directories of one grid sweep (configurations equal, every episode once,
// each row's cell, trial, planner and seed the sweep's own).
bool merge_grid_sweeps(const std::vector<std::string>& dirs, GridTable* table, SweepRun* run,
                       std::string* why);

}  // namespace stoft::reports
