#include "stoft/sim/robot_kick.h"

#include <algorithm>
#include <chrono>
#include <functional>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "ball_goal_mjcf.h"
#include "mjcf_text.h"
#include "sensing.h"
#include "stoft/control/so3.h"
#include "stoft/model/leg_dynamics.h"
#include "stoft/sim/random.h"
#include "stoft/sim/robot_perception.h"
#include "stoft/sim/scoring.h"
#include "stoft/model/fail.h"

namespace stoft::sim {
namespace {

using mjcf::num;
using mjcf::vec;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool positive(double x) { return std::isfinite(x) && x > 0.0; }



// The ball, the goal and their contacts, as MJCF for the biped scene (BipedSceneSpec's
// world_extras and contact_extras). `robot_geoms` are the robot's geoms the ball may touch.
void ball_scene(const SceneSpec& s, const std::vector<std::string>& robot_geoms,
                std::string* world, std::string* contacts) {
  *world = mjcf::ball_body(s, "rgba=\"0.95 0.95 0.95 1\"") + mjcf::goal_body(s, false);
  *contacts = mjcf::ball_contacts(s, kBipedGround, robot_geoms);
}

void write_log_header(std::ostream& out) {
  out << "t,kick_phase,left_contact,right_contact,"
         "foot_x,foot_y,foot_z,foot_ref_x,foot_ref_y,foot_ref_z,"
         "foot_vx,foot_vy,foot_vz,foot_ref_vx,foot_ref_vy,foot_ref_vz,"
         "foot_roll,foot_pitch,foot_yaw,base_vx,base_vy,base_vz,base_roll,base_pitch,base_yaw,"
         "ball_x,ball_y,ball_z,ball_contact,impact\n";
}

}  // namespace

std::string_view to_string(KickApproach approach) {
  return approach == KickApproach::stand ? "stand" : "walk";
}

std::optional<KickApproach> kick_approach_from_string(std::string_view name) {
  if (name == "stand") return KickApproach::stand;
  if (name == "walk") return KickApproach::walk;
  return std::nullopt;
}

bool RobotKickConfig::validate(std::string* why) const {
  if (!kick.validate(why)) return false;
  if (!std::isfinite(placement_spread) || placement_spread < 0.0 || placement_spread > 0.1) {
    return fail(why, "placement_spread: must be in [0, 0.1] m");
  }
  if (!start_offset.allFinite() || start_offset.norm() > 1.0) {
    return fail(why, "start_offset: must be finite, at most 1 m");
  }
  if (!std::isfinite(approach_distance) || approach_distance < 0.0 || approach_distance > 5.0) {
    return fail(why, "approach_distance: must be in [0, 5] m");
  }
  if (!positive(approach_speed)) return fail(why, "approach_speed: must be > 0");
  if (!sensor_noise.validate(why) || !scene.validate(why)) return false;
  if (!options.validate(why)) return false;
  const double ratio = options.controller.control_dt / scene.timestep;
  if (std::abs(ratio - std::round(ratio)) > 1e-9 || std::round(ratio) < 1.0) {
    return fail(why, "scene.timestep: must divide the controller's control_dt");
  }
  if (!std::isfinite(impact_speed) || impact_speed < 0.0) {
    return fail(why, "impact_speed: must be finite and >= 0");
  }
  std::string sub;
  if (!chain.validate(&sub)) return fail(why, "chain." + sub);
  if (!std::isfinite(settle_time) || settle_time < 0.0) return fail(why, "settle_time: must be >= 0");
  if (!std::isfinite(stand_after) || stand_after < 0.0) return fail(why, "stand_after: must be >= 0");
  if (!positive(timeout) || timeout > 600.0) return fail(why, "timeout: must be in (0, 600] s");
  return true;
}

namespace {

// The episode's noise, in a fixed order: the lab's (ball offset, restitution, rolling, sliding
// friction), then the stance's placement error, which it returns. The sensors draw from their
// own stream (Sensors).
Eigen::Vector3d draw_noise(const RobotKickConfig& config, FootKickResult* r) {
  const FootKickConfig& kc = config.kick;
  const planners::BallParams& nominal = kc.ball;
  r->restitution = nominal.restitution;
  r->rolling_deceleration = nominal.rolling_deceleration;
  r->sliding_friction = kc.contact.ground_sliding_friction;
  Eigen::Vector3d placement = Eigen::Vector3d::Zero();
  Rng rng(kc.seed);
  if (kc.noise.enabled) {
    const NoiseParams& n = kc.noise;
    r->ball_offset.x() = truncated_normal(rng, 0.0, n.ball_position_sigma, 3.0);
    r->ball_offset.y() = truncated_normal(rng, 0.0, n.ball_position_sigma, 3.0);
    r->restitution = uniform(rng, nominal.restitution - n.restitution_spread,
                             nominal.restitution + n.restitution_spread);
    r->rolling_deceleration = nominal.rolling_deceleration *
                              uniform(rng, 1.0 - n.rolling_spread, 1.0 + n.rolling_spread);
    r->sliding_friction = uniform(rng, n.sliding_friction_lo, n.sliding_friction_hi);
    placement.x() = uniform(rng, -config.placement_spread, config.placement_spread);
    placement.y() = uniform(rng, -config.placement_spread, config.placement_spread);
  }
  return placement;
}

// The robot geoms the ball may meet: the strikers, the feet and the shanks.
std::vector<std::string> ball_contact_geoms(const model::RobotDescription& robot) {
  std::vector<std::string> geoms;
  for (const char* side : {"left", "right"}) {
    geoms.push_back(std::string(side) + "_toe_striker");
    geoms.push_back(std::string(side) + "_inside_striker");
  }
  for (const auto& link : robot.links()) {
    const bool foot = link.name == model::foot_link_name(model::Side::left) ||
                      link.name == model::foot_link_name(model::Side::right);
    const bool shank = link.name.find("shank") != std::string::npos;
    if (!foot && !shank) continue;
    for (size_t i = 0; i < link.collisions.size(); ++i) {
      geoms.push_back(link.name + "_" + std::to_string(i));
    }
  }
  return geoms;
}

// The biped's scene with the true ball (the drawn restitution, rolling and friction), the goal
// and the controller's strikers; *ball_spec_out the ball's and goal's part (the camera's look
// renders it).
BipedSceneSpec kick_scene(const RobotKickConfig& config, const FootKickResult& r,
                          const planners::KickChainOptions& chain, const planners::Goal& goal,
                          const Eigen::Vector3d& ball_true,
                          const std::vector<std::string>& robot_geoms, SceneSpec* ball_spec_out) {
  const FootKickConfig& kc = config.kick;
  SceneSpec& ball_spec = *ball_spec_out;
  ball_spec.ball = kc.ball;
  ball_spec.ball.restitution = r.restitution;
  ball_spec.ball.rolling_deceleration = r.rolling_deceleration;
  ball_spec.contact = kc.contact;
  ball_spec.contact.ground_sliding_friction = r.sliding_friction;
  ball_spec.ball_centre = ball_true;
  ball_spec.goal = goal;
  BipedSceneSpec scene = config.scene;
  const control::KickControlOptions& ko = config.options.controller.kick;
  scene.striker_radius = chain.swing.foot_radius;
  scene.toe_striker = ko.toe_striker;
  scene.inside_striker = ko.inside_striker;
  ball_scene(ball_spec, robot_geoms, &scene.world_extras, &scene.contact_extras);
  scene.keyframe_extras = vec(ball_true) + " 1 0 0 0";
  return scene;
}

// The episode once the robot stands in its scene under its controller: the ball and the kicking
// foot's contacts as the physics steps, the body's response after the impact, the log, and when
// the episode ends.
struct KickEpisode {
  KickEpisode(const RobotKickConfig& config, BipedSim& sim, const planners::Goal& goal,
              RobotKickResult* out)
      : config(config), sim(sim), m(sim.model()), d(sim.data()), goal(goal), out(*out),
        r(out->shot) {}

  // The MuJoCo ids of the ball and of the kicking foot's geoms (`kick_leg` 0 left, 1 right);
  // false when the scene has no ball.
  bool find_ids(const std::vector<std::string>& robot_geoms, int kick_leg) {
    const int ball_joint = mj_name2id(&m, mjOBJ_JOINT, kBallBody);
    ball_geom = mj_name2id(&m, mjOBJ_GEOM, kBallGeom);
    if (ball_joint < 0 || ball_geom < 0) return false;
    ball_qpos = m.jnt_qposadr[ball_joint];
    ball_dof = m.jnt_dofadr[ball_joint];
    // The impact is the kicking foot's first contact (its strikers and collision spheres).
    const std::string kick_side = kick_leg == 0 ? "left_" : "right_";
    for (const std::string& g : robot_geoms) {
      if (g.rfind(kick_side, 0) == 0 && g.find("shank") == std::string::npos) {
        toucher_ids.push_back(mj_name2id(&m, mjOBJ_GEOM, g.c_str()));
      }
    }
    return true;
  }
  Eigen::Vector3d ball_p() const {
    return Eigen::Vector3d(d.qpos[ball_qpos], d.qpos[ball_qpos + 1], d.qpos[ball_qpos + 2]);
  }
  Eigen::Vector3d ball_v() const {
    return Eigen::Vector3d(d.qvel[ball_dof], d.qvel[ball_dof + 1], d.qvel[ball_dof + 2]);
  }
  // The kicking foot's geom touching the ball (-1: none).
  int toucher() const {
    for (int i = 0; i < d.ncon; ++i) {
      const mjContact& c = d.contact[i];
      const int other = c.geom1 == ball_geom ? c.geom2 : c.geom2 == ball_geom ? c.geom1 : -1;
      if (other < 0 || c.dist >= 0.0) continue;
      if (std::find(toucher_ids.begin(), toucher_ids.end(), other) != toucher_ids.end()) return other;
    }
    return -1;
  }

  // The physics steps of one control tick: the first contact (the impact's speed, time and
  // point), the release (the ball's speed and direction error), and the ball's end (through the
  // goal's plane, or at rest). Sets contact_now and impact_now for the log.
  void physics_steps(int substeps, const control::KickReport& kr, EpisodeObserver* observer) {
    contact_now = false;
    impact_now = false;
    for (int s = 0; s < substeps; ++s) {
      const Eigen::Vector3d before = ball_p();
      sim.step();
      const Eigen::Vector3d after = ball_p();
      const int g = toucher();
      contact_now = contact_now || g >= 0;
      if (observer) {
        EpisodeSample sample;
        sample.t = sim.time();
        sample.foot = kr.striker;
        sample.foot_velocity = kr.striker_velocity;
        sample.ball = after;
        sample.ball_velocity = ball_v();
        sample.foot_contact = g >= 0;
        observer->step(m, d, sample);
      }
      if (g >= 0 && !touched) record_impact(g);
      if (touched && g < 0 && !released) record_release(kr);
      if (!ball_done) track_ball(before, after);
    }
  }
  void record_impact(int g) {
    touched = true;
    impact_now = true;
    impact_t = sim.time();
    mjtNum vel[6];
    mj_objectVelocity(&m, &d, mjOBJ_GEOM, g, vel, 0);
    r.measured_impact_speed = Eigen::Vector3d(vel[3], vel[4], vel[5]).norm();
    r.measured_impact_time = std::isnan(lift_t) ? kNaN : sim.time() - lift_t;
    out.measured_impact_point =
        Eigen::Vector3d(d.geom_xpos[3 * g], d.geom_xpos[3 * g + 1], d.geom_xpos[3 * g + 2]);
    v_at_impact = truth_state(sim).velocity;
  }
  void record_release(const control::KickReport& kr) {
    released = true;
    const Eigen::Vector3d vb = ball_v();
    r.ball_speed_after = vb.norm();
    const Eigen::Vector3d& u = kr.decision.shot_direction;
    r.ball_direction_error =
        std::atan2(u.x() * vb.y() - u.y() * vb.x(), u.x() * vb.x() + u.y() * vb.y());
  }
  void track_ball(const Eigen::Vector3d& before, const Eigen::Vector3d& after) {
    if (const auto crossing = goal_crossing(goal, before, after)) {
      record_crossing(*crossing, goal, &r);
      ball_done = true;
    } else if (released && ball_v().norm() < config.kick.rest_speed) {
      r.outcome = Outcome::stopped;
      ball_done = true;
    }
  }

  // The body after the tick: heading change, and from the impact on the tilt, the velocity
  // disturbance and the settling time (tilt and speed calm for 0.3 s out of the swing).
  void track_body(const control::BaseState& now, const Eigen::Vector3d& rpy, double tilt,
                  const control::KickReport& kr) {
    out.max_heading_change = std::max(out.max_heading_change,
                                      std::abs(std::remainder(rpy.z() - start_yaw, 2.0 * M_PI)));
    if (!touched) return;
    out.peak_tilt_after = std::max(out.peak_tilt_after, tilt);
    out.velocity_disturbance =
        std::max(out.velocity_disturbance, (now.velocity - v_at_impact).head<2>().norm());
    const bool calm = tilt < 0.035 && now.velocity.head<2>().norm() < 0.05 &&
                      kr.phase != control::KickPhase::swing;
    if (calm && std::isnan(calm_since)) calm_since = sim.time();
    if (!calm) calm_since = kNaN;
    if (!std::isnan(calm_since) && sim.time() - calm_since > 0.3 && std::isnan(out.settle_time)) {
      out.settle_time = calm_since - impact_t;
    }
  }

  // One row of the tick's log (write_log_header's columns), the foot in the kick's frame.
  void log_row(std::ostream& o, const control::ControllerReport& rep, const control::BaseState& now,
               const Eigen::Vector3d& rpy) const {
    const control::KickReport& kr = rep.kick;
    const Eigen::Matrix3d Rk = control::rot_z(kr.frame_yaw);
    const Eigen::Vector3d fp = Rk.transpose() * (kr.striker - kr.frame_origin);
    const Eigen::Vector3d fr = Rk.transpose() * (kr.striker_reference - kr.frame_origin);
    const Eigen::Vector3d fv = Rk.transpose() * kr.striker_velocity;
    const Eigen::Vector3d fvr = Rk.transpose() * kr.striker_reference_velocity;
    Eigen::Vector3d foot_rpy = Eigen::Vector3d::Zero();
    if (kr.leg >= 0) {
      const model::FootPose pose = sim.foot_pose_world(static_cast<model::Side>(kr.leg));
      foot_rpy = control::rpy_from_rotation(Rk.transpose() * pose.rotation);
    }
    const Eigen::Vector3d bp = ball_p();
    o << sim.time() << ',' << control::to_string(kr.phase) << ','
      << (control::in_contact(rep.phase[0]) ? 1 : 0) << ','
      << (control::in_contact(rep.phase[1]) ? 1 : 0);
    const Eigen::Vector3d* columns[] = {&fp, &fr, &fv, &fvr, &foot_rpy, &now.velocity, &rpy, &bp};
    for (const Eigen::Vector3d* v : columns) {
      for (int i = 0; i < 3; ++i) o << ',' << (*v)(i);
    }
    o << ',' << (contact_now ? 1 : 0) << ',' << (impact_now ? 1 : 0) << '\n';
  }

  // Whether the episode ends after the tick at time t: a fall, a refusal stood through for a
  // second, or the kick done with the ball's fate known and stand_after seconds stood.
  bool finished(double t, const control::BaseState& now, double tilt,
                const control::KickReport& kr) {
    if (now.position.z() < config.fall_height_fraction * start_height || tilt > config.max_tilt ||
        !now.position.allFinite()) {
      out.fell = true;
      out.fall_time = sim.time();
      return true;
    }
    if (kr.phase == control::KickPhase::done && std::isnan(done_t)) done_t = t;
    if (kr.phase == control::KickPhase::refused && std::isnan(refused_t)) refused_t = t;
    if (!std::isnan(refused_t) && t - refused_t >= 1.0) {
      out.stood_after = true;
      return true;
    }
    if (std::isnan(done_t)) return false;
    if (!touched && !ball_done) {
      r.outcome = Outcome::missed_ball;
      ball_done = true;
    }
    if (t - done_t >= config.stand_after) out.stood_after = true;
    return out.stood_after && ball_done;
  }

  // The control ticks until the episode ends or times out (the kick requested after
  // settle_time, at once when walking up); returns the ticks run. Each MPC solve's time goes to
  // *solve_us.
  // Called once at the request time to replace the request's ball and target with what the
  // robot perceives; false (with the reason) ends the episode as an error.
  using Look = std::function<bool(control::KickRequest*, std::string*)>;

  long run(control::BipedController& biped, Sensors& sensors, control::KickRequest request,
           const Look& look, std::ostream* log, const KickMpcObserver& on_mpc_solve,
           EpisodeObserver* observer, std::vector<double>* solve_us) {
    control::Controller& controller = biped.controller();
    const double dt = config.options.controller.control_dt;
    const int substeps = static_cast<int>(std::lround(dt / config.scene.timestep));
    const long ticks = std::lround(config.timeout / dt);
    const bool walk = config.approach == KickApproach::walk;
    control::Command command;
    if (walk) {
      command.walk = true;
      command.vx = config.approach_speed;
    }
    const double request_time = walk ? 0.0 : config.settle_time;
    bool looked = !look;
    long tick = 0;
    for (; tick < ticks; ++tick) {
      const double t = tick * dt;
      if (!looked && t >= request_time) {
        looked = true;
        if (!look(&request, &look_error)) return tick;
      }
      command.kick = t >= request_time ? request : control::KickRequest{};
      const control::BaseState truth = truth_state(sim);
      control::JointVector tau;
      controller.update(sensors.meas, sensors.kf ? nullptr : &truth, command, &tau);
      const control::ControllerReport& rep = controller.report();
      if (rep.mpc_solved) {
        solve_us->push_back(rep.mpc_solve_us);
        if (on_mpc_solve) on_mpc_solve(biped.planner(), t, rep.kick.phase, touched ? t - impact_t : kNaN);
      }
      sim.set_joint_torques(tau);
      const control::KickReport& kr = rep.kick;
      if (kr.phase == control::KickPhase::swing && std::isnan(lift_t)) lift_t = t;
      physics_steps(substeps, kr, observer);
      sensors.sense();

      const control::BaseState now = truth_state(sim);
      const Eigen::Vector3d rpy = control::rpy_from_rotation(now.rotation);
      const double tilt = std::acos(std::clamp(now.rotation(2, 2), -1.0, 1.0));
      track_body(now, rpy, tilt, kr);
      if (log) log_row(*log, rep, now, rpy);
      if (finished(t, now, tilt, kr)) return tick + 1;
    }
    return tick;
  }

  std::string look_error;  // why the look failed (empty: it did not)

  const RobotKickConfig& config;
  BipedSim& sim;
  const mjModel& m;
  mjData& d;
  const planners::Goal goal;
  RobotKickResult& out;
  FootKickResult& r;
  int ball_geom = -1, ball_qpos = 0, ball_dof = 0;
  std::vector<int> toucher_ids;
  double start_height = 0.0, start_yaw = 0.0;
  bool touched = false, released = false, ball_done = false;
  bool contact_now = false, impact_now = false;
  double impact_t = kNaN, done_t = kNaN, refused_t = kNaN, calm_since = kNaN, lift_t = kNaN;
  Eigen::Vector3d v_at_impact = Eigen::Vector3d::Zero();
};

// The robot at its start under its controller: the kicking hip (*kick_leg 0 left, 1 right) where
// the stance puts it for the ball it is told of (walk: approach_distance further back), the
// options completed from the robot (configure_for_biped) and the kick chain. Null with *why.
std::unique_ptr<control::BipedController> start_robot(
    const model::RobotDescription& robot, const model::LegDynamics& dynamics,
    const planners::KickDecision& decision, const planners::KickChainOptions& chain,
    const Eigen::Vector3d& ball_told, RobotKickConfig* config, BipedSim* sim, int* kick_leg,
    std::string* why) {
  *kick_leg = decision.choice.foot == planners::Foot::left ? 0 : 1;
  const Eigen::Vector3d hip_offset = sim->kinematics().hip_position(static_cast<model::Side>(*kick_leg));
  Eigen::Vector3d base_start = ball_told - decision.ball_in_hip - hip_offset;
  if (config->approach == KickApproach::walk) base_start.x() -= config->approach_distance;
  base_start.head<2>() += config->start_offset;
  sim->set_standing_pose(config->scene.stand_hip_height, base_start.x(), base_start.y(), 0.0);

  Eigen::Vector3d com_offset;
  config->options.controller.estimator.kind = config->estimator;
  if (!control::configure_for_biped(robot, sim->kinematics(), sim->joint_positions(),
                                    &config->options, &com_offset, why)) {
    return nullptr;
  }
  control::KickControlOptions& ko = config->options.controller.kick;
  ko.planner = config->kick.planner;
  ko.chain = chain;
  return control::BipedController::create(sim->kinematics(), config->options, com_offset, why,
                                          &dynamics);
}

// The result's fields from the controller's last kick report.
void record_kick_report(const control::KickReport& kr, bool touched, RobotKickResult* out) {
  FootKickResult& r = out->shot;
  out->kick_phase = std::string(control::to_string(kr.phase));
  r.foot = kr.decision.choice.foot;
  r.style = kr.decision.choice.style;
  r.strategy_reason = kr.decision.choice.reason;
  r.plan_status = kr.plan_status;
  r.plan_reason = kr.reason;
  if (kr.phase == control::KickPhase::refused) {
    out->refusal = kr.reason;
    if (r.outcome == Outcome::timeout) r.outcome = Outcome::not_kicked;
  }
  r.planned_impact_speed = kr.planned_impact_speed;
  r.planned_impact_time = kr.planned_impact_time;
  r.swing_time = kr.planned_swing_time;
  out->planned_swing_time = kr.planned_swing_time;
  out->swing_duration = kr.single_support_time;
  out->single_support = kr.single_support_time;
  out->planned_impact_point = kr.planned_impact_point;
  if (touched) {
    out->impact_point_error = (out->measured_impact_point - kr.planned_impact_point).norm();
    out->impact_speed_error = kr.planned_impact_speed > 0.0
                                  ? std::abs(r.measured_impact_speed - kr.planned_impact_speed) /
                                        kr.planned_impact_speed
                                  : kNaN;
  } else {
    out->impact_point_error = out->impact_speed_error = kNaN;
  }
  r.predicted_ball_speed = kr.decision.ball_velocity.norm();
  out->plans = kr.plans;
  out->rejected_replans = kr.rejected_replans;
  out->max_plan_us = kr.max_plan_us;
  out->last_plan_us = kr.last_plan_us;
}

// The result before the episode runs: the shot's settings, the measured figures NaN until met.
RobotKickResult initial_result(const RobotKickConfig& config) {
  RobotKickResult out;
  FootKickResult& r = out.shot;
  r.measured_impact_speed = kNaN;
  r.measured_impact_time = kNaN;
  r.ball_speed_after = kNaN;
  r.ball_direction_error = kNaN;
  out.settle_time = kNaN;
  out.approach = config.approach;
  out.estimator = config.estimator;
  r.angle = config.kick.angle;
  r.distance = config.kick.distance;
  r.planner = config.kick.planner;
  r.seed = config.kick.seed;
  return out;
}

// Perception::camera: the look that gives the request the ball and the aim point the head
// camera saw (robot_perception.h); r->ball_offset becomes the perceived ball's error.
KickEpisode::Look camera_look(const FootKickConfig& kc, BipedSim& sim, const SceneSpec& ball_spec,
                              const planners::Goal& goal, const Eigen::Vector3d& ball_true,
                              FootKickResult* r) {
  return [&kc, &sim, &ball_spec, goal, ball_true, r](control::KickRequest* req, std::string* why_not) {
    RobotView view;
    if (!look_from_robot(sim.model(), sim.data(), ball_spec, kc.angle, kc.perception,
                         derive_seed(kc.seed, {0x63616d}), &view, why_not)) {
      return false;
    }
    if (!view.ball.found) return fail(why_not, "the head camera sees no ball");
    if (!view.goal.found) return fail(why_not, "the head camera sees no goal");
    req->ball = Eigen::Vector3d(view.ball.position.x(), view.ball.position.y(), kc.ball.radius);
    planners::Goal seen_goal = goal;
    seen_goal.centre = Eigen::Vector3d(view.goal.centre.x(), view.goal.centre.y(), 0.0);
    seen_goal.normal = view.goal.normal;
    req->target = planners::aim_point(kc.ball, seen_goal, planners::ShotType::ground);
    r->ball_offset = ball_true - req->ball;
    r->ball_offset.z() = 0.0;
    return true;
  };
}

}  // namespace

RobotKickResult run_robot_kick(const RobotKickConfig& input, MjcfCompiler& compiler,
                               std::ostream* log, const KickMpcObserver& on_mpc_solve,
                               EpisodeObserver* observer) {
  RobotKickConfig config = input;
  RobotKickResult out = initial_result(config);
  FootKickResult& r = out.shot;
  const FootKickConfig& kc = config.kick;
  std::string why;
  auto error = [&](const std::string& message) {
    r.outcome = Outcome::error;
    r.error = message;
    return out;
  };
  if (!config.validate(&why)) return error(why);
  const Eigen::Vector3d placement = draw_noise(config, &r);

  // The kick chain the controller plans with.
  planners::KickChainOptions chain = config.chain.apply(kc.chain_options());
  const auto planner = planners::make_kick_planner(kc.planner, chain, &why);
  if (!planner) return error(why);

  const planners::BallParams& nominal = kc.ball;
  const planners::Goal goal = planners::goal_at(kc.distance, kc.angle);
  const Eigen::Vector3d ball_nominal(0.0, 0.0, nominal.radius);
  const Eigen::Vector3d ball_told = ball_nominal + placement;  // what the robot is told
  const Eigen::Vector3d ball_true = ball_told + r.ball_offset;
  const Eigen::Vector3d aim = planners::aim_point(nominal, goal, planners::ShotType::ground);

  // Where the robot starts: the stance its strategy wants for the ball it is told of.
  planners::KickTask task;
  task.ball = ball_told;
  task.target = aim;
  task.style = config.style;
  task.impact_speed = config.impact_speed;
  planners::KickDecision decision;
  if (!planner->decide(task, &decision, &why)) {
    // A shot the strategy refuses: the robot stands at the straight kick's stance and the
    // controller refuses the request itself (the episode records the reason).
    const auto straight = planners::make_kick_planner(planners::KickPlannerKind::baseline, chain, &why);
    if (!straight || !straight->decide(task, &decision, &why)) return error(why);
  }

  const auto robot = model::RobotDescription::load_file(config.scene.urdf_path, &why);
  if (!robot) return error(why);
  const auto dynamics = model::LegDynamics::create(*robot, &why);
  if (!dynamics) return error(why);
  const std::vector<std::string> robot_geoms = ball_contact_geoms(*robot);
  SceneSpec ball_spec;
  const BipedSceneSpec scene = kick_scene(config, r, chain, goal, ball_true, robot_geoms, &ball_spec);
  auto created = BipedSim::create(*robot, scene, &why, &compiler);
  if (!created) return error(why);
  BipedSim& sim = *created;

  int kick_leg = 0;
  auto biped = start_robot(*robot, *dynamics, decision, chain, ball_told, &config, &sim, &kick_leg, &why);
  if (!biped) return error(why);
  const bool kf = config.estimator == control::EstimatorKind::kf;
  Sensors sensors(sim, config.sensor_noise, kf, kc.seed);
  sensors.sense_at_rest();
  const control::BaseState truth = truth_state(sim);
  biped->controller().reset(sensors.meas, truth);

  KickEpisode episode(config, sim, goal, &out);
  if (!episode.find_ids(robot_geoms, kick_leg)) return error("scene: no ball");
  episode.start_height = truth.position.z();
  episode.start_yaw = control::rpy_from_rotation(truth.rotation).z();
  control::KickRequest request;
  request.id = 1;
  request.ball = ball_told;
  request.target = aim;
  request.impact_speed = config.impact_speed;
  request.style = config.style;
  if (log) write_log_header(*log);

  std::vector<double> solve_us;
  r.outcome = Outcome::timeout;
  const auto wall_start = std::chrono::steady_clock::now();
  KickEpisode::Look look;
  if (kc.perception.mode == Perception::camera) look = camera_look(kc, sim, ball_spec, goal, ball_true, &r);
  const long tick = episode.run(*biped, sensors, request, look, log, on_mpc_solve, observer, &solve_us);
  if (!episode.look_error.empty()) return error("perception: " + episode.look_error);
  const double dt = config.options.controller.control_dt;
  if (observer) observer->finish(sim.model(), sim.data());
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  out.sim_time = tick * dt;
  out.realtime_factor = wall > 0.0 ? out.sim_time / wall : 0.0;
  r.sim_time = out.sim_time;
  for (int i = 0; i < mjNWARNING; ++i) r.warnings += sim.data().warning[i].number;
  out.mpc_solve_us = percentiles(std::move(solve_us));
  record_kick_report(biped->controller().report().kick, episode.touched, &out);
  return out;
}

}  // namespace stoft::sim
