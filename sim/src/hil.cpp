#include "stoft/sim/hil.h"

#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <cerrno>
#include <cstring>

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <memory>
#include <sstream>

#include "stoft/control/so3.h"
#include "stoft/model/fail.h"
#include "stoft/runtime/imu.h"
#include "stoft/runtime/protocol.h"
#include "stoft/runtime/runtime.h"
#include "stoft/runtime/transport.h"
#include "stoft/sim/random.h"

namespace stoft::sim {
namespace {

using runtime::CanFrame;
using runtime::FrameStatus;
using runtime::JointConfig;
using runtime::MotorCommand;
using runtime::SpecialFrame;

bool parse_value(const std::string& text, double* out) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

struct Motor {
  bool enabled = false;
  bool has_command = false;
  MotorCommand command;
  double command_time = -1.0;
  double zero = 0.0;  // set-zero frames shift the reported position
  bool silent = false;
};

struct Delayed {
  double release = 0.0;
  int bus = 0;
  CanFrame frame;
};

timespec to_timespec(double s) {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(std::floor(s));
  ts.tv_nsec = std::min(999999999L, static_cast<long>((s - std::floor(s)) * 1e9));
  return ts;
}

// A damping command: no stiffness, no feed-forward, some damping (to the quantization).
bool is_damping(const MotorCommand& c, const JointConfig& j) {
  const double kp_step = runtime::quantization_step(j.ranges.kp, runtime::kGainBits);
  const double t_step = runtime::quantization_step(j.ranges.torque, runtime::kTorqueBits);
  const double kd_step = runtime::quantization_step(j.ranges.kd, runtime::kGainBits);
  return c.kp <= 0.5 * kp_step && std::abs(c.torque) <= t_step && c.kd >= 0.5 * kd_step;
}

// Within the robot's limits: feed-forward inside the motor's torque limit, and a position
// target inside the soft limits whenever it has stiffness to act on (one code of slack each).
bool within_limits(const MotorCommand& c, const JointConfig& j) {
  const double t_step = runtime::quantization_step(j.ranges.torque, runtime::kTorqueBits);
  const double p_step = runtime::quantization_step(j.ranges.position, runtime::kPositionBits);
  const double kp_step = runtime::quantization_step(j.ranges.kp, runtime::kGainBits);
  if (std::abs(c.torque) > j.torque_limit + t_step) return false;
  if (!j.ranges.kp.contains(c.kp) || !j.ranges.kd.contains(c.kd)) return false;
  if (c.kp > 0.5 * kp_step) {
    const double a = j.motor_position(j.soft_limits.min), b = j.motor_position(j.soft_limits.max);
    if (c.position < std::min(a, b) - p_step || c.position > std::max(a, b) + p_step) return false;
  }
  return true;
}

}  // namespace

bool HilFaults::validate(std::string* why) const {
  for (const auto& [name, p] : {std::pair<const char*, double>{"loss", loss}, {"malformed", malformed}}) {
    if (!std::isfinite(p) || p < 0.0 || p > 1.0) return fail(why, std::string("--faults: ") + name + ": a rate in [0, 1]");
  }
  for (const auto& [name, v] : {std::pair<const char*, double>{"delay_ms", delay_ms}, {"jitter_ms", jitter_ms}}) {
    if (!std::isfinite(v) || v < 0.0 || v > 1000.0) return fail(why, std::string("--faults: ") + name + ": ms in [0, 1000]");
  }
  for (const Silent& s : silent) {
    if (!std::isfinite(s.time) || s.time < 0.0) return fail(why, "--faults: silent: time must be >= 0");
  }
  for (const BusOff& b : bus_off) {
    if (!std::isfinite(b.time) || b.time < 0.0) return fail(why, "--faults: busoff: time must be >= 0");
  }
  if (!std::isfinite(bus_off_ms) || bus_off_ms < 0.0) return fail(why, "--faults: bus_off_ms: must be >= 0");
  return true;
}

std::optional<HilFaults> parse_faults(const std::string& spec, const runtime::RuntimeConfig& robot,
                                      std::string* why) {
  HilFaults f;
  std::stringstream items(spec);
  std::string item;
  auto bad = [why](const std::string& item, const std::string& reason) {
    fail(why, "--faults: '" + item + "': " + reason);
    return std::nullopt;
  };
  while (std::getline(items, item, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    const auto at = item.find('@');
    if (item.rfind("busoff", 0) == 0 && (eq == std::string::npos || eq > at) && at != std::string::npos) {
      // busoff@T or busoff=BUS@T
      HilFaults::BusOff b;
      if (item.compare(0, 7, "busoff@") != 0) return bad(item, "expected busoff@T or busoff=BUS@T");
      if (!parse_value(item.substr(7), &b.time)) return bad(item, "expected a time in seconds after '@'");
      f.bus_off.push_back(b);
      continue;
    }
    if (eq == std::string::npos) return bad(item, "expected KEY=VALUE");
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    if (key == "silent" || key == "busoff") {
      const auto a = value.find('@');
      double t = 0.0;
      if (a == std::string::npos || !parse_value(value.substr(a + 1), &t)) return bad(item, "expected NAME@T");
      const std::string name = value.substr(0, a);
      if (key == "silent") {
        int joint = -1;
        for (int s = 0; s < model::kBipedDofs; ++s) {
          if (robot.joints[s].name == name) joint = s;
        }
        if (joint < 0) return bad(item, "unknown joint '" + name + "'");
        f.silent.push_back({joint, t});
      } else {
        int bus = -1;
        for (size_t b = 0; b < robot.buses.size(); ++b) {
          if (robot.buses[b] == name) bus = static_cast<int>(b);
        }
        if (bus < 0) return bad(item, "unknown bus '" + name + "'");
        f.bus_off.push_back({bus, t});
      }
      continue;
    }
    double v = 0.0;
    if (!parse_value(value, &v)) return bad(item, "expected a number");
    if (key == "loss") f.loss = v;
    else if (key == "delay_ms") f.delay_ms = v;
    else if (key == "jitter_ms") f.jitter_ms = v;
    else if (key == "malformed") f.malformed = v;
    else if (key == "busoff_ms") f.bus_off_ms = v;
    else return bad(item, "unknown fault (loss, delay_ms, jitter_ms, malformed, silent, busoff, busoff_ms)");
  }
  if (!f.validate(why)) return std::nullopt;
  return f;
}

bool HilConfig::validate(std::string* why) const {
  if (!robot.validate(why) || !faults.validate(why)) return false;
  if (!std::isfinite(duration) || duration <= 0.0 || duration > 3600.0) return fail(why, "--duration: expected seconds in (0, 3600]");
  if (!std::isfinite(measure_from) || measure_from < 0.0 || !std::isfinite(measure_to) ||
      (measure_to >= 0.0 && measure_to <= measure_from)) {
    return fail(why, "--measure: expected FROM,TO seconds with 0 <= FROM < TO");
  }
  if (std::abs(robot.rate_hz * scene.timestep - 1.0) > 1e-9) {
    return fail(why, "config: loop.rate_hz: the emulator steps at 1 / scene timestep (1000 Hz)");
  }
  return true;
}

namespace {

// Per fault: the first damping command each joint received after the fault.
struct Watch {
  double time = 0.0;
  int bus = -1;  // bus-off: the dead bus
  std::array<double, model::kBipedDofs> first_damping{};
};

// One run of the emulated robot (run_hil): the world, the motors, the faults and the counts, and
// the steps of each 1 ms period in the order they happen.
class Emulator {
 public:
  Emulator(const HilConfig& input, BipedSim sim)
      : input_(input), robot_(input.robot), faults_(input.faults), sim_(std::move(sim)),
        rng_(derive_seed(input.seed, {13})) {}

  // Opens the transport and the IMU stream and takes the real-time settings; false with *why.
  bool open(std::string* why);
  // The 1 ms loop until the run ends, then the summary.
  HilResult run(const std::atomic<bool>* stop);

 private:
  void inject_faults(double tr);
  void serve_bus(int bus, double t, double tr);
  void serve_frame(int bus, const CanFrame& f, double t, double tr);
  void answer(int bus, int s, double t);
  void emit(int bus, const CanFrame& f, double t);
  void note_damping(int s, double tr);
  // One physics step under the motors' torques; false when the run ends here (a fall under
  // control, or a state that is no longer finite).
  bool step_physics(double t);
  void measure(const BaseState& b, const Eigen::Matrix3d& R, double run_t);
  void send_imu(long step, double t);
  void release_delayed(double t);
  void summarize();
  HilDamping damping_of(const Watch& w, size_t k) const;

  const HilConfig& input_;
  const runtime::RuntimeConfig& robot_;
  const HilFaults& faults_;
  BipedSim sim_;
  Rng rng_;
  HilResult r_;
  std::unique_ptr<runtime::Transport> transport_;
  runtime::ImuSocket imu_;
  std::array<Motor, model::kBipedDofs> motors_{};
  std::array<bool, model::kBipedDofs> damped_{};
  std::deque<Delayed> delayed_;
  std::vector<CanFrame> rx_ = std::vector<CanFrame>(256);
  std::vector<Watch> watches_;
  std::vector<bool> bus_off_sent_;
  std::vector<double> bus_dead_until_;
  double start_height_ = 0.0;
  bool physics_ = false;
  double phys0_ = 0.0;  // wall seconds (from the loop's start) of the physics start
  Eigen::Vector3d vel_sum_ = Eigen::Vector3d::Zero();
  long vel_n_ = 0;
  double x_from_ = 0.0;
  bool x_from_set_ = false;
  model::JointVector tau_joint_ = model::JointVector::Zero();
  model::JointVector tau_motor_ = model::JointVector::Zero();
  runtime::ImuSample sample_;
};

bool Emulator::open(std::string* why) {
  sim_.set_standing_pose(robot_.stand_hip_height);
  const int buses = static_cast<int>(robot_.buses.size());
  std::vector<runtime::UdpBusPorts> ports;
  for (int b = 0; b < buses; ++b) {
    ports.push_back({robot_.buses[static_cast<size_t>(b)], robot_.robot_port + b, robot_.runtime_port + b});
  }
  transport_ = runtime::make_udp_transport(robot_.udp_host, ports);
  if (!transport_->start(why)) return false;
  if (!imu_.open_sender(robot_.udp_host, robot_.imu_port, why)) return false;
  if (input_.realtime) {
    if (::mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
      r_.warnings.push_back(std::string("mlockall failed: ") + std::strerror(errno));
    }
    sched_param p{};
    p.sched_priority = std::max(1, robot_.realtime_priority - 1);
    if (::sched_setscheduler(0, SCHED_FIFO, &p) != 0) {
      r_.warnings.push_back(std::string("SCHED_FIFO not permitted (") + std::strerror(errno) +
                            "): the emulator may fall behind real time on a loaded machine");
    }
  }
  start_height_ = sim_.base_state().position.z();
  bus_off_sent_.assign(faults_.bus_off.size(), false);
  bus_dead_until_.assign(static_cast<size_t>(buses), -1.0);
  for (const auto& s : faults_.silent) {
    Watch w;
    w.time = s.time;
    w.first_damping.fill(-1.0);
    watches_.push_back(w);
  }
  for (const auto& b : faults_.bus_off) {
    Watch w;
    w.time = b.time;
    w.bus = b.bus;
    w.first_damping.fill(-1.0);
    watches_.push_back(w);
  }
  return true;
}

HilResult Emulator::run(const std::atomic<bool>* stop) {
  const double dt = input_.scene.timestep;
  const double wall0 = runtime::monotonic_seconds();
  double next = wall0;
  for (long step = 0;; ++step) {
    next += dt;
    const timespec deadline = to_timespec(next);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
    }
    const double now = runtime::monotonic_seconds();
    const double lag = now - next;
    r_.max_lag_ms = std::max(r_.max_lag_ms, 1e3 * lag);
    if (lag > dt) ++r_.late_steps;
    if (lag > 0.05) next = now;  // far behind: resynchronise rather than run a burst
    const double t = now - wall0;
    const double tr = physics_ ? t - phys0_ : -1.0;  // fault time axis
    if (t >= input_.duration || (stop && stop->load())) break;

    inject_faults(tr);
    for (int bus = 0; bus < static_cast<int>(robot_.buses.size()); ++bus) serve_bus(bus, t, tr);
    // The replies leave now, before the physics step: a motor answers within microseconds, and
    // a reply held back for the step may miss the runtime's next tick.
    transport_->flush();

    if (!physics_ && std::all_of(motors_.begin(), motors_.end(), [](const Motor& m) { return m.enabled; })) {
      physics_ = true;
      phys0_ = t;
      r_.started = true;
    }
    if (physics_ && !step_physics(t)) break;
    send_imu(step, t);
    release_delayed(t);
    transport_->flush();
    if (physics_ && std::none_of(motors_.begin(), motors_.end(), [](const Motor& m) { return m.enabled; })) {
      r_.ended_by_runtime = true;
      break;
    }
  }
  summarize();
  return r_;
}

void Emulator::inject_faults(double tr) {
  if (!physics_) return;
  for (const auto& s : faults_.silent) {
    if (tr >= s.time && !motors_[s.joint].silent) {
      motors_[s.joint].silent = true;
      ++r_.silent_events;
    }
  }
  for (size_t i = 0; i < faults_.bus_off.size(); ++i) {
    const auto& b = faults_.bus_off[i];
    if (tr >= b.time && !bus_off_sent_[i]) {
      bus_off_sent_[i] = true;
      ++r_.bus_off_events;
      bus_dead_until_[static_cast<size_t>(b.bus)] = tr + 1e-3 * faults_.bus_off_ms;
      CanFrame e;
      e.error = true;
      e.id = runtime::kCanErrorBusOff;
      e.length = 8;
      transport_->send(b.bus, e);  // the controller reports it locally, bus or no bus
    }
  }
}

void Emulator::serve_bus(int bus, double t, double tr) {
  const bool dead = physics_ && tr < bus_dead_until_[static_cast<size_t>(bus)];
  for (;;) {
    const int n = transport_->receive(bus, rx_.data(), static_cast<int>(rx_.size()));
    if (n == 0) break;
    for (int i = 0; i < n; ++i) {
      if (dead) continue;
      ++r_.frames_received;
      if (faults_.loss > 0.0 && uniform01(rng_) < faults_.loss) {
        ++r_.lost;
        continue;
      }
      serve_frame(bus, rx_[static_cast<size_t>(i)], t, tr);
    }
  }
}

// A frame that reached its motor: special frames change its mode, commands are checked against
// the limits and applied in motor mode, and the motor answers unless silent or disabled.
void Emulator::serve_frame(int bus, const CanFrame& f, double t, double tr) {
  const int s = robot_.joint_of(bus, f.id);
  if (s < 0 || f.error) {
    ++r_.rejected;
    return;
  }
  const JointConfig& j = robot_.joints[s];
  Motor& m = motors_[s];
  const SpecialFrame special = runtime::special_frame(f);
  if (special != SpecialFrame::none) {
    ++r_.special_frames;
    if (special == SpecialFrame::enter_motor_mode) m.enabled = true;
    if (special == SpecialFrame::exit_motor_mode) {
      m.enabled = false;
      m.has_command = false;
      return;  // no reply on exit
    }
    if (special == SpecialFrame::set_zero) m.zero = j.motor_position(sim_.joint_positions()(s));
  } else {
    MotorCommand c;
    if (runtime::unpack_command(f, j.ranges, j.motor_id, &c) != FrameStatus::ok) {
      ++r_.rejected;
      return;
    }
    ++r_.commands;
    if (!within_limits(c, j)) ++r_.commands_out_of_range;
    if (!m.enabled) return;  // firmware ignores commands outside motor mode
    m.command = c;
    m.has_command = true;
    m.command_time = t;
    if (physics_ && is_damping(c, j)) note_damping(s, tr);
  }
  if (m.silent || !m.enabled) return;
  answer(bus, s, t);
}

void Emulator::note_damping(int s, double tr) {
  if (r_.all_damped_time < 0.0) {
    damped_[s] = true;
    if (std::all_of(damped_.begin(), damped_.end(), [](bool b) { return b; })) r_.all_damped_time = tr;
  }
  for (Watch& w : watches_) {
    if (tr >= w.time && w.first_damping[s] < 0.0) w.first_damping[s] = tr;
  }
}

// The motor's reply (position, velocity, torque), garbled at the configured rate.
void Emulator::answer(int bus, int s, double t) {
  const JointConfig& j = robot_.joints[s];
  runtime::MotorReply reply;
  reply.motor_id = static_cast<std::uint8_t>(j.motor_id);
  reply.position = j.motor_position(sim_.joint_positions()(s)) - motors_[s].zero;
  reply.velocity = j.motor_velocity(sim_.joint_velocities()(s));
  reply.torque = tau_motor_(s);
  CanFrame out;
  runtime::pack_reply(reply, j.ranges, robot_.master_id, &out);
  if (faults_.malformed > 0.0 && uniform01(rng_) < faults_.malformed) {
    ++r_.malformed;
    switch (static_cast<int>(uniform01(rng_) * 3.0)) {
      case 0: out.length = static_cast<std::uint8_t>(uniform01(rng_) < 0.5 ? 5 : 8); break;
      case 1: out.data[0] = static_cast<std::uint8_t>(200 + static_cast<int>(uniform01(rng_) * 50)); break;
      default: out.id = robot_.master_id + 1 + static_cast<std::uint32_t>(uniform01(rng_) * 100); break;
    }
  }
  emit(bus, out, t);
}

// A reply leaves now, later (delay and jitter), or never (loss).
void Emulator::emit(int bus, const CanFrame& f, double t) {
  if (faults_.loss > 0.0 && uniform01(rng_) < faults_.loss) {
    ++r_.lost;
    return;
  }
  if (faults_.delay_ms > 0.0 || faults_.jitter_ms > 0.0) {
    const double d = 1e-3 * (faults_.delay_ms + (faults_.jitter_ms > 0.0 ? uniform(rng_, 0.0, faults_.jitter_ms) : 0.0));
    delayed_.push_back({t + d, bus, f});
    ++r_.delayed;
    return;
  }
  transport_->send(bus, f);
  ++r_.replies_sent;
}

bool Emulator::step_physics(double t) {
  for (int s = 0; s < model::kBipedDofs; ++s) {
    const JointConfig& j = robot_.joints[s];
    Motor& m = motors_[s];
    if (m.has_command && t - m.command_time > input_.firmware_timeout) {
      m.has_command = false;
      ++r_.firmware_timeouts;
    }
    double tau = 0.0;
    if (m.enabled && m.has_command) {
      const double p = j.motor_position(sim_.joint_positions()(s)) - m.zero;
      const double v = j.motor_velocity(sim_.joint_velocities()(s));
      tau = m.command.kp * (m.command.position - p) + m.command.kd * (m.command.velocity - v) + m.command.torque;
      tau = std::clamp(tau, -j.torque_limit, j.torque_limit);
    }
    tau_motor_(s) = tau;
    tau_joint_(s) = j.joint_torque(tau);
  }
  sim_.set_joint_torques(tau_joint_);
  sim_.step();
  r_.run_time = sim_.time();
  const BaseState b = sim_.base_state();
  const Eigen::Matrix3d R = b.orientation.normalized().toRotationMatrix();
  const double run_t = sim_.time();
  measure(b, R, run_t);
  const double tilt = std::acos(std::clamp(R(2, 2), -1.0, 1.0));
  if (!r_.fell && (b.position.z() < 0.6 * start_height_ || tilt > robot_.max_tilt || !b.position.allFinite())) {
    r_.fell = true;
    r_.fall_time = run_t;
    // A fall under control ends the run; after the runtime's damping it is its shutdown,
    // and the motors are served until they leave motor mode.
    if (r_.all_damped_time < 0.0 || !b.position.allFinite()) return false;
  }
  return true;
}

// The mean heading-frame velocities and the distance travelled, inside the window.
void Emulator::measure(const BaseState& b, const Eigen::Matrix3d& R, double run_t) {
  if (run_t < input_.measure_from || (input_.measure_to >= 0.0 && run_t > input_.measure_to)) return;
  const double yaw = control::rpy_from_rotation(R).z();
  const Eigen::Vector3d v = control::rot_z(yaw).transpose() * b.linear_velocity;
  vel_sum_ += Eigen::Vector3d(v.x(), v.y(), (R * b.angular_velocity).z());
  ++vel_n_;
  if (!x_from_set_) {
    x_from_ = b.position.x();
    x_from_set_ = true;
  }
  r_.distance_x = b.position.x() - x_from_;
}

void Emulator::send_imu(long step, double t) {
  const ImuReading reading = sim_.imu();
  sample_.sequence = static_cast<std::uint32_t>(step);
  sample_.time = t;
  sample_.orientation = reading.orientation;
  sample_.angular_rate = reading.angular_velocity;
  // Before the first step MuJoCo's accelerometer reads nothing: at rest it is gravity.
  sample_.acceleration = physics_ ? reading.acceleration
                                  : Eigen::Vector3d(reading.orientation.toRotationMatrix().transpose() *
                                                    Eigen::Vector3d(0.0, 0.0, 9.81));
  if (imu_.send(sample_)) ++r_.imu_sent;
}

void Emulator::release_delayed(double t) {
  while (!delayed_.empty() && delayed_.front().release <= t) {
    transport_->send(delayed_.front().bus, delayed_.front().frame);
    ++r_.replies_sent;
    delayed_.pop_front();
  }
}

void Emulator::summarize() {
  if (vel_n_ > 0) {
    const Eigen::Vector3d mean = vel_sum_ / static_cast<double>(vel_n_);
    r_.mean_vx = mean.x();
    r_.mean_vy = mean.y();
    r_.mean_yaw_rate = mean.z();
  }
  for (size_t k = 0; k < watches_.size(); ++k) r_.damping.push_back(damping_of(watches_[k], k));
}

// The damping latency of fault k (the silent motors first, then the bus-offs; header).
HilDamping Emulator::damping_of(const Watch& w, size_t k) const {
  HilDamping d;
  std::ostringstream name;
  if (k < faults_.silent.size()) {
    name << "silent " << robot_.joints[faults_.silent[k].joint].name << "@" << w.time;
  } else {
    name << "busoff " << robot_.buses[static_cast<size_t>(w.bus)] << "@" << w.time;
  }
  d.fault = name.str();
  d.expiry = w.time + robot_.watchdog;
  d.already_damped = r_.all_damped_time >= 0.0 && r_.all_damped_time < w.time;
  double live_last = -1.0, dead_last = -1.0;
  bool live_all = true, dead_all = true;
  for (int s = 0; s < model::kBipedDofs; ++s) {
    const bool on_dead = robot_.joints[s].bus == w.bus;
    const double f = w.first_damping[s];
    if (on_dead) {
      if (f < 0.0) dead_all = false;
      dead_last = std::max(dead_last, f);
    } else {
      if (f < 0.0) {
        live_all = false;
      } else {
        ++d.joints_damped;
      }
      live_last = std::max(live_last, f);
    }
  }
  if (!d.already_damped && live_all && live_last >= 0.0) d.latency_ms = 1e3 * (live_last - d.expiry);
  if (!d.already_damped && w.bus >= 0 && dead_all && dead_last >= 0.0) {
    d.dead_bus_latency_ms = 1e3 * (dead_last - d.expiry);
  }
  return d;
}

}  // namespace

std::optional<HilResult> run_hil(const HilConfig& input, const std::atomic<bool>* stop, std::string* why) {
  if (!input.validate(why)) return std::nullopt;
  BipedSceneSpec scene = input.scene;
  scene.urdf_path = input.robot.urdf;
  auto created = BipedSim::create(scene, why);
  if (!created) return std::nullopt;
  Emulator emulator(input, std::move(*created));
  if (!emulator.open(why)) return std::nullopt;
  return emulator.run(stop);
}

}  // namespace stoft::sim
