#pragma once
// The files of an accuracy sweep (`stoft sweep --out DIR`, `stoft merge`):
//   trials.csv       one row per episode, in episode order (index, angle_index, trial, then the
//                    fields of `stoft sim`'s JSON without the free-text reasons)
//   summary.json     {"success_rate": {"<planner>": {"<angle>": rate}}, ..., "config": {...}}
//   success-rate.svg success rate per angle, one bar per planner (the paper's accuracy figure)
//   report.md        the table, the impact figures, the noise, the run (command, time)
//   run.json         how the files were made (command lines, wall time): the only file that
//                    differs between a sharded-and-merged sweep and the same sweep run whole;
//                    report.md quotes it in its "Run" section.
// Every file but run.json and report.md's "Run" section is a function of the configuration
// and the rows alone, so merging shards reproduces the unsharded files byte for byte.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "stoft/sim/robot_kick.h"
#include "stoft/sim/sweep.h"

namespace stoft::reports {

struct SweepTable {
  nlohmann::ordered_json config;             // summary.json's "config"
  std::vector<std::vector<std::string>> rows;  // trials.csv rows (without the header), by index
};

struct SweepRun {
  std::vector<std::string> commands;  // one per process that ran episodes
  double wall_time_s = 0.0;           // summed over those processes
  int jobs = 1;                       // threads per process
  // The full effective configuration (config/run_config.h's tree), recorded in run.json so that
  // `--config run.json` reruns the sweep; null to leave it out.
  nlohmann::ordered_json config;
};

// The configuration record of a sweep (what merge checks the shards agree on).
nlohmann::ordered_json sweep_config_json(const sim::SweepSpec& spec, const std::string& scenario);
// The trials.csv columns of a scenario (`kick` adds the robot's: fell, disturbance, ...).
const std::vector<std::string>& trial_columns(const std::string& scenario = "foot-kick");
// One trials.csv row (foot-kick; the robot's for kick).
std::vector<std::string> trial_row(const sim::SweepEpisode& episode, const sim::FootKickResult& result);
std::vector<std::string> trial_row(const sim::SweepEpisode& episode, const sim::RobotKickResult& result);

// Runs `episodes` (of sweep_episodes(spec)) on `jobs` threads and fills *table: its config
// and one row per episode. scenario "foot-kick" runs the floating-foot lab; "kick" the whole
// robot with `robot` (its kick taken from spec.base). `progress(done, total)` as in
// sim::run_sweep. False with *why ("episode N: ...") when an episode could not run.
bool run_sweep_table(const sim::SweepSpec& spec, const std::string& scenario,
                     const sim::RobotKickConfig& robot,
                     const std::vector<sim::SweepEpisode>& episodes, int jobs,
                     const std::function<void(int, int)>& progress, SweepTable* table,
                     std::string* why);

// Writes the five files into `dir` (created if missing). `shard`: the shard these rows are
// (recorded in summary.json); none for a whole or merged sweep.
bool write_sweep(const std::string& dir, const SweepTable& table, const std::optional<sim::Shard>& shard,
                 const SweepRun& run, std::string* why);

// Merges sweep directories (shards of one sweep, each written by write_sweep) into one table:
// the configurations must agree, and the rows must cover every episode exactly once and match
// the sweep's own episode list (index, angle, trial, planner, seed).
bool merge_sweeps(const std::vector<std::string>& dirs, SweepTable* table, SweepRun* run,
                  std::string* why);

}  // namespace stoft::reports
