#include "stoft/model/leg.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace stoft::model {

LegPoints leg_points(const LegGeometry& g, const LegJoints& q, const Eigen::Vector3d& hip) {
  using Eigen::AngleAxisd;
  using Eigen::Vector3d;
  // Joint order along the chain: yaw (z), roll (x), pitch (y) at the hip; knee and ankle pitch.
  const Eigen::Matrix3d r_hip = (AngleAxisd(q.hip_yaw, Vector3d::UnitZ()) *
                                 AngleAxisd(q.hip_roll, Vector3d::UnitX()) *
                                 AngleAxisd(q.hip_pitch, Vector3d::UnitY()))
                                    .toRotationMatrix();
  const Eigen::Matrix3d r_knee = r_hip * AngleAxisd(q.knee, Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d r_foot =
      r_knee * AngleAxisd(q.ankle_pitch, Vector3d::UnitY()).toRotationMatrix();

  LegPoints p;
  p.hip = hip;
  p.knee = hip + r_hip * Vector3d(0.0, 0.0, -g.thigh_length);
  p.ankle = p.knee + r_knee * Vector3d(0.0, 0.0, -g.shank_length);
  p.toe = p.ankle + r_foot * Vector3d(g.toe_length, 0.0, -g.ankle_height);
  p.heel = p.ankle + r_foot * Vector3d(-g.heel_length, 0.0, -g.ankle_height);
  return p;
}

double foot_reach(const LegGeometry& g) {
  return g.thigh_length + g.shank_length + std::hypot(g.toe_length, g.ankle_height);
}

LegJoints standing_joints(const LegGeometry& g, double hip_height) {
  // Equal thigh and shank angles beta from vertical: hip pitch -beta (thigh forward), knee
  // 2 beta, ankle -beta keeps the sole flat. Solves (l_t + l_s) cos(beta) = h - ankle height.
  const double reach = g.thigh_length + g.shank_length;
  const double c = std::clamp((hip_height - g.ankle_height) / reach, -1.0, 1.0);
  const double beta = std::acos(c);
  LegJoints q;
  q.hip_pitch = -beta;
  q.knee = 2.0 * beta;
  q.ankle_pitch = -beta;
  return q;
}

}  // namespace stoft::model
