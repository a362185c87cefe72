#include "stoft/solvers/options.h"

#include <cmath>
#include <cstdio>

namespace stoft::solvers {

namespace {

// Writes "field: requirement (got value)" into *why; returns false so callers can `return`.
bool refuse(std::string* why, const char* field, const char* requirement, double got) {
  if (why != nullptr) {
    char buffer[160];
    std::snprintf(buffer, sizeof(buffer), "%s: %s (got %g)", field, requirement, got);
    *why = buffer;
  }
  return false;
}

bool at_least(std::string* why, const char* field, int value, int minimum) {
  if (value >= minimum) return true;
  char requirement[48];
  std::snprintf(requirement, sizeof(requirement), "must be >= %d", minimum);
  return refuse(why, field, requirement, value);
}

// NaN fails every comparison, so a NaN tolerance is refused here rather than silently disabling
// a stopping test.
bool finite_non_negative(std::string* why, const char* field, double value) {
  if (std::isfinite(value) && value >= 0.0) return true;
  return refuse(why, field, "must be a finite number >= 0", value);
}

bool open_unit_interval(std::string* why, const char* field, double value) {
  if (value > 0.0 && value < 1.0) return true;
  return refuse(why, field, "must lie in (0, 1)", value);
}

}  // namespace

std::string_view to_string(Termination t) {
  switch (t) {
    case Termination::converged:
      return "converged";
    case Termination::stopped:
      return "stopped";
    case Termination::max_iterations:
      return "max_iterations";
    case Termination::infeasible:
      return "infeasible";
    case Termination::failed:
      return "failed";
    case Termination::invalid_input:
      return "invalid_input";
  }
  return "unknown";
}

bool Options::validate(std::string* why) const {
  if (backend.empty()) {
    if (why != nullptr) *why = "backend: must name a registered solver (got an empty name)";
    return false;
  }
  if (!at_least(why, "max_iterations", max_iterations, 1)) return false;
  if (!at_least(why, "max_evaluations", max_evaluations, 1)) return false;
  if (!finite_non_negative(why, "gradient_tolerance", gradient_tolerance)) return false;
  if (!finite_non_negative(why, "relative_cost_tolerance", relative_cost_tolerance)) return false;
  if (!at_least(why, "past", past, 1)) return false;
  if (!finite_non_negative(why, "time_limit_s", time_limit_s)) return false;
  if (!at_least(why, "memory", memory, 1)) return false;
  if (!open_unit_interval(why, "armijo", armijo)) return false;
  if (!open_unit_interval(why, "wolfe", wolfe)) return false;
  if (!(armijo < wolfe)) {
    if (why != nullptr) {
      char buffer[160];
      std::snprintf(buffer, sizeof(buffer),
                    "armijo: must be < wolfe for a weak-Wolfe step to exist (got armijo %g, "
                    "wolfe %g)",
                    armijo, wolfe);
      *why = buffer;
    }
    return false;
  }
  if (!at_least(why, "max_line_search", max_line_search, 1)) return false;
  if (!finite_non_negative(why, "constraint_tolerance", constraint_tolerance)) return false;
  return true;
}

bool Summary::usable() const {
  switch (termination) {
    case Termination::converged:
      return true;
    case Termination::stopped:
    case Termination::max_iterations:
      return std::isfinite(final_cost);
    case Termination::infeasible:
    case Termination::failed:
    case Termination::invalid_input:
      return false;
  }
  return false;
}

std::string Summary::brief() const {
  // Microseconds are the natural unit for the small planning problems this layer solves.
  double shown_time = wall_time_s * 1e6;
  const char* unit = "us";
  if (wall_time_s >= 1.0) {
    shown_time = wall_time_s;
    unit = "s";
  } else if (wall_time_s >= 1e-3) {
    shown_time = wall_time_s * 1e3;
    unit = "ms";
  }
  const std::string_view outcome = to_string(termination);
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer),
                "%s: %.*s after %d iteration%s, %d evaluation%s, cost %.3e, %.1f %s",
                backend.empty() ? "?" : backend.c_str(), static_cast<int>(outcome.size()),
                outcome.data(), iterations, iterations == 1 ? "" : "s", evaluations,
                evaluations == 1 ? "" : "s", final_cost, shown_time, unit);
  std::string line = buffer;
  if (max_constraint_violation > 0.0) {
    std::snprintf(buffer, sizeof(buffer), ", max violation %.2e", max_constraint_violation);
    line += buffer;
  }
  if (!message.empty()) {
    line += " (";
    line += message;
    line += ')';
  }
  return line;
}

}  // namespace stoft::solvers
