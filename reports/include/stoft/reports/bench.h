#pragma once
// `stoft bench plan`: solve a problem set many times per backend and summarize the timings.
//
// Timings are the wall time of one plan_swing call (setup, solve, feasibility check): what a
// controller waits for. Backends are interleaved per problem and their order rotates per
// repeat, so machine noise and cache state hit every backend alike and the ratio between
// their medians, measured in the same run, means something on a shared machine.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "stoft/reports/problem_io.h"
#include "stoft/control/mpc_scenarios.h"
#include "stoft/solvers/qp.h"

namespace stoft::reports {

struct BenchFailure {
  std::string id;
  std::string status;
  std::string reason;
};

struct BenchResult {
  std::string solver;
  int problems = 0;
  int solves = 0;
  double success_rate = 0.0;  // fraction of problems whose every repeat gave plan.ok()
  double median_us = 0.0;     // plan_swing wall time percentiles over all solves
  double p90_us = 0.0;
  double p99_us = 0.0;
  double max_us = 0.0;
  double cpu_median_us = 0.0;  // the planning thread's CPU time per call (TimedPlan::cpu_us)
  double cpu_p99_us = 0.0;
  double cpu_max_us = 0.0;
  double solver_median_us = 0.0;  // Summary::wall_time_s only (the backend's own loop)
  double mean_iterations = 0.0;
  double mean_evaluations = 0.0;
  // The split behind the tail: problems whose plan needed free waypoints (refinement, see
  // SwingSpec::max_extra_waypoints), and the wall-time percentiles of the two-piece plans and
  // of the refined ones (0 when a class is empty).
  int refined_problems = 0;
  double two_piece_median_us = 0.0;
  double two_piece_p99_us = 0.0;
  double refined_median_us = 0.0;
  // The problems with the longest median wall time over their repeats, slowest first (at most
  // kSlowestProblems): where the tail percentiles come from.
  struct SlowProblem {
    std::string id;
    double median_us = 0.0;
    int extra_waypoints = 0;  // of the last repeat's plan
    int evaluations = 0;      // of the last repeat's plan
  };
  static constexpr std::size_t kSlowestProblems = 5;
  std::vector<SlowProblem> slowest;
  std::vector<BenchFailure> failures;  // one entry per failing problem (first failing repeat)
};

// Nearest-rank percentile (p in (0, 100]) of unsorted samples; 0 for an empty set.
double percentile(std::vector<double> samples, double p);

// One timed plan_swing call: indices into the problem and solver lists, the repeat, the wall
// time of the whole call and the plan it returned (valid during the callback only).
struct TimedPlan {
  std::size_t problem = 0;
  std::size_t solver = 0;
  int repeat = 0;
  double wall_us = 0.0;
  // The planning thread's CPU time over the same call: what the wall time is without the
  // preemption of a shared machine.
  double cpu_us = 0.0;
  const planners::SwingPlan* plan = nullptr;
};

// The measuring loop of run_plan_bench, for every report that times plans: after one untimed
// pass on the first problem, every problem is planned `repeats` times by every solver, the
// solvers interleaved per problem and their order rotated per repeat. Each solver plans with
// default solvers::Options but for the backend name. `on_plan` sees every timed call;
// `progress(done, total)` is called after every problem, for a terminal display.
void run_interleaved_plans(const std::vector<NamedProblem>& problems,
                           const std::vector<std::string>& solvers, int repeats,
                           const std::function<void(const TimedPlan&)>& on_plan,
                           const std::function<void(int, int)>& progress);

// `progress(done, total)` is called after every problem, for a terminal display.
std::vector<BenchResult> run_plan_bench(const std::vector<NamedProblem>& problems,
                                        const std::vector<std::string>& solvers, int repeats,
                                        const std::function<void(int, int)>& progress);

// One result as JSON; `reference` (the lbfgs result of the same run, or nullptr) adds
// ratio_to_lbfgs = median_us / reference->median_us.
nlohmann::json bench_result_to_json(const BenchResult& result, const BenchResult* reference);

}  // namespace stoft::reports

namespace stoft::reports {

// `stoft bench mpc`: the SRB MPC's QPs of every phase (standing, walking, turning, pushed, ...)
// solved by every QP backend in one run. A phase's QPs come from two sources: the seeded
// generator (control/mpc_scenarios.h: independent states, so the in-tree solvers are reset
// before every solve, a cold start) and a closed-loop sequence recorded from the simulated
// biped (solved in order, each in-tree solver warm-started from its own previous solve, as in
// the controller). Per QP and repeat the in-tree backends alternate, their order rotating, so
// load on the shared machine hits them alike; a sequence is replayed `repeats` times from a
// reset. Ipopt solves every `ipopt_every`-th QP once: the accuracy reference. Every timed solve
// reads its QP from a workspace it was just copied into, as the MPC's solve reads the QP it has
// just built.
struct MpcBenchSet {
  std::string phase;   // "standing", "walking", ...
  std::string source;  // "generated" (cold) or "closed-loop" (in order, warm)
  bool sequential = false;
  std::vector<control::RecordedQp> qps;
};

struct QpBackendTiming {
  std::string backend;
  int solves = 0;
  int failures = 0;  // solves that did not converge
  double median_us = 0.0;
  double p90_us = 0.0;
  double p99_us = 0.0;
  double max_us = 0.0;
  // The same solves in thread CPU time: what the solve costs when the scheduler does not take
  // the core away (the wall-time tail on a loaded machine is mostly preemption).
  double cpu_median_us = 0.0;
  double cpu_p99_us = 0.0;
  double mean_iterations = 0.0;
  // max over the QPs Ipopt solved of ||x - x_ipopt||_inf / max(1, ||x_ipopt||_inf) (in-tree
  // backends; 0 for Ipopt itself), and the QP where it occurred.
  double max_difference_to_ipopt = 0.0;
  std::string worst_qp;
};

struct MpcSetResult {
  std::string phase;
  std::string source;
  int qps = 0;
  double mean_variables = 0.0;
  double mean_rows = 0.0;
  std::vector<QpBackendTiming> backends;  // in `backends` order
  // The previous in-tree solver's figure over the new one's ("inhouse_dense" / "inhouse"):
  // > 1 means the new one is faster.
  double ratio_median = 0.0, ratio_p99 = 0.0, ratio_cpu_median = 0.0, ratio_cpu_p99 = 0.0;
};

// `backends` lists the names to time (the first is "new", "inhouse_dense" if present the
// previous one the ratios use, "ipopt" if present the reference). Refuses (empty, *why) an
// unknown backend.
std::vector<MpcSetResult> run_mpc_bench(const std::vector<MpcBenchSet>& sets,
                                        const std::vector<std::string>& backends, int repeats,
                                        int ipopt_every, std::string* why);
nlohmann::json mpc_bench_to_json(const std::vector<MpcSetResult>& results);
// One line per set and backend: phase, source, median / p99 wall and CPU, difference, ratio.
std::string mpc_bench_table(const std::vector<MpcSetResult>& results);

// The acceptance bounds `stoft bench mpc` is judged by (the budget of a 1 kHz MPC), per phase and source, on the
// first (timed) backend.
inline constexpr double kMpcMedianBoundUs = 60.0;
inline constexpr double kMpcP99BoundUs = 200.0;
inline constexpr double kMpcIpoptBound = 1e-6;

// reports/mpc-bench/report.md from the JSON `stoft bench mpc` prints (`run`, with its
// load averages and settings), the command that made it, the machine, the date and the line
// naming its config.json (reports/config_record.h's configuration_line): a table per
// set with wall and CPU percentiles of every backend, the difference to Ipopt, the ratio to the
// previous solver, and each set's verdict against the bounds above (wall and CPU apart, since
// on a shared machine the wall-time tail is preemption).
std::string mpc_bench_markdown(const nlohmann::json& run, const std::string& command,
                               const std::string& machine, const std::string& date_utc,
                               const std::string& config_line);

}  // namespace stoft::reports
