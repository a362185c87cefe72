#pragma once
// The floating-foot kick lab's MuJoCo world, generated as MJCF in code: the ground, a ball
// (free joint, shell inertia, restitution and rolling resistance from planners::BallParams),
// a goal, and the kicking foot as a prescribed-motion body (three slide joints in the fixed
// hip frame, driven along the planned trajectory by the episode).
//
// World frame (DESIGN.md): x forward along the robot's initial heading, y left, z up, the
// ground at z = 0. Everything but the foot is static except the ball.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "stoft/model/leg.h"
#include "stoft/planners/ball.h"

namespace stoft::sim {

// Which part of the foot meets the ball, which sets how the sole lies about the strike sphere.
enum class StrikeSurface {
  toe,           // the sphere at the toe tip, the sole behind it along the kick direction
  inside_right,  // the right foot's inside (its left edge), sole across the kick direction
  inside_left,   // the left foot's inside (its right edge)
};

// MuJoCo contact model of the ball, from the physical parameters.
struct ContactParams {
  // Contact stiffness (1/s^2, MuJoCo's direct "negative solref" form): an impact lasts
  // about pi / sqrt(k), 18 ms here. The damping follows from the restitution
  // (contact_damping). Measured with drop tests from 0.3 and 1 m at 2 kHz: configured 0.55,
  // 0.65, 0.75 bounce at 0.541-0.547, 0.645-0.650, 0.747-0.751. At 1 kHz a stiffer 1e5
  // contact enters deeper per step and bounces higher.
  double stiffness = 3e4;
  double ground_sliding_friction = 0.8;  // ball on grass
  double ground_torsional_friction = 0.005;
  double foot_friction = 0.5;            // shoe on ball
  double post_restitution = 0.5;         // ball off a goal post or the bar
};

// A camera fixed in the world (MuJoCo <camera>): the pose of its body frame (model/camera.h:
// x along the optical axis, y left, z up in the image) and its vertical field of view.
struct SceneCamera {
  std::string name;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  double fovy_deg = 45.0;
};

// Lighting of a rendered scene (the frame sets vary it).
struct SceneLighting {
  double sun_diffuse = 0.7;  // the directional light
  Eigen::Vector3d sun_direction = Eigen::Vector3d(0.3, 0.2, -1.0);
  double headlight_ambient = 0.1;  // MuJoCo's headlight (lights what a camera sees)
  double headlight_diffuse = 0.4;
};

struct SceneSpec {
  planners::BallParams ball;      // restitution, rolling deceleration, size and mass
  ContactParams contact;
  Eigen::Vector3d ball_centre = Eigen::Vector3d(0.3, -0.1, 0.1125);  // initial, world (m)
  planners::Goal goal;            // world frame
  double post_radius = 0.03;      // goal posts and bar (m)

  // The kicking foot: the planner's foot sphere (radius eps_r) about the planned point, plus
  // the sole of model::LegGeometry.
  model::LegGeometry leg;
  double foot_radius = 0.05;                        // eps_r of the planner (m)
  Eigen::Vector3d hip = Eigen::Vector3d(0.0, -0.1, 0.74);  // kicking hip centre, world (m)
  Eigen::Vector3d foot_start = Eigen::Vector3d::Zero();    // planned point at t = 0, hip frame
  StrikeSurface strike = StrikeSurface::toe;
  double foot_yaw = 0.0;  // heading of the sole (rad, world): toe-to-heel axis reversed
  double sole_width = 0.09;
  double sole_thickness = 0.03;
  double foot_mass = 1000.0;  // prescribed motion: large, so a step's contact impulse cannot
                              // slow it between two resets (the impact law's heavy foot)

  double timestep = 0.0005;  // s (2 kHz; see ContactParams::stiffness)
  // Textures (sky, grass, the ball's panels) for rendering. Compiling them takes most of the
  // model's ~70 ms compile time, so sweeps leave them out.
  bool textured = false;
  int image_width = 640;    // offscreen buffer for rendering
  int image_height = 480;
  std::vector<SceneCamera> cameras;  // rendered views (the head camera)
  SceneLighting lighting;
  // Extra bodies appended to the worldbody (MJCF text; occluders of the frame sets).
  std::string extra_worldbody;

  bool validate(std::string* why) const;
};

// MuJoCo names of the scene's objects.
inline constexpr const char* kBallBody = "ball";
inline constexpr const char* kBallGeom = "ball";
inline constexpr const char* kGroundGeom = "ground";
inline constexpr const char* kFootBody = "foot";
inline constexpr const char* kToeGeom = "foot_sphere";
inline constexpr const char* kSoleGeom = "foot_sole";
inline constexpr const char* kFootJoints[3] = {"foot_x", "foot_y", "foot_z"};

// Damping (1/s) of the direct-form contact that bounces with coefficient `restitution` at
// stiffness k. A contact cannot pull, so it lets go when k x + b x' reaches zero, before the
// penetration x returns to zero; the linear oscillator's e = exp(-pi z / sqrt(1 - z^2)) would
// then overestimate the bounce (measured: 0.59 for a configured 0.55). This inverts the
// unilateral spring-damper's restitution instead, z = b / (2 sqrt(k)).
double contact_damping(double stiffness, double restitution);
// Restitution of the unilateral spring-damper of damping ratio z in [0, 1).
double unilateral_restitution(double z);
// MuJoCo rolling friction (m) that decelerates a rolling shell of `ball` by
// ball.rolling_deceleration: torque mu_r m g resists, inertia m + I / r^2 in rolling.
double rolling_friction(const planners::BallParams& ball);

// The MJCF document of the scene. Call SceneSpec::validate first.
std::string foot_kick_mjcf(const SceneSpec& spec);

}  // namespace stoft::sim
