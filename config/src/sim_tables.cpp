// Schema tables of sim/ (the noise, the contact, the lab's episode, the whole robot's episode),
// which hold the tables of the layers below. The tree they make:
//   angle, scenario.*            the shot and the episode's settings
//   planner.*, limits.*          the swing (SwingSpec), solver.* its solve
//   ball.*, noise.*, contact.*   the ball the planner assumes, its noise, the sim's contact
//   strategy.*, placement.*, baseline.*
//   perception.*                 where the kick takes the ball and goal from (the camera's)
//   robot.*, controller.*, mpc.* the whole robot (scenario kick)
// and, apart, the standing and walking robot's (stoft sim --scenario stand|walk, which the
// flag alone chooses: the tree has no scenario.name):
//   scenario.*, command.*, push.*, sensor_noise.*, scene.*, controller.*, mpc.*

#include <cmath>
#include <filesystem>
#include <numbers>

#include "stoft/config/tables.h"

namespace stoft::config {

using namespace stoft::sim;

const Table<NoiseParams>& noise_table() {
  // NoiseParams::validate names its fields as noise.*: FootKickConfig's check runs it.
  static const Table<NoiseParams> t = [] {
    Table<NoiseParams> t;
    t.boolean("enabled", &NoiseParams::enabled, "draw the noise below per episode (false: none)");
    t.number("ball_position_sigma", &NoiseParams::ball_position_sigma, "m", 0.0, 0.05,
             "ball position error per horizontal axis (normal, truncated at 3 sigma)");
    t.number("restitution_spread", &NoiseParams::restitution_spread, "", 0.0, 1.0,
             "restitution uniform in nominal +- this");
    t.number("rolling_spread", &NoiseParams::rolling_spread, "", 0.0, 1.0,
             "rolling deceleration uniform in nominal * (1 +- this)", false, true);
    t.number("sliding_friction_lo", &NoiseParams::sliding_friction_lo, "", 0.0, 5.0,
             "ball-grass sliding friction, lower end of its uniform draw");
    t.number("sliding_friction_hi", &NoiseParams::sliding_friction_hi, "", 0.0, 5.0,
             "ball-grass sliding friction, upper end of its uniform draw");
    return t;
  }();
  return t;
}

const Table<ContactParams>& contact_table() {
  static const Table<ContactParams> t = [] {
    Table<ContactParams> t;
    t.number("stiffness", &ContactParams::stiffness, "1/s^2", 1e2, 1e7,
             "ball contact stiffness (the damping follows from the restitution)");
    t.number("ground_sliding_friction", &ContactParams::ground_sliding_friction, "", 0.0, 5.0,
             "ball on grass, nominal sliding friction");
    t.number("ground_torsional_friction", &ContactParams::ground_torsional_friction, "", 0.0, 1.0,
             "ball on grass, torsional friction");
    t.number("foot_friction", &ContactParams::foot_friction, "", 0.0, 5.0, "shoe on ball friction");
    t.number("post_restitution", &ContactParams::post_restitution, "", 0.0, 1.0,
             "ball off a goal post or the bar", false, true);
    return t;
  }();
  return t;
}

const Table<FootKickConfig>& foot_kick_table() {
  static const Table<FootKickConfig> t = [] {
    Table<FootKickConfig> t;
    constexpr double kDeg = 180.0 / std::numbers::pi;
    t.add(KeyInfo{"angle", Kind::number, "deg", -90.0, 90.0, false, false, {},
                  "goal direction from the robot's heading, positive left (a sweep's grid key)"},
          // Degrees rounded to 1e-9, so that 30 reads back as 30 and not 30.000000000000004.
          [kDeg](const FootKickConfig& c) { return Json(std::round(c.angle * kDeg * 1e9) / 1e9); },
          [](FootKickConfig& c, const Json& v) { c.angle = v.get<double>() * std::numbers::pi / 180.0; });
    t.number("scenario.distance", &FootKickConfig::distance, "m", 0.0, 50.0, "ball to goal centre", true);
    t.number("scenario.arrival_speed", &FootKickConfig::arrival_speed, "m/s", 0.0, 20.0,
             "ball speed the shot asks for at the goal line", true);
    t.number("scenario.baseline_kick_speed", &FootKickConfig::baseline_kick_speed, "m/s", 0.0, 20.0,
             "the baseline's fixed straight kick speed", true);
    t.number("scenario.timestep", &FootKickConfig::timestep, "s", 0.0, 0.002, "physics timestep", true);
    t.number("scenario.settle_time", &FootKickConfig::settle_time, "s", 0.0, 10.0,
             "the ball rests on the grass this long before the swing");
    t.number("scenario.timeout", &FootKickConfig::timeout, "s", 0.0, 600.0,
             "episode end after the swing starts", true);
    t.number("scenario.rest_speed", &FootKickConfig::rest_speed, "m/s", 0.0, 10.0,
             "the ball is at rest below this speed", true);
    // stoft sim's planner and episode seed, so that its record reruns it; a sweep runs each
    // of sweep.planners and derives each episode's seed.
    t.choice<KickPlannerKind>(
        "scenario.planner", &FootKickConfig::planner, {"stoft", "baseline"},
        [](KickPlannerKind k) { return std::string(planners::to_string(k)); },
        [](const std::string& s) { return *planners::kick_planner_from_string(s); },
        "the episode's kick planner (stoft sim --planner); a sweep runs each of sweep.planners");
    t.add(KeyInfo{"scenario.seed", Kind::integer, "", 0, 9007199254740992.0, false, false, {},
                  "the episode's seed (stoft sim --seed); a sweep derives each one's from sweep.seed"},
          [](const FootKickConfig& c) { return Json(c.seed); },
          [](FootKickConfig& c, const Json& v) { c.seed = v.get<std::uint64_t>(); });
    // planner.* and limits.* are both fields of the swing spec.
    Table<planners::SwingSpec> swing;
    for (const auto& k : swing_table().keys()) {
      KeyInfo info = k.info;
      info.name = "planner." + info.name;
      swing.add(std::move(info), k.get, k.set);
    }
    swing.mount("limits", &planners::SwingSpec::limits, limits_table());
    t.mount("", &FootKickConfig::swing, swing);
    t.mount("solver", &FootKickConfig::solver, solver_table());
    t.mount("ball", &FootKickConfig::ball, ball_table());
    t.mount("noise", &FootKickConfig::noise, noise_table());
    t.mount("contact", &FootKickConfig::contact, contact_table());
    t.mount("strategy", &FootKickConfig::strategy, strategy_table());
    t.mount("placement", &FootKickConfig::placement, placement_table());
    t.mount("baseline", &FootKickConfig::baseline, baseline_table());
    t.mount("perception", &FootKickConfig::perception, perception_table());
    t.check([](const FootKickConfig& c, std::string* why) { return c.validate(why); },
            {{"distance", "scenario.distance"},
             {"arrival_speed", "scenario.arrival_speed"},
             {"baseline_kick_speed", "scenario.baseline_kick_speed"},
             {"timestep", "scenario.timestep"},
             {"settle_time", "scenario.settle_time"},
             {"timeout", "scenario.timeout"},
             {"rest_speed", "scenario.rest_speed"}});
    // The kick chain's own check (the swing's foot radius and floor).
    t.check([](const FootKickConfig& c, std::string* why) { return c.chain_options().validate(why); },
            {{"swing:", "planner:"}});
    return t;
  }();
  return t;
}

const Table<RobotKickConfig>& robot_kick_table() {
  static const Table<RobotKickConfig> t = [] {
    Table<RobotKickConfig> t;
    t.mount("", &RobotKickConfig::kick, foot_kick_table());
    t.choice<KickApproach>(
        "robot.approach", &RobotKickConfig::approach, {"stand", "walk"},
        [](KickApproach a) { return std::string(to_string(a)); },
        [](const std::string& s) { return *kick_approach_from_string(s); },
        "stand: starts at its stance; walk: walks up to the ball");
    t.choice<control::EstimatorKind>(
        "robot.estimator", &RobotKickConfig::estimator, {"truth", "kf"},
        [](control::EstimatorKind k) { return std::string(control::to_string(k)); },
        [](const std::string& s) { return *control::estimator_from_string(s); },
        "truth, or kf (IMU + encoders through the Kalman filter)");
    t.number("robot.placement_spread", &RobotKickConfig::placement_spread, "m", 0.0, 0.1,
             "ball placed uniformly within +- this of its spot per horizontal axis");
    t.number("robot.approach_distance", &RobotKickConfig::approach_distance, "m", 0.0, 5.0,
             "walk approach: starts this far behind its stance");
    t.number("robot.approach_speed", &RobotKickConfig::approach_speed, "m/s", 0.0, 2.0,
             "walk approach: walking speed before the kick", true);
    // The robot's kick chain (control::RobotKickChain), keys under robot.* as its other settings.
    Table<control::RobotKickChain> chain;
    chain.number("robot.rho", &control::RobotKickChain::rho, "1/s", 0.0, planners::kMaxWeight,
                 "the robot's swing time weight (over planner.rho)", true);
    chain.number("robot.t_max", &control::RobotKickChain::t_max, "s", 0.0, planners::kMaxDurationLimit,
                 "the robot's bound on each swing segment (over limits.t_max)", true);
    chain.number("robot.a_max", &control::RobotKickChain::a_max, "m/s^2", 0.0,
                 planners::kMaxAccelerationLimit, "the robot's swing acceleration limit (0: limits.a_max)");
    chain.number("robot.toe_kick_point_x", &control::RobotKickChain::toe_kick_point_x, "m", -1.0, 1.0,
                 "toe kick point ahead of the hip (over placement.toe_kick_point_x)");
    chain.number("robot.inside_kick_point_x", &control::RobotKickChain::inside_kick_point_x, "m", -1.0,
                 1.0, "inside kick point ahead of the hip (over placement.inside_kick_point_x)");
    chain.number("robot.ball_ahead", &control::RobotKickChain::ball_ahead, "m", 0.0, 1.0,
                 "toe kicks: ball centre this far ahead of the hip when > 0");
    chain.number("robot.foot_mass", &control::RobotKickChain::foot_mass, "kg", 0.0, 100.0,
                 "effective mass of the striking foot");
    chain.number("robot.baseline_kick_speed", &control::RobotKickChain::baseline_kick_speed, "m/s", 0.0,
                 20.0, "the baseline's straight kick on the robot", true);
    chain.number("robot.baseline_set_down", &control::RobotKickChain::baseline_set_down, "s", 0.0, 10.0,
                 "the robot's baseline: its set-down's duration", true);
    chain.number("robot.baseline_windup", &control::RobotKickChain::baseline_windup, "s", 0.0, 10.0,
                 "the robot's baseline: its wind-up's duration", true);
    t.mount("", &RobotKickConfig::chain, chain);
    t.number("robot.impact_speed", &RobotKickConfig::impact_speed, "m/s", 0.0, 20.0,
             "foot speed at impact the request asks for (0: the shot's)");
    t.choice<std::optional<planners::KickStyle>>(
        "robot.style", &RobotKickConfig::style, {"strategy", "toe", "inside"},
        [](std::optional<planners::KickStyle> s) {
          return s ? std::string(planners::to_string(*s)) : std::string("strategy");
        },
        [](const std::string& s) -> std::optional<planners::KickStyle> {
          if (s == "strategy") return std::nullopt;
          return s == "toe" ? planners::KickStyle::toe : planners::KickStyle::inside;
        },
        "the kick style the request asks for (stoft sim --style; strategy: the strategy's choice)");
    t.number("robot.settle_time", &RobotKickConfig::settle_time, "s", 0.0, 60.0,
             "standing before the kick request");
    t.number("robot.stand_after", &RobotKickConfig::stand_after, "s", 0.0, 60.0,
             "the robot must stand this long after the kick");
    t.number("robot.timeout", &RobotKickConfig::timeout, "s", 0.0, 600.0, "simulated time in all", true);
    t.mount("", &RobotKickConfig::options, biped_controller_table());
    std::vector<std::pair<std::string, std::string>> renames;
    for (const char* field : {"placement_spread", "start_offset", "approach_distance", "approach_speed",
                              "impact_speed", "settle_time", "stand_after", "timeout"}) {
      renames.emplace_back(std::string(field) + ":", "robot." + std::string(field) + ":");
    }
    // RobotKickConfig::validate names the chain's fields "chain.<field>".
    renames.emplace_back("chain.", "robot.");
    t.check([](const RobotKickConfig& c, std::string* why) { return c.validate(why); }, renames);
    return t;
  }();
  return t;
}

const Table<LocomotionConfig>& locomotion_table() {
  static const Table<LocomotionConfig> t = [] {
    using C = LocomotionConfig;
    constexpr double kDeg = std::numbers::pi / 180.0;
    Table<C> t;
    t.number("scenario.duration", &C::duration, "s", 0.0, 3600.0, "simulated time", true);
    t.add(KeyInfo{"scenario.seed", Kind::integer, "", 0, 9007199254740992.0, false, false, {},
                  "seed of the kf's sensor noise draws"},
          [](const C& c) { return Json(c.seed); },
          [](C& c, const Json& v) { c.seed = v.get<std::uint64_t>(); });
    t.add(KeyInfo{"scenario.estimator", Kind::choice, "", -kUnbounded, kUnbounded, false, false,
                  {"truth", "kf"}, "truth, or kf (IMU + encoders through the Kalman filter)"},
          [](const C& c) { return Json(std::string(control::to_string(c.options.controller.estimator.kind))); },
          [](C& c, const Json& v) {
            c.options.controller.estimator.kind = *control::estimator_from_string(v.get<std::string>());
          });
    t.number("scenario.settle_time", &C::settle_time, "s", 0.0, 3600.0,
             "the mean velocities leave out this much of the start");
    t.number("scenario.fall_height_fraction", &C::fall_height_fraction, "", 0.0, 1.0,
             "fell: the base below this fraction of its starting height", true, true);
    // In degrees, rounded to 1e-9 on the way out so that 45 reads back as 45.
    t.add(KeyInfo{"scenario.max_tilt", Kind::number, "deg", 0.0, 90.0, true, false, {},
                  "fell: the trunk tilted past this"},
          [kDeg](const C& c) { return Json(std::round(c.max_tilt / kDeg * 1e9) / 1e9); },
          [kDeg](C& c, const Json& v) { c.max_tilt = v.get<double>() * kDeg; });
    t.number("scenario.recovery_tilt", &C::recovery_tilt, "rad", 0.0, std::numbers::pi / 2.0,
             "a push is recovered once the trunk's tilt stays below this until the next push", true);
    t.number("command.vx", &C::vx, "m/s", -10.0, 10.0, "walk: forward speed (heading frame; clipped to the gait's reach)");
    t.number("command.vy", &C::vy, "m/s", -10.0, 10.0, "walk: sideways speed, positive left");
    t.number("command.yaw_rate", &C::yaw_rate, "rad/s", -10.0, 10.0, "walk: turning rate, positive left");
    Table<PushSpec> push;
    push.number("force", &PushSpec::force, "N", 0.0, 2000.0, "horizontal push on the trunk (0: none)");
    push.number("duration", &PushSpec::duration, "s", 0.0, 60.0, "each push lasts this long");
    push.number("period", &PushSpec::period, "s", 0.0, 3600.0, "a push starts every this many seconds");
    t.mount("push", &C::push, push);
    Table<SensorNoise> noise;
    noise.number("gyro", &SensorNoise::gyro, "rad/s", 0.0, 10.0, "kf's inputs: gyro noise per sample (sigma)");
    noise.number("accelerometer", &SensorNoise::accelerometer, "m/s^2", 0.0, 100.0,
                 "kf's inputs: accelerometer noise per sample (sigma)");
    noise.number("encoder", &SensorNoise::encoder, "rad", 0.0, 1.0, "kf's inputs: joint angle noise (sigma)");
    noise.number("encoder_rate", &SensorNoise::encoder_rate, "rad/s", 0.0, 100.0,
                 "kf's inputs: joint rate noise (sigma)");
    t.mount("sensor_noise", &C::noise, noise);
    Table<BipedSceneSpec> scene;
    // "" stands for the committed biped, so that a record names no machine's asset path.
    scene.add(KeyInfo{"urdf", Kind::text, "", -kUnbounded, kUnbounded, false, false, {},
                      "the robot description ('': the committed PEARL-like biped)"},
              [](const BipedSceneSpec& s) {
                return Json(s.urdf_path == model::default_urdf_path() ? std::string() : s.urdf_path);
              },
              [](BipedSceneSpec& s, const Json& v) {
                const std::string path = v.get<std::string>();
                s.urdf_path = path.empty() ? model::default_urdf_path() : path;
              });
    scene.number("ground_friction", &BipedSceneSpec::ground_friction, "", 0.0, 5.0,
                 "sliding friction of the ground and the robot's geoms", true);
    scene.number("contact_timeconst", &BipedSceneSpec::contact_timeconst, "s", 0.002, 1.0,
                 "time constant of the robot-ground contact (MuJoCo solref, damping ratio 1)");
    scene.number("joint_armature", &BipedSceneSpec::joint_armature, "kg m^2", 0.0, 1.0,
                 "reflected rotor inertia added to every leg joint");
    scene.number("stand_hip_height", &BipedSceneSpec::stand_hip_height, "m", 0.0, 2.0,
                 "hip height of the starting stand pose", true);
    scene.check([](const BipedSceneSpec& s, std::string* why) {
      std::error_code ec;
      if (std::filesystem::is_regular_file(s.urdf_path, ec)) return true;
      if (why) *why = "urdf: no such file '" + s.urdf_path + "'";
      return false;
    });
    t.mount("scene", &C::scene, scene);
    t.mount("", &C::options, biped_controller_table());
    // The episode's own check (push, sensor noise, scene and the rest), its fields renamed into
    // the tree's keys; push.* messages are named so already.
    t.check([](const C& c, std::string* why) { return c.validate(why); },
            {{"noise:", "sensor_noise:"},
             {"urdf_path", "scene.urdf:"},
             {"ground_friction", "scene.ground_friction:"},
             {"contact_timeconst", "scene.contact_timeconst:"},
             {"joint_armature", "scene.joint_armature:"},
             {"stand_hip_height", "scene.stand_hip_height:"},
             {"duration:", "scenario.duration:"},
             {"settle_time:", "scenario.settle_time:"},
             {"recovery_tilt:", "scenario.recovery_tilt:"}});
    return t;
  }();
  return t;
}

}  // namespace stoft::config
