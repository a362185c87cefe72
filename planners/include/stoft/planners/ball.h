#pragma once
// The ball (paper section II-C): point-mass flight under gravity, rolling on the ground, the
// restitution impact law (eq. contact_vel) and its inverse, and the kick strategy (which foot,
// toe or inside-foot kick).
//
// Frames: a ground frame with z up and the ground at z = 0 (the world frame of DESIGN.md, or
// the robot's heading frame). SI units.

#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>

namespace stoft::planners {

struct BallParams {
  double radius = 0.1125;          // FIFA size 5 (m)
  double mass = 0.43;              // kg
  double restitution = 0.65;       // alpha of eq. contact_vel (foot-ball, normal direction)
  double rolling_deceleration = 0.25;  // m/s^2 while rolling on grass (NOTES.md: 0.22-0.28)
  double gravity = 9.81;           // m/s^2
  // Shell inertia 2/3 m r^2 (NOTES.md); used by the sim, not by the point-mass prediction.
  double inertia() const { return 2.0 / 3.0 * mass * radius * radius; }
  bool validate(std::string* why) const;
};

// Ball state: centre position and velocity.
struct BallState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
};

// Prediction at time t after `s`: flight while above the ground, then rolling with constant
// deceleration until rest (bounces are not modelled: a ground shot rolls from the start).
BallState predict(const BallParams& ball, const BallState& s, double t);

// The goal mouth: a vertical rectangle on the goal line, centred at `centre` (ground level),
// `width` wide and `height` high, facing `normal` (horizontal unit vector pointing from the goal
// towards the field).
struct Goal {
  Eigen::Vector3d centre = Eigen::Vector3d(3.0, 0.0, 0.0);
  Eigen::Vector3d normal = Eigen::Vector3d(-1.0, 0.0, 0.0);
  double width = 0.9;
  double height = 0.6;
  double depth = 0.6;
};
// The goal at `distance` and `angle` (rad, from the heading, positive to the left).
Goal goal_at(double distance, double angle);

enum class ShotType { ground, lofted };

// Ball velocity just after impact that sends a ball at `ball` (centre) through `target` (a
// point of the goal mouth, ground level for a ground shot) arriving with speed at least
// `arrival_speed`. Ground shot: horizontal, rolling; lofted: the given launch elevation (rad).
// nullopt when no such velocity exists within `max_speed`.
std::optional<Eigen::Vector3d> shot_velocity(const BallParams& ball, const Eigen::Vector3d& ball_centre,
                                             const Eigen::Vector3d& target, ShotType type,
                                             double arrival_speed, double max_speed,
                                             double elevation = 0.0);

// Eq. (contact_vel): the foot velocity at impact v_des = (alpha v_in + v_out) / (1 + alpha).
Eigen::Vector3d foot_velocity_for(const BallParams& ball, const Eigen::Vector3d& v_in,
                                  const Eigen::Vector3d& v_out);
// The forward law: ball velocity after a foot at v_foot hits a ball at v_in (normal impact of
// a much heavier foot): v_out = (1 + alpha) v_foot - alpha v_in.
Eigen::Vector3d ball_velocity_after(const BallParams& ball, const Eigen::Vector3d& v_in,
                                    const Eigen::Vector3d& v_foot);

enum class Foot { right, left };
enum class KickStyle { toe, inside };
std::string_view to_string(Foot foot);
std::string_view to_string(KickStyle style);

struct KickChoice {
  Foot foot = Foot::right;
  KickStyle style = KickStyle::toe;
  std::string reason;  // why this foot and style
};

// Angle thresholds of the strategy (rad). The paper: toe kick near the front, inside-foot kick
// to the side, the left foot from -90 to -60 degrees (for a right-footed robot).
struct StrategyParams {
  double toe_half_angle = 0.5236;         // |angle| <= 30 deg: toe kick
  double left_foot_below = -1.0472;       // angle < -60 deg: left foot
  bool validate(std::string* why) const;
};
KickChoice choose_kick(const StrategyParams& params, double shot_angle);

}  // namespace stoft::planners
