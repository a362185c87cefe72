// The ball model: flight and rolling against their closed forms, the impact law and its inverse,
// shots that score (checked by predicting the ball, not by re-deriving the formula), refusals,
// the kick strategy table and the kick spec a shot turns into.

#include "stoft/planners/ball.h"
#include "common/random.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <random>

namespace stoft::planners {
namespace {

constexpr double kPi = std::numbers::pi;
double rad(double deg) { return deg * kPi / 180.0; }

using test::uniform;

Eigen::Vector3d random_vector(std::mt19937_64& rng, double size) {
  return Eigen::Vector3d(uniform(rng, -size, size), uniform(rng, -size, size),
                         uniform(rng, -size, size));
}

TEST(BallPredict, FlightMatchesClosedForm) {
  const BallParams ball;
  BallState s;
  s.p = Eigen::Vector3d(0.2, -0.1, 0.5);
  s.v = Eigen::Vector3d(2.0, 1.0, 3.0);
  // Lands when 0.5 + 3 t - g t^2 / 2 = r.
  const double g = ball.gravity;
  const double landing = (3.0 + std::sqrt(9.0 + 2.0 * g * (0.5 - ball.radius))) / g;
  for (double t : {0.0, 0.01, 0.1, 0.3, 0.5, landing - 1e-6}) {
    const BallState b = predict(ball, s, t);
    const Eigen::Vector3d p = s.p + s.v * t + Eigen::Vector3d(0, 0, -0.5 * g * t * t);
    const Eigen::Vector3d v = s.v + Eigen::Vector3d(0, 0, -g * t);
    EXPECT_LT((b.p - p).norm(), 1e-12) << "t=" << t;
    EXPECT_LT((b.v - v).norm(), 1e-12) << "t=" << t;
  }
}

TEST(BallPredict, RollingStopsAtSpeedSquaredOverTwiceDeceleration) {
  BallParams ball;
  ball.rolling_deceleration = 0.25;
  BallState s;
  s.p = Eigen::Vector3d(1.0, 2.0, ball.radius);
  s.v = Eigen::Vector3d(2.0, -1.0, 0.0);
  const double speed = s.v.norm();
  const double stop_time = speed / ball.rolling_deceleration;
  const double stop_distance = speed * speed / (2.0 * ball.rolling_deceleration);
  const Eigen::Vector3d u = s.v / speed;
  for (double t : {0.5, 3.0, stop_time - 1e-3}) {
    const BallState b = predict(ball, s, t);
    EXPECT_NEAR(b.v.norm(), speed - ball.rolling_deceleration * t, 1e-12) << "t=" << t;
    EXPECT_LT((b.v.normalized() - u).norm(), 1e-12);
    EXPECT_NEAR(b.p.z(), ball.radius, 1e-15);
  }
  for (double t : {stop_time, stop_time + 1.0, 100.0}) {
    const BallState b = predict(ball, s, t);
    EXPECT_NEAR((b.p - s.p).norm(), stop_distance, 1e-12) << "t=" << t;
    EXPECT_LT((b.p - s.p - stop_distance * u).norm(), 1e-12);
    EXPECT_EQ(b.v.norm(), 0.0);
  }
}

TEST(BallPredict, FlightThenRollIsContinuousAndComposes) {
  const BallParams ball;
  BallState s;
  s.p = Eigen::Vector3d(0.0, 0.0, ball.radius);
  s.v = Eigen::Vector3d(3.0, 1.0, 2.0);  // a lofted launch from the ground
  const double landing = 2.0 * s.v.z() / ball.gravity;
  const double eps = 1e-7;
  const BallState before = predict(ball, s, landing - eps);
  const BallState after = predict(ball, s, landing + eps);
  EXPECT_LT((after.p - before.p).norm(), 1e-5);
  EXPECT_LT((after.v.head<2>() - before.v.head<2>()).norm(), 1e-5);
  EXPECT_EQ(after.v.z(), 0.0) << "the landing drops the vertical velocity (no bounce)";
  EXPECT_NEAR(after.p.z(), ball.radius, 1e-15);
  // Landing spot of the closed form.
  const BallState landed = predict(ball, s, landing);
  EXPECT_LT((landed.p.head<2>() - s.v.head<2>() * landing).norm(), 1e-12);
  // Predicting in two steps gives the same as in one, across the landing and the stop.
  for (double t1 : {0.1, landing, 1.0, 5.0}) {
    for (double t2 : {0.05, 0.7, 20.0}) {
      const BallState one = predict(ball, s, t1 + t2);
      const BallState two = predict(ball, predict(ball, s, t1), t2);
      EXPECT_LT((one.p - two.p).norm(), 1e-9) << t1 << " + " << t2;
      EXPECT_LT((one.v - two.v).norm(), 1e-9) << t1 << " + " << t2;
    }
  }
}

TEST(BallPredict, GroundBallRollsAndNonPositiveTimeIsIdentity) {
  const BallParams ball;
  BallState s;
  s.p = Eigen::Vector3d(0.0, 0.0, ball.radius);
  s.v = Eigen::Vector3d(1.0, 0.0, -0.5);  // pressed into the ground: rolls, does not fly
  const BallState b = predict(ball, s, 1.0);
  EXPECT_NEAR(b.p.x(), 1.0 - 0.5 * ball.rolling_deceleration, 1e-12);
  EXPECT_EQ(b.p.z(), ball.radius);
  EXPECT_EQ(b.v.z(), 0.0);
  const BallState same = predict(ball, s, 0.0);
  EXPECT_EQ(same.p, s.p);
  EXPECT_EQ(same.v, s.v);
}

TEST(BallImpact, InverseMatchesRestitutionLaw) {
  std::mt19937_64 rng(7);
  for (double alpha : {0.0, 0.3, 0.65, 1.0}) {
    BallParams ball;
    ball.restitution = alpha;
    for (int k = 0; k < 50; ++k) {
      const Eigen::Vector3d v_in = random_vector(rng, 2.0);
      const Eigen::Vector3d v_out = random_vector(rng, 5.0);
      const Eigen::Vector3d v_foot = foot_velocity_for(ball, v_in, v_out);
      EXPECT_LT((ball_velocity_after(ball, v_in, v_foot) - v_out).norm(), 1e-12);
      // Restitution: the velocity relative to the foot reverses and scales by alpha.
      EXPECT_LT(((v_out - v_foot) + alpha * (v_in - v_foot)).norm(), 1e-12);
    }
  }
  // A ball at rest: the foot moves along the shot at v_out / (1 + alpha).
  const BallParams ball;
  const Eigen::Vector3d v_out(3.3, 0.0, 0.0);
  EXPECT_LT((foot_velocity_for(ball, Eigen::Vector3d::Zero(), v_out) - v_out / 1.65).norm(), 1e-12);
}

struct Crossing {
  BallState state;
  double lateral = 0.0;  // along the goal line from the goal centre (m)
};

// Where the predicted ball centre first reaches the goal line (the plane of the mouth), by
// stepping the prediction and bisecting; nullopt if it stops short.
std::optional<Crossing> goal_line_crossing(const BallParams& ball, const BallState& start,
                                           const Goal& goal) {
  auto ahead = [&](double t) { return (predict(ball, start, t).p - goal.centre).dot(goal.normal); };
  double lo = 0.0, hi = 0.0;
  const double step = 1e-3;
  for (;;) {
    hi = lo + step;
    if (ahead(hi) <= 0.0) break;
    if (predict(ball, start, hi).v.norm() == 0.0 || hi > 60.0) return std::nullopt;
    lo = hi;
  }
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (ahead(mid) > 0.0 ? lo : hi) = mid;
  }
  Crossing c;
  c.state = predict(ball, start, hi);
  // z cross normal: horizontal, along the goal line.
  const Eigen::Vector3d along(-goal.normal.y(), goal.normal.x(), 0.0);
  c.lateral = (c.state.p - goal.centre).dot(along);
  return c;
}

TEST(BallShot, GroundShotCrossesTheMouthWithArrivalSpeed) {
  const BallParams ball;
  const Eigen::Vector3d ball_centre(0.3, 0.0, ball.radius);
  for (double distance : {2.0, 3.0, 5.0}) {
    for (double deg = -90.0; deg <= 90.0; deg += 15.0) {
      const Goal goal = goal_at(distance, rad(deg));
      std::string why;
      const auto v = shot_velocity(ball, ball_centre, aim_point(ball, goal, ShotType::ground),
                                   ShotType::ground, kDefaultArrivalSpeed, 5.0, 0.0, &why);
      ASSERT_TRUE(v.has_value()) << deg << " deg, " << distance << " m: " << why;
      EXPECT_EQ(v->z(), 0.0);
      BallState s;
      s.p = ball_centre;
      s.v = *v;
      const auto crossing = goal_line_crossing(ball, s, goal);
      ASSERT_TRUE(crossing.has_value()) << deg << " deg: stopped short";
      EXPECT_LE(std::abs(crossing->lateral), 0.5 * goal.width - ball.radius) << deg << " deg";
      EXPECT_LE(crossing->state.p.z(), goal.height - ball.radius);
      EXPECT_GE(crossing->state.v.norm(), kDefaultArrivalSpeed - 1e-6) << deg << " deg";
      // The slowest launch that makes it: it arrives at the asked speed, not faster.
      EXPECT_NEAR(crossing->state.v.norm(), kDefaultArrivalSpeed, 1e-3) << deg << " deg";
    }
  }
}

// The skid after a ground launch without spin, against a step-by-step integration of the
// sliding ball (v' = -mu g, w' = mu g m r / I while v > w r) and then the rolling model.
TEST(BallPredict, SkidThenRollMatchesIntegratedSlidingBall) {
  BallParams ball;
  ball.skid_friction = 0.8;
  BallState s;
  s.p = Eigen::Vector3d(0.3, -0.2, ball.radius);
  const Eigen::Vector3d u = Eigen::Vector3d(3.0, 4.0, 0.0).normalized();
  const double v0 = 3.0;
  s.v = v0 * u;
  const double h = 1e-6;
  double x = 0.0, v = v0, w = 0.0, t = 0.0;
  const double mu_g = ball.skid_friction * ball.gravity;
  while (v > w * ball.radius) {
    x += v * h - 0.5 * mu_g * h * h;
    v -= mu_g * h;
    w += mu_g * ball.mass * ball.radius / ball.inertia() * h;
    t += h;
  }
  EXPECT_NEAR(v, 0.6 * v0, 1e-4) << "a shell rolls on at 3/5 of the launch speed";
  for (const double after : {0.05, 0.5, 3.0, 20.0}) {
    const double tau = t + after;
    const double rolled = v * v / (2.0 * ball.rolling_deceleration);
    const double left = std::max(v - ball.rolling_deceleration * after, 0.0);
    const double along = x + (left > 0.0 ? v * after - 0.5 * ball.rolling_deceleration * after * after
                                         : rolled);
    const BallState p = predict(ball, s, tau);
    EXPECT_NEAR((p.p - s.p).dot(u), along, 1e-4) << after;
    EXPECT_NEAR(p.v.norm(), left, 1e-4) << after;
    EXPECT_NEAR(p.p.z(), ball.radius, 1e-12);
  }
  const BallState early = predict(ball, s, 0.5 * t);
  EXPECT_NEAR(early.v.norm(), v0 - mu_g * 0.5 * t, 1e-9) << "still sliding";
  // Without the skid model the same launch rolls from the start.
  ball.skid_friction = 0.0;
  EXPECT_NEAR(predict(ball, s, 1.0).v.norm(), v0 - ball.rolling_deceleration, 1e-12);
}

TEST(BallShot, GroundShotWithSkidArrivesAtArrivalSpeed) {
  BallParams ball;
  ball.skid_friction = 0.8;
  const Eigen::Vector3d ball_centre(0.3, 0.0, ball.radius);
  for (double distance : {0.3, 2.0, 3.0, 8.0}) {
    for (double arrival : {0.5, 1.0, 2.5}) {
      const Goal goal = goal_at(distance, rad(20.0));
      std::string why;
      const auto v = shot_velocity(ball, ball_centre, aim_point(ball, goal, ShotType::ground),
                                   ShotType::ground, arrival, 10.0, 0.0, &why);
      ASSERT_TRUE(v.has_value()) << distance << " m: " << why;
      BallState s;
      s.p = ball_centre;
      s.v = *v;
      const auto crossing = goal_line_crossing(ball, s, goal);
      ASSERT_TRUE(crossing.has_value()) << distance << " m: stopped short";
      EXPECT_NEAR(crossing->state.v.norm(), arrival, 1e-3) << distance << " m, " << arrival;
    }
  }
}

TEST(BallShot, LoftedShotPassesTheTargetPoint) {
  const BallParams ball;
  const Eigen::Vector3d ball_centre(0.3, 0.05, ball.radius);
  for (double elevation_deg : {15.0, 25.0, 40.0}) {
    for (double deg = -90.0; deg <= 90.0; deg += 30.0) {
      const Goal goal = goal_at(3.0, rad(deg));
      const Eigen::Vector3d target = aim_point(ball, goal, ShotType::lofted);
      EXPECT_NEAR(target.z(), 0.3, 1e-12);
      std::string why;
      const auto v = shot_velocity(ball, ball_centre, target, ShotType::lofted,
                                   kDefaultArrivalSpeed, 10.0, rad(elevation_deg), &why);
      ASSERT_TRUE(v.has_value()) << why;
      EXPECT_NEAR(std::atan2(v->z(), v->head<2>().norm()), rad(elevation_deg), 1e-12);
      BallState s;
      s.p = ball_centre;
      s.v = *v;
      const auto crossing = goal_line_crossing(ball, s, goal);
      ASSERT_TRUE(crossing.has_value());
      EXPECT_LT((crossing->state.p - target).norm(), 1e-6) << elevation_deg << " deg up, " << deg;
      EXPECT_GE(crossing->state.p.z(), ball.radius);
      EXPECT_LE(crossing->state.p.z(), goal.height - ball.radius);
      EXPECT_GE(crossing->state.v.norm(), kDefaultArrivalSpeed);
    }
  }
}

TEST(BallShot, RefusesWhatMaxSpeedCannotReach) {
  const BallParams ball;
  const Eigen::Vector3d ball_centre(0.3, 0.0, ball.radius);
  std::string why;
  // Rolling 60 m at 0.25 m/s^2 needs sqrt(0.25 + 30) = 5.5 m/s.
  EXPECT_FALSE(shot_velocity(ball, ball_centre, Eigen::Vector3d(60.3, 0, 0), ShotType::ground,
                             kDefaultArrivalSpeed, 5.0, 0.0, &why));
  EXPECT_NE(why.find("above max_speed"), std::string::npos) << why;
  EXPECT_TRUE(shot_velocity(ball, ball_centre, Eigen::Vector3d(45.3, 0, 0), ShotType::ground,
                            kDefaultArrivalSpeed, 5.0));
  // A 20 deg lob over 30 m needs about 21 m/s.
  EXPECT_FALSE(shot_velocity(ball, ball_centre, Eigen::Vector3d(30.3, 0, 0.3), ShotType::lofted,
                             kDefaultArrivalSpeed, 5.0, rad(20.0)));
  // Too flat to rise to the bar height over 1 m.
  EXPECT_FALSE(shot_velocity(ball, ball_centre, Eigen::Vector3d(1.3, 0, 0.5), ShotType::lofted,
                             kDefaultArrivalSpeed, 50.0, rad(5.0), &why));
  EXPECT_EQ(why.rfind("elevation:", 0), 0u) << why;
  // A steep lob arrives slower than asked (about 2.7 m/s).
  EXPECT_FALSE(shot_velocity(ball, ball_centre, Eigen::Vector3d(1.3, 0, 0.45), ShotType::lofted,
                             4.0, 50.0, rad(60.0), &why));
  EXPECT_NE(why.find("below arrival_speed"), std::string::npos) << why;
}

TEST(BallShot, InvalidInputNamesTheField) {
  const Eigen::Vector3d ball_centre(0.3, 0.0, 0.1125);
  const Eigen::Vector3d target(3.0, 0.0, 0.0);
  std::string why;
  BallParams bad;
  bad.radius = -1.0;
  EXPECT_FALSE(shot_velocity(bad, ball_centre, target, ShotType::ground, 0.5, 5.0, 0.0, &why));
  EXPECT_EQ(why.rfind("ball.radius:", 0), 0u) << why;
  const BallParams ball;
  EXPECT_FALSE(shot_velocity(ball, ball_centre, target, ShotType::ground, -0.5, 5.0, 0.0, &why));
  EXPECT_EQ(why.rfind("arrival_speed:", 0), 0u) << why;
  EXPECT_FALSE(shot_velocity(ball, ball_centre, target, ShotType::ground, 0.5, 0.0, 0.0, &why));
  EXPECT_EQ(why.rfind("max_speed:", 0), 0u) << why;
  EXPECT_FALSE(shot_velocity(ball, ball_centre, target, ShotType::lofted, 0.5, 5.0, 0.0, &why));
  EXPECT_EQ(why.rfind("elevation:", 0), 0u) << why;
  EXPECT_FALSE(shot_velocity(ball, ball_centre, Eigen::Vector3d(0.3, 0.0, 2.0), ShotType::ground,
                             0.5, 5.0, 0.0, &why));
  EXPECT_EQ(why.rfind("target:", 0), 0u) << why;
  EXPECT_FALSE(shot_velocity(ball, Eigen::Vector3d(NAN, 0, 0), target, ShotType::ground, 0.5, 5.0,
                             0.0, &why));
  EXPECT_EQ(why.rfind("ball_centre:", 0), 0u) << why;
}

TEST(BallParamsTest, ValidationNamesTheField) {
  std::string why;
  EXPECT_TRUE(BallParams{}.validate(&why)) << why;
  struct Case {
    void (*edit)(BallParams&);
    const char* field;
  };
  const Case cases[] = {
      {[](BallParams& b) { b.radius = 0.0; }, "radius:"},
      {[](BallParams& b) { b.mass = -1.0; }, "mass:"},
      {[](BallParams& b) { b.restitution = 1.2; }, "restitution:"},
      {[](BallParams& b) { b.restitution = NAN; }, "restitution:"},
      {[](BallParams& b) { b.rolling_deceleration = -0.1; }, "rolling_deceleration:"},
      {[](BallParams& b) { b.gravity = INFINITY; }, "gravity:"},
  };
  for (const Case& c : cases) {
    BallParams b;
    c.edit(b);
    EXPECT_FALSE(b.validate(&why)) << c.field;
    EXPECT_EQ(why.rfind(c.field, 0), 0u) << why;
  }
  StrategyParams s;
  s.toe_half_angle = 0.0;
  EXPECT_FALSE(s.validate(&why));
  EXPECT_EQ(why.rfind("toe_half_angle:", 0), 0u) << why;
  s = StrategyParams{};
  s.left_foot_below = -0.1;  // inside the toe kick's range
  EXPECT_FALSE(s.validate(&why));
  EXPECT_EQ(why.rfind("left_foot_below:", 0), 0u) << why;
}

// The documented table, one degree at a time.
TEST(KickStrategy, TableOverMinus90To90) {
  const StrategyParams params;
  for (int deg = -90; deg <= 90; ++deg) {
    const KickChoice c = choose_kick(params, rad(deg));
    ASSERT_TRUE(c.ok) << deg << ": " << c.reason;
    EXPECT_FALSE(c.reason.empty());
    Foot foot = Foot::right;
    KickStyle style = KickStyle::toe;
    if (deg > 30) {
      style = KickStyle::inside;
    } else if (deg < -60) {
      foot = Foot::left;
      style = KickStyle::inside;
    }
    EXPECT_EQ(c.foot, foot) << deg << " deg: " << c.reason;
    EXPECT_EQ(c.style, style) << deg << " deg: " << c.reason;
  }
  // The boundaries belong to the toe kick and to the outward band.
  EXPECT_EQ(choose_kick(params, params.toe_half_angle).style, KickStyle::toe);
  EXPECT_EQ(choose_kick(params, -params.toe_half_angle).style, KickStyle::toe);
  EXPECT_EQ(choose_kick(params, params.left_foot_below).foot, Foot::right);
  EXPECT_NE(choose_kick(params, rad(-45)).reason.find("turned out"), std::string::npos);
  EXPECT_NE(choose_kick(params, rad(-75)).reason.find("left inside"), std::string::npos);
}

TEST(KickStrategy, LeftInsideOptionForTheOutwardBand) {
  StrategyParams params;
  params.outward_kick = OutwardKick::left_inside;
  for (int deg = -60; deg < -30; ++deg) {
    const KickChoice c = choose_kick(params, rad(deg));
    EXPECT_EQ(c.foot, Foot::left) << deg;
    EXPECT_EQ(c.style, KickStyle::inside) << deg;
  }
  EXPECT_EQ(choose_kick(params, rad(-29)).foot, Foot::right);
}

TEST(KickStrategy, RefusesAnglesItCannotServe) {
  const StrategyParams params;
  const KickChoice behind = choose_kick(params, rad(120));
  EXPECT_FALSE(behind.ok);
  EXPECT_EQ(behind.style, KickStyle::inside) << "the choice for +90 deg";
  EXPECT_EQ(behind.reason.rfind("shot_angle:", 0), 0u) << behind.reason;
  EXPECT_FALSE(choose_kick(params, NAN).ok);
  StrategyParams bad;
  bad.toe_half_angle = -1.0;
  const KickChoice invalid = choose_kick(bad, 0.0);
  EXPECT_FALSE(invalid.ok);
  EXPECT_NE(invalid.reason.find("toe_half_angle"), std::string::npos);
}

TEST(KickSpec, PlacesTheFootSphereBehindTheBallAndPlans) {
  const BallParams ball;
  const SwingSpec base = default_kick_spec();
  // The paper's ball 0.3 m ahead of the hip, on the ground (hip 0.74 m up).
  const Eigen::Vector3d ball_hip(0.3, 0.0, -0.74 + ball.radius);
  const Eigen::Vector3d ball_ground(0.3, 0.0, ball.radius);
  const Goal goal = goal_at(3.0, rad(20.0));
  const auto v_out = shot_velocity(ball, ball_ground, aim_point(ball, goal, ShotType::ground),
                                   ShotType::ground, kDefaultArrivalSpeed, 5.0);
  ASSERT_TRUE(v_out);
  const Eigen::Vector3d v_foot = foot_velocity_for(ball, Eigen::Vector3d::Zero(), *v_out);
  const SwingSpec spec = kick_spec_for_shot(ball, ball_hip, v_foot, base);
  EXPECT_EQ(spec.mode, SwingMode::kick);
  EXPECT_EQ(spec.via_velocity, v_foot);
  const Eigen::Vector3d offset = ball_hip - spec.via;
  EXPECT_NEAR(offset.norm(), ball.radius + base.foot_radius, 1e-12);
  EXPECT_LT((offset.normalized() - v_out->normalized()).norm(), 1e-12) << "behind along the shot";
  EXPECT_EQ(spec.end.p, base.end.p);
  std::string why;
  ASSERT_TRUE(spec.validate(&why)) << why;
  const SwingPlan plan = plan_swing(spec);
  EXPECT_TRUE(plan.ok()) << plan.reason;
  // The foot meets the ball where and how the shot needs.
  const TrajectoryPoint b = plan.trajectory.at(plan.impact_time);
  EXPECT_LT((b.v - v_foot).norm(), 1e-9);
  EXPECT_NEAR((b.p - ball_hip).norm(), ball.radius + base.foot_radius, 1e-9);
}

TEST(KickSpec, MovingBallUsesTheImpulseDirectionAndRefusalsNameTheField) {
  const BallParams ball;
  const SwingSpec base = default_kick_spec();
  const Eigen::Vector3d ball_hip(0.3, 0.0, -0.74 + ball.radius);
  const Eigen::Vector3d v_in(0.0, 0.5, 0.0);
  const Eigen::Vector3d v_out(2.5, 0.0, 0.0);
  const Eigen::Vector3d v_foot = foot_velocity_for(ball, v_in, v_out);
  SwingSpec spec;
  std::string why;
  ASSERT_TRUE(kick_spec_for_shot(ball, ball_hip, v_foot, v_in, base, &spec, &why)) << why;
  const Eigen::Vector3d normal = (ball_hip - spec.via).normalized();
  EXPECT_LT((normal - (v_out - v_in).normalized()).norm(), 1e-12);

  // A 40 deg lob puts the foot sphere below the floor: refused by name, nothing clamped.
  const Eigen::Vector3d lob(2.0 * std::cos(rad(40)), 0.0, 2.0 * std::sin(rad(40)));
  const SwingSpec unchecked = kick_spec_for_shot(ball, ball_hip, lob, base);
  EXPECT_FALSE(unchecked.validate(&why));
  EXPECT_EQ(why.rfind("kick_pos:", 0), 0u) << why;
  EXPECT_NE(why.find("below the floor"), std::string::npos) << why;
  EXPECT_FALSE(kick_spec_for_shot(ball, ball_hip, lob, Eigen::Vector3d::Zero(), base, &spec, &why));
  EXPECT_EQ(why.rfind("kick_pos:", 0), 0u) << why;
  // Too fast for the leg.
  EXPECT_FALSE(kick_spec_for_shot(ball, ball_hip, Eigen::Vector3d(6, 0, 0), Eigen::Vector3d::Zero(),
                                  base, &spec, &why));
  EXPECT_EQ(why.rfind("kick_vel:", 0), 0u) << why;
  EXPECT_FALSE(kick_spec_for_shot(ball, ball_hip, v_in, v_in, base, &spec, &why));
  EXPECT_EQ(why.rfind("v_foot:", 0), 0u) << why;
  EXPECT_FALSE(kick_spec_for_shot(ball, ball_hip, Eigen::Vector3d::Zero(), base).validate(&why));
  EXPECT_EQ(why.rfind("kick_vel:", 0), 0u) << why;
}

}  // namespace
}  // namespace stoft::planners
