#pragma once
// The head camera on the whole robot (scenario `kick`, Perception::camera): what the biped's
// own head camera sees while it stands before the kick, and where perception puts the ball
// and the goal from it.
//
// Two looks, as in the lab (sim/lab_camera.h): the ball look renders the biped scene itself
// from its `head` camera (the camera the URDF mounts on the head link, its pose MuJoCo's for
// the robot as it stands, the head tilted down by kLabHeadTilt as the lab's: the robot's own
// feet and legs are in the picture); the goal look,
// which the head's fixed mount cannot make (the goal may lie 90 deg to the side), renders the
// same world without the robot's body from the head camera's position turned towards the
// commanded direction and tilted up by kLabGoalTilt (a head pan the model does not have).

#include <cstdint>
#include <string>

#include <mujoco/mujoco.h>

#include "stoft/perception/ball_detector.h"
#include "stoft/perception/camera.h"
#include "stoft/perception/goal_detector.h"
#include "stoft/perception/image.h"
#include "stoft/model/camera.h"
#include "stoft/sim/perception_config.h"
#include "stoft/sim/scene.h"

namespace stoft::sim {

struct RobotView {
  perception::PinholeCamera camera;  // the ball look's (the head camera as it is)
  perception::RgbImage image;
  perception::BallDetection ball;
  perception::PinholeCamera goal_camera;
  perception::RgbImage goal_image;
  perception::GoalDetection goal;
};

// The camera body frame (x along the optical axis, y left, z up) of the model's camera
// `camera_id` as `data` places it (MuJoCo's camera looks along its -z with y up).
Eigen::Isometry3d camera_body_pose(const mjData& data, int camera_id);

// The ball look alone: the biped scene in `model`/`data` rendered from `camera` with the head
// tilted down by kLabHeadTilt (the bare 45 deg mount puts a ball at the kick point in the
// image's lowest rows, where the placement spread and the feet cut it off), and the pinhole
// camera it was rendered from. False with *why when the camera is missing or rendering fails.
bool render_ball_look(const mjModel& model, const mjData& data, const model::CameraConfig& camera,
                      perception::RgbImage* image, perception::PinholeCamera* pinhole, std::string* why);

// Both looks of the robot in `model`/`data` (the biped scene) at the world `world` (its ball,
// goal and contact settings, the lab's scene description: only rendered, never stepped).
// `heading` is the commanded direction of the goal (rad, world). `seed` draws the image
// noise. False with *why when the camera is missing or rendering is unavailable; true with
// view->ball.found / view->goal.found saying what was seen.
bool look_from_robot(const mjModel& model, const mjData& data, const SceneSpec& world, double heading,
                     const PerceptionConfig& config, std::uint64_t seed, RobotView* view,
                     std::string* why);

}  // namespace stoft::sim
