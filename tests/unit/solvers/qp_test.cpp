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

INSTANTIATE_TEST_SUITE_P(Backends, QpBackends, ::testing::Values("inhouse", "ipopt"));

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

TEST(InhouseQp, NotPositiveDefiniteFails) {
  QpData qp = random_qp(3, 0, 4);
  qp.hessian = Eigen::Vector3d(1.0, -1.0, 2.0).asDiagonal();
  auto solver = solver_for("inhouse", 3, 0);
  Eigen::VectorXd x(3);
  const Summary summary = solver->solve(qp.view(), x);
  EXPECT_EQ(summary.termination, Termination::failed);
  EXPECT_EQ(summary.message.rfind("hessian:", 0), 0u) << summary.message;
}

TEST(InhouseQp, WarmStartGivesTheColdAnswer) {
  const int n = 20;
  const int m = 30;
  QpData qp = random_qp(n, m, 21);
  for (int i = 0; i < m; ++i) {
    qp.lower[i] = -0.3;
    qp.upper[i] = 0.3;
  }
  QpOptions cold_options;
  cold_options.warm_start = false;
  std::string why;
  auto warm = make_qp_solver(QpOptions{}, n, m, &why);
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

TEST(QpBackendsAgree, RandomInequalityQps) {
  for (unsigned seed = 30; seed < 40; ++seed) {
    const int n = 25;
    const int m = 40;
    QpData qp = random_qp(n, m, seed);
    for (int i = 0; i < m; ++i) {
      qp.lower[i] = -0.4;
      qp.upper[i] = i % 2 == 0 ? 0.4 : kInf;
    }
    auto inhouse = solver_for("inhouse", n, m);
    auto ipopt = solver_for("ipopt", n, m);
    Eigen::VectorXd a(n), b(n);
    ASSERT_EQ(inhouse->solve(qp.view(), a).termination, Termination::converged);
    ASSERT_EQ(ipopt->solve(qp.view(), b).termination, Termination::converged);
    EXPECT_LT((a - b).lpNorm<Eigen::Infinity>(), 1e-5 * std::max(1.0, a.lpNorm<Eigen::Infinity>()))
        << "seed " << seed;
  }
}

}  // namespace
}  // namespace stoft::solvers
