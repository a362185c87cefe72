// `stoft bench plan` on a small problem set; `stoft bench mpc` on a small recorded QP set.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>

#include "stoft/reports/bench.h"
#include "run_stoft.h"

namespace stoft::testing {
namespace {

using nlohmann::json;

std::string small_set() {
  return write_file("small.json", R"({"problems": [
    {"id": "toe"},
    {"id": "slow", "kick_pos": [0.25, 0.0, -0.64], "kick_vel": [1.0, 0.0, 0.0]},
    {"id": "lofted", "kick_pos": [0.3, -0.05, -0.62], "kick_vel": [2.5, 0.5, 0.5]}]})");
}

// Problem 13 of datasets/kicks-200.json: a 4 m/s lofted kick 0.15 m ahead of the hip, which two
// pieces cannot plan within a_max (the constrained reference agrees), next to the default toe
// kick, which they can.
std::string refined_set() {
  return write_file("refined.json", R"({"problems": [
    {"id": "toe"},
    {"id": "13", "kick_pos": [0.1505, 0.0252, -0.5907], "kick_vel": [3.8397, 0.4647, 1.0003]}]})");
}

void expect_bench_keys(const json& j, int problems, int solves) {
  for (const char* key : {"solver", "problems", "solves", "success_rate", "median_us", "p90_us",
                          "p99_us", "mean_iterations", "mean_evaluations"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["problems"], problems);
  EXPECT_EQ(j["solves"], solves);
  // Every problem of these small sets plans (each is planned by `stoft plan` in its own tests).
  EXPECT_EQ(j["success_rate"].get<double>(), 1.0) << j["solver"];
  EXPECT_GT(j["median_us"].get<double>(), 0.0);
  EXPECT_LE(j["median_us"].get<double>(), j["p90_us"].get<double>());
  EXPECT_LE(j["p90_us"].get<double>(), j["p99_us"].get<double>());
  // The planning thread's CPU time over each call is at most its wall time (one thread) plus
  // the two CPU-clock reads around it (system calls of a few microseconds), so every order
  // statistic is too; a unit slip (ms for us) or another thread's time would break it.
  for (const char* p : {"median", "p99", "max"}) {
    const std::string cpu = std::string("cpu_") + p + "_us", wall = std::string(p) + "_us";
    ASSERT_TRUE(j.contains(cpu)) << cpu;
    EXPECT_GT(j[cpu].get<double>(), 0.0) << cpu;
    EXPECT_LE(j[cpu].get<double>(), 1.05 * j[wall].get<double>() + 10.0) << cpu;
  }
}

TEST(BenchCommand, PrintsTheSummaryKeys) {
  const RunResult r = run_stoft({"bench", "plan", "--repeats", "1", "--problems", small_set()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "") << "progress goes to a terminal only";
  const json j = json::parse(r.out);
  EXPECT_EQ(j["solver"], "lbfgs");
  expect_bench_keys(j, 3, 3);
  // Which vector unit ran the sample passes (planners/vector_unit.h).
  ASSERT_TRUE(j.contains("sample_kernels"));
  EXPECT_TRUE(j["sample_kernels"] == "avx2" || j["sample_kernels"] == "baseline") << j["sample_kernels"];
}

TEST(BenchCommand, ComparesSolversInOneRun) {
  const RunResult r = run_stoft(
      {"bench", "plan", "--repeats", "2", "--solver", "lbfgs,nlopt", "--problems", small_set()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j["solvers"].size(), 2u);
  EXPECT_EQ(j["solvers"][0]["solver"], "lbfgs");
  EXPECT_EQ(j["solvers"][1]["solver"], "nlopt");
  for (const json& s : j["solvers"]) {
    expect_bench_keys(s, 3, 6);
    EXPECT_TRUE(s.contains("ratio_to_lbfgs"));
  }
  EXPECT_EQ(j["solvers"][0]["ratio_to_lbfgs"], 1.0);
}

TEST(BenchCommand, SplitsTheTwoPiecePlansFromTheRefinedOnes) {
  const RunResult r = run_stoft({"bench", "plan", "--repeats", "2", "--problems", refined_set()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["refined_problems"], 1);
  EXPECT_GT(j["two_piece_median_us"].get<double>(), 0.0);
  EXPECT_GT(j["refined_median_us"].get<double>(), 0.0);
  EXPECT_LE(j["two_piece_median_us"].get<double>(), j["two_piece_p99_us"].get<double>());
  // The whole set's extremes bound each class's.
  EXPECT_LE(j["refined_median_us"].get<double>(), j["max_us"].get<double>());
}

// The slowest list holds every problem of a small set, slowest first by its median over the
// repeats, with the plan it made: the refined kick with its free waypoint, the toe kick with
// none. (Which one is slower is a measurement, so the test checks the order, not the winner.)
TEST(BenchCommand, NamesTheSlowestProblems) {
  const RunResult r = run_stoft({"bench", "plan", "--repeats", "3", "--problems", refined_set()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j["slowest"].size(), 2u);
  EXPECT_GE(j["slowest"][0]["median_us"].get<double>(), j["slowest"][1]["median_us"].get<double>());
  std::map<std::string, json> by_id;
  for (const json& p : j["slowest"]) by_id[p["id"].get<std::string>()] = p;
  ASSERT_EQ(by_id.count("13"), 1u);
  ASSERT_EQ(by_id.count("toe"), 1u);
  EXPECT_EQ(by_id["13"]["extra_waypoints"], 1);
  EXPECT_EQ(by_id["toe"]["extra_waypoints"], 0);
  for (const auto& [id, p] : by_id) {
    EXPECT_GT(p["evaluations"].get<int>(), 0) << id;
    EXPECT_GT(p["median_us"].get<double>(), 0.0) << id;
    EXPECT_LE(p["median_us"].get<double>(), j["max_us"].get<double>()) << id;
  }
}

TEST(BenchPercentile, NearestRank) {
  std::vector<double> v;
  for (int i = 100; i >= 1; --i) v.push_back(i);
  EXPECT_EQ(reports::percentile(v, 50), 50.0);
  EXPECT_EQ(reports::percentile(v, 90), 90.0);
  EXPECT_EQ(reports::percentile(v, 99), 99.0);
  EXPECT_EQ(reports::percentile(v, 100), 100.0);
  EXPECT_EQ(reports::percentile({7.0}, 99), 7.0);
  EXPECT_EQ(reports::percentile({}, 50), 0.0);
}

// Every phase from the generator and (0.3 simulated seconds) from the closed loop, every
// backend on the same QPs, the in-tree solvers equal to Ipopt within 1e-6 relative.
TEST(BenchCommand, MpcTimesEveryQpBackendPerPhase) {
  const RunResult r = run_stoft(
      {"bench", "mpc", "--count", "1", "--repeats", "2", "--sim-seconds", "0.3", "--ipopt-every", "10"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  std::map<std::string, int> generated, closed_loop;
  for (const json& set : j["sets"]) {
    const std::string phase = set["phase"];
    const int qps = set["qps"];
    (set["source"] == "generated" ? generated : closed_loop)[phase] = qps;
    ASSERT_EQ(set["backends"].size(), 3u);
    EXPECT_EQ(set["backends"][0]["backend"], "inhouse");
    EXPECT_EQ(set["backends"][1]["backend"], "inhouse_dense");
    EXPECT_EQ(set["backends"][2]["backend"], "ipopt");
    EXPECT_EQ(set["backends"][0]["solves"], 2 * qps) << phase;
    EXPECT_EQ(set["backends"][2]["solves"], (qps + 9) / 10) << phase;  // every 10th
    for (int b = 0; b < 2; ++b) {
      EXPECT_EQ(set["backends"][b]["failures"], 0) << phase;
      EXPECT_LT(set["backends"][b]["max_difference_to_ipopt"].get<double>(), 1e-6) << phase;
      EXPECT_LE(set["backends"][b]["median_us"].get<double>(),
                set["backends"][b]["p99_us"].get<double>());
    }
    EXPECT_GT(set["previous_over_new"]["cpu_median"].get<double>(), 0.0) << phase;
  }
  EXPECT_EQ(generated["standing"], 1);
  EXPECT_EQ(generated["single"], 2);  // left and right
  EXPECT_EQ(generated["walking"], 1);
  EXPECT_EQ(generated["pushed"], 1);
  // 0.3 s at 100 Hz, plus the solves at contact changes.
  EXPECT_GE(closed_loop["standing"], 30);
  EXPECT_GE(closed_loop["walking"], 30);
  EXPECT_GE(closed_loop["turning"], 30);
  EXPECT_GT(closed_loop["pushed"], 0);  // the half second after the push at 1 s
  // One kick: its weight shift, single support, impact and recovery (each well over a few QPs).
  for (const char* phase : {"kick-shift", "kick-single", "kick-impact", "kick-recover"}) {
    EXPECT_GE(closed_loop[phase], 5) << phase;
  }
  EXPECT_TRUE(j["load_average_before"].is_array());
  EXPECT_NE(r.err.find("prev/new"), std::string::npos) << r.err;
}

TEST(BenchCommand, MpcRefusesBadCounts) {
  const RunResult r = run_stoft({"bench", "mpc", "--count", "0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--count"), std::string::npos) << r.err;
  const RunResult qp = run_stoft({"bench", "mpc", "--qp", "inhouse,qpoases"});
  EXPECT_EQ(qp.exit_code, 2);
  EXPECT_NE(qp.err.find("--qp"), std::string::npos) << qp.err;
  const RunResult seconds = run_stoft({"bench", "mpc", "--sim-seconds", "-1"});
  EXPECT_EQ(seconds.exit_code, 2);
  EXPECT_NE(seconds.err.find("--sim-seconds"), std::string::npos) << seconds.err;
}

// --out writes the report the repository commits (reports/mpc-bench): results.json is the JSON
// printed on stdout, report.md gives each set's verdict against the bounds, recomputed here
// from that JSON, and the command that made it.
TEST(BenchCommand, MpcOutWritesTheReportWithVerdicts) {
  const std::string dir = ::testing::TempDir() + "bench-mpc-out";
  std::filesystem::remove_all(dir);
  const RunResult r = run_stoft({"bench", "mpc", "--count", "1", "--repeats", "2", "--sim-seconds",
                                 "0", "--qp", "inhouse,ipopt", "--out", dir});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json printed = json::parse(r.out);
  std::ifstream results(dir + "/results.json");
  ASSERT_TRUE(results.good());
  EXPECT_EQ(json::parse(results), printed);
  std::ifstream in(dir + "/report.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("`stoft bench mpc --count 1 --repeats 2 --sim-seconds 0 --qp inhouse,ipopt --out"),
            std::string::npos);
  int sets = 0, met = 0;
  for (const json& set : printed["sets"]) {
    const json& b = set["backends"][0];
    ++sets;
    met += b["cpu_median_us"].get<double>() <= 60.0 && b["cpu_p99_us"].get<double>() <= 200.0 &&
           b["max_difference_to_ipopt"].get<double>() <= 1e-6 && b["failures"] == 0;
  }
  EXPECT_NE(md.find(std::to_string(met) + " of " + std::to_string(sets) + " in CPU time"),
            std::string::npos)
      << md;
  std::filesystem::remove_all(dir);
}

// --config/--set over bench_mpc.*, controller.* and mpc.* (the flags win): results.json and
// DIR/config.json record the effective tree, and --config with that record measures the same
// QPs (the same sets, sizes and active-set changes) with the same settings.
TEST(BenchCommand, MpcConfigIsRecordedAndReruns) {
  const std::string dir = ::testing::TempDir() + "bench-mpc-config", again = dir + "-again";
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(again);
  const RunResult r = run_stoft({"bench", "mpc", "--set", "bench_mpc.count=3", "--set", "bench_mpc.repeats=1",
                                 "--set", "bench_mpc.sim_seconds=0", "--set", "bench_mpc.backends=inhouse",
                                 "--set", "mpc.weight_force=2e-5", "--count", "2", "--out", dir});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json printed = json::parse(r.out);
  const json& config = printed.at("config");
  EXPECT_EQ(config.at("bench_mpc").at("count"), 2);  // the flag over --set
  EXPECT_EQ(config.at("bench_mpc").at("backends"), json::array({"inhouse"}));
  EXPECT_EQ(config.at("mpc").at("weight_force"), 2e-5);
  EXPECT_EQ(printed.at("per_scenario"), 2);
  std::ifstream record(dir + "/config.json");
  ASSERT_TRUE(record.good());
  EXPECT_EQ(json::parse(record), config);
  std::ifstream in(dir + "/report.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("Configuration: `config.json`"), std::string::npos) << md;
  EXPECT_NE(md.find("--set mpc.weight_force=2e-5 --count 2"), std::string::npos) << md;

  const RunResult rerun = run_stoft({"bench", "mpc", "--config", dir + "/config.json", "--out", again});
  ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
  const json second = json::parse(rerun.out);
  EXPECT_EQ(second.at("config"), config);
  ASSERT_EQ(second.at("sets").size(), printed.at("sets").size());
  for (std::size_t i = 0; i < printed.at("sets").size(); ++i) {
    const json &a = printed["sets"][i], &b = second["sets"][i];
    EXPECT_EQ(a["phase"], b["phase"]);
    EXPECT_EQ(a["qps"], b["qps"]);
    EXPECT_EQ(a["mean_rows"], b["mean_rows"]);
    EXPECT_EQ(a["backends"][0]["mean_iterations"], b["backends"][0]["mean_iterations"]) << a["phase"];
  }
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(again);
}

TEST(BenchCommand, MpcConfigRefusalsNameTheKeyOrTheFlag) {
  const RunResult twice = run_stoft({"bench", "mpc", "--set", "bench_mpc.backends=inhouse;inhouse"});
  EXPECT_EQ(twice.exit_code, 2);
  EXPECT_NE(twice.err.find("bench_mpc.backends: 'inhouse' listed twice"), std::string::npos) << twice.err;
  const RunResult many = run_stoft({"bench", "mpc", "--set", "bench_mpc.count=2000", "--repeats", "1000"});
  EXPECT_EQ(many.exit_code, 2);
  EXPECT_EQ(many.err.rfind("stoft: --repeats: ", 0), 0u) << many.err;
  const RunResult key = run_stoft({"bench", "mpc", "--set", "mpc.weight_forse=1"});
  EXPECT_EQ(key.exit_code, 2);
  EXPECT_NE(key.err.find("mpc.weight_forse: unknown key"), std::string::npos) << key.err;
}

TEST(BenchCommand, MpcOutRefusesAFolderItCannotMake) {
  const RunResult r = run_stoft({"bench", "mpc", "--count", "1", "--sim-seconds", "0", "--out",
                                 "/proc/no/such/folder"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err.rfind("stoft: --out:", 0), 0u) << r.err;
}

}  // namespace
}  // namespace stoft::testing
