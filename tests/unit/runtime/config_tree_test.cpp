// The runtime's configuration tree (runtime/config_tree.h): the robot's YAML loads into the
// RuntimeConfig its own text spells (read here independently, with yaml-cpp), every key round
// trips through the effective tree, --set KEY=VALUE lands on its field and refusals name the
// dotted key.

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <set>

#include "stoft/runtime/config_tree.h"

namespace stoft::runtime {
namespace {

const std::string kDir = std::string(STOFT_SOURCE_DIR) + "/runtime/config";
const std::string kPearl = kDir + "/pearl.yaml";

void expect_range(const YAML::Node& node, const Range& r, const std::string& what) {
  EXPECT_DOUBLE_EQ(r.min, node[0].as<double>()) << what;
  EXPECT_DOUBLE_EQ(r.max, node[1].as<double>()) << what;
}

RuntimeConfig load(const std::vector<std::string>& sets = {}) {
  std::string why;
  const auto c = load_config(kPearl, &why, sets);
  EXPECT_TRUE(c) << why;
  return c.value_or(RuntimeConfig{});
}

std::string refusal(const std::vector<std::string>& sets) {
  std::string why;
  EXPECT_FALSE(load_config(kPearl, &why, sets));
  EXPECT_EQ(why.find('\n'), std::string::npos);
  return why;
}

TEST(ConfigTree, PearlLoadsAsItsTextSpells) {
  const RuntimeConfig c = load();
  const YAML::Node y = YAML::LoadFile(kPearl);
  EXPECT_EQ(c.urdf, (std::filesystem::path(kDir) / y["robot"]["urdf"].as<std::string>()).lexically_normal().string());
  EXPECT_DOUBLE_EQ(c.stand_hip_height, y["robot"]["stand_hip_height"].as<double>());
  EXPECT_DOUBLE_EQ(c.rate_hz, y["loop"]["rate_hz"].as<double>());
  EXPECT_EQ(c.realtime_priority, y["loop"]["realtime_priority"].as<int>());
  EXPECT_EQ(c.buses, y["can"]["buses"].as<std::vector<std::string>>());
  EXPECT_EQ(c.master_id, y["can"]["master_id"].as<std::uint32_t>());
  EXPECT_EQ(c.udp_host, y["udp"]["host"].as<std::string>());
  EXPECT_EQ(c.runtime_port, y["udp"]["runtime_port"].as<int>());
  EXPECT_EQ(c.robot_port, y["udp"]["robot_port"].as<int>());
  EXPECT_EQ(c.imu_source, y["imu"]["source"].as<std::string>());
  EXPECT_EQ(c.imu_port, y["imu"]["port"].as<int>());
  EXPECT_EQ(c.operator_port, y["operator"]["port"].as<int>());
  EXPECT_DOUBLE_EQ(c.max_acceleration, y["operator"]["max_acceleration"].as<double>());
  EXPECT_DOUBLE_EQ(c.max_yaw_acceleration, y["operator"]["max_yaw_acceleration"].as<double>());
  EXPECT_DOUBLE_EQ(c.enable_timeout, y["startup"]["enable_timeout_s"].as<double>());
  EXPECT_DOUBLE_EQ(c.stand_time, y["startup"]["stand_time_s"].as<double>());
  EXPECT_DOUBLE_EQ(c.blend_time, y["startup"]["blend_time_s"].as<double>());
  EXPECT_DOUBLE_EQ(c.watchdog, y["safety"]["watchdog_ms"].as<double>() * 1e-3);
  EXPECT_DOUBLE_EQ(c.damping_kd, y["safety"]["damping_kd"].as<double>());
  EXPECT_DOUBLE_EQ(c.max_tilt, y["safety"]["max_tilt_deg"].as<double>() * std::numbers::pi / 180.0);
  ASSERT_EQ(y["joints"].size(), static_cast<std::size_t>(model::kBipedDofs));
  for (int s = 0; s < model::kBipedDofs; ++s) {
    const JointConfig& j = c.joints[s];
    const YAML::Node n = y["joints"][model::joint_name(s)];
    ASSERT_TRUE(n) << j.name;
    EXPECT_EQ(j.name, model::joint_name(s));
    EXPECT_EQ(c.buses.at(static_cast<std::size_t>(j.bus)), n["bus"].as<std::string>()) << j.name;
    EXPECT_EQ(j.motor_id, n["motor_id"].as<std::uint32_t>()) << j.name;
    EXPECT_EQ(j.direction, n["direction"].as<int>()) << j.name;
    EXPECT_DOUBLE_EQ(j.zero_offset, n["zero_offset"].as<double>()) << j.name;
    EXPECT_DOUBLE_EQ(j.gear_ratio, n["gear_ratio"].as<double>()) << j.name;
    expect_range(n["ranges"]["position"], j.ranges.position, j.name + " position");
    expect_range(n["ranges"]["velocity"], j.ranges.velocity, j.name + " velocity");
    expect_range(n["ranges"]["torque"], j.ranges.torque, j.name + " torque");
    expect_range(n["ranges"]["kp"], j.ranges.kp, j.name + " kp range");
    expect_range(n["ranges"]["kd"], j.ranges.kd, j.name + " kd range");
    EXPECT_DOUBLE_EQ(j.torque_limit, n["torque_limit"].as<double>()) << j.name;
    expect_range(n["soft_limits"], j.soft_limits, j.name + " soft limits");
    EXPECT_DOUBLE_EQ(j.velocity_limit, n["velocity_limit"].as<double>()) << j.name;
    EXPECT_DOUBLE_EQ(j.kp, n["kp"].as<double>()) << j.name;
    EXPECT_DOUBLE_EQ(j.kd, n["kd"].as<double>()) << j.name;
  }
  // The controller's tuning is its defaults when the file leaves it out.
  EXPECT_EQ(c.controller.mpc_every, control::ControllerOptions{}.mpc_every);
  EXPECT_DOUBLE_EQ(c.mpc.mu, control::SrbMpcOptions{}.mu);
}

TEST(ConfigTree, EveryKeyRoundTripsThroughTheEffectiveTree) {
  RuntimeConfig c = load({"runtime.safety.watchdog_ms=7.5", "controller.mpc_every=5", "mpc.mu=0.6",
                          "runtime.joints.right_knee.ranges.kd=0,4", "runtime.can.buses=can1;can0"});
  const config::Json tree = runtime_tree(c);
  // The schema and the tree hold the same keys.
  config::Values leaves;
  std::string why;
  ASSERT_TRUE(config::flatten(tree, &leaves, &why)) << why;
  ASSERT_EQ(leaves.size(), runtime_schema().keys().size());
  for (std::size_t i = 0; i < leaves.size(); ++i) EXPECT_EQ(leaves[i].first, runtime_schema().keys()[i].info.name);
  // A run's printed JSON ({"config": tree, ...}) reruns to the same tree.
  RuntimeConfig back;
  const nlohmann::json record = {{"ticks", 10}, {"config", nlohmann::json::parse(tree.dump())}};
  ASSERT_TRUE(load_runtime_tree(record, "/nowhere", {}, &back, &why)) << why;
  EXPECT_EQ(runtime_tree(back), tree);
  EXPECT_DOUBLE_EQ(back.watchdog, 0.0075);
  EXPECT_EQ(back.controller.mpc_every, 5);
  EXPECT_DOUBLE_EQ(back.mpc.mu, 0.6);
  // The buses swapped: each joint's index follows its bus's name.
  EXPECT_EQ(back.buses, (std::vector<std::string>{"can1", "can0"}));
  EXPECT_EQ(back.joints[0].bus, 1);
  EXPECT_EQ(back.joints[0].bus_name, "can0");
  EXPECT_DOUBLE_EQ(back.joints[model::joint_slot(model::Side::right, model::LegJointId::knee)].ranges.kd.max, 4.0);
}

TEST(ConfigTree, SetLandsOnItsField) {
  EXPECT_DOUBLE_EQ(load({"runtime.safety.watchdog_ms=4"}).watchdog, 0.004);
  EXPECT_DOUBLE_EQ(load({"runtime.safety.max_tilt_deg=30"}).max_tilt, std::numbers::pi / 6.0);
  EXPECT_EQ(load({"runtime.udp.runtime_port=40000"}).runtime_port, 40000);
  EXPECT_DOUBLE_EQ(load({"runtime.joints.left_knee.kp=200"}).joints[3].kp, 200.0);
  // A relative urdf from --set is the caller's path, as given.
  EXPECT_EQ(load({"runtime.robot.urdf=x.urdf"}).urdf, "x.urdf");
}

TEST(ConfigTree, RefusalsNameTheDottedKey) {
  EXPECT_EQ(refusal({"runtime.watchdog_ms=4"}),
            "--set runtime.watchdog_ms: unknown key (did you mean 'runtime.safety.watchdog_ms'?)");
  EXPECT_EQ(refusal({"runtime.safety.watchdog_ms=fast"}),
            "--set runtime.safety.watchdog_ms: expected a finite number, got 'fast'");
  EXPECT_EQ(refusal({"runtime.safety.watchdog_ms=600"}),
            "--set runtime.safety.watchdog_ms: must be in (0, 500] ms, got 600.0");
  EXPECT_EQ(refusal({"runtime.safety.watchdog_ms=0.5"}),
            "--set runtime.safety.watchdog_ms: shorter than one loop period");
  EXPECT_EQ(refusal({"runtime.joints.left_knee.motor_id=3.5"}),
            "--set runtime.joints.left_knee.motor_id: expected an integer, got '3.5'");
  EXPECT_EQ(refusal({"runtime.joints.left_knee.ranges.kd=0"}),
            "--set runtime.joints.left_knee.ranges.kd: expected a list of 2 finite numbers, got [0.0]");
  EXPECT_EQ(refusal({"runtime.joints.left_knee.soft_limits=1,0.5"}),
            "--set runtime.joints.left_knee.soft_limits: needs finite min < max");
  EXPECT_EQ(refusal({"controller.mpc_every=0"}), "--set controller.mpc_every: must be in [1, 1000] ticks, got 0");
  EXPECT_EQ(refusal({"runtime.imu.source=can"}), "--set runtime.imu.source: expected one of udp, got 'can'");
  EXPECT_EQ(refusal({"runtime.safety.watchdog_ms=4", "runtime.safety.watchdog_ms=5"}),
            "--set runtime.safety.watchdog_ms: given twice");
}

TEST(ConfigTree, FileKeysNamedTwiceAreRefused) {
  RuntimeConfig c;
  std::string why;
  const nlohmann::json doc = {{"safety", {{"watchdog_ms", 5}}}, {"runtime.safety.watchdog_ms", 6}};
  EXPECT_FALSE(load_runtime_tree(doc, kDir, {}, &c, &why));
  EXPECT_EQ(why, "config: runtime.safety.watchdog_ms: given twice");
}

TEST(ConfigTree, SchemaRowsCarryTypeUnitDefaultRange) {
  const auto rows = describe_runtime();
  std::set<std::string> names;
  for (const auto& r : rows) {
    ASSERT_EQ(r.size(), 6u);
    EXPECT_FALSE(r[5].empty()) << r[0] << ": a description";
    names.insert(r[0]);
    if (r[0] == "runtime.safety.watchdog_ms") {
      EXPECT_EQ(r[1], "number");
      EXPECT_EQ(r[2], "ms");
      EXPECT_EQ(r[3], "required");
      EXPECT_EQ(r[4], "(0, 500]");
    }
    if (r[0] == "mpc.mu") {
      EXPECT_EQ(r[3], config::value_text(config::Json(control::SrbMpcOptions{}.mu)));
    }
    if (r[0] == "runtime.joints.left_knee.soft_limits") {
      EXPECT_EQ(r[1], "numbers[2]");
    }
  }
  EXPECT_EQ(names.size(), rows.size());
  // 21 settings, 16 per joint, and the controller's and the MPC's tables.
  EXPECT_GE(rows.size(), 21u + 16u * model::kBipedDofs + 10u);
  EXPECT_EQ(names.count("runtime.joints.right_ankle_pitch.ranges.torque"), 1u);
  EXPECT_EQ(names.count("controller.mpc_every"), 1u);
  EXPECT_EQ(names.count("mpc.mu"), 1u);
}

}  // namespace
}  // namespace stoft::runtime
