// Algorithm 1's transitions one by one, then the regular gait they produce.
#include "stoft/control/gait.h"

#include <gtest/gtest.h>

namespace stoft::control {
namespace {

constexpr double kDt = 0.001;

// Steps a state machine until its phase changes; returns the time it took (or -1).
double time_to_change(LegStateMachine& leg, const GaitOptions& o, bool kick_finished,
                      bool other_swinging, double limit = 5.0) {
  const LegPhase start = leg.phase();
  for (double t = kDt; t < limit; t += kDt) {
    leg.step(kDt, o, kick_finished, other_swinging);
    if (leg.phase() != start) return t;
  }
  return -1.0;
}

TEST(LegStateMachine, SwingEndsAtItsThreshold) {
  GaitOptions o;
  o.swing_duration = 0.25;
  LegStateMachine leg(LegPhase::swing, 0.0);
  leg.set_swing_threshold(o.swing_duration);
  EXPECT_NEAR(time_to_change(leg, o, true, false), 0.25, 1.5 * kDt);
  EXPECT_EQ(leg.phase(), LegPhase::stance);
  EXPECT_EQ(leg.elapsed(), 0.0);
}

TEST(LegStateMachine, SwingWaitsForTheKickToFinish) {
  GaitOptions o;
  LegStateMachine leg(LegPhase::swing, 0.0);
  // The threshold passes with the kick unfinished: the swing is extended.
  EXPECT_LT(time_to_change(leg, o, false, false, 1.0), 0.0);
  EXPECT_EQ(leg.phase(), LegPhase::swing);
  // Once finished it lands on the next tick.
  leg.step(kDt, o, true, false);
  EXPECT_EQ(leg.phase(), LegPhase::stance);
}

TEST(LegStateMachine, ExtendedSwingThresholdAppliesToOneSwing) {
  GaitOptions o;
  LegStateMachine leg(LegPhase::swing, 0.0);
  leg.set_swing_threshold(0.6);
  EXPECT_NEAR(time_to_change(leg, o, true, false), 0.6, 1.5 * kDt);
  EXPECT_DOUBLE_EQ(leg.swing_threshold(), o.swing_duration);
}

TEST(LegStateMachine, StanceEndsAtItsThresholdWhateverTheOtherLeg) {
  GaitOptions o;
  o.stance_duration = 0.2;
  LegStateMachine leg(LegPhase::stance, 0.0);
  EXPECT_NEAR(time_to_change(leg, o, true, true), 0.2, 1.5 * kDt);
  EXPECT_EQ(leg.phase(), LegPhase::stance_hold);
}

TEST(LegStateMachine, HoldEndsAfterItsThresholdOnlyWhenNoOtherLegSwings) {
  GaitOptions o;
  o.stance_hold_duration = 0.05;
  LegStateMachine leg(LegPhase::stance_hold, 0.0);
  // The other leg swings: the hold outlasts its threshold (the paper's dashed box).
  EXPECT_LT(time_to_change(leg, o, true, true, 0.5), 0.0);
  EXPECT_EQ(leg.phase(), LegPhase::stance_hold);
  leg.step(kDt, o, true, false);
  EXPECT_EQ(leg.phase(), LegPhase::swing);

  LegStateMachine fresh(LegPhase::stance_hold, 0.0);
  EXPECT_NEAR(time_to_change(fresh, o, true, false), 0.05, 1.5 * kDt);
}

// Runs a walking gait and measures per-leg swing and contact times and double support.
struct Measured {
  double swing = 0, contact = 0, double_support = 0;
  int swings = 0, contacts = 0, supports = 0;
  bool both_swinging = false;
};

Measured run(Gait& gait, double seconds) {
  Measured m;
  std::array<double, 2> since{0.0, 0.0};
  double ds_since = 0.0;
  bool was_ds = gait.contact(0) && gait.contact(1);
  std::array<bool, 2> was{gait.contact(0), gait.contact(1)};
  for (double t = 0.0; t < seconds; t += kDt) {
    gait.step(kDt);
    for (int i = 0; i < 2; ++i) {
      since[i] += kDt;
      if (gait.contact(i) != was[i]) {
        if (t > 1.0) {  // skip the start-up
          if (was[i]) { m.contact += since[i]; ++m.contacts; }
          else { m.swing += since[i]; ++m.swings; }
        }
        since[i] = 0.0;
        was[i] = gait.contact(i);
      }
    }
    const bool ds = gait.contact(0) && gait.contact(1);
    ds_since += kDt;
    if (ds != was_ds) {
      if (was_ds && t > 1.0) { m.double_support += ds_since; ++m.supports; }
      ds_since = 0.0;
      was_ds = ds;
    }
    if (!gait.contact(0) && !gait.contact(1)) m.both_swinging = true;
  }
  m.swing /= std::max(1, m.swings);
  m.contact /= std::max(1, m.contacts);
  m.double_support /= std::max(1, m.supports);
  return m;
}

TEST(Gait, RegularGaitHasTheDoubleSupportTheThresholdsImply) {
  GaitOptions o;
  o.swing_duration = 0.3;
  o.stance_duration = 0.3;
  o.stance_hold_duration = 0.08;
  Gait gait(o);
  gait.set_walking(true);
  const Measured m = run(gait, 6.0);
  EXPECT_FALSE(m.both_swinging);
  EXPECT_GT(m.swings, 10);
  EXPECT_NEAR(m.swing, 0.3, 2 * kDt);
  // A leg lifts after stance + hold, which outlasts the other leg's swing (0.3): the cycle
  // holds two swings and stance + hold - swing of double support, split evenly by reset().
  EXPECT_NEAR(m.double_support, 0.5 * (0.3 + 0.08 - 0.3), 2 * kDt);
  EXPECT_NEAR(m.contact, 0.3 + 0.08, 3 * kDt);
}

TEST(Gait, HoldShorterThanTheOtherSwingWaitsForTouchdown) {
  GaitOptions o;
  o.swing_duration = 0.4;
  o.stance_duration = 0.2;
  o.stance_hold_duration = 0.05;
  Gait gait(o);
  gait.set_walking(true);
  const Measured m = run(gait, 6.0);
  EXPECT_FALSE(m.both_swinging);
  // The hold expires before the other leg lands: the leg lifts right after that touchdown, so
  // double support is one tick and the contact lasts one swing of the other leg.
  EXPECT_LE(m.double_support, 2 * kDt);
  EXPECT_NEAR(m.contact, 0.4, 3 * kDt);
}

TEST(Gait, StandingNeverLifts) {
  Gait gait;
  gait.set_walking(false);
  for (int k = 0; k < 3000; ++k) {
    gait.step(kDt);
    ASSERT_TRUE(gait.contact(0) && gait.contact(1));
  }
  EXPECT_EQ(gait.phase(0), LegPhase::stance_hold);
  EXPECT_EQ(gait.phase(1), LegPhase::stance_hold);
  // Walking again restarts the phases: leg 0 lifts at once, leg 1 is early in its stance.
  gait.set_walking(true);
  gait.step(kDt);
  EXPECT_EQ(gait.phase(0), LegPhase::swing);
  EXPECT_EQ(gait.phase(1), LegPhase::stance);
}

TEST(Gait, KickExtendsTheSwingAndDelaysTheOtherLeg) {
  GaitOptions o;
  Gait gait(o);
  gait.set_walking(true);
  gait.set_kick_finished(0, false);
  gait.step(kDt);
  ASSERT_EQ(gait.phase(0), LegPhase::swing);
  for (int k = 0; k < 800; ++k) gait.step(kDt);
  EXPECT_EQ(gait.phase(0), LegPhase::swing);
  EXPECT_EQ(gait.phase(1), LegPhase::stance_hold);  // waiting, past its threshold
  gait.set_kick_finished(0, true);
  gait.step(kDt);
  EXPECT_EQ(gait.phase(0), LegPhase::stance);
  gait.step(kDt);
  EXPECT_EQ(gait.phase(1), LegPhase::swing);
}

TEST(Gait, PredictionMatchesWhatHappens) {
  Gait gait;
  gait.set_walking(true);
  for (int k = 0; k < 1234; ++k) gait.step(kDt);
  HorizonSchedule predicted;
  gait.predict(10, 0.04, kDt, &predicted);
  ASSERT_EQ(predicted.knots, 10);
  for (int k = 0; k < 10; ++k) {
    for (int i = 0; i < 2; ++i) EXPECT_EQ(predicted.contact[k][i], gait.contact(i)) << k;
    for (int s = 0; s < 40; ++s) gait.step(kDt);
  }
}

// The kick's lift from standing: the leg swings for the kick's threshold (not the regular one)
// while the other stands, lands once the threshold has passed and the kick is finished, and
// the standing gait then keeps both legs down.
TEST(Gait, LiftFromStandingSwingsForTheKicksDuration) {
  Gait gait;
  for (int k = 0; k < 100; ++k) gait.step(kDt);
  ASSERT_TRUE(gait.contact(0) && gait.contact(1));
  ASSERT_TRUE(gait.lift(1, 0.9));
  gait.set_kick_finished(1, false);
  EXPECT_FALSE(gait.lift(0, 0.5)) << "one leg at a time";
  int swing_ticks = 0;
  for (int k = 0; k < 2000; ++k) {
    if (k == 1200) gait.set_kick_finished(1, true);
    gait.step(kDt);
    if (gait.phase(1) == LegPhase::swing) ++swing_ticks;
    EXPECT_TRUE(gait.contact(0)) << "the standing leg holds through the kick, tick " << k;
  }
  EXPECT_EQ(swing_ticks, 1200) << "the swing waits for the kick to finish past its threshold";
  EXPECT_TRUE(gait.contact(1));
  EXPECT_NEAR(gait.leg(1).swing_threshold(), GaitOptions{}.swing_duration, 1e-12);
}

TEST(GaitOptions, ValidateNamesTheField) {
  GaitOptions o;
  std::string why;
  EXPECT_TRUE(o.validate(&why));
  o.swing_duration = 0.0;
  EXPECT_FALSE(o.validate(&why));
  EXPECT_NE(why.find("swing_duration"), std::string::npos);
  o = GaitOptions{};
  o.stance_hold_duration = -1.0;
  EXPECT_FALSE(o.validate(&why));
  EXPECT_NE(why.find("stance_hold_duration"), std::string::npos);
}

}  // namespace
}  // namespace stoft::control
