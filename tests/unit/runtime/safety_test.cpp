#include <gtest/gtest.h>

#include "stoft/runtime/loop_stats.h"
#include "stoft/runtime/safety.h"

namespace stoft::runtime {
namespace {

using Vector = model::JointVector;

SafetyLimits limits() {
  SafetyLimits l;
  l.watchdog = 0.005;
  for (int j = 0; j < model::kBipedDofs; ++j) {
    l.soft_limits[j] = {-1.0, 1.0};
    l.velocity_limit[j] = 20.0;
    l.torque_limit[j] = 50.0;
  }
  return l;
}

// Replies from every motor at `t`, a check at `t` with everything nominal, then the tick's
// commands.
Mode healthy_tick(SafetyMonitor& s, double t) {
  for (int j = 0; j < model::kBipedDofs; ++j) s.reply(j, t);
  s.imu_sample(t);
  const Mode m = s.check(t, Vector::Zero(), Vector::Zero(), Vector::Zero(), 0.0);
  for (int j = 0; j < model::kBipedDofs; ++j) s.asked(j, t);
  return m;
}

TEST(Safety, StatesInOrder) {
  SafetyMonitor s(limits());
  EXPECT_EQ(s.mode(), Mode::enabling);
  // Before begin() nothing is checked.
  EXPECT_EQ(s.check(100.0, Vector::Zero(), Vector::Zero(), Vector::Zero(), 0.0), Mode::enabling);
  s.begin(1.0);
  EXPECT_EQ(s.mode(), Mode::standing_up);
  s.stood_up();
  EXPECT_EQ(s.mode(), Mode::running);
  for (int k = 1; k <= 1000; ++k) EXPECT_EQ(healthy_tick(s, 1.0 + 0.001 * k), Mode::running);
  s.stop();
  EXPECT_EQ(s.mode(), Mode::stopped);
}

TEST(Safety, WatchdogTripsJustPastItsTimeoutOnTheSilentMotor) {
  SafetyMonitor s(limits());
  s.begin(0.0);
  s.stood_up();
  const int silent = 8;
  for (int k = 1; k <= 20; ++k) {
    const double t = 0.001 * k;
    for (int j = 0; j < model::kBipedDofs; ++j) {
      if (j != silent || t <= 0.010) s.reply(j, t);
    }
    s.imu_sample(t);
    s.check(t, Vector::Zero(), Vector::Zero(), Vector::Zero(), 0.0);
    for (int j = 0; j < model::kBipedDofs; ++j) s.asked(j, t);
    // Last reply at 10 ms, the first unanswered command right after it: still running at
    // 15 ms (5 ms unanswered), damping at 16 ms.
    if (t <= 0.0150001) {
      EXPECT_EQ(s.mode(), Mode::running) << t;
    } else {
      EXPECT_EQ(s.mode(), Mode::damping) << t;
    }
  }
  EXPECT_EQ(s.fault(), Fault::watchdog);
  EXPECT_EQ(s.fault_joint(), silent);
  EXPECT_NEAR(s.fault_time(), 0.016, 1e-9);
}

// A loop that stalls asks nothing: the replies it did not ask for are not missing. The command
// before a 4.7 ms stall was lost: the watchdog waits for five unanswered commands (the lost one
// and four after the stall) as well as 5 ms; a reply to any of them keeps it running, a motor
// that stays silent trips at the fifth.
TEST(Safety, WatchdogCountsOnlyCommandsTheLoopSent) {
  for (const bool answers_after_stall : {true, false}) {
    SafetyMonitor s(limits());
    s.begin(0.0);
    s.stood_up();
    for (int k = 1; k <= 10; ++k) healthy_tick(s, 0.001 * k);  // last command at 10 ms (lost)
    const int motor = 4;
    auto tick = [&](double t, bool replies) {
      for (int j = 0; j < model::kBipedDofs; ++j) {
        if (j != motor || replies) s.reply(j, t);
      }
      s.imu_sample(t);
      const Mode m = s.check(t, Vector::Zero(), Vector::Zero(), Vector::Zero(), 0.0);
      for (int j = 0; j < model::kBipedDofs; ++j) s.asked(j, t);
      return m;
    };
    // Woke 4.7 ms late; then 5.7, 6.7, 7.7 ms since the lost command, but 2, 3, 4 commands.
    for (const double t : {0.0147, 0.0157, 0.0167, 0.0177}) EXPECT_EQ(tick(t, false), Mode::running) << t;
    EXPECT_EQ(tick(0.0187, answers_after_stall), answers_after_stall ? Mode::running : Mode::damping);
    if (!answers_after_stall) {
      EXPECT_EQ(s.fault(), Fault::watchdog);
      EXPECT_EQ(s.fault_joint(), motor);
    }
  }
}

// The IMU alike: a stall of the loop is not a silent IMU; five checks without a sample and 5 ms
// are.
TEST(Safety, ImuWatchdogCountsChecksAndTime) {
  SafetyMonitor s(limits());
  s.begin(0.0);
  s.stood_up();
  for (int k = 1; k <= 10; ++k) healthy_tick(s, 0.001 * k);  // last sample at 10 ms
  auto tick = [&](double t) {
    for (int j = 0; j < model::kBipedDofs; ++j) s.reply(j, t);
    const Mode m = s.check(t, Vector::Zero(), Vector::Zero(), Vector::Zero(), 0.0);
    for (int j = 0; j < model::kBipedDofs; ++j) s.asked(j, t);
    return m;
  };
  EXPECT_EQ(tick(0.0190), Mode::running);  // 9 ms after a stall: one check without a sample
  s.imu_sample(0.0195);                    // the IMU's stream resumes
  for (int k = 20; k <= 24; ++k) EXPECT_EQ(tick(0.001 * k), Mode::running) << k;  // 5 ms old at 24.5
  EXPECT_EQ(tick(0.025), Mode::damping);  // fifth check without one, 5.5 ms
  EXPECT_EQ(s.fault(), Fault::imu_timeout);
}

TEST(Safety, DampingIsLatchedAndKeepsTheFirstFault) {
  SafetyMonitor s(limits());
  s.begin(0.0);
  s.stood_up();
  Vector q = Vector::Zero();
  q(3) = 1.2;  // past the soft limit
  for (int j = 0; j < model::kBipedDofs; ++j) s.reply(j, 0.001);
  s.imu_sample(0.001);
  EXPECT_EQ(s.check(0.001, q, Vector::Zero(), Vector::Zero(), 0.0), Mode::damping);
  EXPECT_EQ(s.fault(), Fault::soft_limit);
  EXPECT_EQ(s.fault_joint(), 3);
  s.trip(Fault::estop, -1, 0.002);
  EXPECT_EQ(s.fault(), Fault::soft_limit);
  for (int k = 2; k < 100; ++k) EXPECT_EQ(healthy_tick(s, 0.001 * k), Mode::damping);
  s.stop();
  EXPECT_EQ(s.mode(), Mode::stopped);
}

TEST(Safety, EachLimitTrips) {
  struct Case {
    Fault fault;
    Vector q, qd, tau;
    double tilt;
  };
  Vector big = Vector::Zero();
  big(6) = 21.0;
  Vector torque = Vector::Zero();
  torque(2) = -51.0;
  Vector nan = Vector::Zero();
  nan(0) = std::numeric_limits<double>::quiet_NaN();
  const Case cases[] = {{Fault::velocity_limit, Vector::Zero(), big, Vector::Zero(), 0.0},
                        {Fault::torque_limit, Vector::Zero(), Vector::Zero(), torque, 0.0},
                        {Fault::tilt, Vector::Zero(), Vector::Zero(), Vector::Zero(), 0.8},
                        {Fault::soft_limit, nan, Vector::Zero(), Vector::Zero(), 0.0}};
  for (const Case& c : cases) {
    SafetyMonitor s(limits());
    s.begin(0.0);
    s.stood_up();
    for (int j = 0; j < model::kBipedDofs; ++j) s.reply(j, 0.001);
    s.imu_sample(0.001);
    EXPECT_EQ(s.check(0.001, c.q, c.qd, c.tau, c.tilt), Mode::damping);
    EXPECT_EQ(s.fault(), c.fault) << to_string(c.fault);
  }
  // Bus-off and signals trip through trip() (the IMU's watchdog has its own test).
  SafetyMonitor b(limits());
  b.begin(0.0);
  b.trip(Fault::bus_off, -1, 0.001);
  EXPECT_TRUE(b.damping());
  EXPECT_EQ(b.fault(), Fault::bus_off);
}

TEST(LoopStats, PercentilesMatchSortedSamples) {
  LoopStats stats;
  // 1000 periods: 990 of 1000 us, 9 of 1500 us, 1 of 4000.5 us.
  for (int i = 0; i < 990; ++i) stats.record(1000.2, 30.0, false);
  for (int i = 0; i < 9; ++i) stats.record(1500.0, 30.0, false);
  stats.record(4000.5, 900.0, true);
  const TimingSummary p = stats.period();
  EXPECT_EQ(p.count, 1000);
  EXPECT_DOUBLE_EQ(p.p50, 1001.0);   // the 1-us bin's upper edge
  EXPECT_DOUBLE_EQ(p.p99, 1001.0);   // the 990th sample
  EXPECT_DOUBLE_EQ(p.p999, 1501.0);  // the 999th
  EXPECT_DOUBLE_EQ(p.max, 4000.5);
  EXPECT_EQ(stats.overruns(), 1);
  stats.missed(3);
  EXPECT_EQ(stats.overruns(), 4);
  EXPECT_EQ(stats.missed_deadlines(), 3);
}

}  // namespace
}  // namespace stoft::runtime
