// `stoft sweep` and `stoft merge` through the binary: identical results for any --jobs, shards
// that merge into the unsharded run's files, and refusals naming the flag.

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "run_stoft.h"

namespace {

using stoft::testing::read_file;
using stoft::testing::run_stoft;
using stoft::testing::test_dir;

// A small sweep: 2 angles x 2 trials x 2 planners.
std::vector<std::string> small_sweep(const std::string& out) {
  return {"sweep", "--angles", "0,60", "--trials", "2", "--seed", "5", "--out", out};
}

void expect_sweep(const std::vector<std::string>& args) {
  const auto r = run_stoft(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << "no progress bar unless stderr is a terminal: " << r.err;
}

// report.md without its "Run" section (the commands and the wall time).
std::string report_body(const std::string& dir) {
  const std::string report = read_file(dir + "/report.md");
  return report.substr(0, report.find("## Run"));
}

TEST(Sweep, SameResultsForAnyJobs) {
  const std::string dir = test_dir();
  auto one = small_sweep(dir + "/jobs1");
  one.insert(one.end(), {"--jobs", "1"});
  auto two = small_sweep(dir + "/jobs2");
  two.insert(two.end(), {"--jobs", "2"});
  expect_sweep(one);
  expect_sweep(two);
  const std::string trials = read_file(dir + "/jobs1/trials.csv");
  EXPECT_EQ(trials, read_file(dir + "/jobs2/trials.csv"));
  EXPECT_EQ(read_file(dir + "/jobs1/summary.json"), read_file(dir + "/jobs2/summary.json"));
  // Header plus 8 episodes, in order.
  EXPECT_EQ(std::count(trials.begin(), trials.end(), '\n'), 9);
  EXPECT_EQ(trials.find("index,angle_index,trial,angle,distance,planner"), 0u);
  const std::string summary = read_file(dir + "/jobs1/summary.json");
  EXPECT_NE(summary.find("\"success_rate\""), std::string::npos);
  EXPECT_NE(summary.find("\"stoft\""), std::string::npos);
  EXPECT_NE(summary.find("\"baseline\""), std::string::npos);
  EXPECT_NE(read_file(dir + "/jobs1/success-rate.svg").find("<svg"), std::string::npos);
  EXPECT_NE(read_file(dir + "/jobs1/report.md").find("| 60 |"), std::string::npos);
}

// The whole robot's sweep: the same rows for any --jobs, its shards merging exactly, the
// robot's columns and figures in the files.
TEST(Sweep, RobotKickSameResultsForAnyJobsAndShards) {
  const std::string dir = test_dir();
  const std::vector<std::string> base = {"sweep", "--scenario", "kick", "--angles", "0,70",
                                         "--trials", "1", "--planners", "stoft", "--seed", "3"};
  auto one = base;
  one.insert(one.end(), {"--jobs", "1", "--out", dir + "/jobs1"});
  auto two = base;
  two.insert(two.end(), {"--jobs", "2", "--out", dir + "/jobs2"});
  expect_sweep(one);
  expect_sweep(two);
  const std::string trials = read_file(dir + "/jobs1/trials.csv");
  EXPECT_EQ(trials, read_file(dir + "/jobs2/trials.csv"));
  EXPECT_NE(trials.find(",fell,"), std::string::npos);
  EXPECT_NE(read_file(dir + "/jobs1/summary.json").find("\"robot\""), std::string::npos);
  EXPECT_NE(read_file(dir + "/jobs1/report.md").find("## The robot"), std::string::npos);
  for (const char* shard : {"1/2", "2/2"}) {
    auto args = base;
    args.insert(args.end(), {"--shard", shard, "--out", dir + "/shard" + std::string(1, shard[0])});
    expect_sweep(args);
  }
  const auto merged = run_stoft({"merge", dir + "/shard1", dir + "/shard2", "--out", dir + "/merged"});
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  EXPECT_EQ(trials, read_file(dir + "/merged/trials.csv"));
  EXPECT_EQ(read_file(dir + "/jobs1/summary.json"), read_file(dir + "/merged/summary.json"));
}

TEST(Sweep, ShardsMergeIntoTheUnshardedFiles) {
  const std::string dir = test_dir();
  expect_sweep(small_sweep(dir + "/whole"));
  for (const char* shard : {"1/3", "2/3", "3/3"}) {
    auto args = small_sweep(dir + "/shard" + std::string(1, shard[0]));
    args.insert(args.end(), {"--shard", shard});
    expect_sweep(args);
  }
  const auto merged = run_stoft({"merge", dir + "/shard3", dir + "/shard1", dir + "/shard2", "--out",
                                 dir + "/merged"});
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  for (const char* file : {"trials.csv", "summary.json", "success-rate.svg"}) {
    EXPECT_EQ(read_file(dir + "/whole/" + file), read_file(dir + "/merged/" + file)) << file;
  }
  EXPECT_EQ(report_body(dir + "/whole"), report_body(dir + "/merged"));
  EXPECT_NE(read_file(dir + "/merged/report.md").find("--shard 2/3"), std::string::npos)
      << "the merged report lists the shards' commands";

  const auto missing = run_stoft({"merge", dir + "/shard1", dir + "/shard2", "--out", dir + "/bad"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("shards missing: 3"), std::string::npos) << missing.err;
  const auto twice = run_stoft({"merge", dir + "/shard1", dir + "/shard1", "--out", dir + "/bad"});
  EXPECT_EQ(twice.exit_code, 2);
  EXPECT_EQ(twice.err_lines(), 1);
}

TEST(Sweep, MergeRefusesShardsOfDifferentSweeps) {
  const std::string dir = test_dir();
  auto a = small_sweep(dir + "/a");
  a.insert(a.end(), {"--shard", "1/2", "--planners", "stoft"});
  auto b = small_sweep(dir + "/b");
  b[std::find(b.begin(), b.end(), "--seed") - b.begin() + 1] = "6";  // another sweep
  b.insert(b.end(), {"--shard", "2/2", "--planners", "stoft"});
  expect_sweep(a);
  expect_sweep(b);
  const auto r = run_stoft({"merge", dir + "/a", dir + "/b", "--out", dir + "/m"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("configuration differs"), std::string::npos) << r.err;
}

TEST(SimCommand, PrintsOneEpisode) {
  const auto r = run_stoft({"sim", "--scenario", "foot-kick", "--angle", "0", "--seed", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* key : {"\"angle\"", "\"distance\"", "\"planner\"", "\"foot\"", "\"strategy\"",
                          "\"plan_status\"", "\"planned_impact_speed\"", "\"measured_impact_speed\"",
                          "\"ball_speed_after\"", "\"predicted_ball_speed\"", "\"crossing_y\"",
                          "\"crossing_z\"", "\"scored\": true", "\"seed\": 2"}) {
    EXPECT_NE(r.out.find(key), std::string::npos) << key;
  }
}

TEST(SimCommand, BadFlagsExitTwoNamingTheFlag) {
  struct Case {
    std::vector<std::string> args;
    std::string flag;
  };
  const Case cases[] = {
      {{"sim", "--scenario", "run", "--angle", "0"}, "--scenario"},
      {{"sim", "--scenario", "walk", "--angle", "0"}, "--angle"},
      {{"sim", "--scenario", "foot-kick", "--angle", "nan"}, "--angle"},
      {{"sim", "--scenario", "foot-kick", "--angle", "91"}, "--angle"},
      {{"sim", "--scenario", "foot-kick", "--angle", "0", "--distance", "0"}, "--distance"},
      {{"sim", "--scenario", "foot-kick", "--angle", "0", "--planner", "best"}, "--planner"},
      {{"sim", "--scenario", "foot-kick", "--angle", "0", "--seed", "x"}, "--seed"},
      {{"sim", "--scenario", "foot-kick", "--angle", "0", "--render", "a.gif"}, "--render"},
      {{"sweep", "--out", "x", "--angles", "0:90"}, "--angles"},
      {{"sweep", "--out", "x", "--angles", "-100:0:10"}, "--angles"},
      {{"sweep", "--out", "x", "--trials", "0"}, "--trials"},
      {{"sweep", "--out", "x", "--planners", "stoft,other"}, "--planners"},
      {{"sweep", "--out", "x", "--jobs", "-1"}, "--jobs"},
      {{"sweep", "--out", "x", "--shard", "0/2"}, "--shard"},
      {{"sweep", "--out", "x", "--scenario", "walk"}, "--scenario"},
  };
  for (const Case& c : cases) {
    const auto r = run_stoft(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.flag;
    EXPECT_EQ(r.err_lines(), 1) << r.err;
    EXPECT_NE(r.err.find(c.flag), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  const auto scenario = run_stoft({"sim", "--scenario", "run", "--angle", "0"});
  EXPECT_NE(scenario.err.find("valid: foot-kick, kick, stand, walk"), std::string::npos) << scenario.err;
}

}  // namespace
