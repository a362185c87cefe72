// Planner tuning harness (a developer's tool, not part of CI): plans every problem of a set with
// the given overrides and prints, on one line, the success rate, wall-time percentiles (all
// solves, one-round two-piece plans, and the rest), iterations and evaluations, and the
// objective's gap to the set's reference. Run from the repository root:
//   build/bin/stoft_plan_tuning [--problems FILE --reference FILE] [--repeats N]
//       [--backend NAME] [--only "ID ID ..."] [--verbose] [KEY=VALUE ...]
// Defaults: datasets/kicks-200.json and its reference, 3 repeats, lbfgs. Keys: grad, rel, past,
// iters, mem (solver options); mu, rounds, growth, kappa, maxextra (spec fields); oneround,
// depth, stall, early, reffactor, refcap (the RefinementPolicy); wscale (multiplies every
// penalty weight), wlen (the length terms' weights). --only plans only those problems (the
// success rate still counts all of them). Tune on kicks-200 and confirm on
// datasets/kicks-holdout-200.json. `stoft bench plan` is the benchmark of record.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "stoft/reports/bench.h"
#include "stoft/reports/problem_io.h"
#include "stoft/reports/solver_comparison.h"

using namespace stoft;

namespace {

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr, "stoft_plan_tuning: %s (see the comment at the top of bench/plan_tuning.cpp)\n",
               why.c_str());
  std::exit(2);
}

double number(const std::string& key, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end == nullptr || *end != '\0') usage(key + ": not a number: '" + text + "'");
  return v;
}

// The KEY=VALUE overrides (the keys of the comment above) onto the solver options and every
// problem's spec; a spec they make invalid ends the run.
void apply_overrides(std::map<std::string, double>& kv, solvers::Options* options,
                     std::vector<reports::NamedProblem>* problems) {
  solvers::Options& o = *options;
  std::string why;
  if (kv.count("grad")) o.gradient_tolerance = kv["grad"];
  if (kv.count("rel")) o.relative_cost_tolerance = kv["rel"];
  if (kv.count("past")) o.past = int(kv["past"]);
  if (kv.count("iters")) o.max_iterations = int(kv["iters"]);
  if (kv.count("mem")) o.memory = int(kv["mem"]);
  for (auto& p : *problems) {
    if (kv.count("mu")) p.spec.penalty_smoothing = kv["mu"];
    if (kv.count("rounds")) p.spec.penalty_rounds = int(kv["rounds"]);
    if (kv.count("growth")) p.spec.penalty_growth = kv["growth"];
    if (kv.count("kappa")) p.spec.samples_per_piece = int(kv["kappa"]);
    if (kv.count("maxextra")) p.spec.max_extra_waypoints = int(kv["maxextra"]);
    planners::RefinementPolicy& r = p.spec.refinement;
    if (kv.count("oneround")) r.one_round_rate_excess = kv["oneround"];
    if (kv.count("depth")) r.refine_clearance_depth = kv["depth"];
    if (kv.count("stall")) r.stalled_excess_ratio = kv["stall"];
    if (kv.count("early")) r.early_refine_iteration = int(kv["early"]);
    if (kv.count("reffactor")) r.refined_tolerance_factor = kv["reffactor"];
    if (kv.count("refcap")) r.refined_tolerance_cap = kv["refcap"];
    if (kv.count("wlen")) {  // multiplies the length terms' weights (clearance, workspace, floor)
      auto& w = p.spec.weights;
      const double s = kv["wlen"];
      w.collision *= s; w.workspace *= s; w.floor *= s;
    }
    if (kv.count("wscale")) {
      auto& w = p.spec.weights;
      const double s = kv["wscale"];
      w.velocity *= s; w.acceleration *= s; w.collision *= s; w.workspace *= s; w.floor *= s;
      w.time_bound *= s;
    }
    if (!p.spec.validate(&why)) usage("problem " + p.id + ": " + why);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string problems_file = "datasets/kicks-200.json";
  std::string reference_file = "datasets/kicks-200-reference.json";
  std::string only;
  bool verbose = false;
  int repeats = 3;
  solvers::Options o;
  std::map<std::string, double> kv;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    if (a == "--problems") problems_file = value();
    else if (a == "--reference") reference_file = value();
    else if (a == "--repeats") repeats = static_cast<int>(number(a, value()));
    else if (a == "--backend") o.backend = value();
    else if (a == "--only") only = value();
    else if (a == "--verbose") verbose = true;
    else if (const auto eq = a.find('='); eq != std::string::npos && a.rfind("--", 0) != 0) {
      kv[a.substr(0, eq)] = number(a.substr(0, eq), a.substr(eq + 1));
    } else {
      usage("unknown argument '" + a + "'");
    }
  }
  if (repeats < 1) usage("--repeats: must be >= 1");
  std::vector<reports::NamedProblem> problems;
  std::string why;
  if (!reports::load_problem_set(problems_file, &problems, &why)) usage(why);
  reports::ReferenceSet ref;
  if (!reports::load_reference_set(reference_file, &ref, &why)) usage(why);
  if (ref.entries.size() != problems.size()) usage("--reference: not the reference of --problems");
  apply_overrides(kv, &o, &problems);
  std::vector<double> times, times_plain, times_refined, gaps, solver_times;
  double iters = 0, evals = 0;
  int ok = 0, refined = 0, within = 0, compared = 0;
  std::vector<std::pair<double, std::string>> worst;
  for (size_t i = 0; i < problems.size(); ++i) {
    if (!only.empty() && (" " + only + " ").find(" " + problems[i].id + " ") == std::string::npos) continue;
    planners::SwingPlan plan;
    for (int r = 0; r < repeats; ++r) {
      auto t0 = std::chrono::steady_clock::now();
      plan = planners::plan_swing(problems[i].spec, o);
      auto t1 = std::chrono::steady_clock::now();
      double us = std::chrono::duration<double, std::micro>(t1 - t0).count();
      times.push_back(us);
      solver_times.push_back(plan.summary.wall_time_s * 1e6);
      (plan.extra_waypoints > 0 || plan.penalty_rounds > 1 ? times_refined : times_plain).push_back(us);
    }
    iters += plan.summary.iterations;
    evals += plan.summary.evaluations;
    ok += plan.ok();
    refined += plan.extra_waypoints > 0;
    const auto& e = ref.entries[i];
    if (e.converged && plan.ok()) {
      const double gap = plan.objective / e.objective - 1.0;
      gaps.push_back(gap);
      ++compared;
      within += gap <= 0.01;
      worst.push_back({gap, problems[i].id});
    }
    if (verbose) {
      std::printf("%s ok=%d ex=%d rounds=%d it=%d ev=%d us=%.0f gap=%.4f %s\n", problems[i].id.c_str(),
                  plan.ok(), plan.extra_waypoints, plan.penalty_rounds, plan.summary.iterations,
                  plan.summary.evaluations, times.back(),
                  e.converged ? plan.objective / e.objective - 1.0 : 0.0, plan.reason.c_str());
    }
  }
  std::sort(worst.rbegin(), worst.rend());
  const double n = double(problems.size());
  std::printf("ok %.3f refined %d | median %.0f p90 %.0f p99 %.0f max %.0f | plain n=%zu med %.0f p99 %.0f | "
              "refined n=%zu med %.0f | solver med %.0f | it %.1f ev %.1f | within1%% %d/%d gap med %.4f p95 %.4f max %.4f (%s)\n",
              ok / n, refined, reports::percentile(times, 50), reports::percentile(times, 90),
              reports::percentile(times, 99), reports::percentile(times, 100), times_plain.size(),
              reports::percentile(times_plain, 50), reports::percentile(times_plain, 99), times_refined.size(),
              reports::percentile(times_refined, 50), reports::percentile(solver_times, 50), iters / n, evals / n, within, compared,
              reports::percentile(gaps, 50), reports::percentile(gaps, 95), reports::percentile(gaps, 100),
              worst.empty() ? "" : worst.front().second.c_str());
  return 0;
}
