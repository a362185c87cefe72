#pragma once
// The whole robot's kick episode (`stoft sim --scenario kick`) as JSON and as a trials.csv row,
// shared by `stoft sim` and `stoft sweep --scenario kick`.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "stoft/sim/robot_kick.h"

namespace stoft::cli {

// The foot-kick fields of episode_json plus the robot's (fell, disturbance, timing, plans).
nlohmann::ordered_json robot_episode_json(double angle_deg, const sim::RobotKickResult& r);
// The columns of a robot trials.csv row (episode_csv_columns() then the robot's; no wall
// times, so that the rows do not depend on the machine or the thread count) and the row.
const std::vector<std::string>& robot_episode_csv_columns();
std::string robot_episode_csv_row(double angle_deg, const sim::RobotKickResult& r);

}  // namespace stoft::cli
