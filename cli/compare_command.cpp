#include "compare_command.h"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <vector>

#include "stoft/reports/atomic_output.h"
#include "command_support.h"
#include "stoft/reports/command_config.h"
#include "stoft/reports/config_record.h"
#include "stoft/reports/comparison_report.h"
#include "stoft/reports/problem_io.h"
#include "stoft/reports/solver_comparison.h"
#include "stoft/model/assets.h"
#include "stoft/solvers/registry.h"


namespace stoft::cli {

// The libraries this command calls (stoft/reports/...).
using namespace stoft::reports;
namespace {

constexpr int kExitBadInput = 2;

// Timed repeats per problem and solver. Medians of 3 are stable to a few percent on this
// machine's kicks-200 run, and the percentiles pool 3 x 200 solves per solver; the whole run
// with every backend stays within a few minutes, most of it Ipopt's.
constexpr int kDefaultRepeats = 3;
// The most timed solves one comparison may run (problems x solvers x repeats): about 50 times
// the default run on kicks-200 with every backend.
constexpr double kMaxSolves = 200'000;

// A file of datasets/ under the asset root (stoft/model/assets.h).
std::string dataset_file(const std::string& name) { return model::asset_path("datasets/" + name); }

// A path as a reader of the report wants it: relative to the working directory when inside it.
std::string shown_path(const std::string& path) {
  std::error_code ec;
  const auto absolute = std::filesystem::absolute(path, ec);
  if (ec) return path;
  const auto relative = absolute.lexically_relative(std::filesystem::current_path(ec));
  if (ec || relative.empty() || *relative.begin() == "..") return path;
  return relative.string();
}

std::vector<std::string> solver_names(CLI::Option* option, const std::string& text) {
  std::vector<std::string> names;
  std::string known;
  for (const auto& n : solvers::backend_names()) known += (known.empty() ? "" : ", ") + n;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t end = std::min(text.find(',', begin), text.size());
    const std::string name = text.substr(begin, end - begin);
    if (solvers::find_backend(name) == nullptr) {
      throw Refusal{option->get_name() + ": unknown solver '" + name + "' (known: " + known + ")"};
    }
    if (std::find(names.begin(), names.end(), name) != names.end()) {
      throw Refusal{option->get_name() + ": solver '" + name + "' listed twice"};
    }
    names.push_back(name);
    begin = end + 1;
  }
  return names;
}

std::vector<NamedProblem> problem_set(CLI::Option* option, const std::string& path) {
  std::vector<NamedProblem> problems;
  std::string why;
  if (!load_problem_set(path, &problems, &why)) throw Refusal{option->get_name() + ": " + why};
  if (problems.empty()) throw Refusal{option->get_name() + ": '" + path + "' holds no problems"};
  return problems;
}

// "\r<what>: done/total" on a terminal, nothing otherwise.
std::function<void(int, int)> progress_display(const char* what) {
  if (::isatty(STDERR_FILENO) == 0) return {};
  return [what](int done, int total) {
    std::fprintf(stderr, "\r%s: %d/%d problems", what, done, total);
    if (done == total) std::fprintf(stderr, "\n");
  };
}

}  // namespace

CompareCommand::CompareCommand(CLI::App& app, CLI::App& dataset) {
  compare_ = app.add_subcommand(
      "compare",
      "Plan every problem of a set with every solver backend (interleaved, repeated for timing) "
      "and write a report: solver-comparison.md (tables per solver, findings), "
      "solver-comparison.csv (one row per problem and solver) and the figures solve-time.svg and "
      "cost-gap.svg. Cost gaps are against the hard-constrained reference optimum.");
  const std::string problems_help = "Problem set (default: datasets/kicks-200.json under the asset root, see --assets)";
  add_flag(compare_, problems_, "--problems", "FILE", problems_help);
  add_flag(compare_, solvers_, "--solvers", "NAME[,NAME...]",
      "Solvers to compare (default: every registered backend, see `stoft solvers`)");
  add_flag(compare_, reference_file_, "--reference", "FILE",
      "Reference optima from `stoft dataset reference` (default: "
      "datasets/kicks-200-reference.json under the asset root, when present)");
  add_flag(compare_, repeats_, "--repeats", "N",
      "Timed solves per problem and solver; the report uses their median (default " +
          std::to_string(kDefaultRepeats) + "; at most 200000 solves in all)");
  add_flag(compare_, out_dir_, "--out", "DIR",
      "Directory for the report, created if needed (default: reports/solver-comparison)");

  reference_ = dataset.add_subcommand(
      "reference",
      "Solve every problem of a set to its hard-constrained optimum (tight tolerances, the "
      "tightest that converges per problem) and write the per-problem objective, durations and "
      "status as JSON: the reference `stoft compare` measures cost gaps against");
  add_flag(reference_, reference_problems_, "--problems", "FILE", problems_help);
  add_flag(reference_, reference_solver_, "--solver", "NAME",
      "A backend that handles constraints (default ipopt-hard)");
  add_flag(reference_, reference_out_, "--out", "FILE", "Output file (JSON)");
  reference_out_.option->required();
  add_config_flags(compare_, &compare_config_, "compare");
  add_config_flags(reference_, &reference_config_, "reference");
}

bool CompareCommand::parsed() const { return compare_->parsed() || reference_->parsed(); }

int CompareCommand::run() const {
  try {
    return reference_->parsed() ? run_reference() : run_compare();
  } catch (const Refusal& refusal) {
    // A value echoed in the message may hold a line break; the refusal stays one line.
    std::string line = refusal.message;
    for (char& c : line) {
      if (c == '\n' || c == '\r') c = ' ';
    }
    std::cerr << "stoft: " << line << '\n';
    return kExitBadInput;
  }
}

int CompareCommand::run_compare() const {
  reports::CompareConfig settings;
  settings.compare.repeats = kDefaultRepeats;
  if (std::string why; compare_config_.given() &&
                       !load_config(compare_config_, reports::compare_schema(), &settings, &why)) {
    throw Refusal{why};
  }
  CompareSettings& s = settings.compare;
  std::vector<std::string> names = s.solvers.empty() ? solvers::backend_names() : s.solvers;
  if (given(solvers_.option)) names = solver_names(solvers_.option, solvers_.value);
  const int repeats =
      given(repeats_.option) ? bounded_integer(repeats_.option, repeats_.value, 1, 100'000) : s.repeats;
  std::string problems_path = s.problems.empty() ? dataset_file("kicks-200.json") : s.problems;
  if (given(problems_.option)) problems_path = problems_.value;
  const std::vector<NamedProblem> problems = problem_set(problems_.option, problems_path);
  const double solves = static_cast<double>(problems.size()) * static_cast<double>(names.size()) * repeats;
  if (solves > kMaxSolves) {
    throw Refusal{"--repeats: " + std::to_string(problems.size()) + " problems x " +
                  std::to_string(names.size()) + " solvers x " + std::to_string(repeats) +
                  " repeats is more than the " + std::to_string(static_cast<long>(kMaxSolves)) +
                  " solves a comparison may run"};
  }

  ReferenceSet references;
  std::string reference_path;
  if (given(reference_file_.option)) {
    reference_path = reference_file_.value;
  } else if (!s.reference.empty()) {
    reference_path = s.reference;
  } else {
    std::error_code ec;
    const std::string fallback = dataset_file("kicks-200-reference.json");
    if (std::filesystem::exists(fallback, ec)) reference_path = fallback;
  }
  if (!reference_path.empty()) {
    std::string why;
    if (!load_reference_set(reference_path, &references, &why)) {
      throw Refusal{reference_file_.option->get_name() + ": " + why};
    }
  }

  const std::filesystem::path out_dir = given(out_dir_.option) ? out_dir_.value : s.out;
  OutputFolder folder;
  {
    std::string why;
    if (!folder.create(out_dir.string(), &why)) throw Refusal{out_dir_.option->get_name() + ": " + why};
  }

  RunContext context;
  context.problems_file = shown_path(problems_path);
  context.reference_file = reference_path.empty() ? "" : shown_path(reference_path);
  context.reference_settings = references.settings;
  std::string solver_list;
  for (const auto& n : names) solver_list += (solver_list.empty() ? "" : ",") + n;
  context.command_line = "stoft compare --problems " + context.problems_file + " --solvers " +
                         solver_list +
                         (reference_path.empty() ? "" : " --reference " + context.reference_file) +
                         " --repeats " + std::to_string(repeats) + " --out " +
                         shown_path(out_dir.string());
  context.machine = machine_info();
  context.load_start = load_average();
  context.date_utc = utc_now();

  const auto begin = std::chrono::steady_clock::now();
  const Comparison comparison = run_comparison(problems, names, references.entries, repeats,
                                               progress_display("compare"));
  context.elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  context.load_end = load_average();

  const std::vector<SolverSummary> summaries = summarize(comparison);
  // The five files or none (cli/atomic_output.h); config.json is the effective tree that
  // reruns the comparison (its paths as the report shows them).
  s = {context.problems_file, names, context.reference_file, repeats, shown_path(out_dir.string())};
  context.config_line = reports::configuration_line(
      shown_path((out_dir / reports::kConfigFile).string()), "stoft compare");
  std::vector<std::pair<std::string, std::string>> files = {
      {(out_dir / "solver-comparison.csv").string(), comparison_csv(comparison)},
      {(out_dir / kSolveTimeFigure).string(), solve_time_svg(comparison)},
      {(out_dir / kCostGapFigure).string(), cost_gap_svg(comparison)},
      {(out_dir / "solver-comparison.md").string(),
       comparison_markdown(comparison, summaries, context)},
      {(out_dir / reports::kConfigFile).string(),
       reports::config_text(reports::compare_schema().to_tree(settings))}};
  write_texts(out_dir_.option, files);
  folder.keep();
  return 0;
}

int CompareCommand::run_reference() const {
  reports::ReferenceConfig tree;
  std::string why;
  if (reference_config_.given() &&
      !load_config(reference_config_, reports::reference_schema(), &tree, &why)) {
    throw Refusal{why};
  }
  ReferenceSettings& settings = tree.reference;
  if (given(reference_solver_.option)) settings.solver = reference_solver_.value;
  if (!settings.validate(&why)) {
    throw Refusal{reference_solver_.option->get_name() + ": " + why.substr(why.find(':') + 2)};
  }
  std::string problems_path = tree.problems.empty() ? dataset_file("kicks-200.json") : tree.problems;
  if (given(reference_problems_.option)) problems_path = reference_problems_.value;
  const std::vector<NamedProblem> problems = problem_set(reference_problems_.option, problems_path);

  const auto progress = progress_display("dataset reference");
  std::vector<ReferenceEntry> entries;
  for (std::size_t i = 0; i < problems.size(); ++i) {
    entries.push_back(solve_reference(problems[i], settings));
    if (progress) progress(static_cast<int>(i + 1), static_cast<int>(problems.size()));
  }
  write_text(reference_out_.option, reference_out_.value,
             reference_set_text(shown_path(problems_path), settings, entries));
  return 0;
}

}  // namespace stoft::cli
