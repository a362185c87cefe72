#include "stoft/reports/solver_comparison.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <map>

#include <nlohmann/json.hpp>

#include "stoft/reports/bench.h"
#include "stoft/reports/command_config.h"
#include "stoft/solvers/registry.h"

namespace stoft::reports {
namespace {

using nlohmann::json;

// The length unit of the constrained formulation's normalized constraints (swing_problem.h).
constexpr double kLengthUnit = 0.01;

solvers::Options reference_options(const ReferenceSettings& s, double gradient_tolerance) {
  solvers::Options o;
  o.backend = s.solver;
  o.gradient_tolerance = gradient_tolerance;
  o.constraint_tolerance = s.constraint_tolerance;
  o.relative_cost_tolerance = s.relative_cost_tolerance;
  o.max_iterations = s.max_iterations;
  o.max_evaluations = s.max_evaluations;
  return o;
}

json settings_to_json(const ReferenceSettings& s) {
  return json{{"solver", s.solver},
              {"gradient_tolerances", s.gradient_tolerances},
              {"constraint_tolerance", s.constraint_tolerance},
              {"relative_cost_tolerance", s.relative_cost_tolerance},
              {"max_iterations", s.max_iterations},
              {"max_evaluations", s.max_evaluations}};
}

json entry_to_json(const ReferenceEntry& e) {
  return json{{"id", e.id},
              {"fingerprint", e.fingerprint},
              {"status", e.status},
              {"converged", e.converged},
              {"termination", e.termination},
              {"gradient_tolerance", e.gradient_tolerance},
              {"objective", e.objective},
              {"cost", e.cost},
              {"impact_time", e.impact_time},
              {"swing_time", e.swing_time},
              {"durations", e.durations},
              {"extra_waypoints", e.extra_waypoints},
              {"iterations", e.iterations},
              {"evaluations", e.evaluations},
              {"max_constraint_violation", e.max_constraint_violation},
              {"reason", e.reason}};
}

// Typed access to one entry's keys; the first failure names the key.
class EntryReader {
 public:
  EntryReader(const json& entry, std::string* why) : entry_(entry), why_(why) {}
  bool text(const char* key, std::string* out) {
    return get(key, &json::is_string, "expected a string", out);
  }
  bool number(const char* key, double* out) {
    return get(key, &json::is_number, "expected a number", out);
  }
  bool integer(const char* key, int* out) {
    return get(key, &json::is_number_integer, "expected an integer", out);
  }
  bool boolean(const char* key, bool* out) {
    return get(key, &json::is_boolean, "expected true or false", out);
  }
  bool numbers(const char* key, std::vector<double>* out) {
    if (!get(key, &json::is_array, "expected a list of numbers", static_cast<json*>(nullptr))) {
      return false;
    }
    out->clear();
    for (const json& x : entry_[key]) {
      if (!x.is_number()) return fail(key, "expected a list of numbers");
      out->push_back(x.get<double>());
    }
    return true;
  }

 private:
  // `out` may be null: the type check alone.
  template <typename T>
  bool get(const char* key, bool (json::*is_type)() const noexcept, const char* expected, T* out) {
    if (!entry_.contains(key)) return fail(key, "missing");
    const json& value = entry_[key];
    if (!(value.*is_type)()) return fail(key, expected);
    if (out != nullptr) *out = value.template get<T>();
    return true;
  }
  bool fail(const char* key, const char* what) {
    *why_ = std::string(key) + ": " + what;
    return false;
  }
  const json& entry_;
  std::string* why_;
};

bool entry_from_json(const json& j, ReferenceEntry* e, std::string* why) {
  if (!j.is_object()) {
    *why = "expected an object";
    return false;
  }
  EntryReader r(j, why);
  return r.text("id", &e->id) && r.text("fingerprint", &e->fingerprint) &&
         r.text("status", &e->status) && r.boolean("converged", &e->converged) &&
         r.text("termination", &e->termination) &&
         r.number("gradient_tolerance", &e->gradient_tolerance) &&
         r.number("objective", &e->objective) && r.number("cost", &e->cost) &&
         r.number("impact_time", &e->impact_time) && r.number("swing_time", &e->swing_time) &&
         r.numbers("durations", &e->durations) &&
         r.integer("extra_waypoints", &e->extra_waypoints) &&
         r.integer("iterations", &e->iterations) && r.integer("evaluations", &e->evaluations) &&
         r.number("max_constraint_violation", &e->max_constraint_violation) &&
         r.text("reason", &e->reason);
}

ReferenceState match_reference(const NamedProblem& problem,
                               const std::map<std::string, const ReferenceEntry*>& by_id,
                               const ReferenceEntry** entry) {
  const auto found = by_id.find(problem.id);
  if (found == by_id.end()) return ReferenceState::missing;
  *entry = found->second;
  if (found->second->fingerprint != problem_fingerprint(problem.spec)) {
    return ReferenceState::mismatch;
  }
  return found->second->converged ? ReferenceState::converged : ReferenceState::not_converged;
}

}  // namespace

bool ReferenceSettings::validate(std::string* why) const {
  const solvers::Backend* backend = solvers::find_backend(solver);
  if (backend == nullptr) {
    *why = "solver: unknown solver '" + solver + "'";
    return false;
  }
  if (!backend->handles_constraints()) {
    std::string constrained;
    for (const solvers::Backend* b : solvers::backends()) {
      if (b->handles_constraints()) {
        constrained += (constrained.empty() ? "" : ", ") + std::string(b->name());
      }
    }
    *why = "solver: '" + solver +
           "' does not handle constraints; the reference is the hard-constrained optimum (" +
           (constrained.empty() ? std::string("no such backend is registered")
                                : "choose from: " + constrained) +
           ")";
    return false;
  }
  if (gradient_tolerances.empty()) {
    *why = "gradient_tolerances: give at least one";
    return false;
  }
  for (double tolerance : gradient_tolerances) {
    if (!reference_options(*this, tolerance).validate(why)) return false;
  }
  return true;
}

std::string problem_fingerprint(const planners::SwingSpec& spec) {
  std::uint64_t hash = 14695981039346656037ull;
  for (unsigned char c : problem_to_json(spec).dump()) {
    hash = (hash ^ c) * 1099511628211ull;
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

ReferenceEntry solve_reference(const NamedProblem& problem, const ReferenceSettings& settings) {
  ReferenceEntry e;
  e.id = problem.id;
  e.fingerprint = problem_fingerprint(problem.spec);
  planners::SwingPlan plan;
  for (double tolerance : settings.gradient_tolerances) {
    plan = planners::plan_swing(problem.spec, reference_options(settings, tolerance));
    e.gradient_tolerance = tolerance;
    e.iterations += plan.summary.iterations;
    e.evaluations += plan.summary.evaluations;
    if (plan.status == planners::PlanStatus::converged) break;
  }
  e.status = std::string(planners::to_string(plan.status));
  e.converged = plan.status == planners::PlanStatus::converged;
  e.termination = std::string(solvers::to_string(plan.summary.termination));
  e.objective = plan.objective;
  e.cost = plan.cost;
  e.impact_time = plan.impact_time;
  e.swing_time = plan.swing_time;
  e.durations = plan.durations;
  e.extra_waypoints = plan.extra_waypoints;
  e.max_constraint_violation = plan.summary.max_constraint_violation;
  e.reason = plan.reason;
  return e;
}

std::string reference_set_text(const std::string& problems_file, const ReferenceSettings& settings,
                               const std::vector<ReferenceEntry>& entries) {
  const auto converged = std::count_if(entries.begin(), entries.end(),
                                       [](const ReferenceEntry& e) { return e.converged; });
  const auto replace = json::error_handler_t::replace;
  std::string text = "{\n";
  text += "  \"generator\": \"stoft dataset reference\",\n";
  text += "  \"problems_file\": " + json(problems_file).dump(-1, ' ', false, replace) + ",\n";
  text += "  \"settings\": " + settings_to_json(settings).dump() + ",\n";
  // The effective tree that reruns it with --config (reports/config_record.h).
  const auto tree = reference_schema().to_tree(ReferenceConfig{problems_file, settings});
  text += "  \"config\": " + tree.dump(-1, ' ', false, replace) + ",\n";
  text += "  \"count\": " + std::to_string(entries.size()) + ",\n";
  text += "  \"converged\": " + std::to_string(converged) + ",\n";
  text += "  \"references\": [\n";
  for (std::size_t i = 0; i < entries.size(); ++i) {
    text += "    " + entry_to_json(entries[i]).dump(-1, ' ', false, replace) +
            (i + 1 < entries.size() ? ",\n" : "\n");
  }
  text += "  ]\n}\n";
  return text;
}

bool load_reference_set(const std::string& path, ReferenceSet* set, std::string* why) {
  json document;
  if (!read_document(path, &document, why)) return false;
  if (!document.is_object() || !document.contains("references") ||
      !document["references"].is_array()) {
    *why = "'" + path + "': references: expected a list of reference entries";
    return false;
  }
  ReferenceSet out;
  if (document.contains("problems_file") && document["problems_file"].is_string()) {
    out.problems_file = document["problems_file"].get<std::string>();
  }
  if (document.contains("settings")) out.settings = document["settings"].dump();
  const json& list = document["references"];
  for (std::size_t i = 0; i < list.size(); ++i) {
    ReferenceEntry e;
    std::string detail;
    if (!entry_from_json(list[i], &e, &detail)) {
      *why = "'" + path + "': references[" + std::to_string(i) + "]: " + detail;
      return false;
    }
    out.entries.push_back(std::move(e));
  }
  *set = std::move(out);
  return true;
}

LimitViolation worst_violation(const planners::SwingSpec& spec, const planners::PlanCheck& c) {
  const planners::Limits& l = spec.limits;
  const std::pair<const char*, double> violations[] = {
      {"v_max", c.max_speed / l.v_max - 1.0},
      {"a_max", c.max_accel / l.a_max - 1.0},
      {"t_max", c.max_duration / l.t_max - 1.0},
      {"clearance", -c.min_clearance / kLengthUnit},
      {"workspace", (c.max_hip_distance - spec.workspace_radius) / kLengthUnit},
      {"floor", -c.min_floor_margin / kLengthUnit},
  };
  LimitViolation worst;
  for (const auto& [limit, value] : violations) {
    if (value > worst.value) worst = {value, limit};
  }
  return worst;
}

std::string_view to_string(ReferenceState state) {
  switch (state) {
    case ReferenceState::converged: return "converged";
    case ReferenceState::not_converged: return "not converged";
    case ReferenceState::missing: return "missing";
    case ReferenceState::mismatch: return "mismatch";
  }
  return "missing";
}

Comparison run_comparison(const std::vector<NamedProblem>& problems,
                          const std::vector<std::string>& solvers,
                          const std::vector<ReferenceEntry>& references, int repeats,
                          const std::function<void(int, int)>& progress) {
  Comparison c;
  c.solvers = solvers;
  c.repeats = repeats;
  c.rows.resize(problems.size() * solvers.size());
  std::map<std::string, const ReferenceEntry*> by_id;
  for (const ReferenceEntry& e : references) by_id.emplace(e.id, &e);

  for (std::size_t p = 0; p < problems.size(); ++p) {
    c.problem_ids.push_back(problems[p].id);
    const ReferenceEntry* entry = nullptr;
    const ReferenceState state = match_reference(problems[p], by_id, &entry);
    for (std::size_t s = 0; s < solvers.size(); ++s) {
      ComparisonRow& r = c.rows[p * solvers.size() + s];
      r.problem_id = problems[p].id;
      r.solver = solvers[s];
      r.reference = state;
      if (state == ReferenceState::converged) r.reference_objective = entry->objective;
      r.times_us.reserve(static_cast<std::size_t>(repeats));
    }
  }

  auto on_plan = [&](const TimedPlan& t) {
    ComparisonRow& r = c.rows[t.problem * solvers.size() + t.solver];
    r.times_us.push_back(t.wall_us);
    if (t.repeat != 0) return;
    const planners::SwingPlan& plan = *t.plan;
    r.formulation = plan.formulation;
    r.status = plan.status;
    r.ok = plan.ok();
    r.termination = std::string(solvers::to_string(plan.summary.termination));
    r.iterations = plan.summary.iterations;
    r.evaluations = plan.summary.evaluations;
    r.extra_waypoints = plan.extra_waypoints;
    r.objective = plan.objective;
    r.cost = plan.cost;
    r.check = plan.check;
    r.violation = worst_violation(problems[t.problem].spec, plan.check);
    if (r.reference == ReferenceState::converged && r.reference_objective > 0.0) {
      r.cost_gap = r.objective / r.reference_objective - 1.0;
    }
  };
  run_interleaved_plans(problems, solvers, repeats, on_plan, progress);
  for (ComparisonRow& r : c.rows) r.solve_time_us = percentile(r.times_us, 50);
  return c;
}

std::vector<SolverSummary> summarize(const Comparison& c) {
  std::vector<SolverSummary> out;
  const std::size_t problems = c.problem_ids.size();
  for (std::size_t s = 0; s < c.solvers.size(); ++s) {
    SolverSummary m;
    m.solver = c.solvers[s];
    m.problems = static_cast<int>(problems);
    std::vector<double> times, iterations, evaluations, gaps;
    for (std::size_t p = 0; p < problems; ++p) {
      const ComparisonRow& r = c.row(p, s);
      if (p == 0) m.formulation = std::string(planners::to_string(r.formulation));
      times.insert(times.end(), r.times_us.begin(), r.times_us.end());
      iterations.push_back(r.iterations);
      evaluations.push_back(r.evaluations);
      m.successes += r.ok ? 1 : 0;
      if (r.reference == ReferenceState::converged) {
        ++m.with_reference;
        if (r.ok) {
          gaps.push_back(r.cost_gap);
          if (r.cost_gap <= kGapTarget) ++m.within_target;
          if (m.worst_gap_problem.empty() || r.cost_gap > m.worst_gap) {
            m.worst_gap = r.cost_gap;
            m.worst_gap_problem = r.problem_id;
          }
        }
      }
      if (r.violation.value > m.worst_violation.value) {
        m.worst_violation = r.violation;
        m.worst_violation_problem = r.problem_id;
      }
    }
    m.success_rate = problems > 0 ? double(m.successes) / double(problems) : 0.0;
    m.median_us = percentile(times, 50);
    m.p90_us = percentile(times, 90);
    m.p99_us = percentile(times, 99);
    m.median_iterations = percentile(iterations, 50);
    m.median_evaluations = percentile(evaluations, 50);
    m.gaps = static_cast<int>(gaps.size());
    if (!gaps.empty()) m.median_gap = percentile(gaps, 50);
    if (m.with_reference > 0) m.within_share = double(m.within_target) / m.with_reference;
    out.push_back(std::move(m));
  }
  const auto lbfgs = std::find_if(out.begin(), out.end(),
                                  [](const SolverSummary& m) { return m.solver == "lbfgs"; });
  if (lbfgs != out.end() && lbfgs->median_us > 0.0) {
    const double reference_us = lbfgs->median_us;
    for (SolverSummary& m : out) m.ratio_to_lbfgs = m.median_us / reference_us;
  }
  return out;
}

}  // namespace stoft::reports
