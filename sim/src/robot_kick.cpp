#include "stoft/sim/robot_kick.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "mjcf_text.h"
#include "stoft/control/so3.h"
#include "stoft/model/leg_dynamics.h"
#include "stoft/sim/random.h"
#include "stoft/sim/robot_perception.h"
#include "stoft/sim/scoring.h"

namespace stoft::sim {
namespace {

using mjcf::num;
using mjcf::vec;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

bool positive(double x) { return std::isfinite(x) && x > 0.0; }



// The ball, the goal and their contacts, as MJCF for the biped scene (BipedSceneSpec's
// world_extras and contact_extras). `robot_geoms` are the robot's geoms the ball may touch.
void ball_scene(const SceneSpec& s, const std::vector<std::string>& robot_geoms,
                std::string* world, std::string* contacts) {
  const double r = s.ball.radius;
  const double inertia = s.ball.inertia();
  const double k = s.contact.stiffness;
  const std::string ball_solref = num(-k) + " " + num(-contact_damping(k, s.ball.restitution));
  const std::string post_solref =
      num(-k) + " " + num(-contact_damping(k, s.contact.post_restitution));
  const double mu = s.contact.ground_sliding_friction;
  const double roll = rolling_friction(s.ball);
  const double goal_yaw = std::atan2(-s.goal.normal.y(), -s.goal.normal.x());
  const double hw = 0.5 * s.goal.width;
  const double pr = s.post_radius;
  const double h = s.goal.height;
  std::ostringstream w;
  w << "    <body name=\"" << kBallBody << "\" pos=\"" << vec(s.ball_centre) << "\">\n"
    << "      <joint name=\"ball\" type=\"free\"/>\n"
    << "      <inertial pos=\"0 0 0\" mass=\"" << num(s.ball.mass) << "\" diaginertia=\""
    << num(inertia) << " " << num(inertia) << " " << num(inertia) << "\"/>\n"
    << "      <geom name=\"" << kBallGeom << "\" type=\"sphere\" size=\"" << num(r)
    << "\" rgba=\"0.95 0.95 0.95 1\" contype=\"0\" conaffinity=\"0\"/>\n"
    << "    </body>\n"
    << "    <body name=\"goal\" pos=\"" << vec(s.goal.centre) << "\" euler=\"0 0 " << num(goal_yaw)
    << "\">\n"
    << "      <geom name=\"post_left\" type=\"cylinder\" fromto=\"0 " << num(hw + pr) << " 0 0 "
    << num(hw + pr) << " " << num(h + 2 * pr) << "\" size=\"" << num(pr)
    << "\" rgba=\"1 1 1 1\" contype=\"0\" conaffinity=\"0\"/>\n"
    << "      <geom name=\"post_right\" type=\"cylinder\" fromto=\"0 " << num(-hw - pr) << " 0 0 "
    << num(-hw - pr) << " " << num(h + 2 * pr) << "\" size=\"" << num(pr)
    << "\" rgba=\"1 1 1 1\" contype=\"0\" conaffinity=\"0\"/>\n"
    << "      <geom name=\"bar\" type=\"cylinder\" fromto=\"0 " << num(-hw - 2 * pr) << " "
    << num(h + pr) << " 0 " << num(hw + 2 * pr) << " " << num(h + pr) << "\" size=\"" << num(pr)
    << "\" rgba=\"1 1 1 1\" contype=\"0\" conaffinity=\"0\"/>\n"
    << "    </body>\n";
  *world = w.str();
  std::ostringstream c;
  c << "    <pair geom1=\"" << kBallGeom << "\" geom2=\"" << kBipedGround << "\" condim=\"6\" friction=\""
    << num(mu) << " " << num(mu) << " " << num(s.contact.ground_torsional_friction) << " "
    << num(roll) << " " << num(roll) << "\" solref=\"" << ball_solref << "\"/>\n";
  for (const std::string& g : robot_geoms) {
    c << "    <pair geom1=\"" << kBallGeom << "\" geom2=\"" << g << "\" condim=\"3\" friction=\""
      << num(s.contact.foot_friction) << " " << num(s.contact.foot_friction)
      << " 0.005 0.0001 0.0001\" solref=\"" << ball_solref << "\"/>\n";
  }
  for (const char* post : {"post_left", "post_right", "bar"}) {
    c << "    <pair geom1=\"" << kBallGeom << "\" geom2=\"" << post
      << "\" condim=\"3\" friction=\"0.3 0.3 0.005 0.0001 0.0001\" solref=\"" << post_solref
      << "\"/>\n";
  }
  *contacts = c.str();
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

RobotKickResult run_robot_kick(const RobotKickConfig& input, MjcfCompiler& compiler,
                               std::ostream* log, const KickMpcObserver& on_mpc_solve,
                               EpisodeObserver* observer) {
  RobotKickResult out;
  FootKickResult& r = out.shot;
  r.measured_impact_speed = kNaN;
  r.measured_impact_time = kNaN;
  r.ball_speed_after = kNaN;
  r.ball_direction_error = kNaN;
  out.settle_time = kNaN;
  RobotKickConfig config = input;
  out.approach = config.approach;
  out.estimator = config.estimator;
  const FootKickConfig& kc = config.kick;
  r.angle = kc.angle;
  r.distance = kc.distance;
  r.planner = kc.planner;
  r.seed = kc.seed;
  std::string why;
  auto error = [&](const std::string& message) {
    r.outcome = Outcome::error;
    r.error = message;
    return out;
  };
  if (!config.validate(&why)) return error(why);

  // Noise, in a fixed order: the lab's, then the placement, then the sensors (their own stream).
  const planners::BallParams& nominal = kc.ball;
  r.restitution = nominal.restitution;
  r.rolling_deceleration = nominal.rolling_deceleration;
  r.sliding_friction = kc.contact.ground_sliding_friction;
  Eigen::Vector3d placement = Eigen::Vector3d::Zero();
  {
    Rng rng(kc.seed);
    if (kc.noise.enabled) {
      const NoiseParams& n = kc.noise;
      r.ball_offset.x() = truncated_normal(rng, 0.0, n.ball_position_sigma, 3.0);
      r.ball_offset.y() = truncated_normal(rng, 0.0, n.ball_position_sigma, 3.0);
      r.restitution = uniform(rng, nominal.restitution - n.restitution_spread,
                              nominal.restitution + n.restitution_spread);
      r.rolling_deceleration = nominal.rolling_deceleration *
                               uniform(rng, 1.0 - n.rolling_spread, 1.0 + n.rolling_spread);
      r.sliding_friction = uniform(rng, n.sliding_friction_lo, n.sliding_friction_hi);
      placement.x() = uniform(rng, -config.placement_spread, config.placement_spread);
      placement.y() = uniform(rng, -config.placement_spread, config.placement_spread);
    }
  }

  // The kick chain the controller plans with.
  planners::KickChainOptions chain = config.chain.apply(kc.chain_options());
  const auto planner = planners::make_kick_planner(kc.planner, chain, &why);
  if (!planner) return error(why);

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

  SceneSpec ball_spec;
  ball_spec.ball = nominal;
  ball_spec.ball.restitution = r.restitution;
  ball_spec.ball.rolling_deceleration = r.rolling_deceleration;
  ball_spec.contact = kc.contact;
  ball_spec.contact.ground_sliding_friction = r.sliding_friction;
  ball_spec.ball_centre = ball_true;
  ball_spec.goal = goal;
  // The ball may meet the strikers, the feet and the shanks.
  std::vector<std::string> robot_geoms;
  for (const char* side : {"left", "right"}) {
    robot_geoms.push_back(std::string(side) + "_toe_striker");
    robot_geoms.push_back(std::string(side) + "_inside_striker");
  }
  for (const auto& link : robot->links()) {
    const bool foot = link.name == model::foot_link_name(model::Side::left) ||
                      link.name == model::foot_link_name(model::Side::right);
    const bool shank = link.name.find("shank") != std::string::npos;
    if (!foot && !shank) continue;
    for (size_t i = 0; i < link.collisions.size(); ++i) {
      robot_geoms.push_back(link.name + "_" + std::to_string(i));
    }
  }
  BipedSceneSpec scene = config.scene;
  control::KickControlOptions& ko = config.options.controller.kick;
  scene.striker_radius = chain.swing.foot_radius;
  scene.toe_striker = ko.toe_striker;
  scene.inside_striker = ko.inside_striker;
  ball_scene(ball_spec, robot_geoms, &scene.world_extras, &scene.contact_extras);
  scene.keyframe_extras = vec(ball_true) + " 1 0 0 0";
  auto created = BipedSim::create(*robot, scene, &why, &compiler);
  if (!created) return error(why);
  BipedSim& sim = *created;
  const mjModel& m = sim.model();
  mjData& d = sim.data();

  // The robot's start: its kicking hip where the placement puts it (walk: further back).
  const int kick_leg = decision.choice.foot == planners::Foot::left ? 0 : 1;
  const Eigen::Vector3d hip_offset = sim.kinematics().hip_position(static_cast<model::Side>(kick_leg));
  Eigen::Vector3d base_start = ball_told - decision.ball_in_hip - hip_offset;
  if (config.approach == KickApproach::walk) base_start.x() -= config.approach_distance;
  base_start.head<2>() += config.start_offset;
  sim.set_standing_pose(scene.stand_hip_height, base_start.x(), base_start.y(), 0.0);

  Eigen::Vector3d com_offset;
  config.options.controller.estimator.kind = config.estimator;
  if (!control::configure_for_biped(*robot, sim.kinematics(), sim.joint_positions(),
                                    &config.options, &com_offset, &why)) {
    return error(why);
  }
  ko.planner = kc.planner;
  ko.chain = chain;
  auto biped = control::BipedController::create(sim.kinematics(), config.options, com_offset,
                                                &why, &*dynamics);
  if (!biped) return error(why);
  control::Controller& controller = biped->controller();
  const bool kf = config.estimator == control::EstimatorKind::kf;

  Rng sensor_rng(derive_seed(kc.seed, {4}));
  auto noisy = [&](double sigma) { return kf && sigma > 0.0 ? sigma * standard_normal(sensor_rng) : 0.0; };
  control::Measurements meas;
  auto sense = [&]() {
    const ImuReading imu = sim.imu();
    meas.time = sim.time();
    meas.imu_orientation = imu.orientation;
    meas.imu_angular_rate = imu.angular_velocity;
    meas.imu_acceleration = imu.acceleration;
    meas.q = sim.joint_positions();
    meas.qd = sim.joint_velocities();
    for (int i = 0; i < 3; ++i) {
      meas.imu_angular_rate(i) += noisy(config.sensor_noise.gyro);
      meas.imu_acceleration(i) += noisy(config.sensor_noise.accelerometer);
    }
    for (int j = 0; j < control::kJoints; ++j) {
      meas.q(j) += noisy(config.sensor_noise.encoder);
      meas.qd(j) += noisy(config.sensor_noise.encoder_rate);
    }
  };
  sense();
  meas.imu_acceleration =
      meas.imu_orientation.toRotationMatrix().transpose() * Eigen::Vector3d(0, 0, 9.81);
  control::BaseState truth = truth_state(sim);
  controller.reset(meas, truth);

  // MuJoCo ids.
  const int ball_joint = mj_name2id(&m, mjOBJ_JOINT, kBallBody);
  const int ball_geom = mj_name2id(&m, mjOBJ_GEOM, kBallGeom);
  if (ball_joint < 0 || ball_geom < 0) return error("scene: no ball");
  const int ball_qpos = m.jnt_qposadr[ball_joint];
  const int ball_dof = m.jnt_dofadr[ball_joint];
  // The impact is the kicking foot's first contact (its strikers and collision spheres).
  const std::string kick_side = kick_leg == 0 ? "left_" : "right_";
  std::vector<int> toucher_ids;
  for (const std::string& g : robot_geoms) {
    if (g.rfind(kick_side, 0) == 0 && g.find("shank") == std::string::npos) {
      toucher_ids.push_back(mj_name2id(&m, mjOBJ_GEOM, g.c_str()));
    }
  }
  auto ball_p = [&]() { return Eigen::Vector3d(d.qpos[ball_qpos], d.qpos[ball_qpos + 1], d.qpos[ball_qpos + 2]); };
  auto ball_v = [&]() { return Eigen::Vector3d(d.qvel[ball_dof], d.qvel[ball_dof + 1], d.qvel[ball_dof + 2]); };
  // The robot geom touching the ball (-1: none).
  auto toucher = [&]() {
    for (int i = 0; i < d.ncon; ++i) {
      const mjContact& c = d.contact[i];
      const int other = c.geom1 == ball_geom ? c.geom2 : c.geom2 == ball_geom ? c.geom1 : -1;
      if (other < 0 || c.dist >= 0.0) continue;
      if (std::find(toucher_ids.begin(), toucher_ids.end(), other) != toucher_ids.end()) return other;
    }
    return -1;
  };

  const double dt = config.options.controller.control_dt;
  const int substeps = static_cast<int>(std::lround(dt / scene.timestep));
  const long ticks = std::lround(config.timeout / dt);
  const double start_height = truth.position.z();
  const double start_yaw = control::rpy_from_rotation(truth.rotation).z();
  control::Command command;
  if (config.approach == KickApproach::walk) {
    command.walk = true;
    command.vx = config.approach_speed;
  }
  control::KickRequest request;
  request.id = 1;
  request.ball = ball_told;
  request.target = aim;
  request.impact_speed = config.impact_speed;
  request.style = config.style;
  const double request_time = config.approach == KickApproach::walk ? 0.0 : config.settle_time;
  if (log) write_log_header(*log);

  std::vector<double> solve_us;
  bool touched = false, released = false, ball_done = false;
  double impact_t = kNaN, done_t = kNaN, refused_t = kNaN;
  Eigen::Vector3d v_at_impact = Eigen::Vector3d::Zero();
  double calm_since = kNaN;
  double lift_t = kNaN;
  r.outcome = Outcome::timeout;
  const auto wall_start = std::chrono::steady_clock::now();
  long tick = 0;
  bool looked = kc.perception.mode != Perception::camera;
  for (; tick < ticks; ++tick) {
    const double t = tick * dt;
    if (!looked && t >= request_time) {
      // Perception::camera: the request carries the ball and the aim point the head camera
      // saw (robot_perception.h); ball_offset becomes the perceived ball's error.
      looked = true;
      RobotView view;
      if (!look_from_robot(m, d, ball_spec, kc.angle, kc.perception, derive_seed(kc.seed, {0x63616d}), &view,
                           &why)) {
        return error("perception: " + why);
      }
      if (!view.ball.found) return error("perception: the head camera sees no ball");
      if (!view.goal.found) return error("perception: the head camera sees no goal");
      request.ball = Eigen::Vector3d(view.ball.position.x(), view.ball.position.y(), nominal.radius);
      planners::Goal seen_goal = goal;
      seen_goal.centre = Eigen::Vector3d(view.goal.centre.x(), view.goal.centre.y(), 0.0);
      seen_goal.normal = view.goal.normal;
      request.target = planners::aim_point(nominal, seen_goal, planners::ShotType::ground);
      r.ball_offset = ball_true - request.ball;
      r.ball_offset.z() = 0.0;
    }
    command.kick = t >= request_time ? request : control::KickRequest{};
    truth = truth_state(sim);
    control::JointVector tau;
    controller.update(meas, kf ? nullptr : &truth, command, &tau);
    const control::ControllerReport& rep = controller.report();
    if (rep.mpc_solved) {
      solve_us.push_back(rep.mpc_solve_us);
      if (on_mpc_solve) on_mpc_solve(biped->planner(), t, rep.kick.phase, touched ? t - impact_t : kNaN);
    }
    sim.set_joint_torques(tau);
    const control::KickReport& kr = rep.kick;
    if (kr.phase == control::KickPhase::swing && std::isnan(lift_t)) lift_t = t;

    bool contact_now = false;
    bool impact_now = false;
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
      if (g >= 0 && !touched) {
        touched = true;
        impact_now = true;
        impact_t = sim.time();
        mjtNum vel[6];
        mj_objectVelocity(&m, &d, mjOBJ_GEOM, g, vel, 0);
        r.measured_impact_speed = Eigen::Vector3d(vel[3], vel[4], vel[5]).norm();
        r.measured_impact_time = std::isnan(lift_t) ? kNaN : sim.time() - lift_t;
        out.measured_impact_point = Eigen::Vector3d(d.geom_xpos[3 * g], d.geom_xpos[3 * g + 1], d.geom_xpos[3 * g + 2]);
        v_at_impact = truth_state(sim).velocity;
      }
      if (touched && g < 0 && !released) {
        released = true;
        const Eigen::Vector3d vb = ball_v();
        r.ball_speed_after = vb.norm();
        const Eigen::Vector3d& u = kr.decision.shot_direction;
        r.ball_direction_error =
            std::atan2(u.x() * vb.y() - u.y() * vb.x(), u.x() * vb.x() + u.y() * vb.y());
      }
      if (!ball_done) {
        if (const auto crossing = goal_crossing(goal, before, after)) {
          r.crossing_y = crossing->y;
          r.crossing_z = crossing->z;
          r.scored = crossing->scored;
          r.outcome = crossing->scored ? Outcome::scored
                      : std::abs(crossing->y) >= 0.5 * goal.width ? Outcome::wide
                                                                  : Outcome::over;
          ball_done = true;
        } else if (released && ball_v().norm() < kc.rest_speed) {
          r.outcome = Outcome::stopped;
          ball_done = true;
        }
      }
    }
    sense();

    const control::BaseState now = truth_state(sim);
    const Eigen::Vector3d rpy = control::rpy_from_rotation(now.rotation);
    const double tilt = std::acos(std::clamp(now.rotation(2, 2), -1.0, 1.0));
    out.max_heading_change = std::max(out.max_heading_change, std::abs(std::remainder(rpy.z() - start_yaw, 2.0 * M_PI)));
    if (touched) {
      out.peak_tilt_after = std::max(out.peak_tilt_after, tilt);
      out.velocity_disturbance = std::max(out.velocity_disturbance, (now.velocity - v_at_impact).head<2>().norm());
      const bool calm = tilt < 0.035 && now.velocity.head<2>().norm() < 0.05 &&
                        kr.phase != control::KickPhase::swing;
      if (calm && std::isnan(calm_since)) calm_since = sim.time();
      if (!calm) calm_since = kNaN;
      if (!std::isnan(calm_since) && sim.time() - calm_since > 0.3 && std::isnan(out.settle_time)) {
        out.settle_time = calm_since - impact_t;
      }
    }
    if (log) {
      std::ostream& o = *log;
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
        << (control::in_contact(rep.phase[0]) ? 1 : 0) << ',' << (control::in_contact(rep.phase[1]) ? 1 : 0);
      const Eigen::Vector3d* columns[] = {&fp, &fr, &fv, &fvr, &foot_rpy, &now.velocity, &rpy, &bp};
      for (const Eigen::Vector3d* v : columns) {
        for (int i = 0; i < 3; ++i) o << ',' << (*v)(i);
      }
      o << ',' << (contact_now ? 1 : 0) << ',' << (impact_now ? 1 : 0) << '\n';
    }

    if (now.position.z() < config.fall_height_fraction * start_height || tilt > config.max_tilt ||
        !now.position.allFinite()) {
      out.fell = true;
      out.fall_time = sim.time();
      ++tick;
      break;
    }
    if (kr.phase == control::KickPhase::done && std::isnan(done_t)) done_t = t;
    if (kr.phase == control::KickPhase::refused && std::isnan(refused_t)) refused_t = t;
    if (!std::isnan(refused_t) && t - refused_t >= 1.0) {
      out.stood_after = true;
      ++tick;
      break;
    }
    if (!std::isnan(done_t)) {
      if (!touched && !ball_done) {
        r.outcome = Outcome::missed_ball;
        ball_done = true;
      }
      if (t - done_t >= config.stand_after) out.stood_after = true;
      if (out.stood_after && ball_done) {
        ++tick;
        break;
      }
    }
  }
  if (observer) observer->finish(m, d);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  out.sim_time = tick * dt;
  out.realtime_factor = wall > 0.0 ? out.sim_time / wall : 0.0;
  r.sim_time = out.sim_time;
  for (int i = 0; i < mjNWARNING; ++i) r.warnings += d.warning[i].number;
  out.mpc_solve_us = percentiles(std::move(solve_us));

  const control::KickReport& kr = controller.report().kick;
  out.kick_phase = std::string(control::to_string(kr.phase));
  r.foot = kr.decision.choice.foot;
  r.style = kr.decision.choice.style;
  r.strategy_reason = kr.decision.choice.reason;
  r.plan_status = kr.plan_status;
  r.plan_reason = kr.reason;
  if (kr.phase == control::KickPhase::refused) {
    out.refusal = kr.reason;
    if (r.outcome == Outcome::timeout) r.outcome = Outcome::not_kicked;
  }
  r.planned_impact_speed = kr.planned_impact_speed;
  r.planned_impact_time = kr.planned_impact_time;
  r.swing_time = kr.planned_swing_time;
  out.planned_swing_time = kr.planned_swing_time;
  out.swing_duration = kr.single_support_time;
  out.single_support = kr.single_support_time;
  out.planned_impact_point = kr.planned_impact_point;
  if (touched) {
    out.impact_point_error = (out.measured_impact_point - kr.planned_impact_point).norm();
    out.impact_speed_error = kr.planned_impact_speed > 0.0
                                 ? std::abs(r.measured_impact_speed - kr.planned_impact_speed) /
                                       kr.planned_impact_speed
                                 : kNaN;
  } else {
    out.impact_point_error = out.impact_speed_error = kNaN;
  }
  r.predicted_ball_speed = kr.decision.ball_velocity.norm();
  out.plans = kr.plans;
  out.rejected_replans = kr.rejected_replans;
  out.max_plan_us = kr.max_plan_us;
  out.last_plan_us = kr.last_plan_us;
  if (r.outcome == Outcome::timeout && !touched && std::isnan(done_t)) r.outcome = Outcome::timeout;
  return out;
}

}  // namespace stoft::sim
