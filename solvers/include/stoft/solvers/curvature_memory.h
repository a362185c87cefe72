#pragma once
// Curvature a quasi-Newton backend carries from one solve into the next solve of a nearby
// problem with the same variables: a continuation round that only grows penalty weights
// restarts where the last round stopped, and without this its first iterations are steepest
// descent steps searching for a step length the previous round had already learned.
//
// The memory holds secant pairs (s_k = x_{k+1} - x_k, y_k = g_{k+1} - g_k), oldest first. A
// backend that takes it (the in-tree L-BFGS) starts its two-loop recursion from these pairs
// when the dimension matches, and leaves its own last pairs in it when it returns; pairs that
// no longer have positive curvature s'y are dropped on reading. The other backends (NLopt,
// Ipopt, Ceres) build their models internally and ignore it.

#include <Eigen/Core>

namespace stoft::solvers {

struct CurvatureMemory {
  Eigen::MatrixXd s;  // n x pairs, oldest column first
  Eigen::MatrixXd y;  // n x pairs
  int pairs() const { return static_cast<int>(s.cols()); }
  int dimension() const { return static_cast<int>(s.rows()); }
  void clear() {
    s.resize(0, 0);
    y.resize(0, 0);
  }
};

}  // namespace stoft::solvers
