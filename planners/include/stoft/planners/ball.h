#pragma once
// The ball (paper section II-C): point-mass flight under gravity, rolling on the ground, the
// restitution impact law (eq. contact_vel) and its inverse, and the kick strategy (which foot,
// toe or inside-foot kick).
//
// Frames: a ground frame with z up and the ground at z = 0 (the world frame of DESIGN.md, or
// the robot's heading frame). SI units.

#include <numbers>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "stoft/planners/stoft.h"

namespace stoft::planners {

struct BallParams {
  double radius = 0.1125;          // FIFA size 5 (m)
  double mass = 0.43;              // kg
  double restitution = 0.65;       // alpha of eq. contact_vel (foot-ball, normal direction)
  double rolling_deceleration = 0.25;  // m/s^2 while rolling on grass (NOTES.md: 0.22-0.28)
  double gravity = 9.81;           // m/s^2
  // Sliding friction of the skid after a ground launch (0 = not modelled). A ball struck
  // through its centre leaves without spin and slides, slowing at mu g, until friction has
  // spun it up; ground friction has no moment about the contact point, so it then rolls on at
  // v0 / (1 + I / (m r^2)) (3/5 of v0 for a shell) after a skid of (v0^2 - v_roll^2) /
  // (2 mu g). 0: the ball rolls from the launch (launched with rolling spin), the model's
  // original form, which makes a kicked ball arrive at 3/5 of the speed asked for.
  double skid_friction = 0.0;
  // Shell inertia 2/3 m r^2 (NOTES.md); used by the sim, not by the point-mass prediction.
  double inertia() const { return 2.0 / 3.0 * mass * radius * radius; }
  // False with the field named ("restitution: must be in [0, 1] (got 1.2)"). Accepted:
  // radius, mass, gravity > 0; restitution in [0, 1]; rolling_deceleration >= 0 (0 = rolls
  // forever).
  bool validate(std::string* why) const;
};

// Ball state: centre position and velocity.
struct BallState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
};

// Prediction at time t after `s`: flight while above the ground, then rolling with constant
// deceleration until rest (bounces are not modelled: a ground shot rolls from the start).
// Details: the ball flies while its centre is above z = radius, or at it and rising; on
// landing the vertical velocity is dropped (no bounce) and the horizontal velocity rolls on.
// A centre below z = radius is taken as on the ground. t <= 0 returns `s`.
// With ball.skid_friction > 0 a ball starting on the ground is one just launched without
// spin: it skids first (see BallParams::skid_friction), so predictions from a later state do
// not compose (the state carries no spin). A landing ball rolls on as before.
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
// The goal at `distance` and `angle` (rad, from the heading, positive to the left): its centre
// at distance * (cos angle, sin angle, 0) from the frame's origin, facing the origin.
Goal goal_at(double distance, double angle);

enum class ShotType { ground, lofted };
std::string_view to_string(ShotType type);

// Where to aim in `goal` (a point of the goal mouth on the goal line): ground shot, the goal
// centre at ground level; lofted shot, the centre at half the mouth's height, kept within
// [radius, height - radius] so that the whole ball passes under the bar.
Eigen::Vector3d aim_point(const BallParams& ball, const Goal& goal, ShotType type);

// Suggested arrival_speed for shot_velocity: enough that the ball rolls on into the net
// (0.5 m/s rolls 0.5 m at 0.25 m/s^2) rather than stopping on the line.
inline constexpr double kDefaultArrivalSpeed = 0.5;

// Ball velocity just after impact that sends a ball at `ball` (centre) through `target` (a
// point of the goal mouth, ground level for a ground shot) arriving with speed at least
// `arrival_speed`. Ground shot: horizontal, rolling; lofted: the given launch elevation (rad).
// nullopt when no such velocity exists within `max_speed`.
//
// Ground shot: straight at the target (horizontally), the slowest launch that still arrives
// with arrival_speed: v0 = sqrt(arrival_speed^2 + 2 d D) over the horizontal distance D
// (target z is ignored); with ball.skid_friction > 0, the launch whose skid and roll (as
// predict) arrive with arrival_speed. Lofted: launched at `elevation` in (0, pi/2) towards the target, the
// one ballistic speed whose flight passes through the target point (its z is the ball
// centre's height there); the concave flight from the ground to a target at z >= radius never
// touches the ground before it. Refused (nullopt) also when the speed the lofted ball has at
// the target is below arrival_speed, and for invalid input.
std::optional<Eigen::Vector3d> shot_velocity(const BallParams& ball, const Eigen::Vector3d& ball_centre,
                                             const Eigen::Vector3d& target, ShotType type,
                                             double arrival_speed, double max_speed,
                                             double elevation = 0.0);
// The same, with the reason of a refusal in *why (field named for invalid input).
std::optional<Eigen::Vector3d> shot_velocity(const BallParams& ball, const Eigen::Vector3d& ball_centre,
                                             const Eigen::Vector3d& target, ShotType type,
                                             double arrival_speed, double max_speed,
                                             double elevation, std::string* why);

// Eq. (contact_vel): the foot velocity at impact v_des = (alpha v_in + v_out) / (1 + alpha).
Eigen::Vector3d foot_velocity_for(const BallParams& ball, const Eigen::Vector3d& v_in,
                                  const Eigen::Vector3d& v_out);
// The forward law: ball velocity after a foot at v_foot hits a ball at v_in (normal impact of
// a much heavier foot): v_out = (1 + alpha) v_foot - alpha v_in.
// The velocity relative to the foot reverses, scaled by alpha:
// v_out - v_foot = -alpha (v_in - v_foot).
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
  // False when the angle cannot be served (not finite, behind the robot: |angle| > 90 deg) or
  // the params are invalid; foot and style then hold the choice for the nearest served angle
  // (or the defaults) and the reason says why.
  bool ok = true;
};

// What to do between left_foot_below and -toe_half_angle (-60..-30 deg), a band the paper
// leaves open (it reports the right foot's kicks to the left and the left foot below -60).
enum class OutwardKick {
  // The right toe turned out: the target is on the kicking leg's own side, the inside of the
  // right foot faces the wrong way, and the follow-through moves away from the standing leg.
  right_toe,
  // The left foot's inside, as below -60 deg: the mirror of the right foot's side kick.
  left_inside,
};
std::string_view to_string(OutwardKick kick);

// Angle thresholds of the strategy (rad). The paper: toe kick near the front, inside-foot kick
// to the side, the left foot from -90 to -60 degrees (for a right-footed robot).
//
// Angle convention: the shot direction measured from the robot's heading, positive to the
// left (counter-clockwise seen from above), in [-pi/2, pi/2]. For the right-footed robot:
//   |angle| <= toe_half_angle                 right toe kick
//   angle >  toe_half_angle                   right inside kick (its inside faces left)
//   left_foot_below <= angle < -toe_half_angle  outward_kick (default: right toe turned out)
//   angle <  left_foot_below                  left inside kick (its inside faces right)
struct StrategyParams {
  double toe_half_angle = std::numbers::pi / 6.0;    // |angle| <= 30 deg: toe kick
  double left_foot_below = -std::numbers::pi / 3.0;  // angle < -60 deg: left foot
  OutwardKick outward_kick = OutwardKick::right_toe;
  // False naming the field: toe_half_angle in (0, pi/2]; left_foot_below in
  // [-pi/2, -toe_half_angle].
  bool validate(std::string* why) const;
};
KickChoice choose_kick(const StrategyParams& params, double shot_angle);

// The STOFT kick spec for a shot: `base` with its kick point B and kick velocity replaced. B
// (the planned point, the centre of the foot sphere of base.foot_radius) sits behind the ball
// along the impact normal at ball.radius + foot_radius from the ball centre, so the foot
// touches the ball when it passes B with velocity v_foot. The normal is the direction of
// v_foot, which is the shot direction for a ball at rest (eq. contact_vel with v_in = 0); the
// overload with v_in uses v_foot - v_in, the direction of the impulse the law implies.
// Toe and inside kicks share this sphere model: for an inside kick the planned point is the
// centre of the sphere fitted to the foot's medial side; the styles differ in the foot's yaw,
// which this position planner does not plan.
// Frame: the kicking leg's hip frame, for the ball and `base` alike (for a left-foot kick, the
// left hip's frame and a spec for the left leg).
//
// Nothing is clamped: moving B or scaling v_foot would send the ball elsewhere without saying
// so. Check the result with SwingSpec::validate, which names the failing field ("kick_pos:
// ... is below the floor" for a lofted shot too steep for the foot sphere, "kick_vel: speed
// ... exceeds limits.v_max"), or use the checked overload. A zero v_foot has no normal: B is
// left at the ball centre and validate refuses the zero kick_vel.
SwingSpec kick_spec_for_shot(const BallParams& ball, const Eigen::Vector3d& ball_in_hip_frame,
                             const Eigen::Vector3d& v_foot, const SwingSpec& base);
SwingSpec kick_spec_for_shot(const BallParams& ball, const Eigen::Vector3d& ball_in_hip_frame,
                             const Eigen::Vector3d& v_foot, const Eigen::Vector3d& v_in,
                             const SwingSpec& base);
// Checked: false (and *spec untouched) when the ball params, the vectors or the resulting
// spec are refused; *why names the field.
bool kick_spec_for_shot(const BallParams& ball, const Eigen::Vector3d& ball_in_hip_frame,
                        const Eigen::Vector3d& v_foot, const Eigen::Vector3d& v_in,
                        const SwingSpec& base, SwingSpec* spec, std::string* why);

}  // namespace stoft::planners
