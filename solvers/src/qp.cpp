#include "stoft/solvers/qp.h"

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <string>

#include "qp_backends.h"

namespace stoft::solvers {

namespace {

bool refuse(std::string* why, const char* format, const char* field, long a, long b) {
  if (why != nullptr) {
    char buffer[200];
    std::snprintf(buffer, sizeof(buffer), format, field, a, b);
    *why = buffer;
  }
  return false;
}

bool refuse_entry(std::string* why, const char* field, long entry, const char* requirement,
                  double got) {
  if (why != nullptr) {
    char buffer[200];
    std::snprintf(buffer, sizeof(buffer), "%s: entry %ld %s (got %g)", field, entry, requirement,
                  got);
    *why = buffer;
  }
  return false;
}

// lower <= upper, lower < +inf, upper > -inf, no NaN.
bool bounds_ok(const Eigen::Ref<const Eigen::VectorXd>& lower,
               const Eigen::Ref<const Eigen::VectorXd>& upper, const char* lower_name,
               const char* upper_name, std::string* why) {
  for (Eigen::Index i = 0; i < lower.size(); ++i) {
    if (std::isnan(lower[i]) || lower[i] == INFINITY) {
      return refuse_entry(why, lower_name, i, "must be < +infinity and not NaN", lower[i]);
    }
    if (std::isnan(upper[i]) || upper[i] == -INFINITY) {
      return refuse_entry(why, upper_name, i, "must be > -infinity and not NaN", upper[i]);
    }
    if (!(lower[i] <= upper[i])) {
      if (why != nullptr) {
        char buffer[200];
        std::snprintf(buffer, sizeof(buffer), "%s: entry %ld exceeds %s (got %g > %g)", lower_name,
                      static_cast<long>(i), upper_name, lower[i], upper[i]);
        *why = buffer;
      }
      return false;
    }
  }
  return true;
}

}  // namespace

bool QpProblem::validate(std::string* why) const {
  const long n = gradient.size();
  const long m = lower.size();
  const char* shape = "%s: expected %ld rows/entries (got %ld)";
  if (n < 1) return refuse(why, "%s: needs at least one variable (got %ld; %ld)", "gradient", n, 0);
  if (hessian.rows() != n || hessian.cols() != n) {
    return refuse(why, "%s: must be n x n with n = gradient size %ld (got %ld rows)", "hessian", n,
                  hessian.rows() != n ? hessian.rows() : hessian.cols());
  }
  if (constraints.rows() != m) return refuse(why, shape, "constraints", m, constraints.rows());
  if (m > 0 && constraints.cols() != n) {
    return refuse(why, "%s: must have n = %ld columns (got %ld)", "constraints", n,
                  constraints.cols());
  }
  if (upper.size() != m) return refuse(why, shape, "upper", m, upper.size());
  if (x_lower.size() != n) return refuse(why, shape, "x_lower", n, x_lower.size());
  if (x_upper.size() != n) return refuse(why, shape, "x_upper", n, x_upper.size());
  // Whole-matrix tests first (cheap, vectorized); the entry is located only on failure.
  if (!gradient.allFinite()) {
    for (long j = 0; j < n; ++j) {
      if (!std::isfinite(gradient[j])) return refuse_entry(why, "gradient", j, "is not finite", gradient[j]);
    }
  }
  if (!hessian.allFinite()) {
    for (long k = 0; k < n * n; ++k) {
      const double v = hessian(k % n, k / n);
      if (!std::isfinite(v)) return refuse_entry(why, "hessian", k, "is not finite (column-major)", v);
    }
  }
  if (m > 0 && !constraints.allFinite()) {
    for (long k = 0; k < m * n; ++k) {
      const double v = constraints(k % m, k / m);
      if (!std::isfinite(v)) {
        return refuse_entry(why, "constraints", k, "is not finite (column-major)", v);
      }
    }
  }
  for (long j = 0; j < n; ++j) {
    for (long i = 0; i < j; ++i) {
      const double a = hessian(i, j);
      const double b = hessian(j, i);
      if (std::abs(a - b) > 1e-9 * std::max({1.0, std::abs(a), std::abs(b)})) {
        return refuse_entry(why, "hessian", i + n * j, "is not symmetric (H_ij - H_ji)", a - b);
      }
    }
  }
  return bounds_ok(lower, upper, "lower", "upper", why) &&
         bounds_ok(x_lower, x_upper, "x_lower", "x_upper", why);
}

bool QpOptions::validate(std::string* why) const {
  const auto fail = [why](const char* text, double got) {
    if (why != nullptr) {
      char buffer[200];
      std::snprintf(buffer, sizeof(buffer), "%s (got %g)", text, got);
      *why = buffer;
    }
    return false;
  };
  if (max_iterations < 1) return fail("max_iterations: must be >= 1", max_iterations);
  if (!(std::isfinite(constraint_tolerance) && constraint_tolerance > 0.0)) {
    return fail("constraint_tolerance: must be a finite number > 0", constraint_tolerance);
  }
  if (!(std::isfinite(optimality_tolerance) && optimality_tolerance > 0.0)) {
    return fail("optimality_tolerance: must be a finite number > 0", optimality_tolerance);
  }
  for (const std::string& name : qp_backend_names()) {
    if (name == backend) return true;
  }
  if (why != nullptr) *why = "backend: unknown QP solver '" + backend + "' (valid: inhouse, ipopt)";
  return false;
}

std::vector<std::string> qp_backend_names() { return {"inhouse", "ipopt"}; }

std::unique_ptr<QpSolver> make_qp_solver(const QpOptions& options, int n_max, int m_max,
                                         std::string* why) {
  if (!options.validate(why)) return nullptr;
  if (n_max < 1 || m_max < 0) {
    if (why != nullptr) {
      char buffer[120];
      std::snprintf(buffer, sizeof(buffer), "%s", n_max < 1 ? "n_max: must be >= 1" : "m_max: must be >= 0");
      *why = buffer;
      *why += " (got " + std::to_string(n_max < 1 ? n_max : m_max) + ")";
    }
    return nullptr;
  }
  if (options.backend == "inhouse") return detail::make_inhouse_qp(options, n_max, m_max);
  return detail::make_ipopt_qp(options, n_max, m_max);
}

namespace detail {

bool check_sizes(const QpProblem& problem, const Eigen::Ref<Eigen::VectorXd>& x, int n_max,
                 int m_max, std::string* why) {
  if (!problem.validate(why)) return false;
  if (x.size() != problem.variables()) {
    return refuse(why, "%s: must have n = %ld entries (got %ld)", "x", problem.variables(),
                  x.size());
  }
  if (problem.variables() > n_max) {
    return refuse(why, "%s: %ld variables exceed the solver's n_max %ld", "gradient",
                  problem.variables(), n_max);
  }
  if (problem.rows() > m_max) {
    return refuse(why, "%s: %ld rows exceed the solver's m_max %ld", "constraints", problem.rows(),
                  m_max);
  }
  return true;
}

}  // namespace detail

}  // namespace stoft::solvers
