// Every bad input: exit code 2, exactly one stderr line naming the field, nothing on stdout.

#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "run_stoft.h"

namespace stoft::testing {
namespace {

struct BadInput {
  std::string name;
  std::vector<std::string> args;  // "{file}" is replaced by the path of `file_text`
  std::string field;              // must appear in the stderr line
  std::string file_name = "";
  std::string file_text = "";
};

void PrintTo(const BadInput& c, std::ostream* os) { *os << c.name; }

class BadInputTest : public ::testing::TestWithParam<BadInput> {};

TEST_P(BadInputTest, ExitsTwoWithOneLineNamingTheField) {
  const BadInput& c = GetParam();
  std::vector<std::string> args = c.args;
  if (!c.file_name.empty()) {
    const std::string path = write_file(c.file_name, c.file_text);
    for (auto& a : args) {
      if (a == "{file}") a = path;
    }
  }
  const RunResult r = run_stoft(args);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err_lines(), 1) << r.err;
  EXPECT_NE(r.err.find(c.field), std::string::npos) << "stderr: " << r.err;
}

const BadInput kFlagCases[] = {
    {"short_vector", {"plan", "--kick-pos", "1,2"}, "--kick-pos"},
    {"long_vector", {"plan", "--kick-pos", "0.3,0,-0.6,1"}, "--kick-pos"},
    {"empty_component", {"plan", "--start-pos", "0,,-0.69"}, "--start-pos"},
    {"word_in_vector", {"plan", "--foothold", "0.1,zero,-0.69"}, "--foothold"},
    {"nan_position", {"plan", "--kick-pos", "nan,0,-0.6"}, "--kick-pos"},
    {"inf_velocity", {"plan", "--kick-vel", "inf,0,0"}, "--kick-vel"},
    {"nan_limit", {"plan", "--v-max", "nan"}, "--v-max"},
    {"negative_v_max", {"plan", "--v-max=-1"}, "--v-max"},
    {"zero_a_max", {"plan", "--a-max", "0"}, "--a-max"},
    {"negative_t_max", {"plan", "--t-max", "-0.5"}, "--t-max"},
    {"negative_rho", {"plan", "--rho", "-1"}, "--rho"},
    {"samples_one", {"plan", "--samples", "1"}, "--samples"},
    {"samples_absurd", {"plan", "--samples", "1000000000"}, "--samples"},
    {"samples_fraction", {"plan", "--samples", "2.5"}, "--samples"},
    {"extra_waypoints_negative", {"plan", "--extra-waypoints", "-1"}, "--extra-waypoints"},
    {"extra_waypoints_too_many", {"plan", "--extra-waypoints", "50"}, "--extra-waypoints"},
    {"unknown_solver", {"plan", "--solver", "snopt"}, "--solver"},
    {"unknown_mode", {"plan", "--mode", "run"}, "--mode"},
    {"kick_speed_above_v_max", {"plan", "--kick-vel", "6,0,0"}, "kick_vel"},
    {"kick_speed_above_lowered_v_max", {"plan", "--v-max", "3"}, "kick_vel"},
    {"kick_point_outside_workspace", {"plan", "--kick-pos", "0.9,0,-0.3"}, "kick_pos"},
    {"kick_point_inside_other_leg", {"plan", "--kick-pos", "0.05,0.2,-0.55"}, "kick_pos"},
    {"kick_point_below_floor", {"plan", "--kick-pos", "0.3,0,-0.75"}, "kick_pos"},
    {"unknown_flag", {"plan", "--kick-speed", "3"}, "--kick-speed"},
    {"missing_flag_value", {"plan", "--samples"}, "--samples"},
    {"no_subcommand", {}, "subcommand"},
    {"unreadable_problem_file", {"plan", "--problem", "/nonexistent/x.yaml"}, "--problem"},
    {"unknown_bench_solver", {"bench", "plan", "--solver", "lbfgs,foo"}, "--solver"},
    {"bench_repeats_zero", {"bench", "plan", "--repeats", "0"}, "--repeats"},
    {"unreadable_problem_set", {"bench", "plan", "--problems", "/nonexistent.json"}, "--problems"},
    {"dataset_without_out", {"dataset", "kicks"}, "--out"},
    {"dataset_bad_count", {"dataset", "kicks", "--count", "0", "--out", "/tmp/x"}, "--count"},
};
INSTANTIATE_TEST_SUITE_P(Flags, BadInputTest, ::testing::ValuesIn(kFlagCases),
                         [](const auto& info) { return info.param.name; });

const std::vector<std::string> kPlanFile = {"plan", "--problem", "{file}"};

const BadInput kFileCases[] = {
    {"unknown_key", kPlanFile, "kick_speed: unknown key", "p.yaml", "kick_speed: 3\n"},
    {"unknown_nested_key", kPlanFile, "limits.vmax", "p.json", R"({"limits": {"vmax": 3}})"},
    {"unknown_capsule_key", kPlanFile, "other_leg[0].r", "p.yaml",
     "other_leg: [{a: [0, 0.2, 0], b: [0, 0.2, -0.7], r: 0.05}]\n"},
    {"missing_capsule_radius", kPlanFile, "other_leg[0].radius", "p.yaml",
     "other_leg: [{a: [0, 0.2, 0], b: [0, 0.2, -0.7]}]\n"},
    {"malformed_yaml", kPlanFile, "line 2", "p.yaml", "kick_pos: [0.3, 0, -0.6\nrho: 3\n"},
    {"malformed_json", kPlanFile, "line 3", "p.json",
     "{\n  \"rho\": 2000,\n  \"mode\" \"kick\"\n}"},
    {"wrong_type_vector", kPlanFile, "kick_vel", "p.yaml", "kick_vel: 3.5\n"},
    {"wrong_type_number", kPlanFile, "rho", "p.json", R"({"rho": "fast"})"},
    {"quoted_number_in_yaml", kPlanFile, "limits.v_max", "p.yaml", "limits: {v_max: \"5\"}\n"},
    {"short_vector_in_file", kPlanFile, "kick_pos", "p.json", R"({"kick_pos": [0.3, 0]})"},
    {"nan_in_yaml", kPlanFile, "kick_pos: expected a list of 3 finite numbers", "p.yaml", "kick_pos: [0.3, 0, .nan]\n"},
    {"inf_in_yaml", kPlanFile, "limits.a_max", "p.yaml", "limits: {a_max: .inf}\n"},
    {"fractional_integer", kPlanFile, "samples_per_piece", "p.yaml", "samples_per_piece: 8.5\n"},
    {"unknown_mode", kPlanFile, "mode", "p.yaml", "mode: run\n"},
    {"not_a_mapping", kPlanFile, "expected a mapping", "p.yaml", "- 1\n- 2\n"},
    {"non_positive_limit", kPlanFile, "limits.t_max", "p.yaml", "limits: {t_max: 0}\n"},
    {"negative_weight", kPlanFile, "weights.collision", "p.yaml", "weights: {collision: -1}\n"},
    {"kick_speed_above_v_max", kPlanFile, "kick_vel", "p.yaml", "kick_vel: [5.5, 0, 0]\n"},
    {"kick_point_outside_workspace", kPlanFile, "kick_pos", "p.yaml", "kick_pos: [0.5, 0, -0.7]\n"},
    {"start_inside_other_leg", kPlanFile, "start.p", "p.yaml", "start: {p: [0, 0.2, -0.69]}\n"},
    {"empty_file", kPlanFile, "expected a mapping", "p.yaml", ""},
    {"bad_problem_set_entry", {"bench", "plan", "--problems", "{file}"}, "problems[1]", "set.json",
     R"({"problems": [{"id": 1}, {"id": 2, "kick_vel": [9, 0, 0]}]})"},
};
INSTANTIATE_TEST_SUITE_P(ProblemFile, BadInputTest, ::testing::ValuesIn(kFileCases),
                         [](const auto& info) { return info.param.name; });

// The environment's one setting: a vector-kernel choice the program cannot honour is refused
// before anything runs, like a bad flag.
TEST(BadEnvironment, AnUnknownSampleKernelChoiceExitsTwoNamingTheVariable) {
  ASSERT_EQ(::setenv("STOFT_SAMPLE_KERNELS", "avx9000", 1), 0);
  const RunResult r = run_stoft({"plan"});
  ::unsetenv("STOFT_SAMPLE_KERNELS");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err_lines(), 1) << r.err;
  EXPECT_NE(r.err.find("STOFT_SAMPLE_KERNELS"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("avx9000"), std::string::npos) << r.err;

  // The portable choice is always honoured, with the same plan.
  ASSERT_EQ(::setenv("STOFT_SAMPLE_KERNELS", "baseline", 1), 0);
  const RunResult baseline = run_stoft({"plan"});
  ::unsetenv("STOFT_SAMPLE_KERNELS");
  const RunResult automatic = run_stoft({"plan"});
  ASSERT_EQ(baseline.exit_code, 0) << baseline.err;
  ASSERT_EQ(automatic.exit_code, 0) << automatic.err;
  // Identical but for the measured solve time.
  auto without_time = [](const std::string& out) {
    std::string kept;
    size_t from = 0;
    while (from < out.size()) {
      const size_t end = out.find('\n', from);
      const size_t length = end == std::string::npos ? std::string::npos : end - from + 1;
      const std::string line = out.substr(from, length);
      if (line.find("solve_time_us") == std::string::npos) kept += line;
      if (end == std::string::npos) break;
      from = end + 1;
    }
    return kept;
  };
  EXPECT_EQ(without_time(baseline.out), without_time(automatic.out));
}

}  // namespace
}  // namespace stoft::testing
