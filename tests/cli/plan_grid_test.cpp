// `stoft plan --grid ... --out FILE.csv` and `stoft plan --set`: one row per cell that agrees
// with the single plan of the same problem, refused cells recorded, precedence of the flags
// over --set over --problem.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "run_stoft.h"

namespace {

using stoft::testing::read_file;
using stoft::testing::run_stoft;
using stoft::testing::test_dir;
using stoft::testing::write_file;

std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    std::vector<std::string> fields;
    std::istringstream f(line);
    std::string field;
    while (std::getline(f, field, ',')) fields.push_back(field);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    rows.push_back(fields);
  }
  return rows;
}

TEST(PlanGrid, OneRowPerCellAgreeingWithTheSinglePlan) {
  const std::string out = test_dir() + "/grid.csv";
  const auto r = run_stoft({"plan", "--grid", "rho=500,8000", "--grid", "limits.v_max=3,5", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = csv_rows(read_file(out));
  ASSERT_EQ(rows.size(), 5u);  // header + 2 x 2 cells, first axis slowest
  const auto& h = rows[0];
  auto col = [&h](const std::string& name) {
    return static_cast<std::size_t>(std::find(h.begin(), h.end(), name) - h.begin());
  };
  ASSERT_LT(col("cost"), h.size());
  EXPECT_EQ(rows[1][col("rho")], "500");
  EXPECT_EQ(rows[1][col("limits.v_max")], "3");
  EXPECT_EQ(rows[2][col("limits.v_max")], "5");
  EXPECT_EQ(rows[3][col("rho")], "8000");
  // The default kick asks for 3.5 m/s: v_max 3 is refused, by name.
  EXPECT_EQ(rows[1][col("status")], "invalid_input");
  EXPECT_NE(rows[1][col("reason")].find("limits.v_max"), std::string::npos);
  const auto single = run_stoft({"plan", "--rho", "8000", "--v-max", "5"});
  ASSERT_EQ(single.exit_code, 0) << single.err;
  const auto plan = nlohmann::json::parse(single.out);
  EXPECT_EQ(rows[4][col("status")], plan["status"].get<std::string>());
  EXPECT_NEAR(std::stod(rows[4][col("cost")]), plan["cost"].get<double>(), 1e-9 * plan["cost"].get<double>());
  EXPECT_NEAR(std::stod(rows[4][col("swing_time")]), plan["swing_time"].get<double>(), 1e-12);
}

TEST(PlanGrid, FlagsOverSetOverProblemFile) {
  const std::string problem = write_file("p.yaml", "rho: 50\nlimits: {v_max: 6}\n");
  auto rho = [](const stoft::testing::RunResult& r) {
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(r.out)["problem"]["rho"].get<double>();
  };
  EXPECT_EQ(rho(run_stoft({"plan", "--problem", problem})), 50.0);
  EXPECT_EQ(rho(run_stoft({"plan", "--problem", problem, "--set", "rho=100"})), 100.0);
  EXPECT_EQ(rho(run_stoft({"plan", "--problem", problem, "--set", "rho=100", "--rho", "300"})), 300.0);
  const auto r = run_stoft({"plan", "--problem", problem, "--set", "kick_vel=3,0,0"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["problem"]["kick_vel"], nlohmann::json::array({3.0, 0.0, 0.0}));
  EXPECT_EQ(nlohmann::json::parse(r.out)["problem"]["limits"]["v_max"], 6.0);
}

TEST(PlanGrid, BadGridsExitTwoNamingTheKey) {
  const std::string dir = test_dir();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--grid", "rhoo=1,2", "--out", dir + "/a.csv"}, "--grid rhoo: not a problem key"},
      {{"--grid", "rho=1,1", "--out", dir + "/a.csv"}, "--grid rho: value 1 listed twice"},
      {{"--grid", "rho=x", "--out", dir + "/a.csv"}, "--grid rho: expected a finite number"},
      {{"--grid", "kick_pos=1,2", "--out", dir + "/a.csv"}, "--grid kick_pos: expected X,Y,Z"},
      {{"--grid", "rho=1,2"}, "--grid: needs --out"},
      {{"--set", "limits.v_maxx=1"}, "--set limits.v_maxx: not a problem key"},
  };
  for (const auto& [extra, expected] : cases) {
    std::vector<std::string> args = {"plan"};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = run_stoft(args);
    EXPECT_EQ(r.exit_code, 2) << expected;
    EXPECT_EQ(r.err_lines(), 1) << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/a.csv"));
}

}  // namespace
