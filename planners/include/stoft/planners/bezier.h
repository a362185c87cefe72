#pragma once
// The baseline of the paper's accuracy test (its section on STOFT's accuracy): a straight
// forward kick, as the 2024 RoboCup champion's ARTEMIS robot plays it. A fixed swing of cubic
// Bezier segments drives the foot through the kick point with a fixed speed and fixed timing;
// nothing is optimized and the kick direction is not redirected (the caller gives the spec a
// forward kick velocity; `stoft sim --planner baseline` always does).
//
// The swing, in four cubic Bezier segments (each a cubic Hermite: end points, end velocities):
//   wind-up        A -> W  at rest at both ends, lifting the foot to the kick height
//   strike         W -> B  from rest to the kick velocity v_B at constant acceleration a
//   follow-through B -> C  from v_B to rest at constant deceleration a
//   set-down       C -> C' at rest at both ends, down to the foothold's height
// with W = B - v_B T_s / 2 and C = B + v_B T_s / 2 (T_s = |v_B| / a). A fixed kick of a fixed
// ball gives fixed durations.

#include <string>

#include "stoft/planners/stoft.h"

namespace stoft::planners {

struct BezierKickOptions {
  // Acceleration of the strike and the follow-through (m/s^2). The default is the STOFT spec's
  // a_max, so the baseline meets the same acceleration limit.
  double strike_acceleration = 15.0;
  // Duration of the wind-up segment (s). 0.35 s keeps the wind-up within a_max for the
  // default toe kick (0.27 m of backswing: peak 6 D / T^2 = 13 m/s^2).
  double windup_duration = 0.35;
  // Duration of the set-down segment (s).
  double set_down_duration = 0.25;
  // Where the set-down ends: false, under the follow-through's end at the foothold's height
  // (the floating foot's lab); true, at the spec's foothold itself (a robot lands its kicking
  // foot where its stance wants it, not a follow-through ahead).
  bool set_down_at_foothold = false;
  bool validate(std::string* why) const;
};

// The baseline swing for spec's start A, kick point B (`via`), kick velocity (`via_velocity`)
// and foothold height (`end.p.z()`). The plan is checked against the spec's limits with
// check_trajectory: status `feasible` when they hold (there is no solver, so never
// `converged`), `infeasible` naming the first broken limit otherwise (the swing is still
// returned: the baseline is executed as it is), `invalid_input` for a refused spec or options.
SwingPlan plan_bezier_kick(const SwingSpec& spec, const BezierKickOptions& options = {});

}  // namespace stoft::planners
