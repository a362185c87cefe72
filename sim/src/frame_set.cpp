#include "stoft/sim/frame_set.h"

#include <cmath>
#include <memory>
#include <numbers>
#include <sstream>

#include "mjcf_text.h"
#include "stoft/model/camera.h"
#include "stoft/model/description.h"
#include "stoft/perception/camera.h"
#include "stoft/sim/mujoco.h"
#include "stoft/sim/random.h"
#include "stoft/sim/render.h"
#include "camera_render.h"
#include "stoft/sim/scene.h"

namespace stoft::sim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

bool fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

std::optional<Eigen::Isometry3d> head_mount(std::string* why) {
  static std::string error;
  static const std::optional<Eigen::Isometry3d> mount = [] {
    const auto robot = model::RobotDescription::load_file(model::default_urdf_path(), &error);
    if (!robot) return std::optional<Eigen::Isometry3d>();
    return model::camera_mount(*robot, *model::find_camera("head"), &error);
  }();
  if (!mount && why) *why = error;
  return mount;
}

// A box in the world frame as MJCF text.
std::string box(const Eigen::Vector3d& pos, const Eigen::Vector3d& half, double yaw,
                const std::string& rgba) {
  std::ostringstream x;
  x << "    <geom type=\"box\" pos=\"" << mjcf::vec(pos) << "\" size=\"" << mjcf::vec(half)
    << "\" euler=\"0 0 " << mjcf::num(yaw) << "\" rgba=\"" << rgba
    << "\" contype=\"0\" conaffinity=\"0\"/>\n";
  return x.str();
}

// Ray casts through the ball's apparent disc: the share reaching the ball first, in view.
double visible_fraction(const mjModel& m, const mjData& d, const perception::PinholeCamera& camera,
                        const Eigen::Vector3d& ball, double radius) {
  const int ball_geom = mj_name2id(&m, mjOBJ_GEOM, kBallGeom);
  const int goal_body = mj_name2id(&m, mjOBJ_BODY, "goal");
  const Eigen::Vector3d eye = camera.position();
  const Eigen::Vector3d axis = (ball - eye).normalized();
  const double tan_alpha = std::tan(std::asin(std::min(1.0, radius / (ball - eye).norm())));
  const Eigen::Vector3d e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
  constexpr int kSamples = 400;
  int seen = 0;
  for (int k = 0; k < kSamples; ++k) {
    // A sunflower spiral covers the disc evenly.
    const double rho = std::sqrt((k + 0.5) / kSamples) * 0.995;
    const double phi = k * kPi * (3.0 - std::sqrt(5.0));
    const Eigen::Vector3d dir =
        (axis + tan_alpha * rho * (std::cos(phi) * e1 + std::sin(phi) * e2)).normalized();
    const auto px = camera.project(eye + dir);
    if (!px || !camera.in_image(*px)) continue;
    Eigen::Vector3d from = eye;
    for (int hop = 0; hop < 6; ++hop) {
      int geom = -1;
      const mjtNum dist = mj_ray(&m, &d, from.data(), dir.data(), nullptr, 1, -1, &geom);
      if (geom < 0 || dist < 0) break;
      if (geom == ball_geom) {
        ++seen;
        break;
      }
      // The net is drawn translucent: look through it.
      const bool net = m.geom_bodyid[geom] == goal_body && m.geom_type[geom] == mjGEOM_BOX;
      if (!net) break;
      from = from + (dist + 1e-4) * dir;
    }
  }
  return static_cast<double>(seen) / kSamples;
}

}  // namespace

bool FrameSetOptions::validate(std::string* why) const {
  if (!(min_distance > 0.0) || !(max_distance > min_distance) || max_distance > 10.0) {
    return fail(why, "min_distance, max_distance: need 0 < min < max <= 10 m");
  }
  for (const double f : {no_ball_fraction, occluder_fraction, line_fraction, goal_fraction}) {
    if (!(f >= 0.0 && f <= 1.0)) return fail(why, "fractions: must be in [0, 1]");
  }
  return true;
}

namespace {

// One frame's random scene, drawn step by step from the frame's generator in a fixed order
// (camera pan, ball, goal, occluder, lines, lighting and effects) into the scene and its truth.
struct FrameScene {
  FrameScene(const FrameSetOptions& options, const model::CameraConfig& camera_config,
             const Eigen::Isometry3d& mount, Rng& generator, FrameTruth& frame_truth)
      : o(options), rng(generator), t(frame_truth), trunk(trunk_pose(leg)), pan(uniform(rng, -60.0, 60.0) * kDeg),
        camera(camera_config.intrinsics, pose_of_camera(trunk, pan, mount, &t)), eye(t.camera.translation()) {
    scene.textured = true;
    scene.image_width = camera_config.intrinsics.width;
    scene.image_height = camera_config.intrinsics.height;
    scene.cameras.push_back(SceneCamera{camera_config.name, t.camera, camera_config.intrinsics.fovy_deg});
    r = scene.ball.radius;
  }

  // The trunk standing at the nominal hip height at the origin.
  static Eigen::Isometry3d trunk_pose(const model::LegGeometry& leg) {
    Eigen::Isometry3d trunk = Eigen::Isometry3d::Identity();
    trunk.translation() = Eigen::Vector3d(0.0, 0.0, leg.nominal_hip_height);
    return trunk;
  }

  // The head camera's pose for the trunk panned by pan, recorded in the truth.
  static const Eigen::Isometry3d& pose_of_camera(const Eigen::Isometry3d& trunk, double pan,
                                                 const Eigen::Isometry3d& mount, FrameTruth* t) {
    t->camera = trunk * Eigen::AngleAxisd(pan, Eigen::Vector3d::UnitZ()) * mount;
    return t->camera;
  }

  // Places the ball (in view or behind the camera) and records its truth.
  void place_ball() {
    // The ball: in view (its centre's pixel at least 5 px inside the image), or behind the
    // camera.
    t.ball_in_view = uniform01(rng) >= o.no_ball_fraction;
    const double rho = uniform(rng, o.min_distance, o.max_distance);
    bool placed = false;
    for (int attempt = 0; attempt < 40 && !placed; ++attempt) {
      const double bearing = pan + uniform(rng, -45.0, 45.0) * kDeg;
      ball = Eigen::Vector3d(eye.x() + rho * std::cos(bearing), eye.y() + rho * std::sin(bearing), r);
      const auto px = camera.project(ball);
      placed = px && camera.in_image(*px, 5.0) && (ball.head<2>() - trunk.translation().head<2>()).norm() > 0.2;
    }
    if (!placed) {
      ball = Eigen::Vector3d(eye.x() + rho * std::cos(pan), eye.y() + rho * std::sin(pan), r);
    }
    if (!t.ball_in_view) {
      ball = Eigen::Vector3d(eye.x() - 3.0 * std::cos(pan), eye.y() - 3.0 * std::sin(pan), r);
    }
    t.ball = ball;
    t.distance = (ball.head<2>() - eye.head<2>()).norm();
    scene.ball_centre = ball;
    view_dir = Eigen::Vector2d(std::cos(pan), std::sin(pan));
    to_ball = (ball.head<2>() - eye.head<2>()).normalized();
  }

  // Places the goal ahead of the camera (or far behind it when it is not in the scene).
  void place_goal() {
    // The goal: somewhere ahead, facing the camera more or less.
    t.goal_in_scene = uniform01(rng) < o.goal_fraction;
    {
      const double gd = uniform(rng, 1.5, 5.0);
      const double gb = pan + uniform(rng, -45.0, 45.0) * kDeg;
      const Eigen::Vector3d centre(eye.x() + gd * std::cos(gb), eye.y() + gd * std::sin(gb), 0.0);
      const double facing = std::atan2(eye.y() - centre.y(), eye.x() - centre.x()) + uniform(rng, -20.0, 20.0) * kDeg;
      scene.goal.centre = t.goal_in_scene
                              ? centre
                              : Eigen::Vector3d(eye.x() - 8.0 * view_dir.x(), eye.y() - 8.0 * view_dir.y(), 0.0);
      scene.goal.normal = Eigen::Vector3d(std::cos(facing), std::sin(facing), 0.0);
    }
  }

  // Places the kicking foot, and for some frames an occluder (foot, leg or goal) before the ball.
  void place_occluder() {
    // The kicking foot: beside the trunk, or (for some occluded frames) between the camera and
    // the ball.
    t.occluder = "none";
    scene.hip = trunk.translation() + Eigen::Vector3d(0.0, -0.1, 0.0);
    scene.foot_start = Eigen::Vector3d(0.05, 0.0, -(leg.nominal_hip_height - 0.06));
    scene.foot_yaw = pan;
    if (t.ball_in_view && uniform01(rng) < o.occluder_fraction) {
      const double kind = uniform01(rng);
      const Eigen::Vector2d side(-to_ball.y(), to_ball.x());
      // A lateral offset (in ball radii, as seen from the camera) sets how much is hidden.
      const double offset = uniform(rng, 0.3, 1.6) * (uniform01(rng) < 0.5 ? -1.0 : 1.0);
      if (kind < 0.45 && t.distance > 0.45) {
        t.occluder = "foot";
        const double along = uniform(rng, 0.1, 0.25);  // m in front of the ball
        const double k = (t.distance - along) / t.distance;
        const Eigen::Vector3d point(eye.x() + k * (ball.x() - eye.x()), eye.y() + k * (ball.y() - eye.y()), 0.07);
        const Eigen::Vector2d p = point.head<2>() + offset * r * k * side;
        scene.hip = Eigen::Vector3d(p.x(), p.y(), leg.nominal_hip_height);
        scene.foot_start = Eigen::Vector3d(0.0, 0.0, 0.07 - leg.nominal_hip_height);
        scene.foot_yaw = std::atan2(side.y(), side.x()) + uniform(rng, -0.5, 0.5);
      } else if (kind < 0.8 || !t.goal_in_scene) {
        t.occluder = "leg";
        const double along = uniform(rng, 0.15, 0.6) * std::min(1.0, t.distance);
        const double k = (t.distance - along) / t.distance;
        const Eigen::Vector2d p = eye.head<2>() + k * (ball.head<2>() - eye.head<2>()) + offset * r * k * side;
        extra += box(Eigen::Vector3d(p.x(), p.y(), 0.3), Eigen::Vector3d(0.045, 0.045, 0.3),
                     uniform(rng, 0.0, kPi), "0.25 0.27 0.32 1");
      } else {
        t.occluder = "goal";
        // The goal just behind the ball (the ball in its mouth, a post or the net in front).
        const Eigen::Vector2d c = ball.head<2>() + uniform(rng, -0.2, 0.3) * to_ball + uniform(rng, -0.5, 0.5) * side;
        scene.goal.centre = Eigen::Vector3d(c.x(), c.y(), 0.0);
        scene.goal.normal = Eigen::Vector3d(to_ball.x(), to_ball.y(), 0.0) * (uniform01(rng) < 0.5 ? -1.0 : 1.0);
      }
    }
  }

  // Adds white field lines for some frames.
  void add_lines() {
    // White field lines: long thin boxes on the grass.
    t.lines = uniform01(rng) < o.line_fraction;
    if (t.lines) {
      const int count = 1 + static_cast<int>(uniform01(rng) * 2.0);
      for (int i = 0; i < count; ++i) {
        const double d = uniform(rng, 0.5, 4.0);
        const double b = pan + uniform(rng, -40.0, 40.0) * kDeg;
        extra += box(Eigen::Vector3d(eye.x() + d * std::cos(b), eye.y() + d * std::sin(b), 0.001),
                     Eigen::Vector3d(uniform(rng, 0.5, 2.0), 0.025, 0.001), uniform(rng, 0.0, kPi),
                     "0.92 0.92 0.92 1");
      }
    }
  }

  // Draws the lighting and the image effects applied when the frame is read.
  void draw_look(int index) {
    scene.lighting.sun_diffuse = uniform(rng, 0.3, 1.0);
    scene.lighting.sun_direction = Eigen::Vector3d(uniform(rng, -1.0, 1.0), uniform(rng, -1.0, 1.0), -1.0);
    scene.lighting.headlight_diffuse = uniform(rng, 0.2, 0.6);
    scene.lighting.headlight_ambient = uniform(rng, 0.05, 0.3);
    t.effects.noise_sigma = uniform(rng, 0.0, 4.0);
    t.effects.blur_sigma = uniform(rng, 0.0, 1.0);
    if (uniform01(rng) < 0.3) {
      t.effects.motion_blur_px = uniform(rng, 1.0, 5.0);
      t.effects.motion_blur_angle = uniform(rng, 0.0, kPi);
    }
    t.effects_seed = derive_seed(o.seed, {static_cast<std::uint64_t>(index), 0x6678});
  }

  const FrameSetOptions& o;
  Rng& rng;
  FrameTruth& t;
  const model::LegGeometry leg;
  const Eigen::Isometry3d trunk;
  const double pan;
  const perception::PinholeCamera camera;
  const Eigen::Vector3d eye;
  SceneSpec scene;
  double r = 0.0;
  Eigen::Vector3d ball;
  Eigen::Vector2d view_dir, to_ball;
  std::string extra;
};

// Compiles the scene, measures the ball's visible fraction and renders the head camera's image.
bool render_scene(const FrameScene& f, const model::CameraConfig& camera_config, perception::RgbImage* image,
                  FrameTruth* truth, std::string* why) {
  const SceneSpec& scene = f.scene;
  const perception::PinholeCamera& camera = f.camera;
  const Eigen::Vector3d& ball = f.ball;
  const double r = f.r;
  FrameTruth& t = *truth;
  ModelPtr model = compile_mjcf(foot_kick_mjcf(scene), why);
  if (!model) return false;
  DataPtr data = make_data(*model);
  if (!data) return fail(why, "cannot allocate mjData");
  // The foot's slide joints start at zero: put it where the scene says.
  for (int i = 0; i < 3; ++i) {
    const int j = mj_name2id(model.get(), mjOBJ_JOINT, kFootJoints[i]);
    data->qpos[model->jnt_qposadr[j]] = scene.foot_start[i];
  }
  mj_forward(model.get(), data.get());
  t.visible_fraction = t.ball_in_view ? visible_fraction(*model, *data, camera, ball, r) : 0.0;
  thread_local std::unique_ptr<OffscreenRenderer> renderer;
  return render_named_camera(renderer, *model, *data, camera_config.name, image, why);
}

}  // namespace

bool render_frame(const FrameSetOptions& o, int index, perception::RgbImage* image,
                  FrameTruth* truth, std::string* why) {
  if (!o.validate(why)) return false;
  const auto mount = head_mount(why);
  if (!mount) return false;
  const model::CameraConfig camera_config = *model::find_camera("head");
  Rng rng(derive_seed(o.seed, {static_cast<std::uint64_t>(index)}));
  FrameTruth& t = *truth;
  t = FrameTruth{};
  t.index = index;
  FrameScene f(o, camera_config, *mount, rng, t);
  f.place_ball();
  f.place_goal();
  f.place_occluder();
  t.goal = f.scene.goal;
  f.add_lines();
  f.scene.extra_worldbody = f.extra;
  f.draw_look(index);
  if (!f.scene.validate(why)) return false;
  return render_scene(f, camera_config, image, truth, why);
}

}  // namespace stoft::sim
