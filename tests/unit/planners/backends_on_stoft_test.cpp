// Every registered solver backend on the STOFT building blocks:
// the M = 1 quintic's optimal duration, whose closed form is independent of MINCO and of the
// solvers, and a kick too fast for T_max and a_max together, which no backend may call
// feasible and the hard-constrained ones must call infeasible.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "stoft/planners/minco.h"
#include "stoft/planners/penalty.h"
#include "stoft/planners/stoft.h"
#include "stoft/solvers/registry.h"

namespace stoft::planners {
namespace {

// One rest-to-rest quintic from the origin to d: cost E(T) + rho T over x = [tau], with the
// duration through the planner's time map and the energy's gradient through the MINCO adjoint,
// divided by its value at the start as SwingProblem scales its cost (unscaled, the first step
// of NLopt's L-BFGS lands where T^-5 overflows).
class OneQuinticProblem : public solvers::SmoothProblem {
 public:
  OneQuinticProblem(const Eigen::Vector3d& d, double rho) : rho_(rho) {
    BoundaryState head = BoundaryState::Zero(), tail = BoundaryState::Zero();
    tail.col(0) = d;
    minco_.setup(head, tail, {});
    double start = 0.0;
    evaluate(initial_point().data(), &start, nullptr);
    scale_ = 1.0 / start;
  }
  double unscaled(double value) const { return value / scale_; }
  int dimension() const override { return 1; }
  Eigen::VectorXd initial_point() const override {
    return Eigen::VectorXd::Constant(1, tau_from_time(3.0));
  }
  bool evaluate(const double* x, double* value, double* gradient) override {
    double dT_dtau = 0.0;
    const double T = time_from_tau(x[0], &dT_dtau);
    minco_.generate(Eigen::Matrix3Xd(3, 0), Eigen::Matrix3Xd(3, 0), Eigen::Matrix3Xd(3, 0),
                    Eigen::VectorXd::Constant(1, T));
    *value = scale_ * (minco_.energy() + rho_ * T);
    if (gradient != nullptr) {
      Eigen::MatrixX3d dE_dc = Eigen::MatrixX3d::Zero(6, 3);
      Eigen::VectorXd dE_dT = Eigen::VectorXd::Zero(1);
      minco_.add_energy_gradient(dE_dc, dE_dT);
      Minco::Gradient g;
      minco_.propagate_gradient(dE_dc, dE_dT, g);
      gradient[0] = scale_ * (g.T(0) + rho_) * dT_dtau;
    }
    return std::isfinite(*value);
  }

 private:
  Minco minco_;
  double rho_;
  double scale_ = 1.0;
};

class EveryBackendOnStoft : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryBackendOnStoft, OneQuinticReachesTheClosedFormDuration) {
  // Rest to rest over |d|: the minimum-jerk quintic's energy is 720 |d|^2 / T^5, so
  // E + rho T is least at T* = (3600 |d|^2 / rho)^(1/6).
  const Eigen::Vector3d d(0.3, 0.1, -0.05);
  const double rho = 2000.0;
  OneQuinticProblem problem(d, rho);
  solvers::Options options;
  options.backend = GetParam();
  options.gradient_tolerance = 1e-10;
  Eigen::VectorXd x = problem.initial_point();
  const solvers::Summary summary = solvers::minimize(problem, options, x);
  ASSERT_TRUE(summary.usable()) << summary.brief();
  const double T = time_from_tau(x[0], nullptr);
  const double expected = std::pow(3600.0 * d.squaredNorm() / rho, 1.0 / 6.0);
  EXPECT_NEAR(T, expected, 1e-4 * expected) << summary.brief();
  double value = 0.0;
  ASSERT_TRUE(problem.evaluate(x.data(), &value, nullptr));
  const double cost = problem.unscaled(value);
  EXPECT_NEAR(cost, 720.0 * d.squaredNorm() / std::pow(T, 5) + rho * T, 1e-9 * cost);
}

TEST_P(EveryBackendOnStoft, TooFastForTmaxAndAmaxIsNeverFeasible) {
  // 4.9 m/s at B with a_max 4 m/s^2 needs over 1.2 s of acceleration; t_max is 0.5 s.
  SwingSpec spec = default_kick_spec();
  spec.via_velocity = Eigen::Vector3d(4.9, 0.0, 0.0);
  spec.limits.a_max = 4.0;
  spec.limits.t_max = 0.5;
  spec.max_extra_waypoints = 0;  // one level: the hard-constrained solves are slow to give up
  solvers::Options options;
  options.backend = GetParam();
  const SwingPlan plan = plan_swing(spec, options);
  EXPECT_FALSE(plan.ok()) << plan.reason;
  EXPECT_EQ(plan.status, PlanStatus::infeasible) << plan.reason;
  const solvers::Backend* backend = solvers::find_backend(GetParam());
  ASSERT_NE(backend, nullptr);
  if (backend->handles_constraints()) {
    // The solver itself says so, not only the planner's dense check afterwards.
    EXPECT_NE(plan.summary.termination, solvers::Termination::converged) << plan.summary.brief();
  }
}

std::string name_of(const ::testing::TestParamInfo<std::string>& info) {
  std::string name = info.param;
  for (char& c : name) {
    if (std::isalnum(static_cast<unsigned char>(c)) == 0) c = '_';
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(Registry, EveryBackendOnStoft,
                         ::testing::ValuesIn(solvers::backend_names()), name_of);

}  // namespace
}  // namespace stoft::planners
