#pragma once
// The solver-agnostic problem shape every backend consumes.
//
// A SmoothProblem is min f(x) over x in R^n, optionally subject to simple bounds and to
// smooth inequality constraints c(x) <= 0. The unconstrained backends (in-tree L-BFGS, NLopt
// LD_LBFGS, Ceres) use f and its gradient only; constrained backends (Ipopt, NLopt SLSQP) also
// read the bounds and constraints. Evaluation follows Ceres' CostFunction convention: derivative
// outputs are optional (nullptr = value only), and `false` means "could not evaluate here"
// (the backend then shortens its step or stops with Termination::failed).

#include <Eigen/Core>

namespace stoft::solvers {

class SmoothProblem {
 public:
  virtual ~SmoothProblem() = default;

  // Number of decision variables n (> 0).
  virtual int dimension() const = 0;

  // A starting point chosen by the formulation, of size dimension().
  virtual Eigen::VectorXd initial_point() const = 0;

  // f(x) into *value; when gradient != nullptr, df/dx into gradient[0..n). `x` has n entries.
  virtual bool evaluate(const double* x, double* value, double* gradient) = 0;

  // Number m of inequality constraints c(x) <= 0 (0 = none).
  virtual int constraint_count() const { return 0; }

  // c(x) into c[0..m); when jacobian != nullptr, dc/dx row-major (m x n) into jacobian.
  virtual bool evaluate_constraints(const double* /*x*/, double* /*c*/, double* /*jacobian*/) {
    return constraint_count() == 0;
  }

  // Simple bounds lower <= x <= upper; +-infinity entries mean unbounded (the default).
  virtual void bounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const;
};

}  // namespace stoft::solvers
