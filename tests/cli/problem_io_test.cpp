// The problem loader and its JSON round trip, through the library.

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "stoft/reports/problem_io.h"
#include "run_stoft.h"

namespace stoft::reports {
namespace {

using nlohmann::json;
using planners::SwingSpec;

void expect_same(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const char* field) {
  for (int i = 0; i < 3; ++i) EXPECT_EQ(a[i], b[i]) << field << "[" << i << "]";
}

// Field by field, so that a field problem_to_json forgets shows up here by name.
void expect_same_spec(const SwingSpec& a, const SwingSpec& b) {
  EXPECT_EQ(a.mode, b.mode);
  expect_same(a.start.p, b.start.p, "start.p");
  expect_same(a.start.v, b.start.v, "start.v");
  expect_same(a.start.a, b.start.a, "start.a");
  expect_same(a.via, b.via, "via");
  expect_same(a.via_velocity, b.via_velocity, "via_velocity");
  expect_same(a.end.p, b.end.p, "end.p");
  expect_same(a.end.v, b.end.v, "end.v");
  expect_same(a.end.a, b.end.a, "end.a");
  EXPECT_EQ(a.limits.v_max, b.limits.v_max);
  EXPECT_EQ(a.limits.a_max, b.limits.a_max);
  EXPECT_EQ(a.limits.t_max, b.limits.t_max);
  EXPECT_EQ(a.rho, b.rho);
  EXPECT_EQ(a.weights.time_bound, b.weights.time_bound);
  EXPECT_EQ(a.weights.velocity, b.weights.velocity);
  EXPECT_EQ(a.weights.acceleration, b.weights.acceleration);
  EXPECT_EQ(a.weights.collision, b.weights.collision);
  EXPECT_EQ(a.weights.workspace, b.weights.workspace);
  EXPECT_EQ(a.weights.floor, b.weights.floor);
  EXPECT_EQ(a.samples_per_piece, b.samples_per_piece);
  EXPECT_EQ(a.foot_radius, b.foot_radius);
  ASSERT_EQ(a.other_leg.size(), b.other_leg.size());
  for (std::size_t i = 0; i < a.other_leg.size(); ++i) {
    expect_same(a.other_leg[i].a, b.other_leg[i].a, "other_leg.a");
    expect_same(a.other_leg[i].b, b.other_leg[i].b, "other_leg.b");
    EXPECT_EQ(a.other_leg[i].radius, b.other_leg[i].radius);
  }
  expect_same(a.hip_center, b.hip_center, "hip_center");
  EXPECT_EQ(a.workspace_radius, b.workspace_radius);
  EXPECT_EQ(a.floor_height, b.floor_height);
  EXPECT_EQ(a.extra_waypoints, b.extra_waypoints);
}

// A spec whose every field differs from the defaults, with values that do not print short.
SwingSpec unusual_spec() {
  SwingSpec s = planners::default_kick_spec();
  s.mode = planners::SwingMode::walk;
  s.start = {{0.01 / 3, -0.02, -0.68}, {0.1, 0.2, 0.3}, {1.0 / 7, 2.0, -3.0}};
  s.via = {0.2, std::nextafter(-0.1, 0.0), -0.5};
  s.via_velocity = {1.1, -2.2, 0.3};
  s.end = {{0.19, 0.01, -0.69}, {0.0, 0.1, 0.0}, {0.5, 0.0, 0.25}};
  s.limits = {4.75, 13.5, 1.0e-1 * 11};
  s.rho = 1234.5678;
  s.weights = {1.0, 2.0, 3.0, 4.0, 5.0, 6.0};
  s.samples_per_piece = 9;
  s.foot_radius = 0.045;
  s.other_leg = {{{0.0, 0.21, 0.0}, {0.1, 0.2, -0.3}, 0.055}};
  s.hip_center = {0.001, -0.002, 0.003};
  s.workspace_radius = 0.81;
  s.floor_height = -0.7;
  s.extra_waypoints = 2;
  return s;
}

TEST(ProblemJson, RoundTripRestoresEveryField) {
  for (const SwingSpec& original :
       {planners::default_kick_spec(), unusual_spec(),
        planners::default_walk_spec(Eigen::Vector3d(0.2, 0.05, 0.0), 0.07)}) {
    const json j = problem_to_json(original);
    // Start from a different spec so that nothing passes by being left untouched.
    SwingSpec in_memory = planners::default_walk_spec(Eigen::Vector3d(0.1, 0, 0), 0.05);
    std::string why;
    ASSERT_TRUE(problem_from_json(j, &in_memory, &why)) << why;
    expect_same_spec(original, in_memory);

    SwingSpec through_text = planners::default_walk_spec(Eigen::Vector3d(0.1, 0, 0), 0.05);
    ASSERT_TRUE(problem_from_json(json::parse(j.dump()), &through_text, &why)) << why;
    expect_same_spec(original, through_text);
    EXPECT_EQ(problem_to_json(through_text), j);
  }
}

TEST(ProblemJson, NoFloorRoundTripsAsNull) {
  SwingSpec s = planners::default_kick_spec();
  s.floor_height = -std::numeric_limits<double>::infinity();
  const json j = problem_to_json(s);
  EXPECT_TRUE(j["floor_height"].is_null());
  SwingSpec back = planners::default_kick_spec();
  std::string why;
  ASSERT_TRUE(problem_from_json(json::parse(j.dump()), &back, &why)) << why;
  EXPECT_EQ(back.floor_height, s.floor_height);
}

TEST(ProblemJson, AbsentKeysKeepTheBaseAndRefusalsLeaveItUntouched) {
  SwingSpec s = planners::default_kick_spec();
  std::string why;
  ASSERT_TRUE(problem_from_json(json{{"rho", 100.0}, {"limits", {{"a_max", 12.0}}}}, &s, &why));
  EXPECT_EQ(s.rho, 100.0);
  EXPECT_EQ(s.limits.a_max, 12.0);
  EXPECT_EQ(s.limits.v_max, planners::Limits{}.v_max);

  const SwingSpec before = s;
  EXPECT_FALSE(problem_from_json(json{{"rho", 5.0}, {"weights", {{"colision", 1.0}}}}, &s, &why));
  EXPECT_EQ(why, "weights.colision: unknown key (see `stoft config schema --command plan`)");
  expect_same_spec(before, s);
}

TEST(ProblemJson, NameAndIdAreAcceptedAndIgnored) {
  SwingSpec s = planners::default_kick_spec();
  std::string why;
  EXPECT_TRUE(problem_from_json(json{{"name", "toe kick"}, {"id", 7}}, &s, &why)) << why;
  expect_same_spec(s, planners::default_kick_spec());
  EXPECT_FALSE(problem_from_json(json{{"name", 3}}, &s, &why));
  EXPECT_NE(why.find("name"), std::string::npos);
}

TEST(ProblemYaml, ScalarsResolveLikeYamlCore) {
  const std::string path = stoft::testing::write_file("scalars.yaml",
                                               "a: 3\n"
                                               "b: -2.5e-1\n"
                                               "c: \"3\"\n"
                                               "d: true\n"
                                               "e: ~\n"
                                               "f: -.inf\n"
                                               "g: inf\n"
                                               "h: +7\n");
  json doc;
  std::string why;
  ASSERT_TRUE(read_document(path, &doc, &why)) << why;
  EXPECT_TRUE(doc["a"].is_number_integer());
  EXPECT_EQ(doc["b"], -0.25);
  EXPECT_EQ(doc["c"], "3");
  EXPECT_EQ(doc["d"], true);
  EXPECT_TRUE(doc["e"].is_null());
  EXPECT_EQ(doc["f"].get<double>(), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(doc["g"], "inf");
  EXPECT_EQ(doc["h"], 7);
}

TEST(ProblemFile, LoadProblemAppliesTheFile) {
  const std::string path = stoft::testing::write_file("walk.yaml",
                                               "mode: walk\n"
                                               "kick_pos: [0.1, 0.0, -0.6]\n"
                                               "foothold: {p: [0.2, 0.0, -0.69]}\n");
  SwingSpec s = planners::default_kick_spec();
  std::string why;
  ASSERT_TRUE(load_problem(path, &s, &why)) << why;
  EXPECT_EQ(s.mode, planners::SwingMode::walk);
  expect_same(s.via, Eigen::Vector3d(0.1, 0.0, -0.6), "via");
  expect_same(s.end.p, Eigen::Vector3d(0.2, 0.0, -0.69), "end.p");
  EXPECT_TRUE(s.validate(&why)) << why;

  EXPECT_FALSE(load_problem(path + ".missing", &s, &why));
  EXPECT_NE(why.find("cannot read"), std::string::npos) << why;
}

TEST(CommandLineValues, StrictNumbersAndVectors) {
  double x = 0.0;
  EXPECT_TRUE(parse_finite("1e-3", &x));
  EXPECT_EQ(x, 1e-3);
  EXPECT_TRUE(parse_finite("+2", &x));
  EXPECT_EQ(x, 2.0);
  for (const char* bad : {"", " 1", "1 ", "1x", "nan", "inf", "-inf", "1e999", "+-1", "0x10"}) {
    EXPECT_FALSE(parse_finite(bad, &x)) << bad;
  }
  Eigen::Vector3d v;
  EXPECT_TRUE(parse_vector3("0.3,-0.1,-0.6", &v));
  expect_same(v, Eigen::Vector3d(0.3, -0.1, -0.6), "v");
  for (const char* bad : {"1,2", "1,2,3,4", "1,,3", ",1,2", "1,2,", "1;2;3", "1,2,nan"}) {
    EXPECT_FALSE(parse_vector3(bad, &v)) << bad;
  }
}

}  // namespace
}  // namespace stoft::reports
