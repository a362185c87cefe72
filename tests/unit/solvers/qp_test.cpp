// The QP backends against independent expectations: closed forms (unconstrained minimum, the KKT
// system of an equality-constrained QP), the KKT conditions of inequality-constrained problems
// checked from the returned point and multipliers, infeasibility, refusals naming the field,
// warm starts, and the two backends against each other.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "stoft/solvers/qp.h"

namespace stoft::solvers {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// H = M M' + I (well conditioned, PD), g uniform; no rows, no bounds.
QpData random_qp(int n, int m, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  QpData qp;
  Eigen::MatrixXd M(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) M(i, j) = uniform(rng);
  }
  qp.hessian = M * M.transpose() + Eigen::MatrixXd::Identity(n, n);
  qp.gradient.resize(n);
  for (int i = 0; i < n; ++i) qp.gradient[i] = 5.0 * uniform(rng);
  qp.constraints.resize(m, n);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j) qp.constraints(i, j) = uniform(rng);
  }
  qp.lower = Eigen::VectorXd::Constant(m, -kInf);
  qp.upper = Eigen::VectorXd::Constant(m, kInf);
  qp.x_lower = Eigen::VectorXd::Constant(n, -kInf);
  qp.x_upper = Eigen::VectorXd::Constant(n, kInf);
  return qp;
}

std::unique_ptr<QpSolver> solver_for(const std::string& backend, int n, int m) {
  QpOptions options;
  options.backend = backend;
  std::string why;
  auto solver = make_qp_solver(options, n, m, &why);
  EXPECT_NE(solver, nullptr) << why;
  return solver;
}

// The KKT conditions of the convex QP, from the point and the solver's multipliers:
// stationarity H x + g + A'y + z = 0, feasibility, sign (y > 0 only at the upper bound, < 0 only
// at the lower) and complementarity. For a convex QP these certify optimality.
void expect_kkt(const QpData& qp, const QpSolver& solver, const Eigen::VectorXd& x,
                double tolerance) {
  const Eigen::VectorXd y = solver.row_multipliers();
  const Eigen::VectorXd z = solver.bound_multipliers();
  const Eigen::VectorXd stationarity =
      qp.hessian * x + qp.gradient + qp.constraints.transpose() * y + z;
  const double scale = 1.0 + qp.gradient.lpNorm<Eigen::Infinity>();
  EXPECT_LT(stationarity.lpNorm<Eigen::Infinity>(), tolerance * scale) << solver.name();
  const Eigen::VectorXd ax = qp.constraints * x;
  const auto check = [&](double value, double lo, double hi, double multiplier, const char* what,
                         int i) {
    EXPECT_GE(value, lo - tolerance) << what << ' ' << i;
    EXPECT_LE(value, hi + tolerance) << what << ' ' << i;
    // A positive multiplier needs the upper bound active, a negative one the lower.
    if (multiplier > 0.0) {
      EXPECT_LT(multiplier * (hi - value), tolerance * scale) << what << ' ' << i;
    } else if (multiplier < 0.0) {
      EXPECT_LT(-multiplier * (value - lo), tolerance * scale) << what << ' ' << i;
    }
  };
  for (int i = 0; i < ax.size(); ++i) check(ax[i], qp.lower[i], qp.upper[i], y[i], "row", i);
  for (int j = 0; j < x.size(); ++j) check(x[j], qp.x_lower[j], qp.x_upper[j], z[j], "bound", j);
}

class QpBackends : public ::testing::TestWithParam<std::string> {};

TEST_P(QpBackends, UnconstrainedMatchesClosedForm) {
  const QpData qp = random_qp(12, 0, 3);
  auto solver = solver_for(GetParam(), 12, 0);
  Eigen::VectorXd x(12);
  const Summary summary = solver->solve(qp.view(), x);
  ASSERT_EQ(summary.termination, Termination::converged) << summary.message;
  const Eigen::VectorXd expected = -qp.hessian.ldlt().solve(qp.gradient);
  EXPECT_LT((x - expected).lpNorm<Eigen::Infinity>(), 1e-7 * (1.0 + expected.norm()));
}

TEST_P(QpBackends, EqualityConstrainedMatchesKktSolve) {
  const int n = 10;
  const int m = 4;
  QpData qp = random_qp(n, m, 5);
  Eigen::VectorXd b(m);
  b << 1.0, -2.0, 0.5, 3.0;
  qp.lower = b;
  qp.upper = b;
  // [H A'; A 0] [x; -y] = [-g; b]
  Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(n + m, n + m);
  kkt.topLeftCorner(n, n) = qp.hessian;
  kkt.topRightCorner(n, m) = qp.constraints.transpose();
  kkt.bottomLeftCorner(m, n) = qp.constraints;
  Eigen::VectorXd rhs(n + m);
  rhs << -qp.gradient, b;
  const Eigen::VectorXd solution = kkt.fullPivLu().solve(rhs);
  auto solver = solver_for(GetParam(), n, m);
  Eigen::VectorXd x(n);
  const Summary summary = solver->solve(qp.view(), x);
  ASSERT_EQ(summary.termination, Termination::converged) << summary.message;
  EXPECT_LT((x - solution.head(n)).lpNorm<Eigen::Infinity>(), 1e-7 * (1.0 + x.norm()));
  EXPECT_LT((Eigen::VectorXd(solver->row_multipliers()) - solution.tail(m)).lpNorm<Eigen::Infinity>(),
            1e-6 * (1.0 + solution.tail(m).norm()));
}

TEST_P(QpBackends, BoxConstrainedSatisfiesKkt) {
  const int n = 15;
  QpData qp = random_qp(n, 0, 11);
  qp.x_lower = Eigen::VectorXd::Constant(n, -0.3);
  qp.x_upper = Eigen::VectorXd::Constant(n, 0.2);
  qp.x_lower[0] = qp.x_upper[0] = 0.1;  // a fixed variable
  auto solver = solver_for(GetParam(), n, 0);
  Eigen::VectorXd x(n);
  const Summary summary = solver->solve(qp.view(), x);
  ASSERT_EQ(summary.termination, Termination::converged) << summary.message;
  // The unconstrained minimum leaves the box, so some bounds must be active.
  const Eigen::VectorXd free_min = -qp.hessian.ldlt().solve(qp.gradient);
  ASSERT_GT(free_min.maxCoeff(), 0.2);
  EXPECT_GT(Eigen::VectorXd(solver->bound_multipliers()).cwiseAbs().maxCoeff(), 1e-3);
  expect_kkt(qp, *solver, x, 1e-7);
}

TEST_P(QpBackends, GeneralInequalitiesSatisfyKkt) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const int n = 20;
    const int m = 30;
    QpData qp = random_qp(n, m, seed);
    for (int i = 0; i < m; ++i) {
      qp.lower[i] = i % 3 == 0 ? -kInf : -0.5;
      qp.upper[i] = i % 3 == 1 ? kInf : 0.5;
    }
    qp.x_lower = Eigen::VectorXd::Constant(n, -1.0);
    qp.x_upper = Eigen::VectorXd::Constant(n, 1.0);
    auto solver = solver_for(GetParam(), n, m);
    Eigen::VectorXd x(n);
    const Summary summary = solver->solve(qp.view(), x);
    ASSERT_EQ(summary.termination, Termination::converged) << summary.message << " seed " << seed;
    expect_kkt(qp, *solver, x, 1e-7);
  }
}

TEST_P(QpBackends, InfeasibleRowsAreDetected) {
  QpData qp = random_qp(3, 2, 2);
  qp.constraints << 1.0, 1.0, 0.0, 1.0, 1.0, 0.0;
  qp.lower << 2.0, -kInf;  // x0 + x1 >= 2
  qp.upper << kInf, 1.0;   // x0 + x1 <= 1
  auto solver = solver_for(GetParam(), 3, 2);
  Eigen::VectorXd x(3);
  const Summary summary = solver->solve(qp.view(), x);
  EXPECT_EQ(summary.termination, Termination::infeasible) << summary.message;
}

TEST_P(QpBackends, RowsAgainstBoundsInfeasible) {
  QpData qp = random_qp(4, 1, 9);
  qp.constraints << 1.0, 1.0, 1.0, 1.0;
  qp.lower << 5.0;  // sum >= 5 with every x_j <= 1
  qp.x_upper = Eigen::VectorXd::Constant(4, 1.0);
  auto solver = solver_for(GetParam(), 4, 1);
  Eigen::VectorXd x(4);
  EXPECT_EQ(solver->solve(qp.view(), x).termination, Termination::infeasible);
}

TEST_P(QpBackends, RefusesBadSizesNamingTheField) {
  QpData qp = random_qp(4, 2, 1);
  auto solver = solver_for(GetParam(), 4, 2);
  Eigen::VectorXd x(4);
  QpData bad = qp;
  bad.upper.resize(3);
  bad.upper.setZero();
  Summary summary = solver->solve(bad.view(), x);
  EXPECT_EQ(summary.termination, Termination::invalid_input);
  EXPECT_EQ(summary.message.rfind("upper:", 0), 0u) << summary.message;

  bad = qp;
  bad.hessian(0, 1) += 1.0;
  summary = solver->solve(bad.view(), x);
  EXPECT_EQ(summary.termination, Termination::invalid_input);
  EXPECT_EQ(summary.message.rfind("hessian:", 0), 0u) << summary.message;

  bad = qp;
  bad.x_lower[2] = 1.0;
  bad.x_upper[2] = 0.0;
  summary = solver->solve(bad.view(), x);
  EXPECT_EQ(summary.termination, Termination::invalid_input);
  EXPECT_EQ(summary.message.rfind("x_lower:", 0), 0u) << summary.message;

  bad = qp;
  bad.gradient[1] = std::numeric_limits<double>::quiet_NaN();
  summary = solver->solve(bad.view(), x);
  EXPECT_EQ(summary.message.rfind("gradient:", 0), 0u) << summary.message;

  Eigen::VectorXd wrong_size(3);
  summary = solver->solve(qp.view(), wrong_size);
  EXPECT_EQ(summary.termination, Termination::invalid_input);
  EXPECT_EQ(summary.message.rfind("x:", 0), 0u) << summary.message;

  const QpData big = random_qp(5, 2, 1);
  Eigen::VectorXd x5(5);
  summary = solver->solve(big.view(), x5);
  EXPECT_EQ(summary.termination, Termination::invalid_input);
  EXPECT_NE(summary.message.find("n_max"), std::string::npos) << summary.message;
}

// A vertex where more constraints are active than there are variables: the unconstrained
// minimum (1, 1) of |x - (1, 1)|^2 is cut off by x0 <= 0, x1 <= 0, x0 + x1 <= 0 and x0 - x1 <= 0,
// all four active at the optimum 0 (linearly dependent normals, degenerate multipliers).
TEST_P(QpBackends, DegenerateVertexConverges) {
  QpData qp = random_qp(2, 4, 3);
  qp.hessian = 2.0 * Eigen::Matrix2d::Identity();
  qp.gradient = Eigen::Vector2d(-2.0, -2.0);
  qp.constraints << 1.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, -1.0;
  qp.upper = Eigen::Vector4d::Zero();
  auto solver = solver_for(GetParam(), 2, 4);
  Eigen::VectorXd x(2);
  const Summary summary = solver->solve(qp.view(), x);
  ASSERT_EQ(summary.termination, Termination::converged) << summary.message;
  EXPECT_LT(x.lpNorm<Eigen::Infinity>(), 1e-6);
  expect_kkt(qp, *solver, x, 1e-6);
}

// The same row three times, active at the optimum: the copies are dependent and must not
// break the factor; the answer is the one-row problem's closed form.
TEST_P(QpBackends, DuplicateActiveRowsConverge) {
  const int n = 4;
  QpData qp = random_qp(n, 3, 12);
  const Eigen::RowVector4d a(1.0, -2.0, 0.5, 1.0);
  for (int i = 0; i < 3; ++i) qp.constraints.row(i) = a;
  const Eigen::VectorXd free = -qp.hessian.ldlt().solve(qp.gradient);
  const double bound = a.dot(free) + 1.0;  // a'x >= bound cuts the free minimum off
  qp.lower = Eigen::Vector3d::Constant(bound);
  // Closed form: x = free + H^-1 a' (bound - a free) / (a H^-1 a').
  const Eigen::VectorXd hinv_a = qp.hessian.ldlt().solve(a.transpose());
  const Eigen::VectorXd expected = free + hinv_a * (bound - a.dot(free)) / a.dot(hinv_a);
  auto solver = solver_for(GetParam(), n, 3);
  Eigen::VectorXd x(n);
  const Summary summary = solver->solve(qp.view(), x);
  ASSERT_EQ(summary.termination, Termination::converged) << summary.message;
  EXPECT_LT((x - expected).lpNorm<Eigen::Infinity>(), 1e-6 * (1.0 + expected.norm()));
}

// Equality rows that are multiples of each other: consistent ones leave one constraint (the
// closed form of the KKT system with one row); inconsistent ones are infeasible.
TEST_P(QpBackends, DependentEqualities) {
  const int n = 3;
  QpData qp = random_qp(n, 2, 14);
  qp.constraints << 1.0, 1.0, 1.0, 2.0, 2.0, 2.0;
  qp.lower << 1.0, 2.0;
  qp.upper = qp.lower;
  Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(n + 1, n + 1);
  kkt.topLeftCorner(n, n) = qp.hessian;
  kkt.block(0, n, n, 1) = qp.constraints.row(0).transpose();
  kkt.block(n, 0, 1, n) = qp.constraints.row(0);
  Eigen::VectorXd rhs(n + 1);
  rhs << -qp.gradient, 1.0;
  const Eigen::VectorXd expected = kkt.fullPivLu().solve(rhs).head(n);
  auto solver = solver_for(GetParam(), n, 2);
  Eigen::VectorXd x(n);
  const Summary consistent = solver->solve(qp.view(), x);
  ASSERT_EQ(consistent.termination, Termination::converged) << consistent.message;
  EXPECT_LT((x - expected).lpNorm<Eigen::Infinity>(), 1e-6 * (1.0 + expected.norm()));
  if (GetParam() == "ipopt") return;  // Ipopt's restoration phase on a rank-deficient set varies
  qp.lower << 1.0, 3.0;  // x0 + x1 + x2 = 1 and = 1.5
  qp.upper = qp.lower;
  EXPECT_EQ(solver->solve(qp.view(), x).termination, Termination::infeasible);
}

// lower == upper on a variable fixes it: the rest is the unconstrained minimum over the others.
TEST_P(QpBackends, FixedVariableByEqualBounds) {
  const int n = 3;
  QpData qp = random_qp(n, 0, 15);
  qp.x_lower[1] = qp.x_upper[1] = 0.25;
  auto solver = solver_for(GetParam(), n, 0);
  Eigen::VectorXd x(n);
  ASSERT_EQ(solver->solve(qp.view(), x).termination, Termination::converged);
  EXPECT_NEAR(x[1], 0.25, 1e-8);
  // Stationarity in the free coordinates: (H x + g)_j = 0 for j != 1.
  const Eigen::VectorXd gradient = qp.hessian * x + qp.gradient;
  EXPECT_NEAR(gradient[0], 0.0, 1e-6);
  EXPECT_NEAR(gradient[2], 0.0, 1e-6);
}

// A row pattern says where A's non-zeros are: the answer is the dense one's, and a malformed
// pattern is refused naming the field.
TEST_P(QpBackends, RowPatternGivesTheDenseAnswer) {
  const int n = 6;
  const int m = 8;
  QpData qp = random_qp(n, m, 16);
  qp.constraints.setZero();
  for (int i = 0; i < m; ++i) {
    const int a = i % n;
    const int b = (3 * i + 1) % n;
    qp.constraints(i, a) = 1.0;
    qp.constraints(i, b) += -0.5 - 0.1 * i;
    qp.row_start.push_back(static_cast<int>(qp.row_columns.size()));
    qp.row_columns.push_back(b);  // unsorted on purpose
    if (a != b) qp.row_columns.push_back(a);
    qp.lower[i] = -0.2;
    qp.upper[i] = 0.2;
  }
  qp.row_start.push_back(static_cast<int>(qp.row_columns.size()));
  auto solver = solver_for(GetParam(), n, m);
  Eigen::VectorXd x(n), dense(n);
  ASSERT_EQ(solver->solve(qp.view(), x).termination, Termination::converged);
  QpProblem without = qp.view();
  without.row_pattern = {};
  ASSERT_EQ(solver->solve(without, dense).termination, Termination::converged);
  EXPECT_LT((x - dense).lpNorm<Eigen::Infinity>(), 1e-7);
  expect_kkt(qp, *solver, x, 1e-6);
  qp.row_columns[3] = n;  // out of range
  const Summary bad = solver->solve(qp.view(), x);
  EXPECT_EQ(bad.termination, Termination::invalid_input);
  EXPECT_EQ(bad.message.rfind("row_pattern.columns:", 0), 0u) << bad.message;
  qp.row_start.pop_back();
  const Summary short_start = solver->solve(qp.view(), x);
  EXPECT_EQ(short_start.termination, Termination::invalid_input);
  EXPECT_EQ(short_start.message.rfind("row_pattern.row_start:", 0), 0u) << short_start.message;
}

INSTANTIATE_TEST_SUITE_P(Backends, QpBackends,
                         ::testing::Values("inhouse", "inhouse_dense", "ipopt"));

// validate tests H's finiteness and symmetry in one vectorized pass (4 x 4 tiles, then the
// columns past the last whole tile): an infinite or NaN entry anywhere, the diagonal of the
// untiled columns included, is refused naming its column-major index, an infinite pair that
// is "symmetric" too, and an asymmetric entry names the entry above the diagonal.
TEST(QpProblem, RefusesNonFiniteOrAsymmetricHessianEntriesByIndex) {
  for (const int n : {4, 6, 7, 9}) {
    const QpData qp = random_qp(n, 1, 3);
    std::string why;
    ASSERT_TRUE(qp.view().validate(&why)) << why;
    const double values[] = {kInf, -kInf, std::numeric_limits<double>::quiet_NaN()};
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j <= i; ++j) {
        for (const double value : values) {
          QpData bad = qp;
          bad.hessian(i, j) = value;
          bad.hessian(j, i) = value;
          why.clear();
          EXPECT_FALSE(bad.view().validate(&why)) << n << ' ' << i << ' ' << j;
          const std::string expected = "hessian: entry " + std::to_string(std::min(i + n * j, j + n * i)) + " is not finite";
          EXPECT_EQ(why.rfind(expected, 0), 0u) << why << " (expected " << expected << ")";
        }
      }
    }
    QpData bad = qp;
    bad.hessian(n - 1, 1) += 1e-3;  // below the diagonal, in the untiled rows when n % 4 != 0
    why.clear();
    EXPECT_FALSE(bad.view().validate(&why));
    const std::string expected = "hessian: entry " + std::to_string(1 + n * (n - 1)) + " is not symmetric";
    EXPECT_EQ(why.rfind(expected, 0), 0u) << why;
    bad = qp;
    bad.hessian(n - 1, 1) += 1e-12 * std::abs(bad.hessian(n - 1, 1));  // within 1e-9 relative
    EXPECT_TRUE(bad.view().validate(&why)) << why;
  }
}

TEST(QpOptions, RefusesBadOptionsNamingTheField) {
  std::string why;
  QpOptions options;
  EXPECT_TRUE(options.validate(&why)) << why;
  options.backend = "qpoases";
  EXPECT_FALSE(options.validate(&why));
  EXPECT_EQ(why.rfind("backend:", 0), 0u) << why;
  EXPECT_EQ(make_qp_solver(options, 3, 0, &why), nullptr);
  options = QpOptions{};
  options.max_iterations = 0;
  EXPECT_FALSE(options.validate(&why));
  EXPECT_EQ(why.rfind("max_iterations:", 0), 0u) << why;
  options = QpOptions{};
  options.constraint_tolerance = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(options.validate(&why));
  EXPECT_EQ(why.rfind("constraint_tolerance:", 0), 0u) << why;
  EXPECT_EQ(make_qp_solver(QpOptions{}, 0, 0, &why), nullptr);
  EXPECT_EQ(why.rfind("n_max:", 0), 0u) << why;
}

// The in-tree solvers: the one the MPC uses and the dense one it replaced.
class InTreeQp : public ::testing::TestWithParam<std::string> {};

// A row with no non-zeros (0'x, in the pattern or not): harmless when its bounds hold 0, and an
// infeasible QP when they exclude it, with or without the caller's row pattern.
TEST_P(InTreeQp, EmptyRowsAreHarmlessOrInfeasible) {
  QpData qp = random_qp(5, 2, 4);
  qp.constraints.row(1).setZero();
  qp.lower[0] = 0.5;  // row 0 an equality, so the solve does add a constraint
  qp.upper[0] = 0.5;
  qp.lower[1] = -1.0;
  qp.upper[1] = 1.0;
  QpData patterned = qp;
  patterned.row_start = {0, 5, 5};
  patterned.row_columns = {0, 1, 2, 3, 4};
  for (const QpData* data : {&qp, &patterned}) {
    auto solver = solver_for(GetParam(), 5, 2);
    Eigen::VectorXd x(5);
    Summary summary = solver->solve(data->view(), x);
    ASSERT_EQ(summary.termination, Termination::converged) << summary.message;
    EXPECT_NEAR(qp.constraints.row(0).dot(x), 0.5, 1e-9);
    expect_kkt(qp, *solver, x, 1e-8);
    QpData infeasible = *data;
    infeasible.lower[1] = 0.25;  // 0'x >= 0.25
    summary = solver->solve(infeasible.view(), x);
    EXPECT_EQ(summary.termination, Termination::infeasible) << summary.message;
  }
}

TEST_P(InTreeQp, NotPositiveDefiniteFails) {
  QpData qp = random_qp(3, 0, 4);
  qp.hessian = Eigen::Vector3d(1.0, -1.0, 2.0).asDiagonal();
  auto solver = solver_for(GetParam(), 3, 0);
  Eigen::VectorXd x(3);
  const Summary summary = solver->solve(qp.view(), x);
  EXPECT_EQ(summary.termination, Termination::failed);
  EXPECT_EQ(summary.message.rfind("hessian:", 0), 0u) << summary.message;
}

TEST_P(InTreeQp, WarmStartGivesTheColdAnswer) {
  const int n = 20;
  const int m = 30;
  QpData qp = random_qp(n, m, 21);
  for (int i = 0; i < m; ++i) {
    qp.lower[i] = -0.3;
    qp.upper[i] = 0.3;
  }
  QpOptions cold_options;
  cold_options.backend = GetParam();
  cold_options.warm_start = false;
  QpOptions warm_options;
  warm_options.backend = GetParam();
  std::string why;
  auto warm = make_qp_solver(warm_options, n, m, &why);
  auto cold = make_qp_solver(cold_options, n, m, &why);
  Eigen::VectorXd xw(n), xc(n);
  std::mt19937 rng(4);
  std::normal_distribution<double> noise(0.0, 0.05);
  int warm_iterations = 0;
  int cold_iterations = 0;
  for (int k = 0; k < 10; ++k) {
    // A slowly drifting sequence, as the MPC sees: same structure, nearby data.
    for (int j = 0; j < n; ++j) qp.gradient[j] += noise(rng);
    const Summary sw = warm->solve(qp.view(), xw);
    const Summary sc = cold->solve(qp.view(), xc);
    ASSERT_EQ(sw.termination, Termination::converged) << sw.message;
    ASSERT_EQ(sc.termination, Termination::converged) << sc.message;
    EXPECT_LT((xw - xc).lpNorm<Eigen::Infinity>(), 1e-9) << "solve " << k;
    if (k > 0) {
      warm_iterations += sw.iterations;
      cold_iterations += sc.iterations;
    }
  }
  // The previous active set is a good guess, so the warm solver does less work.
  EXPECT_LT(warm_iterations, cold_iterations);
}

// Larger random problems with many active rows and bounds: the in-tree solvers against Ipopt.
TEST_P(InTreeQp, AgreesWithIpoptOnRandomQps) {
  for (unsigned seed = 30; seed < 40; ++seed) {
    const int n = 25;
    const int m = 40;
    QpData qp = random_qp(n, m, seed);
    for (int i = 0; i < m; ++i) {
      qp.lower[i] = -0.4;
      qp.upper[i] = i % 2 == 0 ? 0.4 : kInf;
    }
    qp.x_lower = Eigen::VectorXd::Constant(n, -0.3);
    auto inhouse = solver_for(GetParam(), n, m);
    auto ipopt = solver_for("ipopt", n, m);
    Eigen::VectorXd a(n), b(n);
    ASSERT_EQ(inhouse->solve(qp.view(), a).termination, Termination::converged);
    ASSERT_EQ(ipopt->solve(qp.view(), b).termination, Termination::converged);
    EXPECT_LT((a - b).lpNorm<Eigen::Infinity>(), 1e-5 * std::max(1.0, a.lpNorm<Eigen::Infinity>()))
        << "seed " << seed;
  }
}

INSTANTIATE_TEST_SUITE_P(InTree, InTreeQp, ::testing::Values("inhouse", "inhouse_dense"));

}  // namespace
}  // namespace stoft::solvers
