// One short episode of the foot-kick lab per planner, checked against the lab's acceptance
// figures for a single kick.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "stoft/sim/foot_kick.h"

namespace stoft::sim {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

FootKickResult run(KickPlannerKind planner, double angle_deg, std::uint64_t seed) {
  FootKickConfig c;
  c.planner = planner;
  c.angle = angle_deg * kDegree;
  c.seed = seed;
  MjcfCompiler compiler;
  return run_foot_kick(c, compiler);
}

void expect_planned_impact(const FootKickResult& r) {
  EXPECT_NEAR(r.measured_impact_speed, r.planned_impact_speed, 0.05 * r.planned_impact_speed);
  EXPECT_NEAR(r.ball_speed_after, r.predicted_ball_speed, 0.10 * r.predicted_ball_speed);
  EXPECT_NEAR(r.measured_impact_time, r.planned_impact_time, 0.02);
  EXPECT_EQ(r.warnings, 0);
}

TEST(Episode, StoftToeKickStraightAheadScores) {
  const FootKickResult r = run(KickPlannerKind::stoft, 0.0, 1);
  ASSERT_EQ(r.outcome, Outcome::scored) << r.error << r.plan_reason;
  EXPECT_TRUE(r.scored);
  EXPECT_EQ(r.foot, planners::Foot::right);
  EXPECT_EQ(r.style, planners::KickStyle::toe);
  EXPECT_TRUE(r.plan_status == planners::PlanStatus::converged ||
              r.plan_status == planners::PlanStatus::feasible);
  ASSERT_TRUE(r.crossing_y && r.crossing_z);
  EXPECT_LT(std::abs(*r.crossing_y), 0.45);
  EXPECT_NEAR(*r.crossing_z, 0.1125, 0.01) << "a ground shot";
  expect_planned_impact(r);
}

TEST(Episode, StoftLeftInsideKickScores) {
  const FootKickResult r = run(KickPlannerKind::stoft, -80.0, 3);
  ASSERT_EQ(r.outcome, Outcome::scored) << r.error << r.plan_reason;
  EXPECT_EQ(r.foot, planners::Foot::left);
  EXPECT_EQ(r.style, planners::KickStyle::inside);
  expect_planned_impact(r);
}

TEST(Episode, BaselineKicksStraightWhateverTheGoal) {
  const FootKickResult centre = run(KickPlannerKind::baseline, 0.0, 1);
  EXPECT_EQ(centre.outcome, Outcome::scored) << centre.plan_reason;
  expect_planned_impact(centre);
  const FootKickResult side = run(KickPlannerKind::baseline, 45.0, 1);
  EXPECT_FALSE(side.scored);
  // The baseline's shot direction is its own, straight ahead: the ball leaves along it, which
  // is 45 deg right of the goal.
  EXPECT_NEAR(side.ball_direction_error, 0.0, 6.0 * kDegree)
      << "the ball leaves straight ahead, 45 deg right of the goal";
  EXPECT_FALSE(side.crossing_y.has_value() && std::abs(*side.crossing_y) < 0.45);
}

TEST(Episode, SameSeedSameEpisodeOtherSeedOtherNoise) {
  const FootKickResult a = run(KickPlannerKind::stoft, 20.0, 7);
  const FootKickResult b = run(KickPlannerKind::stoft, 20.0, 7);
  const FootKickResult c = run(KickPlannerKind::stoft, 20.0, 8);
  EXPECT_EQ(a.crossing_y, b.crossing_y);
  EXPECT_EQ(a.ball_speed_after, b.ball_speed_after);
  EXPECT_EQ(a.ball_offset, b.ball_offset);
  EXPECT_NE(a.ball_offset, c.ball_offset);
  EXPECT_NE(a.restitution, c.restitution);
}

TEST(Episode, RefusedConfigIsAnErrorNamingTheField) {
  FootKickConfig c;
  c.angle = 2.0;  // rad, beyond 90 deg
  MjcfCompiler compiler;
  const FootKickResult r = run_foot_kick(c, compiler);
  EXPECT_EQ(r.outcome, Outcome::error);
  EXPECT_NE(r.error.find("angle"), std::string::npos) << r.error;
}

}  // namespace
}  // namespace stoft::sim
