#pragma once
// The runtime's configuration (runtime/config/pearl.yaml): which bus and motor drives each
// joint and how (direction, zero offset, gear ratio, the motor's protocol ranges and torque
// limit), the joint's soft limits and default gains, the IMU source, the loop rate, the
// transports' ports, start-up and the safety thresholds; and the controller's and the MPC's
// tuning.
//
// Joint and motor units: q_joint = direction (p_motor - zero_offset) / gear_ratio, so
// qd_joint = direction v_motor / gear_ratio, tau_joint = direction gear_ratio t_motor, and a
// joint gain k maps to k / gear_ratio^2 at the motor.
//
// The file is the runtime.* part of the runtime's configuration tree (runtime/config_tree.h):
// its key safety.watchdog_ms is the tree's runtime.safety.watchdog_ms. The loader refuses, with
// one line naming the dotted key ("runtime.joints.left_knee.ranges.kp"), a missing key, an
// unknown key, a value of the wrong type or range and a value validate() refuses. Every
// runtime.* key is required: the file is the whole record of how the robot was driven;
// controller.* and mpc.* keep the controller's defaults unless given.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "stoft/control/biped_controller.h"
#include "stoft/model/biped.h"
#include "stoft/runtime/protocol.h"

namespace stoft::runtime {

struct JointConfig {
  std::string name;        // model::joint_name(slot)
  int bus = 0;             // index into RuntimeConfig::buses (-1: bus_name is not one of them)
  std::string bus_name;    // the bus's interface name, as the file gives it
  std::uint32_t motor_id = 1;
  int direction = 1;       // +1 or -1
  double zero_offset = 0.0;  // motor position at joint zero (rad, motor units)
  double gear_ratio = 1.0;   // motor turns per joint turn beyond the motor's own gearbox
  MotorRanges ranges;
  double torque_limit = 18.0;  // the motor's own limit (N m, motor units): commands stay within
  Range soft_limits{-1.0, 1.0};  // joint (rad): past them, damping
  double velocity_limit = 20.0;  // joint (rad/s): past it, damping
  double kp = 50.0;  // joint gains of the stand-up (N m/rad, N m s/rad)
  double kd = 2.0;

  double joint_position(double motor) const { return direction * (motor - zero_offset) / gear_ratio; }
  double motor_position(double joint) const { return direction * joint * gear_ratio + zero_offset; }
  double joint_velocity(double motor) const { return direction * motor / gear_ratio; }
  double motor_velocity(double joint) const { return direction * joint * gear_ratio; }
  double joint_torque(double motor) const { return direction * motor * gear_ratio; }
  double motor_torque(double joint) const { return direction * joint / gear_ratio; }
  double motor_gain(double joint_gain) const { return joint_gain / (gear_ratio * gear_ratio); }
};

struct RuntimeConfig {
  std::string urdf;               // robot description (absolute, or relative to the YAML file)
  double stand_hip_height = 0.0;  // the stand pose (m), model::standing_pose
  double rate_hz = 1000.0;        // the control loop (the controller's control_dt = 1 / rate)
  int realtime_priority = 80;     // SCHED_FIFO priority when permitted
  std::vector<std::string> buses;  // SocketCAN interface names, in bus index order
  std::uint32_t master_id = 0;     // CAN id the replies carry
  // UDP transport: bus i goes from runtime_port + i (the runtime's) to robot_port + i.
  std::string udp_host = "127.0.0.1";
  int runtime_port = 0;
  int robot_port = 0;
  std::string imu_source = "udp";  // the only source implemented: imu.h's datagrams
  int imu_port = 0;
  int operator_port = 0;           // UDP JSON commands (operator.h), loopback
  double max_acceleration = 0.5;      // command ramp (m/s^2)
  double max_yaw_acceleration = 1.0;  // rad/s^2
  double enable_timeout = 0.5;  // s to wait for every motor's first reply
  double stand_time = 1.5;      // s from the read pose to the stand pose (joint PD)
  double blend_time = 0.3;      // s over which the controller's torques replace the PD
  double watchdog = 0.005;      // s without a motor's reply (or an IMU sample) before damping
  double damping_kd = 1.0;      // joint N m s/rad in damping
  double max_tilt = 0.7853981633974483;  // rad (the YAML takes degrees)
  std::array<JointConfig, model::kBipedDofs> joints = named_joints();  // model::joint_slot order
  // The controller's tuning (its rate, estimator, kick chain and the robot's own figures are
  // set by the runtime from this file and the URDF).
  control::ControllerOptions controller;
  control::SrbMpcOptions mpc;

  // Default joints named by their slots.
  static std::array<JointConfig, model::kBipedDofs> named_joints();

  bool validate(std::string* why) const;
  // Joint slot of (bus, motor id), -1 if none.
  int joint_of(int bus, std::uint32_t motor_id) const;
};

// Reads and validates the YAML (or JSON) file, then the --set KEY=VALUE texts over it
// (runtime/config_tree.h); relative paths inside are taken from the file's folder.
std::optional<RuntimeConfig> load_config(const std::string& path, std::string* why,
                                         const std::vector<std::string>& sets = {});
std::optional<RuntimeConfig> parse_config(const std::string& yaml, const std::string& base_dir,
                                          std::string* why);

}  // namespace stoft::runtime
