#pragma once
// The runtime's safety state machine:
//
//   enabling --begin()--> standing_up --stood_up()--> running
//        any of them --fault--> damping (latched)      any --stop()--> stopped
//
// From begin() on, check() runs every tick and trips damping on the first of: a motor that has
// left its commands unanswered for longer than the watchdog (counted from the first command
// sent after its last reply, and only once it left watchdog_asks of them unanswered), no IMU
// sample for as long (and over watchdog_asks checks). The counts make the watchdog measure
// silence while the loop listens: a loop that stalled asked nothing and read nothing, and a
// source is not to blame for what it was not asked for; in a loop on time (watchdog_asks =
// watchdog x rate) both conditions meet at the same tick. a joint past its soft
// limits, a joint velocity or torque past its limit, a base tilt past max_tilt; trip() does it
// for events seen elsewhere (bus-off, e-stop, SIGINT/SIGTERM). Damping is left only by stop()
// (the shutdown). The first fault is kept with its joint and time. Allocates nothing.

#include <array>

#include "stoft/model/biped.h"
#include "stoft/runtime/protocol.h"

namespace stoft::runtime {

enum class Mode { enabling, standing_up, running, damping, stopped };
enum class Fault {
  none, watchdog, imu_timeout, soft_limit, velocity_limit, torque_limit, tilt, bus_off, estop, signal
};
const char* to_string(Mode mode);
const char* to_string(Fault fault);

struct SafetyLimits {
  double watchdog = 0.005;              // s
  int watchdog_asks = 5;                // unanswered commands / checks without IMU, besides the time
  double max_tilt = 0.785398163397448;  // rad between the base's z axis and the world's
  // Joint units (rad, rad/s, N m).
  std::array<Range, model::kBipedDofs> soft_limits{};
  std::array<double, model::kBipedDofs> velocity_limit{};
  std::array<double, model::kBipedDofs> torque_limit{};
};

class SafetyMonitor {
 public:
  using Vector = model::JointVector;
  explicit SafetyMonitor(const SafetyLimits& limits) : limits_(limits) {}

  // Every motor enabled at time t: the watchdogs start from t.
  void begin(double t);
  void stood_up();
  void reply(int joint, double t) {
    last_reply_[joint] = t;
    unanswered_[joint] = 0;
  }
  // A command went to the joint's motor at t (call once per tick, however many copies).
  void asked(int joint, double t) {
    if (unanswered_[joint]++ == 0) waiting_since_[joint] = t;
  }
  void imu_sample(double t) {
    last_imu_ = t;
    imu_fresh_ = true;
  }
  Mode check(double t, const Vector& q, const Vector& qd, const Vector& tau, double tilt);
  void trip(Fault fault, int joint, double t);
  void stop() { mode_ = Mode::stopped; }

  Mode mode() const { return mode_; }
  bool damping() const { return mode_ == Mode::damping; }
  Fault fault() const { return fault_; }
  int fault_joint() const { return fault_joint_; }  // -1 when no joint is to blame
  double fault_time() const { return fault_time_; }
  const SafetyLimits& limits() const { return limits_; }

 private:
  SafetyLimits limits_;
  Mode mode_ = Mode::enabling;
  Fault fault_ = Fault::none;
  int fault_joint_ = -1;
  double fault_time_ = 0.0;
  std::array<double, model::kBipedDofs> last_reply_{};
  std::array<double, model::kBipedDofs> waiting_since_{};  // the first unanswered command
  std::array<int, model::kBipedDofs> unanswered_{};
  double last_imu_ = 0.0;
  bool imu_fresh_ = false;  // a sample since the last check
  int imu_quiet_checks_ = 0;
};

}  // namespace stoft::runtime
