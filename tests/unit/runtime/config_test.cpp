#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "stoft/runtime/config.h"

namespace stoft::runtime {
namespace {

const std::string kDir = std::string(STOFT_SOURCE_DIR) + "/runtime/config";

std::string pearl() {
  std::ifstream in(kDir + "/pearl.yaml");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The text with the first occurrence of `from` replaced by `to`.
std::string edit(const std::string& from, const std::string& to) {
  std::string text = pearl();
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string refusal(const std::string& yaml) {
  std::string why;
  EXPECT_FALSE(parse_config(yaml, kDir, &why));
  EXPECT_EQ(why.find('\n'), std::string::npos);
  return why;
}

TEST(Config, TheCommittedConfigLoads) {
  std::string why;
  const auto c = load_config(kDir + "/pearl.yaml", &why);
  ASSERT_TRUE(c) << why;
  EXPECT_EQ(c->buses.size(), 2u);
  EXPECT_DOUBLE_EQ(c->watchdog, 0.005);
  EXPECT_DOUBLE_EQ(c->rate_hz, 1000.0);
  const JointConfig& knee = c->joints[model::joint_slot(model::Side::right, model::LegJointId::knee)];
  EXPECT_EQ(knee.name, "right_knee");
  EXPECT_EQ(knee.bus, 1);
  // The mapping inverts: joint -> motor -> joint, and torque through the gear.
  EXPECT_NEAR(knee.joint_position(knee.motor_position(0.9)), 0.9, 1e-12);
  EXPECT_NEAR(knee.joint_torque(knee.motor_torque(-30.0)), -30.0, 1e-12);
  EXPECT_NEAR(knee.motor_gain(100.0) * knee.gear_ratio * knee.gear_ratio, 100.0, 1e-12);
}

TEST(Config, MissingKeyIsNamed) {
  EXPECT_EQ(refusal(edit("    velocity_limit: 20\n", "")), "config: runtime.joints.left_hip_yaw.velocity_limit: missing");
  EXPECT_EQ(refusal(edit("  watchdog_ms: 5", "")), "config: runtime.safety.watchdog_ms: missing");
  EXPECT_EQ(refusal(edit("kd: [0, 5]}", "}")), "config: runtime.joints.left_hip_yaw.ranges.kd: missing");
}

TEST(Config, UnknownKeyIsNamed) {
  EXPECT_EQ(refusal("extra: 1\n" + pearl()), "config: runtime.extra: unknown key (see `stoft config schema --command runtime`)");
  EXPECT_EQ(refusal(edit("  watchdog_ms: 5", "  watchdog_ms: 5\n  watchdg: 3")), "config: runtime.safety.watchdg: unknown key (see `stoft config schema --command runtime`)");
  EXPECT_EQ(refusal(edit("  left_hip_roll:", "  left_elbow:\n    bus: can0\n  left_hip_roll:")),
            "config: runtime.joints.left_elbow: not a joint of the biped");
}

TEST(Config, WrongTypesAndValuesAreNamed) {
  EXPECT_EQ(refusal(edit("rate_hz: 1000", "rate_hz: fast")), "config: runtime.loop.rate_hz: expected a number, got \"fast\"");
  EXPECT_EQ(refusal(edit("torque_limit: 60", "torque_limit: 100")),
            "config: runtime.joints.left_hip_yaw.torque_limit: must be > 0 and inside ranges.torque");
  EXPECT_EQ(refusal(edit("bus: can0", "bus: can7")), "config: runtime.joints.left_hip_yaw.bus: 'can7' is not in can.buses");
  EXPECT_EQ(refusal(edit("motor_id: 2", "motor_id: 1")),
            "config: runtime.joints.left_hip_roll.motor_id: also used by left_hip_yaw on the same bus");
  EXPECT_EQ(refusal(edit("direction: 1", "direction: 0")), "config: runtime.joints.left_hip_yaw.direction: expected 1 or -1");
  EXPECT_EQ(refusal(edit("position: [-12.5, 12.5]", "position: [-0.2, 0.2]")),
            "config: runtime.joints.left_hip_yaw.soft_limits: outside ranges.position at the motor");
  EXPECT_NE(refusal("{{{").find("is not valid YAML"), std::string::npos);
}

}  // namespace
}  // namespace stoft::runtime
