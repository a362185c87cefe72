#include "robot_kick_command.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <numbers>
#include <sstream>

#include <CLI/CLI.hpp>

#include "atomic_output.h"
#include "cli_number.h"
#include "problem_io.h"
#include "sim_command.h"
#include "stoft/sim/render.h"

namespace stoft::cli {
namespace {

nlohmann::ordered_json number_or_null(double x) {
  return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json vector_json(const Eigen::Vector3d& v) {
  return nlohmann::ordered_json::array({v.x(), v.y(), v.z()});
}

constexpr double kDegree = std::numbers::pi / 180.0;

}  // namespace

nlohmann::ordered_json robot_episode_json(double angle_deg, const sim::RobotKickResult& r) {
  nlohmann::ordered_json j;
  j["scenario"] = "kick";
  j["approach"] = std::string(sim::to_string(r.approach));
  j["estimator"] = std::string(control::to_string(r.estimator));
  const nlohmann::ordered_json shot = episode_json(angle_deg, r.shot);
  for (auto it = shot.begin(); it != shot.end(); ++it) j[it.key()] = it.value();
  j["kick_phase"] = r.kick_phase;
  j["refusal"] = r.refusal;
  j["fell"] = r.fell;
  j["fall_time"] = r.fell ? nlohmann::ordered_json(r.fall_time) : nlohmann::ordered_json(nullptr);
  j["stood_after"] = r.stood_after;
  j["peak_tilt_after_deg"] = r.peak_tilt_after / kDegree;
  j["velocity_disturbance"] = r.velocity_disturbance;
  j["settle_time"] = number_or_null(r.settle_time);
  j["max_heading_change_deg"] = r.max_heading_change / kDegree;
  j["swing_duration"] = r.swing_duration;
  j["single_support"] = r.single_support;
  j["planned_swing_time"] = r.planned_swing_time;
  j["planned_impact_point"] = vector_json(r.planned_impact_point);
  j["measured_impact_point"] = vector_json(r.measured_impact_point);
  j["impact_point_error"] = number_or_null(r.impact_point_error);
  j["impact_speed_error"] = number_or_null(r.impact_speed_error);
  j["plans"] = r.plans;
  j["rejected_replans"] = r.rejected_replans;
  j["plan_us"] = {{"max", r.max_plan_us}, {"last", r.last_plan_us}};
  j["mpc_solve_us"] = {{"median", r.mpc_solve_us.median},
                       {"p99", r.mpc_solve_us.p99},
                       {"max", r.mpc_solve_us.max},
                       {"solves", r.mpc_solve_us.count}};
  j["realtime_factor"] = r.realtime_factor;
  return j;
}

const std::vector<std::string>& robot_episode_csv_columns() {
  static const std::vector<std::string> columns = [] {
    std::vector<std::string> c = episode_csv_columns();
    for (const char* name : {"approach", "estimator", "kick_phase", "fell", "stood_after",
                             "peak_tilt_after_deg", "velocity_disturbance", "settle_time",
                             "max_heading_change_deg", "single_support", "planned_swing_time",
                             "impact_point_error", "impact_speed_error", "plans"}) {
      c.push_back(name);
    }
    return c;
  }();
  return columns;
}

std::string robot_episode_csv_row(double angle_deg, const sim::RobotKickResult& r) {
  auto num = [](double x) { return std::isfinite(x) ? format_number(x) : std::string(); };
  std::string row = episode_csv_row(angle_deg, r.shot);
  const std::string fields[] = {
      std::string(sim::to_string(r.approach)),
      std::string(control::to_string(r.estimator)),
      r.kick_phase,
      r.fell ? "1" : "0",
      r.stood_after ? "1" : "0",
      num(r.peak_tilt_after / kDegree),
      num(r.velocity_disturbance),
      num(r.settle_time),
      num(r.max_heading_change / kDegree),
      num(r.single_support),
      num(r.planned_swing_time),
      num(r.impact_point_error),
      num(r.impact_speed_error),
      std::to_string(r.plans),
  };
  for (const auto& f : fields) row += "," + f;
  return row;
}

}  // namespace stoft::cli

// `stoft sim --scenario kick`.

namespace stoft::cli {
namespace {

int refuse_flag(const std::string& field, const std::string& reason) {
  std::string line = field + ": " + reason;
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  std::cerr << "stoft: " << line << '\n';
  return 2;
}

}  // namespace

int SimCommand::run_robot_kick() const {
  for (const char* flag : {"--vx", "--vy", "--yaw-rate", "--duration", "--push", "--qp",
                           "--swing", "--gait", "--swing-height"}) {
    if (command_->count(flag) > 0) return refuse_flag(flag, "not for --scenario kick");
  }
  if (command_->count("--angle") == 0) return refuse_flag("--angle", "required for kick");
  sim::RobotKickConfig config;
  double angle_deg = 0.0;
  if (!parse_finite(angle_, &angle_deg) || std::abs(angle_deg) > 90.0) {
    return refuse_flag("--angle", "expected degrees in [-90, 90], got '" + angle_ + "'");
  }
  config.kick.angle = angle_deg * kDegree;
  if (command_->count("--distance") > 0 &&
      (!parse_finite(distance_, &config.kick.distance) || config.kick.distance <= 0.0 ||
       config.kick.distance > 50.0)) {
    return refuse_flag("--distance", "expected a number of metres in (0, 50], got '" + distance_ + "'");
  }
  if (command_->count("--planner") > 0) {
    const auto planner = planners::kick_planner_from_string(planner_);
    if (!planner) return refuse_flag("--planner", "expected stoft or baseline, got '" + planner_ + "'");
    config.kick.planner = *planner;
  }
  if (command_->count("--approach") > 0) {
    const auto approach = sim::kick_approach_from_string(approach_);
    if (!approach) return refuse_flag("--approach", "expected stand or walk, got '" + approach_ + "'");
    config.approach = *approach;
  }
  if (command_->count("--estimator") > 0) {
    const auto kind = control::estimator_from_string(estimator_);
    if (!kind) return refuse_flag("--estimator", "expected truth or kf, got '" + estimator_ + "'");
    config.estimator = *kind;
  }
  if (command_->count("--impact-speed") > 0 &&
      (!parse_finite(impact_speed_, &config.impact_speed) || config.impact_speed <= 0.0)) {
    return refuse_flag("--impact-speed", "expected a speed > 0 m/s, got '" + impact_speed_ + "'");
  }
  if (command_->count("--style") > 0) {
    if (style_ == "toe") {
      config.style = planners::KickStyle::toe;
    } else if (style_ == "inside") {
      config.style = planners::KickStyle::inside;
    } else {
      return refuse_flag("--style", "expected toe or inside, got '" + style_ + "'");
    }
  }
  if (command_->count("--ball-ahead") > 0 &&
      (!parse_finite(ball_ahead_, &config.ball_ahead) || config.ball_ahead < 0.2 || config.ball_ahead > 1.0)) {
    return refuse_flag("--ball-ahead", "expected metres in [0.2, 1], got '" + ball_ahead_ + "'");
  }
  if (command_->count("--a-max") > 0 &&
      (!parse_finite(a_max_, &config.a_max) || config.a_max <= 0.0 || config.a_max > 100.0)) {
    return refuse_flag("--a-max", "expected m/s^2 in (0, 100], got '" + a_max_ + "'");
  }
  if (command_->count("--rho") > 0 &&
      (!parse_finite(rho_, &config.rho) || config.rho <= 0.0 || config.rho > 1e8)) {
    return refuse_flag("--rho", "expected a time weight in (0, 1e8], got '" + rho_ + "'");
  }
  if (command_->count("--seed") > 0 && !parse_seed(seed_, &config.kick.seed)) {
    return refuse_flag("--seed", "expected a non-negative integer, got '" + seed_ + "'");
  }
  if (command_->count("--perception") > 0) {
    const auto perception = sim::perception_from_string(perception_);
    if (!perception) return refuse_flag("--perception", "expected truth or camera, got '" + perception_ + "'");
    config.kick.perception.mode = *perception;
  }
  const bool want_log = command_->count("--log") > 0;
  const bool want_render = command_->count("--render") > 0;
  bool video = false;
  if (const int refused = check_render(&video)) return refused;
  std::string why;
  if (want_log && !can_create(log_, &why)) return refuse_flag("--log", why);
  std::ostringstream log;
  log.precision(9);
  AtomicFiles outputs;  // the log and the render appear together, after the run, or not at all
  sim::EpisodeRecorder recorder(
      video ? sim::EpisodeRecorder::Mode::video : sim::EpisodeRecorder::Mode::first_contact,
      want_render ? outputs.reserve(render_) : render_);
  sim::MjcfCompiler compiler;
  const sim::RobotKickResult r = sim::run_robot_kick(config, compiler, want_log ? &log : nullptr, {},
                                                     want_render ? &recorder : nullptr);
  if (r.shot.outcome == sim::Outcome::error) return refuse_flag("sim", r.shot.error);
  if (want_log && !outputs.stage(log_, log.str(), &why)) return refuse_flag("--log", why);
  if (want_render && !recorder.ok(&why)) return refuse_flag("--render", why);
  if (!outputs.commit(&why)) return refuse_flag(want_log ? "--log" : "--render", why);
  std::cout << robot_episode_json(angle_deg, r).dump(2) << '\n';
  return r.shot.outcome == sim::Outcome::not_kicked ? 1 : 0;
}

}  // namespace stoft::cli
