#include "stoft/solvers/registry.h"

#include <cmath>
#include <cstdio>
#include <exception>

#include "backends.h"

namespace stoft::solvers {

const std::vector<const Backend*>& backends() {
  // The in-tree L-BFGS comes first: it is the default and the reference the others are
  // compared against.
  static const std::vector<const Backend*> all{
      &detail::lbfgs_backend(), &detail::nlopt_backend(),      &detail::nlopt_slsqp_backend(),
      &detail::ipopt_backend(), &detail::ipopt_hard_backend(), &detail::ceres_backend()};
  return all;
}

std::vector<std::string> backend_names() {
  std::vector<std::string> names;
  names.reserve(backends().size());
  for (const Backend* backend : backends()) names.emplace_back(backend->name());
  return names;
}

const Backend* find_backend(std::string_view name) {
  for (const Backend* backend : backends()) {
    if (backend->name() == name) return backend;
  }
  return nullptr;
}

namespace {

Summary refused(std::string backend, std::string message) {
  Summary summary;
  summary.termination = Termination::invalid_input;
  summary.backend = std::move(backend);
  summary.message = std::move(message);
  return summary;
}

}  // namespace

Summary minimize(SmoothProblem& problem, const Options& options, Eigen::VectorXd& x) {
  return minimize(problem, options, x, nullptr);
}

Summary minimize(SmoothProblem& problem, const Options& options, Eigen::VectorXd& x,
                 CurvatureMemory* memory) {
  // Everything below may allocate only for the error message: the happy path goes straight to
  // the backend, which owns its own preallocation.
  try {
    std::string why;
    if (!options.validate(&why)) return refused(options.backend, std::move(why));

    const Backend* backend = find_backend(options.backend);
    if (backend == nullptr) {
      std::string message = "backend: unknown solver '" + options.backend + "' (valid: ";
      const char* separator = "";
      for (const Backend* known : backends()) {
        message += separator;
        message += known->name();
        separator = ", ";
      }
      message += ')';
      return refused(options.backend, std::move(message));
    }

    char buffer[160];
    const int n = problem.dimension();
    if (n < 1) {
      std::snprintf(buffer, sizeof(buffer), "problem: dimension must be >= 1 (got %d)", n);
      return refused(options.backend, buffer);
    }
    if (x.size() != n) {
      std::snprintf(buffer, sizeof(buffer), "x: size %td does not match problem dimension %d",
                    static_cast<std::ptrdiff_t>(x.size()), n);
      return refused(options.backend, buffer);
    }
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(x[i])) {
        std::snprintf(buffer, sizeof(buffer), "x: entry %d is not finite (got %g)", i, x[i]);
        return refused(options.backend, buffer);
      }
    }

    Summary summary = memory != nullptr ? backend->solve_with_memory(problem, options, x, memory)
                                        : backend->solve(problem, options, x);
    const int m = problem.constraint_count();
    if (m > 0 && !backend->handles_constraints()) {
      std::snprintf(buffer, sizeof(buffer),
                    "; %d constraint%s ignored by this unconstrained backend", m,
                    m == 1 ? "" : "s");
      summary.message += buffer;
    }
    if (options.on_iteration && !backend->calls_iteration_callback()) {
      summary.message += "; the iteration callback is ignored by this backend";
    }
    if (!backend->honours_bounds()) {
      Eigen::VectorXd lower;
      Eigen::VectorXd upper;
      problem.bounds(&lower, &upper);
      const auto finite =
          static_cast<long>(lower.array().isFinite().count() + upper.array().isFinite().count());
      if (finite > 0) {
        std::snprintf(buffer, sizeof(buffer), "; %ld finite bound%s ignored by this backend",
                      finite, finite == 1 ? "" : "s");
        summary.message += buffer;
      }
    }
    return summary;
  } catch (const std::exception& error) {
    // A throwing problem (or an allocation failure at solve start) must not unwind into a caller
    // that was promised a Summary.
    Summary summary;
    summary.termination = Termination::failed;
    summary.backend = options.backend;
    summary.message = std::string("exception during solve: ") + error.what();
    return summary;
  } catch (...) {
    Summary summary;
    summary.termination = Termination::failed;
    summary.backend = options.backend;
    summary.message = "unknown exception during solve";
    return summary;
  }
}

}  // namespace stoft::solvers
