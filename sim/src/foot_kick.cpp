#include "stoft/sim/foot_kick.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "stoft/sim/lab_camera.h"
#include "stoft/sim/random.h"
#include "stoft/sim/scoring.h"
#include "stoft/model/fail.h"

namespace stoft::sim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kHalfPi = 0.5 * std::numbers::pi;
// How long after the planned swing ends the foot may still touch the ball (a ball pushed
// away by the noise may meet the follow-through late); then the kick has missed.
constexpr double kMissSlack = 0.5;

bool positive(double x) { return std::isfinite(x) && x > 0.0; }

// Lets the sim find its objects by name; all of them exist in foot_kick_mjcf's document.
struct SceneIds {
  int ball_qpos = -1, ball_dof = -1;
  int foot_qpos[3] = {-1, -1, -1};
  int foot_dof[3] = {-1, -1, -1};
  int ball_geom = -1, toe_geom = -1, sole_geom = -1;
};

bool find_ids(const mjModel& m, SceneIds* ids, std::string* why) {
  const int ball_joint = mj_name2id(&m, mjOBJ_JOINT, kBallBody);
  if (ball_joint < 0) return fail(why, "scene: no ball joint");
  ids->ball_qpos = m.jnt_qposadr[ball_joint];
  ids->ball_dof = m.jnt_dofadr[ball_joint];
  for (int i = 0; i < 3; ++i) {
    const int j = mj_name2id(&m, mjOBJ_JOINT, kFootJoints[i]);
    if (j < 0) return fail(why, std::string("scene: no joint ") + kFootJoints[i]);
    ids->foot_qpos[i] = m.jnt_qposadr[j];
    ids->foot_dof[i] = m.jnt_dofadr[j];
  }
  ids->ball_geom = mj_name2id(&m, mjOBJ_GEOM, kBallGeom);
  ids->toe_geom = mj_name2id(&m, mjOBJ_GEOM, kToeGeom);
  ids->sole_geom = mj_name2id(&m, mjOBJ_GEOM, kSoleGeom);
  if (ids->ball_geom < 0 || ids->toe_geom < 0 || ids->sole_geom < 0) {
    return fail(why, "scene: missing ball or foot geoms");
  }
  return true;
}

bool foot_touches_ball(const mjData& d, const SceneIds& ids) {
  for (int i = 0; i < d.ncon; ++i) {
    const mjContact& c = d.contact[i];
    const int other = c.geom1 == ids.ball_geom ? c.geom2 : c.geom2 == ids.ball_geom ? c.geom1 : -1;
    if ((other == ids.toe_geom || other == ids.sole_geom) && c.dist < 0.0) return true;
  }
  return false;
}

Eigen::Vector3d ball_position(const mjData& d, const SceneIds& ids) {
  return Eigen::Vector3d(d.qpos[ids.ball_qpos], d.qpos[ids.ball_qpos + 1],
                         d.qpos[ids.ball_qpos + 2]);
}

// A free joint's first three velocities are the body's linear velocity in the world frame.
Eigen::Vector3d ball_velocity(const mjData& d, const SceneIds& ids) {
  return Eigen::Vector3d(d.qvel[ids.ball_dof], d.qvel[ids.ball_dof + 1], d.qvel[ids.ball_dof + 2]);
}

Eigen::Vector3d foot_velocity(const mjData& d, const SceneIds& ids) {
  return Eigen::Vector3d(d.qvel[ids.foot_dof[0]], d.qvel[ids.foot_dof[1]], d.qvel[ids.foot_dof[2]]);
}

}  // namespace

std::string_view to_string(Outcome outcome) {
  switch (outcome) {
    case Outcome::scored: return "scored";
    case Outcome::wide: return "wide";
    case Outcome::over: return "over";
    case Outcome::stopped: return "stopped";
    case Outcome::timeout: return "timeout";
    case Outcome::missed_ball: return "missed_ball";
    case Outcome::not_kicked: return "not_kicked";
    case Outcome::error: return "error";
  }
  return "unknown";
}

planners::BallParams nominal_ball() {
  planners::BallParams ball;
  ball.skid_friction = ContactParams{}.ground_sliding_friction;
  return ball;
}

bool NoiseParams::validate(std::string* why) const {
  if (!std::isfinite(ball_position_sigma) || ball_position_sigma < 0.0 ||
      ball_position_sigma > 0.05) {
    return fail(why, "noise.ball_position_sigma: must be in [0, 0.05] m");
  }
  if (!std::isfinite(restitution_spread) || restitution_spread < 0.0) {
    return fail(why, "noise.restitution_spread: must be >= 0");
  }
  if (!std::isfinite(rolling_spread) || rolling_spread < 0.0 || rolling_spread >= 1.0) {
    return fail(why, "noise.rolling_spread: must be in [0, 1)");
  }
  if (!std::isfinite(sliding_friction_lo) || !std::isfinite(sliding_friction_hi) ||
      sliding_friction_lo < 0.0 || sliding_friction_hi < sliding_friction_lo) {
    return fail(why, "noise.sliding_friction_lo/hi: must satisfy 0 <= lo <= hi");
  }
  return true;
}

planners::KickChainOptions FootKickConfig::chain_options() const {
  planners::KickChainOptions o;
  o.ball = ball;
  o.strategy = strategy;
  o.placement = placement;
  o.arrival_speed = arrival_speed;
  o.baseline_kick_speed = baseline_kick_speed;
  o.baseline = baseline;
  o.swing = swing;
  o.solver = solver;
  return o;
}

bool FootKickConfig::validate(std::string* why) const {
  if (!std::isfinite(angle) || std::abs(angle) > kHalfPi + 1e-12) {
    return fail(why, "angle: must be within [-90, 90] deg");
  }
  if (!positive(distance) || distance > 50.0) return fail(why, "distance: must be in (0, 50] m");
  std::string sub;
  if (!ball.validate(&sub)) return fail(why, "ball." + sub);
  if (!(ball.restitution > 0.0 && ball.restitution < 1.0)) {
    return fail(why, "ball.restitution: must be in (0, 1) for the sim's contact");
  }
  if (!strategy.validate(&sub)) return fail(why, "strategy." + sub);
  if (!noise.validate(why) || !placement.validate(why)) return false;
  if (!perception.validate(&sub)) return fail(why, "perception." + sub);
  if (noise.enabled && (ball.restitution - noise.restitution_spread <= 0.0 ||
                        ball.restitution + noise.restitution_spread >= 1.0)) {
    return fail(why, "noise.restitution_spread: takes the restitution out of (0, 1)");
  }
  if (!solver.validate(&sub)) return fail(why, "solver." + sub);
  if (!positive(arrival_speed)) return fail(why, "arrival_speed: must be > 0");
  if (!positive(baseline_kick_speed)) return fail(why, "baseline_kick_speed: must be > 0");
  if (!baseline.validate(&sub)) return fail(why, "baseline." + sub);
  if (!positive(timestep) || timestep > 0.002) return fail(why, "timestep: must be in (0, 0.002] s");
  if (!std::isfinite(settle_time) || settle_time < 0.0) return fail(why, "settle_time: must be >= 0");
  if (!positive(timeout)) return fail(why, "timeout: must be > 0");
  if (!positive(rest_speed)) return fail(why, "rest_speed: must be > 0");
  return true;
}

namespace {

// The episode's noise, drawn in a fixed order so a seed always means the same episode: the
// ball's placement, its restitution and rolling, the grass's sliding friction.
void draw_lab_noise(const FootKickConfig& config, FootKickResult* result) {
  FootKickResult& r = *result;
  const planners::BallParams& nominal = config.ball;
  r.restitution = nominal.restitution;
  r.rolling_deceleration = nominal.rolling_deceleration;
  r.sliding_friction = config.contact.ground_sliding_friction;
  r.ball_offset.setZero();
  if (!config.noise.enabled) return;
  Rng rng(config.seed);
  const NoiseParams& n = config.noise;
  r.ball_offset.x() = truncated_normal(rng, 0.0, n.ball_position_sigma, 3.0);
  r.ball_offset.y() = truncated_normal(rng, 0.0, n.ball_position_sigma, 3.0);
  r.restitution = uniform(rng, nominal.restitution - n.restitution_spread,
                          nominal.restitution + n.restitution_spread);
  r.rolling_deceleration =
      nominal.rolling_deceleration * uniform(rng, 1.0 - n.rolling_spread, 1.0 + n.rolling_spread);
  r.sliding_friction = uniform(rng, n.sliding_friction_lo, n.sliding_friction_hi);
}

// The lab's scene with the drawn ball (at its nominal centre plus the drawn offset), the true
// goal, and the floating foot hung from `hip` starting at `foot_start`.
SceneSpec lab_scene(const FootKickConfig& config, const FootKickResult& r,
                    const planners::Goal& true_goal, const model::LegGeometry& leg,
                    double foot_radius, const Eigen::Vector3d& hip,
                    const Eigen::Vector3d& foot_start) {
  SceneSpec scene;
  scene.ball = config.ball;
  scene.ball.restitution = r.restitution;
  scene.ball.rolling_deceleration = r.rolling_deceleration;
  scene.contact = config.contact;
  scene.contact.ground_sliding_friction = r.sliding_friction;
  scene.ball_centre = Eigen::Vector3d(0.0, 0.0, config.ball.radius) + r.ball_offset;
  scene.goal = true_goal;
  scene.leg = leg;
  scene.foot_radius = foot_radius;
  scene.hip = hip;
  scene.foot_start = foot_start;
  scene.timestep = config.timestep;
  scene.textured = config.textured;
  return scene;
}

}  // namespace

bool prepare_foot_kick(const FootKickConfig& config, FootKickSetup* setup, FootKickResult* result,
                       std::string* why) {
  FootKickResult& r = *result;
  r.angle = config.angle;
  r.distance = config.distance;
  r.planner = config.planner;
  r.seed = config.seed;
  if (!config.validate(why)) return false;

  draw_lab_noise(config, &r);
  const planners::BallParams& nominal = config.ball;

  const model::LegGeometry leg;
  planners::Goal goal = planners::goal_at(config.distance, config.angle);
  planners::Goal true_goal = goal;
  if (config.perception.mode == Perception::camera &&
      !perceive_ball_and_goal(config, &r.ball_offset, &goal, &true_goal, why)) {
    return false;
  }
  const Eigen::Vector3d ball_centre(0.0, 0.0, nominal.radius);
  const planners::KickChainOptions chain = config.chain_options();
  const planners::SwingSpec& base = chain.swing;
  std::string chain_why;
  const auto planner = planners::make_kick_planner(config.planner, chain, &chain_why);
  if (!planner) return fail(why, chain_why);

  planners::KickTask task;
  task.ball = ball_centre;
  task.target = planners::aim_point(nominal, goal, planners::ShotType::ground);
  planners::KickDecision decision;
  std::string decide_why;
  if (!planner->decide(task, &decision, &decide_why)) {
    // The lab's only inputs are the angle and the distance: name the angle for a target behind.
    return fail(why, decide_why.rfind("target: ", 0) == 0 ? "angle: " + decide_why.substr(8)
                                                          : decide_why);
  }
  setup->choice = decision.choice;
  setup->mirrored = decision.mirrored;
  const bool toe = decision.choice.style == planners::KickStyle::toe;
  const StrikeSurface strike =
      toe ? StrikeSurface::toe
          : (setup->mirrored ? StrikeSurface::inside_left : StrikeSurface::inside_right);
  r.foot = setup->choice.foot;
  r.style = setup->choice.style;
  r.strategy_reason = setup->choice.reason;

  // The floating foot starts where default_kick_spec() starts it, the other leg stands.
  planners::KickSwingInput input;
  input.start = base.start;
  input.end = base.end;
  input.ball = decision.ball_in_hip;
  input.hip_height = leg.nominal_hip_height;
  input.other_leg = base.other_leg;
  for (planners::Capsule& c : input.other_leg) {
    c.a = planners::mirror(c.a, setup->mirrored);
    c.b = planners::mirror(c.b, setup->mirrored);
  }
  planners::KickSwing swing = planner->plan(decision, input);
  const bool spec_ok = swing.plan.status != planners::PlanStatus::invalid_input;
  setup->spec = std::move(swing.spec);
  setup->plan = std::move(swing.plan);
  const planners::SwingSpec& spec = setup->spec;
  const planners::SwingPlan& plan = setup->plan;
  r.plan_status = plan.status;
  r.plan_reason = plan.reason;
  r.planned_impact_speed = spec_ok ? spec.via_velocity.norm() : decision.foot_velocity.norm();
  r.planned_impact_time = plan.impact_time;
  r.swing_time = plan.swing_time;
  setup->shot_direction = decision.shot_direction;
  setup->planned_ball_velocity = decision.ball_velocity;
  r.predicted_ball_speed = setup->planned_ball_velocity.norm();

  SceneSpec& scene = setup->scene;
  scene = lab_scene(config, r, true_goal, leg, base.foot_radius, ball_centre - decision.ball_in_hip,
                    planners::mirror(spec_ok ? spec.start.p : base.start.p, setup->mirrored));
  scene.strike = strike;
  scene.foot_yaw = decision.strike_yaw;
  return scene.validate(why);
}

namespace {

// The lab's episode once its scene is compiled: the foot driven along the plan, the ball's
// contacts and its fate as the physics steps.
struct LabEpisode {
  LabEpisode(const FootKickConfig& config, const FootKickSetup& setup, const mjModel& m, mjData& d,
             const SceneIds& ids, EpisodeObserver* observer, FootKickResult* r)
      : config(config), setup(setup), m(m), d(d), ids(ids), observer(observer), r(*r) {}

  // Prescribed motion: the foot's joints take the planned state before every step (the
  // hip-frame trajectory, mirrored for the left foot), at rest once the swing is over.
  void drive_foot(double t) {
    const double swing_time = setup.plan.swing_time;
    const planners::TrajectoryPoint s = setup.plan.trajectory.at(std::clamp(t, 0.0, swing_time));
    const Eigen::Vector3d p = planners::mirror(s.p, setup.mirrored);
    const Eigen::Vector3d v = t < swing_time ? planners::mirror(s.v, setup.mirrored) : Eigen::Vector3d::Zero();
    for (int i = 0; i < 3; ++i) {
      d.qpos[ids.foot_qpos[i]] = p[i];
      d.qvel[ids.foot_dof[i]] = v[i];
    }
  }
  void notify(double t, bool contact) {
    if (!observer) return;
    EpisodeSample s;
    s.t = t;
    for (int i = 0; i < 3; ++i) s.foot[i] = setup.scene.hip[i] + d.qpos[ids.foot_qpos[i]];
    s.foot_velocity = foot_velocity(d, ids);
    s.ball = ball_position(d, ids);
    s.ball_velocity = ball_velocity(d, ids);
    s.foot_contact = contact;
    observer->step(m, d, s);
  }
  // The ball settles on the ground with the foot held at its start (times before 0).
  void settle() {
    const double dt = m.opt.timestep;
    const long settle_steps = std::lround(config.settle_time / dt);
    for (long k = 0; k < settle_steps; ++k) {
      drive_foot(0.0);
      mj_step(&m, &d);
      notify(static_cast<double>(k + 1 - settle_steps) * dt, false);
    }
  }
  // The step from t: the impact (first contact), the release, and whether the episode ends
  // (the ball through the goal's plane, a miss, or the ball at rest).
  bool step(double t) {
    const double dt = m.opt.timestep;
    const planners::Goal& goal = setup.scene.goal;
    drive_foot(t);
    const Eigen::Vector3d before = ball_position(d, ids);
    mj_step(&m, &d);
    const double t_after = t + dt;
    const bool contact = foot_touches_ball(d, ids);
    const Eigen::Vector3d after = ball_position(d, ids);
    const Eigen::Vector3d v_ball = ball_velocity(d, ids);
    notify(t_after, contact);

    if (contact && !touched) {
      touched = true;
      r.measured_impact_speed = foot_velocity(d, ids).norm();
      r.measured_impact_time = t_after;
    }
    if (touched && !contact && !released) {
      released = true;
      r.ball_speed_after = v_ball.norm();
      const Eigen::Vector3d& u = setup.shot_direction;
      r.ball_direction_error = std::atan2(u.x() * v_ball.y() - u.y() * v_ball.x(),
                                          u.x() * v_ball.x() + u.y() * v_ball.y());
    }
    if (const auto crossing = goal_crossing(goal, before, after)) {
      record_crossing(*crossing, goal, &r);
      return true;
    }
    if (!touched && t_after > setup.plan.swing_time + kMissSlack) {
      r.outcome = Outcome::missed_ball;
      return true;
    }
    if (released && v_ball.norm() < config.rest_speed) {
      r.outcome = Outcome::stopped;
      return true;
    }
    return false;
  }

  const FootKickConfig& config;
  const FootKickSetup& setup;
  const mjModel& m;
  mjData& d;
  const SceneIds& ids;
  EpisodeObserver* observer;
  FootKickResult& r;
  bool touched = false, released = false;
};

}  // namespace

void record_crossing(const GoalCrossing& crossing, const planners::Goal& goal, FootKickResult* r) {
  r->crossing_y = crossing.y;
  r->crossing_z = crossing.z;
  r->scored = crossing.scored;
  r->outcome = crossing.scored                            ? Outcome::scored
               : std::abs(crossing.y) >= 0.5 * goal.width ? Outcome::wide
                                                          : Outcome::over;
}

FootKickResult run_foot_kick(const FootKickConfig& config, MjcfCompiler& compiler,
                             EpisodeObserver* observer) {
  FootKickResult r;
  r.measured_impact_speed = kNaN;
  r.measured_impact_time = kNaN;
  r.ball_speed_after = kNaN;
  r.ball_direction_error = kNaN;
  auto error = [&r](const std::string& message) {
    r.outcome = Outcome::error;
    r.error = message;
    return r;
  };
  FootKickSetup setup;
  std::string why;
  if (!prepare_foot_kick(config, &setup, &r, &why)) return error(why);
  if (!setup.plan.ok()) {
    r.outcome = Outcome::not_kicked;
    return r;
  }
  ModelPtr model = compiler.compile(foot_kick_mjcf(setup.scene), &why);
  if (!model) return error(why);
  DataPtr data = make_data(*model);
  SceneIds ids;
  if (!data || !find_ids(*model, &ids, &why)) return error(data ? why : "cannot allocate mjData");

  LabEpisode episode(config, setup, *model, *data, ids, observer, &r);
  episode.settle();
  r.outcome = Outcome::timeout;
  const double dt = model->opt.timestep;
  const long max_steps = std::lround(config.timeout / dt);
  long k = 0;
  while (k < max_steps) {
    const bool done = episode.step(static_cast<double>(k) * dt);
    ++k;
    if (done) break;
  }
  r.sim_time = static_cast<double>(k) * dt;
  if (observer) observer->finish(*model, *data);
  for (int i = 0; i < mjNWARNING; ++i) r.warnings += data->warning[i].number;
  return r;
}

}  // namespace stoft::sim
