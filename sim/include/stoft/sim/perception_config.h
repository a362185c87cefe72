#pragma once
// Where the kick scenarios take the ball and the goal from: the simulator's truth (the
// nominal placement, as before), or the head camera (rendered, detected and localized by
// perception/; the kick is then planned from what the camera saw only).

#include <optional>
#include <string>
#include <string_view>

#include "stoft/perception/ball_detector.h"
#include "stoft/perception/goal_detector.h"
#include "stoft/perception/image.h"

namespace stoft::sim {

enum class Perception { truth, camera };
std::string_view to_string(Perception perception);
std::optional<Perception> perception_from_string(std::string_view name);

struct PerceptionConfig {
  Perception mode = Perception::truth;
  std::string camera = "head";   // a camera of model::robot_cameras()
  perception::ImageEffects effects{0.6, 2.0};  // lens blur 0.6 px, sensor noise 2 levels
  perception::BallDetectorOptions ball;
  perception::GoalDetectorOptions goal;
  bool validate(std::string* why) const;
};

}  // namespace stoft::sim
