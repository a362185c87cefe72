// Ceres Solver 2.1's GradientProblemSolver (line-search minimizer, LBFGS direction, strong-Wolfe
// line search with cubic interpolation) on the objective alone; bounds and constraints ignored.
//
// How Options reach Ceres:
//   max_iterations          -> max_num_iterations
//   memory                  -> max_lbfgs_rank
//   armijo, wolfe           -> line_search_sufficient_function_decrease / _curvature_decrease
//   max_line_search         -> max_num_line_search_step_size_iterations
//   time_limit_s            -> max_solver_time_in_seconds (wall clock, checked per iteration;
//                              0 leaves Ceres' default of 1e9 s, i.e. none)
//   gradient_tolerance      -> applied by our IterationCallback as the shared relative test
//                              ||g||_inf <= tol * max(1, ||x||_inf). Ceres' own test is absolute
//                              (never looser than ours) and would end the solve before the last
//                              iteration reaches the callback, so it is set to 0.
//   relative_cost_tolerance -> our callback, over `past` iterations as in the in-tree L-BFGS.
//   and past                   Ceres' function_tolerance compares one iteration and divides by
//                              the cost (meaningless for costs <= 0), so it is set to 0; so is
//                              parameter_tolerance, a step test Options does not ask for.
//   max_evaluations         -> applied by us: past the budget the objective refuses, Ceres'
//                              line search fails, and the solve reports the evaluation limit.
//   constraint_tolerance    -> not applicable (unconstrained).
//
// Silence: logging_type SILENT and minimizer_progress_to_stdout false remove every progress
// line; what remains in Ceres is glog output guarded by the same SILENT flag, except the
// LOG(ERROR) for invalid options, which we pre-empt by checking Options::IsValid ourselves.
// glog's global flags (FLAGS_minloglevel, InitGoogleLogging) are deliberately left alone: they
// are process-wide state that belongs to the application.

#include <ceres/first_order_function.h>
#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>
#include <ceres/iteration_callback.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "backends.h"

namespace stoft::solvers {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

enum class StopReason {
  none,
  gradient_test,
  relative_decrease,
  evaluation_limit,
  initial_point,
  exception,
};

// State shared by the objective and the iteration callback for one solve.
struct Context {
  SmoothProblem* problem = nullptr;
  const Options* options = nullptr;
  int n = 0;
  const double* parameters = nullptr;  // Ceres' current iterate (update_state_every_iteration)

  int evaluations = 0;
  double initial_cost = kNaN;
  const char* initial_failure = "";

  // The last evaluated point: Ceres re-evaluates the step the line search accepted, and that
  // second request is answered from here without a SmoothProblem::evaluate call.
  Eigen::VectorXd cache_x;
  Eigen::VectorXd cache_g;
  double cache_f = kNaN;
  bool cache_set = false;
  bool cache_has_gradient = false;
  bool cache_ok = false;

  // The last iterate the callback saw.
  int iteration = -1;
  Eigen::VectorXd iterate_x;
  double iterate_f = kNaN;
  double iterate_g_norm = kNaN;

  std::vector<double> past_costs;
  std::vector<IterationRecord>* history = nullptr;

  StopReason stop = StopReason::none;
  char error[192] = {};
};

class Objective final : public ceres::FirstOrderFunction {
 public:
  explicit Objective(Context& context) : context_(context) {}
  int NumParameters() const override { return context_.n; }

  bool Evaluate(const double* x, double* cost, double* gradient) const override {
    Context& c = context_;
    const bool cached = c.cache_set && (gradient == nullptr || c.cache_has_gradient) &&
                        detail::same_point(c.cache_x, x);
    if (!cached && !evaluate(x, gradient != nullptr)) return false;
    if (!c.cache_ok) return false;
    *cost = c.cache_f;
    if (gradient != nullptr) Eigen::Map<Eigen::VectorXd>(gradient, c.n) = c.cache_g;
    return true;
  }

 private:
  bool evaluate(const double* x, bool want_gradient) const {
    Context& c = context_;
    if (c.stop != StopReason::none) return false;
    if (c.evaluations >= c.options->max_evaluations) {
      c.stop = StopReason::evaluation_limit;
      return false;
    }
    try {
      ++c.evaluations;
      c.cache_x = Eigen::Map<const Eigen::VectorXd>(x, c.n);
      c.cache_f = std::numeric_limits<double>::infinity();
      const bool evaluated =
          c.problem->evaluate(x, &c.cache_f, want_gradient ? c.cache_g.data() : nullptr);
      c.cache_set = true;
      c.cache_has_gradient = want_gradient;
      c.cache_ok =
          evaluated && std::isfinite(c.cache_f) && (!want_gradient || c.cache_g.allFinite());
      if (c.evaluations == 1) {
        c.initial_cost = evaluated ? c.cache_f : kNaN;
        if (!c.cache_ok) {
          c.initial_failure = evaluated ? "non-finite cost or gradient at the initial point"
                                        : "evaluate failed at the initial point";
          c.stop = StopReason::initial_point;
        }
      }
      return true;
    } catch (const std::exception& error) {
      std::snprintf(c.error, sizeof(c.error), "%s", error.what());
    } catch (...) {
      std::snprintf(c.error, sizeof(c.error), "unknown exception");
    }
    c.cache_set = false;
    c.stop = StopReason::exception;
    return false;
  }

  Context& context_;
};

class Callback final : public ceres::IterationCallback {
 public:
  explicit Callback(Context& context) : context_(context) {}

  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    Context& c = context_;
    if (c.stop != StopReason::none) return ceres::SOLVER_ABORT;
    c.iteration = summary.iteration;
    c.iterate_x = Eigen::Map<const Eigen::VectorXd>(c.parameters, c.n);
    c.iterate_f = summary.cost;
    c.iterate_g_norm = summary.gradient_max_norm;
    if (c.history != nullptr && summary.iteration > 0) {
      c.history->push_back(IterationRecord{summary.iteration, summary.cost,
                                           summary.gradient_max_norm, summary.step_size,
                                           c.evaluations});
    }
    const double x_norm = c.iterate_x.lpNorm<Eigen::Infinity>();
    if (summary.gradient_max_norm <= c.options->gradient_tolerance * std::max(1.0, x_norm)) {
      c.stop = StopReason::gradient_test;
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    if (relative_decrease_test_passes(summary.iteration, summary.cost)) {
      c.stop = StopReason::relative_decrease;
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  // (f_{k-past} - f_k) / max(1, |f_k|) <= relative_cost_tolerance, as in the in-tree L-BFGS.
  bool relative_decrease_test_passes(int iteration, double f) {
    Context& c = context_;
    const int past = c.options->past;
    const auto slot = static_cast<std::size_t>(iteration % past);
    bool passes = false;
    if (iteration >= past) {
      const double decrease = c.past_costs[slot] - f;
      passes = decrease <= c.options->relative_cost_tolerance * std::max(1.0, std::abs(f));
    }
    c.past_costs[slot] = f;
    return passes;
  }

  Context& context_;
};

ceres::GradientProblemSolver::Options ceres_options(const Options& options) {
  ceres::GradientProblemSolver::Options o;
  o.line_search_direction_type = ceres::LBFGS;
  o.line_search_type = ceres::WOLFE;
  o.max_lbfgs_rank = options.memory;
  o.line_search_sufficient_function_decrease = options.armijo;
  o.line_search_sufficient_curvature_decrease = options.wolfe;
  o.max_num_line_search_step_size_iterations = options.max_line_search;
  o.max_num_iterations = options.max_iterations;
  if (options.time_limit_s > 0.0) o.max_solver_time_in_seconds = options.time_limit_s;
  o.gradient_tolerance = 0.0;
  o.function_tolerance = 0.0;
  o.parameter_tolerance = 0.0;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  o.update_state_every_iteration = true;
  return o;
}

void set_termination(const Context& context, const ceres::GradientProblemSolver::Summary& result,
                     Summary& summary) {
  auto outcome = [&summary](Termination termination, std::string message) {
    summary.termination = termination;
    summary.message = std::move(message);
  };
  switch (context.stop) {
    case StopReason::exception:
      return outcome(Termination::failed,
                     std::string("exception from the problem: ") + context.error);
    case StopReason::initial_point:
      return outcome(Termination::failed, context.initial_failure);
    case StopReason::gradient_test:
      return outcome(Termination::converged, context.iteration == 0
                                                 ? "gradient tolerance reached at the initial point"
                                                 : "gradient tolerance reached");
    case StopReason::relative_decrease: {
      char buffer[96];
      std::snprintf(buffer, sizeof(buffer),
                    "relative cost decrease below tolerance over %d iteration%s",
                    context.options->past, context.options->past == 1 ? "" : "s");
      return outcome(Termination::converged, buffer);
    }
    case StopReason::evaluation_limit:
      return outcome(Termination::max_iterations, "evaluation limit reached");
    case StopReason::none:
      break;
  }
  switch (result.termination_type) {
    case ceres::CONVERGENCE:
      // Every Ceres tolerance is 0, so this is an exactly zero gradient, or a zero step (its
      // parameter test) when the line search found no decrease; run() tells the two apart.
      return outcome(Termination::converged, "Ceres: " + result.message);
    case ceres::NO_CONVERGENCE:
      // Ceres reports both budgets as NO_CONVERGENCE; its message says which.
      if (result.message.find("time") != std::string::npos) {
        return outcome(Termination::stopped, "time limit reached");
      }
      return outcome(Termination::max_iterations, "iteration limit reached");
    case ceres::FAILURE:
      return outcome(Termination::failed, "Ceres: " + result.message);
    case ceres::USER_SUCCESS:
    case ceres::USER_FAILURE:
    default:
      return outcome(Termination::failed,
                     "Ceres: stopped without a recorded reason (" + result.message + ")");
  }
}

void run(SmoothProblem& problem, const Options& options, Eigen::VectorXd& x, Summary& summary) {
  const ceres::GradientProblemSolver::Options solver_options = ceres_options(options);
  std::string why;
  if (!solver_options.IsValid(&why)) {
    summary.termination = Termination::invalid_input;
    summary.message = "Ceres refused the options: " + why;
    return;
  }

  Context context;
  context.problem = &problem;
  context.options = &options;
  context.n = problem.dimension();
  context.parameters = x.data();
  context.cache_x.resize(context.n);
  context.cache_g.resize(context.n);
  context.iterate_x.resize(context.n);
  context.past_costs.assign(static_cast<std::size_t>(options.past), 0.0);
  if (options.record_history) {
    summary.history.reserve(detail::history_capacity(options));
    context.history = &summary.history;
  }
  Callback callback(context);
  ceres::GradientProblemSolver::Options with_callback = solver_options;
  with_callback.callbacks.push_back(&callback);

  const Eigen::VectorXd x0 = x;
  // GradientProblem owns the function it is given.
  const ceres::GradientProblem gradient_problem(std::make_unique<Objective>(context).release());
  ceres::GradientProblemSolver::Summary result;
  ceres::Solve(with_callback, gradient_problem, x.data(), &result);

  summary.evaluations = context.evaluations;
  summary.initial_cost = context.initial_cost;
  set_termination(context, result, summary);
  if (context.stop == StopReason::initial_point) {
    x = x0;
    return;
  }
  if (context.iteration < 0) {
    // No callback ran: Ceres stopped at the initial point (an exactly zero gradient, or a
    // failure before the first iteration); x is the start.
    summary.iterations = 0;
    if (context.cache_set && context.cache_ok) {
      summary.final_cost = context.cache_f;
      if (context.cache_has_gradient) {
        summary.gradient_norm = context.cache_g.lpNorm<Eigen::Infinity>();
      }
    }
    return;
  }
  summary.iterations = context.iteration;
  summary.final_cost = context.iterate_f;
  summary.gradient_norm = context.iterate_g_norm;
  if (result.termination_type == ceres::CONVERGENCE && x == context.iterate_x &&
      context.stop == StopReason::none) {
    // A zero step at a point where the gradient test (applied by the callback) did not pass.
    summary.termination = Termination::failed;
    summary.message =
        "Ceres: its line search found no decrease (zero step; " + result.message + ")";
  } else if (x != context.iterate_x) {
    // Ceres' own zero-gradient test ended the solve one step after the last callback; that step
    // was the last point evaluated.
    summary.iterations = context.iteration + 1;
    summary.final_cost = context.cache_f;
    summary.gradient_norm = context.cache_g.lpNorm<Eigen::Infinity>();
    if (context.history != nullptr) {
      context.history->push_back(IterationRecord{summary.iterations, summary.final_cost,
                                                 summary.gradient_norm, kNaN, context.evaluations});
    }
  }
}

class CeresBackend final : public Backend {
 public:
  std::string_view name() const override { return "ceres"; }
  std::string_view description() const override {
    return "Ceres 2.1 GradientProblemSolver, LBFGS direction with a strong-Wolfe line search; "
           "unconstrained (ignores bounds and constraints)";
  }
  Summary solve(SmoothProblem& problem, const Options& options, Eigen::VectorXd& x) const override {
    return detail::guarded_solve(
        "ceres", "Ceres",
        [&](Summary& summary, detail::Clock::time_point) { run(problem, options, x, summary); });
  }
};

}  // namespace

namespace detail {
const Backend& ceres_backend() {
  static const CeresBackend backend;
  return backend;
}
}  // namespace detail

}  // namespace stoft::solvers
