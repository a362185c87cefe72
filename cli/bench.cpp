#include "bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>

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
    double iterations = 0.0;
    double evaluations = 0.0;
    int successes = 0;
    std::vector<BenchFailure> failures;
    bool ok = true;  // every repeat of the current problem so far gave plan.ok()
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
    a.iterations += plan.summary.iterations;
    a.evaluations += plan.summary.evaluations;
    if (!plan.ok() && a.ok) {
      a.ok = false;
      a.failures.push_back(
          {problems[t.problem].id, std::string(planners::to_string(plan.status)), plan.reason});
    }
    if (t.repeat + 1 == repeats && a.ok) ++a.successes;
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
      {"failures", std::move(failures)},
  };
  if (reference != nullptr && reference->median_us > 0.0) {
    out["ratio_to_lbfgs"] = r.median_us / reference->median_us;
  }
  return out;
}

}  // namespace stoft::cli
