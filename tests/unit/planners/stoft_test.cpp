// The STOFT planner end to end: pins, limits, backswing, solver agreement and refusals.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <sstream>
#include <vector>

#include "stoft/planners/penalty.h"
#include "stoft/planners/stoft.h"
#include "stoft/solvers/registry.h"
#include "common/random.h"

namespace stoft::planners {
namespace {

using test::uniform;

// Independent of check_trajectory: samples the trajectory through Trajectory::at on a grid of
// its own and asserts the spec's limits.
void expect_within_limits(const SwingSpec& spec, const SwingPlan& plan, const std::string& what) {
  ASSERT_TRUE(plan.ok()) << what << ": " << to_string(plan.status) << " " << plan.reason;
  const int n = 3001;
  for (int k = 0; k < n; ++k) {
    const double t = plan.swing_time * k / (n - 1);
    const TrajectoryPoint s = plan.trajectory.at(t);
    ASSERT_LE(s.v.norm(), 1.01 * spec.limits.v_max) << what << " t=" << t;
    ASSERT_LE(s.a.norm(), 1.02 * spec.limits.a_max) << what << " t=" << t;
    double clearance = std::numeric_limits<double>::infinity();
    for (const Capsule& c : spec.other_leg) clearance = std::min(clearance, capsule_distance(c, s.p, nullptr));
    ASSERT_GE(clearance - spec.foot_radius, -1e-3) << what << " t=" << t;
    ASSERT_LE((s.p - spec.hip_center).norm(), spec.workspace_radius + 1e-3) << what;
    ASSERT_GE(s.p.z(), spec.floor_height - 1e-3) << what << " t=" << t;
  }
  // The time bound is on each segment A-B and B-C.
  EXPECT_LE(plan.impact_time, spec.limits.t_max * (1 + 1e-3)) << what;
  EXPECT_LE(plan.swing_time - plan.impact_time, spec.limits.t_max * (1 + 1e-3)) << what;
}

void expect_pins(const SwingSpec& spec, const SwingPlan& plan) {
  const TrajectoryPoint a = plan.trajectory.at(0.0);
  const TrajectoryPoint b = plan.trajectory.at(plan.impact_time);
  const TrajectoryPoint c = plan.trajectory.at(plan.swing_time);
  EXPECT_LT((a.p - spec.start.p).norm(), 1e-9);
  EXPECT_LT((a.v - spec.start.v).norm(), 1e-9);
  EXPECT_LT((b.p - spec.via).norm(), 1e-9);
  if (spec.mode == SwingMode::kick) {
    EXPECT_LT((b.v - spec.via_velocity).norm(), 1e-9);
  }
  EXPECT_LT((c.p - spec.end.p).norm(), 1e-9);
  EXPECT_LT((c.v - spec.end.v).norm(), 1e-9);
}

TEST(Stoft, DefaultToeKickMeetsLimitsWithBackswing) {
  const SwingSpec spec = default_kick_spec();
  const SwingPlan plan = plan_swing(spec);
  expect_within_limits(spec, plan, "default kick");
  expect_pins(spec, plan);
  EXPECT_GT(plan.check.backswing, 0.05) << "a 3.5 m/s kick 0.3 m ahead needs a wind-up";
  EXPECT_NEAR(plan.impact_time, plan.durations[0], 1e-12);
  EXPECT_NEAR(plan.swing_time, plan.durations[0] + plan.durations[1], 1e-12);
}

TEST(Stoft, SlowCloseKickHasNoBackswing) {
  SwingSpec spec = default_kick_spec();
  spec.via_velocity = Eigen::Vector3d(0.5, 0.0, 0.0);
  const SwingPlan plan = plan_swing(spec);
  expect_within_limits(spec, plan, "slow kick");
  EXPECT_LT(plan.check.backswing, 1e-3);
}

TEST(Stoft, WalkingSwingThroughApex) {
  const SwingSpec spec = default_walk_spec(Eigen::Vector3d(0.2, 0.0, 0.0), 0.1);
  const SwingPlan plan = plan_swing(spec);
  expect_within_limits(spec, plan, "walk");
  expect_pins(spec, plan);
  EXPECT_LT(plan.check.backswing, 1e-3);
}

// A seeded set of varied kicks with the right foot: a size-5 ball 0.2-0.35 m ahead of the hip
// and up to 0.1 m to either side, struck from behind along the shot direction, 0.5-3.5 m/s,
// shots from 30 degrees outwards (right) to 60 degrees inwards (left). Wider outward shots are
// the other foot's (the paper kicks -90..-60 degrees with the left foot): their wind-up would
// have to pass through the stance leg. For the same reason an outward shot takes a ball that
// is not inside the kicking foot's line (y <= 0): the foot approaches it from the inside, and a
// ball in front of the stance foot leaves no room for that approach.
std::vector<SwingSpec> varied_kicks(int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<SwingSpec> out;
  const double ball_radius = 0.1125;
  while (static_cast<int>(out.size()) < count) {
    SwingSpec s = default_kick_spec();
    const double speed = uniform(rng, 0.5, 3.5);
    const double yaw = uniform(rng, -M_PI / 6, M_PI / 3);
    const Eigen::Vector3d direction(std::cos(yaw), std::sin(yaw), 0.0);
    const double max_y = yaw < 0.0 ? 0.0 : 0.1;
    const Eigen::Vector3d ball(uniform(rng, 0.2, 0.35), uniform(rng, -0.1, max_y), s.via.z());
    s.via = ball - (ball_radius + s.foot_radius) * direction;
    s.via_velocity = speed * direction;
    std::string why;
    if (s.validate(&why)) out.push_back(s);
  }
  return out;
}

TEST(Stoft, VariedKicksMeetLimits) {
  const auto kicks = varied_kicks(25, 2024);
  for (size_t i = 0; i < kicks.size(); ++i) {
    const SwingPlan plan = plan_swing(kicks[i]);
    std::ostringstream what;
    what << "kick " << i << " at " << kicks[i].via.transpose() << " with "
         << kicks[i].via_velocity.transpose();
    expect_within_limits(kicks[i], plan, what.str());
    expect_pins(kicks[i], plan);
  }
}

TEST(Stoft, LbfgsAndNloptAgree) {
  const auto kicks = varied_kicks(15, 77);
  solvers::Options lbfgs, nlopt;
  lbfgs.backend = "lbfgs";
  nlopt.backend = "nlopt";
  for (solvers::Options* o : {&lbfgs, &nlopt}) {
    o->gradient_tolerance = 1e-9;
    o->relative_cost_tolerance = 1e-12;
    o->max_iterations = 1000;
    o->max_evaluations = 5000;
  }
  for (size_t i = 0; i < kicks.size(); ++i) {
    const SwingPlan a = plan_swing(kicks[i], lbfgs);
    const SwingPlan b = plan_swing(kicks[i], nlopt);
    ASSERT_TRUE(a.ok()) << a.reason;
    ASSERT_TRUE(b.ok()) << b.reason;
    EXPECT_NEAR(a.cost, b.cost, 1e-4 * std::abs(a.cost)) << "kick " << i;
  }
}

TEST(Stoft, ExtraWaypointsNeverWorse) {
  SwingSpec spec = default_kick_spec();
  const SwingPlan base = plan_swing(spec);
  spec.extra_waypoints = 1;
  const SwingPlan more = plan_swing(spec);
  expect_within_limits(spec, more, "extra waypoint");
  expect_pins(spec, more);
  EXPECT_EQ(more.durations.size(), 4u);
  EXPECT_LE(more.cost, base.cost * (1 + 1e-3));
}

TEST(Stoft, AFirstRoundThatCallsForRefiningStopsAtTheEarlyLook) {
  // datasets/kicks-200 problem 13: a fast strike that two pieces cannot make within a_max (its
  // first round breaks it by 10 tolerances from the first iterations on).
  SwingSpec spec = default_kick_spec();
  spec.via = Eigen::Vector3d(0.1505, 0.0252, -0.5907);
  spec.via_velocity = Eigen::Vector3d(3.8397, 0.4647, 1.0003);
  // A caller's callback sees every solve's iterations, each solve counting from 1.
  std::vector<std::vector<int>> solves;
  solvers::Options watched;
  watched.on_iteration = [&](int iteration, const double*, double) {
    if (iteration == 1) solves.emplace_back();
    solves.back().push_back(iteration);
    return true;
  };
  const SwingPlan plan = plan_swing(spec, watched);
  expect_within_limits(spec, plan, "problem 13");
  EXPECT_EQ(plan.extra_waypoints, 1);
  ASSERT_GE(solves.size(), 2u);
  // The two-piece round ended at the early look, not at its convergence (34 iterations).
  EXPECT_EQ(solves.front().back(), spec.refinement.early_refine_iteration);
  int total = 0;
  for (const auto& s : solves) total += s.back();
  EXPECT_LE(total, plan.summary.iterations);  // a solve's converging iteration is not shown
  // Watching changes nothing.
  const SwingPlan plain = plan_swing(spec);
  EXPECT_EQ(plain.summary.evaluations, plan.summary.evaluations);
  EXPECT_EQ(plain.cost, plan.cost);

  // NLopt cannot be looked at mid-solve: its first round runs to the end and the plan still
  // refines (the same limit is broken there).
  solvers::Options nlopt;
  nlopt.backend = "nlopt";
  const SwingPlan other = plan_swing(spec, nlopt);
  expect_within_limits(spec, other, "problem 13, nlopt");
  EXPECT_EQ(other.extra_waypoints, 1);
  EXPECT_EQ(other.summary.message.find("callback"), std::string::npos) << other.summary.message;
}

TEST(Stoft, TheEarlyLookIsAnOptionThatOnlyEverStopsTheFirstRound) {
  // Problem 13 again (see above), with the look moved and turned off.
  SwingSpec spec = default_kick_spec();
  spec.via = Eigen::Vector3d(0.1505, 0.0252, -0.5907);
  spec.via_velocity = Eigen::Vector3d(3.8397, 0.4647, 1.0003);
  auto first_solve_iterations = [](const SwingSpec& s, SwingPlan* plan) {
    std::vector<int> last;
    solvers::Options watched;
    watched.on_iteration = [&](int iteration, const double*, double) {
      if (iteration == 1) last.push_back(0);
      last.back() = iteration;
      return true;
    };
    *plan = plan_swing(s, watched);
    return last.empty() ? 0 : last.front();
  };
  SwingPlan at20, at10, never;
  const int stop20 = first_solve_iterations(spec, &at20);
  spec.refinement.early_refine_iteration = 10;
  const int stop10 = first_solve_iterations(spec, &at10);
  spec.refinement.early_refine_iteration = 0;
  const int full = first_solve_iterations(spec, &never);
  EXPECT_EQ(stop20, 20);
  EXPECT_EQ(stop10, 10);
  // Without the look the first round runs to its own end, later than either look.
  EXPECT_GT(full, 20);
  // Every variant refines and holds the limits; where the finer family starts changes the
  // optimum it finds only a little.
  for (const SwingPlan* p : {&at20, &at10, &never}) {
    expect_within_limits(spec, *p, "problem 13");
    EXPECT_EQ(p->extra_waypoints, 1);
    EXPECT_NEAR(p->objective, at20.objective, 0.01 * at20.objective);
  }
}

TEST(Stoft, TheRefinedLevelsToleranceIsTheCallersWhenThePolicySaysSo) {
  // A kick that refines (problem 13). With refined_tolerance_factor 1 the refined level solves
  // to the caller's own tolerance: it can only take at least as many iterations, and its plan
  // is at least as good up to the solver's stopping slack.
  SwingSpec spec = default_kick_spec();
  spec.via = Eigen::Vector3d(0.1505, 0.0252, -0.5907);
  spec.via_velocity = Eigen::Vector3d(3.8397, 0.4647, 1.0003);
  const SwingPlan loose = plan_swing(spec);
  spec.refinement.refined_tolerance_factor = 1.0;
  const SwingPlan tight = plan_swing(spec);
  ASSERT_TRUE(loose.ok() && tight.ok()) << loose.reason << " / " << tight.reason;
  ASSERT_EQ(loose.extra_waypoints, 1);
  ASSERT_EQ(tight.extra_waypoints, 1);
  EXPECT_GE(tight.summary.iterations, loose.summary.iterations);
  EXPECT_LE(tight.objective, loose.objective * (1.0 + 1e-3));
}

TEST(Stoft, ARefinementPolicyOutOfRangeIsRefusedByName) {
  struct Case {
    const char* field;
    void (*set)(RefinementPolicy&);
  };
  const Case cases[] = {
      {"refinement.one_round_rate_excess", [](RefinementPolicy& p) { p.one_round_rate_excess = 0; }},
      {"refinement.refine_clearance_depth",
       [](RefinementPolicy& p) { p.refine_clearance_depth = std::nan(""); }},
      {"refinement.stalled_excess_ratio", [](RefinementPolicy& p) { p.stalled_excess_ratio = 1.5; }},
      {"refinement.early_refine_iteration", [](RefinementPolicy& p) { p.early_refine_iteration = -1; }},
      {"refinement.refined_tolerance_factor",
       [](RefinementPolicy& p) { p.refined_tolerance_factor = 0.5; }},
      {"refinement.refined_tolerance_cap", [](RefinementPolicy& p) { p.refined_tolerance_cap = -1; }},
  };
  for (const Case& c : cases) {
    SwingSpec spec = default_kick_spec();
    c.set(spec.refinement);
    std::string why;
    EXPECT_FALSE(spec.validate(&why)) << c.field;
    EXPECT_EQ(why.rfind(c.field, 0), 0u) << why;
    const SwingPlan plan = plan_swing(spec);
    EXPECT_EQ(plan.status, PlanStatus::invalid_input) << c.field;
  }
  std::string why;
  EXPECT_TRUE(RefinementPolicy{}.validate(&why)) << why;
}

TEST(Stoft, EveryVectorUnitGivesTheSamePlanBitForBit) {
  SwingSpec spec = default_kick_spec();
  spec.vector_unit = VectorUnit::baseline;
  const SwingPlan baseline = plan_swing(spec);
  spec.vector_unit = VectorUnit::automatic;
  const SwingPlan automatic = plan_swing(spec);
  ASSERT_TRUE(baseline.ok()) << baseline.reason;
  EXPECT_EQ(baseline.cost, automatic.cost);
  EXPECT_EQ(baseline.durations, automatic.durations);
  EXPECT_EQ(baseline.summary.evaluations, automatic.summary.evaluations);
  EXPECT_EQ(baseline.check.max_speed, automatic.check.max_speed);
  EXPECT_EQ(baseline.check.min_clearance, automatic.check.min_clearance);
  spec.vector_unit = VectorUnit::avx2;
  std::string why;
  EXPECT_EQ(spec.validate(&why), vector_unit_available(VectorUnit::avx2)) << why;
  if (!vector_unit_available(VectorUnit::avx2)) {
    EXPECT_EQ(why.rfind("vector_unit:", 0), 0u);
  }
  EXPECT_EQ(parse_vector_unit("avx2"), VectorUnit::avx2);
  EXPECT_EQ(parse_vector_unit("avx9000"), std::nullopt);
}

TEST(Stoft, ReportsInfeasibleInsteadOfSilentBadTrajectory) {
  // A 4.9 m/s kick with a tiny acceleration budget cannot meet a_max within t_max.
  SwingSpec spec = default_kick_spec();
  spec.via_velocity = Eigen::Vector3d(4.9, 0.0, 0.0);
  spec.limits.a_max = 4.0;
  spec.limits.t_max = 0.5;
  const SwingPlan plan = plan_swing(spec);
  EXPECT_EQ(plan.status, PlanStatus::infeasible) << plan.reason;
  EXPECT_FALSE(plan.reason.empty());
}

struct BadCase {
  const char* field;
  std::function<void(SwingSpec&)> mutate;
};

TEST(Stoft, RefusesBadInputNamingTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const BadCase cases[] = {
      {"kick_pos", [=](SwingSpec& s) { s.via.x() = nan; }},
      {"kick_vel", [=](SwingSpec& s) { s.via_velocity.y() = inf; }},
      {"start.p", [=](SwingSpec& s) { s.start.p.z() = nan; }},
      {"foothold.p", [=](SwingSpec& s) { s.end.p.x() = inf; }},
      {"limits.v_max", [=](SwingSpec& s) { s.limits.v_max = 0.0; }},
      {"limits.a_max", [=](SwingSpec& s) { s.limits.a_max = -1.0; }},
      // So small that the starting point was NaN (found by the planner fuzz).
      {"limits.a_max", [=](SwingSpec& s) { s.limits.a_max = 1e-300; }},
      {"limits.v_max", [=](SwingSpec& s) { s.limits.v_max = 5e-324; }},
      {"limits.t_max", [=](SwingSpec& s) { s.limits.t_max = nan; }},
      {"kick_vel", [=](SwingSpec& s) { s.via_velocity = Eigen::Vector3d(5.5, 0, 0); }},
      {"kick_vel", [=](SwingSpec& s) { s.via_velocity.setZero(); }},
      {"kick_pos", [=](SwingSpec& s) { s.via = Eigen::Vector3d(0.9, 0.0, -0.3); }},    // out of reach
      {"kick_pos", [=](SwingSpec& s) { s.via = Eigen::Vector3d(0.074, 0.2, -0.175); }},  // in the thigh
      {"kick_pos", [=](SwingSpec& s) { s.via.z() = -0.9; }},                             // under the floor
      {"samples_per_piece", [=](SwingSpec& s) { s.samples_per_piece = 1; }},
      {"extra_waypoints", [=](SwingSpec& s) { s.extra_waypoints = -1; }},
      {"rho", [=](SwingSpec& s) { s.rho = -5.0; }},
      {"weights.velocity", [=](SwingSpec& s) { s.weights.velocity = nan; }},
      {"workspace_radius", [=](SwingSpec& s) { s.workspace_radius = 0.0; }},
      {"other_leg[1].radius", [=](SwingSpec& s) { s.other_leg[1].radius = -0.1; }},
      {"other_leg", [=](SwingSpec& s) {  // more capsules than the planner screens
         s.other_leg.resize(kMaxOtherLegCapsules + 1, s.other_leg.front());
       }},
  };
  for (const BadCase& c : cases) {
    SwingSpec spec = default_kick_spec();
    c.mutate(spec);
    std::string why;
    EXPECT_FALSE(spec.validate(&why)) << c.field;
    EXPECT_EQ(why.rfind(c.field, 0), 0u) << "expected the message to start with '" << c.field
                                         << "', got: " << why;
    const SwingPlan plan = plan_swing(spec);
    EXPECT_EQ(plan.status, PlanStatus::invalid_input);
    EXPECT_EQ(plan.reason, why);
  }
}

TEST(Stoft, DefaultSpecIsValid) {
  std::string why;
  EXPECT_TRUE(default_kick_spec().validate(&why)) << why;
  EXPECT_TRUE(default_walk_spec(Eigen::Vector3d(0.2, 0.0, 0.0), 0.1).validate(&why)) << why;
}

}  // namespace
}  // namespace stoft::planners
