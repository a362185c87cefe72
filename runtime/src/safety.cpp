#include "stoft/runtime/safety.h"

#include <cmath>

namespace stoft::runtime {

const char* to_string(Mode mode) {
  switch (mode) {
    case Mode::enabling: return "enabling";
    case Mode::standing_up: return "standing_up";
    case Mode::running: return "running";
    case Mode::damping: return "damping";
    case Mode::stopped: return "stopped";
  }
  return "?";
}

const char* to_string(Fault fault) {
  switch (fault) {
    case Fault::none: return "none";
    case Fault::watchdog: return "watchdog";
    case Fault::imu_timeout: return "imu_timeout";
    case Fault::soft_limit: return "soft_limit";
    case Fault::velocity_limit: return "velocity_limit";
    case Fault::torque_limit: return "torque_limit";
    case Fault::tilt: return "tilt";
    case Fault::bus_off: return "bus_off";
    case Fault::estop: return "estop";
    case Fault::signal: return "signal";
  }
  return "?";
}

void SafetyMonitor::begin(double t) {
  last_reply_.fill(t);
  unanswered_.fill(0);
  last_imu_ = t;
  imu_fresh_ = false;
  imu_quiet_checks_ = 0;
  if (mode_ == Mode::enabling) mode_ = Mode::standing_up;
}

void SafetyMonitor::stood_up() {
  if (mode_ == Mode::standing_up) mode_ = Mode::running;
}

void SafetyMonitor::trip(Fault fault, int joint, double t) {
  if (mode_ == Mode::damping || mode_ == Mode::stopped) return;
  mode_ = Mode::damping;
  fault_ = fault;
  fault_joint_ = joint;
  fault_time_ = t;
}

Mode SafetyMonitor::check(double t, const Vector& q, const Vector& qd, const Vector& tau,
                          double tilt) {
  if (mode_ != Mode::standing_up && mode_ != Mode::running) return mode_;
  for (int j = 0; j < model::kBipedDofs; ++j) {
    if (unanswered_[j] >= limits_.watchdog_asks && t - waiting_since_[j] > limits_.watchdog) {
      trip(Fault::watchdog, j, t);
      return mode_;
    }
  }
  imu_quiet_checks_ = imu_fresh_ ? 0 : imu_quiet_checks_ + 1;
  imu_fresh_ = false;
  if (imu_quiet_checks_ >= limits_.watchdog_asks && t - last_imu_ > limits_.watchdog) {
    trip(Fault::imu_timeout, -1, t);
    return mode_;
  }
  for (int j = 0; j < model::kBipedDofs; ++j) {
    if (!limits_.soft_limits[j].contains(q(j))) {
      trip(Fault::soft_limit, j, t);
      return mode_;
    }
    if (!(std::abs(qd(j)) <= limits_.velocity_limit[j])) {
      trip(Fault::velocity_limit, j, t);
      return mode_;
    }
    if (!(std::abs(tau(j)) <= limits_.torque_limit[j])) {
      trip(Fault::torque_limit, j, t);
      return mode_;
    }
  }
  if (!(tilt <= limits_.max_tilt)) trip(Fault::tilt, -1, t);
  return mode_;
}

}  // namespace stoft::runtime
