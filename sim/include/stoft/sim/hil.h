#pragma once
// The emulated robot for hardware-in-the-loop (`stoft sim --scenario hil`): the MuJoCo biped of
// biped.h in real time, each joint driven by an emulated motor that speaks runtime/'s MIT
// protocol over runtime/'s CAN-over-UDP transport (the same code as stoft-runtime's), plus the
// IMU stream of runtime/imu.h. The robot hangs still in its stand pose (physics paused, as on a
// gantry) until every motor has entered motor mode; from then on, every 1 ms step:
//   - each received command is decoded (bad frames counted, never applied), checked against the
//     configured limits (a command outside them is counted in commands_out_of_range) and
//     answered at once with the motor's position, velocity and torque, quantized;
//   - each motor applies tau = kp (p_des - p) + kd (v_des - v) + t_ff, clipped to its torque
//     limit, and zeroes its command after firmware_timeout without frames, as firmware does;
//   - faults are injected (HilFaults), times counted from the physics start.
// The run ends at `duration` (wall seconds from the call), when every motor has left motor mode
// after the physics started, when the robot falls before the runtime damped every joint, or
// when *stop is set.
//
// Damping latency: for a silent motor at T (or a bus-off at T), the watchdog expires at
// T + config.watchdog; the latency is the time from then to the moment the last joint's first
// damping command (kp = 0, kd > 0, t_ff = 0) arrived, over the joints on buses that carry
// frames; the joints of a bus that is off are reported apart (they hear nothing until it
// recovers).

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "stoft/runtime/config.h"
#include "stoft/sim/biped.h"

namespace stoft::sim {

struct HilFaults {
  double loss = 0.0;       // probability a frame is lost, each direction
  double delay_ms = 0.0;   // replies leave this late
  double jitter_ms = 0.0;  // plus a uniform draw in [0, jitter_ms]
  double malformed = 0.0;  // probability a reply is garbled (wrong length, wrong id, bad bytes)
  struct Silent {
    int joint = 0;
    double time = 0.0;  // s after the physics start; the motor never replies again
  };
  struct BusOff {
    int bus = 0;
    double time = 0.0;
  };
  std::vector<Silent> silent;
  std::vector<BusOff> bus_off;
  double bus_off_ms = 50.0;  // the bus carries nothing this long, then the controller restarts it
  bool validate(std::string* why) const;
};

// "loss=0.05,delay_ms=2,jitter_ms=1,malformed=0.01,silent=right_knee@5,busoff@8" (busoff@T is
// the first bus; busoff=can1@T names one). Errors name the item.
std::optional<HilFaults> parse_faults(const std::string& spec, const runtime::RuntimeConfig& robot,
                                      std::string* why);

struct HilConfig {
  runtime::RuntimeConfig robot;
  HilFaults faults;
  double duration = 30.0;  // s of wall time
  std::uint64_t seed = 1;
  // Window of the mean velocities (s after the physics start); to < 0: to the end.
  double measure_from = 0.0, measure_to = -1.0;
  double firmware_timeout = 0.025;  // s
  BipedSceneSpec scene;  // urdf_path is taken from robot.urdf
  // The emulated motors are hardware that keeps time: SCHED_FIFO (one below the runtime's
  // priority) and mlockall when permitted, a warning otherwise.
  bool realtime = true;
  bool validate(std::string* why) const;
};

struct HilDamping {
  std::string fault;         // "silent right_knee@5" or "busoff can0@8"
  double expiry = 0.0;       // s after the physics start
  double latency_ms = -1.0;  // -1: some live joint never got a damping command
  int joints_damped = 0;     // of the joints on live buses
  double dead_bus_latency_ms = -1.0;  // bus-off: the dead bus's joints, after its recovery
  bool already_damped = false;  // every joint was in damping before the fault: no latency
};

struct HilResult {
  bool started = false;  // every motor entered motor mode
  bool fell = false;
  double fall_time = 0.0;
  // When every joint had received a damping command (the runtime's damping or its shutdown);
  // -1 never. A fall after it is the end of a run, not a failure of the controller.
  double all_damped_time = -1.0;
  double run_time = 0.0;  // s of physics
  bool ended_by_runtime = false;
  long frames_received = 0, commands = 0, special_frames = 0, rejected = 0;
  long commands_out_of_range = 0;
  long replies_sent = 0, imu_sent = 0;
  long lost = 0, malformed = 0, delayed = 0, silent_events = 0, bus_off_events = 0;
  long faults_injected() const { return lost + malformed + silent_events + bus_off_events; }
  long firmware_timeouts = 0;
  double mean_vx = 0.0, mean_vy = 0.0, mean_yaw_rate = 0.0;  // heading frame, in the window
  double distance_x = 0.0;  // base x travelled in the window (m)
  double max_lag_ms = 0.0;  // worst lateness of a physics step behind the wall clock
  long late_steps = 0;      // steps more than 1 ms late
  std::vector<HilDamping> damping;
  std::vector<std::string> warnings;
};

std::optional<HilResult> run_hil(const HilConfig& config, const std::atomic<bool>* stop,
                                 std::string* why);

}  // namespace stoft::sim
