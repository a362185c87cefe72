#pragma once
// The accuracy study (the paper's Fig. accuracy): every (angle, trial, planner) episode of the
// foot-kick lab, each with its own seed, run on a pool of threads. Results do not depend on
// the number of threads: an episode is a pure function of its config and seed, and results
// are returned in the episodes' fixed order. Shards split that order across processes or
// machines (Slurm arrays, GNU parallel) and merge back exactly.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "stoft/sim/foot_kick.h"
#include "stoft/sim/robot_kick.h"

namespace stoft::sim {

struct Shard {
  int index = 1;  // 1..count
  int count = 1;
  bool validate(std::string* why) const;
  // Episode `i` (0-based, in sweep order) belongs to this shard: i mod count == index - 1, so
  // every shard gets every angle and planner in turn (balanced run times).
  bool contains(int episode) const { return episode % count == index - 1; }
};

struct SweepSpec {
  std::vector<double> angles_deg;  // goal angles, degrees
  int trials = 10;                 // episodes per (angle, planner)
  std::vector<KickPlannerKind> planners = {KickPlannerKind::stoft, KickPlannerKind::baseline};
  std::uint64_t seed = 1;
  // Everything but the angle, planner and seed of each episode (distance, noise, physics).
  FootKickConfig base;
  bool validate(std::string* why) const;
};

struct SweepEpisode {
  int index = 0;  // position in the sweep's order: angle-major, then trial, then planner
  int angle_index = 0;
  double angle_deg = 0.0;
  int trial = 0;
  KickPlannerKind planner = KickPlannerKind::stoft;
  std::uint64_t seed = 0;  // derive_seed(spec.seed, {angle_index, trial, planner index})
};

// Every episode of the sweep, in order.
std::vector<SweepEpisode> sweep_episodes(const SweepSpec& spec);
// The episode's full config.
FootKickConfig episode_config(const SweepSpec& spec, const SweepEpisode& episode);

// Runs `episodes` (a whole sweep's, or the ones a Shard contains) on `jobs` threads (>= 1)
// and returns their results in the same order. `progress(done, total)` (optional) is called after each episode, one call at a time.
std::vector<FootKickResult> run_sweep(const SweepSpec& spec, const std::vector<SweepEpisode>& episodes,
                                      int jobs,
                                      const std::function<void(int done, int total)>& progress = {});
// The same sweep on the whole robot (scenario `kick`): each episode is `robot` with its kick
// fields (angle, planner, seed and spec.base's shot settings) from episode_config.
std::vector<RobotKickResult> run_robot_sweep(const SweepSpec& spec, const RobotKickConfig& robot,
                                             const std::vector<SweepEpisode>& episodes, int jobs,
                                             const std::function<void(int done, int total)>& progress = {});

// Runs one episode per config (a grid sweep's, each with its own angle, planner and seed) on
// `jobs` threads; results in the configs' order, whatever the number of threads.
std::vector<FootKickResult> run_foot_kicks(const std::vector<FootKickConfig>& configs, int jobs,
                                           const std::function<void(int done, int total)>& progress = {});
std::vector<RobotKickResult> run_robot_kicks(const std::vector<RobotKickConfig>& configs, int jobs,
                                             const std::function<void(int done, int total)>& progress = {});

}  // namespace stoft::sim
