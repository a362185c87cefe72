// Hostile-input reproducers through the binary: each refusal exits 2 with one stderr line naming
// the field and leaves nothing on disk; what is accepted is bounded and its status honest.

#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_stoft.h"

namespace stoft::testing {
namespace {

// The files in the test's directory, but for the captured streams.
std::set<std::string> files_in(const std::string& dir) {
  std::set<std::string> names;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    const std::string name = std::filesystem::relative(entry.path(), dir).string();
    if (name != "stdout.txt" && name != "stderr.txt") names.insert(name);
  }
  return names;
}

struct Refusal {
  std::string name;
  std::vector<std::string> args;  // "{file}" becomes the path of file_text, "{dir}" test_dir()
  std::string field;              // must appear in the one stderr line
  std::string file_name = "";
  std::string file_text = "";
};

void PrintTo(const Refusal& c, std::ostream* os) { *os << c.name; }

class HostileInput : public ::testing::TestWithParam<Refusal> {};

TEST_P(HostileInput, ExitsTwoWithOneLineNamingTheFieldAndLeavesNothing) {
  const Refusal& c = GetParam();
  const std::string dir = test_dir();
  std::vector<std::string> args = c.args;
  std::string path;
  if (!c.file_name.empty()) path = write_file(c.file_name, c.file_text);
  for (auto& a : args) {
    if (a == "{file}") a = path;
    const auto at = a.find("{dir}");
    if (at != std::string::npos) a.replace(at, 5, dir);
  }
  const auto before = files_in(dir);
  const auto start = std::chrono::steady_clock::now();
  const RunResult r = run_stoft(args);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err_lines(), 1) << r.err;
  EXPECT_EQ(r.err.rfind("stoft: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(c.field), std::string::npos) << "stderr: " << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  EXPECT_EQ(files_in(dir), before) << "a refusal left files behind";
  EXPECT_LT(seconds, 20.0) << "a refusal must come quickly";
}

const std::vector<std::string> kPlanFile = {"plan", "--problem", "{file}"};

std::string alias_bomb() {
  // About 470 bytes that expand to 1e9 nodes.
  std::string text = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i < 9; ++i) {
    const std::string prev = std::string("*a").append(std::to_string(i - 1));
    const std::string name = std::to_string(i);
    text.append("a").append(name).append(": &a").append(name).append(" [");
    for (int k = 0; k < 10; ++k) text.append(k ? ", " : "").append(prev);
    text.append("]\n");
  }
  return text;
}

const Refusal kCases[] = {
    // Limits so extreme that the plan was NaN or the solve failed at its first point.
    {"t_max_tiny", {"plan", "--t-max=1e-300", "--samples", "3"}, "limits.t_max"},
    {"t_max_subnormal", {"plan", "--t-max=4.9e-324"}, "limits.t_max"},
    {"a_max_huge", {"plan", "--a-max", "1.7976931348623157e308"}, "limits.a_max"},
    {"v_max_huge", {"plan", "--v-max", "1e300"}, "limits.v_max"},
    {"a_max_tiny", {"plan", "--a-max", "1e-300"}, "limits.a_max"},
    {"v_max_tiny", {"plan", "--v-max", "1e-300"}, "limits.v_max"},
    {"rho_huge", {"plan", "--rho", "1e300"}, "rho"},
    // Crashes and bad error format in the readers.
    {"yaml_alias_recursion", kPlanFile, "x", "p.yaml", "x: &x [*x]\n"},
    {"yaml_alias_bomb", kPlanFile, "aliases", "p.yaml", alias_bomb()},
    {"int64_min", kPlanFile, "samples_per_piece", "p.yaml",
     "samples_per_piece: -9223372036854775808\n"},
    {"int64_min_says_the_value", kPlanFile, "-9223372036854775808", "p.yaml",
     "samples_per_piece: -9223372036854775808\n"},
    {"json_number_overflow", kPlanFile, "rho", "p.json", R"({"rho": 1e309})"},
    {"json_nested_overflow", kPlanFile, "limits.v_max", "p.json",
     R"({"limits": {"v_max": -1e309}})"},
    {"json_array_overflow", kPlanFile, "kick_pos[1]", "p.json", R"({"kick_pos": [0, 1e999, 0]})"},
    {"yaml_number_overflow", kPlanFile, "rho", "p.yaml", "rho: 1e309\n"},
    {"compare_problems_overflow",
     {"compare", "--problems", "{file}", "--solvers", "lbfgs", "--out", "{dir}/out"}, "rho",
     "set.json", R"({"problems": [{"rho": 1e309}]})"},
    {"bench_problems_overflow", {"bench", "plan", "--problems", "{file}"}, "rho", "set.json",
     R"([{"rho": 1e309}])"},
    {"json_duplicate_key", kPlanFile, "rho", "p.json", R"({"rho": -5, "rho": 100})"},
    {"json_nested_duplicate_key", kPlanFile, "limits.v_max", "p.json",
     R"({"limits": {"v_max": 3, "v_max": 4}})"},
    {"yaml_duplicate_key", kPlanFile, "rho", "p.yaml", "rho: -5\nrho: 100\n"},
    {"json_too_deep", kPlanFile, "nested deeper", "p.json", std::string(200, '[')},
    {"newline_in_solver_name",
     {"compare", "--solvers", "lbfgs\nfoo", "--out", "{dir}/out"}, "--solvers"},
    {"newline_in_key", kPlanFile, "unknown key", "p.json", R"({"a\nb": 1})"},
    // Unbounded work on accepted input is now refused.
    {"samples_million", {"plan", "--samples", "1000000"}, "--samples"},
    {"extra_waypoints_eight", {"plan", "--extra-waypoints", "8", "--solver", "ipopt"},
     "--extra-waypoints"},
    {"extra_waypoints_in_file", kPlanFile, "max_extra_waypoints", "p.yaml",
     "max_extra_waypoints: 8\n"},
    {"time_limit_zero", {"plan", "--time-limit", "0"}, "--time-limit"},
    {"time_limit_huge", {"plan", "--time-limit", "1e9"}, "--time-limit"},
    {"calibrate_million_kicks", {"calibrate", "--generate", "{dir}/logs.csv", "--kicks", "1000000"},
     "--kicks"},
    {"dataset_million", {"dataset", "kicks", "--count", "1000000", "--out", "{dir}/k.json"},
     "--count"},
    {"sweep_million_trials", {"sweep", "--trials", "1000000", "--out", "{dir}/out"}, "--trials"},
    // 181 angles x 1000 trials x 2 planners: each flag within its range, the product not.
    {"sweep_too_many_episodes",
     {"sweep", "--angles", "-90:90:1", "--trials", "1000", "--out", "{dir}/out"}, "--trials"},
    // 200 problems x 1 solver x 100000 repeats: within --repeats' range, over the total.
    {"compare_too_many_solves",
     {"compare", "--solvers", "lbfgs", "--repeats", "100000", "--out", "{dir}/out"}, "--repeats"},
    {"bench_plan_too_many_solves", {"bench", "plan", "--repeats", "100000"}, "--repeats"},
    {"bench_mpc_too_many_solves", {"bench", "mpc", "--count", "10000", "--repeats", "1000"},
     "--repeats"},
    {"assets_not_a_folder", {"--assets", "{dir}/none", "plan"}, "--assets"},
    // Outputs: a refusal after the output flags were read leaves no file.
    {"sim_log_then_bad_render",
     {"sim", "--scenario", "foot-kick", "--angle", "0", "--log", "{dir}/log.csv", "--render", "{dir}/frame.gif"},
     "--render"},
    {"robot_kick_log_then_bad_render",
     {"sim", "--scenario", "kick", "--angle", "0", "--log", "{dir}/log.csv", "--render", "{dir}/frame.gif"},
     "--render"},
    {"sim_log_into_missing_folder",
     {"sim", "--scenario", "foot-kick", "--angle", "0", "--log", "{dir}/missing/log.csv"}, "--log"},
};
INSTANTIATE_TEST_SUITE_P(Refusals, HostileInput, ::testing::ValuesIn(kCases),
                         [](const auto& info) { return info.param.name; });

TEST(HostileOutput, AFailedWriteToStdoutIsAnError) {
  const std::string command = std::string(STOFT_EXE) + " plan > /dev/full 2>/dev/null";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_NE(WEXITSTATUS(status), 0);
}

TEST(HostileOutput, ASweepThatCannotWriteOneFileWritesNone) {
  const std::string dir = test_dir();
  // success-rate.svg cannot be written: a folder holds its name.
  std::filesystem::create_directories(dir + "/out/success-rate.svg");
  const RunResult r = run_stoft({"sweep", "--angles", "0", "--trials", "1", "--planners",
                                 "baseline", "--out", dir + "/out"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err_lines(), 1) << r.err;
  EXPECT_NE(r.err.find("success-rate.svg"), std::string::npos) << r.err;
  std::set<std::string> left;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/out")) {
    left.insert(e.path().filename().string());
  }
  EXPECT_EQ(left, std::set<std::string>{"success-rate.svg"}) << "partial outputs were left";
}

TEST(HostileOutput, AFailedCeresFitPrintsOnlyStoftsLine) {
  const std::string dir = test_dir();
  const RunResult generated =
      run_stoft({"calibrate", "--generate", dir + "/logs.csv", "--kicks", "3"});
  ASSERT_EQ(generated.exit_code, 0) << generated.err;
  // Zero foot and incoming ball velocities: the impact fit's Jacobian is rank deficient, and
  // Ceres' covariance says so through glog unless the program silences it.
  std::istringstream in(read_file(dir + "/logs.csv"));
  std::ostringstream text;
  std::string line;
  std::getline(in, line);
  text << line << '\n';
  while (std::getline(in, line)) {
    std::stringstream row(line);
    int k = 0;
    for (std::string cell; std::getline(row, cell, ','); ++k) {
      text << (k > 0 ? "," : "") << (k >= 2 && k <= 7 ? std::string("0") : cell);
    }
    ASSERT_EQ(k, 13);
    text << '\n';
  }
  const std::string data = write_file("degenerate.csv", text.str());
  const RunResult r = run_stoft({"calibrate", "--data", data});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err_lines(), 1) << r.err;
  EXPECT_EQ(r.err.rfind("stoft: ", 0), 0u) << r.err;
}

TEST(HostilePlan, TheTimeBudgetBoundsASlowPlan) {
  // Four free waypoints per segment with the hard-constrained backend and a 0.5 s budget.
  const auto start = std::chrono::steady_clock::now();
  const RunResult r = run_stoft({"plan", "--solver", "ipopt", "--extra-waypoints", "4",
                                 "--time-limit", "0.5"});
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err;
  const auto plan = nlohmann::json::parse(r.out);
  EXPECT_LE(plan.at("solve_time_us").get<double>(), 0.5e6 + 0.2e6);
  EXPECT_LT(seconds, 10.0);
  EXPECT_EQ(plan.at("solver_options").at("time_limit_s").get<double>(), 0.5);
}

}  // namespace
}  // namespace stoft::testing
