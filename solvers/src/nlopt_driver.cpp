// The NLopt solve shared by the LD_LBFGS and LD_SLSQP backends (see nlopt_driver.h).
//
// NLopt gives us neither a gradient tolerance, nor an iteration count, nor a strict evaluation
// cap; all three are applied from the objective through nlopt_force_stop. Options NLopt has no
// counterpart for, and which are therefore not honoured: armijo, wolfe and max_line_search
// (Luksan's and Kraft's line searches are internal), past (NLopt's ftol_rel compares successive
// iterates), and memory for SLSQP (it keeps a dense quasi-Newton matrix).

#include "nlopt_driver.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "backends.h"

namespace stoft::solvers::detail {
namespace {

struct OptDeleter {
  void operator()(nlopt_opt opt) const { nlopt_destroy(opt); }
};
using OptHandle = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, OptDeleter>;

// Why our callbacks asked NLopt to stop (nlopt_force_stop); NLopt itself only reports
// NLOPT_FORCED_STOP.
enum class StopReason {
  none,
  gradient_test,     // NLopt has no gradient tolerance; we apply Options::gradient_tolerance
  iteration_limit,   // NLopt has no iteration cap; we apply Options::max_iterations
  evaluation_limit,  // NLopt checks maxeval only between iterations and overshoots it
  initial_point,     // the first evaluation failed or was not finite
  constraints,       // the constraints failed at a point the objective accepted
  exception,         // the problem threw; C frames must not be unwound through
};

struct Context {
  SmoothProblem* problem = nullptr;
  const Options* options = nullptr;
  nlopt_opt opt = nullptr;
  int n = 0;
  int m = 0;                               // enforced constraints (0 when the method ignores them)
  const Eigen::VectorXd* lower = nullptr;  // null when no bound is finite
  const Eigen::VectorXd* upper = nullptr;

  int evaluations = 0;
  // NLopt does not expose its iteration count. An iteration here is an evaluation that improves
  // on the best point so far: each accepted line-search step produces at least one, so this
  // never under-counts and capping it at max_iterations never runs longer than asked.
  int iterations = 0;
  double initial_cost = std::numeric_limits<double>::quiet_NaN();
  const char* initial_failure = "";

  bool have_best = false;
  double best_f = std::numeric_limits<double>::infinity();
  double best_violation = 0.0;  // max(0, max_i c_i) at best_x
  Eigen::VectorXd best_x;
  Eigen::VectorXd best_g;
  bool best_has_gradient = false;
  Eigen::VectorXd best_c;         // constraints at best_x (m > 0)
  Eigen::VectorXd best_jacobian;  // and their Jacobian, when best_has_gradient
  Eigen::VectorXd last_x;         // the last point evaluated

  // c (and dc/dx, row-major m x n, when the objective was asked for a gradient) at constraint_x.
  // They are evaluated together with the objective so that a failed constraint evaluation
  // rejects the point the same way a failed objective does (+inf, the step is shortened);
  // the constraint callback, which NLopt calls next at the same point, copies them.
  Eigen::VectorXd constraint_x;
  Eigen::VectorXd c;
  Eigen::VectorXd jacobian;
  bool constraints_cached = false;
  bool jacobian_cached = false;

  StopReason stop = StopReason::none;
  char error[192] = {};
  std::vector<IterationRecord>* history = nullptr;
};

void request_stop(Context& context, StopReason reason) {
  context.stop = reason;
  nlopt_force_stop(context.opt);
}

bool feasible(const Context& context, double violation) {
  return violation <= context.options->constraint_tolerance;
}

// A feasible point beats an infeasible one; among feasible points the lower cost wins, among
// infeasible ones the smaller violation (a lower cost does not make up for more violation).
bool improves(const Context& context, double f, double violation) {
  if (!context.have_best) return true;
  const bool best_feasible = feasible(context, context.best_violation);
  if (feasible(context, violation)) return !best_feasible || f < context.best_f;
  return !best_feasible && violation < context.best_violation;
}

// Options::gradient_tolerance at the best point: the plain gradient test when nothing binds,
// otherwise on the Lagrangian gradient with least-squares multipliers (kkt_test_passes).
bool best_passes_gradient_test(const Context& context) {
  if (!context.have_best || !context.best_has_gradient) return false;
  KktPoint point;
  point.x = &context.best_x;
  point.gradient = &context.best_g;
  point.m = context.m;
  point.c = context.best_c.data();
  point.jacobian = context.best_jacobian.data();
  point.lower = context.lower;
  point.upper = context.upper;
  return kkt_test_passes(point, *context.options);
}

// Copies the constraint cache (just filled at the best point) into the best point.
void keep_best_constraints(Context& context) {
  if (context.m == 0) return;
  context.best_c = context.c;
  if (context.best_has_gradient) context.best_jacobian = context.jacobian;
}

void note_improvement(Context& context, const double* x, double f, const double* gradient,
                      double violation) {
  const Eigen::Map<const Eigen::VectorXd> point(x, context.n);
  // NLopt does not report its step length; the displacement between recorded points stands in.
  const double moved = context.have_best ? (point - context.best_x).lpNorm<Eigen::Infinity>() : 0.0;
  const bool first = !context.have_best;
  context.have_best = true;
  context.best_f = f;
  context.best_violation = violation;
  context.best_x = point;
  context.best_has_gradient = gradient != nullptr;
  if (gradient != nullptr) context.best_g = Eigen::Map<const Eigen::VectorXd>(gradient, context.n);
  keep_best_constraints(context);

  if (!first) {
    ++context.iterations;
    if (context.history != nullptr) {
      const double g_norm = context.best_has_gradient ? context.best_g.lpNorm<Eigen::Infinity>()
                                                      : std::numeric_limits<double>::quiet_NaN();
      context.history->push_back(
          IterationRecord{context.iterations, f, g_norm, moved, context.evaluations});
    }
  }
  if (best_passes_gradient_test(context)) {
    request_stop(context, StopReason::gradient_test);
  } else if (context.iterations >= context.options->max_iterations) {
    request_stop(context, StopReason::iteration_limit);
  }
}

// SLSQP's line search evaluates trial points without the gradient and asks for it afterwards at
// the accepted one: that gradient completes the best point (and its history record).
void complete_best_gradient(Context& context, const double* gradient) {
  context.best_g = Eigen::Map<const Eigen::VectorXd>(gradient, context.n);
  context.best_has_gradient = true;
  keep_best_constraints(context);
  if (context.history != nullptr && !context.history->empty() &&
      context.history->back().iteration == context.iterations) {
    context.history->back().gradient_norm = context.best_g.lpNorm<Eigen::Infinity>();
  }
  if (best_passes_gradient_test(context)) request_stop(context, StopReason::gradient_test);
}

// Luksan's code reads the force-stop flag only between iterations, so after a stop request the
// current line search keeps asking for points. Those are answered without touching the problem:
// a value below the best with a zero gradient satisfies both of its line-search conditions at
// once and ends the iteration, where the flag is seen. The fake values never reach the Summary,
// which reports the best point we recorded ourselves.
double answer_after_stop(const Context& context, unsigned n, double* gradient) {
  if (gradient != nullptr) {
    Eigen::Map<Eigen::VectorXd>(gradient, static_cast<Eigen::Index>(n)).setZero();
  }
  if (!context.have_best) return HUGE_VAL;
  return context.best_f - std::max(1.0, std::abs(context.best_f));
}

// Fills the constraint cache at x; false when the problem refused or returned non-finite values.
bool evaluate_constraints(Context& context, const double* x, bool want_jacobian) {
  context.constraints_cached = false;
  double* jacobian = want_jacobian ? context.jacobian.data() : nullptr;
  if (!context.problem->evaluate_constraints(x, context.c.data(), jacobian) ||
      !context.c.allFinite() || (want_jacobian && !context.jacobian.allFinite())) {
    return false;
  }
  context.constraint_x = Eigen::Map<const Eigen::VectorXd>(x, context.n);
  context.constraints_cached = true;
  context.jacobian_cached = want_jacobian;
  return true;
}

void record_exception(Context& context, const char* what) {
  std::snprintf(context.error, sizeof(context.error), "%s", what);
}

double objective(unsigned n, const double* x, double* gradient, void* data) noexcept {
  Context& context = *static_cast<Context*>(data);
  if (context.stop != StopReason::none) return answer_after_stop(context, n, gradient);
  if (context.evaluations >= context.options->max_evaluations) {
    request_stop(context, StopReason::evaluation_limit);
    return answer_after_stop(context, n, gradient);
  }
  try {
    ++context.evaluations;
    context.last_x = Eigen::Map<const Eigen::VectorXd>(x, context.n);
    double f = std::numeric_limits<double>::infinity();
    const bool evaluated = context.problem->evaluate(x, &f, gradient);
    bool finite = evaluated && std::isfinite(f);
    if (finite && gradient != nullptr) {
      finite =
          Eigen::Map<const Eigen::VectorXd>(gradient, static_cast<Eigen::Index>(n)).allFinite();
    }
    const bool first = context.evaluations == 1;
    if (first) {
      context.initial_cost = evaluated ? f : std::numeric_limits<double>::quiet_NaN();
      context.initial_failure = evaluated ? "non-finite cost or gradient at the initial point"
                                          : "evaluate failed at the initial point";
    }
    double violation = 0.0;
    if (finite && context.m > 0) {
      finite = evaluate_constraints(context, x, gradient != nullptr);
      if (finite) {
        violation = std::max(0.0, context.c.maxCoeff());
      } else if (first) {
        context.initial_failure =
            "constraint evaluation failed or was not finite at the initial point";
      }
    }
    if (!finite) {
      if (first) request_stop(context, StopReason::initial_point);
      // +inf (with a zero gradient, so NLopt reads no garbage) makes the line search reject the
      // trial and shorten the step, the same contract as the in-tree backend.
      if (gradient != nullptr) {
        Eigen::Map<Eigen::VectorXd>(gradient, static_cast<Eigen::Index>(n)).setZero();
      }
      return HUGE_VAL;
    }
    if (improves(context, f, violation)) {
      note_improvement(context, x, f, gradient, violation);
    } else if (gradient != nullptr && !context.best_has_gradient && same_point(context.best_x, x)) {
      complete_best_gradient(context, gradient);
    }
    return f;
  } catch (const std::exception& error) {
    record_exception(context, error.what());
  } catch (...) {
    record_exception(context, "unknown exception");
  }
  request_stop(context, StopReason::exception);
  return answer_after_stop(context, n, gradient);
}

// NLopt's inequality mconstraint: result[i] = c_i(x) <= 0, grad row-major m x n.
void constraints(unsigned m, double* result, unsigned n, const double* x, double* grad,
                 void* data) noexcept {
  Context& context = *static_cast<Context*>(data);
  const auto rows = static_cast<Eigen::Index>(m);
  const auto entries = static_cast<Eigen::Index>(m) * static_cast<Eigen::Index>(n);
  if (context.stop == StopReason::none) {
    try {
      // NLopt asks right after the objective at the same point; anything else is evaluated here.
      const bool cached = context.constraints_cached && same_point(context.constraint_x, x) &&
                          (grad == nullptr || context.jacobian_cached);
      if (cached || evaluate_constraints(context, x, grad != nullptr)) {
        Eigen::Map<Eigen::VectorXd>(result, rows) = context.c;
        if (grad != nullptr) Eigen::Map<Eigen::VectorXd>(grad, entries) = context.jacobian;
        return;
      }
      request_stop(context, StopReason::constraints);
    } catch (const std::exception& error) {
      record_exception(context, error.what());
      request_stop(context, StopReason::exception);
    } catch (...) {
      record_exception(context, "unknown exception");
      request_stop(context, StopReason::exception);
    }
  }
  // NLopt sees the stop flag before it uses these.
  Eigen::Map<Eigen::VectorXd>(result, rows).setZero();
  if (grad != nullptr) Eigen::Map<Eigen::VectorXd>(grad, entries).setZero();
}

std::string nlopt_error(nlopt_opt opt, const char* what) {
  std::string message = "NLopt: ";
  message += what;
  const char* detail = opt != nullptr ? nlopt_get_errmsg(opt) : nullptr;
  if (detail != nullptr && detail[0] != '\0') {
    message += " (";
    message += detail;
    message += ')';
  }
  return message;
}

// Our own forced stops onto Termination; false when the objective did not stop the solve.
bool set_forced_termination(const Context& context, Summary& summary) {
  switch (context.stop) {
    case StopReason::exception:
      summary.termination = Termination::failed;
      summary.message = std::string("exception from the problem: ") + context.error;
      return true;
    case StopReason::initial_point:
      summary.termination = Termination::failed;
      summary.message = context.initial_failure;
      return true;
    case StopReason::constraints:
      summary.termination = Termination::failed;
      summary.message = "constraint evaluation failed at a point the objective accepted";
      return true;
    case StopReason::gradient_test:
      summary.termination = Termination::converged;
      summary.message = context.iterations == 0 ? "gradient tolerance reached at the initial point"
                                                : "gradient tolerance reached";
      if (context.m > 0 || context.lower != nullptr) {
        summary.message += " (Lagrangian gradient, least-squares multipliers)";
      }
      return true;
    case StopReason::iteration_limit:
      summary.termination = Termination::max_iterations;
      summary.message = "iteration limit reached";
      return true;
    case StopReason::evaluation_limit:
      summary.termination = Termination::max_iterations;
      summary.message = "evaluation limit reached";
      return true;
    case StopReason::none:
      break;
  }
  return false;
}

// Maps what NLopt (and our own forced stops) reported onto Termination, honestly: a code is
// only read as convergence when a convergence test actually passed.
void set_termination(const Context& context, nlopt_result result, nlopt_opt opt, Summary& summary) {
  if (set_forced_termination(context, summary)) return;
  switch (result) {
    case NLOPT_SUCCESS:
      // Luksan reports plain success for its own absolute gradient test (1e-8) or when it deems
      // the point "probably acceptable"; say so when our own gradient test did not pass there.
      summary.termination = Termination::converged;
      if (context.m == 0 && context.have_best && context.best_has_gradient) {
        char buffer[160];
        std::snprintf(buffer, sizeof(buffer),
                      "NLopt reported success by its own criteria (||g||_inf %.2e, "
                      "gradient_tolerance %.2e not reached)",
                      context.best_g.lpNorm<Eigen::Infinity>(),
                      context.options->gradient_tolerance);
        summary.message = buffer;
      } else {
        summary.message = "NLopt reported success by its own criteria";
      }
      return;
    case NLOPT_STOPVAL_REACHED:
      summary.termination = Termination::converged;
      summary.message = "NLopt: stopval reached";
      return;
    case NLOPT_FTOL_REACHED:
    case NLOPT_XTOL_REACHED:
      // SLSQP's line search accepts its step after ten reductions whether or not the merit
      // function went down, and NLopt then compares that step with the previous one. A small
      // change means convergence only if the step it measured ended at the best point.
      if (context.have_best && (same_point(context.best_x, context.last_x.data()) ||
                                best_passes_gradient_test(context))) {
        summary.termination = Termination::converged;
        summary.message = result == NLOPT_FTOL_REACHED
                              ? "relative cost change below tolerance (NLopt ftol_rel)"
                              : "step below NLopt's x tolerance";
      } else {
        summary.termination = Termination::failed;
        summary.message = result == NLOPT_FTOL_REACHED
                              ? "NLopt: ftol_rel reached on a step that did not improve the best "
                                "point (its line search gave up)"
                              : "NLopt: x tolerance reached on a step that did not improve the "
                                "best point (its line search gave up)";
      }
      return;
    case NLOPT_MAXEVAL_REACHED:
      summary.termination = Termination::max_iterations;
      summary.message = "evaluation limit reached";
      return;
    case NLOPT_MAXTIME_REACHED:
      summary.termination = Termination::stopped;
      summary.message = "time limit reached";
      return;
    case NLOPT_ROUNDOFF_LIMITED:
      if (best_passes_gradient_test(context)) {
        summary.termination = Termination::converged;
        summary.message = "roundoff limited at a point that passes the gradient test";
      } else {
        summary.termination = Termination::failed;
        summary.message = "NLopt: roundoff limited before a convergence test passed";
      }
      return;
    case NLOPT_INVALID_ARGS:
      summary.termination = Termination::invalid_input;
      summary.message = nlopt_error(opt, "invalid arguments");
      return;
    case NLOPT_OUT_OF_MEMORY:
      summary.termination = Termination::failed;
      summary.message = nlopt_error(opt, "out of memory");
      return;
    case NLOPT_FORCED_STOP:
      summary.termination = Termination::failed;
      summary.message = "NLopt: forced stop without a recorded reason";
      return;
    case NLOPT_FAILURE:
    default:
      summary.termination = Termination::failed;
      summary.message = nlopt_error(opt, "failure (usually its line search)");
      return;
  }
}

// True (with the summary's termination and message set) when an NLopt setting was refused.
bool setting_failed(nlopt_opt opt, nlopt_result result, const char* what, Summary& summary) {
  if (result >= 0) return false;
  summary.termination =
      result == NLOPT_INVALID_ARGS ? Termination::invalid_input : Termination::failed;
  summary.message = nlopt_error(opt, what);
  return true;
}

// The objective's context: the problem, the best point so far (x), the constraint buffers,
// the box and the history.
void init_context(SmoothProblem& problem, const Options& options, const NloptMethod& method,
                  nlopt_opt opt, const Eigen::VectorXd& x, const Eigen::VectorXd* lower,
                  const Eigen::VectorXd* upper, Summary& summary, Context* context_out) {
  Context& context = *context_out;
  const int n = problem.dimension();
  context.problem = &problem;
  context.options = &options;
  context.opt = opt;
  context.n = n;
  context.m = method.enforce_constraints ? problem.constraint_count() : 0;
  context.best_x = x;
  context.best_g.resize(n);
  context.last_x.resize(n);
  if (context.m > 0) {
    context.constraint_x.resize(n);
    context.c.resize(context.m);
    context.jacobian.resize(static_cast<Eigen::Index>(context.m) * n);
    context.best_c.resize(context.m);
    context.best_jacobian.resize(context.jacobian.size());
  }
  context.lower = lower;
  context.upper = upper;
  if (options.record_history) {
    summary.history.reserve(history_capacity(options));
    context.history = &summary.history;
  }
}

// The objective, tolerances, limits, memory and constraints handed to NLopt; false when NLopt
// refused one (the summary says which).
bool configure(nlopt_opt opt, Context& context, const Options& options, const NloptMethod& method,
               Summary& summary) {
  if (setting_failed(opt, nlopt_set_min_objective(opt, &objective, &context), "objective", summary) ||
      setting_failed(opt, nlopt_set_ftol_rel(opt, options.relative_cost_tolerance),
                     "ftol_rel (relative_cost_tolerance)", summary) ||
      setting_failed(opt, nlopt_set_maxeval(opt, options.max_evaluations),
                     "maxeval (max_evaluations)", summary)) {
    return false;
  }
  if (method.limited_memory &&
      setting_failed(opt, nlopt_set_vector_storage(opt, static_cast<unsigned>(options.memory)),
                     "vector_storage (memory)", summary)) {
    return false;
  }
  if (options.time_limit_s > 0.0 &&
      setting_failed(opt, nlopt_set_maxtime(opt, options.time_limit_s), "maxtime (time_limit_s)",
                     summary)) {
    return false;
  }
  if (context.m > 0) {
    const std::vector<double> tolerances(static_cast<std::size_t>(context.m),
                                         options.constraint_tolerance);
    if (setting_failed(opt,
                       nlopt_add_inequality_mconstraint(opt, static_cast<unsigned>(context.m),
                                                        &constraints, &context, tolerances.data()),
                       "inequality constraints", summary)) {
      return false;
    }
  }
  return true;
}

void run(SmoothProblem& problem, const Options& options, Eigen::VectorXd& x,
         const NloptMethod& method, Summary& summary) {
  const int n = problem.dimension();
  const OptHandle opt(nlopt_create(method.algorithm, static_cast<unsigned>(n)));
  if (!opt) {
    summary.termination = Termination::failed;
    summary.message =
        std::string("NLopt: could not create an ") + method.algorithm_name + " optimizer";
    return;
  }

  Eigen::VectorXd lower;
  Eigen::VectorXd upper;
  problem.bounds(&lower, &upper);
  std::string why;
  bool bounded = false;
  if (!bounds_are_valid(lower, upper, n, &why, &bounded)) {
    summary.termination = Termination::invalid_input;
    summary.message = std::move(why);
    return;
  }

  if (bounded) {
    if (setting_failed(opt.get(), nlopt_set_lower_bounds(opt.get(), lower.data()), "lower bounds",
                       summary) ||
        setting_failed(opt.get(), nlopt_set_upper_bounds(opt.get(), upper.data()), "upper bounds",
                       summary)) {
      return;
    }
    // NLopt refuses a start outside the box; the projection is the nearest feasible start.
    x = x.cwiseMax(lower).cwiseMin(upper);
  }

  Context context;
  init_context(problem, options, method, opt.get(), x, bounded ? &lower : nullptr,
               bounded ? &upper : nullptr, summary, &context);
  if (!configure(opt.get(), context, options, method, summary)) return;

  double reported_cost = 0.0;
  const nlopt_result result = nlopt_optimize(opt.get(), x.data(), &reported_cost);

  // NLopt's x is its last accepted iterate; the best point seen is at least as good.
  x = context.best_x;
  summary.iterations = context.iterations;
  summary.evaluations = context.evaluations;
  summary.initial_cost = context.initial_cost;
  if (context.have_best) {
    summary.final_cost = context.best_f;
    if (context.best_has_gradient) {
      summary.gradient_norm = context.best_g.lpNorm<Eigen::Infinity>();
    }
  }
  set_termination(context, result, opt.get(), summary);
  const bool solve_outcome = summary.termination != Termination::invalid_input &&
                             context.stop != StopReason::exception &&
                             context.stop != StopReason::initial_point;
  if (context.m > 0 && context.have_best && solve_outcome) {
    judge_feasibility(context.best_violation, options.constraint_tolerance, summary);
  }
}

}  // namespace

Summary nlopt_solve(SmoothProblem& problem, const Options& options, Eigen::VectorXd& x,
                    const NloptMethod& method) {
  return guarded_solve(method.backend, "NLopt", [&](Summary& summary, Clock::time_point) {
    run(problem, options, x, method, summary);
  });
}

}  // namespace stoft::solvers::detail
