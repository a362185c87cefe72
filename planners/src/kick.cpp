#include "stoft/planners/kick.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "stoft/model/fail.h"

namespace stoft::planners {
namespace {

constexpr double kHalfPi = 0.5 * std::numbers::pi;
constexpr double kSidewaysSlack = 5.0 * std::numbers::pi / 180.0;

bool positive(double x) { return std::isfinite(x) && x > 0.0; }

FootState mirror_state(const FootState& s, bool mirrored) {
  return FootState{mirror(s.p, mirrored), mirror(s.v, mirrored), mirror(s.a, mirrored)};
}

double yaw_of(const Eigen::Vector3d& v) { return std::atan2(v.y(), v.x()); }

// m / M of the ball and the striking foot (0 for an infinitely heavy foot).
double mass_ratio(const KickChainOptions& o) {
  return o.foot_mass > 0.0 ? o.ball.mass / o.foot_mass : 0.0;
}

// The hip height the options' floor implies (the planned point's sphere resting on the ground).
double nominal_hip_height(const KickChainOptions& o) {
  return o.swing.foot_radius - o.swing.floor_height;
}

// The ball in the hip frame for a kick point `kick_x` ahead of the hip (mirrored frame) and a
// foot velocity `v_foot` (unmirrored); returned unmirrored.
Eigen::Vector3d placement_ball(const KickChainOptions& o, double kick_x, const Eigen::Vector3d& v_foot,
                               bool mirrored, double ball_height) {
  const double contact = o.ball.radius + o.swing.foot_radius;
  const Eigen::Vector3d u = mirror(v_foot.normalized(), mirrored);
  const Eigen::Vector3d b(kick_x, o.placement.kick_point_y, ball_height - nominal_hip_height(o));
  return mirror(b + contact * u, mirrored);
}

// Both planners' first refusal: the ball and the target must be finite.
bool check_positions(const KickTask& task, std::string* why) {
  if (!task.ball.allFinite()) return fail(why, "ball: must be finite");
  if (!task.target.allFinite()) return fail(why, "target: must be finite");
  return true;
}

class StoftKickPlanner final : public KickPlanner {
 public:
  explicit StoftKickPlanner(const KickChainOptions& options) : KickPlanner(options) {}
  KickPlannerKind kind() const override { return KickPlannerKind::stoft; }

  bool decide(const KickTask& task, KickDecision* d, std::string* why) const override {
    if (!check_positions(task, why)) return false;
    if (!std::isfinite(task.impact_speed) || task.impact_speed < 0.0) {
      return fail(why, "impact_speed: must be finite and >= 0");
    }
    Eigen::Vector3d to_target = task.target - task.ball;
    to_target.z() = 0.0;
    if (to_target.norm() < 1e-6) return fail(why, "target: coincides with the ball");
    // A target just behind the sideways direction (a ball a few centimetres off its spot moves
    // a goal at 90 deg past it) is kicked as a sideways one; further back is refused.
    const double angle = yaw_of(to_target);
    const double served = std::abs(angle) <= kHalfPi + kSidewaysSlack
                              ? std::clamp(angle, -kHalfPi, kHalfPi)
                              : angle;
    d->choice = choose_kick(options_.strategy, served);
    if (!d->choice.ok) return fail(why, "target: " + d->choice.reason);
    if (task.foot) d->choice.foot = *task.foot;
    if (task.style) d->choice.style = *task.style;
    if (task.foot || task.style) {
      d->choice.reason = std::string(to_string(d->choice.foot)) + " " +
                         std::string(to_string(d->choice.style)) + " kick: as requested";
    }
    const double v_max = options_.swing.limits.v_max;
    Eigen::Vector3d v_foot;
    if (task.impact_speed > 0.0) {
      if (task.impact_speed > v_max) {
        return fail(why, "impact_speed: exceeds the foot's speed limit v_max");
      }
      v_foot = task.impact_speed * to_target.normalized();
    } else {
      std::string shot_why;
      const auto v_out = shot_velocity(options_.ball, task.ball, task.target, ShotType::ground,
                                       options_.arrival_speed,
                                       (1.0 + options_.ball.restitution) * v_max, 0.0, &shot_why);
      if (!v_out) return fail(why, "shot: " + shot_why);
      v_foot = foot_velocity_for(options_.ball, Eigen::Vector3d::Zero(), *v_out) *
               (1.0 + mass_ratio(options_));
    }
    d->foot_velocity = v_foot;
    d->ball_velocity = ball_velocity_after(options_.ball, Eigen::Vector3d::Zero(), v_foot) /
                       (1.0 + mass_ratio(options_));
    d->shot_direction = Eigen::Vector3d(v_foot.x(), v_foot.y(), 0.0).normalized();
    d->mirrored = d->choice.foot == Foot::left;
    const bool toe = d->choice.style == KickStyle::toe;
    const double kick_x =
        toe ? options_.placement.toe_kick_point_x : options_.placement.inside_kick_point_x;
    d->ball_in_hip = placement_ball(options_, kick_x, v_foot, d->mirrored, task.ball.z());
    const double shot_yaw = yaw_of(d->shot_direction);
    d->strike_yaw = toe ? shot_yaw : d->mirrored ? shot_yaw + kHalfPi : shot_yaw - kHalfPi;
    return true;
  }

  KickSwing plan(const KickDecision& decision, const KickSwingInput& input) const override {
    KickSwing s;
    s.mirrored = decision.mirrored;
    std::string why;
    if (!swing_spec(decision, input, &s.spec, &why)) {
      s.plan.status = PlanStatus::invalid_input;
      s.plan.reason = why;
      return s;
    }
    s.plan = plan_swing(s.spec, options_.solver);
    return s;
  }
};

class BaselineKickPlanner final : public KickPlanner {
 public:
  explicit BaselineKickPlanner(const KickChainOptions& options) : KickPlanner(options) {}
  KickPlannerKind kind() const override { return KickPlannerKind::baseline; }

  bool decide(const KickTask& task, KickDecision* d, std::string* why) const override {
    if (!check_positions(task, why)) return false;
    d->choice = KickChoice{Foot::right, KickStyle::toe,
                           "baseline: a straight forward kick with the right toe (no redirection)",
                           true};
    d->mirrored = false;
    d->foot_velocity = Eigen::Vector3d(options_.baseline_kick_speed, 0.0, 0.0);
    d->ball_velocity = ball_velocity_after(options_.ball, Eigen::Vector3d::Zero(), d->foot_velocity) /
                       (1.0 + mass_ratio(options_));
    d->shot_direction = Eigen::Vector3d::UnitX();
    d->ball_in_hip = placement_ball(options_, options_.placement.toe_kick_point_x,
                                    d->foot_velocity, false, task.ball.z());
    d->strike_yaw = 0.0;
    return true;
  }

  KickSwing plan(const KickDecision& decision, const KickSwingInput& input) const override {
    KickSwing s;
    std::string why;
    if (!swing_spec(decision, input, &s.spec, &why)) {
      s.plan.status = PlanStatus::invalid_input;
      s.plan.reason = why;
      return s;
    }
    s.plan = plan_bezier_kick(s.spec, options_.baseline);
    return s;
  }
};

}  // namespace

std::string_view to_string(KickPlannerKind kind) {
  return kind == KickPlannerKind::stoft ? "stoft" : "baseline";
}

std::optional<KickPlannerKind> kick_planner_from_string(std::string_view name) {
  for (const KickPlannerKind k : kKickPlanners) {
    if (to_string(k) == name) return k;
  }
  return std::nullopt;
}

bool KickPlacement::validate(std::string* why) const {
  if (!std::isfinite(toe_kick_point_x) || !std::isfinite(inside_kick_point_x) ||
      !std::isfinite(kick_point_y)) {
    return fail(why, "placement: kick points must be finite");
  }
  return true;
}

bool KickChainOptions::validate(std::string* why) const {
  std::string sub;
  if (!ball.validate(&sub)) return fail(why, "ball." + sub);
  if (!strategy.validate(&sub)) return fail(why, "strategy." + sub);
  if (!placement.validate(why)) return false;
  if (!positive(arrival_speed)) return fail(why, "arrival_speed: must be > 0");
  if (!positive(baseline_kick_speed)) return fail(why, "baseline_kick_speed: must be > 0");
  if (!std::isfinite(foot_mass) || foot_mass < 0.0) {
    return fail(why, "foot_mass: must be finite and >= 0 (0: an infinitely heavy foot)");
  }
  if (!baseline.validate(&sub)) return fail(why, "baseline." + sub);
  if (!solver.validate(&sub)) return fail(why, "solver." + sub);
  if (!positive(swing.foot_radius) || !std::isfinite(swing.floor_height)) {
    return fail(why, "swing: foot_radius must be > 0 and floor_height finite");
  }
  return true;
}

TrajectoryPoint KickSwing::at(double t) const {
  const double T = plan.swing_time;
  TrajectoryPoint s = plan.trajectory.at(std::clamp(t, 0.0, T));
  if (t >= T) s.v = s.a = s.j = Eigen::Vector3d::Zero();
  s.p = mirror(s.p, mirrored);
  s.v = mirror(s.v, mirrored);
  s.a = mirror(s.a, mirrored);
  s.j = mirror(s.j, mirrored);
  return s;
}

bool KickPlanner::swing_spec(const KickDecision& decision, const KickSwingInput& input,
                             SwingSpec* spec, std::string* why) const {
  if (!std::isfinite(input.hip_height) || input.hip_height <= options_.swing.foot_radius) {
    return fail(why, "hip_height: must exceed the foot radius");
  }
  const bool m = decision.mirrored;
  SwingSpec base = options_.swing;
  base.start = mirror_state(input.start, m);
  base.end = mirror_state(input.end, m);
  base.hip_center = Eigen::Vector3d::Zero();
  base.floor_height = base.foot_radius - input.hip_height;
  base.other_leg = input.other_leg;
  for (Capsule& c : base.other_leg) {
    c.a = mirror(c.a, m);
    c.b = mirror(c.b, m);
  }
  return kick_spec_for_shot(options_.ball, mirror(input.ball, m), mirror(decision.foot_velocity, m),
                            Eigen::Vector3d::Zero(), base, spec, why);
}

std::unique_ptr<KickPlanner> make_kick_planner(KickPlannerKind kind,
                                               const KickChainOptions& options,
                                               std::string* why) {
  if (!options.validate(why)) return nullptr;
  if (kind == KickPlannerKind::stoft) return std::make_unique<StoftKickPlanner>(options);
  return std::make_unique<BaselineKickPlanner>(options);
}

}  // namespace stoft::planners
