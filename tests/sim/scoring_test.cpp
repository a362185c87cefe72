// The scoring geometry: hand-placed ball paths across the goal line of goals straight ahead and
// at an angle.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "stoft/planners/ball.h"
#include "stoft/sim/scoring.h"

namespace stoft::sim {
namespace {

constexpr double kR = 0.1125;

planners::Goal ahead() {
  planners::Goal g;  // centre (3, 0, 0), facing -x, 0.9 x 0.6 x 0.6
  return g;
}

TEST(Scoring, StraightAheadInWideAndOver) {
  const planners::Goal g = ahead();
  struct Case {
    Eigen::Vector3d before, after;
    bool crosses, scored;
    double y, z;
  };
  const Case cases[] = {
      {{2.9, 0.0, kR}, {3.1, 0.0, kR}, true, true, 0.0, kR},            // centre
      {{2.9, -0.3, kR}, {3.1, -0.3, kR}, true, true, -0.3, kR},         // y: left seen from the field
      {{2.9, 0.44, kR}, {3.1, 0.44, kR}, true, true, 0.44, kR},         // just inside a post
      {{2.9, 0.46, kR}, {3.1, 0.46, kR}, true, false, 0.46, kR},        // just wide
      {{2.9, -0.8, kR}, {3.1, -0.8, kR}, true, false, -0.8, kR},        // wide
      {{2.9, 0.0, 0.59}, {3.1, 0.0, 0.59}, true, true, 0.0, 0.59},      // under the bar
      {{2.9, 0.0, 0.61}, {3.1, 0.0, 0.61}, true, false, 0.0, 0.61},     // over the bar
      {{2.0, 0.0, kR}, {2.9, 0.0, kR}, false, false, 0.0, 0.0},         // short of the line
      {{3.1, 0.0, kR}, {2.9, 0.0, kR}, false, false, 0.0, 0.0},         // coming out of the net
  };
  for (const Case& c : cases) {
    const auto crossing = goal_crossing(g, c.before, c.after);
    ASSERT_EQ(crossing.has_value(), c.crosses) << c.before.transpose();
    if (!crossing) continue;
    EXPECT_EQ(crossing->scored, c.scored) << c.before.transpose();
    EXPECT_NEAR(crossing->y, c.y, 1e-12);
    EXPECT_NEAR(crossing->z, c.z, 1e-12);
  }
}

TEST(Scoring, CrossingPointIsInterpolated) {
  const planners::Goal g = ahead();
  // From (2.8, 0.1) to (3.2, 0.3): the line x = 3 is met halfway, at y = 0.2.
  const auto c = goal_crossing(g, {2.8, 0.1, kR}, {3.2, 0.3, 0.2});
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->point.x(), 3.0, 1e-12);
  EXPECT_NEAR(c->y, 0.2, 1e-12);
  EXPECT_NEAR(c->z, 0.5 * (kR + 0.2), 1e-12);
  EXPECT_TRUE(c->scored);
}

TEST(Scoring, GoalAtAnAngle) {
  const double angle = 60.0 * std::numbers::pi / 180.0;
  const planners::Goal g = planners::goal_at(3.0, angle);
  const Eigen::Vector3d u(std::cos(angle), std::sin(angle), 0.0);
  const Eigen::Vector3d lateral = goal_lateral(g);
  EXPECT_NEAR(lateral.dot(u), 0.0, 1e-12);
  EXPECT_LT(lateral.x() * u.y() - lateral.y() * u.x(), 0.0) << "lateral is left of the shot";
  const Eigen::Vector3d z(0.0, 0.0, kR);
  // Along the shot line from the origin: the centre of the mouth.
  auto centre = goal_crossing(g, 2.9 * u + z, 3.1 * u + z);
  ASSERT_TRUE(centre);
  EXPECT_TRUE(centre->scored);
  EXPECT_NEAR(centre->y, 0.0, 1e-12);
  // Shifted 0.4 m along the goal line: in; 0.5 m: wide.
  EXPECT_TRUE(goal_crossing(g, 2.9 * u + 0.4 * lateral + z, 3.1 * u + 0.4 * lateral + z)->scored);
  const auto wide = goal_crossing(g, 2.9 * u + 0.5 * lateral + z, 3.1 * u + 0.5 * lateral + z);
  ASSERT_TRUE(wide);
  EXPECT_FALSE(wide->scored);
  EXPECT_NEAR(wide->y, 0.5, 1e-12);
  // A straight-ahead shot crosses this goal's plane far outside the posts.
  const auto straight = goal_crossing(g, Eigen::Vector3d(2.9, 0, kR), Eigen::Vector3d(6.1, 0, kR));
  ASSERT_TRUE(straight);
  EXPECT_FALSE(straight->scored);
}

TEST(Scoring, MouthEdges) {
  const planners::Goal g = ahead();
  EXPECT_TRUE(in_goal_mouth(g, 0.0, 0.0));
  EXPECT_TRUE(in_goal_mouth(g, -0.449, 0.599));
  EXPECT_FALSE(in_goal_mouth(g, 0.45, 0.1));
  EXPECT_FALSE(in_goal_mouth(g, 0.0, 0.6));
  EXPECT_FALSE(in_goal_mouth(g, 0.0, -0.01));
}

}  // namespace
}  // namespace stoft::sim
