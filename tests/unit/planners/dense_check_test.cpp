// check_trajectory's figures bound the trajectory between its samples: on paths whose
// extremes fall between two check samples they still bound the closed-form extremes, and a
// non-finite trajectory gives NaN figures that plan_swing never calls ok.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "stoft/planners/stoft.h"

namespace stoft::planners {
namespace {

// One straight piece p(t) = p0 + v t (a two-piece trajectory: the same line continued).
Trajectory straight(const Eigen::Vector3d& p0, const Eigen::Vector3d& v, double T) {
  Trajectory::Coefficients c = Trajectory::Coefficients::Zero();
  c.col(0) = p0;
  c.col(1) = v;
  Trajectory::Coefficients d = c;
  d.col(0) = p0 + v * T;
  return Trajectory({T, T}, {c, d});
}

TEST(DenseCheck, ClearanceBetweenSamplesIsNotMissed) {
  // A vertical pole at x = x0 between two check samples (T / 100 apart) of a fast straight pass
  // at y = 0.12 from it: the closest approach is at t = x0 / v, between samples.
  SwingSpec spec = default_kick_spec();
  spec.other_leg = {Capsule{Eigen::Vector3d(0.0, 0.12, 0.5), Eigen::Vector3d(0.0, 0.12, -1.0), 0.02}};
  spec.foot_radius = 0.05;
  spec.floor_height = -std::numeric_limits<double>::infinity();
  const double T = 1.0, speed = 4.0;
  const double step = speed * T / 100.0;  // 4 cm between check samples
  const Eigen::Vector3d p0(-0.5 * step - 2.0 * step * 10, 0.0, -0.3);  // pole half-way between
  const Trajectory path = straight(p0, Eigen::Vector3d(speed, 0.0, 0.0), T);
  const PlanCheck check = check_trajectory(spec, path, 0);
  const double truth = 0.12 - 0.02 - 0.05;  // closest approach, foot sphere to pole surface
  // The nearest samples are 2 cm along the line, 1.7 mm further from the axis than the path.
  EXPECT_LE(check.min_clearance, truth + 1e-12);
  EXPECT_GE(check.min_clearance, truth - 1e-9);  // a straight line bends nowhere
}

TEST(DenseCheck, FiguresBoundADenseEvaluationOfRandomQuintics) {
  std::mt19937_64 rng(16);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SwingSpec spec = default_kick_spec();
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Trajectory::Coefficients> pieces(2);
    // Pieces of 0.2-0.7 s with accelerations up to about 20 m/s^2, as a kick plan has.
    std::vector<double> T = {0.2 + 0.25 * (u(rng) + 1.0), 0.2 + 0.25 * (u(rng) + 1.0)};
    for (auto& c : pieces) {
      for (int d = 0; d < 3; ++d) {
        for (int k = 0; k < 6; ++k) c(d, k) = u(rng) * (k == 0 ? 0.3 : 1.0);
      }
    }
    const Trajectory path(T, pieces);
    const PlanCheck check = check_trajectory(spec, path, 0);
    double speed = 0, accel = 0, hip = 0, clearance = 1e9, floor = 1e9;
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j <= 20000; ++j) {
        const TrajectoryPoint s = path.at_piece(i, T[static_cast<size_t>(i)] * j / 20000.0);
        speed = std::max(speed, s.v.norm());
        accel = std::max(accel, s.a.norm());
        hip = std::max(hip, (s.p - spec.hip_center).norm());
        floor = std::min(floor, s.p.z() - spec.floor_height);
        for (const Capsule& c : spec.other_leg) {
          const Eigen::Vector3d ab = c.b - c.a;
          const double w = std::clamp((s.p - c.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
          clearance = std::min(clearance, (s.p - c.a - w * ab).norm() - c.radius - spec.foot_radius);
        }
      }
    }
    const double eps = 1e-9;
    ASSERT_GE(check.max_speed, speed - eps) << trial;
    ASSERT_GE(check.max_accel, accel - eps) << trial;
    ASSERT_GE(check.max_hip_distance, hip - eps) << trial;
    ASSERT_LE(check.min_clearance, clearance + eps) << trial;
    ASSERT_LE(check.min_floor_margin, floor + eps) << trial;
    // And, at a plan's accelerations, the bounds stay well inside the planner's tolerances
    // (1 %, 1 mm).
    EXPECT_LE(check.max_speed, speed * 1.005 + 1e-6) << trial;
    EXPECT_GE(check.min_clearance, clearance - 1e-3) << trial;
  }
}

TEST(DenseCheck, ANonFiniteTrajectoryHasNanFigures) {
  Trajectory::Coefficients c = Trajectory::Coefficients::Zero();
  c(1, 3) = std::numeric_limits<double>::quiet_NaN();
  const Trajectory path({0.5, 0.5}, {c, c});
  const PlanCheck check = check_trajectory(default_kick_spec(), path, 0);
  EXPECT_TRUE(std::isnan(check.max_speed));
  EXPECT_TRUE(std::isnan(check.min_clearance));
  EXPECT_TRUE(std::isnan(check.min_floor_margin));
}

TEST(DenseCheck, ATimeBudgetEndsThePlanAndSaysSo) {
  SwingSpec spec = default_kick_spec();
  spec.samples_per_piece = 1000;  // slow evaluations: the budget ends the first solve
  solvers::Options options;
  options.time_limit_s = 1e-3;
  const SwingPlan plan = plan_swing(spec, options);
  EXPECT_NE(plan.status, PlanStatus::converged);
  // The budget ends a solve (termination stopped) or, on a fast start, the refinement after a
  // solve that finished; either way the reason says so.
  EXPECT_NE(plan.reason.find("time budget"), std::string::npos) << plan.reason;
}

}  // namespace
}  // namespace stoft::planners

namespace stoft::planners {
namespace {

TEST(DenseCheck, ABudgetGoneBeforeTheFirstSolveIsAFailureThatSaysSo) {
  // Building the problem takes longer than a nanosecond: no solve runs, no trajectory exists.
  solvers::Options options;
  options.time_limit_s = 1e-9;
  const SwingPlan plan = plan_swing(default_kick_spec(), options);
  EXPECT_EQ(plan.status, PlanStatus::failed);
  EXPECT_EQ(plan.summary.termination, solvers::Termination::stopped);
  EXPECT_EQ(plan.reason, "the time budget ran out before the first solve");
  EXPECT_EQ(plan.penalty_rounds, 0);
  EXPECT_EQ(plan.trajectory.piece_count(), 0);
}

}  // namespace
}  // namespace stoft::planners
