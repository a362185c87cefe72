// `stoft compare` and `stoft dataset reference` on a few problems, and the comparison's pieces.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sstream>

#include "run_stoft.h"
#include "stoft/reports/solver_comparison.h"

namespace stoft::testing {
namespace {

using nlohmann::json;

const std::string kDataset = std::string(STOFT_SOURCE_DIR) + "/datasets/kicks-200.json";

// The first `n` problems of kicks-200, as a problem set of their own (same ids, same problems,
// so the committed reference covers them).
std::string first_problems(int n) {
  const json dataset = json::parse(read_file(kDataset));
  json problems = json::array();
  for (int i = 0; i < n; ++i) problems.push_back(dataset["problems"][i]);
  return write_file("first.json", json{{"problems", problems}}.dump());
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string field; std::getline(in, field, ',');) out.push_back(field);
  return out;
}

bool is_svg(const std::string& text) {
  return text.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0) == 0 &&
         text.size() > 7 && text.compare(text.size() - 7, 7, "</svg>\n") == 0;
}

TEST(CompareCommand, WritesTheMarkdownCsvAndFigures) {
  const std::string out = test_dir() + "/report";
  const RunResult r = run_stoft({"compare", "--problems", first_problems(3), "--solvers",
                                 "lbfgs,nlopt", "--repeats", "1", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "") << "progress goes to a terminal only";
  EXPECT_EQ(r.out, "");

  const auto csv = lines(read_file(out + "/solver-comparison.csv"));
  ASSERT_EQ(csv.size(), 1u + 3u * 2u);
  const auto header = fields(csv[0]);
  const auto column = [&](const std::string& name) {
    return std::find(header.begin(), header.end(), name) - header.begin();
  };
  for (const char* name : {"problem_id", "solver", "solve_time_us", "objective", "cost_gap",
                           "reference_status", "worst_violation"}) {
    EXPECT_LT(column(name), static_cast<long>(header.size())) << name;
  }
  for (std::size_t i = 1; i < csv.size(); ++i) {
    const auto row = fields(csv[i]);
    EXPECT_EQ(row[column("solver")], i % 2 == 1 ? "lbfgs" : "nlopt");
    EXPECT_GT(std::stod(row[column("solve_time_us")]), 0.0);
    EXPECT_EQ(row[column("reference_status")], "converged") << "the committed reference";
    EXPECT_FALSE(row[column("cost_gap")].empty());
  }

  const std::string md = read_file(out + "/solver-comparison.md");
  for (const char* text : {"## How it was produced", "nproc", "Load average", "| lbfgs |",
                           "| nlopt |", "## Findings", "solve-time.svg", "cost-gap.svg",
                           "--solvers lbfgs,nlopt --reference"}) {
    EXPECT_NE(md.find(text), std::string::npos) << text;
  }
  EXPECT_TRUE(is_svg(read_file(out + "/solve-time.svg")));
  EXPECT_TRUE(is_svg(read_file(out + "/cost-gap.svg")));
}

TEST(CompareCommand, SaysWhichProblemsHaveNoUsableReference) {
  json dataset = json::parse(read_file(kDataset));
  json changed = dataset["problems"][0];
  changed["rho"] = 1000.0;  // same id, another problem: the reference does not apply
  json unknown = dataset["problems"][1];
  unknown["id"] = "not-in-the-reference";
  const std::string problems =
      write_file("changed.json", json{{"problems", {changed, unknown}}}.dump());
  const std::string out = test_dir() + "/report";
  const RunResult r = run_stoft(
      {"compare", "--problems", problems, "--solvers", "lbfgs", "--repeats", "1", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto csv = lines(read_file(out + "/solver-comparison.csv"));
  ASSERT_EQ(csv.size(), 3u);
  EXPECT_NE(csv[1].find(",mismatch,,,"), std::string::npos) << csv[1];
  EXPECT_NE(csv[2].find(",missing,,,"), std::string::npos) << csv[2];
  const std::string md = read_file(out + "/solver-comparison.md");
  EXPECT_NE(md.find("Reference mismatch (1): problems 0."), std::string::npos) << md;
  EXPECT_NE(md.find("Reference missing (1): problems not-in-the-reference."), std::string::npos);
}

TEST(CompareCommand, RefusesAnUnknownSolverWithTheList) {
  const RunResult r = run_stoft({"compare", "--solvers", "lbfgs,simplex", "--out", test_dir()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err_lines(), 1) << r.err;
  EXPECT_NE(r.err.find("--solvers: unknown solver 'simplex' (known: lbfgs, nlopt"),
            std::string::npos)
      << r.err;
}

TEST(CompareCommand, RefusesBadRepeatsAndReference) {
  RunResult r = run_stoft({"compare", "--repeats", "0", "--out", test_dir()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--repeats"), std::string::npos) << r.err;
  r = run_stoft({"compare", "--reference", write_file("bad.json", R"({"references": [{}]})"),
                 "--out", test_dir()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--reference: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("references[0]: id: missing"), std::string::npos) << r.err;
}

TEST(DatasetReference, RefusesASolverWithoutConstraints) {
  const RunResult r =
      run_stoft({"dataset", "reference", "--solver", "lbfgs", "--out", test_dir() + "/r.json"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err_lines(), 1) << r.err;
  EXPECT_NE(r.err.find("--solver: 'lbfgs' does not handle constraints"), std::string::npos)
      << r.err;
}

TEST(DatasetReference, WritesOneEntryPerProblemThatCompareReads) {
  const std::string problems = first_problems(2);
  const std::string path = test_dir() + "/reference.json";
  const RunResult r = run_stoft({"dataset", "reference", "--problems", problems, "--out", path});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  reports::ReferenceSet set;
  std::string why;
  ASSERT_TRUE(reports::load_reference_set(path, &set, &why)) << why;
  ASSERT_EQ(set.entries.size(), 2u);
  EXPECT_EQ(set.entries[0].id, "0");
  EXPECT_EQ(set.entries[1].id, "1");
  for (const auto& e : set.entries) {
    EXPECT_TRUE(e.converged) << e.id << ": " << e.reason;
    EXPECT_GT(e.objective, 0.0);
    EXPECT_FALSE(e.durations.empty());
  }
  EXPECT_NE(set.settings.find("\"solver\":\"ipopt-hard\""), std::string::npos) << set.settings;
}

TEST(WorstViolation, NormalizesEachLimitInItsUnits) {
  planners::SwingSpec spec = planners::default_kick_spec();
  planners::PlanCheck check;
  check.max_speed = 0.5 * spec.limits.v_max;
  check.max_accel = 0.5 * spec.limits.a_max;
  check.max_duration = 0.5 * spec.limits.t_max;
  check.min_clearance = 0.02;
  check.max_hip_distance = 0.5 * spec.workspace_radius;
  check.min_floor_margin = 0.01;
  EXPECT_EQ(reports::worst_violation(spec, check).value, 0.0);
  EXPECT_EQ(reports::worst_violation(spec, check).limit, "");

  check.max_speed = 1.02 * spec.limits.v_max;  // 2 % over
  EXPECT_EQ(reports::worst_violation(spec, check).limit, "v_max");
  EXPECT_NEAR(reports::worst_violation(spec, check).value, 0.02, 1e-12);
  check.min_floor_margin = -0.0001;  // 0.01 cm below the floor: less than 2 %
  EXPECT_EQ(reports::worst_violation(spec, check).limit, "v_max");
  check.min_floor_margin = -0.003;  // 0.3 cm
  EXPECT_EQ(reports::worst_violation(spec, check).limit, "floor");
  EXPECT_NEAR(reports::worst_violation(spec, check).value, 0.3, 1e-12);
  check.min_clearance = -0.05;  // 5 cm into the other leg
  EXPECT_EQ(reports::worst_violation(spec, check).limit, "clearance");
  EXPECT_NEAR(reports::worst_violation(spec, check).value, 5.0, 1e-12);
}

}  // namespace
}  // namespace stoft::testing
