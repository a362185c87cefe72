#include "perceive_command.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command_support.h"
#include "stoft/config/run_config.h"
#include "stoft/reports/config_record.h"
#include "stoft/reports/number_text.h"
#include "stoft/reports/problem_io.h"
#include "stoft/model/camera.h"
#include "stoft/perception/annotate.h"
#include "stoft/perception/ball_filter.h"
#include "stoft/sim/lab_camera.h"
#include "stoft/sim/robot_kick.h"
#include "stoft/sim/robot_perception.h"
#include "stoft/sim/render.h"
#include "stoft/sim/random.h"

namespace stoft::cli {

using namespace stoft::reports;
namespace {

constexpr int kExitNoPlan = 1;
constexpr int kExitBadInput = 2;
constexpr double kDegree = std::numbers::pi / 180.0;

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

Eigen::Vector3d mirror(const Eigen::Vector3d& v, bool mirrored) {
  return mirrored ? Eigen::Vector3d(v.x(), -v.y(), v.z()) : v;
}

// Renders the episode's head camera at its frame rate from a model of its own (the episode's
// scene plus the camera), copying the ball's and the foot's state across, and runs
// perception and the filter on every frame.
// Draws the detection, the goal (when given), the filter's predicted path and the time/error
// caption over a watched frame and writes it as DIR/frame-NNN.png, listing it in *pngs.
void write_annotated_frame(const perception::BallDetection& ball, const perception::GoalDetection* goal,
                           const perception::BallFilter& filter, const perception::PinholeCamera& camera,
                           double t, double error, int frame, const std::string& out, perception::RgbImage* image,
                           std::vector<std::string>* pngs, std::string* why) {
  perception::draw_ball(ball, image);
  if (goal) perception::draw_goal(*goal, camera, image);
  if (filter.initialized()) {
    perception::draw_path(filter.predicted_path(1.5, 0.05), camera, {0, 200, 255}, 2, image);
  }
  perception::draw_text("t " + format_number(std::round(t * 100) / 100) + " s  err " +
                            (ball.found ? format_number(std::round(error * 1000)) + " mm" : "-"),
                        8, 18, {255, 255, 255}, image);
  char name[32];
  std::snprintf(name, sizeof name, "frame-%03d.png", frame);
  if (perception::write_png((std::filesystem::path(out) / name).string(), image->view(), why)) {
    pngs->push_back(name);
  }
}

// Feeds a frame's detection to the filter (or predicts it to the frame's time when nothing was
// found) and counts it; the detection's horizontal error against the truth (NaN when not found).
double track_detection(const perception::BallDetection& ball, const sim::EpisodeSample& s,
                       perception::BallFilter* filter, int* detected, std::vector<double>* errors) {
  const double error = ball.found ? (ball.position - s.ball).head<2>().norm() : std::nan("");
  if (ball.found) {
    filter->update(s.t, ball.position, ball.covariance);
    ++*detected;
    errors->push_back(error);
  } else {
    filter->predict_to(s.t);
  }
  return error;
}

class CameraWatcher : public sim::EpisodeObserver {
 public:
  CameraWatcher(const sim::FootKickSetup& setup, const sim::PerceptionConfig& config,
                const model::CameraConfig& camera, std::uint64_t seed, std::string out)
      : setup_(setup), config_(config), camera_(camera), seed_(seed), out_(std::move(out)),
        detector_(config.ball) {
    perception::BallFilterOptions filter;
    filter.ball = sim::nominal_ball();
    filter_ = perception::BallFilter(filter);
  }
  bool ok(std::string* why) const {
    if (!error_.empty()) *why = error_;
    return error_.empty();
  }
  const std::string& csv() const { return csv_; }
  int frames = 0, detected = 0;
  int max_frames = 0;  // frames watched at most (0: the whole episode)
  std::vector<double> errors, filter_errors, speed_errors;
  std::vector<std::string> pngs;

  void step(const mjModel& m, const mjData& d, const sim::EpisodeSample& s) override {
    if (!error_.empty() || s.t + 1e-9 < next_ || (max_frames > 0 && frames >= max_frames)) return;
    next_ += 1.0 / camera_.intrinsics.rate_hz;
    if (!model_ && !build()) return;
    copy_state(m, d);
    frame(s);
  }
  void finish(const mjModel&, const mjData&) override {}

 private:
  bool build() {
    const double pan = sim::lab_head_pan(setup_, camera_);
    const auto pose = sim::lab_camera_pose(setup_, camera_, pan, &error_);
    if (!pose) return false;
    pose_ = *pose;
    const sim::SceneSpec scene = sim::lab_scene_with_camera(setup_, camera_, pose_);
    model_ = sim::compile_mjcf(sim::foot_kick_mjcf(scene), &error_);
    if (!model_) return false;
    data_ = sim::make_data(*model_);
    renderer_ = sim::OffscreenRenderer::create(*model_, &error_);
    camera_id_ = mj_name2id(model_.get(), mjOBJ_CAMERA, camera_.name.c_str());
    csv_ = "t,found,u,v,radius_px,confidence,est_x,est_y,est_z,true_x,true_y,true_z,error,"
           "filter_x,filter_y,filter_vx,filter_vy,true_vx,true_vy,filter_sigma_x,filter_sigma_y\n";
    return renderer_ != nullptr && data_ != nullptr;
  }
  void copy_state(const mjModel& m, const mjData& d) {
    // Same scene text but the camera, so the joints (ball, foot) line up one to one.
    for (int j = 0; j < m.njnt; ++j) {
      const int qa = m.jnt_qposadr[j], qb = model_->jnt_qposadr[j];
      const int n = m.jnt_type[j] == mjJNT_FREE ? 7 : 1;
      for (int k = 0; k < n; ++k) data_->qpos[qb + k] = d.qpos[qa + k];
    }
    mj_forward(model_.get(), data_.get());
  }
  void frame(const sim::EpisodeSample& s) {
    sim::Image raw;
    if (!renderer_->render_camera(*model_, *data_, camera_id_, &raw, &error_)) return;
    perception::RgbImage image{raw.width, raw.height, std::move(raw.rgb)};
    if (config_.effects.any()) {
      perception::apply_effects(config_.effects, sim::derive_seed(seed_, {static_cast<std::uint64_t>(frames)}), &image);
    }
    const perception::PinholeCamera camera(camera_.intrinsics, pose_);
    perception::BallDetection ball;
    detector_.detect(image.view(), camera, &ball);
    perception::GoalDetection goal;
    perception::detect_goal(image.view(), camera, config_.goal, &goal);
    const double error = track_detection(ball, s, &filter_, &detected, &errors);
    const auto& x = filter_.state();
    const auto& P = filter_.covariance();
    if (filter_.initialized()) {
      filter_errors.push_back(Eigen::Vector2d(x(0) - s.ball.x(), x(1) - s.ball.y()).norm());
      speed_errors.push_back(Eigen::Vector2d(x(2) - s.ball_velocity.x(), x(3) - s.ball_velocity.y()).norm());
    }
    auto n = [](double v) { return std::isfinite(v) ? format_number(v) : std::string(); };
    csv_ += n(s.t) + "," + (ball.found ? "1" : "0") + "," + n(ball.centre.x()) + "," + n(ball.centre.y()) + "," +
            n(ball.radius_px) + "," + n(ball.confidence) + "," + n(ball.position.x()) + "," +
            n(ball.position.y()) + "," + n(ball.position.z()) + "," + n(s.ball.x()) + "," + n(s.ball.y()) +
            "," + n(s.ball.z()) + "," + n(error) + "," + n(x(0)) + "," + n(x(1)) + "," + n(x(2)) + "," +
            n(x(3)) + "," + n(s.ball_velocity.x()) + "," + n(s.ball_velocity.y()) + "," +
            n(std::sqrt(P(0, 0))) + "," + n(std::sqrt(P(1, 1))) + "\n";
    // A few annotated frames: every 15th.
    if (frames % 15 == 0 && pngs.size() < 8) {
      write_annotated_frame(ball, &goal, filter_, camera, s.t, error, frames, out_, &image, &pngs, &error_);
    }
    ++frames;
  }

  const sim::FootKickSetup& setup_;
  const sim::PerceptionConfig& config_;
  model::CameraConfig camera_;
  std::uint64_t seed_;
  std::string out_;
  perception::BallDetector detector_;
  perception::BallFilter filter_;
  Eigen::Isometry3d pose_ = Eigen::Isometry3d::Identity();
  sim::ModelPtr model_;
  sim::DataPtr data_;
  std::unique_ptr<sim::OffscreenRenderer> renderer_;
  int camera_id_ = -1;
  double next_ = 0.0;
  std::string csv_, error_;
};


// The robot kick's head camera over the episode: the biped scene rendered from the model's own
// camera at the camera's rate (the robot's legs and feet in the picture), every frame detected,
// localized and filtered against the truth; at the request time the two looks the kick is
// planned from (sim::look_from_robot), kept for the aim image.
class RobotCameraWatcher : public sim::EpisodeObserver {
 public:
  RobotCameraWatcher(const sim::RobotKickConfig& config, const model::CameraConfig& camera, std::string out)
      : config_(config), camera_(camera), out_(std::move(out)), detector_(config.kick.perception.ball) {
    perception::BallFilterOptions filter;
    filter.ball = sim::nominal_ball();
    filter_ = perception::BallFilter(filter);
    csv_ = "t,found,u,v,radius_px,confidence,est_x,est_y,est_z,true_x,true_y,true_z,error,"
           "filter_x,filter_y,filter_vx,filter_vy,true_vx,true_vy\n";
  }
  bool ok(std::string* why) const {
    if (!error_.empty()) *why = error_;
    return error_.empty();
  }
  const std::string& csv() const { return csv_; }
  const std::optional<sim::RobotView>& look() const { return look_; }
  int frames = 0, detected = 0;
  int max_frames = 0;  // frames watched at most (0: the whole episode)
  std::vector<double> errors, filter_errors;
  std::vector<std::string> pngs;

  void step(const mjModel& m, const mjData& d, const sim::EpisodeSample& s) override {
    if (!error_.empty()) return;
    if (!look_ && s.t + 1e-9 >= config_.settle_time) {
      // What the kick is planned from (the episode makes the same look at the same time).
      sim::SceneSpec world;
      world.ball = sim::nominal_ball();
      world.contact = config_.kick.contact;
      world.ball_centre = s.ball;
      world.goal = planners::goal_at(config_.kick.distance, config_.kick.angle);
      sim::RobotView view;
      if (!sim::look_from_robot(m, d, world, config_.kick.angle, config_.kick.perception,
                                sim::derive_seed(config_.kick.seed, {0x63616d}), &view, &error_)) {
        return;
      }
      look_ = std::move(view);
    }
    if (s.t + 1e-9 < next_ || (max_frames > 0 && frames >= max_frames)) return;
    next_ += 1.0 / camera_.intrinsics.rate_hz;
    // The ball look of the request (sim::render_ball_look), a renderer per frame: the looks
    // make and release the EGL display, which takes any other renderer's context with it.
    perception::RgbImage image;
    perception::PinholeCamera camera;
    if (!sim::render_ball_look(m, d, camera_, &image, &camera, &error_)) return;
    const auto& effects = config_.kick.perception.effects;
    if (effects.any()) {
      perception::apply_effects(effects, sim::derive_seed(config_.kick.seed, {static_cast<std::uint64_t>(frames)}), &image);
    }
    perception::BallDetection ball;
    detector_.detect(image.view(), camera, &ball);
    const double error = track_detection(ball, s, &filter_, &detected, &errors);
    const auto& x = filter_.state();
    if (filter_.initialized()) filter_errors.push_back(Eigen::Vector2d(x(0) - s.ball.x(), x(1) - s.ball.y()).norm());
    auto n = [](double v) { return std::isfinite(v) ? format_number(v) : std::string(); };
    csv_ += n(s.t) + "," + (ball.found ? "1" : "0") + "," + n(ball.centre.x()) + "," + n(ball.centre.y()) + "," +
            n(ball.radius_px) + "," + n(ball.confidence) + "," + n(ball.position.x()) + "," +
            n(ball.position.y()) + "," + n(ball.position.z()) + "," + n(s.ball.x()) + "," + n(s.ball.y()) +
            "," + n(s.ball.z()) + "," + n(error) + "," + n(x(0)) + "," + n(x(1)) + "," + n(x(2)) + "," +
            n(x(3)) + "," + n(s.ball_velocity.x()) + "," + n(s.ball_velocity.y()) + "\n";
    if (frames % 15 == 0 && pngs.size() < 8) {
      write_annotated_frame(ball, nullptr, filter_, camera, s.t, error, frames, out_, &image, &pngs, &error_);
    }
    ++frames;
  }
  void finish(const mjModel&, const mjData&) override {}

 private:
  const sim::RobotKickConfig& config_;
  model::CameraConfig camera_;
  std::string out_;
  perception::BallDetector detector_;
  perception::BallFilter filter_;
  double next_ = 0.0;
  std::optional<sim::RobotView> look_;
  std::string csv_, error_;
};

// The first look, before any plan: what the camera sees from where the robot stands, written as
// DIR/first_look.png (ball, goal, true ball marker) and DIR/goal_look.png. 0 when written, else the
// exit code of the refusal.
int write_first_look(const sim::FootKickConfig& config, const std::filesystem::path& dir, std::string* why) {
  sim::FootKickConfig truth = config;
  truth.perception.mode = sim::Perception::truth;
  sim::FootKickSetup before;
  sim::FootKickResult ignored;
  sim::LabView look;
  if (!sim::prepare_foot_kick(truth, &before, &ignored, why)) return refuse_field("perceive", *why);
  if (!sim::look_in_lab(before, config.perception, sim::derive_seed(config.seed, {0x63616d}), &look, why)) {
    return refuse_field("perceive", *why);
  }
  perception::draw_ball(look.ball, &look.image);
  perception::draw_goal(look.goal, look.camera, &look.image);
  perception::draw_marker(before.scene.ball_centre, look.camera, {0, 255, 255}, &look.image);
  if (!perception::write_png((dir / "first_look.png").string(), look.image.view(), why)) return refuse_field("--out", *why);
  perception::draw_goal(look.goal, look.goal_camera, &look.goal_image);
  if (!perception::write_png((dir / "goal_look.png").string(), look.goal_image.view(), why)) return refuse_field("--out", *why);
  return 0;
}

// DIR/aim.png: the aim look with the detections, the target, the predicted ball path from the
// planned launch and the planned foot path.
bool write_aim_image(const sim::FootKickConfig& config, const sim::FootKickSetup& setup, const sim::LabView& view,
                     const Eigen::Vector3d& ball_belief, const Eigen::Vector3d& target,
                     const std::filesystem::path& dir, std::string* why) {
  const planners::BallParams& ball = config.ball;
  perception::RgbImage image = view.image;
  perception::draw_ball(view.ball, &image);
  perception::draw_goal(view.goal, view.camera, &image);
  perception::draw_marker(target, view.camera, {255, 60, 60}, &image);
  // The predicted ball path from the planned launch, and the planned foot path.
  std::vector<Eigen::Vector3d> ball_path, foot_path;
  planners::BallState launch{ball_belief, setup.planned_ball_velocity};
  planners::BallParams rolling = ball;
  for (double t = 0.0; t <= 3.0; t += 0.05) ball_path.push_back(planners::predict(rolling, launch, t).p);
  if (setup.plan.ok()) {
    for (double t = 0.0; t <= setup.plan.swing_time; t += 0.01) {
      foot_path.push_back(setup.scene.hip + mirror(setup.plan.trajectory.at(t).p, setup.mirrored));
    }
  }
  perception::draw_path(ball_path, view.camera, {0, 200, 255}, 2, &image);
  perception::draw_path(foot_path, view.camera, {255, 80, 0}, 2, &image);
  perception::draw_text("predicted ball path (cyan), planned foot path (orange), target (red)", 8, 18,
                        {255, 255, 255}, &image);
  return perception::write_png((dir / "aim.png").string(), image.view(), why);
}

// The kick request the plan was made from: perceived ball, target, foot, style and planned speeds.
nlohmann::ordered_json kick_request(const Eigen::Vector3d& ball_belief, const Eigen::Vector3d& target,
                                    const sim::FootKickSetup& setup, const sim::FootKickResult& planned) {
  nlohmann::ordered_json request;
  request["ball"] = {ball_belief.x(), ball_belief.y(), ball_belief.z()};
  request["target"] = {target.x(), target.y(), target.z()};
  request["foot"] = std::string(planners::to_string(setup.choice.foot));
  request["style"] = std::string(planners::to_string(setup.choice.style));
  request["impact_speed"] = planned.planned_impact_speed;
  request["ball_velocity"] = {setup.planned_ball_velocity.x(), setup.planned_ball_velocity.y(),
                              setup.planned_ball_velocity.z()};
  request["frame"] = "world of the lab: the perceived ball at its nominal centre";
  return request;
}

// The episode's outcome, the aim look's errors and the watched frames' statistics, into the summary.
void add_episode_results(const sim::FootKickResult& result, const nlohmann::ordered_json& request,
                         const sim::LabView& view, const planners::Goal& goal_seen, const planners::Goal& goal_true,
                         const CameraWatcher& watcher, nlohmann::ordered_json* summary) {
  (*summary)["outcome"] = std::string(sim::to_string(result.outcome));
  (*summary)["scored"] = result.scored;
  (*summary)["kick_request"] = request;
  (*summary)["aim_ball_error_m"] = result.ball_offset.head<2>().norm();
  (*summary)["aim_ball_detection"] = {{"centre_px", {view.ball.centre.x(), view.ball.centre.y()}},
                                      {"radius_px", view.ball.radius_px},
                                      {"confidence", view.ball.confidence}};
  (*summary)["aim_goal_found"] = view.goal.found;
  (*summary)["aim_goal_centre_error_m"] = (goal_seen.centre - goal_true.centre).head<2>().norm();
  (*summary)["aim_goal_heading_error_deg"] =
      std::acos(std::clamp(goal_seen.normal.dot(goal_true.normal), -1.0, 1.0)) / kDegree;
  (*summary)["frames"] = watcher.frames;
  (*summary)["frames_detected"] = watcher.detected;
  (*summary)["detection_error_median_m"] = median(watcher.errors);
  (*summary)["filter_error_median_m"] = median(watcher.filter_errors);
  (*summary)["filter_speed_error_median_mps"] = median(watcher.speed_errors);
  (*summary)["annotated_frames"] = watcher.pngs;
}

}  // namespace

PerceiveCommand::PerceiveCommand(CLI::App& app) {
  command_ = app.add_subcommand(
      "perceive",
      "One kick episode seen through the robot's camera: the kick is planned from the "
      "detected ball and goal (visual aiming), then every camera frame is detected, localized "
      "and filtered against the simulator's truth. Writes DIR/frames.csv, DIR/aim.png, a few "
      "annotated DIR/frame-*.png, DIR/kick_request.json, DIR/summary.json. Exit code 0 done, "
      "1 nothing to plan from (no ball or goal seen), 2 bad input.");
  command_->add_option("--scenario", scenario_, "foot-kick (the floating-foot lab) or kick (the whole robot)")
      ->required();
  command_->add_option("--angle", angle_, "Goal direction from the heading in DEGREES, in [-90, 90]")->required();
  command_->add_option("--camera", camera_, "Camera by its name in the model (default head)");
  command_->add_option("--seed", seed_, "Seed of the episode's noise and the image noise (default 1)");
  command_->add_option("--distance", distance_, "Ball to goal centre (m; default 3)");
  command_->add_option("--out", out_, "Output directory (default ./perceive)");
  command_->add_option("--frames", frames_,
                       "Watch at most this many frames of the episode (default: all of it; the kick "
                       "request's looks are made either way)");
  add_config_flags(command_, &config_);
}

bool PerceiveCommand::parsed() const { return command_->parsed(); }

int PerceiveCommand::run() const {
  if (scenario_ != "foot-kick" && scenario_ != "kick") {
    return refuse_field("--scenario", "expected foot-kick or kick, got '" + scenario_ + "'");
  }
  double angle_deg = 0.0;
  if (!parse_finite(angle_, &angle_deg) || std::abs(angle_deg) > 90.0) {
    return refuse_field("--angle", "expected degrees in [-90, 90], got '" + angle_ + "'");
  }
  std::uint64_t frames = 0;
  if (!frames_.empty() && (!parse_seed(frames_, &frames) || frames > 100000)) {
    return refuse_field("--frames", "expected an integer in [0, 100000], got '" + frames_ + "'");
  }
  const int max_frames = static_cast<int>(frames);
  const auto camera = model::find_camera(camera_);
  if (!camera) return refuse_field("--camera", "no camera '" + camera_ + "' on the robot (known: " + model::camera_names() + ")");
  config::RunConfig tree;
  if (const int code = load_tree(&tree)) return code;
  if (scenario_ == "kick") return run_kick(tree, angle_deg, *camera, max_frames);
  sim::FootKickConfig config = tree.robot.kick;
  config.angle = angle_deg * kDegree;
  config.perception.mode = sim::Perception::camera;
  config.perception.camera = camera_;
  config.textured = true;
  std::error_code ec;
  std::filesystem::create_directories(out_, ec);
  if (ec || !std::filesystem::is_directory(out_)) return refuse_field("--out", "cannot create directory '" + out_ + "'");
  const std::filesystem::path dir(out_);

  // Visual aiming: the plan made from the camera, drawn over the frame it was made from.
  sim::FootKickSetup setup;
  sim::FootKickResult planned;
  std::string why;
  nlohmann::ordered_json summary;
  summary["command"] = command_text(config.seed, config.distance);
  // The first look, before any plan.
  if (const int code = write_first_look(config, dir, &why)) return code;
  if (!sim::prepare_foot_kick(config, &setup, &planned, &why)) {
    if (why.rfind("perception: ", 0) != 0) return refuse_field("perceive", why);
    summary["error"] = why;
    std::cout << summary.dump(2) << '\n';
    return kExitNoPlan;
  }
  sim::LabView view;
  if (!sim::look_in_lab(setup, config.perception, sim::derive_seed(config.seed, {0x61696d}), &view, &why)) {
    return refuse_field("perceive", why);
  }
  const planners::BallParams& ball = config.ball;
  const Eigen::Vector3d ball_belief(0.0, 0.0, ball.radius);
  // The target the plan aimed at: on the perceived goal's mouth.
  Eigen::Vector3d offset;
  planners::Goal goal_seen, goal_true;
  if (!sim::perceive_ball_and_goal(config, &offset, &goal_seen, &goal_true, &why)) return refuse_field("perceive", why);
  const Eigen::Vector3d target = planners::aim_point(ball, goal_seen, planners::ShotType::ground);
  if (!write_aim_image(config, setup, view, ball_belief, target, dir, &why)) return refuse_field("--out", why);
  const nlohmann::ordered_json request = kick_request(ball_belief, target, setup, planned);
  {
    std::ofstream f(dir / "kick_request.json");
    f << request.dump(2) << '\n';
    if (!f) return refuse_field("--out", "cannot write kick_request.json");
  }

  CameraWatcher watcher(setup, config.perception, *camera, config.seed, out_);
  watcher.max_frames = max_frames;
  sim::MjcfCompiler compiler;
  const sim::FootKickResult result = sim::run_foot_kick(config, compiler, &watcher);
  if (result.outcome == sim::Outcome::error) return refuse_field("perceive", result.error);
  if (!watcher.ok(&why)) return refuse_field("perceive", why);
  {
    std::ofstream f(dir / "frames.csv");
    f << watcher.csv();
    if (!f) return refuse_field("--out", "cannot write frames.csv");
  }
  add_episode_results(result, request, view, goal_seen, goal_true, watcher, &summary);
  tree.scenario = "foot-kick";
  tree.robot.kick = config;
  tree.robot.kick.textured = false;
  reports::record_config(&summary, config::run_schema().to_tree(tree));
  {
    std::ofstream f(dir / "summary.json");
    f << summary.dump(2) << '\n';
  }
  std::cout << summary.dump(2) << '\n';
  return 0;
}

// The episode as one command line, its seed and distance as the tree resolved them (the rest
// of the tree is under "config").
std::string PerceiveCommand::command_text(std::uint64_t seed, double distance) const {
  return "stoft perceive --scenario " + scenario_ + " --angle " + angle_ + " --camera " + camera_ + " --seed " +
         std::to_string(seed) + " --distance " + reports::format_number(distance) +
         (frames_.empty() ? "" : " --frames " + frames_) + " --out " + out_;
}

int PerceiveCommand::load_tree(config::RunConfig* tree) const {
  std::string why;
  if (!load_config(config_, tree, &why)) {
    std::cerr << "stoft: " << why << '\n';
    return kExitBadInput;
  }
  sim::FootKickConfig& kick = tree->robot.kick;
  if (command_->count("--distance") > 0 &&
      (!parse_finite(distance_, &kick.distance) || kick.distance <= 0.0 || kick.distance > 50.0)) {
    return refuse_field("--distance", "expected metres in (0, 50], got '" + distance_ + "'");
  }
  if (command_->count("--seed") > 0 && !parse_seed(seed_, &kick.seed)) {
    return refuse_field("--seed", "expected a non-negative integer, got '" + seed_ + "'");
  }
  return 0;
}

// --scenario kick: the whole robot, its own head camera (the biped's `head`).
int PerceiveCommand::run_kick(config::RunConfig tree, double angle_deg, const model::CameraConfig& camera,
                              int max_frames) const {
  sim::RobotKickConfig config = tree.robot;
  config.kick.angle = angle_deg * kDegree;
  config.kick.perception.mode = sim::Perception::camera;
  config.kick.perception.camera = camera.name;
  config.kick.textured = true;
  std::string why;
  if (!config.validate(&why)) return refuse_field("perceive", why);
  std::error_code ec;
  std::filesystem::create_directories(out_, ec);
  if (ec || !std::filesystem::is_directory(out_)) return refuse_field("--out", "cannot create directory '" + out_ + "'");
  const std::filesystem::path dir(out_);
  nlohmann::ordered_json summary;
  summary["command"] = command_text(config.kick.seed, config.kick.distance);
  RobotCameraWatcher watcher(config, camera, out_);
  watcher.max_frames = max_frames;
  sim::MjcfCompiler compiler;
  const sim::RobotKickResult result = sim::run_robot_kick(config, compiler, nullptr, {}, &watcher);
  if (!watcher.ok(&why)) return refuse_field("perceive", why);
  if (result.shot.outcome == sim::Outcome::error && result.shot.error.rfind("perception: ", 0) != 0) {
    return refuse_field("perceive", result.shot.error);
  }
  {
    std::ofstream f(dir / "frames.csv");
    f << watcher.csv();
    if (!f) return refuse_field("--out", "cannot write frames.csv");
  }
  const planners::Goal goal_true = planners::goal_at(config.kick.distance, config.kick.angle);
  if (const auto& look = watcher.look()) {
    sim::RobotView view = *look;
    perception::draw_ball(view.ball, &view.image);
    if (view.ball.found) {
      // The predicted ball path towards the aim point the request carries, and the goal look.
      planners::Goal seen = goal_true;
      if (view.goal.found) {
        seen.centre = Eigen::Vector3d(view.goal.centre.x(), view.goal.centre.y(), 0.0);
        seen.normal = view.goal.normal;
      }
      const Eigen::Vector3d target = planners::aim_point(sim::nominal_ball(), seen, planners::ShotType::ground);
      const Eigen::Vector3d ball(view.ball.position.x(), view.ball.position.y(), sim::nominal_ball().radius);
      perception::draw_path({ball, target}, view.camera, {0, 200, 255}, 2, &view.image);
      perception::draw_marker(target, view.goal_camera, {255, 60, 60}, &view.goal_image);
      summary["kick_request"] = {{"ball", {ball.x(), ball.y(), ball.z()}},
                                 {"target", {target.x(), target.y(), target.z()}},
                                 {"frame", "world: the robot's start, x forward"}};
      summary["aim_goal_centre_error_m"] =
          view.goal.found ? (seen.centre - goal_true.centre).head<2>().norm() : std::nan("");
      summary["aim_goal_heading_error_deg"] =
          view.goal.found ? std::acos(std::clamp(seen.normal.dot(goal_true.normal), -1.0, 1.0)) / kDegree
                          : std::nan("");
    }
    perception::draw_goal(view.goal, view.goal_camera, &view.goal_image);
    perception::draw_text("the head camera at the request: detected ball, path to the aim point (cyan)", 8, 18,
                          {255, 255, 255}, &view.image);
    if (!perception::write_png((dir / "aim.png").string(), view.image.view(), &why)) return refuse_field("--out", why);
    if (!perception::write_png((dir / "goal_look.png").string(), view.goal_image.view(), &why)) {
      return refuse_field("--out", why);
    }
    summary["aim_ball_found"] = view.ball.found;
    summary["aim_goal_found"] = view.goal.found;
  }
  summary["outcome"] = std::string(sim::to_string(result.shot.outcome));
  if (!result.shot.error.empty()) summary["error"] = result.shot.error;
  summary["scored"] = result.shot.scored;
  summary["fell"] = result.fell;
  summary["aim_ball_error_m"] = result.shot.ball_offset.head<2>().norm();
  summary["frames"] = watcher.frames;
  summary["frames_detected"] = watcher.detected;
  summary["detection_error_median_m"] = median(watcher.errors);
  summary["filter_error_median_m"] = median(watcher.filter_errors);
  summary["annotated_frames"] = watcher.pngs;
  tree.scenario = "kick";
  tree.robot = config;
  tree.robot.kick.textured = false;
  reports::record_config(&summary, config::run_schema().to_tree(tree));
  {
    std::ofstream f(dir / "summary.json");
    f << summary.dump(2) << '\n';
  }
  std::cout << summary.dump(2) << '\n';
  return result.shot.outcome == sim::Outcome::error ? kExitNoPlan : 0;
}

}  // namespace stoft::cli
