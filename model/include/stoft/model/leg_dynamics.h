#pragma once
// Inverse dynamics of one leg as a chain fixed at the trunk: the recursive Newton-Euler
// algorithm over the leg's five bodies, with each body's mass, centre of mass and inertia read
// from the robot description (massive links fixed to a body are folded into it).
//
//   tau = M(q) qdd + C(q, qd) qd + g(q)
//
// with the trunk held still and gravity given in the base frame. A swing controller adds it as
// feedforward for the planned acceleration, so that a fast kick does not rest on the Cartesian
// PD's lag alone. Rotor inertia (armature) and joint friction are the caller's to add.
//
// Real-time use: immutable after create(); inverse_dynamics uses fixed-size types only,
// allocates nothing and never throws.

#include <array>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "stoft/model/biped.h"
#include "stoft/model/description.h"

namespace stoft::model {

class LegDynamics {
 public:
  // Finds both legs' chains (trunk -> 5 revolute joints) in `description`; nothing and why
  // naming the joint when one is missing.
  static std::optional<LegDynamics> create(const RobotDescription& description, std::string* why);

  // Joint torques (N m) that give the leg's joints the accelerations qdd at (q, qd), trunk still,
  // under `gravity` (m/s^2, base frame: R_base^T (0, 0, -9.81) for an upright trunk).
  LegVector inverse_dynamics(Side side, const LegVector& q, const LegVector& qd,
                             const LegVector& qdd, const Eigen::Vector3d& gravity) const;

 private:
  struct Body {
    Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // joint frame in the parent body
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();            // joint axis, joint frame
    double mass = 0.0;
    Eigen::Vector3d com = Eigen::Vector3d::Zero();      // body frame
    Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about the com, body axes
  };
  std::array<std::array<Body, kLegDofs>, 2> legs_;
};

}  // namespace stoft::model
