// The constraint-handling backends (Backend::handles_constraints()) against closed-form
// constrained optima, an infeasible problem and simple bounds; the unconstrained backends
// against the promise that they say what they ignore; every backend against the promise that
// it prints nothing.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "backend_test.h"
#include "stoft/solvers/gradient_checker.h"
#include "stoft/solvers/options.h"
#include "stoft/solvers/problem.h"
#include "stoft/solvers/registry.h"
#include "test_problems.h"

namespace stoft::solvers {
namespace {

using namespace problems;  // NOLINT(google-build-using-namespace): the shared test problems

// The task's half plane: (x0 - 2)^2 + (x1 - 1)^2 subject to x0 + x1 <= 1, optimum (1, 0) with
// multiplier 2.
class TaskHalfPlane : public HalfPlane {
 public:
  explicit TaskHalfPlane(Eigen::Vector2d start = Eigen::Vector2d::Zero())
      : HalfPlane(Eigen::Vector2d(2.0, 1.0), start) {}
  static Eigen::Vector2d minimizer() { return {1.0, 0.0}; }
};

// HalfPlane with the bound x0 <= 0.5: the optimum moves to (0.5, 0.5), where the bound (with
// multiplier 2) and the half plane (multiplier 1) are both active.
class BoxedHalfPlane final : public TaskHalfPlane {
 public:
  using TaskHalfPlane::TaskHalfPlane;
  void bounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const override {
    *lower = Eigen::Vector2d(-kInf, -kInf);
    *upper = Eigen::Vector2d(0.5, kInf);
  }
  static Eigen::Vector2d minimizer() { return {0.5, 0.5}; }
};

// x0 <= -1 and x0 >= 1 at once: no feasible point; the least violation is 1, at x0 = 0.
class Contradictory final : public CountingProblem {
 public:
  int dimension() const override { return 2; }
  Eigen::VectorXd initial_point() const override { return Eigen::Vector2d(0.3, 0.5); }
  bool evaluate(const double* x, double* value, double* gradient) override {
    ++calls;
    *value = x[0] * x[0] + x[1] * x[1];
    if (gradient != nullptr) {
      gradient[0] = 2.0 * x[0];
      gradient[1] = 2.0 * x[1];
    }
    return true;
  }
  int constraint_count() const override { return 2; }
  bool evaluate_constraints(const double* x, double* c, double* jacobian) override {
    c[0] = x[0] + 1.0;  // x0 <= -1
    c[1] = 1.0 - x[0];  // x0 >= 1
    if (jacobian != nullptr) {
      jacobian[0] = 1.0;
      jacobian[1] = 0.0;
      jacobian[2] = -1.0;
      jacobian[3] = 0.0;
    }
    return true;
  }
};

// 0.5 |x - t|^2, t = (3, 2, -1, 0.5), subject to
//   x0 <= 1                 active (multiplier 2)
//   x1 + x2 <= 0            active (multiplier 0.5)
//   x3^2 <= 0.09            active, nonlinear (multiplier 1/3)
//   |x|^2 <= 9              inactive (5.59 at the optimum)
//   -x0 - x3 <= 5           inactive
//   x3 <= 2                 inactive
// The active set decouples: x0 = 1, (x1, x2) = (2, -1) - 0.5 (1, 1), x3 = 0.3, so
// x* = (1, 1.5, -1.5, 0.3) and f* = 0.5 (4 + 0.25 + 0.25 + 0.04) = 2.27.
class FourDimensional final : public CountingProblem {
 public:
  explicit FourDimensional(Eigen::Vector4d start) : start_(start) {}
  int dimension() const override { return 4; }
  Eigen::VectorXd initial_point() const override { return start_; }
  bool evaluate(const double* x, double* value, double* gradient) override {
    ++calls;
    const Eigen::Map<const Eigen::Vector4d> v(x);
    *value = 0.5 * (v - target_).squaredNorm();
    if (gradient != nullptr) Eigen::Map<Eigen::Vector4d>{gradient} = v - target_;
    return true;
  }
  int constraint_count() const override { return 6; }
  bool evaluate_constraints(const double* x, double* c, double* jacobian) override {
    const Eigen::Map<const Eigen::Vector4d> v(x);
    c[0] = x[0] - 1.0;
    c[1] = x[1] + x[2];
    c[2] = x[3] * x[3] - 0.09;
    c[3] = v.squaredNorm() - 9.0;
    c[4] = -x[0] - x[3] - 5.0;
    c[5] = x[3] - 2.0;
    if (jacobian != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 6, 4, Eigen::RowMajor>> j(jacobian);
      j.setZero();
      j(0, 0) = 1.0;
      j(1, 1) = j(1, 2) = 1.0;
      j(2, 3) = 2.0 * x[3];
      j.row(3) = 2.0 * v.transpose();
      j(4, 0) = j(4, 3) = -1.0;
      j(5, 3) = 1.0;
    }
    return true;
  }
  static Eigen::Vector4d minimizer() { return {1.0, 1.5, -1.5, 0.3}; }
  static double minimum() { return 2.27; }

 private:
  Eigen::Vector4d start_;
  Eigen::Vector4d target_{3.0, 2.0, -1.0, 0.5};
};

// HalfPlane whose constraint refuses to evaluate anywhere.
class ConstraintsRefused final : public TaskHalfPlane {
 public:
  bool evaluate_constraints(const double*, double*, double*) override { return false; }
};

// HalfPlane whose constraint throws after a few calls.
class ConstraintsThrow final : public TaskHalfPlane {
 public:
  bool evaluate_constraints(const double* x, double* c, double* jacobian) override {
    if (++constraint_calls > 3) throw std::runtime_error("constraint model blew up");
    return TaskHalfPlane::evaluate_constraints(x, c, jacobian);
  }
  int constraint_calls = 0;
};

// The constraint Jacobians are only as good as the test problems: central differences.
void expect_jacobian_matches(SmoothProblem& problem, const Eigen::VectorXd& x) {
  const DerivativeCheck check = check_constraint_jacobian(problem, x);
  EXPECT_TRUE(check.passed) << check.message;
}

TEST(ConstrainedTestProblems, JacobiansMatchCentralDifferences) {
  TaskHalfPlane half_plane;
  Contradictory contradictory;
  FourDimensional four(Eigen::Vector4d::Zero());
  expect_jacobian_matches(half_plane, Eigen::Vector2d(0.3, -0.7));
  expect_jacobian_matches(contradictory, Eigen::Vector2d(0.3, -0.7));
  expect_jacobian_matches(four, Eigen::Vector4d(0.2, -1.0, 0.7, 0.4));
  expect_jacobian_matches(four, FourDimensional::minimizer());
}

TEST(ConstrainedTestProblems, ClosedFormsSatisfyKkt) {
  // grad f + J_active' lambda = 0 with lambda >= 0, at the claimed optima.
  FourDimensional four(Eigen::Vector4d::Zero());
  const Eigen::Vector4d x = FourDimensional::minimizer();
  Eigen::Vector4d g;
  double f = 0.0;
  ASSERT_TRUE(four.evaluate(x.data(), &f, g.data()));
  EXPECT_NEAR(f, FourDimensional::minimum(), 1e-12);
  Eigen::Matrix<double, 6, 4, Eigen::RowMajor> j;
  Eigen::Matrix<double, 6, 1> c;
  ASSERT_TRUE(four.evaluate_constraints(x.data(), c.data(), j.data()));
  const Eigen::Vector3d lambda(2.0, 0.5, 1.0 / 3.0);
  EXPECT_LE((g + j.topRows<3>().transpose() * lambda).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_NEAR(c.head<3>().lpNorm<Eigen::Infinity>(), 0.0, 1e-12);
  EXPECT_LT(c.tail<3>().maxCoeff(), -1.0);

  // BoxedHalfPlane at (0.5, 0.5): grad f = (-3, -1) = -(1 * (1, 1) + 2 * (1, 0)).
  BoxedHalfPlane boxed;
  Eigen::Vector2d gb;
  ASSERT_TRUE(boxed.evaluate(BoxedHalfPlane::minimizer().data(), &f, gb.data()));
  EXPECT_EQ(gb, Eigen::Vector2d(-3.0, -1.0));
}

std::vector<std::string> names_where(bool handles_constraints) {
  std::vector<std::string> names;
  for (const Backend* backend : backends()) {
    if (backend->handles_constraints() == handles_constraints) names.emplace_back(backend->name());
  }
  return names;
}

class ConstrainedBackend : public NamedBackendTest {};

TEST_P(ConstrainedBackend, HalfPlaneReachesTheProjection) {
  for (const Eigen::Vector2d& start : {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(3.0, 3.0)}) {
    TaskHalfPlane problem(start);
    Eigen::VectorXd x = problem.initial_point();
    const Summary summary = minimize(problem, options(), x);
    EXPECT_EQ(summary.termination, Termination::converged) << summary.brief();
    EXPECT_TRUE(summary.usable());
    EXPECT_LE((x - TaskHalfPlane::minimizer()).lpNorm<Eigen::Infinity>(), 1e-6)
        << summary.brief() << " from " << start.transpose();
    EXPECT_NEAR(summary.final_cost, 2.0, 1e-6);
    EXPECT_GE(summary.max_constraint_violation, 0.0);
    EXPECT_LE(summary.max_constraint_violation, 1e-6) << summary.brief();
    EXPECT_LE(x[0] + x[1] - 1.0, 1e-6);
    EXPECT_EQ(summary.evaluations, problem.calls);
    EXPECT_GT(summary.iterations, 0);
    EXPECT_EQ(summary.message.find("ignored"), std::string::npos) << summary.message;
  }
}

TEST_P(ConstrainedBackend, ContradictoryConstraintsAreInfeasible) {
  Contradictory problem;
  Eigen::VectorXd x = problem.initial_point();
  const Summary summary = minimize(problem, options(), x);
  EXPECT_EQ(summary.termination, Termination::infeasible) << summary.brief();
  EXPECT_FALSE(summary.usable());
  // No point violates by less than 1 (at x0 = 0).
  EXPECT_GE(summary.max_constraint_violation, 1.0 - 1e-9) << summary.brief();
  EXPECT_TRUE(x.allFinite());
  EXPECT_EQ(summary.evaluations, problem.calls);
}

TEST_P(ConstrainedBackend, BoundsAndConstraintsTogether) {
  // Started outside the bound x0 <= 0.5.
  BoxedHalfPlane problem(Eigen::Vector2d(3.0, -2.0));
  Eigen::VectorXd x = problem.initial_point();
  const Summary summary = minimize(problem, options(), x);
  EXPECT_EQ(summary.termination, Termination::converged) << summary.brief();
  EXPECT_LE(x[0], 0.5) << "bound violated: " << summary.brief();
  EXPECT_LE((x - BoxedHalfPlane::minimizer()).lpNorm<Eigen::Infinity>(), 1e-6) << summary.brief();
  EXPECT_LE(summary.max_constraint_violation, 1e-6);
}

TEST_P(ConstrainedBackend, FourDimensionalActiveSetMatchesClosedForm) {
  const Eigen::Vector4d starts[] = {Eigen::Vector4d(0.0, -1.0, -1.0, 0.0),  // strictly feasible
                                    Eigen::Vector4d(4.0, 4.0, 4.0, 4.0)};   // violates five
  for (const Eigen::Vector4d& start : starts) {
    FourDimensional problem(start);
    Eigen::VectorXd x = problem.initial_point();
    const Summary summary = minimize(problem, options(), x);
    EXPECT_EQ(summary.termination, Termination::converged) << summary.brief();
    EXPECT_LE((x - FourDimensional::minimizer()).lpNorm<Eigen::Infinity>(), 1e-6)
        << summary.brief() << " x = " << x.transpose() << " from " << start.transpose();
    EXPECT_NEAR(summary.final_cost, FourDimensional::minimum(), 1e-6) << summary.brief();
    EXPECT_LE(summary.max_constraint_violation, 1e-6) << summary.brief();
    EXPECT_EQ(summary.evaluations, problem.calls);
  }
}

TEST_P(ConstrainedBackend, TightConstraintToleranceIsHonoured) {
  FourDimensional problem(Eigen::Vector4d(4.0, 4.0, 4.0, 4.0));
  Eigen::VectorXd x = problem.initial_point();
  Options o = options();
  o.constraint_tolerance = 1e-10;
  o.gradient_tolerance = 1e-9;
  const Summary summary = minimize(problem, o, x);
  EXPECT_EQ(summary.termination, Termination::converged) << summary.brief();
  EXPECT_LE(summary.max_constraint_violation, 1e-10) << summary.brief();
  EXPECT_LE((x - FourDimensional::minimizer()).lpNorm<Eigen::Infinity>(), 1e-8) << summary.brief();
}

TEST_P(ConstrainedBackend, EvaluationCapOnAConstrainedProblem) {
  FourDimensional problem(Eigen::Vector4d(0.0, -1.0, -1.0, 0.0));
  Eigen::VectorXd x = problem.initial_point();
  Options o = options();
  o.max_evaluations = 4;
  const Summary summary = minimize(problem, o, x);
  // The start is feasible, so the best point is too: a budget stop, not infeasibility.
  EXPECT_EQ(summary.termination, Termination::max_iterations) << summary.brief();
  EXPECT_LE(summary.evaluations, 4);
  EXPECT_EQ(summary.evaluations, problem.calls);
  EXPECT_LE(summary.max_constraint_violation, 1e-6) << summary.brief();
}

TEST_P(ConstrainedBackend, RefusedConstraintsAtTheStartFail) {
  ConstraintsRefused problem;
  Eigen::VectorXd x = problem.initial_point();
  const Eigen::VectorXd x0 = x;
  const Summary summary = minimize(problem, options(), x);
  EXPECT_EQ(summary.termination, Termination::failed) << summary.brief();
  EXPECT_NE(summary.message.find("constraint"), std::string::npos) << summary.message;
  EXPECT_NE(summary.message.find("initial point"), std::string::npos) << summary.message;
  EXPECT_EQ(x, x0);
}

TEST_P(ConstrainedBackend, ThrowingConstraintsBecomeFailedSummary) {
  ConstraintsThrow problem;
  Eigen::VectorXd x = problem.initial_point();
  Summary summary;
  EXPECT_NO_THROW(summary = minimize(problem, options(), x));
  EXPECT_EQ(summary.termination, Termination::failed) << summary.brief();
  EXPECT_NE(summary.message.find("constraint model blew up"), std::string::npos) << summary.message;
  EXPECT_TRUE(x.allFinite());
}

INSTANTIATE_TEST_SUITE_P(Registered, ConstrainedBackend, ::testing::ValuesIn(names_where(true)),
                         backend_test_name);

TEST(ConstrainedBackends, AgreeOnTheFourDimensionalOptimum) {
  std::vector<Eigen::VectorXd> answers;
  for (const std::string& name : names_where(true)) {
    FourDimensional problem(Eigen::Vector4d(4.0, 4.0, 4.0, 4.0));
    Eigen::VectorXd x = problem.initial_point();
    Options o;
    o.backend = name;
    const Summary summary = minimize(problem, o, x);
    ASSERT_EQ(summary.termination, Termination::converged) << summary.brief();
    answers.push_back(x);
  }
  ASSERT_GE(answers.size(), 2u) << "expected ipopt-hard and nlopt-slsqp at least";
  for (const Eigen::VectorXd& x : answers) {
    EXPECT_LE((x - answers.front()).lpNorm<Eigen::Infinity>(), 1e-6) << x.transpose();
  }
}

TEST(ConstrainedBackends, IpoptHardWithoutConstraintsIsIpopt) {
  // Without constraints both forms must take the identical path.
  Summary summaries[2];
  Eigen::VectorXd points[2];
  const char* names[] = {"ipopt", "ipopt-hard"};
  for (int k = 0; k < 2; ++k) {
    Rosenbrock problem;
    points[k] = problem.initial_point();
    Options o;
    o.backend = names[k];
    summaries[k] = minimize(problem, o, points[k]);
  }
  EXPECT_EQ(points[0], points[1]);
  EXPECT_EQ(summaries[0].termination, summaries[1].termination);
  EXPECT_EQ(summaries[0].iterations, summaries[1].iterations);
  EXPECT_EQ(summaries[0].evaluations, summaries[1].evaluations);
  EXPECT_EQ(summaries[0].message, summaries[1].message);
}

class UnconstrainedBackend : public NamedBackendTest {};

TEST_P(UnconstrainedBackend, SaysHowManyConstraintsItIgnored) {
  Contradictory problem;
  Eigen::VectorXd x = problem.initial_point();
  const Summary summary = minimize(problem, options(), x);
  // The cost alone has its minimum at 0; the constraints were never looked at.
  EXPECT_EQ(summary.termination, Termination::converged) << summary.brief();
  EXPECT_NE(summary.message.find("2 constraints ignored"), std::string::npos) << summary.message;
  EXPECT_EQ(summary.max_constraint_violation, 0.0);
  EXPECT_LE(x.lpNorm<Eigen::Infinity>(), 1e-6);
}

TEST_P(UnconstrainedBackend, SaysWhetherItIgnoredTheBounds) {
  BoxedSquares problem(Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(-kInf, -kInf),
                       Eigen::Vector2d(kInf, 0.5));
  Eigen::VectorXd x = problem.initial_point();
  const Summary summary = minimize(problem, options(), x);
  EXPECT_EQ(summary.termination, Termination::converged) << summary.brief();
  const bool ignored = summary.message.find("1 finite bound ignored") != std::string::npos;
  EXPECT_EQ(ignored, !find_backend(GetParam())->honours_bounds()) << summary.message;
  // Where the bound is ignored, the unconstrained minimizer (1, 1) comes back.
  EXPECT_NEAR(x[1], ignored ? 1.0 : 0.5, 1e-6) << summary.brief();
}

INSTANTIATE_TEST_SUITE_P(Registered, UnconstrainedBackend, ::testing::ValuesIn(names_where(false)),
                         backend_test_name);

// Backends that honour simple bounds (a property of the backend, not of the Backend interface).
std::vector<std::string> bound_honouring() {
  std::vector<std::string> names;
  for (const char* name : {"nlopt", "nlopt-slsqp", "ipopt", "ipopt-hard"}) {
    if (find_backend(name) != nullptr) names.emplace_back(name);
  }
  return names;
}

class BoundHonouringBackend : public NamedBackendTest {};

TEST_P(BoundHonouringBackend, StaysInsideTheBoxFromOutside) {
  // x0 >= 2 and 0.5 <= x1 <= 0.75, started outside both: the answer is the corner (2, 0.75).
  BoxedSquares problem(Eigen::Vector2d(-3.0, 4.0), Eigen::Vector2d(2.0, 0.5),
                       Eigen::Vector2d(kInf, 0.75));
  Eigen::VectorXd x = problem.initial_point();
  const Summary summary = minimize(problem, options(), x);
  EXPECT_TRUE(summary.usable()) << summary.brief();
  EXPECT_GE(x[0], 2.0);
  EXPECT_LE(x[1], 0.75);
  EXPECT_GE(x[1], 0.5);
  EXPECT_NEAR(x[0], 2.0, 1e-6) << summary.brief();
  EXPECT_NEAR(x[1], 0.75, 1e-6) << summary.brief();
}

TEST_P(BoundHonouringBackend, RefusesBoundsWithoutAFinitePoint) {
  BoxedSquares problem(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, 1.0),
                       Eigen::VectorXd::Constant(1, -1.0));
  Eigen::VectorXd x = problem.initial_point();
  const Summary summary = minimize(problem, options(), x);
  EXPECT_EQ(summary.termination, Termination::invalid_input) << summary.brief();
  EXPECT_EQ(summary.message.rfind("bounds:", 0), 0u) << summary.message;
  EXPECT_EQ(problem.calls, 0);
}
INSTANTIATE_TEST_SUITE_P(Registered, BoundHonouringBackend, ::testing::ValuesIn(bound_honouring()),
                         backend_test_name);

class AnyBackend : public NamedBackendTest {};

TEST_P(AnyBackend, PrintsNothing) {
  // Successes, failures, infeasibility, exceptions and refused options: none may reach
  // stdout or stderr (the solvers layer never prints; glog and Ipopt's journal included).
  TaskHalfPlane half_plane;
  Contradictory contradictory;
  FourDimensional four(Eigen::Vector4d(4.0, 4.0, 4.0, 4.0));
  Throws throws;
  WrongGradient wrong;
  ConstraintsRefused refused;
  std::vector<SmoothProblem*> problems{&half_plane, &contradictory, &four,
                                       &throws,     &wrong,         &refused};
  Options o = options();
  Options capped = o;
  capped.max_iterations = 1;
  Options bad = o;
  bad.wolfe = 2.0;

  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  for (SmoothProblem* problem : problems) {
    for (const Options* options : {&o, &capped, &bad}) {
      Eigen::VectorXd x = problem->initial_point();
      (void)minimize(*problem, *options, x);
    }
  }
  const std::string out = ::testing::internal::GetCapturedStdout();
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(out, "");
  EXPECT_EQ(err, "");
}

TEST_P(AnyBackend, ConcurrentSolvesMatchASerialSolve) {
  // Sweeps solve on several threads at once; every backend must give each thread the answer a
  // lone solve gives (Ipopt does so by serializing its solves, see ipopt_backend.cpp).
  const Options o = options();
  FourDimensional reference_problem(Eigen::Vector4d(4.0, 4.0, 4.0, 4.0));
  Eigen::VectorXd reference = reference_problem.initial_point();
  const Summary serial = minimize(reference_problem, o, reference);
  std::atomic<int> mismatches{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      for (int k = 0; k < 5; ++k) {
        FourDimensional problem(Eigen::Vector4d(4.0, 4.0, 4.0, 4.0));
        Eigen::VectorXd x = problem.initial_point();
        const Summary summary = minimize(problem, o, x);
        if (x != reference || summary.evaluations != serial.evaluations ||
            summary.termination != serial.termination) {
          ++mismatches;
        }
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  EXPECT_EQ(mismatches.load(), 0);
}

INSTANTIATE_TEST_SUITE_P(Registered, AnyBackend, ::testing::ValuesIn(backend_names()),
                         backend_test_name);

TEST(Ipopt, RefusesAnArmijoFactorItCannotUse) {
  // Options::armijo maps onto Ipopt's eta_phi, which Ipopt requires below 0.5; the in-tree
  // L-BFGS accepts any value below wolfe.
  for (const char* name : {"ipopt", "ipopt-hard"}) {
    TaskHalfPlane problem;
    Eigen::VectorXd x = problem.initial_point();
    Options o;
    o.backend = name;
    o.armijo = 0.6;
    o.wolfe = 0.9;
    ASSERT_TRUE(o.validate(nullptr));
    const Summary summary = minimize(problem, o, x);
    EXPECT_EQ(summary.termination, Termination::invalid_input) << summary.brief();
    EXPECT_EQ(summary.message.rfind("armijo:", 0), 0u) << summary.message;
    EXPECT_EQ(problem.calls, 0);
  }
}

TEST(Registry, ConstrainedBackendsAreRegisteredAfterTheUnconstrainedReference) {
  const auto names = backend_names();
  const std::vector<std::string> expected{"lbfgs", "nlopt",      "nlopt-slsqp",
                                          "ipopt", "ipopt-hard", "ceres"};
  EXPECT_EQ(names, expected);
  for (const char* name : {"nlopt-slsqp", "ipopt-hard"}) {
    EXPECT_TRUE(find_backend(name)->handles_constraints()) << name;
  }
  for (const char* name : {"lbfgs", "nlopt", "ipopt", "ceres"}) {
    EXPECT_FALSE(find_backend(name)->handles_constraints()) << name;
  }
}

}  // namespace
}  // namespace stoft::solvers
