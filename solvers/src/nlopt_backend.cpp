// NLopt's LD_LBFGS (Luksan's limited-memory variable metric code) through the C API.
//
// Kept as an independent reference for the in-tree L-BFGS: same options, same convergence
// tests where NLopt lets us apply them, different line search and update formula.

#include <nlopt.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "backends.h"

namespace stoft::solvers {
namespace {

using Clock = std::chrono::steady_clock;

struct OptDeleter {
  void operator()(nlopt_opt opt) const { nlopt_destroy(opt); }
};
using OptHandle = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, OptDeleter>;

// Why our objective asked NLopt to stop (nlopt_force_stop); NLopt itself only reports
// NLOPT_FORCED_STOP.
enum class StopReason {
  none,
  gradient_test,     // NLopt has no gradient tolerance; we apply Options::gradient_tolerance
  iteration_limit,   // NLopt has no iteration cap; we apply Options::max_iterations
  evaluation_limit,  // NLopt checks maxeval only between iterations and overshoots it
  initial_point,     // the first evaluation failed or was not finite
  exception,         // the problem threw; C frames must not be unwound through
};

struct Context {
  SmoothProblem* problem = nullptr;
  const Options* options = nullptr;
  nlopt_opt opt = nullptr;
  int n = 0;

  int evaluations = 0;
  // NLopt does not expose its iteration count. An iteration here is an evaluation that improves
  // on the best value so far: each accepted line-search step produces at least one, so this
  // never under-counts and capping it at max_iterations never runs longer than asked.
  int iterations = 0;
  double initial_cost = std::numeric_limits<double>::quiet_NaN();
  bool initial_evaluated = false;

  bool have_best = false;
  double best_f = std::numeric_limits<double>::infinity();
  Eigen::VectorXd best_x;
  Eigen::VectorXd best_g;
  bool best_has_gradient = false;

  StopReason stop = StopReason::none;
  char error[192] = {};
  std::vector<IterationRecord>* history = nullptr;
};

void request_stop(Context& context, StopReason reason) {
  context.stop = reason;
  nlopt_force_stop(context.opt);
}

void note_improvement(Context& context, const double* x, double f, const double* gradient) {
  const Eigen::Map<const Eigen::VectorXd> point(x, context.n);
  // NLopt does not report its step length; the displacement between recorded points stands in.
  const double moved = context.have_best ? (point - context.best_x).lpNorm<Eigen::Infinity>() : 0.0;
  const bool first = !context.have_best;
  context.have_best = true;
  context.best_f = f;
  context.best_x = point;
  context.best_has_gradient = gradient != nullptr;
  if (gradient != nullptr) context.best_g = Eigen::Map<const Eigen::VectorXd>(gradient, context.n);

  if (!first) {
    ++context.iterations;
    if (context.history != nullptr) {
      const double g_norm = context.best_has_gradient ? context.best_g.lpNorm<Eigen::Infinity>()
                                                      : std::numeric_limits<double>::quiet_NaN();
      context.history->push_back(
          IterationRecord{context.iterations, f, g_norm, moved, context.evaluations});
    }
  }
  if (context.best_has_gradient &&
      detail::gradient_test_passes(context.best_x, context.best_g,
                                   context.options->gradient_tolerance)) {
    request_stop(context, StopReason::gradient_test);
  } else if (context.iterations >= context.options->max_iterations) {
    request_stop(context, StopReason::iteration_limit);
  }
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

double objective(unsigned n, const double* x, double* gradient, void* data) noexcept {
  Context& context = *static_cast<Context*>(data);
  if (context.stop != StopReason::none) return answer_after_stop(context, n, gradient);
  if (context.evaluations >= context.options->max_evaluations) {
    request_stop(context, StopReason::evaluation_limit);
    return answer_after_stop(context, n, gradient);
  }
  try {
    ++context.evaluations;
    double f = std::numeric_limits<double>::infinity();
    const bool evaluated = context.problem->evaluate(x, &f, gradient);
    bool finite = evaluated && std::isfinite(f);
    if (finite && gradient != nullptr) {
      finite =
          Eigen::Map<const Eigen::VectorXd>(gradient, static_cast<Eigen::Index>(n)).allFinite();
    }
    if (context.evaluations == 1) {
      context.initial_evaluated = evaluated;
      context.initial_cost = evaluated ? f : std::numeric_limits<double>::quiet_NaN();
    }
    if (!finite) {
      if (context.evaluations == 1) request_stop(context, StopReason::initial_point);
      // +inf (with a zero gradient, so NLopt reads no garbage) makes Luksan's line search reject
      // the trial and shorten the step, the same contract as the in-tree backend.
      if (gradient != nullptr) {
        Eigen::Map<Eigen::VectorXd>(gradient, static_cast<Eigen::Index>(n)).setZero();
      }
      return HUGE_VAL;
    }
    if (f < context.best_f) note_improvement(context, x, f, gradient);
    return f;
  } catch (const std::exception& error) {
    std::snprintf(context.error, sizeof(context.error), "%s", error.what());
  } catch (...) {
    std::snprintf(context.error, sizeof(context.error), "unknown exception");
  }
  request_stop(context, StopReason::exception);
  return answer_after_stop(context, n, gradient);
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

// Maps what NLopt (and our own forced stops) reported onto Termination, honestly: a code is
// only read as convergence when a convergence test actually passed.
void set_termination(const Context& context, nlopt_result result, nlopt_opt opt, Summary& summary) {
  switch (context.stop) {
    case StopReason::exception:
      summary.termination = Termination::failed;
      summary.message = std::string("exception from the problem: ") + context.error;
      return;
    case StopReason::initial_point:
      summary.termination = Termination::failed;
      summary.message = context.initial_evaluated
                            ? "non-finite cost or gradient at the initial point"
                            : "evaluate failed at the initial point";
      return;
    case StopReason::gradient_test:
      summary.termination = Termination::converged;
      summary.message = context.iterations == 0 ? "gradient tolerance reached at the initial point"
                                                : "gradient tolerance reached";
      return;
    case StopReason::iteration_limit:
      summary.termination = Termination::max_iterations;
      summary.message = "iteration limit reached";
      return;
    case StopReason::evaluation_limit:
      summary.termination = Termination::max_iterations;
      summary.message = "evaluation limit reached";
      return;
    case StopReason::none:
      break;
  }
  switch (result) {
    case NLOPT_SUCCESS:
      // Luksan reports plain success for its own absolute gradient test (1e-8) or when it deems
      // the point "probably acceptable"; say so when our own gradient test did not pass there.
      summary.termination = Termination::converged;
      if (context.have_best && context.best_has_gradient) {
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
      summary.termination = Termination::converged;
      summary.message = "relative cost change below tolerance (NLopt ftol_rel)";
      return;
    case NLOPT_XTOL_REACHED:
      summary.termination = Termination::converged;
      summary.message = "step below NLopt's x tolerance";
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
      if (context.have_best && context.best_has_gradient &&
          detail::gradient_test_passes(context.best_x, context.best_g,
                                       context.options->gradient_tolerance)) {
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

class NloptBackend final : public Backend {
 public:
  std::string_view name() const override { return "nlopt"; }
  std::string_view description() const override {
    return "NLopt LD_LBFGS (Luksan); honours simple bounds, ignores inequality constraints";
  }

  Summary solve(SmoothProblem& problem, const Options& options, Eigen::VectorXd& x) const override {
    const Clock::time_point start = Clock::now();
    Summary summary;
    summary.backend = "nlopt";
    summary.initial_cost = summary.final_cost = summary.gradient_norm =
        std::numeric_limits<double>::quiet_NaN();
    try {
      run(problem, options, x, summary);
    } catch (const std::exception& error) {
      // Only our own setup can land here (allocation); the objective never lets anything out.
      summary.termination = Termination::failed;
      summary.message = std::string("exception during NLopt setup: ") + error.what();
    }
    summary.wall_time_s = std::chrono::duration<double>(Clock::now() - start).count();
    return summary;
  }

 private:
  static void run(SmoothProblem& problem, const Options& options, Eigen::VectorXd& x,
                  Summary& summary) {
    const int n = problem.dimension();
    const OptHandle opt(nlopt_create(NLOPT_LD_LBFGS, static_cast<unsigned>(n)));
    if (!opt) {
      summary.termination = Termination::failed;
      summary.message = "NLopt: could not create an LD_LBFGS optimizer";
      return;
    }

    Eigen::VectorXd lower;
    Eigen::VectorXd upper;
    problem.bounds(&lower, &upper);
    if (lower.size() != n || upper.size() != n) {
      summary.termination = Termination::invalid_input;
      summary.message = "bounds: lower and upper must have problem dimension entries";
      return;
    }
    bool bounded = false;
    for (int i = 0; i < n; ++i) {
      if (!(lower[i] <= upper[i])) {
        char buffer[128];
        std::snprintf(buffer, sizeof(buffer), "bounds: entry %d has lower %g > upper %g", i,
                      lower[i], upper[i]);
        summary.termination = Termination::invalid_input;
        summary.message = buffer;
        return;
      }
      bounded = bounded || std::isfinite(lower[i]) || std::isfinite(upper[i]);
    }

    const auto setting_failed = [&](nlopt_result result, const char* what) {
      if (result >= 0) return false;
      summary.termination =
          result == NLOPT_INVALID_ARGS ? Termination::invalid_input : Termination::failed;
      summary.message = nlopt_error(opt.get(), what);
      return true;
    };
    if (bounded) {
      if (setting_failed(nlopt_set_lower_bounds(opt.get(), lower.data()), "lower bounds") ||
          setting_failed(nlopt_set_upper_bounds(opt.get(), upper.data()), "upper bounds")) {
        return;
      }
      // NLopt refuses a start outside the box; the projection is the nearest feasible start.
      x = x.cwiseMax(lower).cwiseMin(upper);
    }

    Context context;
    context.problem = &problem;
    context.options = &options;
    context.opt = opt.get();
    context.n = n;
    context.best_x = x;
    context.best_g.resize(n);
    if (options.record_history) {
      summary.history.reserve(detail::history_capacity(options));
      context.history = &summary.history;
    }

    if (setting_failed(nlopt_set_min_objective(opt.get(), &objective, &context), "objective") ||
        setting_failed(nlopt_set_vector_storage(opt.get(), static_cast<unsigned>(options.memory)),
                       "vector_storage (memory)") ||
        setting_failed(nlopt_set_ftol_rel(opt.get(), options.relative_cost_tolerance),
                       "ftol_rel (relative_cost_tolerance)") ||
        setting_failed(nlopt_set_maxeval(opt.get(), options.max_evaluations),
                       "maxeval (max_evaluations)")) {
      return;
    }
    if (options.time_limit_s > 0.0 &&
        setting_failed(nlopt_set_maxtime(opt.get(), options.time_limit_s),
                       "maxtime (time_limit_s)")) {
      return;
    }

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
  }
};

}  // namespace

namespace detail {
const Backend& nlopt_backend() {
  static const NloptBackend backend;
  return backend;
}
}  // namespace detail

}  // namespace stoft::solvers
