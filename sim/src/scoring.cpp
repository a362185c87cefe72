#include "stoft/sim/scoring.h"

#include <cmath>

namespace stoft::sim {

Eigen::Vector3d goal_lateral(const planners::Goal& goal) {
  // Facing the goal from the field one looks along -normal; left of that is z x (-normal).
  return Eigen::Vector3d(goal.normal.y(), -goal.normal.x(), 0.0);
}

double goal_plane_distance(const planners::Goal& goal, const Eigen::Vector3d& p) {
  Eigen::Vector3d d = p - goal.centre;
  d.z() = 0.0;
  return d.dot(goal.normal);
}

bool in_goal_mouth(const planners::Goal& goal, double y, double z) {
  return std::abs(y) < 0.5 * goal.width && z >= 0.0 && z < goal.height;
}

std::optional<GoalCrossing> goal_crossing(const planners::Goal& goal, const Eigen::Vector3d& before,
                                          const Eigen::Vector3d& after) {
  const double s0 = goal_plane_distance(goal, before);
  const double s1 = goal_plane_distance(goal, after);
  if (!(s0 > 0.0 && s1 <= 0.0)) return std::nullopt;
  const double f = s0 / (s0 - s1);
  GoalCrossing c;
  c.point = before + f * (after - before);
  c.y = (c.point - goal.centre).dot(goal_lateral(goal));
  c.z = c.point.z();
  c.scored = in_goal_mouth(goal, c.y, c.z);
  return c;
}

}  // namespace stoft::sim
