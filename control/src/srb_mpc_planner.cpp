#include "stoft/control/srb_mpc_planner.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace stoft::control {

bool SrbMpcPlannerOptions::validate(std::string* why) const {
  if (!com_offset.allFinite()) {
    if (why != nullptr) *why = "com_offset: entries must be finite";
    return false;
  }
  std::string inner;
  if (!mpc.validate(&inner)) {
    if (why != nullptr) *why = "mpc." + inner;
    return false;
  }
  return true;
}

SrbMpcPlanner::SrbMpcPlanner(const SrbMpcPlannerOptions& options)
    : options_(options),
      mpc_(options.mpc),
      knots_(static_cast<std::size_t>(std::max(options.mpc.horizon, 1))) {}

bool SrbMpcPlanner::plan(const WrenchRequest& request, WrenchResult* result) {
  result->ok = false;
  const int horizon = options_.mpc.horizon;
  // The MPC's matrices are built for its own dt; a different knot spacing would misplace the
  // contact schedule in time.
  if (std::abs(request.knot_dt - options_.mpc.dt) > 1e-9 || request.schedule.knots < horizon) {
    return false;
  }
  const BaseState& base = request.state;
  const Eigen::Vector3d lever = base.rotation * options_.com_offset;
  const SrbState state = make_srb_state(base.rotation, base.position + lever, base.angular_velocity,
                                        base.velocity + base.angular_velocity.cross(lever));
  SrbReference reference;
  // The reference attitude is upright at the reference yaw: the CoM offset is rotated by that,
  // not by the measured attitude (which would feed pitch back into the position reference).
  reference.position = request.position + Eigen::AngleAxisd(request.yaw, Eigen::Vector3d::UnitZ()) *
                                              options_.com_offset;
  reference.yaw = request.yaw;
  reference.velocity = request.velocity;
  reference.yaw_rate = request.yaw_rate;

  double ground = 0.0;
  int stance_now = 0;
  for (int i = 0; i < kMpcFeet; ++i) {
    if (request.schedule.contact[0][static_cast<std::size_t>(i)]) {
      ground += request.foot_position[static_cast<std::size_t>(i)].z();
      ++stance_now;
    }
  }
  if (stance_now > 0) ground /= stance_now;
  // Reference displacement up to knot k (the reference integrates the rotating velocity).
  const double dt = options_.mpc.dt;
  for (int i = 0; i < kMpcFeet; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    Eigen::Vector3d position = request.foot_position[ii];
    const Eigen::Matrix3d& rotation = request.foot_rotation[ii];
    Eigen::Vector3d displacement = Eigen::Vector3d::Zero();
    bool was_stance = request.schedule.contact[0][ii];
    for (int k = 0; k < horizon; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      const bool stance = request.schedule.contact[kk][ii];
      if (k > 0) {
        const double angle = request.yaw_rate * (k - 0.5) * dt;
        const double c = std::cos(angle);
        const double s = std::sin(angle);
        displacement.x() += dt * (c * request.velocity.x() - s * request.velocity.y());
        displacement.y() += dt * (s * request.velocity.x() + c * request.velocity.y());
      }
      if (stance && !was_stance) {
        // The controller's planned foothold when it gives one, else the displaced estimate.
        position = request.next_foothold_known[ii] ? request.next_foothold[ii]
                                                   : Eigen::Vector3d(request.foot_position[ii] + displacement);
        position.z() = ground;
      }
      knots_[kk].foot[ii] = MpcFoot{stance, position, rotation};
      was_stance = stance;
    }
  }
  const bool ok = mpc_.update(state, reference, knots_);
  result->solve_us = mpc_.result().qp_solve_us;
  if (!ok) return false;
  for (int i = 0; i < kMpcFeet; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    result->wrench[ii] << mpc_.result().force[ii], mpc_.result().moment[ii];
  }
  result->ok = true;
  return true;
}

}  // namespace stoft::control
