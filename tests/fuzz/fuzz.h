#pragma once
// Fuzzing the planner and the parsers: seeded random inputs, each outcome checked
// against what the library promises. The short runs are ctest cases (fuzz_test.cpp); the long
// runs are a command, `stoft_fuzz planner|parsers --count N --seed S`, that prints the counts.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace stoft::fuzz {

struct PlannerFuzzOptions {
  long count = 1000;
  std::uint64_t seed = 1;
  // Backends drawn from, the first one most often (the others one spec in ten between them).
  std::vector<std::string> solvers = {"lbfgs", "nlopt"};
  // The budget every plan gets (solvers::Options::time_limit_s); a plan that takes longer than
  // this plus budget_slack_s counts as over time.
  double time_limit_s = 1.0;
  // Dense samples per piece of the independent check (>= 1000).
  int check_samples = 1000;
  // What a plan may take beyond time_limit_s before it counts as over time: the solvers look at
  // the clock once per iteration, and the planner's own work after the last solve (the dense
  // check, the trajectory) comes on top. On a loaded machine preemption adds to it.
  double budget_slack_s = 0.05;
  // Up to this many problems are described in full (their spec as JSON) in the report.
  int keep_examples = 5;
};

struct PlannerFuzzCounts {
  long specs = 0;
  long by_status[5] = {0, 0, 0, 0, 0};  // converged, feasible, infeasible, failed, invalid_input
  long exceptions = 0;                  // plan_swing threw (it promises not to)
  long non_finite_ok = 0;               // an ok() plan with a NaN or inf anywhere
  long non_finite_other = 0;            // an infeasible plan whose figures hold NaN or inf
  long non_finite_failed = 0;           // a failed plan whose figures hold NaN or inf
  long contradicted = 0;                // ok() but the dense check finds a broken limit or pin
  long check_not_conservative = 0;      // the plan's own figures do not bound the dense ones
  long over_time = 0;                   // took longer than time_limit_s + budget_slack_s
  double worst_time_s = 0.0;
  // The same on the thread's CPU clock: what the plan cost without the time other processes
  // took from it (on a shared machine a niced run's wall times include their preemption).
  long over_time_cpu = 0;
  double worst_cpu_time_s = 0.0;
  // The hard-constrained backends (Ipopt, SLSQP) look at the clock once per iteration, and one
  // of their iterations over thousands of sampled constraints can take a second: their
  // overruns are counted apart, with the worst time.
  long over_time_constrained = 0;
  double worst_time_constrained_s = 0.0;
  std::vector<std::string> examples;    // the first few failures, one line each
  // Why plans were failed or infeasible: the reason's opening words, counted.
  std::map<std::string, long> reasons;
};

PlannerFuzzCounts fuzz_planner(const PlannerFuzzOptions& options);

struct ParserFuzzOptions {
  long count = 1000;
  std::uint64_t seed = 1;
  std::string scratch_dir;  // where the mutated files are written (one at a time)
  int keep_examples = 5;
};

struct ParserFuzzCounts {
  long problem_files = 0, refused_files = 0;
  long numbers = 0, refused_numbers = 0;
  long kick_logs = 0, refused_kick_logs = 0;
  long exceptions = 0;          // a parser threw
  long bad_messages = 0;        // a refusal that is empty, spans lines or leaks internals
  long non_finite_accepted = 0; // an accepted value that is NaN or inf
  std::vector<std::string> examples;
};

ParserFuzzCounts fuzz_parsers(const ParserFuzzOptions& options);

}  // namespace stoft::fuzz
