// `stoft_fuzz`: the long fuzz runs, printing their counts as JSON (exit 0 when every count that
// must be zero is zero, 1 otherwise, 2 on bad flags).
//   stoft_fuzz planner [--count N] [--seed S] [--solvers a,b] [--time-limit S]
//   stoft_fuzz parsers [--count N] [--seed S] [--scratch DIR]

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "fuzz.h"

namespace {

int usage(const std::string& why) {
  std::cerr << "stoft_fuzz: " << why
            << " (usage: stoft_fuzz planner|parsers [--count N] [--seed S] [--solvers a,b] "
               "[--time-limit S] [--scratch DIR])\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage("give planner or parsers");
  const std::string what = argv[1];
  long count = 100000;
  std::uint64_t seed = 1;
  std::vector<std::string> solvers = {"lbfgs", "nlopt"};
  double time_limit = 1.0;
  std::string scratch = std::filesystem::temp_directory_path().string();
  for (int i = 2; i + 1 < argc + 1; i += 2) {
    if (i + 1 >= argc) return usage(std::string(argv[i]) + ": missing value");
    const std::string flag = argv[i], value = argv[i + 1];
    char* end = nullptr;
    if (flag == "--count") {
      count = std::strtol(value.c_str(), &end, 10);
      if (*end != '\0' || count < 1) return usage("--count: expected a positive integer");
    } else if (flag == "--seed") {
      seed = std::strtoull(value.c_str(), &end, 10);
      if (*end != '\0') return usage("--seed: expected a non-negative integer");
    } else if (flag == "--time-limit") {
      time_limit = std::strtod(value.c_str(), &end);
      if (*end != '\0' || !(time_limit > 0.0)) return usage("--time-limit: expected seconds > 0");
    } else if (flag == "--solvers") {
      solvers.clear();
      std::size_t begin = 0;
      for (;;) {
        const std::size_t comma = value.find(',', begin);
        solvers.push_back(value.substr(begin, comma == std::string::npos ? comma : comma - begin));
        if (comma == std::string::npos) break;
        begin = comma + 1;
      }
    } else if (flag == "--scratch") {
      scratch = value;
    } else {
      return usage("unknown flag '" + flag + "'");
    }
  }
  const auto begin = std::chrono::steady_clock::now();
  nlohmann::json out;
  bool clean = true;
  if (what == "planner") {
    stoft::fuzz::PlannerFuzzOptions o;
    o.count = count;
    o.seed = seed;
    o.solvers = solvers;
    o.time_limit_s = time_limit;
    const auto c = stoft::fuzz::fuzz_planner(o);
    out = {{"specs", c.specs},
           {"converged", c.by_status[0]},
           {"feasible", c.by_status[1]},
           {"infeasible", c.by_status[2]},
           {"failed", c.by_status[3]},
           {"invalid_input", c.by_status[4]},
           {"exceptions", c.exceptions},
           {"non_finite_ok", c.non_finite_ok},
           {"non_finite_infeasible", c.non_finite_other},
           {"non_finite_failed", c.non_finite_failed},
           {"contradicted", c.contradicted},
           {"check_not_conservative", c.check_not_conservative},
           {"over_time", c.over_time},
           {"worst_time_s", c.worst_time_s},
           {"over_time_cpu", c.over_time_cpu},
           {"worst_cpu_time_s", c.worst_cpu_time_s},
           {"over_time_constrained", c.over_time_constrained},
           {"worst_time_constrained_s", c.worst_time_constrained_s},
           {"time_limit_s", time_limit},
           {"solvers", solvers},
           {"check_samples_per_piece", o.check_samples},
           {"reasons", c.reasons},
           {"examples", c.examples}};
    clean = c.exceptions == 0 && c.non_finite_ok == 0 && c.non_finite_other == 0 &&
            c.contradicted == 0 && c.check_not_conservative == 0 && c.over_time == 0;
  } else if (what == "parsers") {
    stoft::fuzz::ParserFuzzOptions o;
    o.count = count;
    o.seed = seed;
    o.scratch_dir = scratch;
    const auto c = stoft::fuzz::fuzz_parsers(o);
    out = {{"problem_files", c.problem_files},     {"refused_files", c.refused_files},
           {"numbers", c.numbers},                 {"refused_numbers", c.refused_numbers},
           {"kick_logs", c.kick_logs},             {"refused_kick_logs", c.refused_kick_logs},
           {"exceptions", c.exceptions},           {"bad_messages", c.bad_messages},
           {"non_finite_accepted", c.non_finite_accepted}, {"examples", c.examples}};
    clean = c.exceptions == 0 && c.bad_messages == 0 && c.non_finite_accepted == 0;
  } else {
    return usage("unknown run '" + what + "'");
  }
  out["seed"] = seed;
  out["wall_time_s"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  std::cout << out.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
  return clean ? 0 : 1;
}
