// The biped under the controller in MuJoCo, a few simulated seconds each: standing, walking in
// place and forward, with the simulator's state and with the Kalman filter; the same seed gives
// the same run; and `stoft sim --scenario stand|walk` refuses bad flags and keys, records its
// configuration and reruns from the record.
#include "stoft/sim/locomotion.h"

#include <cmath>

#include <gtest/gtest.h>

#include <cctype>
#include <ostream>

#include <nlohmann/json.hpp>

#include "run_stoft.h"

namespace stoft::sim {
namespace {

using ControllerDefaults = control::ControllerOptions;

LocomotionResult run(const LocomotionConfig& config) {
  std::string why;
  const auto r = run_locomotion(config, nullptr, &why);
  EXPECT_TRUE(r.has_value()) << why;
  return r.value_or(LocomotionResult{});
}

TEST(Locomotion, StandsWithTheMpc) {
  LocomotionConfig c;
  c.scenario = LocomotionScenario::stand;
  c.duration = 2.5;
  c.settle_time = 0.5;
  const LocomotionResult r = run(c);
  EXPECT_FALSE(r.fell);
  EXPECT_NEAR(r.duration, 2.5, 1e-9);
  EXPECT_EQ(r.steps, 0);
  EXPECT_LT(std::abs(r.mean_vx), 0.02);
  EXPECT_LT(std::abs(r.mean_vy), 0.02);
  EXPECT_GT(r.mpc_solve_us.count, 200);  // 100 Hz
}

TEST(Locomotion, StandsOnTheKalmanFilter) {
  LocomotionConfig c;
  c.duration = 2.0;
  c.settle_time = 0.5;
  c.options.controller.estimator.kind = control::EstimatorKind::kf;
  const LocomotionResult r = run(c);
  EXPECT_FALSE(r.fell);
  EXPECT_LT(r.max_estimate_error, 0.02);
}

TEST(Locomotion, WalksInPlaceWithTheScheduledGait) {
  LocomotionConfig c;
  c.scenario = LocomotionScenario::walk;
  c.duration = 3.0;
  c.settle_time = 1.0;
  const LocomotionResult r = run(c);
  EXPECT_FALSE(r.fell);
  const control::GaitOptions& g = c.options.controller.gait;
  EXPECT_GT(r.steps, 6);
  EXPECT_NEAR(r.swing_time, g.swing_duration, 0.002);
  EXPECT_NEAR(r.stance_time, g.stance_duration + g.stance_hold_duration, 0.005);
  EXPECT_NEAR(r.double_support_time,
              0.5 * (g.stance_duration + g.stance_hold_duration - g.swing_duration), 0.003);
  EXPECT_LT(std::abs(r.mean_vx), 0.1);
  EXPECT_LT(std::abs(r.mean_vy), 0.1);
}

TEST(Locomotion, WalksForwardRoughlyAtTheCommand) {
  LocomotionConfig c;
  c.scenario = LocomotionScenario::walk;
  c.vx = 0.3;
  c.duration = 4.0;
  c.settle_time = 2.0;
  const LocomotionResult r = run(c);
  EXPECT_FALSE(r.fell);
  EXPECT_NEAR(r.mean_vx, 0.3, 0.1);
  EXPECT_LT(std::abs(r.mean_vy), 0.1);
}

TEST(Locomotion, SameSeedSameRun) {
  LocomotionConfig c;
  c.scenario = LocomotionScenario::walk;
  c.duration = 1.0;
  c.settle_time = 0.5;
  c.seed = 5;
  c.options.controller.estimator.kind = control::EstimatorKind::kf;
  const LocomotionResult a = run(c), b = run(c);
  EXPECT_EQ(a.mean_vx, b.mean_vx);
  EXPECT_EQ(a.mean_vy, b.mean_vy);
  EXPECT_EQ(a.max_estimate_error, b.max_estimate_error);
}

TEST(Locomotion, TakesPushesWhileWalkingInPlace) {
  LocomotionConfig c;
  c.scenario = LocomotionScenario::walk;
  c.duration = 4.0;
  c.settle_time = 1.0;
  c.push = PushSpec{60.0, 0.1, 1.0};
  const LocomotionResult r = run(c);
  EXPECT_FALSE(r.fell);
  EXPECT_EQ(r.pushes, 3);  // at 1, 2 and 3 s
}

// The MPC every tick (`--mpc-rate 1000`): the same pushes are taken, and the response is
// measured (a tilt that comes back below recovery_tilt between pushes).
TEST(Locomotion, TakesPushesWithTheMpcEveryTick) {
  LocomotionConfig c;
  c.scenario = LocomotionScenario::walk;
  c.duration = 3.0;
  c.settle_time = 1.0;
  c.push = PushSpec{60.0, 0.1, 1.0};
  c.options.controller.mpc_every = 1;
  const LocomotionResult r = run(c);
  EXPECT_FALSE(r.fell);
  EXPECT_EQ(r.pushes, 2);
  EXPECT_GT(r.mpc_solve_us.count, 2900);  // every tick
  EXPECT_EQ(r.mpc_failures, 0);
  EXPECT_GT(r.push_peak_tilt, 0.0);
  EXPECT_LE(r.push_peak_tilt, r.max_tilt);
  EXPECT_GT(r.push_recovery_mean, 0.0);
  EXPECT_LE(r.push_recovery_mean, r.push_recovery_max);
  EXPECT_LE(r.push_recovery_max, 1.0 + 1e-9);
}

// A standing robot pushed harder than its feet's wrenches can absorb in double support steps in
// place (ControllerOptions::balance_step_speed) and stays up; without the step the same push
// topples it, and a push the feet absorb takes no step.
TEST(Locomotion, StandingRobotStepsToCatchAHardPush) {
  LocomotionConfig c;
  c.scenario = LocomotionScenario::stand;
  c.duration = 3.4;
  c.push = PushSpec{200.0, 0.1, 2.0};
  const LocomotionResult stepped = run(c);
  EXPECT_EQ(stepped.pushes, 1);
  EXPECT_FALSE(stepped.fell);
  EXPECT_GE(stepped.steps, 1);
  c.options.controller.balance_step_speed = 0.0;
  const LocomotionResult stood = run(c);
  EXPECT_TRUE(stood.fell) << "the push is one the standing robot cannot take without a step";
  EXPECT_EQ(stood.steps, 0);
  c.options.controller.balance_step_speed = ControllerDefaults().balance_step_speed;
  c.push.force = 100.0;
  const LocomotionResult light = run(c);
  EXPECT_FALSE(light.fell);
  EXPECT_EQ(light.steps, 0);
}

TEST(LocomotionConfig, ValidateNamesTheField) {
  LocomotionConfig c;
  std::string why;
  EXPECT_TRUE(c.validate(&why)) << why;
  c.duration = -1.0;
  EXPECT_FALSE(c.validate(&why));
  EXPECT_NE(why.find("duration"), std::string::npos);
  c = LocomotionConfig{};
  c.push = PushSpec{60.0, 0.5, 0.2};
  EXPECT_FALSE(c.validate(&why));
  EXPECT_NE(why.find("push.period"), std::string::npos);
}

struct BadFlag {
  std::vector<std::string> args;
  std::string field;
};
// For gtest's listing: the command line of the case.
void PrintTo(const BadFlag& flag, std::ostream* os) {
  *os << "stoft sim";
  for (const std::string& a : flag.args) *os << ' ' << a;
}

class LocomotionBadFlag : public ::testing::TestWithParam<BadFlag> {};

TEST_P(LocomotionBadFlag, ExitsTwoWithOneLineNamingTheFlag) {
  std::vector<std::string> args = {"sim"};
  args.insert(args.end(), GetParam().args.begin(), GetParam().args.end());
  const testing::RunResult r = testing::run_stoft(args);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err_lines(), 1) << r.err;
  EXPECT_NE(r.err.find(GetParam().field), std::string::npos) << r.err;
}

INSTANTIATE_TEST_SUITE_P(
    Flags, LocomotionBadFlag,
    ::testing::Values(BadFlag{{"--scenario", "run"}, "--scenario"},
                      BadFlag{{"--scenario", "walk", "--vx", "fast"}, "--vx"},
                      BadFlag{{"--scenario", "walk", "--vy", "nan"}, "--vy"},
                      BadFlag{{"--scenario", "stand", "--vx", "0.2"}, "--vx"},
                      BadFlag{{"--scenario", "walk", "--yaw-rate", "1,2"}, "--yaw-rate"},
                      BadFlag{{"--scenario", "walk", "--duration", "0"}, "--duration"},
                      BadFlag{{"--scenario", "walk", "--seed", "-3"}, "--seed"},
                      BadFlag{{"--scenario", "walk", "--push", "60,0.1"}, "--push"},
                      BadFlag{{"--scenario", "walk", "--push", "60,0.5,0.2"}, "--push"},
                      BadFlag{{"--scenario", "stand", "--mpc-rate", "300"}, "--mpc-rate"},
                      BadFlag{{"--scenario", "stand", "--mpc-rate", "2000"}, "--mpc-rate"},
                      BadFlag{{"--scenario", "walk", "--mpc-rate", "fast"}, "--mpc-rate"},
                      BadFlag{{"--scenario", "walk", "--estimator", "magic"}, "--estimator"},
                      BadFlag{{"--scenario", "walk", "--qp", "osqp"}, "--qp"},
                      BadFlag{{"--scenario", "walk", "--swing", "spline"}, "--swing"},
                      BadFlag{{"--scenario", "walk", "--angle", "10"}, "--angle"},
                      BadFlag{{"--scenario", "foot-kick", "--angle", "0", "--vx", "1"}, "--vx"},
                      BadFlag{{"--scenario", "walk", "--log", "/nonexistent/dir/x.csv"}, "--log"},
                      // The configuration tree (config/tables.h's locomotion_table()).
                      BadFlag{{"--scenario", "walk", "--set", "command.vz=1"}, "command.vz: unknown key"},
                      BadFlag{{"--scenario", "stand", "--set", "command.vx=0.2"}, "command.vx"},
                      BadFlag{{"--scenario", "walk", "--set", "mpc.qp.backend=osqp"}, "mpc.qp.backend"},
                      BadFlag{{"--scenario", "walk", "--set", "push.force=60"}, "push.duration"},
                      BadFlag{{"--scenario", "walk", "--config", "/nonexistent/walk.yaml"}, "--config"},
                      BadFlag{{"--scenario", "hil", "--set", "runtime.loop.rate_hzz=500"}, "runtime.loop.rate_hzz"},
                      BadFlag{{"--scenario", "hil", "--set", "runtime.udp.robot_port=80"}, "runtime.udp.robot_port"}),
    [](const ::testing::TestParamInfo<BadFlag>& info) {
      // The case's index and the flag it is about: "3_vx".
      std::string name = std::to_string(info.index) + "_";
      for (const char c : info.param.field) {
        if (std::isalnum(static_cast<unsigned char>(c)) != 0) name += c;
      }
      return name;
    });

TEST(LocomotionCommand, PrintsTheReportAndClipsAnExcessiveCommand) {
  const testing::RunResult r = testing::run_stoft(
      {"sim", "--scenario", "walk", "--vx", "5", "--duration", "0.5"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* field : {"\"scenario\"", "\"fell\"", "\"mean_vx\"", "\"mean_vy\"",
                            "\"mean_yaw_rate\"", "\"mpc_solve_us\"", "\"median\"", "\"p99\"",
                            "\"realtime_factor\"", "\"swing_time\"", "\"stance_time\"",
                            "\"double_support_time\"", "command clipped"}) {
    EXPECT_NE(r.out.find(field), std::string::npos) << field << "\n" << r.out;
  }
}

// The printed JSON records the effective tree (flags over --set over the defaults), and
// `--scenario walk --config` on that JSON runs the same episode again.
TEST(LocomotionCommand, RecordsItsConfigurationAndRerunsFromIt) {
  const testing::RunResult r = testing::run_stoft(
      {"sim", "--scenario", "walk", "--set", "scenario.duration=5", "--set", "command.vx=0.3", "--set",
       "controller.swing_height=0.08", "--set", "scenario.estimator=kf", "--duration", "0.6", "--seed", "3"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json first = nlohmann::json::parse(r.out);
  const nlohmann::json& config = first.at("config");
  EXPECT_EQ(config.at("scenario").at("duration"), 0.6);  // --duration over --set
  EXPECT_EQ(config.at("scenario").at("seed"), 3);
  EXPECT_EQ(config.at("scenario").at("estimator"), "kf");
  EXPECT_EQ(config.at("command").at("vx"), 0.3);
  EXPECT_EQ(config.at("controller").at("swing_height"), 0.08);
  EXPECT_EQ(first.at("estimator"), "kf");
  EXPECT_EQ(first.at("duration"), 0.6);

  const std::string record = testing::write_file("walk-record.json", r.out);
  const testing::RunResult again = testing::run_stoft({"sim", "--scenario", "walk", "--config", record});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const nlohmann::json second = nlohmann::json::parse(again.out);
  EXPECT_EQ(second.at("config"), config);
  // The same episode; the solve times and the real-time factor are the machine's.
  for (const char* field : {"duration", "fell", "command", "mean_vx", "mean_vy", "gait", "max_tilt_deg",
                            "max_position_estimate_error", "seed", "torque_clipped_ticks"}) {
    EXPECT_EQ(second.at(field), first.at(field)) << field;
  }
}

}  // namespace
}  // namespace stoft::sim
