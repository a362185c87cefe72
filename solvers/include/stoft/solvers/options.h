#pragma once
// Options every backend honours and the Summary every backend returns.

#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace stoft::solvers {

// How a solve ended. API misuse (bad options, wrong sizes) is `invalid_input`; everything else
// is an outcome of the solve itself.
enum class Termination {
  converged,       // a convergence test passed (gradient, relative decrease, KKT)
  stopped,         // the time limit was reached or the iteration callback said stop; the point
                   // is the best so far
  max_iterations,  // iteration or evaluation budget exhausted
  infeasible,      // a constrained backend proved or reported the constraints infeasible
  failed,          // numerical failure (line search, non-finite values, solver error)
  invalid_input,   // options or problem rejected before solving
};

std::string_view to_string(Termination t);

struct Options {
  // Backend name from the registry (`backend_names()`): "lbfgs" (in-tree), "nlopt", ...
  std::string backend = "lbfgs";

  // Iteration cap. Raise it for badly scaled problems; the kick plan converges in ~10-40.
  int max_iterations = 200;

  // Cap on value(+gradient) evaluations, line-search trials included.
  int max_evaluations = 2000;

  // Converged when ||g||_inf <= gradient_tolerance * max(1, ||x||_inf).
  double gradient_tolerance = 1e-6;

  // Converged when (f_{k-past} - f_k) / max(1, |f_k|) <= relative_cost_tolerance. The default
  // suits the planners' costs, which are scaled to O(1): tighter buys iterations, not plans.
  double relative_cost_tolerance = 1e-7;

  // Iterations back for the relative decrease test (LBFGS-Lite's `past`); >= 1.
  int past = 3;

  // Wall-clock limit in seconds; 0 means none.
  double time_limit_s = 0.0;

  // Number of (s, y) pairs kept by limited-memory methods. The planners' problems have 5-13
  // variables, so a memory that covers the dimension costs next to nothing per iteration and
  // saves evaluations, most on the kicks that need a free waypoint per segment.
  int memory = 16;

  // Line search: sufficient decrease (Armijo) c1 and curvature (weak Wolfe) c2, 0 < c1 < c2 < 1.
  double armijo = 1e-4;
  double wolfe = 0.9;
  // Trials per line search before giving up.
  int max_line_search = 60;

  // Constrained backends: accepted max constraint violation.
  double constraint_tolerance = 1e-6;

  // Record one IterationRecord per iteration in Summary::history (costs a vector push).
  bool record_history = false;

  // Called after each iteration that did not end the solve, with the iteration's number (1, 2,
  // ...), its point (dimension() values, valid during the call) and cost; returning false stops
  // the solve there (Termination::stopped, the point returned). Only backends whose
  // Backend::calls_iteration_callback() is true call it (the in-tree L-BFGS); the others ignore
  // it. Empty: no callback.
  std::function<bool(int iteration, const double* x, double cost)> on_iteration;

  // Returns false and a reason naming the field when an option is out of range.
  bool validate(std::string* why) const;
};

struct IterationRecord {
  int iteration = 0;
  double cost = 0.0;
  double gradient_norm = 0.0;  // infinity norm
  double step = 0.0;           // accepted line-search step
  int evaluations = 0;         // cumulative
};

struct Summary {
  Termination termination = Termination::failed;
  std::string message;
  std::string backend;
  int iterations = 0;
  int evaluations = 0;
  double wall_time_s = 0.0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  double gradient_norm = 0.0;             // infinity norm at the returned point
  double max_constraint_violation = 0.0;  // constrained backends; 0 otherwise
  std::vector<IterationRecord> history;   // filled when Options::record_history

  // The returned point is worth using: converged, or stopped/max_iterations at a finite point.
  bool usable() const;
  // One line: backend, termination, iterations, evaluations, cost, time.
  std::string brief() const;
};

}  // namespace stoft::solvers
