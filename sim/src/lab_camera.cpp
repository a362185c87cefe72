#include "stoft/sim/lab_camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "stoft/model/description.h"
#include "stoft/sim/random.h"
#include "stoft/sim/render.h"
#include "camera_render.h"

namespace stoft::sim {
namespace {

bool fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

// The URDF, read once per process (immutable afterwards).
const model::RobotDescription* robot(std::string* why) {
  static std::string error;
  static const std::optional<model::RobotDescription> description =
      model::RobotDescription::load_file(model::default_urdf_path(), &error);
  if (!description && why) *why = error;
  return description ? &*description : nullptr;
}

// The kicking hip's centre in the trunk frame, from the URDF's hip yaw joint.
Eigen::Vector3d hip_in_trunk(bool left) {
  const model::RobotDescription* r = robot(nullptr);
  const int j = r ? r->joint_index(left ? "left_hip_yaw" : "right_hip_yaw") : -1;
  if (j < 0) return Eigen::Vector3d(0.0, left ? 0.1 : -0.1, 0.0);
  return r->joints()[static_cast<std::size_t>(j)].origin.translation();
}

}  // namespace

std::string_view to_string(Perception perception) {
  return perception == Perception::truth ? "truth" : "camera";
}

std::optional<Perception> perception_from_string(std::string_view name) {
  if (name == "truth") return Perception::truth;
  if (name == "camera") return Perception::camera;
  return std::nullopt;
}

bool PerceptionConfig::validate(std::string* why) const {
  if (!model::find_camera(camera)) {
    return fail(why, "camera: no camera '" + camera + "' on the robot (known: " + model::camera_names() + ")");
  }
  std::string sub;
  if (!effects.validate(&sub)) return fail(why, "effects." + sub);
  if (!ball.validate(&sub)) return fail(why, "ball_detector." + sub);
  if (!goal.validate(&sub)) return fail(why, "goal_detector." + sub);
  return true;
}

Eigen::Isometry3d lab_trunk_pose(const FootKickSetup& setup) {
  Eigen::Isometry3d trunk = Eigen::Isometry3d::Identity();
  trunk.translation() = setup.scene.hip - hip_in_trunk(setup.mirrored);
  return trunk;
}

double lab_head_pan(const FootKickSetup& setup, const model::CameraConfig&) {
  const Eigen::Vector3d trunk = lab_trunk_pose(setup).translation();
  // What the planner expects: the ball at the world origin's nominal centre, the goal of
  // the scene (its direction is the command).
  const Eigen::Vector2d to_ball = (Eigen::Vector2d(0.0, 0.0) - trunk.head<2>()).normalized();
  const Eigen::Vector2d to_goal = (setup.scene.goal.centre.head<2>() - trunk.head<2>()).normalized();
  const Eigen::Vector2d mid = to_ball + to_goal;
  const double pan = std::atan2(mid.y(), mid.x());
  return std::clamp(pan, -75.0 * std::numbers::pi / 180.0, 75.0 * std::numbers::pi / 180.0);
}

std::optional<Eigen::Isometry3d> lab_camera_pose(const FootKickSetup& setup,
                                                 const model::CameraConfig& camera, double pan,
                                                 std::string* why) {
  return lab_camera_pose(setup, camera, pan, kLabHeadTilt, why);
}

std::optional<Eigen::Isometry3d> lab_camera_pose(const FootKickSetup& setup,
                                                 const model::CameraConfig& camera, double pan,
                                                 double tilt, std::string* why) {
  const model::RobotDescription* r = robot(why);
  if (!r) return std::nullopt;
  const std::optional<Eigen::Isometry3d> mount = model::camera_mount(*r, camera, why);
  if (!mount) return std::nullopt;
  // The neck pans about the trunk's z and tilts the head down (kLabHeadTilt) to keep the ball
  // at the feet in view with the goal's posts.
  return lab_trunk_pose(setup) * Eigen::AngleAxisd(pan, Eigen::Vector3d::UnitZ()) * *mount *
         Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY());
}

SceneSpec lab_scene_with_camera(const FootKickSetup& setup, const model::CameraConfig& camera,
                                const Eigen::Isometry3d& pose) {
  SceneSpec scene = setup.scene;
  scene.textured = true;
  scene.image_width = camera.intrinsics.width;
  scene.image_height = camera.intrinsics.height;
  scene.cameras.push_back(SceneCamera{camera.name, pose, camera.intrinsics.fovy_deg});
  return scene;
}

namespace {

// Renders the lab scene of `setup` from `pose` (the foot where the swing starts).
bool render_lab(const FootKickSetup& setup, const model::CameraConfig& camera,
                const Eigen::Isometry3d& pose, perception::RgbImage* image, std::string* why) {
  const SceneSpec scene = lab_scene_with_camera(setup, camera, pose);
  if (!scene.validate(why)) return false;
  ModelPtr model = compile_mjcf(foot_kick_mjcf(scene), why);
  if (!model) return false;
  DataPtr data = make_data(*model);
  if (!data) return fail(why, "cannot allocate mjData");
  for (int i = 0; i < 3; ++i) {
    const int j = mj_name2id(model.get(), mjOBJ_JOINT, kFootJoints[i]);
    if (j >= 0) data->qpos[model->jnt_qposadr[j]] = scene.foot_start[i];
  }
  mj_forward(model.get(), data.get());
  // One renderer per thread: every lab scene has the same assets (textures, no meshes), so a
  // render context made for one serves the others.
  thread_local std::unique_ptr<OffscreenRenderer> renderer;
  return render_named_camera(renderer, *model, *data, camera.name, image, why);
}

}  // namespace

bool look_in_lab(const FootKickSetup& setup, const PerceptionConfig& config, std::uint64_t seed,
                 LabView* view, std::string* why) {
  if (!config.validate(why)) return false;
  const model::CameraConfig camera = *model::find_camera(config.camera);
  // Two looks: down at the ball at the feet, then up along the command at the goal.
  const auto ball_pose = lab_camera_pose(setup, camera, lab_head_pan(setup, camera), why);
  if (!ball_pose) return false;
  const Eigen::Vector3d trunk = lab_trunk_pose(setup).translation();
  const Eigen::Vector3d to_goal = setup.scene.goal.centre - trunk;
  const auto goal_pose = lab_camera_pose(setup, camera, std::atan2(to_goal.y(), to_goal.x()),
                                         kLabGoalTilt, why);
  if (!goal_pose) return false;
  if (!render_lab(setup, camera, *ball_pose, &view->image, why)) return false;
  if (config.effects.any()) perception::apply_effects(config.effects, seed, &view->image);
  view->camera = perception::PinholeCamera(camera.intrinsics, *ball_pose);
  perception::BallDetector detector(config.ball);
  if (!detector.detect(view->image.view(), view->camera, &view->ball, why)) return false;
  perception::RgbImage& goal_image = view->goal_image;
  if (!render_lab(setup, camera, *goal_pose, &goal_image, why)) return false;
  if (config.effects.any()) perception::apply_effects(config.effects, seed + 1, &goal_image);
  view->goal_camera = perception::PinholeCamera(camera.intrinsics, *goal_pose);
  const perception::PinholeCamera& goal_camera = view->goal_camera;
  return perception::detect_goal(goal_image.view(), goal_camera, config.goal, &view->goal, why);
}

bool perceive_ball_and_goal(const FootKickConfig& config, Eigen::Vector3d* ball_offset,
                            planners::Goal* goal, planners::Goal* true_goal, std::string* why) {
  FootKickConfig truth = config;
  truth.perception.mode = Perception::truth;
  FootKickSetup setup;
  FootKickResult ignored;
  if (!prepare_foot_kick(truth, &setup, &ignored, why)) return false;
  LabView view;
  if (!look_in_lab(setup, config.perception, derive_seed(config.seed, {0x63616d}), &view, why)) {
    *why = "perception: " + *why;
    return false;
  }
  if (!view.ball.found) return fail(why, "perception: the head camera sees no ball");
  if (!view.goal.found) return fail(why, "perception: the head camera sees no goal");
  const Eigen::Vector3d nominal(0.0, 0.0, config.ball.radius);
  Eigen::Vector3d seen = view.ball.position;
  seen.z() = nominal.z();
  // Shift the world so the perceived ball sits at the nominal centre (the planner's belief).
  const Eigen::Vector3d shift = seen - nominal;
  *ball_offset = setup.scene.ball_centre - seen;
  ball_offset->z() = 0.0;
  *true_goal = setup.scene.goal;
  true_goal->centre -= shift;
  true_goal->centre.z() = 0.0;
  *goal = setup.scene.goal;
  goal->centre = view.goal.centre - shift;
  goal->centre.z() = 0.0;
  goal->normal = view.goal.normal;
  return true;
}

}  // namespace stoft::sim
