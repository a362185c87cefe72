// `stoft`: the command line of the toolkit. The only place that parses command lines.
//
// Exit codes: 0 success; 1 the plan ran but is infeasible or failed (its JSON still printed),
// or an internal error; 2 bad input (one line on stderr naming the field, nothing on stdout).

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "bench.h"
#include "calibrate_command.h"
#include "compare_command.h"
#include "frames_command.h"
#include "kick_dataset.h"
#include "lab_kick_logs_command.h"
#include "perceive_command.h"
#include "problem_io.h"
#include "sim_command.h"
#include "sweep_command.h"
#include "stoft/planners/sample_kernels.h"
#include "stoft/planners/stoft.h"
#include "stoft/solvers/registry.h"

#ifndef STOFT_SOURCE_DIR
#define STOFT_SOURCE_DIR "."
#endif

namespace {

using stoft::planners::SwingMode;
using stoft::planners::SwingSpec;

// File names and reasons are echoed into the JSON; a byte sequence that is not UTF-8 must
// not turn a finished run into an exception.
constexpr auto kReplaceInvalidUtf8 = nlohmann::json::error_handler_t::replace;

constexpr int kExitInfeasible = 1;
constexpr int kExitBadInput = 2;

// Refusing input is the normal way out of every subcommand; carrying the message in an
// exception keeps each check one line and guarantees nothing reached stdout before it.
struct BadInput {
  std::string message;
};

[[noreturn]] void refuse(const std::string& field, const std::string& reason) {
  throw BadInput{field + ": " + reason};
}

std::string one_line(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

// A string-valued flag: numbers are parsed here rather than by CLI11 so that every refusal
// names the flag in the same words, and NaN/inf never slip through.
struct Flag {
  std::string value;
  CLI::Option* option = nullptr;
  bool given() const { return option != nullptr && option->count() > 0; }
  std::string name() const { return option->get_name(); }
};

Flag& add_flag(CLI::App* app, Flag& flag, const std::string& name, const std::string& type,
               const std::string& help) {
  flag.option = app->add_option(name, flag.value, help)->type_name(type);
  return flag;
}

Eigen::Vector3d vector_flag(const Flag& f) {
  Eigen::Vector3d v;
  if (!stoft::cli::parse_vector3(f.value, &v)) {
    refuse(f.name(), "expected 3 comma-separated finite numbers, got '" + f.value + "'");
  }
  return v;
}

double number_flag(const Flag& f) {
  double x = 0.0;
  if (!stoft::cli::parse_finite(f.value, &x)) {
    refuse(f.name(), "expected a finite number, got '" + f.value + "'");
  }
  return x;
}

double positive_flag(const Flag& f) {
  const double x = number_flag(f);
  if (!(x > 0.0)) refuse(f.name(), "must be positive, got " + f.value);
  return x;
}

long long integer_flag(const Flag& f, long long lo, long long hi) {
  long long x = 0;
  const char* end = f.value.data() + f.value.size();
  auto [ptr, ec] = std::from_chars(f.value.data(), end, x);
  if (ec != std::errc() || ptr != end) {
    refuse(f.name(), "expected an integer, got '" + f.value + "'");
  }
  if (x < lo || x > hi) {
    refuse(f.name(), "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                         f.value);
  }
  return x;
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::vector<std::string> solver_list(const Flag& f) {
  std::vector<std::string> out;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t comma = f.value.find(',', begin);
    out.push_back(f.value.substr(begin, comma == std::string::npos ? comma : comma - begin));
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  for (const auto& name : out) {
    if (stoft::solvers::find_backend(name) == nullptr) {
      refuse(f.name(), "unknown solver '" + name + "' (known: " +
                           joined(stoft::solvers::backend_names()) + ")");
    }
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (out[i] == out[j]) refuse(f.name(), "solver '" + out[i] + "' listed twice");
    }
  }
  return out;
}

// SwingSpec::validate speaks the file keys already, except that it calls a walk's via point
// "apex", which the schema and the flags spell kick_pos.
std::string in_user_terms(const std::string& why) {
  constexpr std::string_view kApex = "apex:";
  if (why.compare(0, kApex.size(), kApex) == 0) {
    return "kick_pos (the walking apex):" + why.substr(kApex.size());
  }
  return why;
}

// --- stoft plan ------------------------------------------------------------------------------

struct PlanArgs {
  Flag kick_pos, kick_vel, start_pos, foothold, solver, samples, problem;
  Flag v_max, a_max, t_max, rho, extra_waypoints, mode;
};

void add_plan_options(CLI::App* app, PlanArgs& a) {
  add_flag(app, a.kick_pos, "--kick-pos", "X,Y,Z",
           "Kick point B (walk: the apex) X,Y,Z in the kicking leg's hip frame (m)");
  add_flag(app, a.kick_vel, "--kick-vel", "VX,VY,VZ",
           "Foot velocity at B, VX,VY,VZ (m/s; kick mode)");
  add_flag(app, a.start_pos, "--start-pos", "X,Y,Z", "Start foot position A, X,Y,Z (m)");
  add_flag(app, a.foothold, "--foothold", "X,Y,Z", "Foothold C after the swing, X,Y,Z (m)");
  add_flag(app, a.solver, "--solver", "NAME",
           "Solver backend (see `stoft solvers`; default lbfgs)");
  add_flag(app, a.samples, "--samples", "N",
           "Add N trajectory states evenly spaced over the swing, both ends included (N >= 2)");
  add_flag(app, a.problem, "--problem", "FILE",
           "Problem file (YAML or JSON; keys as in the output's \"problem\"); flags override it");
  add_flag(app, a.v_max, "--v-max", "M/S", "Foot speed limit (m/s)");
  add_flag(app, a.a_max, "--a-max", "M/S^2", "Foot acceleration limit (m/s^2)");
  add_flag(app, a.t_max, "--t-max", "S", "Bound on each segment duration (s)");
  add_flag(app, a.rho, "--rho", "RHO", "Time weight rho of the cost (per second of swing)");
  add_flag(app, a.extra_waypoints, "--extra-waypoints", "N",
           "Free waypoints inserted inside each of the two segments");
  add_flag(app, a.mode, "--mode", "kick|walk",
           "kick (default: the paper's 3.5 m/s toe kick, ball 0.3 m ahead) or walk (default: a "
           "0.2 m forward step, 0.08 m apex)");
}

constexpr long long kMaxSamples = 1'000'000;

int run_plan(const PlanArgs& a) {
  // Flags first: they are cheap to check and an error there should not depend on the file.
  std::optional<SwingMode> mode;
  if (a.mode.given()) {
    if (a.mode.value == "kick") {
      mode = SwingMode::kick;
    } else if (a.mode.value == "walk") {
      mode = SwingMode::walk;
    } else {
      refuse(a.mode.name(), "expected 'kick' or 'walk', got '" + a.mode.value + "'");
    }
  }
  stoft::solvers::Options options;
  if (a.solver.given()) {
    const auto names = solver_list(a.solver);
    if (names.size() != 1) refuse(a.solver.name(), "plan takes one solver");
    options.backend = names.front();
  }
  const int samples = a.samples.given() ? int(integer_flag(a.samples, 2, kMaxSamples)) : 0;

  std::optional<Eigen::Vector3d> kick_pos, kick_vel, start_pos, foothold;
  if (a.kick_pos.given()) kick_pos = vector_flag(a.kick_pos);
  if (a.kick_vel.given()) kick_vel = vector_flag(a.kick_vel);
  if (a.start_pos.given()) start_pos = vector_flag(a.start_pos);
  if (a.foothold.given()) foothold = vector_flag(a.foothold);
  std::optional<double> v_max, a_max, t_max, rho;
  if (a.v_max.given()) v_max = positive_flag(a.v_max);
  if (a.a_max.given()) a_max = positive_flag(a.a_max);
  if (a.t_max.given()) t_max = positive_flag(a.t_max);
  if (a.rho.given()) {
    rho = number_flag(a.rho);
    if (*rho < 0.0) refuse(a.rho.name(), "must be >= 0, got " + a.rho.value);
  }
  std::optional<int> extra_waypoints;
  if (a.extra_waypoints.given()) {
    extra_waypoints = int(integer_flag(a.extra_waypoints, 0, 1000));
  }

  SwingSpec spec = stoft::cli::default_spec(mode.value_or(SwingMode::kick));
  if (a.problem.given()) {
    nlohmann::json document;
    std::string why;
    if (!stoft::cli::read_document(a.problem.value, &document, &why)) {
      refuse(a.problem.name(), why);
    }
    if (mode) {
      spec = stoft::cli::default_spec(*mode);
      if (!stoft::cli::problem_from_json(document, &spec, &why)) {
        refuse("problem file '" + a.problem.value + "'", why);
      }
    } else if (!stoft::cli::spec_from_document(document, &spec, &why)) {
      refuse("problem file '" + a.problem.value + "'", why);
    }
  }
  if (mode) spec.mode = *mode;
  if (kick_pos) spec.via = *kick_pos;
  if (kick_vel) spec.via_velocity = *kick_vel;
  if (start_pos) spec.start.p = *start_pos;
  if (foothold) spec.end.p = *foothold;
  if (v_max) spec.limits.v_max = *v_max;
  if (a_max) spec.limits.a_max = *a_max;
  if (t_max) spec.limits.t_max = *t_max;
  if (rho) spec.rho = *rho;
  if (extra_waypoints) spec.extra_waypoints = *extra_waypoints;

  std::string why;
  if (!spec.validate(&why)) throw BadInput{"invalid problem: " + in_user_terms(why)};

  const auto plan = stoft::planners::plan_swing(spec, options);
  if (plan.status == stoft::planners::PlanStatus::invalid_input) {
    throw BadInput{"invalid problem: " + in_user_terms(plan.reason)};
  }
  const auto report = stoft::cli::plan_to_json(spec, options, plan, samples);
  std::cout << report.dump(2, ' ', false, kReplaceInvalidUtf8) << '\n';
  return plan.ok() ? 0 : kExitInfeasible;
}

// --- stoft bench plan ------------------------------------------------------------------------

struct BenchArgs {
  Flag solver, problems, repeats;
};

std::string default_problem_set() {
  const std::filesystem::path source = std::filesystem::path(STOFT_SOURCE_DIR) / "datasets";
  const std::string name = "kicks-200.json";
  std::error_code ec;
  if (std::filesystem::exists(source / name, ec)) return (source / name).string();
  return (std::filesystem::path("datasets") / name).string();
}

int run_bench_plan(const BenchArgs& a) {
  std::vector<std::string> solvers = {"lbfgs"};
  if (a.solver.given()) solvers = solver_list(a.solver);
  const std::string path = a.problems.given() ? a.problems.value : default_problem_set();
  long long repeats = 0;
  if (a.repeats.given()) repeats = integer_flag(a.repeats, 1, 100'000);

  std::vector<stoft::cli::NamedProblem> problems;
  std::string why;
  if (!stoft::cli::load_problem_set(path, &problems, &why)) refuse("--problems", why);
  if (problems.empty()) refuse("--problems", "'" + path + "' holds no problems");
  if (repeats == 0) {
    // Enough solves per backend for stable tail percentiles (p99 over >= 2000 samples).
    constexpr long long kMinSolves = 2000;
    const auto n = static_cast<long long>(problems.size());
    repeats = std::max(3LL, (kMinSolves + n - 1) / n);
  }

  const bool show_progress = ::isatty(STDERR_FILENO) != 0;
  auto progress = [show_progress](int done, int total) {
    if (!show_progress) return;
    std::fprintf(stderr, "\rbench plan: %d/%d problems", done, total);
    if (done == total) std::fprintf(stderr, "\n");
  };
  const auto results = stoft::cli::run_plan_bench(problems, solvers, int(repeats), progress);

  const stoft::cli::BenchResult* reference = nullptr;
  for (const auto& r : results) {
    if (r.solver == "lbfgs") reference = &r;
  }
  nlohmann::json out;
  if (results.size() == 1) {
    out = stoft::cli::bench_result_to_json(results.front(), nullptr);
  } else {
    out = nlohmann::json{{"solvers", nlohmann::json::array()}};
    for (const auto& r : results) {
      out["solvers"].push_back(stoft::cli::bench_result_to_json(r, reference));
    }
  }
  out["problems_file"] = path;
  out["repeats"] = repeats;
  // The sampled penalties' vector kernels on this machine (the plans are the same with either).
  out["sample_kernels"] = std::string(stoft::planners::detail::sample_kernels().isa);
  out["timing"] = "wall time of one plan_swing call; percentiles nearest-rank over all solves";
  std::cout << out.dump(2, ' ', false, kReplaceInvalidUtf8) << '\n';
  return 0;
}

// --- stoft bench mpc -------------------------------------------------------------------------

struct BenchMpcArgs {
  Flag count, seed, repeats, ipopt_repeats;
};

// The 1, 5 and 15 minute load averages: the machine is shared, so timings travel with them.
nlohmann::json load_average() {
  std::ifstream in("/proc/loadavg");
  double one = 0.0, five = 0.0, fifteen = 0.0;
  if (!(in >> one >> five >> fifteen)) return nullptr;
  return nlohmann::json::array({one, five, fifteen});
}

int run_bench_mpc(const BenchMpcArgs& a) {
  const long long count = a.count.given() ? integer_flag(a.count, 1, 10'000) : 20;
  const long long seed = a.seed.given() ? integer_flag(a.seed, 0, 1LL << 62) : 1;
  const long long repeats = a.repeats.given() ? integer_flag(a.repeats, 1, 100'000) : 20;
  const long long ipopt_repeats =
      a.ipopt_repeats.given() ? integer_flag(a.ipopt_repeats, 1, 100'000) : 2;
  nlohmann::json out{{"load_average_before", load_average()}};
  const auto result = stoft::cli::run_mpc_bench(int(count), std::uint64_t(seed), int(repeats),
                                                int(ipopt_repeats));
  out.update(stoft::cli::mpc_bench_to_json(result));
  out["load_average_after"] = load_average();
  out["per_scenario"] = count;
  out["seed"] = seed;
  out["repeats"] = repeats;
  out["ipopt_repeats"] = ipopt_repeats;
  out["timing"] =
      "wall time of one QpSolver::solve on the recorded MPC QPs (inhouse reset first: cold); "
      "backends interleaved per problem; percentiles nearest-rank";
  std::cout << out.dump(2, ' ', false, kReplaceInvalidUtf8) << '\n';
  return result.backends.empty() || result.backends.front().failures > 0 ? kExitInfeasible : 0;
}

// --- stoft dataset kicks ---------------------------------------------------------------------

struct DatasetArgs {
  Flag count, seed, out;
};

int run_dataset_kicks(const DatasetArgs& a) {
  const int count = a.count.given() ? int(integer_flag(a.count, 1, 1'000'000)) : 200;
  std::uint64_t seed = 1;
  if (a.seed.given()) {
    const char* end = a.seed.value.data() + a.seed.value.size();
    auto [ptr, ec] = std::from_chars(a.seed.value.data(), end, seed);
    if (ec != std::errc() || ptr != end) {
      refuse(a.seed.name(), "expected a non-negative integer, got '" + a.seed.value + "'");
    }
  }
  nlohmann::json dataset;
  std::string why;
  if (!stoft::cli::generate_kick_dataset(count, seed, &dataset, &why)) refuse("dataset kicks", why);
  const std::string text = stoft::cli::kick_dataset_text(dataset);
  std::ofstream out(a.out.value, std::ios::binary | std::ios::trunc);
  if (!out) refuse(a.out.name(), "cannot write '" + a.out.value + "': " + std::strerror(errno));
  out << text;
  out.close();
  if (!out) refuse(a.out.name(), "cannot write '" + a.out.value + "'");
  return 0;
}

int run(int argc, char** argv) {
  if (const std::string why = stoft::planners::detail::sample_kernels_request_problem();
      !why.empty()) {
    throw BadInput{why};
  }
  CLI::App app{"stoft: STOFT swing-foot planning (kicks and walking swings) for a 5-DoF biped"};
  app.require_subcommand(1);

  PlanArgs plan_args;
  CLI::App* plan = app.add_subcommand(
      "plan",
      "Plan one kick (or walking swing) and print it as one JSON object. Positions are in the "
      "kicking (right) leg's hip frame: x forward, y left, z up; metres, m/s, m/s^2. Exit code "
      "0 feasible, 1 infeasible/failed (JSON still printed), 2 bad input.");
  add_plan_options(plan, plan_args);

  CLI::App* solvers = app.add_subcommand("solvers", "List the solver backends, one per line");

  BenchArgs bench_args;
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks");
  bench->require_subcommand(1);
  CLI::App* bench_plan = bench->add_subcommand(
      "plan", "Solve a problem set many times per solver; print timing percentiles as JSON");
  add_flag(bench_plan, bench_args.solver, "--solver", "NAME[,NAME...]",
           "Solver, or a comma list (e.g. lbfgs,nlopt) interleaved per problem; default lbfgs");
  add_flag(bench_plan, bench_args.problems, "--problems", "FILE",
           "Problem set (default: datasets/kicks-200.json of the source tree)");
  add_flag(bench_plan, bench_args.repeats, "--repeats", "N",
           "Solves per problem and solver (default: enough for 2000 solves per solver)");

  BenchMpcArgs bench_mpc_args;
  CLI::App* bench_mpc = bench->add_subcommand(
      "mpc",
      "Solve the recorded SRB MPC QPs (seeded generator, control/mpc_scenarios.h) with the "
      "in-tree QP and Ipopt in one run; print timing percentiles, their ratio and the largest "
      "solution difference as JSON");
  add_flag(bench_mpc, bench_mpc_args.count, "--count", "N",
           "MPC states per scenario (stand, single-left/right, walk, walk-turn, push); default 20");
  add_flag(bench_mpc, bench_mpc_args.seed, "--seed", "SEED", "Generator seed (default 1)");
  add_flag(bench_mpc, bench_mpc_args.repeats, "--repeats", "N",
           "Timed in-tree solves per QP (default 20)");
  add_flag(bench_mpc, bench_mpc_args.ipopt_repeats, "--ipopt-repeats", "N",
           "Timed Ipopt solves per QP (default 2)");

  DatasetArgs dataset_args;
  CLI::App* dataset = app.add_subcommand("dataset", "Generate problem sets");
  dataset->require_subcommand(1);
  CLI::App* kicks = dataset->add_subcommand(
      "kicks", "Seeded set of varied kick problems (the generator of datasets/kicks-200.json)");
  add_flag(kicks, dataset_args.count, "--count", "N", "Number of problems (default 200)");
  add_flag(kicks, dataset_args.seed, "--seed", "SEED", "Seed of std::mt19937_64 (default 1)");
  add_flag(kicks, dataset_args.out, "--out", "FILE", "Output file (JSON)").option->required();

  stoft::cli::CalibrateCommand calibrate(app);  // cli/calibrate_command.h
  stoft::cli::CompareCommand compare(app, *dataset);  // cli/compare_command.h
  stoft::cli::LabKickLogsCommand lab_kick_logs(*dataset);  // cli/lab_kick_logs_command.h
  stoft::cli::SimCommand sim(app);              // cli/sim_command.h
  stoft::cli::SweepCommand sweep(app);          // cli/sweep_command.h
  stoft::cli::MergeCommand merge(app);          // cli/sweep_command.h
  stoft::cli::FramesCommand frames(app);        // cli/frames_command.h
  stoft::cli::PerceiveCommand perceive(app);    // cli/perceive_command.h

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help: usage on stdout, exit 0
    std::cerr << "stoft: " << one_line(e.what()) << " (see --help)\n";
    return kExitBadInput;
  }

  if (plan->parsed()) return run_plan(plan_args);
  if (solvers->parsed()) {
    for (const auto& name : stoft::solvers::backend_names()) std::cout << name << '\n';
    return 0;
  }
  if (bench_plan->parsed()) return run_bench_plan(bench_args);
  if (bench_mpc->parsed()) return run_bench_mpc(bench_mpc_args);
  if (kicks->parsed()) return run_dataset_kicks(dataset_args);
  if (calibrate.parsed()) return calibrate.run(std::cout, std::cerr);
  if (compare.parsed()) return compare.run();
  if (lab_kick_logs.parsed()) return lab_kick_logs.run();
  if (sim.parsed()) return sim.run();
  if (sweep.parsed()) return sweep.run();
  if (merge.parsed()) return merge.run();
  if (frames.parsed()) return frames.run();
  if (perceive.parsed()) return perceive.run();
  return kExitBadInput;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const BadInput& e) {
    std::cerr << "stoft: " << one_line(e.message) << '\n';
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "stoft: internal error: " << one_line(e.what()) << '\n';
    return kExitInfeasible;
  }
}
