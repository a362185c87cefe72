// The short fuzz runs: a few thousand random specs and mutated inputs, every count that must be
// zero asserted zero (the long runs are `stoft_fuzz`, see fuzz.h).

#include <gtest/gtest.h>

#include <filesystem>

#include "fuzz.h"

namespace stoft::fuzz {
namespace {

std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

TEST(PlannerFuzz, NoCrashNoNanNoContradictedStatusWithinBudget) {
  PlannerFuzzOptions o;
  o.count = 600;
  o.seed = 20261217;
  // Every backend gets a share (the hard-constrained ones on fewer specs: they are slower).
  o.solvers = {"lbfgs", "nlopt", "ipopt", "nlopt-slsqp"};
  o.time_limit_s = 0.2;
  // CI machines are shared: a preempted plan must not fail the test, a runaway one does.
  o.budget_slack_s = 1.0;
  const PlannerFuzzCounts c = fuzz_planner(o);
  EXPECT_EQ(c.specs, o.count);
  EXPECT_EQ(c.exceptions, 0) << joined(c.examples);
  EXPECT_EQ(c.non_finite_ok, 0) << joined(c.examples);
  EXPECT_EQ(c.non_finite_other, 0) << joined(c.examples);
  EXPECT_EQ(c.contradicted, 0) << joined(c.examples);
  EXPECT_EQ(c.check_not_conservative, 0) << joined(c.examples);
  EXPECT_EQ(c.over_time, 0) << joined(c.examples);
  // The constrained backends overrun by at most an iteration (fuzz.h): a few seconds at worst.
  EXPECT_LT(c.worst_time_constrained_s, o.time_limit_s + 5.0);
  // The generator reaches every outcome, so the checks above are not vacuous.
  EXPECT_GT(c.by_status[0] + c.by_status[1], o.count / 4);
  EXPECT_GT(c.by_status[2], 0);
  EXPECT_GT(c.by_status[4], o.count / 20);
}

TEST(ParserFuzz, EveryInputAcceptedFiniteOrRefusedInOneLine) {
  ParserFuzzOptions o;
  o.count = 500;
  o.seed = 7;
  const auto dir = std::filesystem::temp_directory_path() /
                   ("stoft-parser-fuzz-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::create_directories(dir);
  o.scratch_dir = dir.string();
  const ParserFuzzCounts c = fuzz_parsers(o);
  std::filesystem::remove_all(dir);
  EXPECT_EQ(c.exceptions, 0) << joined(c.examples);
  EXPECT_EQ(c.bad_messages, 0) << joined(c.examples);
  EXPECT_EQ(c.non_finite_accepted, 0) << joined(c.examples);
  // Mutations both break and keep inputs.
  EXPECT_GT(c.refused_files, o.count / 10);
  EXPECT_LT(c.refused_files, c.problem_files);
  EXPECT_GT(c.refused_kick_logs, o.count / 10);
}

}  // namespace
}  // namespace stoft::fuzz
