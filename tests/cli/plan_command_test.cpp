// `stoft plan`, `stoft solvers` and --help as a user runs them.

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_stoft.h"

namespace stoft::testing {
namespace {

using nlohmann::json;

json parse_or_fail(const std::string& text) {
  json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  EXPECT_FALSE(j.is_discarded()) << "stdout is not one JSON value:\n" << text;
  return j;
}

TEST(PlanCommand, DefaultPrintsEveryRequiredKey) {
  const RunResult r = run_stoft({"plan"});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(r.err, "");
  const json j = parse_or_fail(r.out);
  ASSERT_TRUE(j.is_object());
  for (const char* key :
       {"status", "reason", "solver", "mode", "durations", "impact_time", "swing_time", "cost",
        "iterations", "evaluations", "solve_time_us", "max_speed", "max_accel", "min_clearance",
        "max_hip_distance", "min_floor_margin", "backswing", "termination", "problem"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_FALSE(j.contains("samples"));
  EXPECT_TRUE(j["status"] == "converged" || j["status"] == "feasible") << j["status"];
  EXPECT_EQ(j["solver"], "lbfgs");
  EXPECT_EQ(j["mode"], "kick");
  // The paper's toe kick is what runs with no flags.
  EXPECT_EQ(j["problem"]["kick_vel"], json::array({3.5, 0.0, 0.0}));
  EXPECT_GE(j["durations"].size(), 2u);
  EXPECT_GT(j["swing_time"].get<double>(), j["impact_time"].get<double>());
}

TEST(PlanCommand, SamplesSpanTheSwingFromTheStartState) {
  const RunResult r = run_stoft({"plan", "--samples", "5"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parse_or_fail(r.out);
  EXPECT_EQ(j["status"], "converged");
  ASSERT_TRUE(j.contains("samples"));
  const json& s = j["samples"];
  ASSERT_EQ(s.size(), 5u);
  EXPECT_EQ(s[0]["t"].get<double>(), 0.0);
  EXPECT_EQ(s[4]["t"].get<double>(), j["swing_time"].get<double>());
  const double dt = j["swing_time"].get<double>() / 4;
  for (int k = 0; k < 5; ++k) {
    EXPECT_NEAR(s[k]["t"].get<double>(), k * dt, 1e-12);
    for (const char* key : {"p", "v", "a"}) ASSERT_EQ(s[k][key].size(), 3u) << key;
  }
  const json& start = j["problem"]["start"];
  const json& foothold = j["problem"]["foothold"];
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(s[0]["p"][i].get<double>(), start["p"][i].get<double>(), 1e-9);
    EXPECT_NEAR(s[0]["v"][i].get<double>(), start["v"][i].get<double>(), 1e-9);
    EXPECT_NEAR(s[4]["p"][i].get<double>(), foothold["p"][i].get<double>(), 1e-9);
  }
}

TEST(PlanCommand, FlagsOverrideTheProblemFile) {
  const std::string file = write_file("kick.yaml",
                                      "kick_pos: [0.25, -0.05, -0.64]\n"
                                      "kick_vel: [2.0, 0.0, 0.0]\n"
                                      "limits: {a_max: 14.0}\n"
                                      "rho: 1500\n");
  const RunResult r = run_stoft({"plan", "--problem", file, "--kick-vel", "2.5,0.5,0", "--rho",
                                 "1800"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parse_or_fail(r.out);
  EXPECT_EQ(j["status"], "converged");
  const json& p = j["problem"];
  EXPECT_EQ(p["kick_vel"], json::array({2.5, 0.5, 0.0}));    // flag
  EXPECT_EQ(p["rho"], 1800.0);                                // flag
  EXPECT_EQ(p["kick_pos"], json::array({0.25, -0.05, -0.64}));  // file
  EXPECT_EQ(p["limits"]["a_max"], 14.0);                      // file
  EXPECT_EQ(p["limits"]["v_max"], 5.0);                       // default
}

TEST(PlanCommand, YamlAndJsonFilesGiveTheSamePlan) {
  const std::string yaml = write_file("p.yaml",
                                      "# a sideways kick\n"
                                      "mode: kick\n"
                                      "start: {p: [-0.05, 0.0, -0.69]}\n"
                                      "kick_pos: [0.28, -0.02, -0.65]\n"
                                      "kick_vel: [2.5, 1.0, 0.2]\n"
                                      "weights:\n"
                                      "  collision: 2.0e6\n"
                                      "samples_per_piece: 12\n");
  const std::string json_file = write_file("p.json", R"({
    "mode": "kick", "start": {"p": [-0.05, 0.0, -0.69]},
    "kick_pos": [0.28, -0.02, -0.65], "kick_vel": [2.5, 1.0, 0.2],
    "weights": {"collision": 2000000}, "samples_per_piece": 12})");
  // Neither extension: the loader must recognize the format from the content.
  const std::string yaml_noext = write_file("p_yaml", read_file(yaml));
  const std::string json_noext = write_file("p_json", read_file(json_file));

  std::vector<json> plans;
  for (const auto& file : {yaml, json_file, yaml_noext, json_noext}) {
    const RunResult r = run_stoft({"plan", "--problem", file, "--samples", "7"});
    ASSERT_EQ(r.exit_code, 0) << file << ": " << r.err;
    json j = parse_or_fail(r.out);
    EXPECT_EQ(j["status"], "converged") << file;
    j.erase("solve_time_us");  // the only field that may differ between two runs
    plans.push_back(std::move(j));
  }
  EXPECT_EQ(plans[0]["problem"]["samples_per_piece"], 12);
  EXPECT_EQ(plans[0]["problem"]["weights"]["collision"], 2e6);
  for (std::size_t i = 1; i < plans.size(); ++i) EXPECT_EQ(plans[0], plans[i]) << i;
}

TEST(PlanCommand, InfeasiblePlanStillPrintsItsJsonWithExitOne) {
  // Legal input (every limit positive, the kick speed below v_max) that no trajectory meets:
  // accelerating the foot to 4 m/s within a 0.05 s bound on each segment.
  const RunResult r = run_stoft({"plan", "--kick-vel", "4,0,0", "--t-max", "0.05"});
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  const json j = parse_or_fail(r.out);
  // The solver converged on a plan that breaks a limit: infeasible, naming the limit.
  EXPECT_EQ(j["status"], "infeasible");
  EXPECT_NE(j["reason"].get<std::string>().find("a_max"), std::string::npos) << j["reason"];
}

TEST(PlanCommand, WalkModeIsAccepted) {
  const RunResult r = run_stoft({"plan", "--mode", "walk"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parse_or_fail(r.out);
  EXPECT_EQ(j["mode"], "walk");
  EXPECT_EQ(j["status"], "converged");
}

TEST(PlanCommand, EveryBackendPlansTheDefaultKick) {
  // Every backend `stoft solvers` lists converges on the paper's toe kick, and the penalty and
  // the hard-constrained formulations agree on its objective within the 1 % bar.
  const RunResult listed = run_stoft({"solvers"});
  ASSERT_EQ(listed.exit_code, 0);
  std::vector<std::string> solvers;
  for (std::size_t from = 0, to; (to = listed.out.find('\n', from)) != std::string::npos; from = to + 1) {
    const std::string line = listed.out.substr(from, to - from);
    solvers.push_back(line.substr(0, line.find_first_of(" \t")));
  }
  ASSERT_EQ(solvers.size(), 6u) << listed.out;
  // `cost` is the objective plus any penalty, so comparing it is the stricter test.
  std::vector<double> costs;
  double reference = 0.0;
  for (const std::string& solver : solvers) {
    const RunResult r = run_stoft({"plan", "--solver", solver});
    EXPECT_EQ(r.exit_code, 0) << solver << ": " << r.err;
    const json j = parse_or_fail(r.out);
    EXPECT_EQ(j["solver"], solver);
    EXPECT_EQ(j["status"], "converged") << solver << ": " << j["reason"];
    costs.push_back(j["cost"].get<double>());
    if (solver == "ipopt-hard") reference = costs.back();
  }
  ASSERT_GT(reference, 0.0);
  for (std::size_t i = 0; i < solvers.size(); ++i) {
    EXPECT_GE(costs[i], reference * (1.0 - 1e-6)) << solvers[i] << ": below the constrained optimum";
    EXPECT_LE(costs[i], reference * 1.01) << solvers[i];
  }
}

TEST(SolversCommand, ListsTheBackendsOnePerLine) {
  const RunResult r = run_stoft({"solvers"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out.rfind("lbfgs\n", 0), 0u) << "the in-tree L-BFGS comes first:\n" << r.out;
  EXPECT_NE(r.out.find("\nnlopt\n"), std::string::npos) << r.out;
}

TEST(HelpFlag, PrintsUsageOnStdoutAndSucceeds) {
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"--help"}, {"plan", "--help"}, {"bench", "plan", "--help"}}) {
    const RunResult r = run_stoft(args);
    EXPECT_EQ(r.exit_code, 0) << args.back();
    EXPECT_NE(r.out.find("--help"), std::string::npos) << r.out;
    EXPECT_EQ(r.err, "");
  }
  EXPECT_NE(run_stoft({"plan", "--help"}).out.find("--kick-vel"), std::string::npos);
}

}  // namespace
}  // namespace stoft::testing
