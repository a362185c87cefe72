#include "bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>

namespace stoft::cli {

double percentile(std::vector<double> samples, double p) {
  if (samples.empty()) return 0.0;
  std::sort(samples.begin(), samples.end());
  const auto n = static_cast<double>(samples.size());
  auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * n));
  rank = std::clamp<std::size_t>(rank, 1, samples.size());
  return samples[rank - 1];
}

void run_interleaved_plans(const std::vector<NamedProblem>& problems,
                           const std::vector<std::string>& solvers, int repeats,
                           const std::function<void(const TimedPlan&)>& on_plan,
                           const std::function<void(int, int)>& progress) {
  const std::size_t backend_count = solvers.size();
  std::vector<solvers::Options> options(backend_count);
  for (std::size_t s = 0; s < backend_count; ++s) options[s].backend = solvers[s];

  // One untimed pass on the first problem takes first-touch page faults and lazy
  // initialization out of the figures.
  if (!problems.empty()) {
    for (const auto& o : options) (void)planners::plan_swing(problems.front().spec, o);
  }

  using Clock = std::chrono::steady_clock;
  for (std::size_t i = 0; i < problems.size(); ++i) {
    for (int r = 0; r < repeats; ++r) {
      for (std::size_t k = 0; k < backend_count; ++k) {
        const std::size_t s = (k + static_cast<std::size_t>(r)) % backend_count;
        const auto begin = Clock::now();
        const planners::SwingPlan plan = planners::plan_swing(problems[i].spec, options[s]);
        const auto end = Clock::now();
        const double wall_us = std::chrono::duration<double, std::micro>(end - begin).count();
        on_plan(TimedPlan{i, s, r, wall_us, &plan});
      }
    }
    if (progress) progress(static_cast<int>(i + 1), static_cast<int>(problems.size()));
  }
}

std::vector<BenchResult> run_plan_bench(const std::vector<NamedProblem>& problems,
                                        const std::vector<std::string>& solvers, int repeats,
                                        const std::function<void(int, int)>& progress) {
  struct Accumulator {
    std::vector<double> wall_us;
    std::vector<double> solver_us;
    std::vector<double> two_piece_us;
    std::vector<double> refined_us;
    int refined = 0;
    double iterations = 0.0;
    double evaluations = 0.0;
    int successes = 0;
    std::vector<BenchFailure> failures;
    bool ok = true;  // every repeat of the current problem so far gave plan.ok()
    std::vector<double> problem_us;  // the current problem's repeats
    std::vector<BenchResult::SlowProblem> per_problem;
  };
  const std::size_t backend_count = solvers.size();
  std::vector<Accumulator> acc(backend_count);
  for (auto& a : acc) {
    a.wall_us.reserve(problems.size() * static_cast<std::size_t>(repeats));
    a.solver_us.reserve(a.wall_us.capacity());
  }

  auto on_plan = [&](const TimedPlan& t) {
    Accumulator& a = acc[t.solver];
    if (t.repeat == 0) a.ok = true;
    const planners::SwingPlan& plan = *t.plan;
    a.wall_us.push_back(t.wall_us);
    a.solver_us.push_back(plan.summary.wall_time_s * 1e6);
    (plan.extra_waypoints > 0 ? a.refined_us : a.two_piece_us).push_back(t.wall_us);
    if (t.repeat + 1 == repeats && plan.extra_waypoints > 0) ++a.refined;
    a.iterations += plan.summary.iterations;
    a.evaluations += plan.summary.evaluations;
    if (!plan.ok() && a.ok) {
      a.ok = false;
      a.failures.push_back(
          {problems[t.problem].id, std::string(planners::to_string(plan.status)), plan.reason});
    }
    if (t.repeat + 1 == repeats && a.ok) ++a.successes;
    if (t.repeat == 0) a.problem_us.clear();
    a.problem_us.push_back(t.wall_us);
    if (t.repeat + 1 == repeats) {
      a.per_problem.push_back({problems[t.problem].id, percentile(a.problem_us, 50),
                               plan.extra_waypoints, plan.summary.evaluations});
    }
  };
  run_interleaved_plans(problems, solvers, repeats, on_plan, progress);

  std::vector<BenchResult> results;
  for (std::size_t s = 0; s < backend_count; ++s) {
    Accumulator& a = acc[s];
    BenchResult r;
    r.solver = solvers[s];
    r.problems = static_cast<int>(problems.size());
    r.solves = static_cast<int>(a.wall_us.size());
    const double solves = std::max(1, r.solves);
    r.success_rate = problems.empty() ? 0.0 : double(a.successes) / double(problems.size());
    r.median_us = percentile(a.wall_us, 50);
    r.p90_us = percentile(a.wall_us, 90);
    r.p99_us = percentile(a.wall_us, 99);
    r.max_us = percentile(a.wall_us, 100);
    r.solver_median_us = percentile(a.solver_us, 50);
    r.mean_iterations = a.iterations / solves;
    r.mean_evaluations = a.evaluations / solves;
    r.refined_problems = a.refined;
    r.two_piece_median_us = percentile(a.two_piece_us, 50);
    r.two_piece_p99_us = percentile(a.two_piece_us, 99);
    r.refined_median_us = percentile(a.refined_us, 50);
    std::stable_sort(a.per_problem.begin(), a.per_problem.end(),
                     [](const auto& x, const auto& y) { return x.median_us > y.median_us; });
    a.per_problem.resize(std::min(a.per_problem.size(), BenchResult::kSlowestProblems));
    r.slowest = std::move(a.per_problem);
    r.failures = std::move(a.failures);
    results.push_back(std::move(r));
  }
  return results;
}

nlohmann::json bench_result_to_json(const BenchResult& r, const BenchResult* reference) {
  nlohmann::json failures = nlohmann::json::array();
  for (const auto& f : r.failures) {
    failures.push_back({{"id", f.id}, {"status", f.status}, {"reason", f.reason}});
  }
  nlohmann::json slowest = nlohmann::json::array();
  for (const auto& p : r.slowest) {
    slowest.push_back({{"id", p.id},
                       {"median_us", p.median_us},
                       {"extra_waypoints", p.extra_waypoints},
                       {"evaluations", p.evaluations}});
  }
  nlohmann::json out{
      {"solver", r.solver},
      {"problems", r.problems},
      {"solves", r.solves},
      {"success_rate", r.success_rate},
      {"median_us", r.median_us},
      {"p90_us", r.p90_us},
      {"p99_us", r.p99_us},
      {"max_us", r.max_us},
      {"solver_median_us", r.solver_median_us},
      {"mean_iterations", r.mean_iterations},
      {"mean_evaluations", r.mean_evaluations},
      {"refined_problems", r.refined_problems},
      {"two_piece_median_us", r.two_piece_median_us},
      {"two_piece_p99_us", r.two_piece_p99_us},
      {"refined_median_us", r.refined_median_us},
      {"slowest", std::move(slowest)},
      {"failures", std::move(failures)},
  };
  if (reference != nullptr && reference->median_us > 0.0) {
    out["ratio_to_lbfgs"] = r.median_us / reference->median_us;
  }
  return out;
}

}  // namespace stoft::cli

namespace stoft::cli {

namespace {
double thread_cpu_us() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e6 * static_cast<double>(t.tv_sec) + 1e-3 * static_cast<double>(t.tv_nsec);
}
}  // namespace

MpcBenchResult run_mpc_bench(int per_scenario, std::uint64_t seed, int repeats,
                             int ipopt_repeats) {
  using Clock = std::chrono::steady_clock;
  const control::SrbMpcOptions options;
  const auto cases = control::make_mpc_cases(options, per_scenario, seed);
  const auto recorded = control::record_mpc_qps(options, cases);
  const int n_max = options.horizon * control::kMpcFeet * control::kFootInputs;
  const int m_max = options.horizon * control::kMpcFeet * control::kFootRows;

  const std::vector<std::string> names = solvers::qp_backend_names();
  std::vector<std::unique_ptr<solvers::QpSolver>> qp(names.size());
  for (std::size_t s = 0; s < names.size(); ++s) {
    solvers::QpOptions o;
    o.backend = names[s];
    std::string why;
    qp[s] = solvers::make_qp_solver(o, n_max, m_max, &why);
  }
  std::vector<std::vector<double>> times(names.size());
  std::vector<std::vector<double>> cpu_times(names.size());
  std::vector<double> iterations(names.size(), 0.0);
  std::vector<int> failures(names.size(), 0);
  std::vector<Eigen::VectorXd> solution(names.size(), Eigen::VectorXd(n_max));

  MpcBenchResult result;
  result.problems = static_cast<int>(recorded.size());
  for (std::size_t p = 0; p < recorded.size(); ++p) {
    const solvers::QpProblem problem = recorded[p].qp.view();
    const int n = problem.variables();
    result.mean_variables += n;
    result.mean_rows += problem.rows();
    const int rounds = std::max(repeats, ipopt_repeats);
    for (int r = 0; r < rounds; ++r) {
      for (std::size_t k = 0; k < names.size(); ++k) {
        const std::size_t s = (k + static_cast<std::size_t>(r)) % names.size();
        const bool is_ipopt = names[s] == "ipopt";
        if (r >= (is_ipopt ? ipopt_repeats : repeats)) continue;
        qp[s]->reset();
        auto x = solution[s].head(n);
        const double cpu_begin = thread_cpu_us();
        const auto begin = Clock::now();
        const solvers::Summary summary = qp[s]->solve(problem, x);
        const auto end = Clock::now();
        cpu_times[s].push_back(thread_cpu_us() - cpu_begin);
        times[s].push_back(std::chrono::duration<double, std::micro>(end - begin).count());
        iterations[s] += summary.iterations;
        if (summary.termination != solvers::Termination::converged) ++failures[s];
      }
    }
    const auto a = solution[0].head(n);
    const auto b = solution[1].head(n);
    const double difference =
        (a - b).lpNorm<Eigen::Infinity>() / std::max(1.0, a.lpNorm<Eigen::Infinity>());
    if (difference >= result.max_solution_difference) {
      result.max_solution_difference = difference;
      result.worst_problem = recorded[p].name;
    }
  }
  if (result.problems > 0) {
    result.mean_variables /= result.problems;
    result.mean_rows /= result.problems;
  }
  for (std::size_t s = 0; s < names.size(); ++s) {
    QpBackendTiming t;
    t.backend = names[s];
    t.solves = static_cast<int>(times[s].size());
    t.failures = failures[s];
    t.median_us = percentile(times[s], 50);
    t.p90_us = percentile(times[s], 90);
    t.p99_us = percentile(times[s], 99);
    t.max_us = percentile(times[s], 100);
    t.cpu_median_us = percentile(cpu_times[s], 50);
    t.cpu_p99_us = percentile(cpu_times[s], 99);
    t.mean_iterations = iterations[s] / std::max(1, t.solves);
    result.backends.push_back(std::move(t));
  }
  if (result.backends.size() == 2 && result.backends[0].median_us > 0.0) {
    result.speed_ratio = result.backends[1].median_us / result.backends[0].median_us;
  }

  // The controller's view: each walking case advanced tick by tick (10 ms, the state following
  // its own prediction), warm-started from the previous tick.
  control::SrbMpc mpc(options);
  std::vector<double> update_us;
  std::vector<double> solve_us;
  for (const control::MpcCase& c : cases) {
    control::SrbState state = c.state;
    for (int tick = 0; tick < 20; ++tick) {
      if (!mpc.update(state, c.reference, c.knots)) break;
      update_us.push_back(mpc.result().update_us);
      solve_us.push_back(mpc.result().qp_solve_us);
      // A quarter knot along the prediction: the next tick's measured state.
      const control::SrbState next = mpc.result().predicted_state(1);
      state.position += 0.25 * (next.position - state.position);
      state.velocity += 0.25 * (next.velocity - state.velocity);
      state.orientation += 0.25 * (next.orientation - state.orientation);
      state.angular_velocity += 0.25 * (next.angular_velocity - state.angular_velocity);
    }
  }
  result.update_median_us = percentile(update_us, 50);
  result.update_p99_us = percentile(update_us, 99);
  result.warm_solve_median_us = percentile(solve_us, 50);
  result.warm_solve_p99_us = percentile(solve_us, 99);
  return result;
}

nlohmann::json mpc_bench_to_json(const MpcBenchResult& r) {
  nlohmann::json backends = nlohmann::json::array();
  for (const auto& t : r.backends) {
    backends.push_back({{"backend", t.backend},
                        {"solves", t.solves},
                        {"failures", t.failures},
                        {"median_us", t.median_us},
                        {"p90_us", t.p90_us},
                        {"p99_us", t.p99_us},
                        {"max_us", t.max_us},
                        {"cpu_median_us", t.cpu_median_us},
                        {"cpu_p99_us", t.cpu_p99_us},
                        {"mean_iterations", t.mean_iterations}});
  }
  return nlohmann::json{
      {"problems", r.problems},
      {"mean_variables", r.mean_variables},
      {"mean_rows", r.mean_rows},
      {"backends", std::move(backends)},
      {"speed_ratio_ipopt_over_inhouse", r.speed_ratio},
      {"max_solution_difference", r.max_solution_difference},
      {"worst_problem", r.worst_problem},
      {"mpc_update", {{"median_us", r.update_median_us},
                      {"p99_us", r.update_p99_us},
                      {"qp_median_us", r.warm_solve_median_us},
                      {"qp_p99_us", r.warm_solve_p99_us}}},
  };
}

}  // namespace stoft::cli
