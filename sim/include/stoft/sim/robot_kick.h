#pragma once
// The whole robot kicks (scenario `kick`): the PEARL-like biped of sim/biped.h with a size-5
// ball in front of it and a goal `distance` beyond the ball at `angle` from the robot's heading.
// The controller of control/ gets a kick request (ball and aim point) and does the rest: steps
// to the stance its strategy needs, shifts its weight, swings the kicking leg on the plan of the
// kick chain (planners/kick.h) through the ball, lands and stands. The episode scores the shot
// as the floating-foot lab does (sim/foot_kick.h) and measures the robot: whether it fell, the
// impact against the plan, the disturbance and the time to settle.
//
// World frame: x along the robot's initial heading, z up, origin on the ground under the ball's
// nominal centre (as the lab's).
//
// Noise, per seed (std::mt19937_64, sim/random.h): the lab's (the ball's true position differs
// from the one the robot is told by a perception error; restitution, rolling resistance and the
// grass's sliding friction differ from the nominal ball), plus where the ball is placed: within
// +-placement_spread of its nominal spot per horizontal axis, a position the robot is told.
// With the kf estimator the IMU and encoders are noisy (SensorNoise).
//
// Physics at 2 kHz (the ball's impact needs it, see ContactParams), the controller at 1 kHz.

#include <cstdint>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>

#include "stoft/control/biped_controller.h"
#include "stoft/sim/biped.h"
#include "stoft/sim/foot_kick.h"
#include "stoft/sim/locomotion.h"

namespace stoft::sim {

enum class KickApproach {
  stand,  // starts standing at the stance its kick needs (the ball placement moves the ball)
  walk,   // starts walking towards the ball from approach_distance behind that stance
};
std::string_view to_string(KickApproach approach);
std::optional<KickApproach> kick_approach_from_string(std::string_view name);

struct RobotKickConfig {
  // The shot, the ball and its noise, the planner and its options: the lab's fields (the
  // foot-only ones, timestep and settle_time, are not used).
  FootKickConfig kick;
  KickApproach approach = KickApproach::stand;
  control::EstimatorKind estimator = control::EstimatorKind::truth;
  double placement_spread = 0.02;  // m, uniform per horizontal axis
  double approach_distance = 0.8;  // m behind the stance (walk approach)
  double approach_speed = 0.3;     // m/s the robot walks at before the kick takes over
  // The robot starts standing this far from its stance (m, world x y; stand approach): it steps
  // there before the kick, as on the robot, where nobody puts it at the stance.
  Eigen::Vector2d start_offset = Eigen::Vector2d::Zero();
  SensorNoise sensor_noise;        // kf estimator only
  BipedSceneSpec scene;            // timestep is the physics step (2 kHz)
  control::BipedControllerOptions options;  // robot-derived fields are filled from the scene
  // The robot's kick chain over the lab's (`kick`'s chain_options()): swing speed, kick points,
  // foot mass, baseline (control::RobotKickChain, which the runtime plans with too).
  control::RobotKickChain chain;
  // Foot speed at impact the request asks for (m/s; 0: the shot's), as KickRequest::impact_speed:
  // the paper's experiments name their impact speeds.
  double impact_speed = 0.0;
  // The kick style the request asks for (KickRequest::style; none: the strategy's choice).
  std::optional<planners::KickStyle> style;
  double settle_time = 0.5;   // s standing before the request (stand approach)
  double stand_after = 3.0;   // s the robot must stand after the kick (the episode runs them)
  double timeout = 20.0;      // s of simulated time in all
  double fall_height_fraction = 0.6;
  double max_tilt = 0.7853981633974483;
  bool validate(std::string* why) const;
};

struct RobotKickResult {
  FootKickResult shot;  // the lab's fields: strategy, plan, impact, ball, outcome, noise
  KickApproach approach = KickApproach::stand;
  control::EstimatorKind estimator = control::EstimatorKind::truth;
  std::string kick_phase;  // the controller's last kick phase (done, refused, ...)
  std::string refusal;     // why the controller refused the kick (empty otherwise)
  bool fell = false;
  double fall_time = 0.0;
  bool stood_after = false;      // stood (or walked) stand_after seconds after the kick
  double peak_tilt_after = 0.0;  // rad, from the impact on
  double velocity_disturbance = 0.0;  // m/s, largest |v_base - v_base at impact| after it
  double settle_time = 0.0;      // s from the impact until tilt and speed settle (NaN: never)
  double max_heading_change = 0.0;  // rad, largest |yaw - yaw at the start|
  double swing_duration = 0.0;      // s, lift-off to touchdown of the kicking leg
  double single_support = 0.0;      // s
  double planned_swing_time = 0.0;  // s, of the last plan
  double impact_point_error = 0.0;  // m, measured striker centre at first contact vs the plan
  double impact_speed_error = 0.0;  // relative, |measured - planned| / planned
  Eigen::Vector3d planned_impact_point = Eigen::Vector3d::Zero();   // world
  Eigen::Vector3d measured_impact_point = Eigen::Vector3d::Zero();  // world
  int plans = 0;             // the controller's kick plans (first + re-plans)
  int rejected_replans = 0;  // re-plans the controller did not keep (KickReport)
  double max_plan_us = 0.0;  // the slowest of them
  double last_plan_us = 0.0;
  Percentiles mpc_solve_us;
  double realtime_factor = 0.0;
  double sim_time = 0.0;
};

// Called after every control tick in which the MPC was solved: the planner that solved it (its
// mpc().last_qp() is that tick's QP), the simulated time, the kick's phase and the time since
// the foot first touched the ball (NaN before): how `stoft bench mpc` records the kick's QPs.
using KickMpcObserver = std::function<void(const control::SrbMpcPlanner& planner, double time,
                                           control::KickPhase phase, double since_impact)>;

// Runs one episode; a refused config gives shot.outcome = error with the reason in shot.error.
// `log` (optional) gets one CSV row per control tick (what the paper's Fig. 3 plots).
// `compiler` serializes MJCF compilation across threads that share it.
// `observer` (optional) watches every physics step, as in the lab (rendering): the sample's
// foot is the striker's centre, its time is the time since the start.
RobotKickResult run_robot_kick(const RobotKickConfig& config, MjcfCompiler& compiler,
                               std::ostream* log = nullptr, const KickMpcObserver& on_mpc_solve = {},
                               EpisodeObserver* observer = nullptr);

}  // namespace stoft::sim
