// `stoft report kicks`: one of the paper's kick experiments on the robot, written as its log,
// episode, figures and report; bad input refused with nothing written.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <sstream>

#include "run_stoft.h"

namespace stoft::testing {
namespace {

using nlohmann::json;

TEST(KickReport, HardwareKickWritesItsLogEpisodeFiguresAndReport) {
  const std::string out = test_dir() + "/kicks";
  const RunResult r = run_stoft({"report", "kicks", "--only", "hardware", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json episode = json::parse(read_file(out + "/hardware.json"));
  EXPECT_EQ(episode["scenario"], "kick");
  EXPECT_FALSE(episode["fell"].get<bool>());
  EXPECT_NEAR(episode["planned_impact_speed"].get<double>(), 3.0, 1e-9);
  EXPECT_NEAR(episode["measured_impact_speed"].get<double>(), 3.0, 0.3);

  // The log: the sim's columns, rows in time order, the impact flagged once inside them.
  std::istringstream log(read_file(out + "/hardware.csv"));
  std::string line;
  ASSERT_TRUE(std::getline(log, line));
  EXPECT_EQ(line.rfind("t,kick_phase,", 0), 0u) << line;
  int rows = 0, impacts = 0;
  bool swing = false;
  while (std::getline(log, line)) {
    ++rows;
    swing = swing || line.find(",swing,") != std::string::npos;
    if (line.size() >= 2 && line.compare(line.size() - 2, 2, ",1") == 0) ++impacts;
  }
  EXPECT_GT(rows, 600) << "at least the 0.6 s swing at 1 kHz";
  EXPECT_TRUE(swing);
  EXPECT_EQ(impacts, 1);

  for (const char* figure : {"foot-position", "foot-velocity", "body-velocity", "foot-euler"}) {
    const std::string svg = read_file(out + "/hardware-" + figure + ".svg");
    EXPECT_EQ(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0), 0u) << figure;
    EXPECT_NE(svg.find(">impact</text>"), std::string::npos) << figure;
  }
  const std::string foot = read_file(out + "/hardware-foot-velocity.svg");
  EXPECT_NE(foot.find("stroke-dasharray=\"6,3\""), std::string::npos) << "references dashed";
  const std::string report = read_file(out + "/report.md");
  EXPECT_NE(report.find("stoft sim --scenario kick --angle 0 --impact-speed 3"), std::string::npos);
  EXPECT_NE(report.find("(hardware-foot-position.svg)"), std::string::npos);
  EXPECT_EQ(report.find("## Toe kick"), std::string::npos) << "--only hardware";
  // Without --config/--set the report records its tree beside it, and report.md points to it.
  const json config = json::parse(read_file(out + "/config.json"));
  EXPECT_EQ(config["report"]["only"], json::array({"hardware"}));
  EXPECT_EQ(config["report"]["out"], out);
  EXPECT_NE(report.find("Configuration: `config.json` beside this report"), std::string::npos);
}

TEST(KickReport, UnknownExperimentExitsTwoAndWritesNothing) {
  const std::string out = test_dir() + "/nothing";
  const RunResult r = run_stoft({"report", "kicks", "--only", "hardware,penalty", "--out", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err_lines(), 1) << r.err;
  EXPECT_NE(r.err.find("--only"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace stoft::testing
