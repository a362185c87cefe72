// The runtime report's text from its committed runs (reports/runtime/runs.json, written with
// report.md by the same `stoft report runtime`): runtime_report_markdown regenerates the
// committed report.md byte for byte, given the load averages its first paragraph quotes (the
// machine's, not the runs'); and a run missing its emulator or its runtime is reported as such
// rather than read.

#include <gtest/gtest.h>

#include "run_stoft.h"
#include "stoft/reports/config_record.h"
#include "stoft/reports/runtime_report.h"

namespace stoft::reports {
namespace {

using json = nlohmann::ordered_json;

using stoft::testing::read_file;

const std::string kDir = std::string(STOFT_SOURCE_DIR) + "/reports/runtime";

TEST(RuntimeReport, RegeneratesTheCommittedReportFromItsRuns) {
  const std::string committed = read_file(kDir + "/report.md");
  const json runs = json::parse(read_file(kDir + "/runs.json"), nullptr, false);
  ASSERT_FALSE(runs.is_discarded());
  // "Load average before A B C, after D E F (2 shared cores)."
  const std::string before = "Load average before ", after = ", after ";
  const auto a = committed.find(before);
  ASSERT_NE(a, std::string::npos);
  const auto b = committed.find(after, a);
  const auto c = committed.find(" (", b);
  ASSERT_TRUE(b != std::string::npos && c != std::string::npos);
  const std::string load_before = committed.substr(a + before.size(), b - a - before.size());
  const std::string load_after = committed.substr(b + after.size(), c - b - after.size());
  const std::string md =
      runtime_report_markdown(runtime_scenarios(), runs, "stoft report runtime", load_before, load_after,
                              configuration_line("reports/runtime/config.json", "stoft report runtime"));
  EXPECT_EQ(md, committed);
}

TEST(RuntimeReport, ARunThatFailedIsReportedNotRead) {
  json runs = json::parse(read_file(kDir + "/runs.json"), nullptr, false);
  ASSERT_FALSE(runs.is_discarded());
  runs["loss-5"]["runtime"] = nullptr;
  runs["loss-5"]["hil"] = nullptr;
  runs["loss-5"]["error"] = "stoft-runtime exit 1";
  runs["mix"].erase("hil");
  const std::string md = runtime_report_markdown(runtime_scenarios(), runs, "stoft report runtime", "1 1 1", "1 1 1", "");
  EXPECT_NE(md.find("| loss-5 | run failed: stoft-runtime exit 1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| mix | run failed: ? |"), std::string::npos) << md;
  EXPECT_EQ(md.find("5 % frame loss: keeps standing"), std::string::npos) << md;
  EXPECT_NE(md.find("1 % frame loss: keeps standing"), std::string::npos) << md;
}

// A watchdog trip in a run whose idle probe woke later than the watchdog is marked a host
// stall; the same trip with a prompt probe is a plain "not met".
TEST(RuntimeReport, AWatchdogTripDuringAHostStallIsMarked) {
  json runs = json::parse(read_file(kDir + "/runs.json"), nullptr, false);
  ASSERT_FALSE(runs.is_discarded());
  runs["loss-1"]["runtime"]["fault"] = "watchdog";
  runs["loss-1"]["probe"]["max_late_us"] = 9400.0;
  runs["stand60-walk30"]["runtime"]["fault"] = "watchdog";
  runs["stand60-walk30"]["probe"]["max_late_us"] = 4000.0;
  const std::string md = runtime_report_markdown(runtime_scenarios(), runs, "stoft report runtime", "1 1 1", "1 1 1", "");
  EXPECT_NE(md.find("runtime fault: watchdog | **not met** (host stall: the idle probe woke 9.4 ms late, longer "
                    "than the watchdog) |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("runtime fault: watchdog | **not met** |"), std::string::npos) << md;
  const auto first = md.find("host stall");
  EXPECT_EQ(md.find("host stall", first + 1), std::string::npos) << md;  // loss-1's alone
}

}  // namespace
}  // namespace stoft::reports
