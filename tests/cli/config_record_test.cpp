// Every output records its full effective configuration (defaults included, flags applied)
// whether or not --config/--set was given, and `--config <that record>` reruns the command to
// the same files, the wall-clock timings aside: sim (the lab and the robot), the default
// angle-only sweep, compare, plan, plan --grid, calibrate --generate and frames evaluate --json,
// through the binary.

#include <gtest/gtest.h>

#include <initializer_list>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "run_stoft.h"

namespace stoft::testing {
namespace {

using nlohmann::json;

json run_json(const std::vector<std::string>& args) {
  const RunResult r = run_stoft(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.exit_code == 0 ? json::parse(r.out) : json();
}

json without(json j, std::initializer_list<const char*> keys) {
  for (const char* k : keys) j.erase(k);
  return j;
}

// The CSV text with every field of `column` emptied (a timing column).
std::string without_column(const std::string& csv, const std::string& column) {
  std::istringstream in(csv);
  std::string line, out;
  std::size_t index = std::string::npos;
  auto fields = [](const std::string& l) {
    std::vector<std::string> f(1);
    for (char c : l) {
      if (c == ',') {
        f.emplace_back();
      } else {
        f.back() += c;
      }
    }
    return f;
  };
  while (std::getline(in, line)) {
    std::vector<std::string> f = fields(line);
    if (index == std::string::npos) {
      for (std::size_t i = 0; i < f.size(); ++i) {
        if (f[i] == column) index = i;
      }
      EXPECT_NE(index, std::string::npos) << column << " not in " << line;
    } else if (index < f.size()) {
      f[index].clear();
    }
    for (std::size_t i = 0; i < f.size(); ++i) out += (i ? "," : "") + f[i];
    out += "\n";
  }
  return out;
}

// The text without the lines that contain `needle` (a report's command line).
std::string without_lines(const std::string& text, const std::string& needle) {
  std::istringstream in(text);
  std::string line, out;
  while (std::getline(in, line)) {
    if (line.find(needle) == std::string::npos) out += line + "\n";
  }
  return out;
}

TEST(ConfigRecord, SimLabEpisodeRecordsItsFlagsAndReruns) {
  const std::vector<std::string> flags = {"sim", "--scenario", "foot-kick", "--angle", "20", "--distance",
                                          "4", "--seed", "3", "--planner", "baseline"};
  const json out = run_json(flags);
  ASSERT_TRUE(out.contains("config"));
  // The record is the tree `stoft config show` prints for the same values given as --set.
  const json shown = run_json({"config", "show", "--set", "angle=20", "--set", "scenario.distance=4",
                               "--set", "scenario.seed=3", "--set", "scenario.planner=baseline"});
  EXPECT_EQ(out.at("config"), shown);
  const std::string record = write_file("lab.json", out.dump(2));
  EXPECT_EQ(run_json({"sim", "--scenario", "foot-kick", "--config", record}), out);
  // Without any flag but --angle the record holds the defaults.
  EXPECT_EQ(run_json({"sim", "--scenario", "foot-kick", "--angle", "0"}).at("config"),
            run_json({"config", "show"}));
}

TEST(ConfigRecord, SimRobotKickReruns) {
  const json out = run_json({"sim", "--scenario", "kick", "--angle", "10", "--style", "inside",
                             "--seed", "2", "--planner", "baseline"});
  ASSERT_TRUE(out.contains("config"));
  EXPECT_EQ(out.at("config").at("robot").at("style"), "inside");
  EXPECT_EQ(out.at("config").at("scenario").at("name"), "kick");
  const std::string record = write_file("robot.json", out.dump(2));
  const json again = run_json({"sim", "--scenario", "kick", "--config", record});
  const auto timings = {"plan_us", "mpc_solve_us", "realtime_factor"};
  EXPECT_EQ(without(again, timings), without(out, timings));
}

TEST(ConfigRecord, DefaultAngleSweepRerunsFromItsRunJson) {
  const std::string dir = test_dir();
  ASSERT_EQ(run_stoft({"sweep", "--angles", "-30:30:30", "--trials", "2", "--jobs", "1", "--out",
                       dir + "/a"}).exit_code, 0);
  const json run = json::parse(read_file(dir + "/a/run.json"));
  ASSERT_TRUE(run.contains("config"));
  EXPECT_EQ(run.at("config").at("sweep").at("grid"), json::array({"angle=-30,0,30"}));
  EXPECT_EQ(run.at("config").at("sweep").at("trials"), 2);
  EXPECT_EQ(run.at("config").at("scenario").at("distance"), 3.0);  // --distance's default
  ASSERT_EQ(run_stoft({"sweep", "--config", dir + "/a/run.json", "--jobs", "2", "--out", dir + "/b"})
                .exit_code, 0);
  for (const char* f : {"trials.csv", "summary.json", "success-rate.svg"}) {
    EXPECT_EQ(read_file(dir + "/a/" + f), read_file(dir + "/b/" + f)) << f;
  }
  // report.md differs only in the Run section: the command line and the wall time.
  auto made = [](const std::string& text) {
    return without_lines(without_lines(text, "stoft sweep"), "Wall time");
  };
  EXPECT_EQ(made(read_file(dir + "/a/report.md")), made(read_file(dir + "/b/report.md")));
  EXPECT_EQ(json::parse(read_file(dir + "/b/run.json")).at("config"), run.at("config"));
}

TEST(ConfigRecord, CompareRerunsFromItsConfigJson) {
  const std::string dir = test_dir();
  const std::string problems = dir + "/problems.json";
  ASSERT_EQ(run_stoft({"dataset", "kicks", "--count", "3", "--seed", "4", "--out", problems}).exit_code, 0);
  ASSERT_EQ(run_stoft({"compare", "--problems", problems, "--solvers", "lbfgs,nlopt", "--repeats", "1",
                       "--out", dir + "/a"}).exit_code, 0);
  const json recorded = json::parse(read_file(dir + "/a/config.json"));
  EXPECT_EQ(recorded.at("compare").at("solvers"), json::array({"lbfgs", "nlopt"}));
  EXPECT_EQ(recorded.at("compare").at("repeats"), 1);
  EXPECT_NE(read_file(dir + "/a/solver-comparison.md").find("Configuration: `config.json`"),
            std::string::npos);
  ASSERT_EQ(run_stoft({"compare", "--config", dir + "/a/config.json", "--out", dir + "/b"}).exit_code, 0);
  EXPECT_EQ(without_column(read_file(dir + "/b/solver-comparison.csv"), "solve_time_us"),
            without_column(read_file(dir + "/a/solver-comparison.csv"), "solve_time_us"));
  json again = json::parse(read_file(dir + "/b/config.json"));
  EXPECT_EQ(again["compare"]["out"], dir + "/b");  // the flag over the record
  again["compare"]["out"] = recorded.at("compare").at("out");
  EXPECT_EQ(again, recorded);
}

TEST(ConfigRecord, PlanAndPlanGridRerunFromTheirRecords) {
  const json out = run_json({"plan", "--rho", "3000", "--solver", "nlopt", "--time-limit", "5"});
  const std::string record = write_file("plan.json", out.dump(2));
  const json again = run_json({"plan", "--config", record});
  EXPECT_EQ(again.at("solver"), "nlopt");
  EXPECT_EQ(again.at("solver_options").at("time_limit_s"), 5.0);
  EXPECT_EQ(without(again, {"solve_time_us"}), without(out, {"solve_time_us"}));

  const std::string dir = test_dir();
  ASSERT_EQ(run_stoft({"plan", "--grid", "rho=1000,4000", "--grid", "limits.v_max=4,5", "--solver",
                       "nlopt", "--out", dir + "/a.csv"}).exit_code, 0);
  const json sidecar = json::parse(read_file(dir + "/a.csv.config.json"));
  EXPECT_EQ(sidecar.at("grid"), json::array({"rho=1000,4000", "limits.v_max=4,5"}));
  EXPECT_EQ(sidecar.at("solver"), "nlopt");
  ASSERT_EQ(run_stoft({"plan", "--config", dir + "/a.csv.config.json", "--out", dir + "/b.csv"}).exit_code, 0);
  EXPECT_EQ(without_column(read_file(dir + "/b.csv"), "solve_time_s"),
            without_column(read_file(dir + "/a.csv"), "solve_time_s"));
  EXPECT_EQ(read_file(dir + "/b.csv.config.json"), read_file(dir + "/a.csv.config.json"));
  // A record's grid of the wrong type is refused by name.
  const std::string bad = write_file("bad.json", R"({"problem": {}, "grid": "rho=1,2"})");
  const RunResult refused = run_stoft({"plan", "--config", bad, "--out", dir + "/c.csv"});
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("grid"), std::string::npos) << refused.err;
}

TEST(ConfigRecord, SyntheticLogsHaveASidecarThatRerunsThem) {
  const std::string dir = test_dir();
  ASSERT_EQ(run_stoft({"calibrate", "--generate", dir + "/a.csv", "--kicks", "4", "--seed", "9",
                       "--alpha", "0.7"}).exit_code, 0);
  const json sidecar = json::parse(read_file(dir + "/a.csv.config.json"));
  EXPECT_EQ(sidecar.at("calibrate").at("synthetic").at("kicks"), 4);
  EXPECT_EQ(sidecar.at("calibrate").at("synthetic").at("restitution"), 0.7);
  ASSERT_EQ(run_stoft({"calibrate", "--config", dir + "/a.csv.config.json", "--generate", dir + "/b.csv"})
                .exit_code, 0);
  EXPECT_EQ(read_file(dir + "/b.csv"), read_file(dir + "/a.csv"));
}

TEST(ConfigRecord, FramesEvaluateJsonRerunsFromItsRecord) {
  const std::string dir = test_dir();
  const std::string frames = std::string(STOFT_SOURCE_DIR) + "/datasets/frames-small";
  ASSERT_EQ(run_stoft({"frames", "evaluate", "--dir", frames, "--set",
                       "perception.ball_detector.min_value=60", "--json", dir + "/a.json"}).exit_code, 0);
  const json a = json::parse(read_file(dir + "/a.json"));
  EXPECT_EQ(a.at("config"), run_json({"config", "show", "--set", "perception.ball_detector.min_value=60"}));
  ASSERT_EQ(run_stoft({"frames", "evaluate", "--dir", frames, "--config", dir + "/a.json", "--json",
                       dir + "/b.json"}).exit_code, 0);
  EXPECT_EQ(read_file(dir + "/b.json"), read_file(dir + "/a.json"));
}

}  // namespace
}  // namespace stoft::testing
