#pragma once
// `stoft sim`: one episode of a simulated scenario, printed as one JSON object (its fields:
// stoft/reports/episode_records.h).

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "config_command.h"
#include "hil_command.h"
#include "stoft/config/run_config.h"
#include "stoft/sim/foot_kick.h"
#include "stoft/sim/locomotion.h"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace stoft::cli {

// The scenarios `stoft sim` and `stoft sweep` know.
const std::vector<std::string>& scenario_names();

class SimCommand {
 public:
  // Registers `sim` and its flags on `app`.
  explicit SimCommand(CLI::App& app);
  bool parsed() const;
  // Runs the parsed command: 0 the episode ran, 1 the plan was refused (JSON still printed),
  // 2 bad input (one line on stderr naming the flag, nothing on stdout). stand and walk: 0
  // whether or not the robot fell (the JSON says), 2 bad input.
  int run() const;

 private:
  CLI::App* command_ = nullptr;
  int run_locomotion() const;
  int run_robot_kick() const;  // robot_kick_command.cpp
  // --render: FILE.png, or FILE.mp4 with ffmpeg on PATH, at a creatable path. 0 (and *video)
  // when usable or not given; otherwise the exit code of the refusal it printed.
  int check_render(bool* video) const;
  // The flags over the configuration (foot-kick: --angle, --distance, --planner, --seed; stand
  // and walk: the command, --duration, --seed, --push): 0, or the exit code of the refusal
  // printed.
  int apply_shot_flags(sim::FootKickConfig* config, double* angle_deg) const;
  int apply_motion_flags(sim::LocomotionConfig* config) const;
  // stand and walk: --estimator, --qp, --mpc-rate, --swing, --gait, --swing-height.
  int apply_controller_flags(sim::LocomotionConfig* config) const;
  std::string scenario_, angle_, distance_, planner_, seed_, log_, render_, approach_,
      impact_speed_, style_, ball_ahead_, a_max_, rho_, perception_;
  // stand | walk
  std::string vx_, vy_, yaw_rate_, duration_, push_, estimator_, qp_, swing_, gait_, swing_height_;
  HilArgs hil_;  // hil
  std::string mpc_rate_;
  // --set KEY=VALUE, and --config FILE outside hil (hil's --config is the robot's YAML): the
  // configuration tree of config/run_config.h for foot-kick and kick, config/tables.h's
  // locomotion_table() for stand and walk.
  std::vector<std::string> sets_;
  bool configured() const;
  ConfigFlags config_flags() const;
  // Defaults, --config, --set onto *config; false with the refusal printed (*code its exit code;
  // `tree` names the table's `stoft config schema --command` in an unknown key's hint).
  template <class T>
  bool load_tree(const config::Table<T>& table, T* config, int* code, const std::string& tree = "") const;
  bool run_config(config::RunConfig* config, int* code) const;
};

}  // namespace stoft::cli
