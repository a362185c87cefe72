#pragma once
// One simulated kick episode as the JSON object `stoft sim` prints and as a trials.csv row
// (`stoft sweep`), for the floating-foot lab and for the whole robot: shared by the commands
// and the reports so that every file holds the same fields.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "stoft/sim/foot_kick.h"
#include "stoft/sim/robot_kick.h"

namespace stoft::reports {

// One episode as the JSON object `stoft sim` prints; `angle_deg` is the angle as the user
// gave it (the result holds radians).
nlohmann::ordered_json episode_json(double angle_deg, const sim::FootKickResult& r);

// The columns of a trials.csv row and the row itself (the JSON fields of episode_json without
// the free-text reasons, numbers in shortest round-trip form, empty for none).
const std::vector<std::string>& episode_csv_columns();
std::string episode_csv_row(double angle_deg, const sim::FootKickResult& r);

// The foot-kick fields of episode_json plus the robot's (fell, disturbance, timing, plans).
nlohmann::ordered_json robot_episode_json(double angle_deg, const sim::RobotKickResult& r);

// The columns of a robot trials.csv row (episode_csv_columns() then the robot's; no wall
// times, so that the rows do not depend on the machine or the thread count) and the row.
const std::vector<std::string>& robot_episode_csv_columns();
std::string robot_episode_csv_row(double angle_deg, const sim::RobotKickResult& r);

}  // namespace stoft::reports
