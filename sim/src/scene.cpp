#include "stoft/sim/scene.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "ball_goal_mjcf.h"
#include "mjcf_text.h"

namespace stoft::sim {
namespace {

using mjcf::fail;
using mjcf::num;
using mjcf::vec;

// Sole box centre relative to the strike sphere centre, in the sole's own frame (x from heel
// to toe, y to the foot's left).
Eigen::Vector3d sole_offset(const SceneSpec& s) {
  const double length = s.leg.toe_length + s.leg.heel_length;
  switch (s.strike) {
    case StrikeSurface::toe:
      // The sphere caps the toe: the sole reaches back from its centre.
      return Eigen::Vector3d(-0.5 * length, 0.0, 0.0);
    case StrikeSurface::inside_right:
    case StrikeSurface::inside_left: {
      // The sphere sits on the inner edge just ahead of the ankle (the instep's arch); the
      // sole lies on the outer side of it, its inner face through the sphere's centre.
      const double side = s.strike == StrikeSurface::inside_right ? -1.0 : 1.0;
      const double along = 0.5 * length - s.leg.heel_length - 0.25 * s.leg.toe_length;
      return Eigen::Vector3d(along, side * 0.5 * s.sole_width, 0.0);
    }
  }
  return Eigen::Vector3d::Zero();
}

}  // namespace

double unilateral_restitution(double z) {
  // Unit natural frequency: x'' = -x - 2 z x', x(0) = 0, x'(0) = 1. The contact lets go when
  // its force x + 2 z x' reaches zero (it cannot pull), at phase theta = omega_d t* in (0, pi];
  // the ball leaves with the velocity it has then.
  const double wd = std::sqrt(1.0 - z * z);
  const double theta = std::numbers::pi - std::atan2(2.0 * z * wd, 1.0 - 2.0 * z * z);
  const double t = theta / wd;
  return std::exp(-z * t) * std::abs(std::cos(theta) - z / wd * std::sin(theta));
}

double contact_damping(double stiffness, double restitution) {
  // unilateral_restitution falls monotonically from 1 (z = 0) towards 0 (z -> 1): bisect.
  double lo = 0.0, hi = 1.0 - 1e-12;
  for (int i = 0; i < 200 && hi - lo > 1e-15; ++i) {
    const double mid = 0.5 * (lo + hi);
    (unilateral_restitution(mid) > restitution ? lo : hi) = mid;
  }
  return 2.0 * 0.5 * (lo + hi) * std::sqrt(stiffness);
}

double rolling_friction(const planners::BallParams& b) {
  const double r = b.radius;
  return b.rolling_deceleration * r * (1.0 + b.inertia() / (b.mass * r * r)) / b.gravity;
}

bool SceneSpec::validate(std::string* why) const {
  std::string ball_why;
  if (!ball.validate(&ball_why)) return fail(why, "ball." + ball_why);
  struct Field {
    const char* name;
    double value;
    bool strictly_positive;
  };
  const Field fields[] = {
      {"contact.stiffness", contact.stiffness, true},
      {"contact.ground_sliding_friction", contact.ground_sliding_friction, false},
      {"contact.ground_torsional_friction", contact.ground_torsional_friction, false},
      {"contact.foot_friction", contact.foot_friction, false},
      {"goal.width", goal.width, true},
      {"goal.height", goal.height, true},
      {"goal.depth", goal.depth, true},
      {"post_radius", post_radius, true},
      {"foot_radius", foot_radius, true},
      {"sole_width", sole_width, true},
      {"sole_thickness", sole_thickness, true},
      {"foot_mass", foot_mass, true},
      {"timestep", timestep, true},
  };
  for (const auto& f : fields) {
    if (!std::isfinite(f.value) || (f.strictly_positive ? f.value <= 0.0 : f.value < 0.0)) {
      return fail(why, std::string(f.name) + (f.strictly_positive ? ": must be finite and > 0"
                                                                  : ": must be finite and >= 0"));
    }
  }
  if (!(contact.post_restitution > 0.0 && contact.post_restitution < 1.0)) {
    return fail(why, "contact.post_restitution: must be in (0, 1)");
  }
  if (!ball_centre.allFinite() || !hip.allFinite() || !foot_start.allFinite() ||
      !goal.centre.allFinite() || !std::isfinite(foot_yaw)) {
    return fail(why, "ball_centre, hip, foot_start, goal.centre, foot_yaw: must be finite");
  }
  if (std::abs(goal.normal.z()) > 1e-9 || std::abs(goal.normal.norm() - 1.0) > 1e-9) {
    return fail(why, "goal.normal: must be a horizontal unit vector");
  }
  if (timestep > 0.002) return fail(why, "timestep: must be <= 0.002 s (the impact needs it)");
  if (image_width < 16 || image_height < 16 || image_width > 8192 || image_height > 8192) {
    return fail(why, "image_width, image_height: must be in [16, 8192]");
  }
  return true;
}

namespace mjcf {

std::string ball_body(const SceneSpec& s, const std::string& look) {
  const double inertia = s.ball.inertia();
  std::ostringstream x;
  x << "    <body name=\"" << kBallBody << "\" pos=\"" << vec(s.ball_centre) << "\">\n"
    << "      <joint name=\"ball\" type=\"free\"/>\n"
    << "      <inertial pos=\"0 0 0\" mass=\"" << num(s.ball.mass) << "\" diaginertia=\""
    << num(inertia) << " " << num(inertia) << " " << num(inertia) << "\"/>\n"
    << "      <geom name=\"" << kBallGeom << "\" type=\"sphere\" size=\"" << num(s.ball.radius)
    << "\" " << look << " contype=\"0\" conaffinity=\"0\"/>\n"
    << "    </body>\n";
  return x.str();
}

std::string goal_body(const SceneSpec& s, bool net) {
  const double goal_yaw = std::atan2(-s.goal.normal.y(), -s.goal.normal.x());
  const double hw = 0.5 * s.goal.width;
  const double pr = s.post_radius;
  const double h = s.goal.height;
  const double depth = s.goal.depth;
  std::ostringstream x;
  x << "    <body name=\"goal\" pos=\"" << vec(s.goal.centre) << "\" euler=\"0 0 "
    << num(goal_yaw) << "\">\n"
    << "      <geom name=\"post_left\" type=\"cylinder\" fromto=\"0 " << num(hw + pr) << " 0 0 "
    << num(hw + pr) << " " << num(h + 2 * pr) << "\" size=\"" << num(pr)
    << "\" rgba=\"1 1 1 1\" contype=\"0\" conaffinity=\"0\"/>\n"
    << "      <geom name=\"post_right\" type=\"cylinder\" fromto=\"0 " << num(-hw - pr)
    << " 0 0 " << num(-hw - pr) << " " << num(h + 2 * pr) << "\" size=\"" << num(pr)
    << "\" rgba=\"1 1 1 1\" contype=\"0\" conaffinity=\"0\"/>\n"
    << "      <geom name=\"bar\" type=\"cylinder\" fromto=\"0 " << num(-hw - 2 * pr) << " "
    << num(h + pr) << " 0 " << num(hw + 2 * pr) << " " << num(h + pr) << "\" size=\""
    << num(pr) << "\" rgba=\"1 1 1 1\" contype=\"0\" conaffinity=\"0\"/>\n";
  if (net) {
    const struct {
      Eigen::Vector3d pos, half;
    } boxes[] = {
        {{depth, 0.0, 0.5 * h}, {0.004, hw, 0.5 * h}},
        {{0.5 * depth, hw, 0.5 * h}, {0.5 * depth, 0.004, 0.5 * h}},
        {{0.5 * depth, -hw, 0.5 * h}, {0.5 * depth, 0.004, 0.5 * h}},
        {{0.5 * depth, 0.0, h}, {0.5 * depth, hw, 0.004}},
    };
    for (const auto& n : boxes) {
      x << "      <geom type=\"box\" pos=\"" << vec(n.pos) << "\" size=\"" << vec(n.half)
        << "\" rgba=\"0.9 0.9 0.9 0.35\" contype=\"0\" conaffinity=\"0\"/>\n";
    }
  }
  x << "    </body>\n";
  return x.str();
}

std::string ball_contacts(const SceneSpec& s, const std::string& ground,
                          const std::vector<std::string>& strikers) {
  const double k = s.contact.stiffness;
  const std::string ball_solref = num(-k) + " " + num(-contact_damping(k, s.ball.restitution));
  const std::string post_solref =
      num(-k) + " " + num(-contact_damping(k, s.contact.post_restitution));
  const double mu = s.contact.ground_sliding_friction;
  const double roll = rolling_friction(s.ball);
  std::ostringstream x;
  x << "    <pair geom1=\"" << kBallGeom << "\" geom2=\"" << ground
    << "\" condim=\"6\" friction=\"" << num(mu) << " " << num(mu) << " "
    << num(s.contact.ground_torsional_friction) << " " << num(roll) << " " << num(roll)
    << "\" solref=\"" << ball_solref << "\"/>\n";
  for (const std::string& striker : strikers) {
    x << "    <pair geom1=\"" << kBallGeom << "\" geom2=\"" << striker << "\" condim=\"3\" friction=\""
      << num(s.contact.foot_friction) << " " << num(s.contact.foot_friction)
      << " 0.005 0.0001 0.0001\" solref=\"" << ball_solref << "\"/>\n";
  }
  for (const char* post : {"post_left", "post_right", "bar"}) {
    x << "    <pair geom1=\"" << kBallGeom << "\" geom2=\"" << post
      << "\" condim=\"3\" friction=\"0.3 0.3 0.005 0.0001 0.0001\" solref=\"" << post_solref
      << "\"/>\n";
  }
  return x.str();
}

}  // namespace mjcf

namespace {

// The compiler, the physics options, the offscreen buffer and the materials (textured for
// rendering, flat colours otherwise).
std::string lab_head(const SceneSpec& s) {
  std::ostringstream x;
  x << "<mujoco model=\"stoft foot-kick\">\n"
    << "  <compiler angle=\"radian\" autolimits=\"true\"/>\n"
    << "  <option timestep=\"" << num(s.timestep) << "\" gravity=\"0 0 " << num(-s.ball.gravity)
    << "\" cone=\"elliptic\"/>\n"
    << "  <visual>\n"
    << "    <global offwidth=\"" << s.image_width << "\" offheight=\"" << s.image_height
    << "\"/>\n"
    << "    <quality shadowsize=\"2048\"/>\n"
    << "  </visual>\n";
  if (s.textured) {
    x << "  <asset>\n"
      << "    <texture name=\"sky\" type=\"skybox\" builtin=\"gradient\" rgb1=\"0.55 0.7 0.9\" "
         "rgb2=\"0.1 0.15 0.25\" width=\"256\" height=\"256\"/>\n"
      << "    <texture name=\"grass\" type=\"2d\" builtin=\"checker\" rgb1=\"0.2 0.45 0.2\" "
         "rgb2=\"0.17 0.4 0.17\" width=\"256\" height=\"256\"/>\n"
      << "    <material name=\"grass\" texture=\"grass\" texrepeat=\"8 8\"/>\n"
      << "    <texture name=\"ball\" type=\"cube\" builtin=\"checker\" rgb1=\"0.95 0.95 0.95\" "
         "rgb2=\"0.1 0.1 0.1\" width=\"64\" height=\"64\"/>\n"
      << "    <material name=\"ball\" texture=\"ball\"/>\n"
      << "  </asset>\n";
  } else {
    x << "  <asset>\n"
      << "    <material name=\"grass\" rgba=\"0.2 0.45 0.2 1\"/>\n"
      << "    <material name=\"ball\" rgba=\"0.95 0.95 0.95 1\"/>\n"
      << "  </asset>\n";
  }
  return x.str();
}

// The floating foot: three slide joints at the hip, the strike sphere and the sole box.
std::string foot_body(const SceneSpec& s) {
  const double c = std::cos(s.foot_yaw), sn = std::sin(s.foot_yaw);
  const Eigen::Vector3d local = sole_offset(s);
  const Eigen::Vector3d sole_pos(c * local.x() - sn * local.y(), sn * local.x() + c * local.y(),
                                 local.z());
  const Eigen::Vector3d sole_half(0.5 * (s.leg.toe_length + s.leg.heel_length),
                                  0.5 * s.sole_width, 0.5 * s.sole_thickness);
  std::ostringstream x;
  x << "    <body name=\"" << kFootBody << "\" pos=\"" << vec(s.hip) << "\">\n"
    << "      <joint name=\"" << kFootJoints[0] << "\" type=\"slide\" axis=\"1 0 0\"/>\n"
    << "      <joint name=\"" << kFootJoints[1] << "\" type=\"slide\" axis=\"0 1 0\"/>\n"
    << "      <joint name=\"" << kFootJoints[2] << "\" type=\"slide\" axis=\"0 0 1\"/>\n"
    << "      <inertial pos=\"0 0 0\" mass=\"" << num(s.foot_mass) << "\" diaginertia=\"1 1 1\"/>\n"
    << "      <geom name=\"" << kToeGeom << "\" type=\"sphere\" size=\"" << num(s.foot_radius)
    << "\" rgba=\"0.85 0.3 0.2 1\" contype=\"0\" conaffinity=\"0\"/>\n"
    << "      <geom name=\"" << kSoleGeom << "\" type=\"box\" pos=\"" << vec(sole_pos)
    << "\" euler=\"0 0 " << num(s.foot_yaw) << "\" size=\"" << vec(sole_half)
    << "\" rgba=\"0.2 0.2 0.25 1\" contype=\"0\" conaffinity=\"0\"/>\n"
    << "    </body>\n";
  return x.str();
}

}  // namespace

std::string foot_kick_mjcf(const SceneSpec& s) {
  std::ostringstream x;
  x << lab_head(s)
    << "  <worldbody>\n"
    << "    <light directional=\"true\" pos=\"0 0 5\" dir=\"0.3 0.2 -1\" castshadow=\"true\"/>\n"
    // Every geom has contype = conaffinity = 0: the contacts are exactly the <pair>s below.
    << "    <geom name=\"" << kGroundGeom << "\" type=\"plane\" size=\"12 12 0.1\" "
       "material=\"grass\" contype=\"0\" conaffinity=\"0\"/>\n"
    << mjcf::ball_body(s, "material=\"ball\"") << mjcf::goal_body(s, true) << foot_body(s)
    << "  </worldbody>\n"
    << "  <contact>\n"
    << mjcf::ball_contacts(s, kGroundGeom, {kToeGeom, kSoleGeom})
    << "  </contact>\n"
    << "</mujoco>\n";
  return x.str();
}

}  // namespace stoft::sim
