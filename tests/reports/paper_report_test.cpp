// `stoft report paper --quick`: every experiment of the paper produced its table rows (in
// report.md and results.json, the same numbers, each finite and within its physical range) and
// its figures (SVG files that parse: one chart with axes, labels and drawn data), and the
// reused reports wrote their own files.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "run_stoft.h"

namespace stoft::testing {
namespace {

using nlohmann::json;

// The paper's experiments, by the report's anchors.
const std::vector<std::string> kExperiments = {
    "trajectory-shape", "toe-kick",     "inside-kick",       "hardware-kick", "accuracy-robot",
    "accuracy-distance", "planning-time", "solver-comparison", "calibration"};

// The range a value in `unit` can physically take here.
std::pair<double, double> range_of(const std::string& unit) {
  static const std::map<std::string, std::pair<double, double>> ranges = {
      {"%", {0.0, 100.0}},  {"m/s", {0.0, 10.0}}, {"ms", {1e-4, 1e4}},
      {"s", {0.0, 5.0}},    {"cm", {0.0, 200.0}}, {"1", {1e-3, 1e5}}};
  const auto it = ranges.find(unit);
  return it == ranges.end() ? std::pair<double, double>{NAN, NAN} : it->second;
}

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line.substr(1));
  for (std::string c; std::getline(s, c, '|');) {
    const auto b = c.find_first_not_of(' '), e = c.find_last_not_of(' ');
    out.push_back(b == std::string::npos ? "" : c.substr(b, e - b + 1));
  }
  return out;
}

struct Section {
  std::vector<std::vector<std::string>> rows;  // the experiment table's data rows
  std::vector<std::string> figures;            // files of its ![..](file) lines
};

// report.md's sections by anchor: each experiment's 6-column table and its figures.
std::map<std::string, Section> sections(const std::string& md) {
  std::map<std::string, Section> out;
  std::istringstream in(md);
  std::string id;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("<a id=\"", 0) == 0) {
      id = line.substr(7, line.find('"', 7) - 7);
      continue;
    }
    if (id.empty()) continue;
    if (line.rfind("| ", 0) == 0 && line.find("|---") == std::string::npos &&
        line.rfind("| claim |", 0) != 0) {
      out[id].rows.push_back(cells(line));
    }
    if (line.rfind("![", 0) == 0) {
      const auto open = line.find("](");
      out[id].figures.push_back(line.substr(open + 2, line.size() - open - 3));
    }
  }
  return out;
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// One chart: a single <svg> root, balanced text elements, a title and axis labels, and data.
void expect_chart(const std::string& path) {
  SCOPED_TRACE(path);
  const std::string svg = read_file(path);
  ASSERT_FALSE(svg.empty());
  EXPECT_EQ(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0), 0u);
  EXPECT_EQ(svg.substr(svg.size() - 7), "</svg>\n");
  EXPECT_EQ(count(svg, "<svg"), 1);
  EXPECT_EQ(count(svg, "<text"), count(svg, "</text>"));
  EXPECT_GE(count(svg, "<text"), 6) << "title, axis labels, ticks";
  EXPECT_NE(svg.find("font-size=\"15\""), std::string::npos) << "a title";
  EXPECT_GE(count(svg, "<path") + count(svg, "<circle") + count(svg, "<rect") - 2, 1) << "data drawn";
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf\""), std::string::npos);
}

TEST(PaperReport, QuickRunWritesEveryExperimentsRowsAndFigures) {
  const std::string out = test_dir() + "/paper";
  const RunResult r = run_stoft({"report", "paper", "--quick", "--jobs", "2", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;

  const json results = json::parse(read_file(out + "/results.json"));
  EXPECT_TRUE(results["quick"].get<bool>());
  // The effective tree beside the report (flags applied), named by report.md.
  const json config = json::parse(read_file(out + "/config.json"));
  EXPECT_TRUE(config["report"]["quick"].get<bool>());
  EXPECT_EQ(config["report"]["jobs"], 2);
  const std::string md = read_file(out + "/report.md");
  EXPECT_NE(md.find("`stoft report paper --config " + out + "/config.json` reruns it"), std::string::npos);
  const auto by_id = sections(md);
  std::set<std::string> seen;
  for (const json& e : results["experiments"]) {
    const std::string id = e["id"];
    SCOPED_TRACE(id);
    seen.insert(id);
    ASSERT_FALSE(e["rows"].empty());
    ASSERT_TRUE(by_id.count(id)) << "report.md has the section";
    const Section& s = by_id.at(id);
    ASSERT_EQ(s.rows.size(), e["rows"].size()) << "one table row per result";
    EXPECT_FALSE(e["commands"].empty());
    for (std::size_t i = 0; i < s.rows.size(); ++i) {
      const json& row = e["rows"][i];
      ASSERT_TRUE(row["value"].is_number()) << row.dump();
      const double value = row["value"];
      const auto [lo, hi] = range_of(row["unit"]);
      EXPECT_TRUE(std::isfinite(value) && value >= lo && value <= hi) << row.dump();
      ASSERT_EQ(s.rows[i].size(), 6u);
      // The table's value cell is the same number with its unit.
      EXPECT_NEAR(std::strtod(s.rows[i][3].c_str(), nullptr), value, 1e-4 * std::max(1.0, std::abs(value)));
      EXPECT_NE(s.rows[i][3].find(row["unit"].get<std::string>()), std::string::npos);
      const std::string verdict = s.rows[i][4];
      EXPECT_TRUE(verdict == "yes" || verdict == "**no**" || verdict == "n/a") << verdict;
      EXPECT_EQ(verdict == "n/a", row["verdict"] == "n/a");
      if (verdict == "**no**") {
        EXPECT_FALSE(s.rows[i][5].empty()) << "a shortfall says why";
      }
    }
    ASSERT_FALSE(s.figures.empty()) << "every experiment has a figure";
    for (const std::string& f : s.figures) expect_chart(out + "/" + f);
  }
  for (const std::string& id : kExperiments) EXPECT_TRUE(seen.count(id)) << id;

  // The physics behind the rows: the kicks hit at their speeds, the robot scores, the planner
  // plans, alpha is a restitution.
  const auto value = [&](const std::string& id, std::size_t row) {
    for (const json& e : results["experiments"]) {
      if (e["id"] == id) return e["rows"][row]["value"].get<double>();
    }
    return std::nan("");
  };
  EXPECT_NEAR(value("toe-kick", 0), 3.5, 0.35);
  EXPECT_NEAR(value("inside-kick", 0), 2.4, 0.24);
  EXPECT_NEAR(value("hardware-kick", 1), 3.0, 0.3);
  EXPECT_GT(value("hardware-kick", 0), 0.3);
  EXPECT_GT(value("trajectory-shape", 0), 0.0) << "a backswing";
  EXPECT_GE(value("accuracy-robot", 0), 50.0);
  EXPECT_LT(value("planning-time", 0), 50.0) << "median ms";
  EXPECT_GT(value("calibration", 0), 0.4);
  EXPECT_LT(value("calibration", 0), 0.9);

  // The reused reports as their own commands write them.
  std::istringstream trials(read_file(out + "/robot-accuracy-sweep/trials.csv"));
  int rows = -1;
  for (std::string line; std::getline(trials, line);) ++rows;
  EXPECT_EQ(rows, 7 * 2 * 2) << "-90:90:30, 2 trials, 2 planners";
  for (const char* f : {"robot-kicks/report.md", "foot-sweep-8m/summary.json",
                        "solver-comparison/solver-comparison.md"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
  }
}

TEST(PaperReport, BadJobsIsRefusedWithOneLine) {
  const RunResult r = run_stoft({"report", "paper", "--quick", "--jobs", "0", "--out", test_dir() + "/x"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err_lines(), 1) << r.err;
  EXPECT_NE(r.err.find("--jobs"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(test_dir() + "/x"));
}

}  // namespace
}  // namespace stoft::testing
