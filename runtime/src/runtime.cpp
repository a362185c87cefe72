#include "stoft/runtime/runtime.h"

#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <sstream>

#include "stoft/model/description.h"
#include "stoft/model/fail.h"

namespace stoft::runtime {
namespace {

constexpr int kRxCapacity = 256;

timespec to_timespec(double s) {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(std::floor(s));
  ts.tv_nsec = static_cast<long>((s - std::floor(s)) * 1e9);
  if (ts.tv_nsec >= 1000000000L) {
    ts.tv_sec += 1;
    ts.tv_nsec -= 1000000000L;
  }
  return ts;
}

double smoothstep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

double toward(double value, double target, double step) {
  return value + std::clamp(target - value, -step, step);
}

}  // namespace

double monotonic_seconds() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

bool RuntimeOptions::validate(std::string* why) const {
  if (transport != "udp" && transport != "socketcan") {
    return fail(why, "--transport: expected udp or socketcan, got '" + transport + "'");
  }
  if (!std::isfinite(duration) || duration < 0.0 || duration > 86400.0) {
    return fail(why, "--duration: expected seconds in [0, 86400]");
  }
  return true;
}

Runtime::Runtime(const RuntimeConfig& config, const RuntimeOptions& options)
    : config_(config), options_(options), safety_(SafetyLimits{}) {}

Runtime::~Runtime() {
  if (started_ && !shut_down_) shutdown();
  operator_server_.stop();
}

std::unique_ptr<Runtime> Runtime::create(const RuntimeConfig& config, const RuntimeOptions& options,
                                         std::string* why) {
  if (!config.validate(why) || !options.validate(why)) return nullptr;
  std::unique_ptr<Runtime> r(new Runtime(config, options));
  const auto robot = model::RobotDescription::load_file(config.urdf, why);
  if (!robot) return nullptr;
  r->kinematics_ = model::BipedKinematics::create(*robot, why);
  if (!r->kinematics_) return nullptr;
  r->q_stand_ = model::standing_pose(r->kinematics_->geometry(), config.stand_hip_height);
  for (int s = 0; s < model::kBipedDofs; ++s) {
    if (!config.joints[s].soft_limits.contains(r->q_stand_(s))) {
      fail(why, "config: joints." + config.joints[s].name + ".soft_limits: excludes the stand pose (" +
                    std::to_string(r->q_stand_(s)) + " rad)");
      return nullptr;
    }
  }
  const auto srb = model::srb_parameters(*robot, r->q_stand_, why);
  if (!srb) return nullptr;
  r->mass_ = srb->mass;
  control::BipedControllerOptions bo;
  bo.controller = config.controller;
  bo.mpc = config.mpc;
  bo.controller.control_dt = 1.0 / config.rate_hz;
  bo.controller.estimator.kind = control::EstimatorKind::kf;
  bo.controller.external_mpc = options.mpc_thread;
  // The robot's kick chain (the simulated robot kick plans with the same).
  bo.controller.kick.chain = control::RobotKickChain{}.apply(bo.controller.kick.chain);
  Eigen::Vector3d com_offset;
  if (!control::configure_for_biped(*robot, *r->kinematics_, r->q_stand_, &bo, &com_offset, why)) return nullptr;
  // The leg dynamics give the kick swing its inverse-dynamics feed-forward.
  r->dynamics_ = model::LegDynamics::create(*robot, why);
  if (!r->dynamics_) return nullptr;
  r->biped_ = control::BipedController::create(*r->kinematics_, bo, com_offset, why, &*r->dynamics_);
  if (!r->biped_) return nullptr;
  if (options.mpc_thread) r->mpc_ = std::make_unique<MpcWorker>(r->biped_->planner());
  r->period_ = 1.0 / config.rate_hz;

  SafetyLimits limits;
  limits.watchdog = config.watchdog;
  limits.watchdog_asks = std::max(1, static_cast<int>(std::lround(config.watchdog * config.rate_hz)));
  limits.max_tilt = config.max_tilt;
  for (int s = 0; s < model::kBipedDofs; ++s) {
    const JointConfig& j = config.joints[s];
    limits.soft_limits[s] = j.soft_limits;
    limits.velocity_limit[s] = j.velocity_limit;
    // The reply quantizes the applied torque: two codes of slack above the limit.
    limits.torque_limit[s] = std::abs(j.joint_torque(j.torque_limit)) +
                             2.0 * std::abs(j.joint_torque(quantization_step(j.ranges.torque, kTorqueBits)));
  }
  r->safety_ = SafetyMonitor(limits);

  const int buses = static_cast<int>(config.buses.size());
  r->motor_slot_.assign(static_cast<size_t>(buses), std::vector<int>(256, -1));
  for (int s = 0; s < model::kBipedDofs; ++s) {
    r->motor_slot_[static_cast<size_t>(config.joints[s].bus)][config.joints[s].motor_id] = s;
  }
  r->rx_.resize(kRxCapacity);
  if (options.transport == "udp") {
    std::vector<UdpBusPorts> ports;
    for (int b = 0; b < buses; ++b) {
      ports.push_back(UdpBusPorts{config.buses[static_cast<size_t>(b)], config.runtime_port + b, config.robot_port + b});
    }
    r->transport_ = make_udp_transport(config.udp_host, ports);
  } else {
    std::vector<SocketCanBus> can;
    for (const std::string& name : config.buses) can.push_back(SocketCanBus{name, config.master_id});
    r->transport_ = make_socketcan_transport(can);
  }
  if (options.keep_log) {
    const double seconds = options.duration > 0.0 ? options.duration + 1.0 : 600.0;
    r->log_.resize(static_cast<size_t>(std::min(seconds, 3600.0) * config.rate_hz));
  }
  return r;
}

void Runtime::receive(double t) {
  for (int bus = 0; bus < transport_->bus_count(); ++bus) {
    const std::vector<int>& slots = motor_slot_[static_cast<size_t>(bus)];
    auto ranges_of = [&](std::uint8_t id) -> const MotorRanges* {
      const int s = slots[id];
      return s < 0 ? nullptr : &config_.joints[s].ranges;
    };
    for (;;) {
      const int n = transport_->receive(bus, rx_.data(), kRxCapacity);
      if (n == 0) break;
      for (int i = 0; i < n; ++i) {
        const CanFrame& f = rx_[static_cast<size_t>(i)];
        if (f.error) {
          ++report_.error_frames;
          if (is_bus_off(f)) {
            ++report_.bus_off;
            safety_.trip(Fault::bus_off, -1, t);
          }
          continue;
        }
        MotorReply reply;
        const FrameStatus status = unpack_reply(f, config_.master_id, ranges_of, &reply);
        switch (status) {
          case FrameStatus::ok: ++report_.replies.ok; break;
          case FrameStatus::wrong_length: ++report_.replies.wrong_length; continue;
          case FrameStatus::unknown_id: ++report_.replies.unknown_id; continue;
          case FrameStatus::out_of_range: ++report_.replies.out_of_range; continue;
          default: ++report_.replies.other; continue;
        }
        const int s = slots[reply.motor_id];
        const JointConfig& j = config_.joints[s];
        q_(s) = j.joint_position(reply.position);
        qd_(s) = j.joint_velocity(reply.velocity);
        tau_measured_(s) = j.joint_torque(reply.torque);
        replied_[s] = true;
        reply_time_[s] = t;
        safety_.reply(s, t);
      }
    }
  }
  ImuSample sample;
  if (imu_socket_.receive_latest(&sample)) {
    imu_ = sample;
    imu_seen_ = true;
    ++report_.imu_samples;
    safety_.imu_sample(t);
  }
}

// What the controller reads at t: the newest IMU sample and the joints' last replies.
control::Measurements Runtime::measurements(double t) const {
  control::Measurements m;
  m.time = t;
  m.imu_orientation = imu_.orientation;
  m.imu_angular_rate = imu_.angular_rate;
  m.imu_acceleration = imu_.acceleration;
  m.q = q_;
  m.qd = qd_;
  return m;
}

void Runtime::send_special(SpecialFrame kind) {
  for (int s = 0; s < model::kBipedDofs; ++s) {
    CanFrame f;
    pack_special(kind, config_.joints[s].motor_id, &f);
    transport_->send(config_.joints[s].bus, f);
  }
  transport_->flush();
}

bool Runtime::open_io(std::string* why) {
  if (!transport_->start(why)) return false;
  if (!imu_socket_.open_receiver(config_.udp_host, config_.imu_port, why)) return false;
  return !options_.operator_port || operator_server_.start(config_.operator_port, why);
}

void Runtime::enter_realtime() {
  if (!options_.realtime) {
    report_.warnings.push_back("--no-realtime: no mlockall, no SCHED_FIFO");
    return;
  }
  if (::mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    report_.warnings.push_back(std::string("mlockall failed (errno ") + std::to_string(errno) + ", " +
                               std::strerror(errno) + "): memory may page");
  }
  sched_param p{};
  p.sched_priority = config_.realtime_priority;
  if (::sched_setscheduler(0, SCHED_FIFO, &p) != 0) {
    report_.warnings.push_back(std::string("SCHED_FIFO not permitted (errno ") + std::to_string(errno) +
                               ", " + std::strerror(errno) + "): the loop runs at normal priority");
  }
}

// Enter motor mode until each motor has replied once and the IMU has sent a sample (re-sent
// every 10 ms); false naming the first silent motor, or the IMU, after enable_timeout.
bool Runtime::enable_motors(std::string* why) {
  double last_send = -1.0;
  for (;;) {
    const double t = monotonic_seconds() - t0_wall_;
    receive(t);
    const bool all = std::all_of(replied_.begin(), replied_.end(), [](bool b) { return b; });
    if (all && imu_seen_) return true;
    if (t > config_.enable_timeout) {
      for (int s = 0; s < model::kBipedDofs; ++s) {
        if (!replied_[s]) {
          const JointConfig& j = config_.joints[s];
          std::ostringstream m;
          m << "motor " << j.name << " (" << config_.buses[static_cast<size_t>(j.bus)] << " id "
            << j.motor_id << ") did not reply within " << config_.enable_timeout << " s";
          return fail(why, m.str());
        }
      }
      return fail(why, "imu: no sample on port " + std::to_string(config_.imu_port) + " within " +
                           std::to_string(config_.enable_timeout) + " s");
    }
    if (last_send < 0.0 || t - last_send >= 0.01) {
      for (int s = 0; s < model::kBipedDofs; ++s) {
        if (replied_[s]) continue;
        CanFrame f;
        pack_special(SpecialFrame::enter_motor_mode, config_.joints[s].motor_id, &f);
        transport_->send(config_.joints[s].bus, f);
      }
      transport_->flush();
      last_send = t;
    }
    const timespec pause{0, 1000000};
    nanosleep(&pause, nullptr);
  }
}

// The robot as the motors and the IMU first read it: every joint inside its soft limits and the
// base no more tilted than safety.max_tilt_deg, or the runtime refuses to move it.
bool Runtime::check_start_pose(std::string* why) const {
  for (int s = 0; s < model::kBipedDofs; ++s) {
    const JointConfig& j = config_.joints[s];
    if (!j.soft_limits.contains(q_(s))) {
      std::ostringstream m;
      m << "joint " << j.name << " at " << q_(s) << " rad is outside its soft limits [" << j.soft_limits.min
        << ", " << j.soft_limits.max << "]: refusing to start";
      return fail(why, m.str());
    }
  }
  const double tilt = std::acos(std::clamp(imu_.orientation.toRotationMatrix()(2, 2), -1.0, 1.0));
  if (tilt > config_.max_tilt) {
    return fail(why, "imu: base tilted " + std::to_string(tilt * 180.0 / M_PI) + " deg, past safety.max_tilt_deg");
  }
  return true;
}

void Runtime::plan_stand_up() {
  q_start_ = q_;
  // Each foot carries half the weight at the stand pose, base upright: tau = -J^T u with
  // u = (0, 0, m g / 2). Taken at the target, not the measured pose, so that a sagging leg
  // does not tilt the torque with it.
  control::BipedLegKinematics legs(*kinematics_);
  const Eigen::Vector3d u(0.0, 0.0, 0.5 * mass_ * 9.81);
  for (int leg = 0; leg < control::kLegCount; ++leg) {
    control::FootKinematics fk;
    legs.foot(leg, control::leg_joints(q_stand_, leg), &fk);
    gravity_tau_.segment<control::kLegJoints>(control::kLegJoints * leg) = -fk.jacobian.topRows<3>().transpose() * u;
  }
  // The ramp takes stand_time for a move of kStandRampScale or more, proportionally less for a
  // smaller one: a robot already standing hands over to the controller at once rather than
  // carry its weight on the PD while the feed-forward ramps in.
  stand_duration_ = config_.stand_time * std::min(1.0, (q_stand_ - q_start_).cwiseAbs().maxCoeff() / kStandRampScale);
}

bool Runtime::start_mpc(std::string* why) {
  if (!mpc_) return true;
  // Below the tick (and below the emulated robot's motors, one below the tick).
  std::string warning;
  if (!mpc_->start(options_.realtime ? std::max(1, config_.realtime_priority - 2) : 0, &warning,
                   options_.mpc_thread_init)) {
    return fail(why, warning);
  }
  if (!warning.empty()) report_.warnings.push_back(warning);
  return true;
}

bool Runtime::start(std::string* why) {
  if (!open_io(why)) return false;
  enter_realtime();
  started_ = true;
  t0_wall_ = monotonic_seconds();
  // From here a refusal leaves motor mode on every motor before it returns.
  if (!enable_motors(why) || !check_start_pose(why)) {
    shutdown();
    return false;
  }
  plan_stand_up();
  if (!start_mpc(why)) {
    shutdown();
    return false;
  }
  const double t = monotonic_seconds() - t0_wall_;
  stand_start_ = t;
  last_t_ = t;
  safety_.begin(t);
  return true;
}

void Runtime::apply(const OperatorCommand& c, double t) {
  switch (c.action) {
    case OperatorAction::stand:
      target_.walk = false;
      target_.vx = target_.vy = target_.yaw_rate = 0.0;
      break;
    case OperatorAction::walk:
      target_.walk = true;
      target_.vx = c.vx;
      target_.vy = c.vy;
      target_.yaw_rate = c.yaw_rate;
      break;
    case OperatorAction::kick:
      target_.kick = control::KickRequest{};
      target_.kick.id = ++kick_id_;
      target_.kick.ball = c.ball;
      target_.kick.target = c.target;
      break;
    case OperatorAction::stop: begin_end(t); break;
    case OperatorAction::estop: safety_.trip(Fault::estop, -1, t); break;
  }
}

void Runtime::begin_end(double t) {
  if (end_at_ >= 0.0) return;
  end_at_ = t + kEndDamping;
  safety_.trip(Fault::none, -1, t);
}

// The command ramps at the configured accelerations; `stand` first brings the speeds to zero,
// then leaves walking.
void Runtime::shape_command(double dt) {
  const double dv = config_.max_acceleration * dt, dw = config_.max_yaw_acceleration * dt;
  if (target_.walk) command_.walk = true;
  command_.vx = toward(command_.vx, target_.vx, dv);
  command_.vy = toward(command_.vy, target_.vy, dv);
  command_.yaw_rate = toward(command_.yaw_rate, target_.yaw_rate, dw);
  if (!target_.walk && command_.vx == 0.0 && command_.vy == 0.0 && command_.yaw_rate == 0.0) {
    command_.walk = false;
  }
  command_.kick = target_.kick;
}

void Runtime::tick(double t) {
  const double dt = std::max(0.0, t - last_t_);
  last_t_ = t;
  receive(t);
  OperatorCommand c;
  if (operator_server_.poll(&c)) apply(c, t);
  if (run_start_ >= 0.0) {
    while (next_script_ < options_.script.size() && run_start_ + options_.script[next_script_].time <= t) {
      apply(options_.script[next_script_++], t);
      ++report_.script_commands;
    }
  }
  const Eigen::Matrix3d R = imu_.orientation.toRotationMatrix();
  const double tilt = std::acos(std::clamp(R(2, 2), -1.0, 1.0));
  safety_.check(t, q_, qd_, tau_measured_, tilt);
  if (safety_.mode() == Mode::standing_up && t - stand_start_ >= stand_duration_) {
    // Hand over: the estimator starts from the feet on flat ground under a level base.
    const control::Measurements m = measurements(t);
    control::BipedLegKinematics legs(*kinematics_);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int leg = 0; leg < control::kLegCount; ++leg) {
      control::FootKinematics fk;
      legs.foot(leg, control::leg_joints(q_, leg), &fk);
      mean += 0.5 * (R * fk.position);
    }
    control::BaseState initial;
    initial.rotation = R;
    initial.position = -mean;
    biped_->controller().reset(m, initial);
    safety_.stood_up();
    run_start_ = t;
    report_.stand_up_done = t;
  }
  if (safety_.mode() == Mode::running) {
    shape_command(dt);
    const control::Measurements m = measurements(t);
    control::JointVector tau;
    control::Controller& controller = biped_->controller();
    if (mpc_) {
      if (const MpcResult* solved = mpc_->take()) {
        controller.set_wrenches(solved->result);
        mpc_age_us_.add(1e6 * (t - solved->request_time));
      }
    }
    controller.update(m, nullptr, command_, &tau);
    if (mpc_ && controller.mpc_requested()) mpc_->submit(controller.mpc_request(), t);
    tau_ = tau;
    if (command_.walk && command_.vx == target_.vx) {
      vx_sum_ += biped_->controller().estimator().state().velocity.x();
      ++vx_n_;
    }
  }
  send_commands(t);

  if (log_size_ < log_.size()) {
    LogRecord& r = log_[log_size_++];
    const control::BaseState& est = biped_->controller().estimator().state();
    r.t = static_cast<float>(t);
    r.period_us = r.compute_us = 0.0f;
    r.vx_command = static_cast<float>(command_.vx);
    r.est_x = static_cast<float>(est.position.x());
    r.est_y = static_cast<float>(est.position.y());
    r.est_z = static_cast<float>(est.position.z());
    r.est_vx = static_cast<float>(est.velocity.x());
    r.imu_ax = static_cast<float>(imu_.acceleration.x());
    r.imu_az = static_cast<float>(imu_.acceleration.z());
    r.imu_pitch_rate = static_cast<float>(imu_.angular_rate.y());
    r.mode = static_cast<std::uint8_t>(safety_.mode());
    const control::ControllerReport& cr = biped_->controller().report();
    r.kick_phase = static_cast<std::uint8_t>(cr.kick.phase);
    r.nonfinite_torques = 0;
    for (int s = 0; s < model::kBipedDofs; ++s) r.nonfinite_torques += !std::isfinite(cr.torque_unclipped(s));
    for (int s = 0; s < model::kBipedDofs; ++s) {
      r.q[s] = static_cast<float>(q_(s));
      r.tau[s] = static_cast<float>(tau_(s));
      r.tau_measured[s] = static_cast<float>(tau_measured_(s));
    }
    pending_record_ = &r;
  }
}

void Runtime::send_commands(double t) {
  const Mode mode = safety_.mode();
  if (mode == Mode::enabling || mode == Mode::stopped) return;
  const double stand = stand_duration_ > 0.0 ? smoothstep((t - stand_start_) / stand_duration_) : 1.0;
  const double blend = run_start_ < 0.0 ? 0.0
                       : config_.blend_time <= 0.0 ? 1.0
                                                   : std::clamp((t - run_start_) / config_.blend_time, 0.0, 1.0);
  for (int s = 0; s < model::kBipedDofs; ++s) {
    const JointConfig& j = config_.joints[s];
    double q_des = q_(s), kp = 0.0, kd = config_.damping_kd, tau = 0.0;
    if (mode == Mode::standing_up) {
      q_des = q_start_(s) + stand * (q_stand_(s) - q_start_(s));
      kp = j.kp;
      kd = j.kd;
      tau = stand * gravity_tau_(s);
      tau_(s) = tau;
    } else if (mode == Mode::running) {
      q_des = q_stand_(s);
      kp = (1.0 - blend) * j.kp;
      kd = (1.0 - blend) * j.kd;
      tau = (1.0 - blend) * gravity_tau_(s) + blend * tau_(s);
    }
    q_des = std::clamp(q_des, j.soft_limits.min, j.soft_limits.max);
    MotorCommand m;
    m.position = j.motor_position(q_des);
    m.velocity = 0.0;
    m.kp = j.motor_gain(kp);
    m.kd = j.motor_gain(kd);
    m.torque = std::clamp(j.motor_torque(tau), -j.torque_limit, j.torque_limit);
    if (m.torque != j.motor_torque(tau)) ++report_.commands_clamped;
    CanFrame f;
    if (pack_command(m, j.ranges, j.motor_id, &f)) ++report_.commands_clamped;
    // A motor answers every command. When the last tick's answer is missing (a frame lost
    // either way), the command goes out twice, so that a lossy bus needs far more losses in a
    // row to starve the watchdog; a motor that is really silent trips it all the same.
    const bool overdue = t - reply_time_[s] > 1.5 * period_;
    for (int copy = 0; copy < (overdue ? 2 : 1); ++copy) {
      if (transport_->send(j.bus, f)) {
        ++report_.commands_sent;
      } else {
        ++report_.send_failures;
      }
    }
    if (overdue) ++report_.commands_repeated;
    safety_.asked(s, t);
  }
  transport_->flush();
}

void Runtime::run(const std::atomic<bool>* stop_flag) {
  double next = t0_wall_ + last_t_;
  double last_wake = next;
  bool first = true;
  for (;;) {
    next += period_;
    const timespec deadline = to_timespec(next);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
    }
    const double wake = monotonic_seconds();
    if (wake - next > period_) {
      // Fell behind by whole periods: skip those deadlines rather than run a burst.
      const long missed = static_cast<long>(std::floor((wake - next) / period_));
      next += static_cast<double>(missed) * period_;
      stats_.missed(missed);
    }
    const double t = wake - t0_wall_;
    if (stop_flag && stop_flag->load(std::memory_order_relaxed) && end_at_ < 0.0) {
      safety_.trip(Fault::signal, -1, t);
      begin_end(t);
    }
    if (options_.duration > 0.0 && t >= options_.duration) begin_end(t);
    tick(t);
    const double done = monotonic_seconds();
    if (!first) {
      stats_.record((wake - last_wake) * 1e6, (done - wake) * 1e6, done > next + period_);
      if (pending_record_) {
        pending_record_->period_us = static_cast<float>((wake - last_wake) * 1e6);
        pending_record_->compute_us = static_cast<float>((done - wake) * 1e6);
      }
    }
    pending_record_ = nullptr;
    first = false;
    last_wake = wake;
    if (end_at_ >= 0.0 && t >= end_at_) break;
  }
  shutdown();
}

void Runtime::shutdown() {
  if (shut_down_ || !transport_) return;
  for (int i = 0; i < 3; ++i) {
    send_special(SpecialFrame::exit_motor_mode);
    const timespec pause{0, 1000000};
    nanosleep(&pause, nullptr);
  }
  if (mpc_) mpc_->stop();
  safety_.stop();
  shut_down_ = true;
  operator_server_.stop();
}

RuntimeReport Runtime::report() const {
  RuntimeReport r = report_;
  r.duration = last_t_;
  r.ticks = stats_.ticks();
  r.period_us = stats_.period();
  r.compute_us = stats_.compute();
  r.overruns = stats_.overruns();
  r.missed_deadlines = stats_.missed_deadlines();
  r.fault = safety_.fault();
  r.fault_joint = safety_.fault_joint() >= 0 ? config_.joints[safety_.fault_joint()].name : "";
  r.fault_time = safety_.fault_time();
  r.mode = safety_.mode();
  for (int b = 0; b < transport_->bus_count(); ++b) r.malformed_datagrams += transport_->counters(b).malformed_datagrams;
  r.imu_refused = imu_socket_.refused();
  r.operator_commands = operator_server_.received();
  r.operator_refused = operator_server_.refused();
  r.mpc_thread = mpc_ != nullptr;
  if (mpc_ && !mpc_->running()) r.mpc = mpc_->stats();
  r.mpc_age_us = mpc_age_us_.summary();
  {
    const control::KickReport& k = biped_->controller().report().kick;
    r.kick_phase = std::string(control::to_string(k.phase));
    r.kick_reason = k.reason;
    r.kick_plans = k.plans;
  }
  r.mean_vx_estimate = vx_n_ > 0 ? vx_sum_ / static_cast<double>(vx_n_) : 0.0;
  return r;
}

void Runtime::write_log(std::ostream& out) const {
  out << "t,mode,kick_phase,nonfinite_torques,period_us,compute_us,vx_command,est_x,est_y,est_z,est_vx,imu_ax,imu_az,imu_pitch_rate";
  for (int s = 0; s < model::kBipedDofs; ++s) out << ",q_" << model::joint_name(s);
  for (int s = 0; s < model::kBipedDofs; ++s) out << ",tau_" << model::joint_name(s);
  for (int s = 0; s < model::kBipedDofs; ++s) out << ",measured_tau_" << model::joint_name(s);
  out << '\n';
  for (size_t i = 0; i < log_size_; ++i) {
    const LogRecord& r = log_[i];
    out << r.t << ',' << to_string(static_cast<Mode>(r.mode)) << ','
        << control::to_string(static_cast<control::KickPhase>(r.kick_phase)) << ',' << int{r.nonfinite_torques} << ',' << r.period_us << ',' << r.compute_us << ','
        << r.vx_command << ',' << r.est_x << ',' << r.est_y << ',' << r.est_z << ',' << r.est_vx << ',' << r.imu_ax << ',' << r.imu_az << ',' << r.imu_pitch_rate;
    for (float v : r.q) out << ',' << v;
    for (float v : r.tau) out << ',' << v;
    for (float v : r.tau_measured) out << ',' << v;
    out << '\n';
  }
}

}  // namespace stoft::runtime
