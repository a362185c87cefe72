#include "stoft/planners/bezier.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace stoft::planners {
namespace {

// A cubic Hermite segment (positions and velocities at both ends over duration T) as the
// power-basis coefficients of one Trajectory piece. Its Bezier control points are
// p0, p0 + v0 T / 3, p1 - v1 T / 3, p1.
Trajectory::Coefficients hermite_cubic(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
                                       const Eigen::Vector3d& p1, const Eigen::Vector3d& v1,
                                       double T) {
  const Eigen::Vector3d b0 = p0;
  const Eigen::Vector3d b1 = p0 + v0 * T / 3.0;
  const Eigen::Vector3d b2 = p1 - v1 * T / 3.0;
  const Eigen::Vector3d b3 = p1;
  Trajectory::Coefficients c = Trajectory::Coefficients::Zero();
  c.col(0) = b0;
  c.col(1) = 3.0 * (b1 - b0) / T;
  c.col(2) = 3.0 * (b2 - 2.0 * b1 + b0) / (T * T);
  c.col(3) = (b3 - 3.0 * b2 + 3.0 * b1 - b0) / (T * T * T);
  return c;
}

// The first limit the swing breaks beyond plan_swing's tolerances, in words ("" if none).
std::string first_violation(const SwingSpec& s, const PlanCheck& c) {
  const FeasibilityTolerance tol;
  std::ostringstream m;
  if (c.max_speed > s.limits.v_max * (1.0 + tol.speed)) {
    m << "max_speed " << c.max_speed << " m/s exceeds v_max " << s.limits.v_max;
  } else if (c.max_accel > s.limits.a_max * (1.0 + tol.accel)) {
    m << "max_accel " << c.max_accel << " m/s^2 exceeds a_max " << s.limits.a_max;
  } else if (c.max_duration > s.limits.t_max * (1.0 + tol.duration)) {
    m << "segment duration " << c.max_duration << " s exceeds t_max " << s.limits.t_max;
  } else if (c.min_clearance < -tol.clearance) {
    m << "min_clearance " << c.min_clearance << " m: the foot hits the other leg";
  } else if (c.max_hip_distance > s.workspace_radius + tol.workspace) {
    m << "max_hip_distance " << c.max_hip_distance << " m exceeds workspace_radius "
      << s.workspace_radius;
  } else if (c.min_floor_margin < -tol.floor) {
    m << "min_floor_margin " << c.min_floor_margin << " m: the foot goes below the floor";
  }
  return m.str();
}

}  // namespace

bool BezierKickOptions::validate(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  if (!std::isfinite(strike_acceleration) || strike_acceleration <= 0.0) {
    return fail("strike_acceleration: must be finite and > 0");
  }
  if (!std::isfinite(windup_duration) || windup_duration <= 0.0) {
    return fail("windup_duration: must be finite and > 0");
  }
  if (!std::isfinite(set_down_duration) || set_down_duration <= 0.0) {
    return fail("set_down_duration: must be finite and > 0");
  }
  return true;
}

SwingPlan plan_bezier_kick(const SwingSpec& spec, const BezierKickOptions& options) {
  SwingPlan plan;
  plan.summary.backend = "bezier";
  std::string why;
  if (spec.mode != SwingMode::kick) why = "mode: the baseline plans kicks only";
  if (why.empty()) spec.validate(&why);
  if (why.empty()) options.validate(&why);
  if (!why.empty()) {
    plan.status = PlanStatus::invalid_input;
    plan.reason = why;
    plan.summary.termination = solvers::Termination::invalid_input;
    plan.summary.message = why;
    return plan;
  }

  const Eigen::Vector3d& b = spec.via;
  const Eigen::Vector3d& v = spec.via_velocity;
  const double strike_time = v.norm() / options.strike_acceleration;
  const Eigen::Vector3d w = b - 0.5 * strike_time * v;
  const Eigen::Vector3d c = b + 0.5 * strike_time * v;
  Eigen::Vector3d foothold = c;
  foothold.z() = spec.end.p.z();
  if (options.set_down_at_foothold) foothold = spec.end.p;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();

  std::vector<double> durations = {options.windup_duration, strike_time, strike_time,
                                   options.set_down_duration};
  std::vector<Trajectory::Coefficients> pieces = {
      hermite_cubic(spec.start.p, zero, w, zero, options.windup_duration),
      hermite_cubic(w, zero, b, v, strike_time),
      hermite_cubic(b, v, c, zero, strike_time),
      hermite_cubic(c, zero, foothold, zero, options.set_down_duration),
  };
  plan.trajectory = Trajectory(durations, pieces);
  plan.durations = durations;
  plan.impact_time = options.windup_duration + strike_time;
  plan.swing_time = plan.trajectory.total_duration();
  // The kick point ends piece 1; the time bound applies to A-B and B-C as in STOFT.
  plan.check = check_trajectory(spec, plan.trajectory, 1);
  plan.check.max_duration = std::max(plan.impact_time, plan.swing_time - plan.impact_time);

  const std::string violation = first_violation(spec, plan.check);
  plan.summary.termination = solvers::Termination::converged;
  plan.summary.message = "closed form";
  if (violation.empty()) {
    plan.status = PlanStatus::feasible;
    plan.reason = "fixed Bezier swing (no solver); every limit holds";
  } else {
    plan.status = PlanStatus::infeasible;
    plan.reason = "fixed Bezier swing (no solver): " + violation;
  }
  return plan;
}

}  // namespace stoft::planners
