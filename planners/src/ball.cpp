#include "stoft/planners/ball.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <sstream>

#include "field_checks.h"
#include "rolling.h"
#include "stoft/model/fail.h"

namespace stoft::planners {
namespace {

constexpr double kPi = std::numbers::pi;
// Angles a user typed in degrees and converted come back within rounding of pi/2.
constexpr double kAngleSlack = 1e-12;

// shot_velocity's refusals: the reason for the caller, no velocity.
std::nullopt_t refuse(std::string* why, const std::string& message) {
  fail(why, message);
  return std::nullopt;
}

std::string number(double x, int decimals = 3) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(decimals) << x;
  return s.str();
}

std::string degrees(double rad) { return number(rad * 180.0 / kPi, 1) + " deg"; }

// The horizontal unit vector from `from` to `to`, and the horizontal distance.
double horizontal_direction(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                            Eigen::Vector3d* direction) {
  Eigen::Vector3d d = to - from;
  d.z() = 0.0;
  const double length = d.norm();
  *direction = length > 0.0 ? Eigen::Vector3d(d / length) : Eigen::Vector3d::Zero();
  return length;
}

// The skid of a ball launched along the ground without spin at `speed` (BallParams::
// skid_friction): how long, how far, and the speed it rolls on at.
struct Skid {
  double duration = 0.0;
  double distance = 0.0;
  double rolling_speed = 0.0;
};

// The rolling speed's share of the launch speed: v0 / (1 + I / (m r^2)).
double rolling_share(const BallParams& ball) {
  return 1.0 / (1.0 + ball.inertia() / (ball.mass * ball.radius * ball.radius));
}

Skid skid(const BallParams& ball, double speed) {
  Skid s;
  s.rolling_speed = speed;
  if (!(ball.skid_friction > 0.0)) return s;
  const double sliding = ball.skid_friction * ball.gravity;
  s.rolling_speed = rolling_share(ball) * speed;
  s.duration = (speed - s.rolling_speed) / sliding;
  s.distance = 0.5 * (speed + s.rolling_speed) * s.duration;
  return s;
}

}  // namespace

bool BallParams::validate(std::string* why) const {
  return detail::check_signs({{"radius", radius, false},
                              {"mass", mass, false},
                              {"rolling_deceleration", rolling_deceleration, true},
                              {"gravity", gravity, false},
                              {"skid_friction", skid_friction, true}},
                             why) &&
         detail::check_range("restitution", restitution, 0.0, 1.0, why);
}

BallState predict(const BallParams& ball, const BallState& s, double t) {
  if (!(t > 0.0)) return s;
  const double r = ball.radius;
  const double g = ball.gravity;
  BallState out = s;
  double rolling_time = t;
  const double height = std::max(s.p.z() - r, 0.0);
  if (height > 0.0 || s.v.z() > 0.0) {
    // z(tau) = r + height + vz tau - g tau^2 / 2 reaches r at the positive root.
    const double vz = s.v.z();
    const double landing = (vz + std::sqrt(vz * vz + 2.0 * g * height)) / g;
    if (t < landing) {
      out.p = s.p + s.v * t;
      out.p.z() = r + height + vz * t - 0.5 * g * t * t;
      out.v.z() = vz - g * t;
      return out;
    }
    out.p = s.p + s.v * landing;
    rolling_time = t - landing;
  }
  // On the ground: the centre at z = radius, the vertical velocity gone (no bounce).
  out.p.z() = r;
  out.v.z() = 0.0;
  const Eigen::Vector3d start = out.p;
  const Eigen::Vector3d horizontal(out.v.x(), out.v.y(), 0.0);
  const double speed = horizontal.norm();
  if (speed == 0.0) return out;
  const Eigen::Vector3d direction = horizontal / speed;
  const double d = ball.rolling_deceleration;
  if (rolling_time == t && ball.skid_friction > 0.0) {  // launched on the ground: skids first
    const Skid k = skid(ball, speed);
    if (rolling_time < k.duration) {
      const double sliding = ball.skid_friction * ball.gravity;
      out.p = start + direction * (speed * rolling_time - 0.5 * sliding * rolling_time * rolling_time);
      out.v = direction * (speed - sliding * rolling_time);
      return out;
    }
    const double rolled = rolling_time - k.duration;
    out.p = start + direction * (k.distance + detail::rolled_distance(k.rolling_speed, d, rolled));
    out.v = direction * detail::rolling_speed(k.rolling_speed, d, rolled);
    return out;
  }
  out.p = start + direction * detail::rolled_distance(speed, d, rolling_time);
  out.v = direction * detail::rolling_speed(speed, d, rolling_time);
  return out;
}

Goal goal_at(double distance, double angle) {
  Goal goal;
  const Eigen::Vector3d heading(std::cos(angle), std::sin(angle), 0.0);
  goal.centre = distance * heading;
  goal.normal = -heading;
  return goal;
}

std::string_view to_string(ShotType type) { return type == ShotType::ground ? "ground" : "lofted"; }

Eigen::Vector3d aim_point(const BallParams& ball, const Goal& goal, ShotType type) {
  Eigen::Vector3d p = goal.centre;
  if (type == ShotType::lofted) {
    // When the mouth is lower than the ball (height < 2 r) nothing fits; r keeps it on the ground.
    p.z() += std::max(ball.radius, std::min(0.5 * goal.height, goal.height - ball.radius));
  }
  return p;
}

std::optional<Eigen::Vector3d> shot_velocity(const BallParams& ball,
                                             const Eigen::Vector3d& ball_centre,
                                             const Eigen::Vector3d& target, ShotType type,
                                             double arrival_speed, double max_speed,
                                             double elevation) {
  return shot_velocity(ball, ball_centre, target, type, arrival_speed, max_speed, elevation,
                       nullptr);
}

std::optional<Eigen::Vector3d> shot_velocity(const BallParams& ball,
                                             const Eigen::Vector3d& ball_centre,
                                             const Eigen::Vector3d& target, ShotType type,
                                             double arrival_speed, double max_speed,
                                             double elevation, std::string* why) {
  std::string ball_why;
  if (!ball.validate(&ball_why)) return refuse(why, "ball." + ball_why);
  if (!ball_centre.allFinite()) return refuse(why, "ball_centre: must be finite");
  if (!target.allFinite()) return refuse(why, "target: must be finite");
  if (!std::isfinite(arrival_speed) || arrival_speed < 0.0) {
    return refuse(why, "arrival_speed: must be finite and >= 0");
  }
  if (!std::isfinite(max_speed) || max_speed <= 0.0) {
    return refuse(why, "max_speed: must be finite and > 0");
  }
  Eigen::Vector3d u;
  const double distance = horizontal_direction(ball_centre, target, &u);
  if (distance <= 0.0) {
    return refuse(why, "target: directly above or at the ball (no shot direction)");
  }
  auto too_fast = [&](double speed) {
    return refuse(why, "the shot needs a launch speed of " + number(speed) +
                           " m/s, above max_speed " + number(max_speed) + " m/s (target " +
                           number(distance) + " m away)");
  };

  if (type == ShotType::ground) {
    // Rolling kinematics v_arrival^2 = v0^2 - 2 d D solved for v0.
    const double a = ball.rolling_deceleration;
    const double va2 = arrival_speed * arrival_speed;
    double launch = std::sqrt(va2 + 2.0 * a * distance);
    if (ball.skid_friction > 0.0) {
      // Skid, then roll: va^2 = k^2 v0^2 - 2 a (D - s), s = (1 - k^2) v0^2 / (2 mu g), so
      // v0^2 (k^2 + a (1 - k^2) / (mu g)) = va^2 + 2 a D; still skidding at the target when
      // that skid is longer than D: va^2 = v0^2 - 2 mu g D.
      const double k = rolling_share(ball);
      const double sliding = ball.skid_friction * ball.gravity;
      launch = std::sqrt((va2 + 2.0 * a * distance) / (k * k + a * (1.0 - k * k) / sliding));
      if (skid(ball, launch).distance > distance) launch = std::sqrt(va2 + 2.0 * sliding * distance);
    }
    if (launch > max_speed) return too_fast(launch);
    return Eigen::Vector3d(launch * u);
  }

  if (!std::isfinite(elevation) || elevation <= 0.0 || elevation >= 0.5 * kPi) {
    return refuse(why, "elevation: must be in (0, pi/2) rad for a lofted shot (got " +
                           number(elevation, 6) + ")");
  }
  if (target.z() < ball.radius) {
    return refuse(why, "target: z " + number(target.z()) + " is below the ball radius " +
                           number(ball.radius) + " (the centre cannot pass there)");
  }
  const double start_z = std::max(ball_centre.z(), ball.radius);
  const double rise = target.z() - start_z;
  // z(x) = x tan(e) - g x^2 / (2 v^2 cos^2 e) passing (D, rise).
  const double slack = distance * std::tan(elevation) - rise;
  if (slack <= 0.0) {
    return refuse(why, "elevation: " + degrees(elevation) + " is too flat to rise " + number(rise) +
                           " m over " + number(distance) + " m");
  }
  const double c = std::cos(elevation);
  const double launch = std::sqrt(ball.gravity * distance * distance / (2.0 * c * c * slack));
  if (launch > max_speed) return too_fast(launch);
  const double arrival = std::sqrt(std::max(launch * launch - 2.0 * ball.gravity * rise, 0.0));
  if (arrival < arrival_speed) {
    return refuse(why, "the lofted ball reaches the target at " + number(arrival) +
                           " m/s, below arrival_speed " + number(arrival_speed) +
                           " m/s (a lower elevation arrives faster)");
  }
  return Eigen::Vector3d(launch * c * u.x(), launch * c * u.y(), launch * std::sin(elevation));
}

Eigen::Vector3d foot_velocity_for(const BallParams& ball, const Eigen::Vector3d& v_in,
                                  const Eigen::Vector3d& v_out) {
  const double alpha = ball.restitution;
  return (alpha * v_in + v_out) / (1.0 + alpha);
}

Eigen::Vector3d ball_velocity_after(const BallParams& ball, const Eigen::Vector3d& v_in,
                                    const Eigen::Vector3d& v_foot) {
  const double alpha = ball.restitution;
  return (1.0 + alpha) * v_foot - alpha * v_in;
}

std::string_view to_string(Foot foot) { return foot == Foot::right ? "right" : "left"; }

std::string_view to_string(KickStyle style) { return style == KickStyle::toe ? "toe" : "inside"; }

std::string_view to_string(OutwardKick kick) {
  return kick == OutwardKick::right_toe ? "right_toe" : "left_inside";
}

bool StrategyParams::validate(std::string* why) const {
  if (!std::isfinite(toe_half_angle) || toe_half_angle <= 0.0 ||
      toe_half_angle > 0.5 * kPi + kAngleSlack) {
    return fail(why,
                "toe_half_angle: must be in (0, pi/2] rad (got " + number(toe_half_angle, 6) + ")");
  }
  if (!std::isfinite(left_foot_below) || left_foot_below < -0.5 * kPi - kAngleSlack ||
      left_foot_below > -toe_half_angle) {
    return fail(why, "left_foot_below: must be in [-pi/2, -toe_half_angle] rad (got " +
                         number(left_foot_below, 6) + ")");
  }
  return true;
}

KickChoice choose_kick(const StrategyParams& params, double shot_angle) {
  KickChoice choice;
  std::string why;
  if (!params.validate(&why)) {
    choice.ok = false;
    choice.reason = "invalid strategy params: " + why;
    return choice;
  }
  if (!std::isfinite(shot_angle)) {
    choice.ok = false;
    choice.reason = "shot_angle: must be finite";
    return choice;
  }
  std::string prefix;
  double angle = shot_angle;
  if (std::abs(angle) > 0.5 * kPi + kAngleSlack) {
    choice.ok = false;
    angle = std::copysign(0.5 * kPi, angle);
    prefix = "shot_angle: " + degrees(shot_angle) +
             " is behind the robot (|angle| > 90 deg): turn towards the target first; as for " +
             degrees(angle) + ": ";
  }
  const std::string toe = degrees(params.toe_half_angle);
  const std::string left = degrees(params.left_foot_below);
  const std::string at = "the target is " + degrees(angle) + " from the heading";
  const std::string left_mirror =
      "the inside of the left foot faces right, the mirror of the right foot's side kick";

  if (std::abs(angle) <= params.toe_half_angle) {
    choice.foot = Foot::right;
    choice.style = KickStyle::toe;
    choice.reason = "right toe kick: " + at + ", within +-" + toe +
                    "; the toe strikes along the swing, so the planned foot velocity at impact "
                    "sets the ball's direction and speed directly (the paper's precise front kick)";
  } else if (angle > params.toe_half_angle) {
    choice.foot = Foot::right;
    choice.style = KickStyle::inside;
    choice.reason = "right inside kick: " + at + ", left of " + toe +
                    "; the inside of the right foot faces left, so a sideways swing of the leg "
                    "in front of the standing leg sends the ball there with little foot yaw (the "
                    "paper's side kick)";
  } else if (angle >= params.left_foot_below && params.outward_kick == OutwardKick::right_toe) {
    choice.foot = Foot::right;
    choice.style = KickStyle::toe;
    choice.reason = "right toe kick turned out: " + at + ", between " + left + " and -" + toe +
                    ", on the kicking leg's own side; the inside of the right foot faces away "
                    "from it and the left foot would sweep across in front of the standing right "
                    "leg, while hip yaw turns the right toe to the target and its "
                    "follow-through moves away from the standing leg";
  } else if (angle >= params.left_foot_below) {
    choice.foot = Foot::left;
    choice.style = KickStyle::inside;
    choice.reason = "left inside kick: " + at + ", between " + left + " and -" + toe +
                    " (outward_kick = left_inside); " + left_mirror;
  } else {
    choice.foot = Foot::left;
    choice.style = KickStyle::inside;
    choice.reason = "left inside kick: " + at + ", right of " + left +
                    ", further out than the right toe turns (hip yaw); " + left_mirror +
                    " (the paper uses the left foot from -90 to -60 deg)";
  }
  choice.reason = prefix + choice.reason;
  return choice;
}

SwingSpec kick_spec_for_shot(const BallParams& ball, const Eigen::Vector3d& ball_in_hip_frame,
                             const Eigen::Vector3d& v_foot, const SwingSpec& base) {
  return kick_spec_for_shot(ball, ball_in_hip_frame, v_foot, Eigen::Vector3d::Zero(), base);
}

SwingSpec kick_spec_for_shot(const BallParams& ball, const Eigen::Vector3d& ball_in_hip_frame,
                             const Eigen::Vector3d& v_foot, const Eigen::Vector3d& v_in,
                             const SwingSpec& base) {
  SwingSpec spec = base;
  spec.mode = SwingMode::kick;
  spec.via_velocity = v_foot;
  spec.via = ball_in_hip_frame;
  const Eigen::Vector3d impulse = v_foot - v_in;
  const double length = impulse.norm();
  if (length > 0.0) spec.via -= impulse / length * (ball.radius + base.foot_radius);
  return spec;
}

bool kick_spec_for_shot(const BallParams& ball, const Eigen::Vector3d& ball_in_hip_frame,
                        const Eigen::Vector3d& v_foot, const Eigen::Vector3d& v_in,
                        const SwingSpec& base, SwingSpec* spec, std::string* why) {
  std::string reason;
  if (!ball.validate(&reason)) return fail(why, "ball." + reason);
  if (!ball_in_hip_frame.allFinite()) return fail(why, "ball_in_hip_frame: must be finite");
  if (!v_foot.allFinite()) return fail(why, "v_foot: must be finite");
  if (!v_in.allFinite()) return fail(why, "v_in: must be finite");
  if ((v_foot - v_in).norm() == 0.0) {
    return fail(why, "v_foot: equals the ball's v_in, so the foot never strikes the ball");
  }
  SwingSpec result = kick_spec_for_shot(ball, ball_in_hip_frame, v_foot, v_in, base);
  if (!result.validate(&reason)) return fail(why, reason);
  *spec = std::move(result);
  return true;
}

}  // namespace stoft::planners
