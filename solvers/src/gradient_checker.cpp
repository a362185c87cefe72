#include "stoft/solvers/gradient_checker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace stoft::solvers {

bool GradientCheckOptions::validate(std::string* why) const {
  auto fail = [why](const char* message) {
    if (why) *why = message;
    return false;
  };
  if (!(relative_step > 0.0 && relative_step <= 0.1)) {
    return fail("relative_step: must be in (0, 0.1]");
  }
  if (!(tolerance > 0.0 && std::isfinite(tolerance))) return fail("tolerance: must be finite and > 0");
  return true;
}

bool numeric_jacobian(const VectorFunction& f, const Eigen::VectorXd& x,
                      const GradientCheckOptions& options, Eigen::MatrixXd* jacobian) {
  Eigen::VectorXd y;
  if (!f(x, &y)) return false;
  jacobian->resize(y.size(), x.size());
  Eigen::VectorXd xs = x, yp, ym, yp2, ym2;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double h = options.relative_step * std::max(1.0, std::abs(x[i]));
    auto at = [&](double step, Eigen::VectorXd* out) {
      xs[i] = x[i] + step;
      const bool ok = f(xs, out) && out->size() == y.size();
      xs[i] = x[i];
      return ok;
    };
    if (!at(h, &yp) || !at(-h, &ym)) return false;
    if (options.fourth_order) {
      if (!at(2.0 * h, &yp2) || !at(-2.0 * h, &ym2)) return false;
      jacobian->col(i) = (8.0 * (yp - ym) - (yp2 - ym2)) / (12.0 * h);
    } else {
      jacobian->col(i) = (yp - ym) / (2.0 * h);
    }
  }
  return true;
}

DerivativeCheck check_jacobian(const VectorFunction& f, const Eigen::MatrixXd& analytic,
                               const Eigen::VectorXd& x, const GradientCheckOptions& options) {
  DerivativeCheck check;
  check.analytic = analytic;
  if (!options.validate(&check.message)) return check;
  if (!numeric_jacobian(f, x, options, &check.numeric)) {
    check.message = "the function could not be evaluated at x or at a step from it";
    return check;
  }
  if (check.numeric.rows() != analytic.rows() || check.numeric.cols() != analytic.cols()) {
    std::ostringstream m;
    m << "the analytic Jacobian is " << analytic.rows() << " x " << analytic.cols()
      << ", the function's " << check.numeric.rows() << " x " << check.numeric.cols();
    check.message = m.str();
    return check;
  }
  check.evaluated = true;
  for (Eigen::Index r = 0; r < analytic.rows(); ++r) {
    const double largest = check.numeric.row(r).cwiseAbs().maxCoeff();
    for (Eigen::Index c = 0; c < analytic.cols(); ++c) {
      const double numeric = check.numeric(r, c);
      const double scale = std::max(1.0, options.scale_by_largest ? largest : std::abs(numeric));
      const double error = std::abs(analytic(r, c) - numeric) / scale;
      // Written so that a NaN entry is the worst.
      if (!(error <= check.max_error)) {
        check.max_error = std::isnan(error) ? std::numeric_limits<double>::infinity() : error;
        check.worst_row = static_cast<int>(r);
        check.worst_column = static_cast<int>(c);
      }
    }
  }
  check.passed = check.max_error <= options.tolerance;
  std::ostringstream m;
  if (check.worst_row < 0) {
    m << "analytic and numeric agree exactly";
  } else {
    m << "worst entry (" << check.worst_row << ", " << check.worst_column << "): analytic "
      << analytic(check.worst_row, check.worst_column) << ", numeric "
      << check.numeric(check.worst_row, check.worst_column) << ", error " << check.max_error
      << (check.passed ? " within " : " exceeds ") << options.tolerance;
  }
  check.message = m.str();
  return check;
}

DerivativeCheck check_gradient(SmoothProblem& problem, const Eigen::VectorXd& x,
                               const GradientCheckOptions& options) {
  const int n = problem.dimension();
  Eigen::VectorXd g(n);
  double value = 0.0;
  if (x.size() != n || !problem.evaluate(x.data(), &value, g.data())) {
    DerivativeCheck check;
    check.message = "the problem could not be evaluated at x";
    return check;
  }
  const VectorFunction f = [&problem](const Eigen::VectorXd& at, Eigen::VectorXd* y) {
    y->resize(1);
    return problem.evaluate(at.data(), &(*y)[0], nullptr);
  };
  return check_jacobian(f, g.transpose(), x, options);
}

DerivativeCheck check_constraint_jacobian(SmoothProblem& problem, const Eigen::VectorXd& x,
                                          const GradientCheckOptions& options) {
  const int n = problem.dimension();
  const int m = problem.constraint_count();
  Eigen::VectorXd c(m);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> jacobian(m, n);
  if (x.size() != n || !problem.evaluate_constraints(x.data(), c.data(), jacobian.data())) {
    DerivativeCheck check;
    check.message = "the constraints could not be evaluated at x";
    return check;
  }
  const VectorFunction f = [&problem, m](const Eigen::VectorXd& at, Eigen::VectorXd* y) {
    y->resize(m);
    return problem.evaluate_constraints(at.data(), y->data(), nullptr);
  };
  return check_jacobian(f, jacobian, x, options);
}

}  // namespace stoft::solvers
