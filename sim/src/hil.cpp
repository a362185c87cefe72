#include "stoft/sim/hil.h"

#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <cerrno>
#include <cstring>

#include <algorithm>
#include <cmath>
#include <deque>
#include <sstream>

#include "stoft/control/so3.h"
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

bool fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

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

std::optional<HilResult> run_hil(const HilConfig& input, const std::atomic<bool>* stop, std::string* why) {
  if (!input.validate(why)) return std::nullopt;
  const runtime::RuntimeConfig& robot = input.robot;
  const HilFaults& faults = input.faults;
  BipedSceneSpec scene = input.scene;
  scene.urdf_path = robot.urdf;
  auto created = BipedSim::create(scene, why);
  if (!created) return std::nullopt;
  BipedSim& sim = *created;
  sim.set_standing_pose(robot.stand_hip_height);

  const int buses = static_cast<int>(robot.buses.size());
  std::vector<runtime::UdpBusPorts> ports;
  for (int b = 0; b < buses; ++b) {
    ports.push_back({robot.buses[static_cast<size_t>(b)], robot.robot_port + b, robot.runtime_port + b});
  }
  auto transport = runtime::make_udp_transport(robot.udp_host, ports);
  if (!transport->start(why)) return std::nullopt;
  runtime::ImuSocket imu;
  if (!imu.open_sender(robot.udp_host, robot.imu_port, why)) return std::nullopt;

  Rng rng(derive_seed(input.seed, {13}));
  HilResult r;
  if (input.realtime) {
    if (::mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
      r.warnings.push_back(std::string("mlockall failed: ") + std::strerror(errno));
    }
    sched_param p{};
    p.sched_priority = std::max(1, robot.realtime_priority - 1);
    if (::sched_setscheduler(0, SCHED_FIFO, &p) != 0) {
      r.warnings.push_back(std::string("SCHED_FIFO not permitted (") + std::strerror(errno) +
                           "): the emulator may fall behind real time on a loaded machine");
    }
  }
  std::array<Motor, model::kBipedDofs> motors{};
  std::array<bool, model::kBipedDofs> damped{};
  std::deque<Delayed> delayed;
  std::vector<CanFrame> rx(256);
  const double dt = scene.timestep;
  const double start_height = sim.base_state().position.z();

  // Per fault: the first damping command each joint received after the fault.
  struct Watch {
    double time = 0.0;
    int bus = -1;  // bus-off: the dead bus
    std::array<double, model::kBipedDofs> first_damping{};
  };
  std::vector<Watch> watches;
  std::vector<bool> bus_off_sent(faults.bus_off.size(), false);
  std::vector<double> bus_dead_until(static_cast<size_t>(buses), -1.0);
  for (const auto& s : faults.silent) {
    Watch w;
    w.time = s.time;
    w.first_damping.fill(-1.0);
    watches.push_back(w);
  }
  for (const auto& b : faults.bus_off) {
    Watch w;
    w.time = b.time;
    w.bus = b.bus;
    w.first_damping.fill(-1.0);
    watches.push_back(w);
  }

  const double wall0 = runtime::monotonic_seconds();
  double next = wall0;
  bool physics = false;
  double phys0 = 0.0;  // wall seconds (from wall0) of the physics start
  Eigen::Vector3d vel_sum = Eigen::Vector3d::Zero();
  long vel_n = 0;
  double x_from = 0.0;
  bool x_from_set = false;
  model::JointVector tau_joint = model::JointVector::Zero();
  model::JointVector tau_motor = model::JointVector::Zero();
  runtime::ImuSample sample;

  auto motor_state = [&](int s, runtime::MotorReply* out) {
    const JointConfig& j = robot.joints[s];
    out->motor_id = static_cast<std::uint8_t>(j.motor_id);
    out->position = j.motor_position(sim.joint_positions()(s)) - motors[s].zero;
    out->velocity = j.motor_velocity(sim.joint_velocities()(s));
    out->torque = tau_motor(s);
  };
  auto emit = [&](int bus, const CanFrame& f, double t) {
    if (faults.loss > 0.0 && uniform01(rng) < faults.loss) {
      ++r.lost;
      return;
    }
    if (faults.delay_ms > 0.0 || faults.jitter_ms > 0.0) {
      const double d = 1e-3 * (faults.delay_ms + (faults.jitter_ms > 0.0 ? uniform(rng, 0.0, faults.jitter_ms) : 0.0));
      delayed.push_back({t + d, bus, f});
      ++r.delayed;
      return;
    }
    transport->send(bus, f);
    ++r.replies_sent;
  };

  for (long step = 0;; ++step) {
    next += dt;
    const timespec deadline = to_timespec(next);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
    }
    const double now = runtime::monotonic_seconds();
    const double lag = now - next;
    r.max_lag_ms = std::max(r.max_lag_ms, 1e3 * lag);
    if (lag > dt) ++r.late_steps;
    if (lag > 0.05) next = now;  // far behind: resynchronise rather than run a burst
    const double t = now - wall0;
    const double tr = physics ? t - phys0 : -1.0;  // fault time axis
    if (t >= input.duration || (stop && stop->load())) break;

    for (size_t i = 0; i < faults.silent.size(); ++i) {
      const auto& s = faults.silent[i];
      if (physics && tr >= s.time && !motors[s.joint].silent) {
        motors[s.joint].silent = true;
        ++r.silent_events;
      }
    }
    for (size_t i = 0; i < faults.bus_off.size(); ++i) {
      const auto& b = faults.bus_off[i];
      if (physics && tr >= b.time && !bus_off_sent[i]) {
        bus_off_sent[i] = true;
        ++r.bus_off_events;
        bus_dead_until[static_cast<size_t>(b.bus)] = tr + 1e-3 * faults.bus_off_ms;
        CanFrame e;
        e.error = true;
        e.id = runtime::kCanErrorBusOff;
        e.length = 8;
        transport->send(b.bus, e);  // the controller reports it locally, bus or no bus
      }
    }

    for (int bus = 0; bus < buses; ++bus) {
      const bool dead = physics && tr < bus_dead_until[static_cast<size_t>(bus)];
      for (;;) {
        const int n = transport->receive(bus, rx.data(), static_cast<int>(rx.size()));
        if (n == 0) break;
        for (int i = 0; i < n; ++i) {
          const CanFrame& f = rx[static_cast<size_t>(i)];
          if (dead) continue;
          ++r.frames_received;
          if (faults.loss > 0.0 && uniform01(rng) < faults.loss) {
            ++r.lost;
            continue;
          }
          const int s = robot.joint_of(bus, f.id);
          if (s < 0 || f.error) {
            ++r.rejected;
            continue;
          }
          const JointConfig& j = robot.joints[s];
          Motor& m = motors[s];
          const SpecialFrame special = runtime::special_frame(f);
          if (special != SpecialFrame::none) {
            ++r.special_frames;
            if (special == SpecialFrame::enter_motor_mode) m.enabled = true;
            if (special == SpecialFrame::exit_motor_mode) {
              m.enabled = false;
              m.has_command = false;
              continue;  // no reply on exit
            }
            if (special == SpecialFrame::set_zero) m.zero = j.motor_position(sim.joint_positions()(s));
          } else {
            MotorCommand c;
            if (runtime::unpack_command(f, j.ranges, j.motor_id, &c) != FrameStatus::ok) {
              ++r.rejected;
              continue;
            }
            ++r.commands;
            if (!within_limits(c, j)) ++r.commands_out_of_range;
            if (!m.enabled) continue;  // firmware ignores commands outside motor mode
            m.command = c;
            m.has_command = true;
            m.command_time = t;
            if (physics && is_damping(c, j) && r.all_damped_time < 0.0) {
              damped[s] = true;
              if (std::all_of(damped.begin(), damped.end(), [](bool b) { return b; })) r.all_damped_time = tr;
            }
            if (physics && is_damping(c, j)) {
              for (Watch& w : watches) {
                if (tr >= w.time && w.first_damping[s] < 0.0) w.first_damping[s] = tr;
              }
            }
          }
          if (m.silent || !m.enabled) continue;
          runtime::MotorReply reply;
          motor_state(s, &reply);
          CanFrame out;
          runtime::pack_reply(reply, j.ranges, robot.master_id, &out);
          if (faults.malformed > 0.0 && uniform01(rng) < faults.malformed) {
            ++r.malformed;
            switch (static_cast<int>(uniform01(rng) * 3.0)) {
              case 0: out.length = static_cast<std::uint8_t>(uniform01(rng) < 0.5 ? 5 : 8); break;
              case 1: out.data[0] = static_cast<std::uint8_t>(200 + static_cast<int>(uniform01(rng) * 50)); break;
              default: out.id = robot.master_id + 1 + static_cast<std::uint32_t>(uniform01(rng) * 100); break;
            }
          }
          emit(bus, out, t);
        }
      }
    }

    // The replies leave now, before the physics step: a motor answers within microseconds, and
    // a reply held back for the step may miss the runtime's next tick.
    transport->flush();

    if (!physics && std::all_of(motors.begin(), motors.end(), [](const Motor& m) { return m.enabled; })) {
      physics = true;
      phys0 = t;
      r.started = true;
    }
    if (physics) {
      for (int s = 0; s < model::kBipedDofs; ++s) {
        const JointConfig& j = robot.joints[s];
        Motor& m = motors[s];
        if (m.has_command && t - m.command_time > input.firmware_timeout) {
          m.has_command = false;
          ++r.firmware_timeouts;
        }
        double tau = 0.0;
        if (m.enabled && m.has_command) {
          const double p = j.motor_position(sim.joint_positions()(s)) - m.zero;
          const double v = j.motor_velocity(sim.joint_velocities()(s));
          tau = m.command.kp * (m.command.position - p) + m.command.kd * (m.command.velocity - v) + m.command.torque;
          tau = std::clamp(tau, -j.torque_limit, j.torque_limit);
        }
        tau_motor(s) = tau;
        tau_joint(s) = j.joint_torque(tau);
      }
      sim.set_joint_torques(tau_joint);
      sim.step();
      r.run_time = sim.time();
      const BaseState b = sim.base_state();
      const Eigen::Matrix3d R = b.orientation.normalized().toRotationMatrix();
      const double run_t = sim.time();
      if (run_t >= input.measure_from && (input.measure_to < 0.0 || run_t <= input.measure_to)) {
        const double yaw = control::rpy_from_rotation(R).z();
        const Eigen::Vector3d v = control::rot_z(yaw).transpose() * b.linear_velocity;
        vel_sum += Eigen::Vector3d(v.x(), v.y(), (R * b.angular_velocity).z());
        ++vel_n;
        if (!x_from_set) {
          x_from = b.position.x();
          x_from_set = true;
        }
        r.distance_x = b.position.x() - x_from;
      }
      const double tilt = std::acos(std::clamp(R(2, 2), -1.0, 1.0));
      if (!r.fell && (b.position.z() < 0.6 * start_height || tilt > robot.max_tilt || !b.position.allFinite())) {
        r.fell = true;
        r.fall_time = run_t;
        // A fall under control ends the run; after the runtime's damping it is its shutdown,
        // and the motors are served until they leave motor mode.
        if (r.all_damped_time < 0.0 || !b.position.allFinite()) break;
      }
    }
    const ImuReading reading = sim.imu();
    sample.sequence = static_cast<std::uint32_t>(step);
    sample.time = t;
    sample.orientation = reading.orientation;
    sample.angular_rate = reading.angular_velocity;
    // Before the first step MuJoCo's accelerometer reads nothing: at rest it is gravity.
    sample.acceleration = physics ? reading.acceleration
                                  : Eigen::Vector3d(reading.orientation.toRotationMatrix().transpose() *
                                                    Eigen::Vector3d(0.0, 0.0, 9.81));
    if (imu.send(sample)) ++r.imu_sent;

    while (!delayed.empty() && delayed.front().release <= t) {
      transport->send(delayed.front().bus, delayed.front().frame);
      ++r.replies_sent;
      delayed.pop_front();
    }
    transport->flush();
    if (physics && std::none_of(motors.begin(), motors.end(), [](const Motor& m) { return m.enabled; })) {
      r.ended_by_runtime = true;
      break;
    }
  }

  if (vel_n > 0) {
    const Eigen::Vector3d mean = vel_sum / static_cast<double>(vel_n);
    r.mean_vx = mean.x();
    r.mean_vy = mean.y();
    r.mean_yaw_rate = mean.z();
  }
  size_t k = 0;
  for (const Watch& w : watches) {
    HilDamping d;
    std::ostringstream name;
    if (k < faults.silent.size()) {
      name << "silent " << robot.joints[faults.silent[k].joint].name << "@" << w.time;
    } else {
      name << "busoff " << robot.buses[static_cast<size_t>(w.bus)] << "@" << w.time;
    }
    ++k;
    d.fault = name.str();
    d.expiry = w.time + robot.watchdog;
    d.already_damped = r.all_damped_time >= 0.0 && r.all_damped_time < w.time;
    double live_last = -1.0, dead_last = -1.0;
    bool live_all = true, dead_all = true;
    for (int s = 0; s < model::kBipedDofs; ++s) {
      const bool on_dead = robot.joints[s].bus == w.bus;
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
    r.damping.push_back(d);
  }
  return r;
}

}  // namespace stoft::sim
