// The configuration tree: every key round-trips through the loader, defaults are the structs'
// own, bad keys, types and ranges are refused by their dotted names, and later sources win.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <map>
#include <set>
#include <string>

#include "stoft/config/run_config.h"
#include "stoft/config/tables.h"

namespace {

using stoft::config::Json;
using stoft::config::Kind;
using stoft::config::RunConfig;
using stoft::config::run_schema;

// A valid value of the key other than its default (inside its range, a different choice).
template <class T>
Json other_value(const stoft::config::Key<T>& key, const Json& current) {
  const auto& k = key.info;
  auto inside = [&k](double x) {
    const double lo = std::isfinite(k.lo) ? k.lo : -1e3, hi = std::isfinite(k.hi) ? k.hi : 1e3;
    // A point 0.37 of the way into the range, away from either end and from most defaults.
    double y = lo + 0.37 * (hi - lo);
    if (y == x) y = lo + 0.61 * (hi - lo);
    return y;
  };
  switch (k.kind) {
    case Kind::number: return Json(inside(current.get<double>()));
    case Kind::integer: {
      const long long lo = static_cast<long long>(std::isfinite(k.lo) ? k.lo : 0);
      const long long x = current.get<long long>();
      return Json(x == lo ? lo + 1 : lo);
    }
    case Kind::boolean: return Json(!current.get<bool>());
    case Kind::choice:
      for (const auto& c : k.choices) {
        if (c != current.get<std::string>()) return Json(c);
      }
      return current;
    case Kind::vector3: {
      const double x = inside(current[0].get<double>());
      return Json::array({x, x, x});
    }
    case Kind::numbers: {
      Json v = current;
      for (auto& x : v) x = inside(x.get<double>());
      return v;
    }
    case Kind::list:
      if (!k.choices.empty()) return Json::array({k.choices.back()});
      return Json::array({"angle=0"});
    case Kind::text: return Json(current.get<std::string>() + "-other");
  }
  return current;
}

TEST(ConfigSchema, DefaultsAreTheStructsOwn) {
  const RunConfig d;
  auto get = [&d](const std::string& key) {
    const auto* k = run_schema().find(key);
    EXPECT_NE(k, nullptr) << key;
    return k ? k->get(d) : Json();
  };
  EXPECT_EQ(get("planner.rho").get<double>(), stoft::planners::default_kick_spec().rho);
  EXPECT_EQ(get("limits.v_max").get<double>(), stoft::planners::Limits{}.v_max);
  EXPECT_EQ(get("limits.a_max").get<double>(), stoft::planners::Limits{}.a_max);
  EXPECT_EQ(get("noise.restitution_spread").get<double>(), stoft::sim::NoiseParams{}.restitution_spread);
  EXPECT_EQ(get("ball.restitution").get<double>(), stoft::sim::nominal_ball().restitution);
  EXPECT_EQ(get("solver.backend").get<std::string>(), stoft::solvers::Options{}.backend);
  EXPECT_EQ(get("scenario.distance").get<double>(), stoft::sim::FootKickConfig{}.distance);
  EXPECT_EQ(get("robot.rho").get<double>(), stoft::sim::RobotKickConfig{}.chain.rho);
  const Eigen::Vector3d kp = stoft::control::SwingGains{}.kp;
  EXPECT_EQ(get("controller.swing_gains.kp"), Json::array({kp.x(), kp.y(), kp.z()}));
  EXPECT_EQ(get("mpc.f_max").get<double>(), stoft::control::SrbMpcOptions{}.f_max);
  EXPECT_EQ(get("angle").get<double>(), 0.0);
  EXPECT_EQ(get("sweep.grid"), Json::array({"angle=-90:90:10"}));
}

// Each key of `table` set alone to another valid value reads back that value and moves no
// other key.
template <class T>
void expect_every_key_round_trips(const stoft::config::Table<T>& table, std::size_t min_keys) {
  const T defaults{};
  ASSERT_GT(table.keys().size(), min_keys);
  std::set<std::string> names;
  for (const auto& key : table.keys()) {
    EXPECT_TRUE(names.insert(key.info.name).second) << key.info.name << " listed twice";
    const Json value = other_value(key, key.get(defaults));
    ASSERT_NE(value, key.get(defaults)) << key.info.name;
    std::string why;
    ASSERT_TRUE(key.info.check(value, &why)) << key.info.name << ": " << why;
    T c{};
    key.set(c, value);
    const Json back = key.get(c);
    if (value.is_number()) {
      EXPECT_NEAR(back.get<double>(), value.get<double>(), 1e-9 * std::max(1.0, std::abs(value.get<double>())))
          << key.info.name;
    } else {
      EXPECT_EQ(back, value) << key.info.name;
    }
    // Setting one key moves no other.
    const auto before = table.to_values(defaults);
    const auto after = table.to_values(c);
    for (std::size_t i = 0; i < before.size(); ++i) {
      if (before[i].first != key.info.name) {
        EXPECT_EQ(before[i].second, after[i].second) << key.info.name << " moved " << before[i].first;
      }
    }
  }
}

TEST(ConfigSchema, EveryKeyRoundTrips) { expect_every_key_round_trips(run_schema(), 80u); }

// The standing and walking robot's tree (stoft sim --scenario stand|walk).
TEST(LocomotionSchema, EveryKeyRoundTrips) {
  expect_every_key_round_trips(stoft::config::locomotion_table(), 40u);
}

TEST(LocomotionSchema, DefaultsAreTheStructsOwnAndChecksNameTheKey) {
  using stoft::config::locomotion_table;
  const stoft::sim::LocomotionConfig d;
  auto get = [&d](const std::string& key) {
    const auto* k = locomotion_table().find(key);
    EXPECT_NE(k, nullptr) << key;
    return k ? k->get(d) : Json();
  };
  EXPECT_EQ(get("scenario.duration").get<double>(), d.duration);
  EXPECT_NEAR(get("scenario.max_tilt").get<double>(), 45.0, 1e-12);
  EXPECT_EQ(get("scenario.estimator").get<std::string>(), "truth");
  EXPECT_EQ(get("scene.urdf").get<std::string>(), "");  // the committed biped
  EXPECT_EQ(get("sensor_noise.gyro").get<double>(), stoft::sim::SensorNoise{}.gyro);
  EXPECT_EQ(get("mpc.qp.backend").get<std::string>(), stoft::solvers::QpOptions{}.backend);
  EXPECT_EQ(get("controller.estimator.kinematics_noise").get<double>(),
            stoft::control::EstimatorOptions{}.kinematics_noise);
  stoft::sim::LocomotionConfig c;
  std::string why;
  ASSERT_TRUE(stoft::config::load_tree(locomotion_table(), Json{{"push", {{"force", 60.0}, {"duration", 0.1}, {"period", 1.0}}}},
                                       {"scenario.estimator=kf", "scenario.max_tilt=30", "mpc.qp.backend=inhouse_dense"},
                                       &c, &why))
      << why;
  EXPECT_EQ(c.push.force, 60.0);
  EXPECT_EQ(c.options.controller.estimator.kind, stoft::control::EstimatorKind::kf);
  EXPECT_NEAR(c.max_tilt, std::numbers::pi / 6.0, 1e-12);
  EXPECT_EQ(c.options.mpc.qp.backend, "inhouse_dense");
  // The structs' own checks, named by the tree's keys.
  c = stoft::sim::LocomotionConfig{};
  EXPECT_FALSE(stoft::config::load_tree(locomotion_table(), Json{{"push.force", 60.0}}, {}, &c, &why));
  EXPECT_EQ(why.rfind("push.duration: ", 0), 0u) << why;
  EXPECT_FALSE(stoft::config::load_tree(locomotion_table(), nullptr, {"scene.urdf=/nonexistent/robot.urdf"}, &c, &why));
  EXPECT_EQ(why, "scene.urdf: no such file '/nonexistent/robot.urdf'");
  EXPECT_FALSE(stoft::config::load_tree(locomotion_table(), nullptr, {"scene.contact_timeconst=0.0015"}, &c, &why));
  EXPECT_NE(why.find("scene.contact_timeconst: "), std::string::npos) << why;
  EXPECT_FALSE(stoft::config::load_tree(locomotion_table(), nullptr, {"controller.estimator.velocity_noise=0"}, &c, &why));
  EXPECT_NE(why.find("controller.estimator.velocity_noise: "), std::string::npos) << why;
  EXPECT_FALSE(stoft::config::load_tree(locomotion_table(), nullptr, {"mpc.qp.backend=osqp"}, &c, &why));
  EXPECT_NE(why.find("mpc.qp.backend: "), std::string::npos) << why;
  EXPECT_FALSE(stoft::config::load_tree(locomotion_table(), nullptr, {"mpc.qp.max_iterations=0"}, &c, &why));
  EXPECT_NE(why.find("mpc.qp.max_iterations: "), std::string::npos) << why;
  EXPECT_FALSE(stoft::config::load_tree(locomotion_table(), nullptr, {"scenario.name=walk"}, &c, &why));
  EXPECT_EQ(why.rfind("--set scenario.name: unknown key", 0), 0u) << why;
}

TEST(ConfigSchema, TheTreeLoadsBackToTheSameConfiguration) {
  RunConfig c;
  std::string why;
  ASSERT_TRUE(stoft::config::load(Json{{"planner", {{"rho", 750.0}}}, {"limits.v_max", 4.5}},
                                  {"noise.enabled=false", "controller.swing_gains.kp=1000,1100,1200"},
                                  &c, &why))
      << why;
  const Json tree = run_schema().to_tree(c);
  RunConfig back;
  ASSERT_TRUE(stoft::config::load(tree, {}, &back, &why)) << why;
  EXPECT_EQ(run_schema().to_tree(back), tree);
  EXPECT_EQ(back.robot.kick.swing.rho, 750.0);
  EXPECT_EQ(back.robot.kick.swing.limits.v_max, 4.5);
  EXPECT_FALSE(back.robot.kick.noise.enabled);
  EXPECT_EQ(back.robot.options.controller.swing_gains.kp, Eigen::Vector3d(1000, 1100, 1200));
}

TEST(ConfigSchema, TheSchemaDescribesEveryKeyTheTreeHolds) {
  const RunConfig d;
  const auto rows = stoft::config::describe(run_schema(), d);
  stoft::config::Values flat;
  std::string why;
  ASSERT_TRUE(stoft::config::flatten(run_schema().to_tree(d), &flat, &why)) << why;
  ASSERT_EQ(rows.size(), flat.size());
  // The tree groups the keys by section; the same keys, with the schema's defaults.
  std::map<std::string, std::string> tree;
  for (const auto& [key, value] : flat) tree[key] = stoft::config::value_text(value);
  for (const auto& row : rows) {
    ASSERT_EQ(tree.count(row[0]), 1u) << row[0];
    EXPECT_EQ(row[3], tree[row[0]]) << row[0];
    EXPECT_FALSE(row[5].empty()) << row[0] << " has no description";
  }
}

std::string refusal(const Json& document, const std::vector<std::string>& sets = {}) {
  RunConfig c;
  const RunConfig before;
  std::string why;
  EXPECT_FALSE(stoft::config::load(document, sets, &c, &why));
  // A refused load changes nothing.
  EXPECT_EQ(run_schema().to_tree(c), run_schema().to_tree(before));
  return why;
}

TEST(ConfigLoader, RefusesBadKeysTypesAndRangesByName) {
  EXPECT_EQ(refusal(Json{{"planner", {{"rhoo", 1.0}}}}).rfind("planner.rhoo: unknown key", 0), 0u);
  EXPECT_EQ(refusal(Json{{"planner.rho", "fast"}}).rfind("planner.rho: expected a number", 0), 0u);
  EXPECT_EQ(refusal(Json{{"limits.v_max", 0.0}}).rfind("limits.v_max: must be in [0.001, 100]", 0), 0u);
  EXPECT_EQ(refusal(Json{{"planner.samples_per_piece", 2.5}}).rfind("planner.samples_per_piece: expected an integer", 0), 0u);
  EXPECT_EQ(refusal(Json{{"solver.backend", "newton"}}).rfind("solver.backend: expected one of", 0), 0u);
  EXPECT_EQ(refusal(Json{{"controller.swing_gains.kp", Json::array({1.0, 2.0})}})
                .rfind("controller.swing_gains.kp: expected a list of 3 numbers", 0), 0u);
  EXPECT_EQ(refusal(Json{{"noise.enabled", 1}}).rfind("noise.enabled: expected true or false", 0), 0u);
  EXPECT_EQ(refusal(Json{{"sweep.planners", Json::array({"stoft", "stoft"})}})
                .rfind("sweep.planners: 'stoft' listed twice", 0), 0u);
  // Checks across fields come from the structs' validate, named by the dotted key.
  EXPECT_EQ(refusal(Json{{"noise.sliding_friction_lo", 0.9}, {"noise.sliding_friction_hi", 0.5}})
                .rfind("noise.sliding_friction_lo/hi", 0), 0u);
  EXPECT_EQ(refusal(Json{{"noise.restitution_spread", 0.5}}).rfind("noise.restitution_spread:", 0), 0u);
  EXPECT_EQ(refusal(Json{{"mpc.f_min", 600.0}}).rfind("mpc.", 0), 0u);
  // The same key nested and dotted.
  EXPECT_EQ(refusal(Json{{"limits", {{"v_max", 4.0}}}, {"limits.v_max", 5.0}}), "limits.v_max: given twice");
  EXPECT_EQ(refusal(Json::array({1, 2})).rfind("configuration: expected a mapping", 0), 0u);
  // --set texts.
  EXPECT_EQ(refusal(Json(), {"planner.rho"}).rfind("--set: expected KEY=VALUE", 0), 0u);
  EXPECT_EQ(refusal(Json(), {"planner.rho=1e400"}).rfind("--set planner.rho: expected a finite number", 0), 0u);
  EXPECT_EQ(refusal(Json(), {"planner.rho=1", "planner.rho=2"}), "--set planner.rho: given twice");
  EXPECT_EQ(refusal(Json(), {"rho=1"}).rfind("--set rho: unknown key (did you mean 'planner.rho'?)", 0), 0u);
}

TEST(ConfigLoader, LaterSourcesWin) {
  const Json file = {{"planner", {{"rho", 100.0}}}, {"limits", {{"v_max", 4.0}}}};
  RunConfig c;
  std::string why;
  ASSERT_TRUE(stoft::config::load(file, {}, &c, &why)) << why;
  EXPECT_EQ(c.robot.kick.swing.rho, 100.0);
  EXPECT_EQ(c.robot.kick.swing.limits.v_max, 4.0);
  EXPECT_EQ(c.robot.kick.swing.limits.a_max, stoft::planners::Limits{}.a_max);  // the default
  RunConfig s;
  ASSERT_TRUE(stoft::config::load(file, {"planner.rho=200"}, &s, &why)) << why;
  EXPECT_EQ(s.robot.kick.swing.rho, 200.0);
  EXPECT_EQ(s.robot.kick.swing.limits.v_max, 4.0);
  // A value a --set repairs is not refused on the way (the checks run once, at the end).
  RunConfig r;
  ASSERT_TRUE(stoft::config::load(Json{{"noise.sliding_friction_lo", 0.9}}, {"noise.sliding_friction_hi=1.2"}, &r, &why))
      << why;
  // A sweep's run.json: its "config" member.
  RunConfig j;
  ASSERT_TRUE(stoft::config::load(Json{{"commands", Json::array()}, {"config", file}}, {}, &j, &why)) << why;
  EXPECT_EQ(j.robot.kick.swing.rho, 100.0);
}

}  // namespace
