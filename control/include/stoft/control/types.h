#pragma once
// What flows through the controller: sensor measurements, the estimated base state, the leg
// kinematics it needs from the model, the user's command and the joint torques it returns.
//
// Frames (DESIGN.md): world x forward, y left, z up. The base frame is the trunk's (pelvis)
// frame; the IMU is assumed mounted at the base origin with the base's axes.

#include <array>
#include <cstdint>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "stoft/control/gait.h"
#include "stoft/planners/ball.h"

namespace stoft::control {

inline constexpr int kLegJoints = 5;  // hip yaw, hip roll, hip pitch, knee, ankle pitch
inline constexpr int kJoints = kLegCount * kLegJoints;
using LegVector = Eigen::Matrix<double, kLegJoints, 1>;
using JointVector = Eigen::Matrix<double, kJoints, 1>;
// Rows: linear velocity (3) then angular velocity (3) of the foot; columns: the leg's joints.
using FootJacobian = Eigen::Matrix<double, 6, kLegJoints>;

// What a robot senses, one sample per control tick.
struct Measurements {
  double time = 0.0;                                        // s
  Eigen::Quaterniond imu_orientation = Eigen::Quaterniond::Identity();  // base to world
  Eigen::Vector3d imu_angular_rate = Eigen::Vector3d::Zero();  // gyro, base frame (rad/s)
  // Accelerometer, base frame: specific force a - g (reads +9.81 up at rest).
  Eigen::Vector3d imu_acceleration = Eigen::Vector3d(0.0, 0.0, 9.81);
  JointVector q = JointVector::Zero();   // encoders, leg 0 joints then leg 1 (rad)
  JointVector qd = JointVector::Zero();  // rad/s
};

// The floating base's state in the world frame.
struct BaseState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // base to world
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // world
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // world
};

// One foot's pose and Jacobian in the base frame, for given leg joint angles.
struct FootKinematics {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();   // contact point (sole centre), base frame
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // foot to base
  FootJacobian jacobian = FootJacobian::Zero();          // base frame
};

// The model side the controller needs (model/ implements it; tests may fake it).
class LegKinematics {
 public:
  virtual ~LegKinematics() = default;
  // Must not allocate: it runs in the 1 kHz loop.
  virtual void foot(int leg, const LegVector& q, FootKinematics* out) const = 0;
  // The leg's inverse dynamics with the trunk held still (model/leg_dynamics.h): the joint
  // torques for accelerations qdd at (q, qd) under `gravity` (base frame). False when the model
  // has none (the swing then runs on its PD alone). Must not allocate.
  virtual bool inverse_dynamics(int leg, const LegVector& q, const LegVector& qd,
                                const LegVector& qdd, const Eigen::Vector3d& gravity,
                                LegVector* tau) const {
    (void)leg, (void)q, (void)qd, (void)qdd, (void)gravity, (void)tau;
    return false;
  }
};

// A request to kick a ball at rest on the ground towards a target. The controller owns the
// kick once asked: it steps to the stance the kick strategy needs, plans the kicking leg's swing
// through the ball in stride, and returns to standing or walking. A request is taken once per
// `id`: sending the same id again changes nothing, a new id asks for a new kick.
struct KickRequest {
  std::uint32_t id = 0;  // 0: no kick
  Eigen::Vector3d ball = Eigen::Vector3d::Zero();    // ball centre, world (m)
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // point the ball should pass, world (m)
  std::optional<planners::Foot> foot;        // overrides the strategy's choice of foot
  std::optional<planners::KickStyle> style;  // overrides the strategy's toe / inside choice
  // Foot speed at impact (m/s) instead of the one the shot asks for; 0: from the shot.
  double impact_speed = 0.0;
  bool requested() const { return id != 0; }
};

// The user's command: walking in the heading (yaw-only) frame, and an optional kick.
struct Command {
  bool walk = false;       // false: stand still in double support
  double vx = 0.0;         // forward (m/s)
  double vy = 0.0;         // left (m/s)
  double yaw_rate = 0.0;   // rad/s
  KickRequest kick;
};

inline LegVector leg_joints(const JointVector& q, int leg) {
  return q.segment<kLegJoints>(kLegJoints * leg);
}

}  // namespace stoft::control
