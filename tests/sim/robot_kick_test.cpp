// The whole robot kicks (sim/robot_kick.h): a short kick in MuJoCo that scores with the robot
// standing after it, the impact measured against the plan, a walking approach with the Kalman
// filter, a fast short swing, and a kick the strategy refuses before the leg lifts, the robot
// standing on.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "stoft/sim/robot_kick.h"

namespace stoft::sim {
namespace {

RobotKickResult kick(double angle_deg, planners::KickPlannerKind planner, double distance = 3.0) {
  RobotKickConfig c;
  c.kick.angle = angle_deg * std::numbers::pi / 180.0;
  c.kick.distance = distance;
  c.kick.planner = planner;
  c.kick.seed = 3;
  c.stand_after = 1.0;
  MjcfCompiler compiler;
  return run_robot_kick(c, compiler);
}

TEST(RobotKick, StraightStoftKickScoresAndTheRobotStands) {
  const RobotKickResult r = kick(0.0, planners::KickPlannerKind::stoft);
  ASSERT_NE(r.shot.outcome, Outcome::error) << r.shot.error;
  EXPECT_FALSE(r.fell);
  EXPECT_TRUE(r.stood_after);
  EXPECT_EQ(r.kick_phase, "done");
  EXPECT_EQ(r.shot.outcome, Outcome::scored) << to_string(r.shot.outcome);
  // The foot meets the plan at impact: speed within 10 %, point within 2 cm.
  EXPECT_LT(r.impact_speed_error, 0.10);
  EXPECT_LT(r.impact_point_error, 0.02);
  EXPECT_GT(r.single_support, 0.2);
  EXPECT_NEAR(r.single_support, r.planned_swing_time, 0.05);
  EXPECT_LT(r.max_heading_change, 10.0 * std::numbers::pi / 180.0);
}

TEST(RobotKick, SideKickWithTheInsideOfTheFootScores) {
  const RobotKickResult r = kick(60.0, planners::KickPlannerKind::stoft);
  ASSERT_NE(r.shot.outcome, Outcome::error) << r.shot.error;
  EXPECT_EQ(r.shot.style, planners::KickStyle::inside);
  EXPECT_FALSE(r.fell);
  EXPECT_EQ(r.shot.outcome, Outcome::scored) << to_string(r.shot.outcome);
}

// Walking up to the ball leaves the feet wider than the hips: the weight shift must still bring
// the CoM to rest inside the standing foot's line (a line foot cannot brake it past the line),
// with the Kalman filter's estimate.
TEST(RobotKick, WalkingApproachWithTheKalmanFilterScores) {
  RobotKickConfig c;
  c.approach = KickApproach::walk;
  c.estimator = control::EstimatorKind::kf;
  c.kick.seed = 1;
  c.stand_after = 1.0;
  MjcfCompiler compiler;
  const RobotKickResult r = run_robot_kick(c, compiler);
  ASSERT_NE(r.shot.outcome, Outcome::error) << r.shot.error;
  EXPECT_FALSE(r.fell);
  EXPECT_EQ(r.kick_phase, "done");
  EXPECT_EQ(r.shot.outcome, Outcome::scored) << to_string(r.shot.outcome);
  EXPECT_LT(r.impact_speed_error, 0.10);
}

// Standing 11 cm from its stance (as the runtime's robot does), the robot steps there first;
// sideways steps leave the feet too close for the weight shift, so it squares its stance.
TEST(RobotKick, StartingAwayFromTheStanceStepsThereAndScores) {
  RobotKickConfig c;
  c.kick.angle = 21.0 * std::numbers::pi / 180.0;
  c.kick.seed = 1;
  c.start_offset = Eigen::Vector2d(-0.1, 0.05);
  c.stand_after = 1.0;
  MjcfCompiler compiler;
  const RobotKickResult r = run_robot_kick(c, compiler);
  ASSERT_NE(r.shot.outcome, Outcome::error) << r.shot.error;
  EXPECT_FALSE(r.fell);
  EXPECT_EQ(r.kick_phase, "done");
  EXPECT_EQ(r.shot.outcome, Outcome::scored) << to_string(r.shot.outcome);
}

// The paper's hardware-like kick: 3 m/s on a swing of about 0.6 s (a_max 30 m/s^2, rho 1e6),
// the foot at the planned speed, the robot up after it.
TEST(RobotKick, FastShortSwingMeetsThePlannedSpeed) {
  RobotKickConfig c;
  c.impact_speed = 3.0;
  c.chain.ball_ahead = 0.33;
  c.chain.a_max = 30.0;
  c.chain.rho = 1e6;
  c.kick.seed = 1;
  c.stand_after = 1.0;
  MjcfCompiler compiler;
  const RobotKickResult r = run_robot_kick(c, compiler);
  ASSERT_NE(r.shot.outcome, Outcome::error) << r.shot.error;
  EXPECT_FALSE(r.fell);
  EXPECT_NEAR(r.shot.planned_impact_speed, 3.0, 1e-6);
  EXPECT_LT(r.impact_speed_error, 0.05);
  EXPECT_LT(r.impact_point_error, 0.02);
  EXPECT_GT(r.single_support, 0.5);
  EXPECT_LT(r.single_support, 0.75);
  EXPECT_EQ(r.shot.outcome, Outcome::scored) << to_string(r.shot.outcome);
}

TEST(RobotKick, RefusedKickLeavesTheRobotStanding) {
  // 40 m needs a foot faster than v_max: the kick is refused before any step.
  const RobotKickResult r = kick(0.0, planners::KickPlannerKind::stoft, 40.0);
  ASSERT_NE(r.shot.outcome, Outcome::error) << r.shot.error;
  EXPECT_EQ(r.shot.outcome, Outcome::not_kicked);
  EXPECT_EQ(r.kick_phase, "refused");
  EXPECT_NE(r.refusal.find("v_max"), std::string::npos) << r.refusal;
  EXPECT_FALSE(r.fell);
  EXPECT_TRUE(r.stood_after);
  EXPECT_EQ(r.plans, 0) << "refused before the swing from the robot's state was planned";
  EXPECT_EQ(r.single_support, 0.0);
}

}  // namespace
}  // namespace stoft::sim
