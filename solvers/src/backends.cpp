#include "backends.h"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace stoft::solvers::detail {

bool bounds_are_valid(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, int n,
                      std::string* why, bool* any_finite) {
  if (lower.size() != n || upper.size() != n) {
    *why = "bounds: lower and upper must have problem dimension entries";
    return false;
  }
  bool finite = false;
  for (int i = 0; i < n; ++i) {
    // Written so that NaN bounds fail too.
    const bool ordered = lower[i] <= upper[i];
    if (!ordered || lower[i] == INFINITY || upper[i] == -INFINITY) {
      char buffer[128];
      std::snprintf(buffer, sizeof(buffer),
                    ordered ? "bounds: entry %d leaves no finite point (lower %g, upper %g)"
                            : "bounds: entry %d has lower %g > upper %g",
                    i, lower[i], upper[i]);
      *why = buffer;
      return false;
    }
    finite = finite || std::isfinite(lower[i]) || std::isfinite(upper[i]);
  }
  *any_finite = finite;
  return true;
}

bool kkt_test_passes(const KktPoint& point, const Options& options) {
  const Eigen::VectorXd& x = *point.x;
  const Eigen::VectorXd& g = *point.gradient;
  const int n = static_cast<int>(x.size());
  const double tolerance = options.gradient_tolerance * std::max(1.0, x.lpNorm<Eigen::Infinity>());
  // Generous on purpose: a constraint included here but not active at the optimum gets a
  // multiplier the complementarity check keeps honest.
  const double near = std::max(100.0 * options.constraint_tolerance, 1e-8);

  // Active constraint gradients as columns, with the constraint values (0 for a bound at x).
  std::vector<Eigen::VectorXd> columns;
  std::vector<double> values;
  for (int i = 0; i < point.m; ++i) {
    if (point.c[i] > options.constraint_tolerance) return false;
    if (point.c[i] >= -near) {
      columns.emplace_back(Eigen::Map<const Eigen::VectorXd>(
          point.jacobian + static_cast<std::ptrdiff_t>(i) * n, n));
      values.push_back(point.c[i]);
    }
  }
  for (int j = 0; j < n && point.lower != nullptr; ++j) {
    // l_j - x_j <= 0 has gradient -e_j, x_j - u_j <= 0 has +e_j.
    const double gaps[2] = {(*point.lower)[j] - x[j], x[j] - (*point.upper)[j]};
    for (int side = 0; side < 2; ++side) {
      if (gaps[side] > options.constraint_tolerance) return false;
      if (gaps[side] >= -near) {
        columns.push_back(Eigen::VectorXd::Unit(n, j) * (side == 0 ? -1.0 : 1.0));
        values.push_back(gaps[side]);
      }
    }
  }

  // Least-squares multipliers; the most negative one leaves the set until none is negative.
  std::vector<int> active(columns.size());
  for (std::size_t k = 0; k < active.size(); ++k) active[k] = static_cast<int>(k);
  for (;;) {
    const auto k = static_cast<Eigen::Index>(active.size());
    Eigen::VectorXd residual = g;
    if (k == 0) return residual.lpNorm<Eigen::Infinity>() <= tolerance;
    Eigen::MatrixXd a(n, k);
    for (Eigen::Index col = 0; col < k; ++col) a.col(col) = columns[active[col]];
    const Eigen::VectorXd lambda = a.completeOrthogonalDecomposition().solve(-g);
    Eigen::Index most_negative = 0;
    if (lambda.minCoeff(&most_negative) < 0.0) {
      active.erase(active.begin() + most_negative);
      continue;
    }
    residual.noalias() += a * lambda;
    if (residual.lpNorm<Eigen::Infinity>() > tolerance) return false;
    for (Eigen::Index col = 0; col < k; ++col) {
      if (lambda[col] * std::abs(values[active[col]]) > tolerance) return false;
    }
    return true;
  }
}

void judge_feasibility(double violation, double tolerance, Summary& summary) {
  summary.max_constraint_violation = violation;
  if (violation <= tolerance) return;
  char buffer[160];
  std::snprintf(buffer, sizeof(buffer),
                "no point within constraint_tolerance %.2e found (max violation %.2e); ", tolerance,
                violation);
  summary.termination = Termination::infeasible;
  summary.message.insert(0, buffer);
}

}  // namespace stoft::solvers::detail
