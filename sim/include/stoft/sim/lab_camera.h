#pragma once
// The head camera in the floating-foot lab: the lab has no body, so the camera sits where the
// robot's head would be, from the URDF's mount (model/camera.h) on a trunk standing beside
// the kicking hip (the other hip's side, the hips' spacing from the URDF), upright and facing
// +x, with the head panned towards the ball and the goal. Rendering it and running perception
// on the frame gives the ball and the goal the kick is planned from under
// Perception::camera.

#include <cstdint>
#include <string>

#include <Eigen/Geometry>

#include "stoft/model/camera.h"
#include "stoft/perception/ball_detector.h"
#include "stoft/perception/camera.h"
#include "stoft/perception/goal_detector.h"
#include "stoft/perception/image.h"
#include "stoft/planners/ball.h"
#include "stoft/sim/foot_kick.h"
#include "stoft/sim/perception_config.h"

namespace stoft::sim {

// The head's extra tilt down (rad) while it looks at a ball at its feet: the mount's 45 deg
// plus this puts a ball 0.2 m ahead of the camera and the posts' feet 3 m away in one view.
inline constexpr double kLabHeadTilt = 12.0 * 3.14159265358979323846 / 180.0;

// The head's tilt (rad, negative up) while it looks at the goal: the posts' feet near the
// image's middle rows for goals 2-5 m away.
inline constexpr double kLabGoalTilt = -12.0 * 3.14159265358979323846 / 180.0;

// The trunk frame of the lab's robot (world).
Eigen::Isometry3d lab_trunk_pose(const FootKickSetup& setup);
// The head pan (rad, about the trunk's z) that centres the ball and the goal the planner
// expects (the nominal ones) in the view.
double lab_head_pan(const FootKickSetup& setup, const model::CameraConfig& camera);
// World pose of the camera's body frame with the head panned by `pan`; nothing with *why
// when the URDF lacks the camera's link.
std::optional<Eigen::Isometry3d> lab_camera_pose(const FootKickSetup& setup,
                                                 const model::CameraConfig& camera, double pan,
                                                 std::string* why);
// The same with the head tilted by `tilt` (rad, positive down) instead of kLabHeadTilt.
std::optional<Eigen::Isometry3d> lab_camera_pose(const FootKickSetup& setup,
                                                 const model::CameraConfig& camera, double pan,
                                                 double tilt, std::string* why);
// setup.scene with the camera added (name camera.name), textured for rendering.
SceneSpec lab_scene_with_camera(const FootKickSetup& setup, const model::CameraConfig& camera,
                                const Eigen::Isometry3d& pose);

// One look of the lab's camera and what perception made of it: the image and camera of the
// look down at the ball, and the goal from a second look along the commanded direction.
struct LabView {
  perception::PinholeCamera camera;
  perception::RgbImage image;
  perception::BallDetection ball;
  perception::GoalDetection goal;
  perception::PinholeCamera goal_camera;  // the second look's
  perception::RgbImage goal_image;
};
// Renders setup's scene at rest (the ball where the episode starts it) and detects the ball
// and the goal. `seed` draws the image noise.
bool look_in_lab(const FootKickSetup& setup, const PerceptionConfig& config, std::uint64_t seed,
                 LabView* view, std::string* why);

// The seam of Perception::camera in prepare_foot_kick: the episode's true setup is looked at
// through the camera; on return *ball_offset is the true ball's offset from the perceived one
// (the planner's belief sits at the nominal ball) and *goal the perceived goal in that frame,
// *true_goal the real goal in the same frame. False with *why when the camera sees no ball
// or no goal (the kick cannot be planned).
bool perceive_ball_and_goal(const FootKickConfig& config, Eigen::Vector3d* ball_offset,
                            planners::Goal* goal, planners::Goal* true_goal, std::string* why);

}  // namespace stoft::sim
