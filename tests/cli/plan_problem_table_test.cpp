// The problem's table (config::problem_table(), through which reports::problem_from_json and
// `stoft plan`'s --problem, --set and --grid read, cli/plan_grid.h): the committed problem sets
// load to what they hold, its tree is the "problem" a plan writes (other_leg apart), and keys
// are set and refused by name.

#include <gtest/gtest.h>

#include <limits>

#include "../../cli/plan_grid.h"
#include "stoft/config/tables.h"
#include "stoft/reports/problem_io.h"

namespace stoft::testing {
namespace {

using nlohmann::json;
using planners::SwingMode;
using planners::SwingSpec;

json without_other_leg(json problem) {
  problem.erase("other_leg");
  return problem;
}

// The committed sets were written by problem_to_json (the dataset generator): each problem
// loads to a spec that writes back every key the file gives, value for value.
TEST(PlanProblemTable, CommittedProblemSetsLoadToWhatTheyHold) {
  for (const char* set : {"kicks-200.json", "kicks-holdout-200.json"}) {
    json document;
    std::string why;
    ASSERT_TRUE(reports::read_document(std::string(STOFT_SOURCE_DIR) + "/datasets/" + set, &document, &why)) << why;
    ASSERT_GE(document.at("problems").size(), 200u) << set;
    for (const json& problem : document.at("problems")) {
      SwingSpec loaded;
      ASSERT_TRUE(cli::problem_from_document(problem, std::nullopt, &loaded, &why)) << set << ": " << why;
      const json written = reports::problem_to_json(loaded);
      for (const auto& [key, value] : problem.items()) {
        if (key == "name" || key == "id") continue;
        ASSERT_EQ(written.at(key), value) << set << " " << problem.at("id") << " " << key;
      }
    }
  }
}

TEST(PlanProblemTable, ItsTreeIsTheProblemAPlanWrites) {
  for (SwingMode mode : {SwingMode::kick, SwingMode::walk}) {
    SwingSpec spec = reports::default_spec(mode);
    spec.floor_height = 0.01;
    const json written = without_other_leg(reports::problem_to_json(spec));
    EXPECT_EQ(json::parse(config::problem_table().to_tree(spec).dump()), written);
    spec.floor_height = -std::numeric_limits<double>::infinity();
    EXPECT_TRUE(config::problem_table().to_tree(spec).at("floor_height").is_null());
  }
}

TEST(PlanProblemTable, FilesSetsAndRefusals) {
  SwingSpec spec;
  std::string why;
  // A walk file applies onto the walk default; YAML's -.inf floor and null both mean no floor.
  const json walk = {{"mode", "walk"}, {"rho", 900.0}, {"floor_height", -std::numeric_limits<double>::infinity()},
                     {"limits", {{"v_max", 4.0}}}, {"name", "w"}, {"id", 3}};
  ASSERT_TRUE(cli::problem_from_document(walk, std::nullopt, &spec, &why)) << why;
  SwingSpec expected = reports::default_spec(SwingMode::walk);
  expected.rho = 900.0;
  expected.floor_height = -std::numeric_limits<double>::infinity();
  expected.limits.v_max = 4.0;
  EXPECT_EQ(reports::problem_to_json(spec), reports::problem_to_json(expected));
  // A --mode given first is the base instead of the file's (which then sets the mode alone).
  ASSERT_TRUE(cli::problem_from_document(json{{"rho", 900.0}}, SwingMode::walk, &spec, &why)) << why;
  EXPECT_EQ(spec.mode, SwingMode::walk);
  EXPECT_EQ(spec.via, reports::default_spec(SwingMode::walk).via);
  ASSERT_TRUE(cli::apply_problem_sets({"kick_pos=0.1,0,-0.5", "floor_height=none", "penalty_shape=cubic"}, &spec, &why))
      << why;
  EXPECT_EQ(spec.via, Eigen::Vector3d(0.1, 0.0, -0.5));
  EXPECT_TRUE(std::isinf(spec.floor_height));
  EXPECT_EQ(spec.penalty_shape, planners::PenaltyShape::cubic);
  EXPECT_FALSE(cli::problem_from_document(json{{"limits", {{"v_maxx", 3}}}}, std::nullopt, &spec, &why));
  EXPECT_EQ(why, "limits.v_maxx: unknown key (see `stoft config schema --command plan`)");
  EXPECT_FALSE(cli::problem_from_document(json{{"rho", "fast"}}, std::nullopt, &spec, &why));
  EXPECT_EQ(why, "rho: expected a number, got \"fast\"");
  EXPECT_FALSE(cli::apply_problem_sets({"rho=-1"}, &spec, &why));
  EXPECT_EQ(why.rfind("--set rho: must be in [0, ", 0), 0u) << why;
  EXPECT_FALSE(cli::apply_problem_sets({"other_leg=1"}, &spec, &why));
  EXPECT_EQ(why, "--set other_leg: not a problem key (see `stoft config schema --command plan`)");
  EXPECT_FALSE(cli::problem_from_document(json{{"other_leg", {{{"a", {0, 0, 0}}}}}}, std::nullopt, &spec, &why));
  EXPECT_EQ(why, "other_leg[0].b: missing");
}

TEST(PlanProblemTable, GridAxesReadTheTablesKinds) {
  config::GridAxis axis;
  std::string why;
  ASSERT_TRUE(cli::parse_plan_axis("kick_pos=0.1,0,-0.5;0.2,0,-0.5", &axis, &why)) << why;
  ASSERT_EQ(axis.values.size(), 2u);
  EXPECT_EQ(axis.values[1], config::Json::array({0.2, 0.0, -0.5}));
  ASSERT_TRUE(cli::parse_plan_axis("samples_per_piece=8:16:4", &axis, &why)) << why;
  EXPECT_EQ(axis.values, (std::vector<config::Json>{8, 12, 16}));
  ASSERT_TRUE(cli::parse_plan_axis("mode=kick,walk", &axis, &why)) << why;
  EXPECT_FALSE(cli::parse_plan_axis("mode=kick,volley", &axis, &why));
  EXPECT_EQ(why, "--grid mode: expected one of kick|walk, got 'volley'");
  EXPECT_FALSE(cli::parse_plan_axis("samples_per_piece=1,8", &axis, &why));
  EXPECT_EQ(why, "--grid samples_per_piece: must be in [2, 1000], got 1");
}

}  // namespace
}  // namespace stoft::testing
