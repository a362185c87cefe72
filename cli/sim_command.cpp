#include "sim_command.h"

#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <numbers>
#include <optional>
#include <sstream>

#include <CLI/CLI.hpp>

#include "stoft/reports/atomic_output.h"
#include "stoft/reports/config_record.h"
#include "stoft/reports/number_text.h"
#include "command_support.h"
#include "config_command.h"
#include "hil_command.h"
#include "stoft/reports/episode_records.h"
#include "stoft/reports/problem_io.h"
#include "stoft/config/tables.h"
#include "stoft/sim/locomotion.h"
#include "stoft/sim/render.h"

namespace stoft::cli {

// The libraries this command calls (stoft/reports/...).
using namespace stoft::reports;
namespace {

constexpr int kExitRefused = 1;
constexpr int kExitBadInput = 2;
constexpr double kDegree = std::numbers::pi / 180.0;

nlohmann::ordered_json number_or_null(double x) {
  return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr);
}

// A per-step log of the episode (world frame, SI units).
struct StepLog {
  std::ostringstream text;
  StepLog() {
    text << "t,foot_x,foot_y,foot_z,foot_vx,foot_vy,foot_vz,ball_x,ball_y,ball_z,ball_vx,"
            "ball_vy,ball_vz,foot_contact\n";
  }
  void add(const sim::EpisodeSample& s) {
    text << format_number(s.t);
    for (const Eigen::Vector3d* v : {&s.foot, &s.foot_velocity, &s.ball, &s.ball_velocity}) {
      for (int i = 0; i < 3; ++i) text << ',' << format_number((*v)[i]);
    }
    text << ',' << (s.foot_contact ? 1 : 0) << '\n';
  }
};

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// `stoft sim --scenario stand|walk`'s JSON: the run's figures and the settings it ran with.
nlohmann::ordered_json locomotion_json(const sim::LocomotionResult& r, const sim::LocomotionConfig& config) {
  const control::ControllerOptions& c = config.options.controller;
  nlohmann::ordered_json j;
  j["scenario"] = std::string(sim::to_string(r.scenario));
  j["duration"] = r.duration;
  j["fell"] = r.fell;
  j["fall_time"] = r.fell ? nlohmann::ordered_json(r.fall_time) : nlohmann::ordered_json(nullptr);
  j["command"] = {{"vx", r.commanded_vx}, {"vy", r.commanded_vy}, {"yaw_rate", r.commanded_yaw_rate}};
  j["mean_vx"] = number_or_null(r.mean_vx);
  j["mean_vy"] = number_or_null(r.mean_vy);
  j["mean_yaw_rate"] = number_or_null(r.mean_yaw_rate);
  j["mpc_solve_us"] = {{"median", r.mpc_solve_us.median},
                       {"p99", r.mpc_solve_us.p99},
                       {"max", r.mpc_solve_us.max},
                       {"solves", r.mpc_solve_us.count}};
  j["realtime_factor"] = r.realtime_factor;
  j["gait"] = {{"swing_time", r.swing_time},
               {"stance_time", r.stance_time},
               {"double_support_time", r.double_support_time},
               {"steps", r.steps}};
  j["pushes"] = r.pushes;
  if (r.pushes > 0) {
    j["push_response"] = {{"peak_tilt_deg", r.push_peak_tilt / kDegree},
                          {"mean_recovery_time", number_or_null(r.push_recovery_mean)},
                          {"max_recovery_time", number_or_null(r.push_recovery_max)},
                          {"peak_velocity_error", r.push_peak_velocity_error}};
  }
  j["max_tilt_deg"] = r.max_tilt / kDegree;
  j["mpc_rate_hz"] = 1.0 / (c.control_dt * c.mpc_every);
  j["estimator"] = std::string(control::to_string(c.estimator.kind));
  if (c.estimator.kind == control::EstimatorKind::kf) j["max_position_estimate_error"] = r.max_estimate_error;
  j["qp"] = config.options.mpc.qp.backend;
  j["swing"] = std::string(control::to_string(c.swing_planner));
  j["seed"] = config.seed;
  j["torque_clipped_ticks"] = r.torque_clipped_ticks;
  j["mpc_failures"] = r.mpc_failures;
  j["warnings"] = r.warnings;
  return j;
}

}  // namespace

const std::vector<std::string>& scenario_names() {
  static const std::vector<std::string> names = {"foot-kick", "kick"};
  return names;
}

SimCommand::SimCommand(CLI::App& app) {
  command_ = app.add_subcommand(
      "sim",
      "Simulate one episode in MuJoCo and print it as one JSON object. foot-kick: the "
      "floating-foot kick lab (a ball, a 0.9 x 0.6 x 0.6 m goal at --distance from the ball "
      "and --angle from the robot's heading, the kicking foot driven along the plan in a "
      "fixed hip frame). stand, walk: the PEARL-like biped under the controller (SRB MPC, "
      "gait state machine, swing planner), standing or walking at the commanded velocity. "
      "kick: the whole biped kicks the ball towards the goal (stepping to its stance, weight "
      "shift, the kicking leg's planned swing, balance by the MPC) and stands after. "
      "Exit code 0 the episode ran, 1 the plan was refused (JSON still printed), 2 bad input.");
  command_->add_option("--scenario", scenario_,
                       "Scenario: foot-kick, kick, stand, walk or hil (the emulated robot for stoft-runtime)")
      ->required();
  command_->add_option("--angle", angle_,
                       "foot-kick (required): goal direction from the robot's heading in "
                       "DEGREES, positive to the left, in [-90, 90]");
  command_->add_option("--vx", vx_, "walk: forward velocity command, heading frame (m/s)");
  command_->add_option("--vy", vy_, "walk: leftward velocity command (m/s)");
  command_->add_option("--yaw-rate", yaw_rate_, "walk: turning rate command (rad/s)");
  command_->add_option("--duration", duration_, "stand, walk: simulated seconds (default 10)");
  command_->add_option("--push", push_,
                       "stand, walk: FORCE,DURATION,PERIOD torso pushes (N, s, s), the "
                       "direction turning by 45 degrees each push");
  command_->add_option("--estimator", estimator_,
                       "stand, walk: truth (default: the simulator's state) or kf (IMU + "
                       "encoders through the Kalman filter)");
  command_->add_option("--qp", qp_, "stand, walk: MPC QP backend, inhouse (default), inhouse_dense or ipopt");
  command_->add_option("--mpc-rate", mpc_rate_,
                       "stand, walk: MPC solves per second (Hz; a divisor of the 1 kHz control "
                       "rate, default 100; it also runs at every contact change)");
  command_->add_option("--swing", swing_, "walk: swing planner, stoft (default) or bezier");
  command_->add_option("--gait", gait_,
                       "walk: SWING,STANCE,HOLD thresholds of the gait state machine (s; "
                       "default 0.3,0.3,0.05)");
  command_->add_option("--swing-height", swing_height_, "walk: swing apex height (m; default 0.08)");
  command_->add_option("--distance", distance_, "Ball to goal centre (m; default 3)");
  command_->add_option("--planner", planner_, "stoft (default) or baseline");
  command_->add_option("--seed", seed_, "Noise seed (default 1)");
  command_->add_option("--impact-speed", impact_speed_,
                       "kick: the foot's speed at impact (m/s) instead of the one the shot asks for");
  command_->add_option("--style", style_, "kick: toe or inside instead of the strategy's choice");
  command_->add_option("--ball-ahead", ball_ahead_,
                       "kick, toe kicks: the ball's centre this far ahead of the kicking hip "
                       "(m; default 0.38)");
  command_->add_option("--a-max", a_max_, "kick: the swing's acceleration limit (m/s^2; default 15)");
  command_->add_option("--rho", rho_, "kick: the swing's time weight rho (default 5e4)");
  command_->add_option("--approach", approach_,
                       "kick: stand (default: starts standing at its stance) or walk (starts "
                       "walking towards the ball from 0.8 m behind)");
  command_->add_option("--log", log_, "Write every simulation step to this CSV file");
  command_->add_option("--perception", perception_,
                       "foot-kick, kick: truth (default: the planner is given the nominal ball "
                       "and goal) or camera (planned from the head camera's detected ball and goal)");
  command_->add_option("--render", render_,
                       "Render headless (EGL): FILE.png (the frame of the first foot-ball "
                       "contact) or FILE.mp4 (the episode at 30 fps; needs ffmpeg)");
  // hil: the emulated robot for stoft-runtime (cli/hil_command.h).
  command_->add_option("--transport", hil_.transport, "hil: udp (the only one here)");
  command_->add_option("--faults", hil_.faults,
                       "hil: e.g. loss=0.05,delay_ms=2,jitter_ms=1,malformed=0.01,"
                       "silent=right_knee@5,busoff@8 (times in s after the physics start)");
  command_->add_option("--config", hil_.config,
                       "A configuration file: foot-kick, kick: keys of `stoft config schema`; "
                       "stand, walk: of `stoft config schema --command sim-locomotion` (the flags "
                       "override it; an episode's printed JSON reruns it); hil: the robot's YAML "
                       "(default runtime/config/pearl.yaml)");
  command_->add_option("--set", sets_,
                       "KEY=VALUE over the configuration (repeatable; the flags override it); "
                       "hil: over the robot's YAML (`stoft config schema --command runtime`)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  command_->add_option("--measure", hil_.measure, "hil: FROM,TO window of the mean velocities (s)");
}

bool SimCommand::parsed() const { return command_->parsed(); }

bool SimCommand::configured() const {
  return command_->count("--config") > 0 || command_->count("--set") > 0;
}

template <class T>
bool SimCommand::load_tree(const config::Table<T>& table, T* config, int* code, const std::string& tree) const {
  std::string why;
  ConfigFlags flags = config_flags();
  flags.tree = tree;
  if (load_config(flags, table, config, &why)) return true;
  std::cerr << "stoft: " << why << '\n';
  *code = kExitBadInput;
  return false;
}

ConfigFlags SimCommand::config_flags() const {
  ConfigFlags flags;
  flags.file = hil_.config;
  flags.sets = sets_;
  flags.file_option = command_->get_option("--config");
  flags.set_option = command_->get_option("--set");
  return flags;
}

bool SimCommand::run_config(config::RunConfig* config, int* code) const {
  return load_tree(config::run_schema(), config, code);
}

int SimCommand::run() const {
  if (scenario_ == "hil") {
    for (const char* flag : {"--angle", "--distance", "--planner", "--render", "--vx", "--vy", "--yaw-rate",
                             "--push", "--estimator", "--qp", "--swing", "--gait", "--swing-height", "--log",
                             "--approach", "--impact-speed", "--style", "--ball-ahead", "--a-max", "--rho"}) {
      if (command_->count(flag) > 0) return refuse_field(flag, "not for --scenario hil");
    }
    HilArgs args = hil_;
    args.sets = sets_;
    args.duration = duration_;
    args.seed = seed_;
    return run_hil_scenario(args);
  }
  for (const char* flag : {"--transport", "--faults", "--measure"}) {
    if (command_->count(flag) > 0) return refuse_field(flag, "only for --scenario hil");
  }
  if (sim::locomotion_scenario_from_string(scenario_)) return run_locomotion();
  if (scenario_ == "kick") return run_robot_kick();
  for (const char* flag : {"--approach", "--impact-speed", "--style", "--ball-ahead", "--a-max", "--rho"}) {
    if (command_->count(flag) > 0) return refuse_field(flag, "only for --scenario kick");
  }
  const auto& scenarios = scenario_names();
  if (std::find(scenarios.begin(), scenarios.end(), scenario_) == scenarios.end()) {
    std::string list;
    for (const auto& s : scenarios) list += (list.empty() ? "" : ", ") + s;
    return refuse_field("--scenario",
                  "unknown scenario '" + scenario_ + "' (valid: " + list + ", stand, walk, hil)");
  }
  for (const char* flag : {"--vx", "--vy", "--yaw-rate", "--duration", "--push", "--estimator",
                           "--qp", "--mpc-rate", "--swing", "--gait", "--swing-height"}) {
    if (command_->count(flag) > 0) return refuse_field(flag, "only for --scenario stand or walk");
  }
  if (command_->count("--angle") == 0 && !configured()) return refuse_field("--angle", "required for foot-kick");
  config::RunConfig tree;
  if (int code = 0; configured() && !run_config(&tree, &code)) return code;
  sim::FootKickConfig config = tree.robot.kick;
  double angle_deg = config::run_schema().find("angle")->get(tree).get<double>();
  if (const int code = apply_shot_flags(&config, &angle_deg)) return code;
  std::string why;
  const bool want_log = command_->count("--log") > 0;
  if (want_log && !can_create(log_, &why)) return refuse_field("--log", why);
  const bool want_render = command_->count("--render") > 0;
  bool video = false;
  if (const int refused = check_render(&video)) return refused;

  // Logging and rendering ride along the episode as one observer.
  struct Watchers : sim::EpisodeObserver {
    StepLog* log = nullptr;
    sim::EpisodeRecorder* recorder = nullptr;
    void step(const mjModel& m, const mjData& d, const sim::EpisodeSample& s) override {
      if (log) log->add(s);
      if (recorder) recorder->step(m, d, s);
    }
    void finish(const mjModel& m, const mjData& d) override {
      if (recorder) recorder->finish(m, d);
    }
  };
  config.textured = want_render;
  StepLog log;
  AtomicFiles outputs;  // the log and the render appear together, after the run, or not at all
  sim::EpisodeRecorder recorder(
      video ? sim::EpisodeRecorder::Mode::video : sim::EpisodeRecorder::Mode::first_contact,
      want_render ? outputs.reserve(render_) : render_);
  Watchers watchers;
  if (want_log) watchers.log = &log;
  if (want_render) watchers.recorder = &recorder;

  sim::MjcfCompiler compiler;
  const sim::FootKickResult result =
      sim::run_foot_kick(config, compiler, want_log || want_render ? &watchers : nullptr);
  if (result.outcome == sim::Outcome::error) return refuse_field("sim", result.error);
  if (want_log && !outputs.stage(log_, log.text.str(), &why)) return refuse_field("--log", why);
  if (want_render && result.outcome != sim::Outcome::not_kicked && !recorder.ok(&why)) {
    return refuse_field("--render", why);
  }
  if (!outputs.commit(&why)) return refuse_field(want_log ? "--log" : "--render", why);
  auto out = episode_json(angle_deg, result);
  // The effective configuration, flags applied: what reruns this episode with --config.
  tree.robot.kick = config;
  tree.robot.kick.textured = false;
  tree.scenario = "foot-kick";
  reports::record_config(&out, config::run_schema().to_tree(tree));
  std::cout << out.dump(2) << '\n';
  return result.outcome == sim::Outcome::not_kicked ? kExitRefused : 0;
}

int SimCommand::apply_shot_flags(sim::FootKickConfig* config, double* angle_deg) const {
  if (command_->count("--angle") > 0) {
    if (!parse_finite(angle_, angle_deg)) {
      return refuse_field("--angle", "expected a finite number of degrees, got '" + angle_ + "'");
    }
    if (std::abs(*angle_deg) > 90.0) {
      return refuse_field("--angle", "must be within [-90, 90] degrees, got " + angle_);
    }
    config->angle = *angle_deg * kDegree;
  }
  if (!distance_.empty() || command_->count("--distance") > 0) {
    if (!parse_finite(distance_, &config->distance) || config->distance <= 0.0 ||
        config->distance > 50.0) {
      return refuse_field("--distance", "expected a number of metres in (0, 50], got '" + distance_ + "'");
    }
  }
  if (command_->count("--planner") > 0) {
    const auto planner = planners::kick_planner_from_string(planner_);
    if (!planner) return refuse_field("--planner", "expected stoft or baseline, got '" + planner_ + "'");
    config->planner = *planner;
  }
  if (command_->count("--seed") > 0 && !parse_seed(seed_, &config->seed)) {
    return refuse_field("--seed", "expected a non-negative integer, got '" + seed_ + "'");
  }
  if (command_->count("--perception") > 0) {
    const auto perception = sim::perception_from_string(perception_);
    if (!perception) return refuse_field("--perception", "expected truth or camera, got '" + perception_ + "'");
    config->perception.mode = *perception;
  }
  return 0;
}

int SimCommand::apply_motion_flags(sim::LocomotionConfig* config) const {
  const bool walk = config->scenario == sim::LocomotionScenario::walk;
  struct NumberFlag {
    const char* name;
    const std::string* text;
    double* value;
  };
  for (const NumberFlag& f : {NumberFlag{"--vx", &vx_, &config->vx},
                              NumberFlag{"--vy", &vy_, &config->vy},
                              NumberFlag{"--yaw-rate", &yaw_rate_, &config->yaw_rate}}) {
    if (command_->count(f.name) == 0) continue;
    if (!walk) return refuse_field(f.name, "only for --scenario walk");
    if (!parse_finite(*f.text, f.value)) {
      return refuse_field(f.name, "expected a finite number, got '" + *f.text + "'");
    }
  }
  if (command_->count("--duration") > 0 &&
      (!parse_finite(duration_, &config->duration) || config->duration <= 0.0 ||
       config->duration > 3600.0)) {
    return refuse_field("--duration", "expected seconds in (0, 3600], got '" + duration_ + "'");
  }
  if (command_->count("--seed") > 0 && !parse_seed(seed_, &config->seed)) {
    return refuse_field("--seed", "expected a non-negative integer, got '" + seed_ + "'");
  }
  if (command_->count("--push") > 0) {
    Eigen::Vector3d p;
    if (!parse_vector3(push_, &p)) {
      return refuse_field("--push", "expected FORCE,DURATION,PERIOD (three numbers), got '" + push_ + "'");
    }
    config->push.force = p.x();
    config->push.duration = p.y();
    config->push.period = p.z();
    std::string why;
    if (!config->push.validate(&why)) return refuse_field("--push", why);
  }
  return 0;
}

int SimCommand::check_render(bool* video) const {
  *video = false;
  if (command_->count("--render") == 0) return 0;
  *video = ends_with(render_, ".mp4");
  if (!*video && !ends_with(render_, ".png")) {
    return refuse_field("--render", "expected a FILE.png or FILE.mp4, got '" + render_ + "'");
  }
  if (*video && !sim::ffmpeg_available()) {
    return refuse_field("--render", "writing .mp4 needs ffmpeg on PATH (Debian: apt-get install "
                              "ffmpeg); a .png snapshot works without it");
  }
  std::string why;
  if (!can_create(render_, &why)) return refuse_field("--render", why);
  return 0;
}

int SimCommand::apply_controller_flags(sim::LocomotionConfig* config) const {
  control::ControllerOptions& c = config->options.controller;
  if (command_->count("--estimator") > 0) {
    const auto kind = control::estimator_from_string(estimator_);
    if (!kind) return refuse_field("--estimator", "expected truth or kf, got '" + estimator_ + "'");
    c.estimator.kind = *kind;
  }
  if (command_->count("--qp") > 0) {
    const auto names = solvers::qp_backend_names();
    if (std::find(names.begin(), names.end(), qp_) == names.end()) {
      return refuse_field("--qp", "expected inhouse, inhouse_dense or ipopt, got '" + qp_ + "'");
    }
    config->options.mpc.qp.backend = qp_;
  }
  if (command_->count("--mpc-rate") > 0) {
    const int ticks_per_second = static_cast<int>(std::lround(1.0 / c.control_dt));
    double hz = 0.0;
    const bool number = parse_finite(mpc_rate_, &hz);
    const long every = number && hz > 0.0 ? std::lround(ticks_per_second / hz) : 0;
    if (!number || every < 1 || every > 100 || std::abs(every * hz - ticks_per_second) > 1e-6 * hz) {
      return refuse_field("--mpc-rate", "expected a divisor of " + std::to_string(ticks_per_second) +
                                      " Hz between " + std::to_string(ticks_per_second / 100) +
                                      " and " + std::to_string(ticks_per_second) + ", got '" +
                                      mpc_rate_ + "'");
    }
    c.mpc_every = static_cast<int>(every);
  }
  if (command_->count("--swing") > 0) {
    const auto planner = control::swing_planner_from_string(swing_);
    if (!planner) return refuse_field("--swing", "expected stoft or bezier, got '" + swing_ + "'");
    c.swing_planner = *planner;
  }
  if (command_->count("--gait") > 0) {
    Eigen::Vector3d g;
    if (!parse_vector3(gait_, &g)) {
      return refuse_field("--gait", "expected SWING,STANCE,HOLD (three numbers), got '" + gait_ + "'");
    }
    c.gait.swing_duration = g.x();
    c.gait.stance_duration = g.y();
    c.gait.stance_hold_duration = g.z();
    std::string why;
    if (!c.gait.validate(&why)) return refuse_field("--gait", why);
  }
  if (command_->count("--swing-height") > 0) {
    if (!parse_finite(swing_height_, &c.swing_height) || c.swing_height < 0.0 ||
        c.swing_height > 0.4) {
      return refuse_field("--swing-height", "expected metres in [0, 0.4], got '" + swing_height_ + "'");
    }
  }
  return 0;
}

int SimCommand::run_locomotion() const {
  for (const char* flag : {"--angle", "--distance", "--planner", "--render", "--approach",
                           "--impact-speed", "--style", "--ball-ahead", "--a-max", "--rho",
                           "--perception"}) {
    if (command_->count(flag) > 0) return refuse_field(flag, "only for --scenario foot-kick or kick");
  }
  // The tree of config/tables.h's locomotion_table(); --scenario alone says stand or walk.
  sim::LocomotionConfig config;
  if (int code = 0; configured() && !load_tree(config::locomotion_table(), &config, &code, "sim-locomotion")) {
    return code;
  }
  config.scenario = *sim::locomotion_scenario_from_string(scenario_);
  if (const int code = apply_motion_flags(&config)) return code;
  if (const int code = apply_controller_flags(&config)) return code;
  if (config.scenario == sim::LocomotionScenario::stand) {
    for (const auto& [key, value] : {std::pair{"command.vx", config.vx}, std::pair{"command.vy", config.vy},
                                     std::pair{"command.yaw_rate", config.yaw_rate}}) {
      if (value != 0.0) return refuse_field(key, "only for --scenario walk (stand holds a zero command)");
    }
  }
  std::string why;
  const bool want_log = command_->count("--log") > 0;
  if (want_log && !can_create(log_, &why)) return refuse_field("--log", why);
  AtomicFiles outputs;
  std::ostream* log = want_log ? outputs.open(log_, &why) : nullptr;
  if (want_log && log == nullptr) return refuse_field("--log", why);
  if (log != nullptr) log->precision(9);
  const auto result = sim::run_locomotion(config, log, &why);
  if (!result) return refuse_field("sim", why);
  if (!outputs.commit(&why)) return refuse_field("--log", why);
  auto out = locomotion_json(*result, config);
  // The effective configuration, flags applied: `--scenario S --config` on this output reruns it.
  reports::record_config(&out, config::locomotion_table().to_tree(config));
  std::cout << out.dump(2) << '\n';
  return 0;
}

}  // namespace stoft::cli
