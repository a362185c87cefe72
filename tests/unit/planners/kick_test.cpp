// The kick chain behind its interface (planners/kick.h): both planners from the registry, the
// strategy's decisions against the impact law, plans that strike the ball where and as the
// decision says, and refusals that name the field.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "stoft/planners/kick.h"

namespace stoft::planners {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

KickChainOptions options() { return KickChainOptions{}; }

KickTask task_at(double angle_deg, double distance = 3.0) {
  KickTask t;
  t.ball = Eigen::Vector3d(0.0, 0.0, 0.1125);
  t.target = Eigen::Vector3d(distance * std::cos(angle_deg * kDeg), distance * std::sin(angle_deg * kDeg), 0.0);
  return t;
}

// The leg at rest under the hip, the other leg standing: the floating-foot lab's stance.
KickSwingInput stance_input(const KickDecision& d) {
  const SwingSpec base = default_kick_spec();
  KickSwingInput in;
  in.start = base.start;
  in.end = base.end;
  in.ball = d.ball_in_hip;
  in.other_leg = base.other_leg;
  for (Capsule& c : in.other_leg) {
    c.a = mirror(c.a, d.mirrored);
    c.b = mirror(c.b, d.mirrored);
  }
  return in;
}

TEST(KickRegistry, NamesRoundTrip) {
  for (const KickPlannerKind k : kKickPlanners) {
    const auto back = kick_planner_from_string(to_string(k));
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(*back, k);
    std::string why;
    const auto planner = make_kick_planner(k, options(), &why);
    ASSERT_NE(planner, nullptr) << why;
    EXPECT_EQ(planner->kind(), k);
  }
  EXPECT_FALSE(kick_planner_from_string("bezier").has_value());
}

TEST(KickRegistry, RefusesInvalidOptionsNamingTheField) {
  KickChainOptions o = options();
  o.arrival_speed = -1.0;
  std::string why;
  EXPECT_EQ(make_kick_planner(KickPlannerKind::stoft, o, &why), nullptr);
  EXPECT_NE(why.find("arrival_speed"), std::string::npos) << why;
}

// The strategy's foot and style per angle, and the impact law: the ball leaves along the shot
// (towards the target) at (1 + alpha) times the foot's speed.
TEST(StoftKick, DecisionsFollowTheStrategyAndTheImpactLaw) {
  const auto planner = make_kick_planner(KickPlannerKind::stoft, options(), nullptr);
  const struct {
    double angle;
    Foot foot;
    KickStyle style;
  } cases[] = {{0.0, Foot::right, KickStyle::toe},
               {60.0, Foot::right, KickStyle::inside},
               {-45.0, Foot::right, KickStyle::toe},
               {-80.0, Foot::left, KickStyle::inside}};
  for (const auto& c : cases) {
    KickDecision d;
    std::string why;
    ASSERT_TRUE(planner->decide(task_at(c.angle), &d, &why)) << c.angle << ": " << why;
    EXPECT_EQ(d.choice.foot, c.foot) << c.angle;
    EXPECT_EQ(d.choice.style, c.style) << c.angle;
    EXPECT_EQ(d.mirrored, c.foot == Foot::left);
    const double shot_yaw = std::atan2(d.shot_direction.y(), d.shot_direction.x());
    EXPECT_NEAR(shot_yaw, c.angle * kDeg, 1e-9);
    const double alpha = options().ball.restitution;
    EXPECT_NEAR((d.ball_velocity - (1.0 + alpha) * d.foot_velocity).norm(), 0.0, 1e-12);
    // The ball sits one contact distance beyond the kick point along the shot.
    const Eigen::Vector3d b = d.ball_in_hip - (options().ball.radius + 0.05) * d.shot_direction;
    const KickPlacement& p = options().placement;
    EXPECT_NEAR(b.x(), c.style == KickStyle::toe ? p.toe_kick_point_x : p.inside_kick_point_x, 1e-12);
    EXPECT_NEAR(b.y(), 0.0, 1e-12);
    // A toe kick's foot points along the shot; an inside kick's inside faces it.
    const double expected_yaw = c.style == KickStyle::toe ? shot_yaw
                                : c.foot == Foot::left   ? shot_yaw + 0.5 * std::numbers::pi
                                                         : shot_yaw - 0.5 * std::numbers::pi;
    EXPECT_NEAR(d.strike_yaw, expected_yaw, 1e-12);
  }
}

// Planned from the stance, each kick passes the kick point with the decided foot velocity at
// the impact time, back in the unmirrored frame.
TEST(StoftKick, PlansStrikeTheBallAsDecided) {
  const auto planner = make_kick_planner(KickPlannerKind::stoft, options(), nullptr);
  for (const double angle : {0.0, 50.0, -80.0}) {
    KickDecision d;
    ASSERT_TRUE(planner->decide(task_at(angle), &d, nullptr));
    const KickSwing s = planner->plan(d, stance_input(d));
    ASSERT_TRUE(s.plan.ok()) << angle << ": " << to_string(s.plan.status) << " " << s.plan.reason;
    const TrajectoryPoint hit = s.at(s.plan.impact_time);
    const Eigen::Vector3d b = d.ball_in_hip - (options().ball.radius + 0.05) * d.shot_direction;
    EXPECT_NEAR((hit.p - b).norm(), 0.0, 1e-6) << angle;
    EXPECT_NEAR((hit.v - d.foot_velocity).norm(), 0.0, 1e-6) << angle;
    // At rest at the foothold after the swing.
    const TrajectoryPoint end = s.at(s.plan.swing_time + 0.1);
    EXPECT_NEAR((end.p - stance_input(d).end.p).norm(), 0.0, 1e-6);
    EXPECT_EQ(end.v.norm(), 0.0);
  }
}

TEST(BaselineKick, KicksStraightAtItsFixedSpeedWhateverTheTarget) {
  KickChainOptions o = options();
  const auto planner = make_kick_planner(KickPlannerKind::baseline, o, nullptr);
  for (const double angle : {0.0, 45.0, -70.0}) {
    KickDecision d;
    ASSERT_TRUE(planner->decide(task_at(angle), &d, nullptr));
    EXPECT_EQ(d.choice.foot, Foot::right);
    EXPECT_EQ(d.choice.style, KickStyle::toe);
    EXPECT_NEAR((d.foot_velocity - Eigen::Vector3d(o.baseline_kick_speed, 0, 0)).norm(), 0.0, 1e-12);
    const KickSwing s = planner->plan(d, stance_input(d));
    ASSERT_NE(s.plan.status, PlanStatus::invalid_input) << s.plan.reason;
    EXPECT_NEAR((s.at(s.plan.impact_time).v - d.foot_velocity).norm(), 0.0, 1e-6);
  }
}

TEST(StoftKick, RefusesWhatCannotBeServed) {
  const auto planner = make_kick_planner(KickPlannerKind::stoft, options(), nullptr);
  KickDecision d;
  std::string why;
  // Behind the robot.
  EXPECT_FALSE(planner->decide(task_at(120.0), &d, &why));
  EXPECT_EQ(why.rfind("target: ", 0), 0u) << why;
  // Faster than the foot may move.
  KickTask fast = task_at(0.0);
  fast.impact_speed = 6.0;
  EXPECT_FALSE(planner->decide(fast, &d, &why));
  EXPECT_NE(why.find("impact_speed"), std::string::npos) << why;
  // A goal too far for the foot's speed limit.
  EXPECT_FALSE(planner->decide(task_at(0.0, 200.0), &d, &why));
  EXPECT_EQ(why.rfind("shot: ", 0), 0u) << why;
  // A ball out of the leg's reach: the plan is refused naming the kick point.
  ASSERT_TRUE(planner->decide(task_at(0.0), &d, &why));
  KickSwingInput far = stance_input(d);
  far.ball.x() += 1.0;
  const KickSwing s = planner->plan(d, far);
  EXPECT_EQ(s.plan.status, PlanStatus::invalid_input);
  EXPECT_NE(s.plan.reason.find("kick_pos"), std::string::npos) << s.plan.reason;
}

}  // namespace
}  // namespace stoft::planners
