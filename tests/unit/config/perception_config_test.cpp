// The perception keys of the configuration tree (config/src/perception_tables.cpp): they reach
// the PerceptionConfig the kick scenarios run with, their defaults are the structs' own, and a
// value the detectors' own checks refuse is named by its dotted key.

#include <gtest/gtest.h>

#include <string>

#include "stoft/config/run_config.h"

namespace {

using stoft::config::Json;
using stoft::config::RunConfig;
using stoft::config::run_schema;

std::string refusal(const Json& document, const std::vector<std::string>& sets = {}) {
  RunConfig c;
  std::string why;
  EXPECT_FALSE(stoft::config::load(document, sets, &c, &why));
  return why;
}

TEST(PerceptionConfig, KeysReachTheScenarioConfiguration) {
  const Json file = {{"perception", {{"mode", "camera"}, {"ball_detector", {{"min_value", 70}}}}}};
  RunConfig c;
  std::string why;
  ASSERT_TRUE(stoft::config::load(file,
                                  {"perception.effects.noise_sigma=4", "perception.goal_detector.width_tolerance=0.1",
                                   "perception.ball_detector.max_range=8"},
                                  &c, &why))
      << why;
  const auto& p = c.robot.kick.perception;
  EXPECT_EQ(p.mode, stoft::sim::Perception::camera);
  EXPECT_EQ(p.ball.min_value, 70);
  EXPECT_EQ(p.ball.max_range, 8.0);
  EXPECT_EQ(p.effects.noise_sigma, 4.0);
  EXPECT_EQ(p.goal.width_tolerance, 0.1);
  // Untouched keys keep the structs' defaults.
  EXPECT_EQ(p.ball.max_saturation, stoft::perception::BallDetectorOptions{}.max_saturation);
  EXPECT_EQ(p.effects.blur_sigma, stoft::sim::PerceptionConfig{}.effects.blur_sigma);
}

TEST(PerceptionConfig, DefaultsAreTheStructsOwn) {
  const RunConfig d;
  const stoft::sim::PerceptionConfig p;
  auto get = [&d](const std::string& key) {
    const auto* k = run_schema().find(key);
    EXPECT_NE(k, nullptr) << key;
    return k ? k->get(d) : Json();
  };
  EXPECT_EQ(get("perception.mode").get<std::string>(), "truth");
  EXPECT_EQ(get("perception.effects.blur_sigma").get<double>(), p.effects.blur_sigma);
  EXPECT_EQ(get("perception.effects.noise_sigma").get<double>(), p.effects.noise_sigma);
  EXPECT_EQ(get("perception.ball_detector.min_part_confidence").get<double>(), p.ball.min_part_confidence);
  EXPECT_EQ(get("perception.goal_detector.expected_width").get<double>(), p.goal.expected_width);
}

TEST(PerceptionConfig, RefusalsNameTheDottedKey) {
  EXPECT_EQ(refusal(Json{{"perception.mode", "lidar"}}).rfind("perception.mode: expected one of", 0), 0u);
  EXPECT_EQ(refusal(Json(), {"perception.ball_detector.min_value=300"})
                .rfind("perception.ball_detector.min_value: must be in [0, 255]", 0), 0u)
      << refusal(Json(), {"perception.ball_detector.min_value=300"});
  // Checks across fields come from the detectors' validate.
  EXPECT_EQ(refusal(Json{{"perception.ball_detector.strict_saturation", 0.5}})
                .rfind("perception.ball_detector.strict_saturation:", 0), 0u)
      << refusal(Json{{"perception.ball_detector.strict_saturation", 0.5}});
  EXPECT_EQ(refusal(Json{{"perception.ball_detector.min_radius_px", 300.0}})
                .rfind("perception.ball_detector.min_radius_px", 0), 0u);
  EXPECT_EQ(refusal(Json{{"perception.ball_detector.treshold", 1.0}})
                .rfind("perception.ball_detector.treshold: unknown key", 0), 0u);
}

}  // namespace
