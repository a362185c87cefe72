// The whole robot's head camera at the kick request (sim::look_from_robot, the look the kick is
// planned from with --perception camera): the ball at the kick point must be seen whole, with
// margin, and localized. The bare 45 deg mount put it in the image's lowest rows, where the
// placement noise of the sweep's episode 1 (angle -90, trial 1, seed 1) cut it off: "the head
// camera sees no ball".

#include <gtest/gtest.h>

#include <optional>
#include <thread>
#include <vector>

#include "stoft/model/description.h"
#include "stoft/model/camera.h"
#include "stoft/sim/biped.h"
#include "stoft/planners/kick.h"
#include "stoft/sim/render.h"
#include "stoft/sim/robot_kick.h"
#include "stoft/sim/robot_perception.h"
#include "stoft/sim/random.h"

namespace stoft::sim {
namespace {

// Makes the episode's own look at the request time (what the episode plans from).
class RequestLook : public EpisodeObserver {
 public:
  explicit RequestLook(const RobotKickConfig& config) : config_(config) {}
  void step(const mjModel& m, const mjData& d, const EpisodeSample& s) override {
    if (look_ || s.t + 1e-9 < config_.settle_time) return;
    SceneSpec world;
    world.ball = nominal_ball();
    world.contact = config_.kick.contact;
    world.ball_centre = s.ball;
    world.goal = planners::goal_at(config_.kick.distance, config_.kick.angle);
    RobotView view;
    std::string why;
    EXPECT_TRUE(look_from_robot(m, d, world, config_.kick.angle, config_.kick.perception,
                                derive_seed(config_.kick.seed, {0x63616d}), &view, &why))
        << why;
    look_ = std::move(view);
    ball_ = s.ball;
  }
  void finish(const mjModel&, const mjData&) override {}
  std::optional<RobotView> look_;
  Eigen::Vector3d ball_ = Eigen::Vector3d::Zero();

 private:
  const RobotKickConfig& config_;
};

void expect_ball_seen(double angle_deg, std::uint64_t seed) {
  std::string why;
  {
    ModelPtr probe = compile_mjcf(
        "<mujoco><visual><global offwidth=\"64\" offheight=\"48\"/></visual><worldbody/></mujoco>", &why);
    ASSERT_TRUE(probe) << why;
    if (!OffscreenRenderer::create(*probe, &why)) GTEST_SKIP() << "no EGL here: " << why;
  }
  RobotKickConfig config;
  config.kick.angle = angle_deg * 3.14159265358979323846 / 180.0;
  config.kick.seed = seed;
  config.kick.perception.mode = Perception::camera;
  // Only the standing before the request and the look: the kick itself is not simulated.
  config.timeout = config.settle_time + 0.01;
  RequestLook look(config);
  MjcfCompiler compiler;
  const RobotKickResult r = run_robot_kick(config, compiler, nullptr, {}, &look);
  EXPECT_NE(r.shot.outcome, Outcome::error) << r.shot.error;
  ASSERT_TRUE(look.look_.has_value());
  const RobotView& v = *look.look_;
  ASSERT_TRUE(v.ball.found) << "angle " << angle_deg;
  // The whole ball and another radius of margin inside the frame.
  const double r_px = v.ball.radius_px;
  EXPECT_GE(v.ball.centre.y() - 2.0 * r_px, 0.0);
  EXPECT_LE(v.ball.centre.y() + 2.0 * r_px, v.image.height);
  EXPECT_GE(v.ball.centre.x() - 2.0 * r_px, 0.0);
  EXPECT_LE(v.ball.centre.x() + 2.0 * r_px, v.image.width);
  EXPECT_LT((v.ball.position - look.ball_).head<2>().norm(), 0.01);
  EXPECT_TRUE(v.goal.found);
}

TEST(RobotCamera, SeesTheBallOfTheSweepsFailedEpisode) {
  // stoft sweep --scenario kick --angles -90:90:45 --trials 2 --seed 1: episode 1's seed.
  expect_ball_seen(-90.0, derive_seed(1, {0, 1, 0}));
}

TEST(RobotCamera, SeesTheBallForAKickToTheLeft) { expect_ball_seen(45.0, derive_seed(1, {3, 0, 0})); }

// The looks make and release the process's EGL display: two threads looking at once (a robot
// sweep on --jobs 2) released it under each other and crashed (without the looks' lock this
// test crashed in 1 of 3 runs). They now take turns.
TEST(RobotCamera, LooksFromTwoThreadsAtOnce) {
  std::string why;
  {
    ModelPtr probe = compile_mjcf(
        "<mujoco><visual><global offwidth=\"64\" offheight=\"48\"/></visual><worldbody/></mujoco>", &why);
    ASSERT_TRUE(probe) << why;
    if (!OffscreenRenderer::create(*probe, &why)) GTEST_SKIP() << "no EGL here: " << why;
  }
  const auto robot = model::RobotDescription::load_file(model::default_urdf_path(), &why);
  ASSERT_TRUE(robot) << why;
  auto sim = BipedSim::create(*robot, BipedSceneSpec{}, &why);
  ASSERT_TRUE(sim) << why;
  sim->set_standing_pose(BipedSceneSpec{}.stand_hip_height);
  mj_forward(&sim->mutable_model(), &sim->data());
  SceneSpec world;
  world.ball = nominal_ball();
  world.goal = planners::goal_at(3.0, 0.0);
  PerceptionConfig config;
  config.mode = Perception::camera;
  std::vector<int> looked(2, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&, t] {
      for (int k = 0; k < 3; ++k) {
        RobotView view;
        std::string error;
        if (look_from_robot(sim->model(), sim->data(), world, 0.0, config, 7, &view, &error) &&
            view.image.rgb.size() == static_cast<std::size_t>(3 * view.image.width * view.image.height) &&
            !view.goal_image.rgb.empty()) {
          ++looked[static_cast<std::size_t>(t)];
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(looked[0], 3);
  EXPECT_EQ(looked[1], 3);
}

}  // namespace
}  // namespace stoft::sim
