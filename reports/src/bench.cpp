#include "stoft/reports/bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <initializer_list>
#include <memory>
#include <string_view>

namespace stoft::reports {

double percentile(std::vector<double> samples, double p) {
  if (samples.empty()) return 0.0;
  std::sort(samples.begin(), samples.end());
  const auto n = static_cast<double>(samples.size());
  auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * n));
  rank = std::clamp<std::size_t>(rank, 1, samples.size());
  return samples[rank - 1];
}

namespace {
// The calling thread's CPU time (us): the wall time less the preemption.
double thread_cpu_us() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e6 * static_cast<double>(t.tv_sec) + 1e-3 * static_cast<double>(t.tv_nsec);
}
}  // namespace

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
        // The CPU clock's reads sit outside the wall-time window.
        const double cpu_begin = thread_cpu_us();
        const auto begin = Clock::now();
        const planners::SwingPlan plan = planners::plan_swing(problems[i].spec, options[s]);
        const auto end = Clock::now();
        const double cpu_us = thread_cpu_us() - cpu_begin;
        const double wall_us = std::chrono::duration<double, std::micro>(end - begin).count();
        on_plan(TimedPlan{i, s, r, wall_us, cpu_us, &plan});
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
    std::vector<double> cpu_us;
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
    a.cpu_us.push_back(t.cpu_us);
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
    r.cpu_median_us = percentile(a.cpu_us, 50);
    r.cpu_p99_us = percentile(a.cpu_us, 99);
    r.cpu_max_us = percentile(a.cpu_us, 100);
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
      {"cpu_median_us", r.cpu_median_us},
      {"cpu_p99_us", r.cpu_p99_us},
      {"cpu_max_us", r.cpu_max_us},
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

}  // namespace stoft::reports

namespace stoft::reports {


namespace {

// The backends by name, sized for the largest QP of every set; empty (and `why` set) when one
// cannot be made.
struct MpcBackends {
  std::vector<std::unique_ptr<solvers::QpSolver>> qp;
  std::size_t ipopt = 0, previous = 0;  // indices, qp.size() when absent
};

bool make_mpc_backends(const std::vector<MpcBenchSet>& sets, const std::vector<std::string>& names,
                       MpcBackends* b, std::string* why) {
  int n_max = 1, m_max = 0;
  for (const MpcBenchSet& set : sets) {
    for (const control::RecordedQp& r : set.qps) {
      n_max = std::max(n_max, static_cast<int>(r.qp.gradient.size()));
      m_max = std::max(m_max, static_cast<int>(r.qp.lower.size()));
    }
  }
  const std::size_t count = names.size();
  b->qp.resize(count);
  b->ipopt = b->previous = count;
  for (std::size_t s = 0; s < count; ++s) {
    solvers::QpOptions o;
    o.backend = names[s];
    b->qp[s] = solvers::make_qp_solver(o, n_max, m_max, why);
    if (b->qp[s] == nullptr) return false;
    if (names[s] == "ipopt") b->ipopt = s;
    if (names[s] == "inhouse_dense") b->previous = s;
  }
  return true;
}

// One set's measurements, every backend: timed solves, then the comparison with Ipopt.
class MpcSetBench {
 public:
  MpcSetBench(const MpcBenchSet& set, MpcBackends& b)
      : set_(set), b_(b), count_(b.qp.size()), wall_(count_), cpu_(count_),
        iterations_(count_, 0.0), failures_(count_, 0), difference_(count_, 0.0), worst_(count_),
        solution_(count_, std::vector<Eigen::VectorXd>(set.qps.size())) {}

  // One untimed pass takes first-touch page faults out of the figures.
  void warm_up() {
    for (std::size_t s = 0; s < count_; ++s) {
      if (s == b_.ipopt || set_.qps.empty()) continue;
      Eigen::VectorXd x(set_.qps[0].qp.gradient.size());
      b_.qp[s]->reset();
      (void)b_.qp[s]->solve(set_.qps[0].qp.view(), x);
    }
  }

  // Every in-tree backend on every QP, `repeats` times, the backends' order rotated per QP
  // and repeat; a set that is not sequential resets the warm start before each solve.
  void time_in_tree(int repeats) {
    for (int r = 0; r < repeats; ++r) {
      for (std::size_t s = 0; s < count_; ++s) b_.qp[s]->reset();
      for (std::size_t p = 0; p < set_.qps.size(); ++p) {
        for (std::size_t k = 0; k < count_; ++k) {
          const std::size_t s = (k + p + static_cast<std::size_t>(r)) % count_;
          if (s == b_.ipopt) continue;
          if (!set_.sequential) b_.qp[s]->reset();
          timed_solve(s, p, r == 0);
        }
      }
    }
  }

  // Ipopt on every ipopt_every-th QP, and each backend's largest relative difference to it.
  void compare_with_ipopt(int ipopt_every) {
    if (b_.ipopt >= count_) return;
    for (std::size_t p = 0; p < set_.qps.size(); p += static_cast<std::size_t>(ipopt_every)) {
      timed_solve(b_.ipopt, p, true);
      const Eigen::VectorXd& reference = solution_[b_.ipopt][p];
      const double scale = std::max(1.0, reference.lpNorm<Eigen::Infinity>());
      for (std::size_t s = 0; s < count_; ++s) {
        if (s == b_.ipopt || solution_[s][p].size() != reference.size()) continue;
        const double d = (solution_[s][p] - reference).lpNorm<Eigen::Infinity>() / scale;
        if (d >= difference_[s]) {
          difference_[s] = d;
          worst_[s] = set_.qps[p].name;
        }
      }
    }
  }

  MpcSetResult result(const std::vector<std::string>& names) const {
    MpcSetResult result;
    result.phase = set_.phase;
    result.source = set_.source;
    result.qps = static_cast<int>(set_.qps.size());
    for (const control::RecordedQp& r : set_.qps) {
      result.mean_variables += static_cast<double>(r.qp.gradient.size());
      result.mean_rows += static_cast<double>(r.qp.lower.size());
    }
    if (result.qps > 0) {
      result.mean_variables /= result.qps;
      result.mean_rows /= result.qps;
    }
    for (std::size_t s = 0; s < count_; ++s) result.backends.push_back(timing(s, names[s]));
    const std::size_t previous = b_.previous;
    if (previous < count_ && previous != 0 && result.backends[0].median_us > 0.0) {
      const QpBackendTiming& a = result.backends[previous];
      const QpBackendTiming& b = result.backends[0];
      result.ratio_median = a.median_us / b.median_us;
      result.ratio_p99 = a.p99_us / b.p99_us;
      result.ratio_cpu_median = a.cpu_median_us / b.cpu_median_us;
      result.ratio_cpu_p99 = a.cpu_p99_us / b.cpu_p99_us;
    }
    return result;
  }

 private:
  // Each QP is copied into one workspace before its timed solve, as the MPC hands over the QP
  // it has just built (in cache), instead of from a set of megabytes that the solve would be
  // the first to read. `keep`: the solution is kept for the comparison with Ipopt.
  void timed_solve(std::size_t s, std::size_t p, bool keep) {
    using Clock = std::chrono::steady_clock;
    work_ = set_.qps[p].qp;
    const solvers::QpProblem problem = work_.view();
    Eigen::VectorXd x = Eigen::VectorXd::Zero(problem.variables());
    const double cpu_begin = thread_cpu_us();
    const auto begin = Clock::now();
    const solvers::Summary summary = b_.qp[s]->solve(problem, x);
    const auto end = Clock::now();
    cpu_[s].push_back(thread_cpu_us() - cpu_begin);
    wall_[s].push_back(std::chrono::duration<double, std::micro>(end - begin).count());
    iterations_[s] += summary.iterations;
    if (summary.termination != solvers::Termination::converged) ++failures_[s];
    if (keep) solution_[s][p] = std::move(x);
  }

  QpBackendTiming timing(std::size_t s, const std::string& name) const {
    QpBackendTiming t;
    t.backend = name;
    t.solves = static_cast<int>(wall_[s].size());
    t.failures = failures_[s];
    t.median_us = percentile(wall_[s], 50);
    t.p90_us = percentile(wall_[s], 90);
    t.p99_us = percentile(wall_[s], 99);
    t.max_us = percentile(wall_[s], 100);
    t.cpu_median_us = percentile(cpu_[s], 50);
    t.cpu_p99_us = percentile(cpu_[s], 99);
    t.mean_iterations = iterations_[s] / std::max(1, t.solves);
    t.max_difference_to_ipopt = difference_[s];
    t.worst_qp = worst_[s];
    return t;
  }

  const MpcBenchSet& set_;
  MpcBackends& b_;
  std::size_t count_;
  std::vector<std::vector<double>> wall_, cpu_;
  std::vector<double> iterations_;
  std::vector<int> failures_;
  std::vector<double> difference_;
  std::vector<std::string> worst_;
  std::vector<std::vector<Eigen::VectorXd>> solution_;  // first-repeat solutions, per backend
  solvers::QpData work_;
};

}  // namespace

std::vector<MpcSetResult> run_mpc_bench(const std::vector<MpcBenchSet>& sets,
                                        const std::vector<std::string>& names, int repeats,
                                        int ipopt_every, std::string* why) {
  MpcBackends backends;
  if (!make_mpc_backends(sets, names, &backends, why)) return {};
  std::vector<MpcSetResult> results;
  for (const MpcBenchSet& set : sets) {
    MpcSetBench bench(set, backends);
    bench.warm_up();
    bench.time_in_tree(repeats);
    bench.compare_with_ipopt(ipopt_every);
    results.push_back(bench.result(names));
  }
  return results;
}

nlohmann::json mpc_bench_to_json(const std::vector<MpcSetResult>& results) {
  nlohmann::json sets = nlohmann::json::array();
  for (const MpcSetResult& r : results) {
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
                          {"mean_iterations", t.mean_iterations},
                          {"max_difference_to_ipopt", t.max_difference_to_ipopt},
                          {"worst_qp", t.worst_qp}});
    }
    sets.push_back({{"phase", r.phase},
                    {"source", r.source},
                    {"qps", r.qps},
                    {"mean_variables", r.mean_variables},
                    {"mean_rows", r.mean_rows},
                    {"backends", std::move(backends)},
                    {"previous_over_new",
                     {{"median", r.ratio_median},
                      {"p99", r.ratio_p99},
                      {"cpu_median", r.ratio_cpu_median},
                      {"cpu_p99", r.ratio_cpu_p99}}}});
  }
  return sets;
}

std::string mpc_bench_table(const std::vector<MpcSetResult>& results) {
  std::string out;
  char line[320];
  std::snprintf(line, sizeof(line), "%-10s %-11s %4s %-13s %8s %8s %8s %8s %9s %9s\n", "phase",
                "source", "qps", "backend", "med_us", "p99_us", "cpu_med", "cpu_p99",
                "vs_ipopt", "prev/new");
  out += line;
  for (const MpcSetResult& r : results) {
    for (std::size_t s = 0; s < r.backends.size(); ++s) {
      const QpBackendTiming& t = r.backends[s];
      char ratio[64] = "";
      if (s == 0 && r.ratio_median > 0.0) {
        std::snprintf(ratio, sizeof(ratio), "%.2fx", r.ratio_cpu_median);
      }
      std::snprintf(line, sizeof(line), "%-10s %-11s %4d %-13s %8.1f %8.1f %8.1f %8.1f %9.1e %9s\n",
                    r.phase.c_str(), r.source.c_str(), r.qps, t.backend.c_str(), t.median_us,
                    t.p99_us, t.cpu_median_us, t.cpu_p99_us, t.max_difference_to_ipopt, ratio);
      out += line;
    }
  }
  return out;
}

namespace {
std::string fixed(double v, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, v);
  return buffer;
}
std::string scientific(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.1e", v);
  return buffer;
}
void append(std::string& out, std::initializer_list<std::string_view> parts) {
  for (std::string_view p : parts) out.append(p.data(), p.size());
}
std::string loads(const nlohmann::json& j) {
  if (!j.is_array() || j.size() != 3) return "unknown";
  std::string out;
  append(out, {fixed(j[0].get<double>(), 2), ", ", fixed(j[1].get<double>(), 2), ", ",
               fixed(j[2].get<double>(), 2)});
  return out;
}
}  // namespace

std::string mpc_bench_markdown(const nlohmann::json& run, const std::string& command,
                               const std::string& machine, const std::string& date_utc,
                               const std::string& config_line) {
  std::string md = "# The SRB MPC's QP per phase (`stoft bench mpc`)\n\n";
  append(md, {"Generated by `", command, "` on ", date_utc, ", ", machine,
              ". Load average (1, 5, 15 min) before: ",
              loads(run.value("load_average_before", nlohmann::json())), "; after: ",
              loads(run.value("load_average_after", nlohmann::json())),
              ". The machine is shared: CPU time (the solving thread's) stands beside wall "
              "time, whose tail on a loaded machine is mostly preemption.\n\n"});
  append(md, {config_line, "\n\n"});
  append(md, {"Timing: ", run.value("timing", std::string()), ".\n\n"});
  append(md, {"Bounds (the 1 kHz MPC budget, on the first backend): median <= ", fixed(kMpcMedianBoundUs, 0),
              " us and p99 <= ", fixed(kMpcP99BoundUs, 0),
              " us in every phase, the solution within ", scientific(kMpcIpoptBound),
              " of Ipopt's (relative, infinity norm).\n\n"});
  md += "## Verdict per set (first backend)\n\n";
  md += "| phase | source | QPs | n | rows | median us wall / CPU | p99 us wall / CPU | vs Ipopt | "
        "previous / new (CPU median) | bounds met (wall / CPU) |\n";
  md += "|---|---|---:|---:|---:|---:|---:|---:|---:|---|\n";
  int met_cpu = 0, met_wall = 0, sets = 0;
  for (const auto& set : run.at("sets")) {
    const auto& backends = set.at("backends");
    if (backends.empty()) continue;
    const auto& b = backends[0];
    const double diff = b.at("max_difference_to_ipopt").get<double>();
    const bool have_ipopt =
        std::any_of(backends.begin(), backends.end(),
                    [](const nlohmann::json& x) { return x.at("backend") == "ipopt"; }) &&
        b.at("backend") != "ipopt";
    const bool sound = (!have_ipopt || diff <= kMpcIpoptBound) && b.at("failures").get<int>() == 0;
    const bool wall = sound && b.at("median_us").get<double>() <= kMpcMedianBoundUs &&
                      b.at("p99_us").get<double>() <= kMpcP99BoundUs;
    const bool cpu = sound && b.at("cpu_median_us").get<double>() <= kMpcMedianBoundUs &&
                     b.at("cpu_p99_us").get<double>() <= kMpcP99BoundUs;
    ++sets;
    met_wall += wall ? 1 : 0;
    met_cpu += cpu ? 1 : 0;
    const double ratio = set.at("previous_over_new").at("cpu_median").get<double>();
    const std::string ratio_text = ratio > 0.0 ? fixed(ratio, 2) + "x" : std::string("-");
    append(md, {"| ", set.at("phase").get<std::string>(), " | ", set.at("source").get<std::string>(),
                " | ", std::to_string(set.at("qps").get<int>()), " | ",
                fixed(set.at("mean_variables").get<double>(), 0), " | ",
                fixed(set.at("mean_rows").get<double>(), 0), " | ",
                fixed(b.at("median_us").get<double>(), 1), " / ",
                fixed(b.at("cpu_median_us").get<double>(), 1), " | ",
                fixed(b.at("p99_us").get<double>(), 1), " / ",
                fixed(b.at("cpu_p99_us").get<double>(), 1), " | ",
                have_ipopt ? scientific(diff) : std::string("not run"), " | ", ratio_text, " | ",
                wall ? "yes" : "no", " / ", cpu ? "yes" : "no", " |\n"});
  }
  append(md, {"\n", std::to_string(met_wall), " of ", std::to_string(sets),
              " sets meet the bounds in wall time, ", std::to_string(met_cpu), " of ",
              std::to_string(sets), " in CPU time.\n\n"});
  md += "## Every backend\n\n";
  md += "| phase | source | backend | solves | failures | median us | p90 us | p99 us | max us | CPU "
        "median us | CPU p99 us | mean iterations | vs Ipopt | worst QP |\n";
  md += "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
  for (const auto& set : run.at("sets")) {
    for (const auto& b : set.at("backends")) {
      append(md, {"| ", set.at("phase").get<std::string>(), " | ",
                  set.at("source").get<std::string>(), " | ", b.at("backend").get<std::string>(),
                  " | ", std::to_string(b.at("solves").get<int>()), " | ",
                  std::to_string(b.at("failures").get<int>()), " | ",
                  fixed(b.at("median_us").get<double>(), 1), " | ",
                  fixed(b.at("p90_us").get<double>(), 1), " | ",
                  fixed(b.at("p99_us").get<double>(), 1), " | ",
                  fixed(b.at("max_us").get<double>(), 1), " | ",
                  fixed(b.at("cpu_median_us").get<double>(), 1), " | ",
                  fixed(b.at("cpu_p99_us").get<double>(), 1), " | ",
                  fixed(b.at("mean_iterations").get<double>(), 2), " | ",
                  scientific(b.at("max_difference_to_ipopt").get<double>()), " | ",
                  b.value("worst_qp", std::string()), " |\n"});
    }
  }
  return md;
}

}  // namespace stoft::reports
