#pragma once
// Backends chosen by name through one registry, so the CLI, the reports and the tests list the
// same set.

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "stoft/solvers/curvature_memory.h"
#include "stoft/solvers/options.h"
#include "stoft/solvers/problem.h"

namespace stoft::solvers {

class Backend {
 public:
  virtual ~Backend() = default;
  virtual std::string_view name() const = 0;
  virtual std::string_view description() const = 0;
  // True when the backend enforces SmoothProblem constraints and bounds itself.
  virtual bool handles_constraints() const { return false; }
  // True when the backend keeps x within SmoothProblem::bounds (constraint handlers always do).
  virtual bool honours_bounds() const { return handles_constraints(); }
  // Minimizes from x (size problem.dimension()); x holds the returned point afterwards.
  // Options are already validated by `minimize`; a backend never overrides them.
  virtual Summary solve(SmoothProblem& problem, const Options& options,
                        Eigen::VectorXd& x) const = 0;
  // True when the solve calls Options::on_iteration after each iteration.
  virtual bool calls_iteration_callback() const { return false; }
  // True when solve_with_memory reads and updates a CurvatureMemory.
  virtual bool uses_curvature_memory() const { return false; }
  // solve, starting from the curvature in *memory and leaving the solve's own in it (see
  // curvature_memory.h). By default the memory is ignored.
  virtual Summary solve_with_memory(SmoothProblem& problem, const Options& options,
                                    Eigen::VectorXd& x, CurvatureMemory* /*memory*/) const {
    return solve(problem, options, x);
  }
};

// Every registered backend, in a stable order (the in-tree L-BFGS first).
const std::vector<const Backend*>& backends();
std::vector<std::string> backend_names();
// nullptr when unknown.
const Backend* find_backend(std::string_view name);

// Validates options and x, looks up options.backend, solves. Bad options or an unknown backend
// return Termination::invalid_input with the field named in Summary::message. What the backend
// ignored (constraints, finite bounds) is appended to Summary::message.
Summary minimize(SmoothProblem& problem, const Options& options, Eigen::VectorXd& x);
// The same, carrying curvature between solves through *memory (may be null) for the backends
// that use it (Backend::uses_curvature_memory).
Summary minimize(SmoothProblem& problem, const Options& options, Eigen::VectorXd& x,
                 CurvatureMemory* memory);

}  // namespace stoft::solvers
