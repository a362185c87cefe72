#pragma once
// The controller's view of the stance-wrench planner (the SRB convex MPC of section II-B): what
// it is given at each MPC tick and what it returns. A small interface so that the controller
// runs with the MPC of control/srb_mpc.h and tests can plug in an exact alternative.

#include <array>

#include <Eigen/Core>

#include "stoft/control/gait.h"
#include "stoft/control/types.h"

namespace stoft::control {

using Wrench = Eigen::Matrix<double, 6, 1>;  // [force; torque], world frame, ground on robot

struct WrenchRequest {
  BaseState state;  // estimated, world
  // Reference: the base should be at `position` with yaw `yaw` now and move with `velocity`
  // (world) and yaw rate `yaw_rate` over the horizon, roll and pitch zero.
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  double yaw_rate = 0.0;
  std::array<Eigen::Vector3d, kLegCount> foot_position{Eigen::Vector3d::Zero(),
                                                       Eigen::Vector3d::Zero()};  // world
  std::array<Eigen::Matrix3d, kLegCount> foot_rotation{Eigen::Matrix3d::Identity(),
                                                       Eigen::Matrix3d::Identity()};  // foot to world
  // Where each leg will stand after its next swing (world): the planned foothold of a swinging
  // leg, a Raibert-style guess for a leg that will lift within the horizon.
  std::array<Eigen::Vector3d, kLegCount> next_foothold{Eigen::Vector3d::Zero(),
                                                       Eigen::Vector3d::Zero()};
  // Whether next_foothold holds a planned value (a planner may estimate it otherwise).
  std::array<bool, kLegCount> next_foothold_known{false, false};
  HorizonSchedule schedule;  // contact flags at the knots, knot 0 = now
  double knot_dt = 0.04;     // s
};

struct WrenchResult {
  std::array<Wrench, kLegCount> wrench{Wrench::Zero(), Wrench::Zero()};  // zero out of contact
  bool ok = false;
  double solve_us = 0.0;  // QP wall time
};

class WrenchPlanner {
 public:
  virtual ~WrenchPlanner() = default;
  // Must not allocate or throw. Returns false (and result->ok false) when no wrench came out.
  virtual bool plan(const WrenchRequest& request, WrenchResult* result) = 0;
};

}  // namespace stoft::control
