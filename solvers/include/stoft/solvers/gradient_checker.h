#pragma once
// Derivatives against finite differences, in the spirit of Ceres' GradientChecker: the gradient
// of a SmoothProblem, its constraint Jacobian, or the Jacobian of any vector function, column
// by column by central differences, with the entry that disagrees most.

#include <functional>
#include <string>

#include <Eigen/Core>

#include "stoft/solvers/problem.h"

namespace stoft::solvers {

struct GradientCheckOptions {
  // Step along coordinate i: relative_step * max(1, |x_i|).
  double relative_step = 1e-6;
  // Fourth-order differences (8 (f(+h) - f(-h)) - (f(+2h) - f(-2h))) / 12h; else second-order
  // (f(+h) - f(-h)) / 2h. Fourth order allows larger steps, so less rounding, on smooth costs.
  bool fourth_order = false;
  // An entry's error is |analytic - numeric| / max(1, scale): scale is |numeric| of that entry,
  // or with scale_by_largest the largest |numeric| of its row (the whole gradient, or one
  // constraint's row), for terms that are small beside the rest.
  bool scale_by_largest = false;
  // The check passes when every entry's error is at most this.
  double tolerance = 1e-6;

  // False with a reason naming the field: the step in (0, 0.1], the tolerance > 0.
  bool validate(std::string* why) const;
};

struct DerivativeCheck {
  // False when the function could not be evaluated at x or at a step (message says where), or
  // the options were refused; then nothing else is meaningful.
  bool evaluated = false;
  Eigen::MatrixXd analytic;  // rows: outputs (1 for a gradient), columns: coordinates
  Eigen::MatrixXd numeric;
  double max_error = 0.0;  // the largest entry error (see GradientCheckOptions::tolerance)
  int worst_row = -1, worst_column = -1;
  bool passed = false;  // evaluated and max_error <= tolerance
  // One line: the worst entry, its two values and its error; or why it could not evaluate.
  std::string message;
};

// f: x -> y (y resized by f), false where it cannot evaluate.
using VectorFunction = std::function<bool(const Eigen::VectorXd& x, Eigen::VectorXd* y)>;

// The Jacobian of f at x (rows: outputs) by central differences; false when f fails somewhere.
bool numeric_jacobian(const VectorFunction& f, const Eigen::VectorXd& x,
                      const GradientCheckOptions& options, Eigen::MatrixXd* jacobian);

// An analytic Jacobian of f at x against central differences.
DerivativeCheck check_jacobian(const VectorFunction& f, const Eigen::MatrixXd& analytic,
                               const Eigen::VectorXd& x, const GradientCheckOptions& options = {});
// SmoothProblem::evaluate's gradient at x.
DerivativeCheck check_gradient(SmoothProblem& problem, const Eigen::VectorXd& x,
                               const GradientCheckOptions& options = {});
// SmoothProblem::evaluate_constraints' Jacobian at x.
DerivativeCheck check_constraint_jacobian(SmoothProblem& problem, const Eigen::VectorXd& x,
                                          const GradientCheckOptions& options = {});

}  // namespace stoft::solvers
