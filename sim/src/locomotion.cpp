#include "stoft/sim/locomotion.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <sstream>

#include "stoft/control/so3.h"
#include "sensing.h"
#include "stoft/sim/random.h"
#include "stoft/model/fail.h"

namespace stoft::sim {
namespace {



void write_header(std::ostream& out) {
  out << "t,x,y,z,roll,pitch,yaw,vx,vy,vz,wx,wy,wz,est_x,est_y,est_z,est_vx,est_vy,est_vz,"
         "ref_x,ref_y,ref_z,ref_yaw";
  for (const char* leg : {"l", "r"}) {
    for (const char* k : {"foot_x", "foot_y", "foot_z", "foot_ref_x", "foot_ref_y", "foot_ref_z"}) {
      out << ',' << leg << '_' << k;
    }
    out << ',' << leg << "_contact";
    for (const char* k : {"fx", "fy", "fz", "mx", "my", "mz"}) out << ',' << leg << '_' << k;
  }
  for (int j = 0; j < model::kBipedDofs; ++j) out << ",tau_" << model::joint_name(j);
  out << ",push_x,push_y\n";
}

}  // namespace

Percentiles percentiles(std::vector<double> samples) {
  Percentiles p;
  p.count = static_cast<int>(samples.size());
  if (samples.empty()) return p;
  std::sort(samples.begin(), samples.end());
  auto at = [&samples](double q) {
    const size_t i = static_cast<size_t>(std::floor(q * static_cast<double>(samples.size() - 1)));
    return samples[i];
  };
  p.median = at(0.5);
  p.p99 = at(0.99);
  p.max = samples.back();
  return p;
}

control::BaseState truth_state(const BipedSim& sim) {
  const BaseState b = sim.base_state();
  control::BaseState s;
  s.position = b.position;
  s.rotation = b.orientation.normalized().toRotationMatrix();
  s.velocity = b.linear_velocity;
  s.angular_velocity = s.rotation * b.angular_velocity;
  return s;
}

std::string_view to_string(LocomotionScenario scenario) {
  return scenario == LocomotionScenario::stand ? "stand" : "walk";
}

std::optional<LocomotionScenario> locomotion_scenario_from_string(std::string_view name) {
  if (name == "stand") return LocomotionScenario::stand;
  if (name == "walk") return LocomotionScenario::walk;
  return std::nullopt;
}

bool PushSpec::validate(std::string* why) const {
  if (!std::isfinite(force) || force < 0.0 || force > 2000.0) {
    return fail(why, "push.force: must be in [0, 2000] N");
  }
  if (force == 0.0) return true;
  if (!std::isfinite(duration) || duration <= 0.0) return fail(why, "push.duration: must be > 0 s");
  if (!std::isfinite(period) || period < duration) {
    return fail(why, "push.period: must be finite and >= the duration");
  }
  return true;
}

bool SensorNoise::validate(std::string* why) const {
  for (double v : {gyro, accelerometer, encoder, encoder_rate}) {
    if (!std::isfinite(v) || v < 0.0) return fail(why, "noise: every sigma must be finite and >= 0");
  }
  return true;
}

bool LocomotionConfig::validate(std::string* why) const {
  for (double v : {vx, vy, yaw_rate}) {
    if (!std::isfinite(v)) return fail(why, "command: vx, vy, yaw_rate must be finite");
  }
  if (!std::isfinite(duration) || duration <= 0.0 || duration > 3600.0) {
    return fail(why, "duration: must be in (0, 3600] s");
  }
  if (!push.validate(why) || !noise.validate(why) || !scene.validate(why)) return false;
  if (!options.validate(why)) return false;
  if (std::abs(scene.timestep - options.controller.control_dt) > 1e-12) {
    return fail(why, "scene.timestep: must equal the controller's control_dt");
  }
  if (!std::isfinite(settle_time) || settle_time < 0.0) return fail(why, "settle_time: must be >= 0");
  if (!std::isfinite(recovery_tilt) || recovery_tilt <= 0.0) {
    return fail(why, "recovery_tilt: must be > 0");
  }
  return true;
}

namespace {

// Mean swing, stance and double-support times from the gait's contact flags, each phase
// counted from its first complete occurrence (a stance only after that leg's first lift-off).
struct GaitTiming {
  void update(const control::Gait& gait, double dt) {
    for (int i = 0; i < 2; ++i) {
      since[i] += dt;
      const bool c = control::in_contact(gait.phase(i));
      if (c != was_contact[i]) {
        if (was_contact[i]) {
          if (seen_lift[i]) { stance_sum += since[i]; ++stance_n; }
          seen_lift[i] = true;
        } else {
          swing_sum += since[i];
          ++swing_n;
        }
        since[i] = 0.0;
        was_contact[i] = c;
      }
    }
    const bool both = was_contact[0] && was_contact[1];
    double_since += dt;
    if (both != was_double) {
      if (was_double && swing_n > 0) { double_sum += double_since; ++double_n; }
      double_since = 0.0;
      was_double = both;
    }
  }
  void record(LocomotionResult* r) const {
    r->swing_time = swing_n ? swing_sum / swing_n : 0.0;
    r->stance_time = stance_n ? stance_sum / stance_n : 0.0;
    r->double_support_time = double_n ? double_sum / double_n : 0.0;
    r->steps = swing_n;
  }

  std::array<bool, 2> was_contact{true, true};
  std::array<double, 2> since{0.0, 0.0};
  bool was_double = true;
  double double_since = 0.0;
  double swing_sum = 0.0, stance_sum = 0.0, double_sum = 0.0;
  int swing_n = 0, stance_n = 0, double_n = 0;
  std::array<bool, 2> seen_lift{false, false};
};

// The torso pushes (PushSpec: the k-th from t = (k + 1) period, its direction turned by 45
// degrees from a random start each push) and the response to the one whose window is open,
// from its onset to the next one's: peak tilt and velocity error, and the recovery time (until
// the tilt stays below recovery_tilt).
struct PushResponse {
  PushResponse(const PushSpec& push, double recovery_tilt, double dt, double angle0, LocomotionResult* r)
      : spec(push), recovery_tilt(recovery_tilt), dt(dt), angle0(angle0), r(*r) {}

  // The push at time t (zero outside a push), opening its window at its first tick.
  Eigen::Vector2d at(double t) {
    if (!(spec.force > 0.0 && t >= spec.period)) return Eigen::Vector2d::Zero();
    const double phase = std::fmod(t, spec.period);
    if (phase >= spec.duration) return Eigen::Vector2d::Zero();
    const long k = std::lround(std::floor(t / spec.period)) - 1;
    const double angle = angle0 + 0.25 * std::numbers::pi * static_cast<double>(k);
    if (k != last_push) {
      close_window(t);
      ++r.pushes;
      last_push = k;
      window_start = t;
      last_exceeded = -1.0;
    }
    return spec.force * Eigen::Vector2d(std::cos(angle), std::sin(angle));
  }
  // The body at the end of the tick at time t, against the commanded velocity (world frame).
  void track(double t, const control::BaseState& now, const Eigen::Vector3d& wanted, double tilt) {
    if (window_start < 0.0) return;
    const double error = (now.velocity - wanted).head<2>().norm();
    r.push_peak_tilt = std::max(r.push_peak_tilt, tilt);
    r.push_peak_velocity_error = std::max(r.push_peak_velocity_error, error);
    if (tilt >= recovery_tilt) last_exceeded = t + dt;
  }
  bool open() const { return window_start >= 0.0; }
  void close_window(double end) {
    if (window_start < 0.0) return;
    // last_exceeded: the end of the last tick the tilt was at or above recovery_tilt (< 0: none).
    const bool recovered = last_exceeded < end - 0.5 * dt;
    const double recovery = !recovered            ? end - window_start
                            : last_exceeded < 0.0 ? 0.0
                                                  : last_exceeded - window_start;
    if (!recovered) ++unrecovered;
    recovery_sum += recovery;
    r.push_recovery_max = std::max(r.push_recovery_max, recovery);
    window_start = -1.0;
  }

  const PushSpec& spec;
  const double recovery_tilt, dt, angle0;
  LocomotionResult& r;
  long last_push = -1;
  double window_start = -1.0, last_exceeded = -1.0;
  double recovery_sum = 0.0;
  int unrecovered = 0;
};

// The body after each step: the mean velocities after settle_time (heading frame), the
// estimate's error (kf), the tilt and the push response, and whether it fell (too low, or tilted
// past the limit: the angle between trunk z and world z).
struct BodyTracker {
  BodyTracker(const LocomotionConfig& config, double start_height, bool kf, LocomotionResult* r)
      : config(config), start_height(start_height), kf(kf), r(*r) {}

  bool fell_after(double t, const control::BaseState& now, const control::Controller& controller,
                  const control::Command& command, PushResponse* pushes) {
    const double yaw = control::rpy_from_rotation(now.rotation).z();
    if (t >= config.settle_time) {
      const Eigen::Vector3d v = control::rot_z(yaw).transpose() * now.velocity;
      velocity_sum += Eigen::Vector3d(v.x(), v.y(), now.angular_velocity.z());
      ++velocity_n;
    }
    if (kf) {
      r.max_estimate_error = std::max(r.max_estimate_error,
                                      (controller.estimator().state().position - now.position).norm());
    }
    const double tilt = std::acos(std::clamp(now.rotation(2, 2), -1.0, 1.0));
    r.max_tilt = std::max(r.max_tilt, tilt);
    if (pushes->open()) {
      pushes->track(t, now, control::rot_z(yaw) * Eigen::Vector3d(command.vx, command.vy, 0.0), tilt);
    }
    if (now.position.z() < config.fall_height_fraction * start_height || tilt > config.max_tilt ||
        !now.position.allFinite()) {
      r.fell = true;
      return true;
    }
    return false;
  }
  void record_mean_velocity() {
    if (velocity_n == 0) return;
    const Eigen::Vector3d mean = velocity_sum / static_cast<double>(velocity_n);
    r.mean_vx = mean.x();
    r.mean_vy = mean.y();
    r.mean_yaw_rate = mean.z();
  }

  const LocomotionConfig& config;
  const double start_height;
  const bool kf;
  LocomotionResult& r;
  Eigen::Vector3d velocity_sum = Eigen::Vector3d::Zero();
  long velocity_n = 0;
};

// The command at time t: it ramps in at 0.5 m/s^2 (and 1 rad/s^2) so that a fast command is a
// start, not a jolt.
void ramp_command(const LocomotionConfig& config, double t, control::Command* command) {
  const double ramp_v = std::min(1.0, 0.5 * t / std::max({std::abs(config.vx), std::abs(config.vy), 0.05}));
  const double ramp_w = std::min(1.0, t / std::max(std::abs(config.yaw_rate), 0.05));
  command->vx = config.vx * ramp_v;
  command->vy = config.vy * ramp_v;
  command->yaw_rate = config.yaw_rate * ramp_w;
}

// One row of the log (write_header's columns).
void write_row(std::ostream& out, double t, const control::BaseState& truth,
               const control::ControllerReport& rep, const control::JointVector& tau,
               const Eigen::Vector2d& push) {
  const Eigen::Vector3d rpy = control::rpy_from_rotation(truth.rotation);
  out << t;
  const Eigen::Vector3d* columns[] = {&truth.position,         &rpy,
                                      &truth.velocity,         &truth.angular_velocity,
                                      &rep.estimate.position,  &rep.estimate.velocity,
                                      &rep.position_reference};
  for (const Eigen::Vector3d* v : columns) {
    for (int i = 0; i < 3; ++i) out << ',' << (*v)(i);
  }
  out << ',' << rep.yaw_reference;
  for (int leg = 0; leg < 2; ++leg) {
    for (int i = 0; i < 3; ++i) out << ',' << rep.foot_position[leg](i);
    for (int i = 0; i < 3; ++i) out << ',' << rep.foot_reference[leg](i);
    out << ',' << (control::in_contact(rep.phase[leg]) ? 1 : 0);
    for (int i = 0; i < 6; ++i) out << ',' << rep.wrench[leg](i);
  }
  for (int j = 0; j < model::kBipedDofs; ++j) out << ',' << tau(j);
  out << ',' << push.x() << ',' << push.y() << '\n';
}

// The run's warnings: pushes not recovered, a clipped command or torques, failed MPC solves,
// a run too short to measure the mean velocities.
void add_warnings(const LocomotionConfig& config, const PushResponse& pushes, bool command_clipped,
                  long ticks, LocomotionResult* r) {
  if (pushes.unrecovered > 0) {
    std::ostringstream w;
    w << pushes.unrecovered << " of " << r->pushes << " pushes not recovered (tilt below "
      << config.recovery_tilt << " rad) before the next push or the run's end";
    r->warnings.push_back(w.str());
  }
  if (command_clipped) {
    std::ostringstream w;
    const control::ControllerOptions& o = config.options.controller;
    w << "command clipped to the limits |vx| <= " << o.max_vx << ", |vy| <= " << o.max_vy
      << ", |yaw_rate| <= " << o.max_yaw_rate;
    r->warnings.push_back(w.str());
  }
  if (r->torque_clipped_ticks > 0) {
    std::ostringstream w;
    w << "joint torques clipped at the actuator limits in " << r->torque_clipped_ticks << " of "
      << ticks << " ticks";
    r->warnings.push_back(w.str());
  }
  if (r->mpc_failures > 0) {
    std::ostringstream w;
    w << r->mpc_failures << " MPC solves failed (the previous wrenches were held)";
    r->warnings.push_back(w.str());
  }
  if (config.settle_time >= r->duration) {
    r->warnings.push_back("the run ended before settle_time: mean velocities are not measured");
  }
}

}  // namespace

std::optional<LocomotionResult> run_locomotion(const LocomotionConfig& input, std::ostream* log,
                                               std::string* why,
                                               const MpcSolveObserver& on_mpc_solve) {
  LocomotionConfig config = input;
  if (!config.validate(why)) return std::nullopt;
  const auto robot = model::RobotDescription::load_file(config.scene.urdf_path, why);
  if (!robot) return std::nullopt;
  auto created = BipedSim::create(*robot, config.scene, why);
  if (!created) return std::nullopt;
  BipedSim& sim = *created;
  sim.set_standing_pose(config.scene.stand_hip_height);

  Eigen::Vector3d com_offset;
  if (!control::configure_for_biped(*robot, sim.kinematics(), sim.joint_positions(),
                                    &config.options, &com_offset, why)) {
    return std::nullopt;
  }
  auto biped = control::BipedController::create(sim.kinematics(), config.options, com_offset, why);
  if (!biped) return std::nullopt;
  control::Controller& controller = biped->controller();
  const bool kf = config.options.controller.estimator.kind == control::EstimatorKind::kf;

  Sensors sensors(sim, config.noise, kf, config.seed);
  const control::Measurements& m = sensors.meas;
  sensors.sense_at_rest();
  control::BaseState truth = truth_state(sim);
  controller.reset(m, truth);

  LocomotionResult r;
  r.scenario = config.scenario;
  const double dt = config.options.controller.control_dt;
  const long ticks = std::lround(config.duration / dt);
  const double start_height = truth.position.z();
  PushResponse pushes(config.push, config.recovery_tilt, dt,
                      uniform(sensors.rng, 0.0, 2.0 * std::numbers::pi), &r);
  std::vector<double> solve_us;
  solve_us.reserve(static_cast<size_t>(ticks / config.options.controller.mpc_every + 16));
  if (log) write_header(*log);

  GaitTiming gait;
  BodyTracker body{config, start_height, kf, &r};
  // The requested command beyond the limits (the ramp reaches it later, or never in a short run).
  const control::ControllerOptions& limits = config.options.controller;
  bool command_clipped = config.scenario == LocomotionScenario::walk &&
                         (std::abs(config.vx) > limits.max_vx || std::abs(config.vy) > limits.max_vy ||
                          std::abs(config.yaw_rate) > limits.max_yaw_rate);
  control::Command command;
  command.walk = config.scenario == LocomotionScenario::walk;

  const auto wall_start = std::chrono::steady_clock::now();
  long tick = 0;
  for (; tick < ticks; ++tick) {
    const double t = tick * dt;
    ramp_command(config, t, &command);

    truth = truth_state(sim);
    control::JointVector tau;
    controller.update(m, kf ? nullptr : &truth, command, &tau);
    const control::ControllerReport& rep = controller.report();
    command_clipped = command_clipped || rep.command_clipped;
    if (rep.mpc_solved) {
      solve_us.push_back(rep.mpc_solve_us);
      if (!rep.mpc_ok) ++r.mpc_failures;
      if (on_mpc_solve) on_mpc_solve(biped->planner(), t);
    }
    if (rep.clipped) ++r.torque_clipped_ticks;
    sim.set_joint_torques(tau);
    const Eigen::Vector2d push = pushes.at(t);
    sim.set_base_wrench(Eigen::Vector3d(push.x(), push.y(), 0.0));
    if (log) write_row(*log, t, truth, rep, tau, push);

    sim.step();
    sensors.sense();
    gait.update(controller.gait(), dt);

    if (body.fell_after(t, truth_state(sim), controller, command, &pushes)) {
      r.fall_time = sim.time();
      ++tick;
      break;
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  r.duration = tick * dt;
  pushes.close_window(r.duration);
  if (r.pushes > 0) r.push_recovery_mean = pushes.recovery_sum / r.pushes;
  r.realtime_factor = wall > 0.0 ? r.duration / wall : 0.0;
  body.record_mean_velocity();
  const control::Command& applied = controller.report().command;
  r.commanded_vx = command.walk ? applied.vx : 0.0;
  r.commanded_vy = command.walk ? applied.vy : 0.0;
  r.commanded_yaw_rate = command.walk ? applied.yaw_rate : 0.0;
  r.mpc_solve_us = percentiles(std::move(solve_us));
  gait.record(&r);
  add_warnings(config, pushes, command_clipped, tick, &r);
  return r;
}

}  // namespace stoft::sim
