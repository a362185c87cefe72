#pragma once
// Private to the solvers target: the registered backends and the tests they share, so every
// backend judges convergence the same way.

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstring>
#include <exception>
#include <limits>
#include <string>

#include "stoft/solvers/options.h"
#include "stoft/solvers/registry.h"

namespace stoft::solvers::detail {

const Backend& lbfgs_backend();
const Backend& nlopt_backend();
const Backend& ipopt_backend();       // penalty objective, bounds honoured
const Backend& ipopt_hard_backend();  // enforces c(x) <= 0 and bounds
const Backend& ceres_backend();
const Backend& nlopt_slsqp_backend();  // enforces c(x) <= 0 and bounds

// Options::gradient_tolerance test: ||g||_inf <= tol * max(1, ||x||_inf). Scaled by ||x||_inf, as
// in LBFGS-Lite, so that large variables are not asked for more digits than a double carries.
template <typename X, typename G>
bool gradient_test_passes(const Eigen::MatrixBase<X>& x, const Eigen::MatrixBase<G>& g,
                          double gradient_tolerance) {
  const double x_norm = x.template lpNorm<Eigen::Infinity>();
  return g.template lpNorm<Eigen::Infinity>() <= gradient_tolerance * (x_norm > 1.0 ? x_norm : 1.0);
}

// Records Summary::history can need: every iteration costs at least one evaluation. Capped so
// that a huge budget does not reserve gigabytes up front; beyond the cap the vector grows.
inline std::size_t history_capacity(const Options& options) {
  constexpr int kCap = 1 << 16;
  return static_cast<std::size_t>(
      std::min({options.max_iterations, options.max_evaluations, kCap}));
}

using Clock = std::chrono::steady_clock;

// Runs body(summary, start) under the Summary conventions the library-wrapping backends share:
// Summary::backend set, costs NaN until the body evaluates a point, wall time measured, and no
// exception escaping (one thrown around the solve, by our setup or by `library`, becomes a
// failed Summary). The bodies never let the problem's own exceptions into the library's frames.
template <typename Body>
Summary guarded_solve(std::string_view backend, const char* library, Body&& body) {
  const Clock::time_point start = Clock::now();
  Summary summary;
  summary.backend = backend;
  summary.initial_cost = summary.final_cost = summary.gradient_norm =
      std::numeric_limits<double>::quiet_NaN();
  try {
    body(summary, start);
  } catch (const std::exception& error) {
    summary.termination = Termination::failed;
    summary.message = std::string("exception around the ") + library + " solve: " + error.what();
  } catch (...) {
    summary.termination = Termination::failed;
    summary.message = std::string("unknown exception around the ") + library + " solve";
  }
  summary.wall_time_s = std::chrono::duration<double>(Clock::now() - start).count();
  return summary;
}

// Bitwise equality of a cached point (size n) with x[0..n): the backends cache evaluations by
// the exact point the solver asked for.
inline bool same_point(const Eigen::VectorXd& cached, const double* x) {
  return std::memcmp(cached.data(), x, sizeof(double) * static_cast<std::size_t>(cached.size())) ==
         0;
}

// SmoothProblem::bounds checked for the backends that honour them: n entries each,
// lower <= upper, lower < +inf and upper > -inf. On success *any_finite says whether any bound
// is finite; on failure *why names the entry ("bounds: ...").
bool bounds_are_valid(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, int n,
                      std::string* why, bool* any_finite);

// Options::gradient_tolerance for a point of a bounded or constrained problem: an approximate
// KKT certificate. Multipliers for the nearly active constraints and bounds come from a least
// squares fit of grad f + J_A' lambda = 0, dropping negative ones until all are >= 0; the test
// passes when the point is feasible within constraint_tolerance, the Lagrangian gradient passes
// the same test as gradient_test_passes, and every lambda_i |c_i| is below that tolerance too.
// Without active constraints or bounds it is gradient_test_passes. `c` and `jacobian`
// (row-major m x n) may be null when m == 0.
struct KktPoint {
  const Eigen::VectorXd* x = nullptr;
  const Eigen::VectorXd* gradient = nullptr;
  int m = 0;
  const double* c = nullptr;
  const double* jacobian = nullptr;
  const Eigen::VectorXd* lower = nullptr;  // null: unbounded
  const Eigen::VectorXd* upper = nullptr;
};
bool kkt_test_passes(const KktPoint& point, const Options& options);

// Constrained backends, once a solve has ended: records `violation` (max(0, max_i c_i) and
// the bound violation at the returned point) in the Summary. A point violating by more than
// `tolerance` did not solve the problem, whatever stopped the solve: the termination becomes
// infeasible and the message keeps the underlying reason.
void judge_feasibility(double violation, double tolerance, Summary& summary);

}  // namespace stoft::solvers::detail
