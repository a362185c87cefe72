#include "stoft/solvers/qp.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "dense_kernels.h"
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

// Relative tolerance of QpProblem::validate's symmetry test.
constexpr double kSymmetry = 1e-9;

// One vectorized pass (dense_kernels.h), where Eigen's allFinite makes several.
bool all_finite(const Eigen::Ref<const Eigen::MatrixXd>& v) {
  return detail::dense_kernels().all_finite(v.data(), static_cast<int>(v.outerStride()),
                                            static_cast<int>(v.rows()), static_cast<int>(v.cols()));
}
bool all_finite(const Eigen::Ref<const Eigen::VectorXd>& v) {
  return detail::dense_kernels().all_finite(v.data(), static_cast<int>(v.size()),
                                            static_cast<int>(v.size()), 1);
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
  if (!all_finite(gradient)) {
    for (long j = 0; j < n; ++j) {
      if (!std::isfinite(gradient[j])) return refuse_entry(why, "gradient", j, "is not finite", gradient[j]);
    }
  }
  // One pass tests H finite and symmetric (dense_kernels.h); the entry is located only on
  // failure, a non-finite one first, an asymmetric one after the constraints' tests.
  const bool hessian_ok = detail::dense_kernels().symmetric(
      hessian.data(), static_cast<int>(hessian.outerStride()), static_cast<int>(n), kSymmetry);
  if (!hessian_ok) {
    for (long k = 0; k < n * n; ++k) {
      const double v = hessian(k % n, k / n);
      if (!std::isfinite(v)) return refuse_entry(why, "hessian", k, "is not finite (column-major)", v);
    }
  }
  // With a row pattern A's other entries are promised zero: only the pattern's are read.
  bool constraints_finite = true;
  if (m > 0 && !row_pattern.empty() && static_cast<long>(row_pattern.row_start.size()) == m + 1 &&
      static_cast<long>(row_pattern.columns.size()) == row_pattern.row_start[m]) {
    for (long i = 0; i < m && constraints_finite; ++i) {
      for (int k = row_pattern.row_start[i]; k < row_pattern.row_start[i + 1]; ++k) {
        const int c = row_pattern.columns[k];
        if (c < 0 || c >= n || !std::isfinite(constraints(i, c))) {
          constraints_finite = c < 0 || c >= n;  // a bad index is refused below, by name
          break;
        }
      }
    }
  } else if (m > 0) {
    constraints_finite = all_finite(constraints);
  }
  if (!constraints_finite) {
    for (long k = 0; k < m * n; ++k) {
      const double v = constraints(k % m, k / m);
      if (!std::isfinite(v)) {
        return refuse_entry(why, "constraints", k, "is not finite (column-major)", v);
      }
    }
  }
  if (!hessian_ok) {
    for (long j = 0; j < n; ++j) {
      for (long i = 0; i < j; ++i) {
        const double a = hessian(i, j);
        const double b = hessian(j, i);
        if (std::abs(a - b) > kSymmetry * std::max({1.0, std::abs(a), std::abs(b)})) {
          return refuse_entry(why, "hessian", i + n * j, "is not symmetric (H_ij - H_ji)", a - b);
        }
      }
    }
  }
  if (!bounds_ok(lower, upper, "lower", "upper", why) ||
      !bounds_ok(x_lower, x_upper, "x_lower", "x_upper", why)) {
    return false;
  }
  if (row_pattern.empty()) return true;
  const auto& start = row_pattern.row_start;
  if (static_cast<long>(start.size()) != m + 1) {
    return refuse(why, "%s: expected m + 1 = %ld entries (got %ld)", "row_pattern.row_start",
                  m + 1, static_cast<long>(start.size()));
  }
  if (start[0] != 0) return refuse_entry(why, "row_pattern.row_start", 0, "must be 0", start[0]);
  for (long i = 0; i < m; ++i) {
    if (start[i + 1] < start[i]) {
      return refuse_entry(why, "row_pattern.row_start", i + 1, "must not decrease", start[i + 1]);
    }
  }
  if (static_cast<long>(row_pattern.columns.size()) != start[m]) {
    return refuse(why, "%s: expected row_start[m] = %ld entries (got %ld)",
                  "row_pattern.columns", start[m], static_cast<long>(row_pattern.columns.size()));
  }
  for (long k = 0; k < start[m]; ++k) {
    const int c = row_pattern.columns[k];
    if (c < 0 || c >= n) {
      return refuse_entry(why, "row_pattern.columns", k, "must lie in [0, n)", c);
    }
  }
  return true;
}

QpData QpData::copy_of(const QpProblem& p) {
  return QpData{p.hessian,
                p.gradient,
                p.constraints,
                p.lower,
                p.upper,
                p.x_lower,
                p.x_upper,
                {p.row_pattern.row_start.begin(), p.row_pattern.row_start.end()},
                {p.row_pattern.columns.begin(), p.row_pattern.columns.end()}};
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
  if (why != nullptr) {
    std::string valid;
    for (const std::string& name : qp_backend_names()) valid += (valid.empty() ? "" : ", ") + name;
    *why = "backend: unknown QP solver '" + backend + "' (valid: " + valid + ")";
  }
  return false;
}

std::vector<std::string> qp_backend_names() { return {"inhouse", "inhouse_dense", "ipopt"}; }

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
  if (options.backend == "inhouse") return detail::make_range_space_qp(options, n_max, m_max);
  if (options.backend == "inhouse_dense") return detail::make_inhouse_qp(options, n_max, m_max);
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
