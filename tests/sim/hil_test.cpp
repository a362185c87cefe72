// A few seconds of closed loop over the UDP transport: stoft-runtime's library loop drives the
// emulated robot of sim/hil.h (two threads of this process, the same frames as two processes),
// the robot stands, no command leaves the limits, and the runtime's loop allocates nothing once
// started. This binary interposes the C allocator (as tests/unit/control/no_allocation_test.cpp)
// and counts the calls made by the runtime's thread while armed.
//
// The machine running the suite is shared and loaded, so the config's watchdog is widened to
// 100 ms here: the test is about the closed loop, safety_test about the watchdog's timing.

#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <cstddef>
#include <fstream>
#include <sstream>
#include <thread>

#include "stoft/runtime/operator.h"
#include "stoft/runtime/runtime.h"
#include "stoft/sim/hil.h"
// Last: its malloc and friends are defined after every header has declared them.
#include "common/allocation_hook.h"

namespace {
thread_local bool armed = false;
std::atomic<long> allocations{0};
void count() {
  if (armed) allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

// Every allocation the binary makes passes here (common/allocation_hook.h).
void stoft_test_on_allocation() { count(); }

namespace stoft {
namespace {

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// The committed config on ports of this process's own (so parallel runs do not meet), with
// a loaded machine's watchdog and start-up allowance.
runtime::RuntimeConfig test_config() {
  const std::string dir = std::string(STOFT_SOURCE_DIR) + "/runtime/config";
  std::ifstream in(dir + "/pearl.yaml");
  std::ostringstream s;
  s << in.rdbuf();
  const int base = 20000 + static_cast<int>(::getpid() % 4000) * 10;
  std::string text = s.str();
  text = replace(text, "runtime_port: 47310", "runtime_port: " + std::to_string(base));
  text = replace(text, "robot_port: 47320", "robot_port: " + std::to_string(base + 2));
  text = replace(text, "port: 47330", "port: " + std::to_string(base + 4));
  text = replace(text, "port: 47340", "port: " + std::to_string(base + 5));
  text = replace(text, "watchdog_ms: 5", "watchdog_ms: 100");
  text = replace(text, "enable_timeout_s: 1.0", "enable_timeout_s: 10.0");
  std::string why;
  auto config = runtime::parse_config(text, dir, &why);
  EXPECT_TRUE(config) << why;
  return config.value_or(runtime::RuntimeConfig{});
}

// The emulated robot of sim/hil.h on a thread of its own, started at construction and joined
// by join() (or the destructor), which ends when the runtime leaves motor mode or at
// `duration`.
class Emulator {
 public:
  Emulator(const runtime::RuntimeConfig& robot, double duration) {
    sim::HilConfig hil;
    hil.robot = robot;
    hil.duration = duration;
    hil.realtime = false;
    thread_ = std::thread([this, hil] { result = sim::run_hil(hil, nullptr, &why); });
  }
  Emulator(const Emulator&) = delete;
  Emulator& operator=(const Emulator&) = delete;
  ~Emulator() { join(); }
  void join() {
    if (thread_.joinable()) thread_.join();
  }

  std::optional<sim::HilResult> result;
  std::string why;

 private:
  std::thread thread_;
};

// A runtime of the test's own: normal priority, no operator port, `duration` s (0: until it
// stops itself).
runtime::RuntimeOptions test_options(double duration) {
  runtime::RuntimeOptions options;
  options.duration = duration;
  options.realtime = false;
  options.operator_port = false;
  return options;
}

TEST(Hil, RuntimeStandsTheEmulatedRobotOverUdp) {
  const runtime::RuntimeConfig robot = test_config();
  Emulator emulator(robot, 30.0);  // ends earlier: when the runtime leaves motor mode
  runtime::RuntimeOptions options = test_options(4.0);
  // The MPC thread is counted from its first instruction: it allocates nothing at all.
  options.mpc_thread_init = [] { armed = true; };
  std::string why;
  auto rt = runtime::Runtime::create(robot, options, &why);
  ASSERT_TRUE(rt) << why;
  const bool started = rt->start(&why);
  if (started) {
    allocations = 0;
    armed = true;
    rt->run(nullptr);
    armed = false;
  }
  emulator.join();
  ASSERT_TRUE(started) << why;
  ASSERT_TRUE(emulator.result) << emulator.why;

  const runtime::RuntimeReport r = rt->report();
  EXPECT_EQ(allocations.load(), 0);
  EXPECT_TRUE(r.mpc_thread);
  EXPECT_GT(r.mpc.solves, 100);  // the MPC thread solved (100 Hz) while it was counted
  EXPECT_GE(r.stand_up_done, 0.0);
  EXPECT_EQ(r.fault, runtime::Fault::none) << runtime::to_string(r.fault) << " " << r.fault_joint;
  EXPECT_EQ(r.replies.rejected(), 0);
  EXPECT_GT(r.replies.ok, 10 * 2000);  // 10 a tick; a loaded machine may drop some ticks

  const sim::HilResult& e = *emulator.result;
  EXPECT_TRUE(e.started);
  EXPECT_TRUE(e.ended_by_runtime);
  EXPECT_EQ(e.commands_out_of_range, 0);
  EXPECT_EQ(e.rejected, 0);
  EXPECT_GT(e.run_time, 3.0);
  // Standing: no fall while the controller held it (the end's damping may let it sit down),
  // and it stayed in place.
  EXPECT_TRUE(!e.fell || (e.all_damped_time >= 0.0 && e.fall_time >= e.all_damped_time))
      << "fell at " << e.fall_time;
  EXPECT_LT(std::abs(e.distance_x), 0.1);
}

// The kick through the runtime (runtime/config/kick.txt, sooner): the robot steps to its stance,
// shifts its weight, swings and stands again, with no soft limit, tilt or torque tripped on
// the way, and no fall while the controller holds it. The emulator has no ball.
TEST(Hil, RuntimeKicksAndStandsAgainOverUdp) {
  const runtime::RuntimeConfig robot = test_config();
  Emulator emulator(robot, 30.0);  // ends earlier: when the runtime leaves motor mode
  // 10 s: the kick (with the step in place before the weight shift) can still be in recover at
  // 8 s when the machine is loaded.
  runtime::RuntimeOptions options = test_options(10.0);
  std::string why;
  const auto kick = runtime::load_script(std::string(STOFT_SOURCE_DIR) + "/runtime/config/kick.txt", &why);
  ASSERT_TRUE(kick) << why;
  options.script = *kick;
  for (runtime::OperatorCommand& c : options.script) {
    if (c.action == runtime::OperatorAction::kick) c.time = 0.5;  // not 2 s: a shorter test
  }
  auto rt = runtime::Runtime::create(robot, options, &why);
  ASSERT_TRUE(rt) << why;
  const bool started = rt->start(&why);
  if (started) rt->run(nullptr);
  emulator.join();
  ASSERT_TRUE(started) << why;
  ASSERT_TRUE(emulator.result) << emulator.why;

  const runtime::RuntimeReport r = rt->report();
  EXPECT_EQ(r.fault, runtime::Fault::none) << runtime::to_string(r.fault) << " " << r.fault_joint;
  EXPECT_EQ(r.kick_phase, "done") << r.kick_reason;
  const sim::HilResult& e = *emulator.result;
  EXPECT_EQ(e.commands_out_of_range, 0);
  EXPECT_TRUE(!e.fell || (e.all_damped_time >= 0.0 && e.fall_time >= e.all_damped_time))
      << "fell at " << e.fall_time;
}

TEST(Hil, RuntimeRefusesToStartWithAJointOutsideItsLimits) {
  const runtime::RuntimeConfig robot = test_config();
  Emulator emulator(robot, 20.0);
  // The runtime believes the left knee's encoder zero is 2 rad off: it reads the standing knee
  // far outside its soft limits.
  runtime::RuntimeConfig shifted = robot;
  runtime::JointConfig& knee = shifted.joints[model::joint_slot(model::Side::left, model::LegJointId::knee)];
  knee.zero_offset -= 2.0 * knee.gear_ratio * knee.direction;
  const runtime::RuntimeOptions options = test_options(0.0);
  std::string why;
  auto rt = runtime::Runtime::create(shifted, options, &why);
  ASSERT_TRUE(rt) << why;
  EXPECT_FALSE(rt->start(&why));
  emulator.join();
  EXPECT_NE(why.find("joint left_knee at "), std::string::npos) << why;
  EXPECT_NE(why.find("outside its soft limits"), std::string::npos) << why;
  ASSERT_TRUE(emulator.result) << emulator.why;
  const sim::HilResult& emulated = *emulator.result;
  // It enabled every motor, read them, and left motor mode without commanding anything.
  EXPECT_TRUE(emulated.started);
  EXPECT_TRUE(emulated.ended_by_runtime);
  EXPECT_EQ(emulated.commands, 0);
}

TEST(Hil, FaultSpecsParseAndRefuseByItem) {
  const runtime::RuntimeConfig robot = test_config();
  std::string why;
  const auto f = sim::parse_faults("loss=0.05,delay_ms=2,jitter_ms=1,malformed=0.01,silent=right_knee@5,busoff@8,"
                                   "busoff=can1@9.5", robot, &why);
  ASSERT_TRUE(f) << why;
  EXPECT_DOUBLE_EQ(f->loss, 0.05);
  EXPECT_DOUBLE_EQ(f->delay_ms, 2.0);
  EXPECT_DOUBLE_EQ(f->jitter_ms, 1.0);
  EXPECT_DOUBLE_EQ(f->malformed, 0.01);
  ASSERT_EQ(f->silent.size(), 1u);
  EXPECT_EQ(robot.joints[f->silent[0].joint].name, "right_knee");
  EXPECT_DOUBLE_EQ(f->silent[0].time, 5.0);
  ASSERT_EQ(f->bus_off.size(), 2u);
  EXPECT_EQ(f->bus_off[0].bus, 0);
  EXPECT_EQ(f->bus_off[1].bus, 1);
  EXPECT_DOUBLE_EQ(f->bus_off[1].time, 9.5);
  EXPECT_FALSE(sim::parse_faults("loss=2", robot, &why));
  EXPECT_NE(why.find("loss"), std::string::npos);
  EXPECT_FALSE(sim::parse_faults("silent=right_elbow@1", robot, &why));
  EXPECT_EQ(why, "--faults: 'silent=right_elbow@1': unknown joint 'right_elbow'");
  EXPECT_FALSE(sim::parse_faults("busoff=can5@1", robot, &why));
  EXPECT_FALSE(sim::parse_faults("gremlins=1", robot, &why));
  EXPECT_NE(why.find("gremlins"), std::string::npos);
}

}  // namespace
}  // namespace stoft
