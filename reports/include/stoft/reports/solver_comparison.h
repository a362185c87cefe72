#pragma once
// The solver comparison behind `stoft compare` and the reference optimum behind
// `stoft dataset reference` (the comparison report and the regression tests' reference).
//
// The reference of a problem is its hard-constrained optimum: plan_swing with a constraint
// handling backend (ipopt-hard by default), which solves Formulation::constrained, at the
// tightest gradient tolerance that converges. Every backend's plan is judged against it by the
// objective int |jerk|^2 + rho sum T (SwingPlan::objective), the one number both formulations
// share. The penalty formulation keeps the speed and acceleration limits on a peak bound between
// samples while the constrained one holds them at the samples, so a penalty plan of the same
// waypoint count sits slightly above the reference by construction.

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "stoft/reports/problem_io.h"
#include "stoft/planners/stoft.h"

namespace stoft::reports {

// --- The reference optimum ------------------------------------------------------------------

struct ReferenceSettings {
  // A backend that handles constraints (solvers::Backend::handles_constraints).
  std::string solver = "ipopt-hard";
  // Tried in order until a plan converges, so each problem gets the tightest that converges.
  std::vector<double> gradient_tolerances = {1e-10, 1e-9, 1e-8, 1e-7};
  // The constraints are normalized (fractions of a limit, or centimetres), so this is tight.
  double constraint_tolerance = 1e-9;
  double relative_cost_tolerance = 1e-14;
  int max_iterations = 3000;
  int max_evaluations = 30000;

  // False with a reason naming the field; `solver` must be registered and handle constraints.
  bool validate(std::string* why) const;
};

// The hard-constrained optimum of one problem, as `stoft dataset reference` stores it.
struct ReferenceEntry {
  std::string id;
  std::string fingerprint;  // problem_fingerprint() of the problem solved
  std::string status;       // planners::to_string(PlanStatus) of the returned plan
  std::string termination;  // solvers::to_string(Termination) of its last solve
  bool converged = false;   // status "converged": the solver converged and every limit holds
  double gradient_tolerance = 0.0;  // of the returned solve
  double objective = 0.0;           // int |jerk|^2 + rho sum T
  double cost = 0.0;
  double impact_time = 0.0;
  double swing_time = 0.0;
  std::vector<double> durations;
  int extra_waypoints = 0;
  int iterations = 0;  // over every tolerance tried
  int evaluations = 0;
  double max_constraint_violation = 0.0;
  std::string reason;
};

// 16 hex digits (FNV-1a, 64 bit) of problem_to_json(spec): ties a reference to the exact
// problem it solved, whatever the problem's id.
std::string problem_fingerprint(const planners::SwingSpec& spec);

// `settings` must be valid.
ReferenceEntry solve_reference(const NamedProblem& problem, const ReferenceSettings& settings);

// The file `stoft dataset reference` writes: a header and one entry per line.
std::string reference_set_text(const std::string& problems_file, const ReferenceSettings& settings,
                               const std::vector<ReferenceEntry>& entries);

struct ReferenceSet {
  std::string problems_file;  // as the generator was given it
  std::string settings;       // the generator's ReferenceSettings, as one line of JSON
  std::vector<ReferenceEntry> entries;
};
// Reads that file; refuses a malformed one with the entry and key named in *why.
bool load_reference_set(const std::string& path, ReferenceSet* set, std::string* why);

// --- Limits --------------------------------------------------------------------------------

// The largest violation of a plan's limits, each normalized in its own units: speed,
// acceleration and segment duration as a fraction of the limit (0.01 = 1 % over), the lengths
// (clearance to the other leg, workspace sphere, floor) in centimetres, as the constrained
// formulation normalizes them. 0 and an empty `limit` when every limit holds.
struct LimitViolation {
  double value = 0.0;
  std::string limit;  // "v_max", "a_max", "t_max", "clearance", "workspace", "floor"
};
LimitViolation worst_violation(const planners::SwingSpec& spec, const planners::PlanCheck& check);

// --- The comparison ------------------------------------------------------------------------

// What a problem's reference is worth.
enum class ReferenceState {
  converged,      // the reference plan converged within the limits: cost gaps are measured
  not_converged,  // the reference solve did not converge: no cost gap
  missing,        // no reference entry has the problem's id
  mismatch,       // an entry has the id but was solved for a different problem
};
std::string_view to_string(ReferenceState state);

inline constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();

// One problem planned by one solver. The plan's fields are of the first repeat; plans are
// deterministic, only the times vary.
struct ComparisonRow {
  std::string problem_id;
  std::string solver;
  planners::Formulation formulation = planners::Formulation::penalty;
  planners::PlanStatus status = planners::PlanStatus::failed;
  bool ok = false;  // SwingPlan::ok()
  std::string termination;
  std::vector<double> times_us;  // wall time of every repeat's whole plan_swing call
  double solve_time_us = 0.0;    // their median
  int iterations = 0;
  int evaluations = 0;
  int extra_waypoints = 0;
  double objective = 0.0;
  double cost = 0.0;
  ReferenceState reference = ReferenceState::missing;
  double reference_objective = kNoValue;  // when the reference converged
  double cost_gap = kNoValue;             // objective / reference_objective - 1, same condition
  planners::PlanCheck check;
  LimitViolation violation;
};

struct Comparison {
  std::vector<std::string> solvers;
  std::vector<std::string> problem_ids;
  int repeats = 0;
  // Problem-major: rows[p * solvers.size() + s].
  std::vector<ComparisonRow> rows;
  const ComparisonRow& row(std::size_t problem, std::size_t solver) const {
    return rows[problem * solvers.size() + solver];
  }
};

// Plans every problem with every solver `repeats` times (run_interleaved_plans in bench.h) and
// matches each problem to its reference by id and fingerprint. `progress(done, total)` is called
// after every problem.
Comparison run_comparison(const std::vector<NamedProblem>& problems,
                          const std::vector<std::string>& solvers,
                          const std::vector<ReferenceEntry>& references, int repeats,
                          const std::function<void(int, int)>& progress);

// The comparison's acceptance target: within 1 % of the reference.
inline constexpr double kGapTarget = 0.01;

// One solver's figures over the whole comparison.
struct SolverSummary {
  std::string solver;
  std::string formulation;  // of its plans
  int problems = 0;
  int successes = 0;  // plans with ok()
  double success_rate = 0.0;
  double median_us = 0.0;  // nearest-rank percentiles over every solve (problems x repeats)
  double p90_us = 0.0;
  double p99_us = 0.0;
  double median_iterations = 0.0;  // over problems
  double median_evaluations = 0.0;
  // Cost gaps of its ok plans on problems with a converged reference.
  int gaps = 0;
  double median_gap = kNoValue;
  double worst_gap = kNoValue;
  std::string worst_gap_problem;
  // Problems with a converged reference, and those whose plan is ok and within kGapTarget of it.
  int with_reference = 0;
  int within_target = 0;
  double within_share = kNoValue;
  LimitViolation worst_violation;  // over every plan, ok or not
  std::string worst_violation_problem;
  double ratio_to_lbfgs = kNoValue;  // median_us / lbfgs median_us of the same run
};

std::vector<SolverSummary> summarize(const Comparison& comparison);

}  // namespace stoft::reports
