#pragma once
// Private to the solvers target: the registered backends and the tests they share, so every
// backend judges convergence the same way.

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>

#include "stoft/solvers/options.h"
#include "stoft/solvers/registry.h"

namespace stoft::solvers::detail {

const Backend& lbfgs_backend();
const Backend& nlopt_backend();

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

}  // namespace stoft::solvers::detail
