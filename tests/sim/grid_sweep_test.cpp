// `stoft sweep --grid/--config/--set` and `stoft config` through the binary: precedence of
// flags over --set over --config over defaults, a run reran from its run.json to the same
// files, grid sweeps identical for any --jobs and after merging shards, refusals by key.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "run_stoft.h"

namespace {

using stoft::testing::read_file;
using stoft::testing::run_stoft;
using stoft::testing::test_dir;
using stoft::testing::write_file;

nlohmann::json run_config(const std::string& dir) {
  return nlohmann::json::parse(read_file(dir + "/run.json")).at("config");
}

// Every file of `a` but run.json equals its namesake in `b`; the number compared.
int expect_same_files(const std::string& a, const std::string& b) {
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(a)) {
    const std::string name = entry.path().filename().string();
    if (name == "run.json") continue;
    EXPECT_EQ(read_file(entry.path().string()), read_file(b + "/" + name)) << name;
    ++n;
  }
  return n;
}

// One episode: the cheapest sweep that still runs the sim.
std::vector<std::string> one_episode(const std::string& out) {
  return {"sweep", "--grid", "angle=0", "--trials", "1", "--planners", "baseline", "--out", out};
}

TEST(GridSweep, FlagsOverSetOverConfigOverDefaults) {
  const std::string dir = test_dir();
  const std::string file = write_file("c.yaml", "scenario:\n  distance: 2\nlimits: {v_max: 4.5}\n");
  auto args = one_episode(dir + "/config");
  args.insert(args.end(), {"--config", file});
  ASSERT_EQ(run_stoft(args).exit_code, 0);
  EXPECT_EQ(run_config(dir + "/config")["scenario"]["distance"], 2.0);
  EXPECT_EQ(run_config(dir + "/config")["limits"]["v_max"], 4.5);
  EXPECT_EQ(run_config(dir + "/config")["limits"]["a_max"], 15.0);  // the default
  args = one_episode(dir + "/set");
  args.insert(args.end(), {"--config", file, "--set", "scenario.distance=3.5"});
  ASSERT_EQ(run_stoft(args).exit_code, 0);
  EXPECT_EQ(run_config(dir + "/set")["scenario"]["distance"], 3.5);
  EXPECT_EQ(run_config(dir + "/set")["limits"]["v_max"], 4.5);
  args = one_episode(dir + "/flag");
  args.insert(args.end(), {"--config", file, "--set", "scenario.distance=3.5", "--distance", "5"});
  ASSERT_EQ(run_stoft(args).exit_code, 0);
  EXPECT_EQ(run_config(dir + "/flag")["scenario"]["distance"], 5.0);
  // The episode ran at the distance that won.
  EXPECT_NE(read_file(dir + "/flag/trials.csv").find(",5,baseline,"), std::string::npos);
  // `config show` prints the same tree for the same sources.
  const auto shown = run_stoft({"config", "show", "--config", file, "--set", "scenario.distance=3.5"});
  ASSERT_EQ(shown.exit_code, 0) << shown.err;
  const auto tree = nlohmann::json::parse(shown.out);
  EXPECT_EQ(tree["scenario"]["distance"], 3.5);
  EXPECT_EQ(tree["planner"]["rho"], 2000.0);
}

TEST(GridSweep, SameFilesForAnyJobsShardsAndFromItsRunJson) {
  const std::string dir = test_dir();
  const std::vector<std::string> grid = {"sweep", "--grid", "angle=-30,30", "--grid",
                                         "planner.rho=500,8000", "--trials", "2",
                                         "--planners", "stoft", "--seed", "4"};
  auto run = [&](std::vector<std::string> extra) {
    auto args = grid;
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = run_stoft(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
  };
  run({"--jobs", "1", "--out", dir + "/one"});
  run({"--jobs", "2", "--out", dir + "/two"});
  EXPECT_GE(expect_same_files(dir + "/one", dir + "/two"), 7);
  const std::string trials = read_file(dir + "/one/trials.csv");
  EXPECT_EQ(trials.find("index,cell,planner.rho,trial,angle,distance,planner"), 0u);
  EXPECT_EQ(std::count(trials.begin(), trials.end(), '\n'), 9);  // header + 4 cells x 2 trials
  const auto summary = nlohmann::json::parse(read_file(dir + "/one/summary.json"));
  ASSERT_EQ(summary["cells"].size(), 4u);
  EXPECT_EQ(summary["cells"][3]["values"]["planner.rho"], 8000.0);
  EXPECT_EQ(summary["cells"][3]["planners"]["stoft"]["episodes"], 2);
  EXPECT_NE(read_file(dir + "/one/success-angle-planner.rho.svg").find("<svg"), std::string::npos);
  EXPECT_NE(read_file(dir + "/one/success-planner.rho.svg").find("<svg"), std::string::npos);
  run({"--jobs", "1", "--shard", "1/2", "--out", dir + "/s1"});
  run({"--jobs", "1", "--shard", "2/2", "--out", dir + "/s2"});
  const auto merged = run_stoft({"merge", dir + "/s2", dir + "/s1", "--out", dir + "/merged"});
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  EXPECT_GE(expect_same_files(dir + "/one", dir + "/merged"), 7);
  // A shard missing is refused.
  const auto missing = run_stoft({"merge", dir + "/s1", "--out", dir + "/half"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("shards missing: 2 of 2"), std::string::npos) << missing.err;
  // The record reruns the sweep.
  const auto again = run_stoft({"sweep", "--config", dir + "/one/run.json", "--out", dir + "/again"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_GE(expect_same_files(dir + "/one", dir + "/again"), 7);
}

TEST(GridSweep, AngleOnlyGridIsTheAngleSweep) {
  const std::string dir = test_dir();
  ASSERT_EQ(run_stoft({"sweep", "--angles", "0,60", "--trials", "1", "--out", dir + "/angles"}).exit_code, 0);
  ASSERT_EQ(run_stoft({"sweep", "--grid", "angle=0,60", "--trials", "1", "--out", dir + "/grid"}).exit_code, 0);
  for (const char* f : {"trials.csv", "summary.json", "success-rate.svg"}) {
    EXPECT_EQ(read_file(dir + "/angles/" + f), read_file(dir + "/grid/" + f)) << f;
  }
}

TEST(GridSweep, AngleOnlySweepRecordsTheSettingsItWasGiven) {
  const std::string dir = test_dir();
  ASSERT_EQ(run_stoft({"sweep", "--angles", "0", "--trials", "1", "--planners", "stoft", "--set",
                       "limits.v_max=4.5", "--out", dir + "/set"}).exit_code, 0);
  const auto summary = nlohmann::json::parse(read_file(dir + "/set/summary.json"));
  EXPECT_EQ(summary["config"]["settings"], nlohmann::json({{"limits.v_max", 4.5}}));
  EXPECT_NE(read_file(dir + "/set/report.md").find("`limits.v_max` = 4.5"), std::string::npos);
  EXPECT_EQ(run_config(dir + "/set")["limits"]["v_max"], 4.5);
  // Without settings the record has none (the committed reports stay as they were).
  ASSERT_EQ(run_stoft({"sweep", "--angles", "0", "--trials", "1", "--planners", "stoft", "--out",
                       dir + "/plain"}).exit_code, 0);
  EXPECT_FALSE(nlohmann::json::parse(read_file(dir + "/plain/summary.json"))["config"].contains("settings"));
}

TEST(GridSweep, BadKeysValuesAndFilesExitTwoNamingTheKey) {
  const std::string dir = test_dir();
  struct Case {
    std::vector<std::string> extra;
    std::string expected;
  };
  const std::string duplicate = write_file("dup.yaml", "planner:\n  rho: 5\n  rho: 6\n");
  const std::string alias = write_file("alias.yaml", "x: &x [*x]\n");
  const std::string unknown = write_file("unknown.json", "{\"planner\": {\"rhoo\": 5}}");
  const std::vector<Case> cases = {
      {{"--set", "planner.rhoo=1"}, "planner.rhoo: unknown key"},
      {{"--set", "limits.v_max=-1"}, "limits.v_max: must be in"},
      {{"--set", "noise.enabled=maybe"}, "noise.enabled: expected true or false"},
      {{"--grid", "limits.v_max=4,-1"}, "--grid limits.v_max: must be in"},
      {{"--grid", "sweep.trials=1,2"}, "--grid sweep.trials: not a key"},
      {{"--grid", "angle=0", "--angles", "0"}, "--grid: angle: give --angles"},
      {{"--config", duplicate}, "rho: given twice"},
      {{"--config", alias}, "--config"},
      {{"--config", unknown}, "planner.rhoo: unknown key"},
      {{"--config", dir + "/none.yaml"}, "--config"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args = {"sweep", "--trials", "1", "--out", dir + "/out"};
    args.insert(args.end(), c.extra.begin(), c.extra.end());
    const auto r = run_stoft(args);
    EXPECT_EQ(r.exit_code, 2) << c.expected;
    EXPECT_EQ(r.err_lines(), 1) << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
    EXPECT_FALSE(std::filesystem::exists(dir + "/out")) << c.expected;
  }
  const auto schema = run_stoft({"config", "schema"});
  ASSERT_EQ(schema.exit_code, 0);
  EXPECT_NE(schema.out.find("limits.v_max"), std::string::npos);
  EXPECT_NE(schema.out.find("controller.swing_gains.kp"), std::string::npos);
}

}  // namespace
