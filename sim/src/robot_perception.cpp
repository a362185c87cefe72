#include "stoft/sim/robot_perception.h"

#include <cmath>
#include <memory>
#include <mutex>

#include "stoft/model/camera.h"
#include "stoft/sim/lab_camera.h"
#include "stoft/sim/render.h"

namespace stoft::sim {
namespace {

bool fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

// The looks make and release an EGL display of their own, which is the process's one display:
// two threads rendering at once released it under each other (a robot sweep on --jobs 2 crashed).
// One look at a time; recursive, as look_from_robot renders the ball look through
// render_ball_look.
std::recursive_mutex& look_mutex() {
  static std::recursive_mutex m;
  return m;
}

void to_rgb(Image&& frame, perception::RgbImage* image) {
  image->width = frame.width;
  image->height = frame.height;
  image->rgb = std::move(frame.rgb);
}

}  // namespace

Eigen::Isometry3d camera_body_pose(const mjData& data, int camera_id) {
  const mjtNum* x = data.cam_xmat + 9 * camera_id;
  // Columns of cam_xmat (row-major) are the camera's x (right), y (up), z (backwards) axes.
  const Eigen::Vector3d right(x[0], x[3], x[6]), up(x[1], x[4], x[7]), back(x[2], x[5], x[8]);
  Eigen::Matrix3d r;
  r.col(0) = -back;
  r.col(1) = -right;
  r.col(2) = up;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = r;
  pose.translation() = Eigen::Vector3d(data.cam_xpos[3 * camera_id], data.cam_xpos[3 * camera_id + 1],
                                       data.cam_xpos[3 * camera_id + 2]);
  return pose;
}

bool render_ball_look(const mjModel& model, const mjData& data, const model::CameraConfig& camera,
                      perception::RgbImage* image, perception::PinholeCamera* pinhole, std::string* why) {
  const std::lock_guard<std::recursive_mutex> lock(look_mutex());
  const int id = mj_name2id(&model, mjOBJ_CAMERA, camera.name.c_str());
  if (id < 0) return fail(why, "perception.camera: the robot's model has no camera '" + camera.name + "'");
  // The tilt is a copy of the model with the camera's mount turned about its x (right) axis,
  // the robot's pose copied: nothing of `model`/`data` changes.
  ModelPtr tilted(mj_copyModel(nullptr, &model));
  if (!tilted) return fail(why, "cannot copy the robot's model");
  mjtNum turn[4], quat[4];
  const mjtNum right[3] = {1.0, 0.0, 0.0};
  mju_axisAngle2Quat(turn, right, -kLabHeadTilt);  // MuJoCo's camera looks along -z, y up
  mju_mulQuat(quat, tilted->cam_quat + 4 * id, turn);
  mju_copy(tilted->cam_quat + 4 * id, quat, 4);
  DataPtr tilted_data = make_data(*tilted);
  if (!tilted_data) return fail(why, "cannot allocate mjData");
  mju_copy(tilted_data->qpos, data.qpos, model.nq);
  mj_kinematics(tilted.get(), tilted_data.get());
  mj_camlight(tilted.get(), tilted_data.get());
  auto renderer = OffscreenRenderer::create(*tilted, why);
  if (!renderer) return false;
  Image frame;
  if (!renderer->render_camera(*tilted, *tilted_data, id, &frame, why)) return false;
  to_rgb(std::move(frame), image);
  *pinhole = perception::PinholeCamera(camera.intrinsics, camera_body_pose(*tilted_data, id));
  return true;
}

bool look_from_robot(const mjModel& model, const mjData& data, const SceneSpec& world, double heading,
                     const PerceptionConfig& config, std::uint64_t seed, RobotView* view,
                     std::string* why) {
  const std::lock_guard<std::recursive_mutex> lock(look_mutex());
  if (!config.validate(why)) return false;
  const model::CameraConfig camera = *model::find_camera(config.camera);
  const int id = mj_name2id(&model, mjOBJ_CAMERA, camera.name.c_str());
  if (id < 0) return fail(why, "perception.camera: the robot's model has no camera '" + camera.name + "'");
  if (!render_ball_look(model, data, camera, &view->image, &view->camera, why)) return false;
  if (config.effects.any()) perception::apply_effects(config.effects, seed, &view->image);
  perception::BallDetector detector(config.ball);
  if (!detector.detect(view->image.view(), view->camera, &view->ball, why)) return false;

  // The goal look: the world without the robot, from the head turned towards `heading`.
  const Eigen::Vector3d eye = view->camera.position();
  const Eigen::Vector3d forward = camera_body_pose(data, id).linear().col(0);
  const double mount_pitch = std::asin(std::clamp(-forward.z(), -1.0, 1.0));
  const Eigen::Isometry3d goal_pose = perception::look_pose(eye, heading, mount_pitch + kLabGoalTilt);
  SceneSpec scene = world;
  scene.textured = true;
  scene.image_width = camera.intrinsics.width;
  scene.image_height = camera.intrinsics.height;
  scene.cameras = {SceneCamera{camera.name, goal_pose, camera.intrinsics.fovy_deg}};
  // The lab's floating foot is not the robot's: out of sight behind the camera.
  scene.hip = eye - 3.0 * Eigen::Vector3d(std::cos(heading), std::sin(heading), 0.0);
  scene.hip.z() = 0.74;
  scene.foot_start.setZero();
  if (!scene.validate(why)) return false;
  ModelPtr lab = compile_mjcf(foot_kick_mjcf(scene), why);
  if (!lab) return false;
  DataPtr lab_data = make_data(*lab);
  if (!lab_data) return fail(why, "cannot allocate mjData");
  mj_forward(lab.get(), lab_data.get());
  {
    auto renderer = OffscreenRenderer::create(*lab, why);
    if (!renderer) return false;
    Image frame;
    const int goal_id = mj_name2id(lab.get(), mjOBJ_CAMERA, camera.name.c_str());
    if (!renderer->render_camera(*lab, *lab_data, goal_id, &frame, why)) return false;
    to_rgb(std::move(frame), &view->goal_image);
  }
  if (config.effects.any()) perception::apply_effects(config.effects, seed + 1, &view->goal_image);
  view->goal_camera = perception::PinholeCamera(camera.intrinsics, goal_pose);
  return perception::detect_goal(view->goal_image.view(), view->goal_camera, config.goal, &view->goal, why);
}

}  // namespace stoft::sim
