#pragma once
// Private to the solvers target: the one NLopt solve behind the "nlopt" (LD_LBFGS) and
// "nlopt-slsqp" (LD_SLSQP) backends, so that both count evaluations and iterations, keep the
// best point, apply the Options tests NLopt lacks and map NLopt's result codes the same way.

#include <nlopt.h>

#include <Eigen/Core>

#include "stoft/solvers/options.h"
#include "stoft/solvers/problem.h"

namespace stoft::solvers::detail {

struct NloptMethod {
  nlopt_algorithm algorithm = NLOPT_LD_LBFGS;
  const char* backend = "";         // Summary::backend
  const char* algorithm_name = "";  // NLopt's name, for messages
  // Enforce c(x) <= 0 through nlopt_add_inequality_mconstraint (dense Jacobian, tolerance
  // Options::constraint_tolerance per row). False: the constraints are never evaluated.
  bool enforce_constraints = false;
  // Options::memory maps onto nlopt_set_vector_storage (limited-memory algorithms only).
  bool limited_memory = false;
};

// Options must be validated (minimize() does it) and x sized problem.dimension().
Summary nlopt_solve(SmoothProblem& problem, const Options& options, Eigen::VectorXd& x,
                    const NloptMethod& method);

}  // namespace stoft::solvers::detail
