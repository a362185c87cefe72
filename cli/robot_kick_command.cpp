#include "stoft/reports/episode_records.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <numbers>
#include <sstream>

#include <CLI/CLI.hpp>

#include "command_support.h"
#include "stoft/reports/atomic_output.h"
#include "stoft/reports/config_record.h"
#include "stoft/reports/number_text.h"
#include "stoft/reports/problem_io.h"
#include "sim_command.h"
#include "stoft/sim/render.h"
// `stoft sim --scenario kick`.

namespace stoft::cli {

// The libraries this command calls (stoft/reports/...).
using namespace stoft::reports;
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

}  // namespace

int SimCommand::run_robot_kick() const {
  for (const char* flag : {"--vx", "--vy", "--yaw-rate", "--duration", "--push", "--qp",
                           "--swing", "--gait", "--swing-height"}) {
    if (command_->count(flag) > 0) return refuse_field(flag, "not for --scenario kick");
  }
  if (command_->count("--angle") == 0 && !configured()) return refuse_field("--angle", "required for kick");
  config::RunConfig tree;
  if (int code = 0; configured() && !run_config(&tree, &code)) return code;
  sim::RobotKickConfig config = tree.robot;
  double angle_deg = config::run_schema().find("angle")->get(tree).get<double>();
  if (command_->count("--angle") > 0) {
    if (!parse_finite(angle_, &angle_deg) || std::abs(angle_deg) > 90.0) {
      return refuse_field("--angle", "expected degrees in [-90, 90], got '" + angle_ + "'");
    }
    config.kick.angle = angle_deg * kDegree;
  }
  if (command_->count("--distance") > 0 &&
      (!parse_finite(distance_, &config.kick.distance) || config.kick.distance <= 0.0 ||
       config.kick.distance > 50.0)) {
    return refuse_field("--distance", "expected a number of metres in (0, 50], got '" + distance_ + "'");
  }
  if (command_->count("--planner") > 0) {
    const auto planner = planners::kick_planner_from_string(planner_);
    if (!planner) return refuse_field("--planner", "expected stoft or baseline, got '" + planner_ + "'");
    config.kick.planner = *planner;
  }
  if (command_->count("--approach") > 0) {
    const auto approach = sim::kick_approach_from_string(approach_);
    if (!approach) return refuse_field("--approach", "expected stand or walk, got '" + approach_ + "'");
    config.approach = *approach;
  }
  if (command_->count("--estimator") > 0) {
    const auto kind = control::estimator_from_string(estimator_);
    if (!kind) return refuse_field("--estimator", "expected truth or kf, got '" + estimator_ + "'");
    config.estimator = *kind;
  }
  if (command_->count("--impact-speed") > 0 &&
      (!parse_finite(impact_speed_, &config.impact_speed) || config.impact_speed <= 0.0)) {
    return refuse_field("--impact-speed", "expected a speed > 0 m/s, got '" + impact_speed_ + "'");
  }
  if (command_->count("--style") > 0) {
    if (style_ == "toe") {
      config.style = planners::KickStyle::toe;
    } else if (style_ == "inside") {
      config.style = planners::KickStyle::inside;
    } else {
      return refuse_field("--style", "expected toe or inside, got '" + style_ + "'");
    }
  }
  if (command_->count("--ball-ahead") > 0 &&
      (!parse_finite(ball_ahead_, &config.chain.ball_ahead) || config.chain.ball_ahead < 0.2 || config.chain.ball_ahead > 1.0)) {
    return refuse_field("--ball-ahead", "expected metres in [0.2, 1], got '" + ball_ahead_ + "'");
  }
  if (command_->count("--a-max") > 0 &&
      (!parse_finite(a_max_, &config.chain.a_max) || config.chain.a_max <= 0.0 || config.chain.a_max > 100.0)) {
    return refuse_field("--a-max", "expected m/s^2 in (0, 100], got '" + a_max_ + "'");
  }
  if (command_->count("--rho") > 0 &&
      (!parse_finite(rho_, &config.chain.rho) || config.chain.rho <= 0.0 || config.chain.rho > 1e8)) {
    return refuse_field("--rho", "expected a time weight in (0, 1e8], got '" + rho_ + "'");
  }
  if (command_->count("--seed") > 0 && !parse_seed(seed_, &config.kick.seed)) {
    return refuse_field("--seed", "expected a non-negative integer, got '" + seed_ + "'");
  }
  if (command_->count("--perception") > 0) {
    const auto perception = sim::perception_from_string(perception_);
    if (!perception) return refuse_field("--perception", "expected truth or camera, got '" + perception_ + "'");
    config.kick.perception.mode = *perception;
  }
  const bool want_log = command_->count("--log") > 0;
  const bool want_render = command_->count("--render") > 0;
  bool video = false;
  if (const int refused = check_render(&video)) return refused;
  std::string why;
  if (want_log && !can_create(log_, &why)) return refuse_field("--log", why);
  std::ostringstream log;
  log.precision(9);
  AtomicFiles outputs;  // the log and the render appear together, after the run, or not at all
  sim::EpisodeRecorder recorder(
      video ? sim::EpisodeRecorder::Mode::video : sim::EpisodeRecorder::Mode::first_contact,
      want_render ? outputs.reserve(render_) : render_);
  sim::MjcfCompiler compiler;
  const sim::RobotKickResult r = sim::run_robot_kick(config, compiler, want_log ? &log : nullptr, {},
                                                     want_render ? &recorder : nullptr);
  if (r.shot.outcome == sim::Outcome::error) return refuse_field("sim", r.shot.error);
  if (want_log && !outputs.stage(log_, log.str(), &why)) return refuse_field("--log", why);
  if (want_render && !recorder.ok(&why)) return refuse_field("--render", why);
  if (!outputs.commit(&why)) return refuse_field(want_log ? "--log" : "--render", why);
  auto out = robot_episode_json(angle_deg, r);
  // The effective configuration, flags applied: what reruns this episode with --config.
  tree.robot = config;
  tree.scenario = "kick";
  reports::record_config(&out, config::run_schema().to_tree(tree));
  std::cout << out.dump(2) << '\n';
  return r.shot.outcome == sim::Outcome::not_kicked ? 1 : 0;
}

}  // namespace stoft::cli
