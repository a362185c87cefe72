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
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>
#include <glog/logging.h>
#include <nlohmann/json.hpp>

#include "stoft/reports/atomic_output.h"
#include "stoft/reports/bench.h"
#include "stoft/reports/command_config.h"
#include "stoft/reports/comparison_report.h"
#include "stoft/reports/config_record.h"
#include "command_support.h"
#include "calibrate_command.h"
#include "compare_command.h"
#include "config_command.h"
#include "frames_command.h"
#include "stoft/reports/kick_dataset.h"
#include "kick_report_command.h"
#include "lab_kick_logs_command.h"
#include "mpc_phases.h"
#include "perceive_command.h"
#include "plan_grid.h"
#include "stoft/reports/problem_io.h"
#include "runtime_report_command.h"
#include "sim_command.h"
#include "sweep_command.h"
#include "stoft/model/assets.h"
#include "stoft/planners/stoft.h"
#include "stoft/solvers/registry.h"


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
// The vector unit of the planner's sample passes for `plan` and `bench plan`, from the
// environment variable STOFT_SAMPLE_KERNELS (baseline or avx2; unset: the best the CPU has).
// The plans are the same with any; the variable exists to time one against the other.
stoft::planners::VectorUnit g_vector_unit = stoft::planners::VectorUnit::automatic;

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

using stoft::cli::add_flag;
using stoft::cli::Flag;

Eigen::Vector3d vector_flag(const Flag& f) {
  Eigen::Vector3d v;
  if (!stoft::reports::parse_vector3(f.value, &v)) {
    refuse(f.name(), "expected 3 comma-separated finite numbers, got '" + f.value + "'");
  }
  return v;
}

double number_flag(const Flag& f) {
  double x = 0.0;
  if (!stoft::reports::parse_finite(f.value, &x)) {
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

// The most trajectory states `plan --samples` prints: every 0.1 ms of a 2 s swing, about 4 MB
// of JSON (a million took 85 s and 1.25 GB).
constexpr long long kMaxSamples = 20'000;
// A plan takes well under a millisecond with the penalty backends and seconds at worst with the
// hard-constrained ones; the budget bounds what a pathological spec can cost.
constexpr double kDefaultPlanTimeLimit = 10.0;
constexpr double kMaxPlanTimeLimit = 3600.0;

struct PlanArgs {
  Flag kick_pos, kick_vel, start_pos, foothold, solver, samples, problem, config;
  Flag v_max, a_max, t_max, rho, extra_waypoints, mode, time_limit, out;
  std::vector<std::string> grid, sets;  // cli/plan_grid.h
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
  add_flag(app, a.config, "--config", "FILE",
           "The same as --problem (the problem's keys are plan's configuration; a plan's own "
           "JSON output reruns it): --set and the flags override it");
  add_flag(app, a.v_max, "--v-max", "M/S", "Foot speed limit (m/s)");
  add_flag(app, a.a_max, "--a-max", "M/S^2", "Foot acceleration limit (m/s^2)");
  add_flag(app, a.t_max, "--t-max", "S", "Bound on each segment duration (s)");
  add_flag(app, a.rho, "--rho", "RHO", "Time weight rho of the cost (per second of swing)");
  add_flag(app, a.extra_waypoints, "--extra-waypoints", "N",
           "Free waypoints inserted inside each of the two segments");
  add_flag(app, a.time_limit, "--time-limit", "S",
           "Wall-time budget of the whole plan, all solves together (s, in (0, " +
               std::to_string(int(kMaxPlanTimeLimit)) + "]; default " +
               std::to_string(int(kDefaultPlanTimeLimit)) +
               "): when it runs out the plan so far is returned and checked");
  app->add_option("--set", a.sets,
                  "KEY=VALUE over the problem (its dotted keys, as in the output's \"problem\": "
                  "rho, limits.v_max, kick_pos=X,Y,Z, ...; repeatable): over --problem, under "
                  "the flags")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  app->add_option("--grid", a.grid,
                  "KEY=V1,V2,... or KEY=START:STOP:STEP over a problem key (vectors: "
                  "X,Y,Z;X,Y,Z); repeatable: plans every cell of the Cartesian product and "
                  "writes one CSV row per cell (status, durations, cost, solve time) to --out")
      ->type_name("KEY=VALUES")
      ->allow_extra_args(false);
  add_flag(app, a.out, "--out", "FILE.csv", "With --grid: the CSV file to write");
  add_flag(app, a.mode, "--mode", "kick|walk",
           "kick (default: the paper's 3.5 m/s toe kick, ball 0.3 m ahead) or walk (default: a "
           "0.2 m forward step, 0.08 m apex)");
}


// What a plan's record (its JSON output, or a --grid CSV's sidecar FILE.csv.config.json) holds
// beside its problem, which `--config RECORD` reruns with unless a flag says otherwise.
struct PlanRecord {
  std::optional<std::string> solver;      // "solver"
  std::optional<double> time_limit_s;     // "solver_options": {"time_limit_s"}
  std::vector<std::string> grid;          // "grid": the --grid texts of a sidecar
};

// The record's fields beside "problem" into *record; a wrong type is refused naming the field.
void read_plan_record(const nlohmann::json& document, PlanRecord* record) {
  const std::string flag = "--config";
  if (document.contains("solver")) {
    const auto& v = document["solver"];
    if (!v.is_string() || stoft::solvers::find_backend(v.get<std::string>()) == nullptr) {
      refuse(flag, "solver: expected one of " + joined(stoft::solvers::backend_names()));
    }
    record->solver = v.get<std::string>();
  }
  if (document.contains("solver_options") && document["solver_options"].is_object() &&
      document["solver_options"].contains("time_limit_s")) {
    const auto& v = document["solver_options"]["time_limit_s"];
    if (!v.is_number() || !(v.get<double>() > 0.0) || v.get<double>() > kMaxPlanTimeLimit) {
      refuse(flag, "solver_options.time_limit_s: expected seconds in (0, " +
                       std::to_string(int(kMaxPlanTimeLimit)) + "]");
    }
    record->time_limit_s = v.get<double>();
  }
  if (document.contains("grid")) {
    const auto& v = document["grid"];
    if (!v.is_array()) refuse(flag, "grid: expected a list of KEY=VALUES texts");
    for (const auto& g : v) {
      if (!g.is_string()) refuse(flag, "grid: expected a list of KEY=VALUES texts");
      record->grid.push_back(g.get<std::string>());
    }
  }
}

// The problem: --problem or --config (the same keys; a plan's own record too, whose solver,
// time limit and grid go into *record) onto the default of `mode` (the file's own mode when
// none is given), or the default alone.
SwingSpec problem_file(const PlanArgs& a, const std::optional<SwingMode>& mode, PlanRecord* record) {
  SwingSpec spec = stoft::reports::default_spec(mode.value_or(SwingMode::kick));
  if (a.problem.given() && a.config.given()) {
    refuse("--config", "give --problem or --config, not both (they read the same keys)");
  }
  if (const Flag& file = a.config.given() ? a.config : a.problem; file.given()) {
    nlohmann::json document;
    std::string why;
    if (!stoft::reports::read_document(file.value, &document, &why)) refuse(file.name(), why);
    // A plan's own output holds its effective problem under "problem".
    if (a.config.given() && document.is_object() && document.contains("problem") &&
        document["problem"].is_object()) {
      read_plan_record(document, record);
      document = nlohmann::json(document["problem"]);
    }
    if (!stoft::cli::problem_from_document(document, mode, &spec, &why)) {
      refuse("problem file '" + file.value + "'", why);
    }
  }
  return spec;
}

// --set KEY=VALUE over the problem's keys (each key once): cli/plan_grid.h.
void apply_problem_sets(const std::vector<std::string>& sets, SwingSpec* spec) {
  std::string why;
  if (!stoft::cli::apply_problem_sets(sets, spec, &why)) throw BadInput{why};
}

// `stoft plan --grid`: every cell of the problem keys' product planned, one CSV row each, and
// the sidecar FILE.csv.config.json (the base problem, solver and grid) that reruns it.
int plan_grid_command(const PlanArgs& a, const std::vector<std::string>& grid, const SwingSpec& spec,
                      const stoft::solvers::Options& options) {
  std::string why;
  if (!a.out.given()) refuse("--grid", "needs --out FILE.csv");
  if (a.samples.given()) refuse("--samples", "not with --grid");
  std::vector<stoft::config::GridAxis> axes;
  double cells = 1.0;
  for (const auto& text : grid) {
    stoft::config::GridAxis axis;
    if (!stoft::cli::parse_plan_axis(text, &axis, &why)) throw BadInput{why};
    for (const auto& other : axes) {
      if (other.key == axis.key) refuse("--grid " + axis.key, "swept twice");
    }
    cells *= static_cast<double>(axis.values.size());
    axes.push_back(std::move(axis));
  }
  // A million plans is minutes with the penalty backends; more is several runs.
  if (cells > 1e6) refuse("--grid", "more than 1000000 cells");
  const std::string csv = stoft::cli::run_plan_grid(spec, options, axes);
  namespace reports = stoft::reports;
  const nlohmann::ordered_json record = {{"problem", reports::problem_to_json(spec)},
                                         {"solver", options.backend},
                                         {"solver_options", reports::solver_options_to_json(options)},
                                         {"grid", grid}};
  reports::AtomicFiles files;
  if (!files.stage(a.out.value, csv, &why) ||
      !files.stage(reports::config_sidecar(a.out.value), reports::config_text(record), &why) ||
      !files.commit(&why)) {
    refuse(a.out.name(), why);
  }
  std::cout << "plan: " << static_cast<long long>(cells) << " cells; " << a.out.value << '\n';
  return 0;
}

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
  options.time_limit_s = kDefaultPlanTimeLimit;
  if (a.time_limit.given()) {
    options.time_limit_s = positive_flag(a.time_limit);
    if (options.time_limit_s > kMaxPlanTimeLimit) {
      refuse(a.time_limit.name(), "must be in (0, " + std::to_string(int(kMaxPlanTimeLimit)) +
                                      "] s, got " + a.time_limit.value);
    }
  }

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
    extra_waypoints =
        int(integer_flag(a.extra_waypoints, 0, stoft::planners::kMaxExtraWaypoints));
  }

  PlanRecord record;
  SwingSpec spec = problem_file(a, mode, &record);
  if (record.solver && !a.solver.given()) options.backend = *record.solver;
  if (record.time_limit_s && !a.time_limit.given()) options.time_limit_s = *record.time_limit_s;
  apply_problem_sets(a.sets, &spec);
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
  spec.vector_unit = g_vector_unit;

  std::string why;
  if (const auto& grid = a.grid.empty() ? record.grid : a.grid; !grid.empty()) {
    return plan_grid_command(a, grid, spec, options);
  }
  if (a.out.given()) refuse(a.out.name(), "only with --grid");
  if (!spec.validate(&why)) throw BadInput{"invalid problem: " + in_user_terms(why)};

  const auto plan = stoft::planners::plan_swing(spec, options);
  if (plan.status == stoft::planners::PlanStatus::invalid_input) {
    throw BadInput{"invalid problem: " + in_user_terms(plan.reason)};
  }
  const auto report = stoft::reports::plan_to_json(spec, options, plan, samples);
  std::cout << report.dump(2, ' ', false, kReplaceInvalidUtf8) << '\n';
  return plan.ok() ? 0 : kExitInfeasible;
}

// --- stoft bench plan ------------------------------------------------------------------------

struct BenchArgs {
  Flag solver, problems, repeats;
  stoft::cli::ConfigFlags config;  // bench.* (stoft/reports/command_config.h)
};

std::string default_problem_set() { return stoft::model::asset_path("datasets/kicks-200.json"); }

int run_bench_plan(const BenchArgs& a) {
  stoft::reports::BenchPlanConfig settings;
  std::string why;
  if (a.config.given() &&
      !stoft::cli::load_config(a.config, stoft::reports::bench_plan_schema(), &settings, &why)) {
    throw BadInput{why};
  }
  std::vector<std::string> solvers = settings.bench.solvers;
  if (a.solver.given()) solvers = solver_list(a.solver);
  std::string path = settings.bench.problems.empty() ? default_problem_set() : settings.bench.problems;
  if (a.problems.given()) path = a.problems.value;
  long long repeats = settings.bench.repeats;
  if (a.repeats.given()) repeats = integer_flag(a.repeats, 1, 100'000);
  settings.bench = {path, solvers, static_cast<int>(repeats)};

  std::vector<stoft::reports::NamedProblem> problems;
  if (!stoft::reports::load_problem_set(path, &problems, &why)) refuse("--problems", why);
  if (problems.empty()) refuse("--problems", "'" + path + "' holds no problems");
  if (repeats == 0) {
    // Enough solves per backend for stable tail percentiles (p99 over >= 2000 samples).
    constexpr long long kMinSolves = 2000;
    const auto n = static_cast<long long>(problems.size());
    repeats = std::max(3LL, (kMinSolves + n - 1) / n);
  }
  // At most a million timed solves (a few minutes of L-BFGS on kicks-200).
  constexpr double kMaxBenchSolves = 1e6;
  if (static_cast<double>(problems.size()) * static_cast<double>(solvers.size()) *
          static_cast<double>(repeats) > kMaxBenchSolves) {
    refuse(a.repeats.name(), std::to_string(problems.size()) + " problems x " +
                                 std::to_string(solvers.size()) + " solvers x " +
                                 std::to_string(repeats) +
                                 " repeats is more than the 1000000 solves a bench may run");
  }

  const bool show_progress = ::isatty(STDERR_FILENO) != 0;
  auto progress = [show_progress](int done, int total) {
    if (!show_progress) return;
    std::fprintf(stderr, "\rbench plan: %d/%d problems", done, total);
    if (done == total) std::fprintf(stderr, "\n");
  };
  for (auto& problem : problems) problem.spec.vector_unit = g_vector_unit;
  const auto results = stoft::reports::run_plan_bench(problems, solvers, int(repeats), progress);

  const stoft::reports::BenchResult* reference = nullptr;
  for (const auto& r : results) {
    if (r.solver == "lbfgs") reference = &r;
  }
  nlohmann::json out;
  if (results.size() == 1) {
    out = stoft::reports::bench_result_to_json(results.front(), nullptr);
  } else {
    out = nlohmann::json{{"solvers", nlohmann::json::array()}};
    for (const auto& r : results) {
      out["solvers"].push_back(stoft::reports::bench_result_to_json(r, reference));
    }
  }
  out["problems_file"] = path;
  out["repeats"] = repeats;
  // The sampled penalties' vector kernels on this machine (the plans are the same with either).
  out["sample_kernels"] = std::string(stoft::planners::to_string(stoft::planners::resolve(g_vector_unit)));
  out["timing"] = "wall time of one plan_swing call; percentiles nearest-rank over all solves";
  stoft::reports::record_config(&out, stoft::reports::bench_plan_schema().to_tree(settings));
  std::cout << out.dump(2, ' ', false, kReplaceInvalidUtf8) << '\n';
  return 0;
}

// --- stoft bench mpc -------------------------------------------------------------------------

struct BenchMpcArgs {
  Flag count, seed, repeats, ipopt_every, sim_seconds, qp, out;
  stoft::cli::ConfigFlags config;  // bench_mpc.*, controller.*, mpc.* (stoft/reports/command_config.h)
};

// The 1, 5 and 15 minute load averages: the machine is shared, so timings travel with them.
nlohmann::json load_average() {
  std::ifstream in("/proc/loadavg");
  double one = 0.0, five = 0.0, fifteen = 0.0;
  if (!(in >> one >> five >> fifteen)) return nullptr;
  return nlohmann::json::array({one, five, fifteen});
}

// The defaults, --config, --set, then the flags (which win); every check run on the result.
stoft::reports::BenchMpcConfig bench_mpc_settings(const BenchMpcArgs& a) {
  stoft::reports::BenchMpcConfig settings;
  std::string why;
  if (a.config.given() &&
      !stoft::cli::load_config(a.config, stoft::reports::bench_mpc_schema(), &settings, &why)) {
    throw BadInput{why};
  }
  stoft::reports::BenchMpcSettings& b = settings.bench_mpc;
  if (a.count.given()) b.count = int(integer_flag(a.count, 1, 10'000));
  if (a.seed.given()) b.seed = std::uint64_t(integer_flag(a.seed, 0, 1LL << 53));
  if (a.repeats.given()) b.repeats = int(integer_flag(a.repeats, 1, 100'000));
  if (a.ipopt_every.given()) b.ipopt_every = int(integer_flag(a.ipopt_every, 1, 100'000));
  if (a.sim_seconds.given()) {
    b.sim_seconds = number_flag(a.sim_seconds);
    if (!(b.sim_seconds >= 0.0 && b.sim_seconds <= 60.0)) {
      refuse(a.sim_seconds.name(), "must be in [0, 60] s, got " + a.sim_seconds.value);
    }
  }
  if (a.qp.given()) {
    b.backends.clear();
    const auto known = stoft::solvers::qp_backend_names();
    std::size_t begin = 0;
    for (;;) {
      const std::size_t comma = a.qp.value.find(',', begin);
      const std::string name = a.qp.value.substr(begin, comma == std::string::npos ? comma : comma - begin);
      if (std::find(known.begin(), known.end(), name) == known.end()) {
        refuse(a.qp.name(), "unknown QP backend '" + name + "' (valid: " + joined(known) + ")");
      }
      b.backends.push_back(name);
      if (comma == std::string::npos) break;
      begin = comma + 1;
    }
  }
  // The flags' values through the table's checks (a backend twice, count x repeats).
  if (!stoft::reports::bench_mpc_schema().apply({}, &settings, &why)) {
    const std::string key = why.substr(0, why.find(':'));
    const Flag* flag = key == "bench_mpc.backends" ? &a.qp : key == "bench_mpc.seed" ? &a.seed : &a.repeats;
    refuse(flag->name(), why);
  }
  return settings;
}

int run_bench_mpc(const BenchMpcArgs& a) {
  const stoft::reports::BenchMpcConfig settings = bench_mpc_settings(a);
  const stoft::reports::BenchMpcSettings& b = settings.bench_mpc;
  // The report folder is made (and checked writable) before the minutes of measuring.
  stoft::reports::OutputFolder folder;
  std::string why;
  if (a.out.given() && !folder.create(a.out.value, &why)) refuse(a.out.name(), why);
  nlohmann::json out{{"load_average_before", load_average()}};
  const auto sets = stoft::cli::make_mpc_bench_sets(b.count, b.seed, b.sim_seconds, settings.options, &why);
  if (!sets) {
    std::cerr << "stoft: " << why << '\n';
    return 1;
  }
  const auto results =
      stoft::reports::run_mpc_bench(*sets, b.backends, b.repeats, b.ipopt_every, &why);
  if (results.empty() && !sets->empty()) {
    std::cerr << "stoft: " << why << '\n';
    return 1;
  }
  out["sets"] = stoft::reports::mpc_bench_to_json(results);
  out["load_average_after"] = load_average();
  out["backends"] = b.backends;
  out["per_scenario"] = b.count;
  out["seed"] = b.seed;
  out["repeats"] = b.repeats;
  out["ipopt_every"] = b.ipopt_every;
  out["sim_seconds"] = b.sim_seconds;
  out["timing"] =
      "one QpSolver::solve per sample, wall and thread CPU time; generated QPs cold (reset "
      "first), closed-loop sequences in order warm-started and replayed `repeats` times; "
      "in-tree backends interleaved per QP; each QP copied into a workspace (untimed) just "
      "before its solve, as the MPC hands over the QP it has just built; percentiles "
      "nearest-rank; previous_over_new = "
      "inhouse_dense / inhouse";
  const stoft::config::Json tree = stoft::reports::bench_mpc_schema().to_tree(settings);
  stoft::reports::record_config(&out, tree);
  std::cerr << stoft::reports::mpc_bench_table(results);
  const std::string json = out.dump(2, ' ', false, kReplaceInvalidUtf8);
  std::cout << json << '\n';
  if (a.out.given()) {
    // The command as given (every flag that was), so the report says how to make it again.
    std::string command = "stoft bench mpc";
    if (a.config.file_option->count() > 0) command += " --config " + a.config.file;
    for (const std::string& set : a.config.sets) command += " --set " + set;
    for (const Flag* f : {&a.count, &a.seed, &a.repeats, &a.ipopt_every, &a.sim_seconds, &a.qp, &a.out}) {
      if (f->given()) command += " " + f->name() + " " + f->value;
    }
    const auto machine = stoft::reports::machine_info();
    const std::string md = stoft::reports::mpc_bench_markdown(
        out, command, machine.cpu_model + " (" + std::to_string(machine.cores) + " cores)",
        stoft::reports::utc_now(),
        stoft::reports::configuration_line(a.out.value + "/" + stoft::reports::kConfigFile, "stoft bench mpc"));
    stoft::reports::AtomicFiles files;
    const std::string dir = a.out.value + "/";
    if (!files.stage(dir + "report.md", md, &why) || !files.stage(dir + "results.json", json + "\n", &why) ||
        !files.stage(dir + stoft::reports::kConfigFile, stoft::reports::config_text(tree), &why) ||
        !files.commit(&why)) {
      refuse(a.out.name(), why);
    }
    folder.keep();
  }
  // 1 when the first (timed) backend failed on any QP.
  for (const auto& r : results) {
    if (!r.backends.empty() && r.backends.front().failures > 0) return kExitInfeasible;
  }
  return 0;
}

// --- stoft dataset kicks ---------------------------------------------------------------------

struct DatasetArgs {
  Flag count, seed, out;
  stoft::cli::ConfigFlags config;  // dataset.* (stoft/reports/command_config.h)
};

int run_dataset_kicks(const DatasetArgs& a) {
  stoft::reports::KickDatasetConfig settings;
  std::string why;
  if (a.config.given() &&
      !stoft::cli::load_config(a.config, stoft::reports::kick_dataset_schema(), &settings, &why)) {
    throw BadInput{why};
  }
  // At most 100000 problems: about 100 MB of JSON, within what the problem readers accept.
  const int count = a.count.given() ? int(integer_flag(a.count, 1, 100'000)) : settings.dataset.count;
  std::uint64_t seed = settings.dataset.seed;
  if (a.seed.given()) {
    const char* end = a.seed.value.data() + a.seed.value.size();
    auto [ptr, ec] = std::from_chars(a.seed.value.data(), end, seed);
    if (ec != std::errc() || ptr != end) {
      refuse(a.seed.name(), "expected a non-negative integer, got '" + a.seed.value + "'");
    }
  }
  nlohmann::json dataset;
  if (!stoft::reports::generate_kick_dataset(count, seed, &dataset, &why)) refuse("dataset kicks", why);
  settings.dataset = {count, seed};
  stoft::reports::record_config(&dataset, stoft::reports::kick_dataset_schema().to_tree(settings));
  const std::string text = stoft::reports::kick_dataset_text(dataset);
  if (!stoft::reports::write_file_atomically(a.out.value, text, &why)) refuse(a.out.name(), why);
  return 0;
}

int run(int argc, char** argv) {
  if (const char* pick = std::getenv("STOFT_SAMPLE_KERNELS"); pick != nullptr && *pick != '\0') {
    using stoft::planners::VectorUnit;
    const std::optional<VectorUnit> unit = stoft::planners::parse_vector_unit(pick);
    if (!unit || *unit == VectorUnit::automatic) {
      throw BadInput{std::string("STOFT_SAMPLE_KERNELS: unknown value '") + pick +
                     "' (valid: baseline, or avx2 where the CPU has it)"};
    }
    if (!stoft::planners::vector_unit_available(*unit)) {
      throw BadInput{"STOFT_SAMPLE_KERNELS: this CPU has no AVX2 (valid: baseline)"};
    }
    g_vector_unit = *unit;
  }
  CLI::App app{"stoft: STOFT swing-foot planning (kicks and walking swings) for a 5-DoF biped"};
  app.require_subcommand(1);
  std::string asset_root;
  app.add_option("--assets", asset_root,
                 "Folder of the run-time assets, laid out as the source tree (model/assets/, "
                 "datasets/, runtime/config/); default: share/stoft beside the executable's bin/. "
                 "Give it before the subcommand")
      ->type_name("DIR");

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
           "Problem set (default: datasets/kicks-200.json under the asset root, see --assets)");
  add_flag(bench_plan, bench_args.repeats, "--repeats", "N",
           "Solves per problem and solver (default: enough for 2000 solves per solver; at most "
           "1000000 solves in all)");
  stoft::cli::add_config_flags(bench_plan, &bench_args.config, "bench");

  BenchMpcArgs bench_mpc_args;
  CLI::App* bench_mpc = bench->add_subcommand(
      "mpc",
      "Solve the SRB MPC's QPs of every phase (standing, walking, turning, pushed: the seeded "
      "generator of control/mpc_scenarios.h and closed-loop sequences recorded in the "
      "simulator) with every QP backend in one run; print per phase wall and CPU-time "
      "percentiles, the difference to Ipopt and the ratio to the previous in-tree solver as "
      "JSON (a table on stderr)");
  add_flag(bench_mpc, bench_mpc_args.count, "--count", "N",
           "MPC states per scenario (stand, single-left/right, walk, walk-turn, push); default 20");
  add_flag(bench_mpc, bench_mpc_args.seed, "--seed", "SEED", "Generator seed (default 1)");
  add_flag(bench_mpc, bench_mpc_args.repeats, "--repeats", "N",
           "Timed in-tree solves per QP (default 20; --count x --repeats at most 1000000)");
  add_flag(bench_mpc, bench_mpc_args.ipopt_every, "--ipopt-every", "K",
           "Ipopt (the accuracy reference) solves every K-th QP of each set once (default 1)");
  add_flag(bench_mpc, bench_mpc_args.sim_seconds, "--sim-seconds", "S",
           "Simulated seconds of each closed-loop phase (default 3; 0: generated QPs only)");
  add_flag(bench_mpc, bench_mpc_args.qp, "--qp", "NAME[,NAME...]",
           "QP backends, the first timed against inhouse_dense (default "
           "inhouse,inhouse_dense,ipopt)");
  add_flag(bench_mpc, bench_mpc_args.out, "--out", "DIR",
           "Also write DIR/report.md (per-phase verdicts against the bounds) and DIR/results.json "
           "(the committed one: reports/mpc-bench)");
  stoft::cli::add_config_flags(bench_mpc, &bench_mpc_args.config, "bench-mpc");

  DatasetArgs dataset_args;
  CLI::App* dataset = app.add_subcommand("dataset", "Generate problem sets");
  dataset->require_subcommand(1);
  CLI::App* kicks = dataset->add_subcommand(
      "kicks", "Seeded set of varied kick problems (the generator of datasets/kicks-200.json)");
  add_flag(kicks, dataset_args.count, "--count", "N", "Number of problems (default 200, at most 100000)");
  add_flag(kicks, dataset_args.seed, "--seed", "SEED", "Seed of std::mt19937_64 (default 1)");
  add_flag(kicks, dataset_args.out, "--out", "FILE", "Output file (JSON)").option->required();
  stoft::cli::add_config_flags(kicks, &dataset_args.config, "dataset");

  stoft::cli::CalibrateCommand calibrate(app);  // cli/calibrate_command.h
  stoft::cli::CompareCommand compare(app, *dataset);  // cli/compare_command.h
  stoft::cli::LabKickLogsCommand lab_kick_logs(*dataset);  // cli/lab_kick_logs_command.h
  stoft::cli::SimCommand sim(app);              // cli/sim_command.h
  stoft::cli::SweepCommand sweep(app);          // cli/sweep_command.h
  stoft::cli::MergeCommand merge(app);          // cli/sweep_command.h
  stoft::cli::FramesCommand frames(app);        // cli/frames_command.h
  stoft::cli::PerceiveCommand perceive(app);    // cli/perceive_command.h
  stoft::cli::ConfigCommand config(app);        // cli/config_command.h
  CLI::App* report = app.add_subcommand("report", "Generated reports");
  report->require_subcommand(1);
  stoft::cli::KickReportCommand report_kicks(*report);      // cli/kick_report_command.h
  stoft::cli::PaperReportCommand report_paper(*report);     // cli/kick_report_command.h
  stoft::cli::RuntimeReportCommand runtime_report(*report);  // cli/runtime_report_command.h

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help: usage on stdout, exit 0
    std::cerr << "stoft: " << one_line(e.what()) << " (see --help)\n";
    return kExitBadInput;
  }
  if (!asset_root.empty()) {
    std::error_code ec;
    if (!std::filesystem::is_directory(asset_root, ec)) {
      throw BadInput{"--assets: '" + asset_root + "' is not a folder"};
    }
    stoft::model::set_asset_root(asset_root);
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
  if (config.parsed()) return config.run();
  if (report_kicks.parsed()) return report_kicks.run();
  if (report_paper.parsed()) return report_paper.run();
  if (runtime_report.parsed()) return runtime_report.run(argv[0]);
  return kExitBadInput;
}

}  // namespace

// A report that did not reach stdout (a full disk, a closed pipe) is a failed run.
int finish(int code) {
  std::cout.flush();
  if (!std::cout || std::ferror(stdout) != 0 || std::fflush(stdout) != 0) {
    std::cerr << "stoft: cannot write to stdout: " << std::strerror(errno) << '\n';
    return code == 0 ? kExitInfeasible : code;
  }
  return code;
}

int main(int argc, char** argv) {
  // The Ceres fit behind `calibrate` reports through glog; stoft says what went wrong in one
  // line of its own, so glog keeps quiet short of a fatal error.
  FLAGS_minloglevel = google::GLOG_FATAL;
  try {
    return finish(run(argc, argv));
  } catch (const BadInput& e) {
    std::cerr << "stoft: " << one_line(e.message) << '\n';
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "stoft: internal error: " << one_line(e.what()) << '\n';
    return kExitInfeasible;
  }
}
