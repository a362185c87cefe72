// Behaviour of every registered solver backend against expectations computed independently of
// the solvers (closed forms, Eigen's dense LDLT), plus the options / summary / registry contract.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <string>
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

// The test problems are only as good as their gradients: central differences at a few points.
void expect_gradient_matches(SmoothProblem& problem, const Eigen::VectorXd& x) {
  GradientCheckOptions options;
  options.tolerance = 1e-5;
  const DerivativeCheck check = check_gradient(problem, x, options);
  EXPECT_TRUE(check.passed) << check.message;
}

// The checker itself: exact on a cubic with fourth-order differences, and it names the entry
// of a gradient that is wrong.
TEST(GradientChecker, FindsTheWrongEntryAndPassesTheRightOnes) {
  // f(x) = x0^3 + 2 x0 x1 - x1^2: fourth-order central differences are exact for a cubic.
  const VectorFunction f = [](const Eigen::VectorXd& x, Eigen::VectorXd* y) {
    y->resize(1);
    (*y)[0] = x[0] * x[0] * x[0] + 2.0 * x[0] * x[1] - x[1] * x[1];
    return true;
  };
  const Eigen::Vector2d x(0.7, -1.3);
  Eigen::MatrixXd right(1, 2);
  right << 3.0 * x[0] * x[0] + 2.0 * x[1], 2.0 * x[0] - 2.0 * x[1];
  GradientCheckOptions fourth;
  fourth.fourth_order = true;
  fourth.relative_step = 1e-3;
  const DerivativeCheck good = check_jacobian(f, right, x, fourth);
  EXPECT_TRUE(good.passed) << good.message;
  EXPECT_LT(good.max_error, 1e-10);
  Eigen::MatrixXd wrong = right;
  wrong(0, 1) += 1e-3;
  const DerivativeCheck bad = check_jacobian(f, wrong, x, fourth);
  EXPECT_TRUE(bad.evaluated);
  EXPECT_FALSE(bad.passed);
  EXPECT_EQ(bad.worst_column, 1);
  EXPECT_NEAR(bad.max_error, 1e-3 / std::max(1.0, std::abs(right(0, 1))), 1e-9);
  EXPECT_NE(bad.message.find("exceeds"), std::string::npos) << bad.message;
  // A function that fails at a step, a wrong shape and bad options are said, not passed.
  const VectorFunction partial = [](const Eigen::VectorXd& at, Eigen::VectorXd* y) {
    y->resize(1);
    (*y)[0] = std::log(at[0]);
    return at[0] > 0.0;
  };
  const DerivativeCheck edge = check_jacobian(partial, Eigen::MatrixXd::Ones(1, 1),
                                              Eigen::VectorXd::Constant(1, 1e-9), fourth);
  EXPECT_FALSE(edge.evaluated);
  EXPECT_FALSE(edge.passed);
  EXPECT_FALSE(check_jacobian(f, Eigen::MatrixXd::Zero(2, 2), x).evaluated);
  GradientCheckOptions nonsense;
  nonsense.relative_step = 0.0;
  const DerivativeCheck refused = check_jacobian(f, right, x, nonsense);
  EXPECT_FALSE(refused.evaluated);
  EXPECT_EQ(refused.message.rfind("relative_step", 0), 0u) << refused.message;
}

TEST(TestProblems, GradientsMatchCentralDifferences) {
  Quadratic quadratic(5);
  Rosenbrock rosenbrock;
  PartialDomain partial;
  PiecewiseQuadratic piecewise;
  CubicKink cubic;
  const std::vector<Eigen::VectorXd> points5{Eigen::VectorXd::LinSpaced(5, -1.0, 2.0),
                                             Eigen::VectorXd::Constant(5, 0.3)};
  for (const auto& x : points5) expect_gradient_matches(quadratic, x);
  expect_gradient_matches(rosenbrock, Eigen::Vector2d(-1.2, 1.0));
  expect_gradient_matches(rosenbrock, Eigen::Vector2d(0.7, 0.2));
  expect_gradient_matches(partial, Eigen::Vector2d(-4.0, 1.5));
  expect_gradient_matches(partial, Eigen::Vector2d(1.95, -0.1));
  expect_gradient_matches(piecewise, Eigen::Vector4d(-3.0, 4.0, 2.0, 0.1));
  expect_gradient_matches(piecewise, Eigen::Vector4d(0.7, 0.3, 0.6, 0.2));
  expect_gradient_matches(cubic, Eigen::Vector3d(2.0, -2.0, 1.0));
  expect_gradient_matches(cubic, Eigen::Vector3d(0.4, 0.3, -0.2));
}

Options tight_options(const std::string& backend) {
  Options options;
  options.backend = backend;
  options.gradient_tolerance = 1e-10;
  options.relative_cost_tolerance = 1e-15;
  return options;
}

class EveryBackend : public NamedBackendTest {};

TEST_P(EveryBackend, ConvexQuadraticReachesClosedFormMinimizer) {
  Quadratic problem(5);
  Eigen::VectorXd x = problem.initial_point();
  // The gradient test, not the relative decrease, is to end this solve (asserted below).
  Options o = options();
  o.relative_cost_tolerance = 1e-15;
  const Summary summary = minimize(problem, o, x);
  EXPECT_EQ(summary.termination, Termination::converged) << summary.brief();
  EXPECT_TRUE(summary.usable());
  EXPECT_EQ(summary.backend, GetParam());
  EXPECT_LE((x - problem.minimizer()).lpNorm<Eigen::Infinity>(), 1e-6) << summary.brief();
  EXPECT_NEAR(summary.final_cost, problem.minimum(), 1e-12 * std::abs(problem.minimum()));
  EXPECT_LE(summary.gradient_norm,
            o.gradient_tolerance * std::max(1.0, x.lpNorm<Eigen::Infinity>()));
  EXPECT_EQ(summary.evaluations, problem.calls);
  EXPECT_GT(summary.iterations, 0);
  EXPECT_GE(summary.initial_cost, summary.final_cost);
  EXPECT_GT(summary.wall_time_s, 0.0);
}

TEST_P(EveryBackend, RosenbrockWithDefaultOptions) {
  Rosenbrock problem;
  Eigen::VectorXd x = problem.initial_point();
  const Summary summary = minimize(problem, options(), x);
  EXPECT_EQ(summary.termination, Termination::converged) << summary.brief();
  EXPECT_NEAR(x[0], 1.0, 1e-4) << summary.brief();
  EXPECT_NEAR(x[1], 1.0, 1e-4) << summary.brief();
  EXPECT_EQ(summary.evaluations, problem.calls);
  EXPECT_LE(summary.iterations, options().max_iterations);
  EXPECT_DOUBLE_EQ(summary.initial_cost, 24.2);
}

TEST_P(EveryBackend, ShortensStepsOutOfAnUndefinedRegion) {
  PartialDomain problem;
  Eigen::VectorXd x = problem.initial_point();
  const Summary summary = minimize(problem, tight_options(GetParam()), x);
  EXPECT_EQ(summary.termination, Termination::converged) << summary.brief();
  EXPECT_NEAR(x[0], 1.9, 1e-6) << summary.brief();
  EXPECT_NEAR(x[1], 0.0, 1e-6) << summary.brief();
  // Otherwise this test would not exercise the refusal path at all.
  EXPECT_GT(problem.refusals, 0);
}

TEST_P(EveryBackend, EvaluateRefusedAtStartFails) {
  FailsAtStart problem;
  Eigen::VectorXd x = problem.initial_point();
  const Eigen::VectorXd x0 = x;
  const Summary summary = minimize(problem, options(), x);
  EXPECT_EQ(summary.termination, Termination::failed);
  EXPECT_NE(summary.message.find("initial point"), std::string::npos) << summary.message;
  EXPECT_FALSE(summary.usable());
  EXPECT_EQ(x, x0);
  EXPECT_EQ(summary.evaluations, 1);
}

TEST_P(EveryBackend, NonFiniteCostAtStartFails) {
  NanAtStart problem;
  Eigen::VectorXd x = problem.initial_point();
  const Summary summary = minimize(problem, options(), x);
  EXPECT_EQ(summary.termination, Termination::failed);
  EXPECT_NE(summary.message.find("non-finite"), std::string::npos) << summary.message;
  EXPECT_FALSE(summary.usable());
  EXPECT_TRUE(x.allFinite());
}

TEST_P(EveryBackend, InconsistentGradientFailsHonestly) {
  WrongGradient problem;
  Eigen::VectorXd x = problem.initial_point();
  const Summary summary = minimize(problem, options(), x);
  EXPECT_EQ(summary.termination, Termination::failed) << summary.brief();
  EXPECT_FALSE(summary.usable());
  EXPECT_TRUE(x.allFinite());
  EXPECT_LE(summary.final_cost, summary.initial_cost);
  EXPECT_EQ(summary.evaluations, problem.calls);
}

TEST_P(EveryBackend, IterationCapIsHonoured) {
  Rosenbrock problem;
  Eigen::VectorXd x = problem.initial_point();
  Options o = options();
  o.max_iterations = 2;
  const Summary summary = minimize(problem, o, x);
  EXPECT_EQ(summary.termination, Termination::max_iterations) << summary.brief();
  EXPECT_LE(summary.iterations, 2);
  EXPECT_TRUE(summary.usable());
  // The returned point is a descent from the start, never worse.
  EXPECT_LT(summary.final_cost, summary.initial_cost);
  double f = 0.0;
  ASSERT_TRUE(problem.evaluate(x.data(), &f, nullptr));
  EXPECT_DOUBLE_EQ(f, summary.final_cost);
}

TEST_P(EveryBackend, EvaluationCapIsHonoured) {
  Rosenbrock problem;
  Eigen::VectorXd x = problem.initial_point();
  Options o = options();
  o.max_evaluations = 5;
  const Summary summary = minimize(problem, o, x);
  EXPECT_EQ(summary.termination, Termination::max_iterations) << summary.brief();
  EXPECT_LE(summary.evaluations, 5);
  EXPECT_EQ(summary.evaluations, problem.calls);
}

TEST_P(EveryBackend, TimeLimitStops) {
  Rosenbrock problem;
  Eigen::VectorXd x = problem.initial_point();
  Options o = options();
  o.time_limit_s = 1e-12;
  const Summary summary = minimize(problem, o, x);
  EXPECT_EQ(summary.termination, Termination::stopped) << summary.brief();
  EXPECT_TRUE(summary.usable());
}

TEST_P(EveryBackend, ThrowingProblemBecomesFailedSummary) {
  Throws problem;
  Eigen::VectorXd x = problem.initial_point();
  Summary summary;
  EXPECT_NO_THROW(summary = minimize(problem, options(), x));
  EXPECT_EQ(summary.termination, Termination::failed);
  EXPECT_NE(summary.message.find("model blew up"), std::string::npos) << summary.message;
  EXPECT_TRUE(x.allFinite());
}

TEST_P(EveryBackend, RecordsOneNonIncreasingRecordPerIteration) {
  Rosenbrock problem;
  Eigen::VectorXd x = problem.initial_point();
  Options o = options();
  o.record_history = true;
  const Summary summary = minimize(problem, o, x);
  ASSERT_EQ(summary.termination, Termination::converged) << summary.brief();
  ASSERT_EQ(static_cast<int>(summary.history.size()), summary.iterations);
  ASSERT_FALSE(summary.history.empty());
  double previous = summary.initial_cost;
  int previous_evaluations = 0;
  for (std::size_t k = 0; k < summary.history.size(); ++k) {
    const IterationRecord& record = summary.history[k];
    EXPECT_EQ(record.iteration, static_cast<int>(k) + 1);
    EXPECT_LE(record.cost, previous) << "iteration " << record.iteration;
    EXPECT_GE(record.evaluations, previous_evaluations);
    EXPECT_GE(record.gradient_norm, 0.0);
    previous = record.cost;
    previous_evaluations = record.evaluations;
  }
  EXPECT_DOUBLE_EQ(summary.history.back().cost, summary.final_cost);
  EXPECT_LE(summary.history.back().evaluations, summary.evaluations);

  Rosenbrock again;
  Eigen::VectorXd y = again.initial_point();
  EXPECT_TRUE(minimize(again, options(), y).history.empty());
}

TEST_P(EveryBackend, SaysWhenItIgnoresConstraints) {
  // One constraint the unconstrained backends must say they ignored.
  HalfPlane problem(Eigen::Vector2d(1.0, 2.0), Eigen::Vector2d::Zero());
  Eigen::VectorXd x = problem.initial_point();
  const Summary summary = minimize(problem, options(), x);
  EXPECT_EQ(summary.termination, Termination::converged) << summary.brief();
  if (find_backend(GetParam())->handles_constraints()) {
    // A constrained backend ignores nothing: it lands on the projection of (1, 2) onto
    // x0 + x1 <= 1 (constrained_backends_test.cpp covers these backends in depth).
    EXPECT_EQ(summary.message.find("ignored"), std::string::npos) << summary.message;
    EXPECT_LE((x - problem.projection()).lpNorm<Eigen::Infinity>(), 1e-6) << summary.brief();
  } else {
    EXPECT_NE(summary.message.find("constraint"), std::string::npos) << summary.message;
    EXPECT_NEAR(x[0], 1.0, 1e-6) << summary.brief();
    EXPECT_NEAR(x[1], 2.0, 1e-6) << summary.brief();
  }
}

TEST_P(EveryBackend, RefusesInvalidOptionsNamingTheField) {
  struct Case {
    const char* field;
    void (*spoil)(Options&);
  };
  const Case cases[] = {
      {"max_iterations", [](Options& o) { o.max_iterations = 0; }},
      {"max_evaluations", [](Options& o) { o.max_evaluations = -1; }},
      {"gradient_tolerance", [](Options& o) { o.gradient_tolerance = -1e-6; }},
      {"gradient_tolerance", [](Options& o) { o.gradient_tolerance = kNaN; }},
      {"relative_cost_tolerance", [](Options& o) { o.relative_cost_tolerance = kNaN; }},
      {"armijo", [](Options& o) { o.armijo = 0.95; }},
      {"armijo", [](Options& o) { o.armijo = o.wolfe; }},
      {"wolfe", [](Options& o) { o.wolfe = 1.0; }},
      {"memory", [](Options& o) { o.memory = 0; }},
      {"time_limit_s", [](Options& o) { o.time_limit_s = -1.0; }},
      {"time_limit_s", [](Options& o) { o.time_limit_s = kNaN; }},
      {"past", [](Options& o) { o.past = 0; }},
      {"max_line_search", [](Options& o) { o.max_line_search = 0; }},
      {"constraint_tolerance", [](Options& o) { o.constraint_tolerance = -1.0; }},
  };
  for (const Case& c : cases) {
    Options o = options();
    c.spoil(o);
    std::string why;
    EXPECT_FALSE(o.validate(&why)) << c.field;
    EXPECT_EQ(why.rfind(c.field, 0), 0u) << "message should start with the field: " << why;
    EXPECT_FALSE(o.validate(nullptr));

    Rosenbrock problem;
    Eigen::VectorXd x = problem.initial_point();
    const Eigen::VectorXd x0 = x;
    const Summary summary = minimize(problem, o, x);
    EXPECT_EQ(summary.termination, Termination::invalid_input) << c.field;
    EXPECT_NE(summary.message.find(c.field), std::string::npos) << summary.message;
    EXPECT_EQ(problem.calls, 0) << "no evaluation before the options are accepted";
    EXPECT_EQ(x, x0);
  }
}

TEST_P(EveryBackend, RefusesWrongSizeAndNonFiniteStart) {
  Rosenbrock problem;
  Eigen::VectorXd wrong = Eigen::VectorXd::Zero(3);
  Summary summary = minimize(problem, options(), wrong);
  EXPECT_EQ(summary.termination, Termination::invalid_input);
  EXPECT_NE(summary.message.find("x:"), std::string::npos) << summary.message;
  EXPECT_NE(summary.message.find("3"), std::string::npos) << summary.message;

  Eigen::VectorXd nan_start = Eigen::Vector2d(0.0, kNaN);
  summary = minimize(problem, options(), nan_start);
  EXPECT_EQ(summary.termination, Termination::invalid_input);
  EXPECT_NE(summary.message.find("entry 1"), std::string::npos) << summary.message;
  EXPECT_EQ(problem.calls, 0);
}

TEST_P(EveryBackend, StartAtTheMinimizerConvergesImmediately) {
  Quadratic problem(4);
  Eigen::VectorXd x = problem.minimizer();
  const Summary summary = minimize(problem, options(), x);
  EXPECT_EQ(summary.termination, Termination::converged) << summary.brief();
  EXPECT_EQ(summary.iterations, 0);
}

TEST_P(EveryBackend, DescriptionIsNotEmpty) {
  const Backend* backend = find_backend(GetParam());
  ASSERT_NE(backend, nullptr);
  EXPECT_EQ(backend->name(), GetParam());
  EXPECT_FALSE(backend->description().empty());
}

INSTANTIATE_TEST_SUITE_P(Registered, EveryBackend, ::testing::ValuesIn(backend_names()),
                         backend_test_name);

TEST(Lbfgs, ConvergesOnPiecewiseQuadraticWithCurvatureJumps) {
  PiecewiseQuadratic problem;
  Eigen::VectorXd x = problem.initial_point();
  const Summary summary = minimize(problem, tight_options("lbfgs"), x);
  EXPECT_EQ(summary.termination, Termination::converged) << summary.brief();
  EXPECT_LE((x - problem.minimizer()).lpNorm<Eigen::Infinity>(), 1e-7) << summary.brief();
}

TEST(Lbfgs, ConvergesOnCubicKink) {
  CubicKink problem;
  Eigen::VectorXd x = problem.initial_point();
  Options o;
  o.gradient_tolerance = 1e-9;
  o.relative_cost_tolerance = 1e-15;  // the gradient test ends the solve
  const Summary summary = minimize(problem, o, x);
  EXPECT_EQ(summary.termination, Termination::converged) << summary.brief();
  Eigen::VectorXd g(3);
  double f = 0.0;
  ASSERT_TRUE(problem.evaluate(x.data(), &f, g.data()));
  EXPECT_LE(g.lpNorm<Eigen::Infinity>(), 1e-9);
  EXPECT_DOUBLE_EQ(f, summary.final_cost);
}

TEST(Lbfgs, LineSearchFailureSaysHowManyTrials) {
  WrongGradient problem;
  Eigen::VectorXd x = problem.initial_point();
  Options o;
  const Summary summary = minimize(problem, o, x);
  EXPECT_EQ(summary.termination, Termination::failed);
  EXPECT_EQ(summary.message.rfind("line search failed after ", 0), 0u) << summary.message;
  EXPECT_EQ(summary.iterations, 0);
  EXPECT_LE(summary.evaluations, 1 + o.max_line_search);
  EXPECT_EQ(x, problem.initial_point());
}

TEST(Lbfgs, UnboundedBelowSpendsTheTrialBudgetAndFails) {
  UnboundedBelow problem;
  Eigen::VectorXd x = problem.initial_point();
  Options o;
  o.max_line_search = 30;
  // The gradient test is relative to max(1, ||x||_inf); for a linear cost it would pass once the
  // doubling steps have made ||x|| huge, which is not what this test is about.
  o.gradient_tolerance = 0.0;
  const Summary summary = minimize(problem, o, x);
  EXPECT_EQ(summary.termination, Termination::failed) << summary.brief();
  EXPECT_NE(summary.message.find("after 30 trials"), std::string::npos) << summary.message;
  // The best point seen (a long way down the slope) is returned, not the start.
  EXPECT_LT(summary.final_cost, summary.initial_cost - 1e3);
  EXPECT_TRUE(x.allFinite());
}

TEST(Lbfgs, AskingBeyondDoublePrecisionStillConverges) {
  // No gradient test can pass (tolerance 0), and near the minimizer f no longer resolves the
  // decrease; the solve must end converged at the best point, not report a line-search failure.
  Quadratic problem(5);
  Eigen::VectorXd x = problem.initial_point();
  Options o;
  o.gradient_tolerance = 0.0;
  o.relative_cost_tolerance = 1e-14;
  const Summary summary = minimize(problem, o, x);
  EXPECT_EQ(summary.termination, Termination::converged) << summary.brief();
  EXPECT_LE((x - problem.minimizer()).lpNorm<Eigen::Infinity>(), 1e-7) << summary.brief();
}

TEST(Lbfgs, FirstIterationStepIsAtMostUnitInInfinityNorm) {
  // min(1, 1/||g||_inf) on the first step: from (-1.2, 1) Rosenbrock's ||g||_inf = 215.6.
  Rosenbrock problem;
  Eigen::VectorXd x = problem.initial_point();
  Options o;
  o.max_iterations = 1;
  o.record_history = true;
  const Summary summary = minimize(problem, o, x);
  ASSERT_EQ(summary.history.size(), 1u);
  EXPECT_LE((x - problem.initial_point()).lpNorm<Eigen::Infinity>(), 1.0 + 1e-12);
}

// 0.5 sum_i lambda_i (x_i - 1)^2 with lambda_i spread over three decades: L-BFGS needs many
// iterations, so carried curvature has something to save. The Hessian is diag(lambda).
class SpreadQuadratic final : public SmoothProblem {
 public:
  explicit SpreadQuadratic(int n) : lambda_(n) {
    for (int i = 0; i < n; ++i) lambda_(i) = std::pow(1e3, static_cast<double>(i) / (n - 1));
  }
  int dimension() const override { return static_cast<int>(lambda_.size()); }
  Eigen::VectorXd initial_point() const override { return Eigen::VectorXd::Zero(lambda_.size()); }
  bool evaluate(const double* x, double* value, double* gradient) override {
    const Eigen::Map<const Eigen::VectorXd> v(x, lambda_.size());
    const Eigen::VectorXd r = v.array() - 1.0;
    *value = 0.5 * r.dot(lambda_.cwiseProduct(r));
    if (gradient != nullptr) Eigen::Map<Eigen::VectorXd>(gradient, lambda_.size()) = lambda_.cwiseProduct(r);
    return true;
  }
  const Eigen::VectorXd& lambda() const { return lambda_; }

 private:
  Eigen::VectorXd lambda_;
};

TEST(Lbfgs, CurvatureMemoryHoldsTheSolvesSecantPairs) {
  // On a quadratic every secant pair satisfies y = H s exactly (up to rounding).
  SpreadQuadratic problem(12);
  Eigen::VectorXd x = problem.initial_point();
  Options o;
  o.max_iterations = 6;
  CurvatureMemory memory;
  const Summary summary = minimize(problem, o, x, &memory);
  ASSERT_EQ(summary.iterations, 6);
  EXPECT_EQ(memory.dimension(), 12);
  EXPECT_EQ(memory.pairs(), 6);  // every pair of a convex quadratic passes the cautious test
  for (int k = 0; k < memory.pairs(); ++k) {
    const Eigen::VectorXd hs = problem.lambda().cwiseProduct(memory.s.col(k));
    EXPECT_LE((memory.y.col(k) - hs).norm(), 1e-9 * hs.norm()) << "pair " << k;
  }
  // Oldest first: the first step, from the origin, is the largest move.
  EXPECT_GT(memory.s.col(0).norm(), memory.s.col(memory.pairs() - 1).norm());
}

TEST(Lbfgs, ASolveResumedWithItsMemoryRetracesTheUninterruptedSolve) {
  // Stopped after k iterations and resumed from there with the carried pairs, L-BFGS takes the
  // steps it would have taken without the stop: the same total iterations to the same point.
  // (Whether that beats a restart without memory depends on the problem; on this one a
  // restart is faster. plan_swing measures its own case: see stoft.cpp.)
  SpreadQuadratic problem(12);
  Options o;
  o.gradient_tolerance = 1e-10;
  o.relative_cost_tolerance = 0.0;  // the gradient test ends every solve here
  Eigen::VectorXd straight = problem.initial_point();
  const Summary uninterrupted = minimize(problem, o, straight);
  ASSERT_EQ(uninterrupted.termination, Termination::converged);
  for (int k : {1, 5, 16, 40}) {
    Options first = o;
    first.max_iterations = k;
    Eigen::VectorXd x = problem.initial_point();
    CurvatureMemory memory;
    minimize(problem, first, x, &memory);
    const Summary resumed = minimize(problem, o, x, &memory);
    ASSERT_EQ(resumed.termination, Termination::converged);
    EXPECT_EQ(k + resumed.iterations, uninterrupted.iterations) << "stopped after " << k;
    EXPECT_LE((x - straight).lpNorm<Eigen::Infinity>(), 1e-12) << "stopped after " << k;
  }
}

TEST(Lbfgs, CurvatureMemoryOfAnotherDimensionIsIgnoredAndReplaced) {
  SpreadQuadratic big(12), small(5);
  Eigen::VectorXd x = big.initial_point();
  CurvatureMemory memory;
  minimize(big, Options{}, x, &memory);
  ASSERT_EQ(memory.dimension(), 12);
  Eigen::VectorXd with = small.initial_point(), without = small.initial_point();
  const Summary a = minimize(small, Options{}, with, &memory);
  const Summary b = minimize(small, Options{}, without);
  EXPECT_EQ(a.iterations, b.iterations);  // the 12-dimensional pairs did not enter
  EXPECT_EQ((with - without).lpNorm<Eigen::Infinity>(), 0.0);
  EXPECT_EQ(memory.dimension(), 5);
}

TEST(Backends, OnlyTheInTreeLbfgsUsesCurvatureMemory) {
  for (const Backend* backend : backends()) {
    EXPECT_EQ(backend->uses_curvature_memory(), backend->name() == "lbfgs") << backend->name();
  }
  // The others leave it as it was.
  SpreadQuadratic problem(4);
  Eigen::VectorXd x = problem.initial_point();
  Options o;
  o.backend = "nlopt";
  CurvatureMemory memory;
  const Summary summary = minimize(problem, o, x, &memory);
  EXPECT_EQ(summary.termination, Termination::converged);
  EXPECT_EQ(memory.pairs(), 0);
}

TEST(Lbfgs, TheIterationCallbackSeesEachIterateAndCanStopTheSolve) {
  SpreadQuadratic problem(12);
  Options o;
  o.record_history = true;
  Eigen::VectorXd plain = problem.initial_point();
  const Summary reference = minimize(problem, o, plain);
  ASSERT_EQ(reference.termination, Termination::converged);
  ASSERT_GT(reference.iterations, 8);

  // A callback that never says stop changes nothing, and sees iterations 1, 2, ... with the
  // iterate's own cost (the problem's value at the point it is shown).
  std::vector<int> seen;
  bool costs_match = true;
  o.on_iteration = [&](int iteration, const double* x, double cost) {
    seen.push_back(iteration);
    double value = 0.0;
    problem.evaluate(x, &value, nullptr);
    costs_match = costs_match && value == cost &&
                  cost == reference.history[static_cast<size_t>(iteration - 1)].cost;
    return true;
  };
  Eigen::VectorXd watched = problem.initial_point();
  const Summary w = minimize(problem, o, watched);
  EXPECT_EQ(w.iterations, reference.iterations);
  EXPECT_EQ(w.evaluations, reference.evaluations);
  EXPECT_EQ((watched - plain).lpNorm<Eigen::Infinity>(), 0.0);
  EXPECT_TRUE(costs_match);
  // Not after the iteration that converged: that one ends the solve.
  ASSERT_EQ(static_cast<int>(seen.size()), reference.iterations - 1);
  for (size_t k = 0; k < seen.size(); ++k) EXPECT_EQ(seen[k], static_cast<int>(k) + 1);

  // Stopping at iteration 5 returns iteration 5's point.
  std::vector<double> at_five;
  o.on_iteration = [&](int iteration, const double* x, double) {
    if (iteration < 5) return true;
    at_five.assign(x, x + problem.dimension());
    return false;
  };
  Eigen::VectorXd stopped = problem.initial_point();
  const Summary st = minimize(problem, o, stopped);
  EXPECT_EQ(st.termination, Termination::stopped);
  EXPECT_EQ(st.iterations, 5);
  EXPECT_NE(st.message.find("iteration callback"), std::string::npos) << st.message;
  EXPECT_EQ(st.final_cost, reference.history[4].cost);
  ASSERT_EQ(at_five.size(), 12u);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(stopped[i], at_five[static_cast<size_t>(i)]);
}

TEST(Backends, OnlyTheInTreeLbfgsCallsTheIterationCallbackAndTheOthersSaySo) {
  for (const Backend* backend : backends()) {
    EXPECT_EQ(backend->calls_iteration_callback(), backend->name() == "lbfgs") << backend->name();
  }
  SpreadQuadratic problem(4);
  Eigen::VectorXd x = problem.initial_point();
  Options o;
  o.backend = "nlopt";
  int calls = 0;
  o.on_iteration = [&](int, const double*, double) {
    ++calls;
    return false;
  };
  const Summary summary = minimize(problem, o, x);
  EXPECT_EQ(summary.termination, Termination::converged);
  EXPECT_EQ(calls, 0);
  EXPECT_NE(summary.message.find("iteration callback is ignored"), std::string::npos)
      << summary.message;
}

TEST(Nlopt, RespectsFiniteBounds) {
  // x1 <= 0.5 binds.
  BoxedSquares problem(Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(-kInf, -kInf),
                       Eigen::Vector2d(kInf, 0.5));
  Eigen::VectorXd x = problem.initial_point();
  Options o;
  o.backend = "nlopt";
  const Summary summary = minimize(problem, o, x);
  EXPECT_TRUE(summary.usable()) << summary.brief();
  EXPECT_NEAR(x[0], 1.0, 1e-6);
  EXPECT_LE(x[1], 0.5);
  EXPECT_NEAR(x[1], 0.5, 1e-9);
}

TEST(Backends, AgreeOnTheQuadraticMinimum) {
  std::vector<double> costs;
  for (const std::string& name : backend_names()) {
    Quadratic problem(5);
    Eigen::VectorXd x = problem.initial_point();
    const Summary summary = minimize(problem, tight_options(name), x);
    ASSERT_EQ(summary.termination, Termination::converged) << summary.brief();
    costs.push_back(summary.final_cost);
  }
  ASSERT_GE(costs.size(), 2u);
  for (double cost : costs) {
    EXPECT_NEAR(cost, costs.front(), 1e-8 * std::abs(costs.front()));
  }
}

TEST(Registry, InTreeLbfgsIsFirstAndNamesAreUnique) {
  const auto names = backend_names();
  ASSERT_GE(names.size(), 2u);
  EXPECT_EQ(names.front(), "lbfgs");
  EXPECT_EQ(Options{}.backend, "lbfgs");
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());
  EXPECT_NE(find_backend("nlopt"), nullptr);
  EXPECT_EQ(find_backend("foo"), nullptr);
  EXPECT_EQ(backends().size(), names.size());
}

TEST(Registry, UnknownBackendIsRefusedListingValidNames) {
  Rosenbrock problem;
  Eigen::VectorXd x = problem.initial_point();
  Options o;
  o.backend = "foo";
  const Summary summary = minimize(problem, o, x);
  EXPECT_EQ(summary.termination, Termination::invalid_input);
  EXPECT_EQ(summary.message.rfind("backend:", 0), 0u) << summary.message;
  EXPECT_NE(summary.message.find("'foo'"), std::string::npos) << summary.message;
  for (const std::string& name : backend_names()) {
    EXPECT_NE(summary.message.find(name), std::string::npos) << summary.message;
  }
  EXPECT_EQ(problem.calls, 0);
}

TEST(Options, DefaultsAreValid) {
  std::string why = "untouched";
  EXPECT_TRUE(Options{}.validate(&why));
  EXPECT_EQ(why, "untouched");
}

TEST(Options, MessageShowsTheRejectedValue) {
  Options o;
  o.max_iterations = 0;
  std::string why;
  ASSERT_FALSE(o.validate(&why));
  EXPECT_EQ(why, "max_iterations: must be >= 1 (got 0)");
}

TEST(Summary, TerminationNames) {
  EXPECT_EQ(to_string(Termination::converged), "converged");
  EXPECT_EQ(to_string(Termination::stopped), "stopped");
  EXPECT_EQ(to_string(Termination::max_iterations), "max_iterations");
  EXPECT_EQ(to_string(Termination::infeasible), "infeasible");
  EXPECT_EQ(to_string(Termination::failed), "failed");
  EXPECT_EQ(to_string(Termination::invalid_input), "invalid_input");
}

TEST(Summary, UsableOnlyForFiniteOutcomes) {
  Summary s;
  s.final_cost = 1.0;
  s.termination = Termination::converged;
  EXPECT_TRUE(s.usable());
  s.termination = Termination::stopped;
  EXPECT_TRUE(s.usable());
  s.termination = Termination::max_iterations;
  EXPECT_TRUE(s.usable());
  s.final_cost = kNaN;
  EXPECT_FALSE(s.usable());
  s.final_cost = kInf;
  EXPECT_FALSE(s.usable());
  s.final_cost = 1.0;
  for (Termination t : {Termination::infeasible, Termination::failed, Termination::invalid_input}) {
    s.termination = t;
    EXPECT_FALSE(s.usable()) << to_string(t);
  }
}

TEST(Summary, BriefIsOneReadableLine) {
  Summary s;
  s.backend = "lbfgs";
  s.termination = Termination::converged;
  s.iterations = 23;
  s.evaluations = 31;
  s.final_cost = 1234.0;
  s.wall_time_s = 42.1e-6;
  s.message = "gradient tolerance reached";
  EXPECT_EQ(s.brief(),
            "lbfgs: converged after 23 iterations, 31 evaluations, cost 1.234e+03, 42.1 us "
            "(gradient tolerance reached)");
  s.wall_time_s = 2.5e-3;
  EXPECT_NE(s.brief().find("2.5 ms"), std::string::npos) << s.brief();
  EXPECT_EQ(s.brief().find('\n'), std::string::npos);
}

}  // namespace
}  // namespace stoft::solvers
