// Schema tables of planners/ (Limits, PenaltyWeights, SwingSpec, BallParams, StrategyParams,
// KickPlacement, BezierKickOptions). Ranges are the ones the structs' validate() accept.

#include <numbers>

#include "stoft/config/tables.h"

namespace stoft::config {

using namespace stoft::planners;

const Table<Limits>& limits_table() {
  static const Table<Limits> t = [] {
    Table<Limits> t;
    t.number("v_max", &Limits::v_max, "m/s", kMinSpeedLimit, kMaxSpeedLimit, "foot speed limit");
    t.number("a_max", &Limits::a_max, "m/s^2", kMinAccelerationLimit, kMaxAccelerationLimit,
             "foot acceleration limit");
    t.number("t_max", &Limits::t_max, "s", kMinDurationLimit, kMaxDurationLimit,
             "bound on each swing segment's duration");
    return t;
  }();
  return t;
}

const Table<PenaltyWeights>& penalty_weights_table() {
  static const Table<PenaltyWeights> t = [] {
    Table<PenaltyWeights> t;
    t.number("time_bound", &PenaltyWeights::time_bound, "", 0.0, kMaxWeight,
             "starting weight of the segment-duration penalty");
    t.number("velocity", &PenaltyWeights::velocity, "", 0.0, kMaxWeight,
             "starting weight of the speed penalty");
    t.number("acceleration", &PenaltyWeights::acceleration, "", 0.0, kMaxWeight,
             "starting weight of the acceleration penalty");
    t.number("collision", &PenaltyWeights::collision, "", 0.0, kMaxWeight,
             "starting weight of the other-leg clearance penalty");
    t.number("workspace", &PenaltyWeights::workspace, "", 0.0, kMaxWeight,
             "starting weight of the leg-workspace penalty");
    t.number("floor", &PenaltyWeights::floor, "", 0.0, kMaxWeight,
             "starting weight of the floor penalty");
    return t;
  }();
  return t;
}

const Table<RefinementPolicy>& refinement_table() {
  static const Table<RefinementPolicy> t = [] {
    Table<RefinementPolicy> t;
    t.number("one_round_rate_excess", &RefinementPolicy::one_round_rate_excess, "", 0.0, 1e6,
             "a rate limit broken by at most this many tolerances gets one more weight round", true);
    t.number("refine_clearance_depth", &RefinementPolicy::refine_clearance_depth, "m", 0.0, 10.0,
             "a first round this deep inside the other leg refines at once", true);
    t.number("stalled_excess_ratio", &RefinementPolicy::stalled_excess_ratio, "", 0.0, 1.0,
             "length-limit rounds go on while each cuts the excess to this share", true);
    t.integer("early_refine_iteration", &RefinementPolicy::early_refine_iteration, "", 0, 10000,
              "first-round iteration of the early look at refining (0: none)");
    t.number("refined_tolerance_factor", &RefinementPolicy::refined_tolerance_factor, "", 1.0, 1e6,
             "refined levels solve to relative_cost_tolerance times this");
    t.number("refined_tolerance_cap", &RefinementPolicy::refined_tolerance_cap, "", 0.0, 1.0,
             "at most this tolerance on refined levels, unless the caller's is looser", true);
    // Its reasons are prefixed "refinement." already; the mount adds the tree's prefix.
    t.check([](const RefinementPolicy& r, std::string* why) { return r.validate(why); },
            {{"refinement.", ""}});
    return t;
  }();
  return t;
}

const Table<SwingSpec>& swing_table() {
  static const Table<SwingSpec> t = [] {
    Table<SwingSpec> t;
    t.number("rho", &SwingSpec::rho, "1/s", 0.0, kMaxWeight,
             "time weight of the cost per second of swing (larger: faster, harsher swings)");
    t.mount("weights", &SwingSpec::weights, penalty_weights_table());
    t.choice<PenaltyShape>(
        "penalty_shape", &SwingSpec::penalty_shape, {"smoothed_l1", "cubic"},
        [](PenaltyShape s) { return std::string(to_string(s)); },
        [](const std::string& s) { return s == "cubic" ? PenaltyShape::cubic : PenaltyShape::smoothed_l1; },
        "shape of the penalty on a normalized violation");
    t.number("penalty_smoothing", &SwingSpec::penalty_smoothing, "", 0.0, 1.0,
             "mu of the smoothed L1 penalty, in normalized-violation units", true);
    t.integer("samples_per_piece", &SwingSpec::samples_per_piece, "", 2, 1000,
              "kappa: quadrature intervals per trajectory piece");
    t.number("foot_radius", &SwingSpec::foot_radius, "m", 0.0, kMaxLength,
             "the foot as a sphere about the planned point", true);
    t.number("workspace_radius", &SwingSpec::workspace_radius, "m", 0.0, kMaxLength,
             "leg workspace: a sphere of this radius about the hip", true);
    t.integer("extra_waypoints", &SwingSpec::extra_waypoints, "", 0, kMaxExtraWaypoints,
              "free waypoints inserted inside each of the two segments at the start");
    t.integer("penalty_rounds", &SwingSpec::penalty_rounds, "", 1, 20,
              "continuation: solves per waypoint count while a limit is violated");
    t.number("penalty_growth", &SwingSpec::penalty_growth, "", 1.0, 1e3,
             "continuation: factor on the weights of the violated terms per round");
    t.integer("max_extra_waypoints", &SwingSpec::max_extra_waypoints, "", 0, kMaxExtraWaypoints,
              "refinement: free waypoints per segment the plan may grow to");
    t.mount("refinement", &SwingSpec::refinement, refinement_table());
    return t;
  }();
  return t;
}

const Table<BallParams>& ball_table() {
  static const Table<BallParams> t = [] {
    Table<BallParams> t;
    t.number("radius", &BallParams::radius, "m", 0.0, 1.0, "ball radius", true);
    t.number("mass", &BallParams::mass, "kg", 0.0, 10.0, "ball mass", true);
    t.number("restitution", &BallParams::restitution, "", 0.0, 1.0,
             "nominal foot-ball restitution alpha of the impact law", true, true);
    t.number("rolling_deceleration", &BallParams::rolling_deceleration, "m/s^2", 0.0, 10.0,
             "nominal rolling deceleration on grass");
    t.number("gravity", &BallParams::gravity, "m/s^2", 0.0, 100.0, "gravity", true);
    t.number("skid_friction", &BallParams::skid_friction, "", 0.0, 5.0,
             "sliding friction of the skid after a ground launch (0: not modelled)");
    t.check([](const BallParams& b, std::string* why) { return b.validate(why); });
    return t;
  }();
  return t;
}

const Table<StrategyParams>& strategy_table() {
  static const Table<StrategyParams> t = [] {
    Table<StrategyParams> t;
    constexpr double kDeg = 180.0 / std::numbers::pi;
    t.add(KeyInfo{"toe_half_angle", Kind::number, "deg", 0.0, 90.0, true, false, {},
                  "toe kick for goal angles within +- this"},
          [kDeg](const StrategyParams& s) { return Json(s.toe_half_angle * kDeg); },
          [kDeg](StrategyParams& s, const Json& v) { s.toe_half_angle = v.get<double>() / kDeg; });
    t.add(KeyInfo{"left_foot_below", Kind::number, "deg", -90.0, 0.0, false, false, {},
                  "the left foot's inside kick for goal angles below this"},
          [kDeg](const StrategyParams& s) { return Json(s.left_foot_below * kDeg); },
          [kDeg](StrategyParams& s, const Json& v) { s.left_foot_below = v.get<double>() / kDeg; });
    t.choice<OutwardKick>(
        "outward_kick", &StrategyParams::outward_kick, {"right_toe", "left_inside"},
        [](OutwardKick k) { return std::string(to_string(k)); },
        [](const std::string& s) { return s == "left_inside" ? OutwardKick::left_inside : OutwardKick::right_toe; },
        "kick between left_foot_below and -toe_half_angle");
    t.check([](const StrategyParams& s, std::string* why) { return s.validate(why); });
    return t;
  }();
  return t;
}

const Table<KickPlacement>& placement_table() {
  static const Table<KickPlacement> t = [] {
    Table<KickPlacement> t;
    t.number("toe_kick_point_x", &KickPlacement::toe_kick_point_x, "m", -1.0, 1.0,
             "toe kick: kick point B ahead of the hip");
    t.number("inside_kick_point_x", &KickPlacement::inside_kick_point_x, "m", -1.0, 1.0,
             "inside kick: kick point B ahead of the hip");
    t.number("kick_point_y", &KickPlacement::kick_point_y, "m", -1.0, 1.0,
             "sideways offset of B from the hip, towards the other leg");
    t.check([](const KickPlacement& p, std::string* why) { return p.validate(why); });
    return t;
  }();
  return t;
}

const Table<BezierKickOptions>& baseline_table() {
  static const Table<BezierKickOptions> t = [] {
    Table<BezierKickOptions> t;
    t.number("strike_acceleration", &BezierKickOptions::strike_acceleration, "m/s^2", 0.0, 1e3,
             "the baseline's strike and follow-through acceleration", true);
    t.number("windup_duration", &BezierKickOptions::windup_duration, "s", 0.0, 10.0,
             "the baseline's wind-up segment", true);
    t.number("set_down_duration", &BezierKickOptions::set_down_duration, "s", 0.0, 10.0,
             "the baseline's set-down segment", true);
    t.boolean("set_down_at_foothold", &BezierKickOptions::set_down_at_foothold,
              "set down at the spec's foothold (true) or under the follow-through's end");
    t.check([](const BezierKickOptions& o, std::string* why) { return o.validate(why); });
    return t;
  }();
  return t;
}

}  // namespace stoft::config
