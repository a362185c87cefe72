#pragma once
// Scoring against the goal mouth: the ball's centre crosses the goal line between the posts
// and under the bar (planners::Goal: a vertical rectangle centred at ground level).

#include <optional>

#include <Eigen/Core>

#include "stoft/planners/ball.h"

namespace stoft::sim {

struct GoalCrossing {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // where the centre met the goal plane
  double y = 0.0;  // along the goal line from the goal centre, left as seen from the field (m)
  double z = 0.0;  // height of the centre (m)
  bool scored = false;  // |y| < width / 2 and 0 <= z < height
};

// Unit vector along the goal line, to the left as seen from the field (crossing y is measured
// along it from the goal centre).
Eigen::Vector3d goal_lateral(const planners::Goal& goal);

// Signed distance of `p` from the goal plane, positive on the field side.
double goal_plane_distance(const planners::Goal& goal, const Eigen::Vector3d& p);

// The crossing of the goal plane by the segment from `before` to `after` (consecutive ball
// centres) when it goes from the field side (distance > 0) to the goal side (<= 0); nullopt
// otherwise. The point is interpolated linearly along the segment.
std::optional<GoalCrossing> goal_crossing(const planners::Goal& goal, const Eigen::Vector3d& before,
                                          const Eigen::Vector3d& after);

// Whether a crossing at (y, z) of the goal plane is in the mouth.
bool in_goal_mouth(const planners::Goal& goal, double y, double z);

}  // namespace stoft::sim
