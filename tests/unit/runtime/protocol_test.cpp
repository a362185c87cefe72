#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "stoft/runtime/protocol.h"
#include "common/random.h"

namespace stoft::runtime {
namespace {

MotorRanges ranges() {
  MotorRanges r;
  r.position = {-12.5, 12.5};
  r.velocity = {-45.0, 45.0};
  r.torque = {-72.0, 72.0};
  r.kp = {0.0, 500.0};
  r.kd = {0.0, 5.0};
  return r;
}

// A draw within the range, portable across standard libraries (common/random.h).
double uniform(std::mt19937_64& rng, const Range& r) { return test::uniform(rng, r.min, r.max); }

TEST(Protocol, CommandRoundTripsToHalfAQuantizationStep) {
  const MotorRanges r = ranges();
  std::mt19937_64 rng(7);
  for (int i = 0; i < 5000; ++i) {
    MotorCommand c{uniform(rng, r.position), uniform(rng, r.velocity), uniform(rng, r.kp), uniform(rng, r.kd),
                   uniform(rng, r.torque)};
    CanFrame f;
    EXPECT_FALSE(pack_command(c, r, 3, &f));
    ASSERT_EQ(f.length, 8);
    ASSERT_EQ(f.id, 3u);
    MotorCommand d;
    ASSERT_EQ(unpack_command(f, r, 3, &d), FrameStatus::ok);
    // (max - min) / (2^bits - 1) / 2, plus rounding noise.
    EXPECT_LE(std::abs(d.position - c.position), 25.0 / 65535 / 2 + 1e-12);
    EXPECT_LE(std::abs(d.velocity - c.velocity), 90.0 / 4095 / 2 + 1e-12);
    EXPECT_LE(std::abs(d.kp - c.kp), 500.0 / 4095 / 2 + 1e-12);
    EXPECT_LE(std::abs(d.kd - c.kd), 5.0 / 4095 / 2 + 1e-12);
    EXPECT_LE(std::abs(d.torque - c.torque), 144.0 / 4095 / 2 + 1e-12);
  }
}

TEST(Protocol, BitLayoutIsTheMitOne) {
  const MotorRanges r = ranges();
  MotorCommand c;
  c.position = r.position.max;  // 0xFFFF
  c.velocity = r.velocity.min;  // 0x000
  c.kp = r.kp.max;              // 0xFFF
  c.kd = r.kd.min;              // 0x000
  c.torque = r.torque.max;      // 0xFFF
  CanFrame f;
  pack_command(c, r, 1, &f);
  const std::uint8_t expected[8] = {0xFF, 0xFF, 0x00, 0x0F, 0xFF, 0x00, 0x0F, 0xFF};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(f.data[i], expected[i]) << i;
}

TEST(Protocol, OutOfRangeValuesAreClampedAndReported) {
  const MotorRanges r = ranges();
  MotorCommand c{100.0, -1000.0, 9999.0, -1.0, NAN};
  CanFrame f;
  EXPECT_TRUE(pack_command(c, r, 2, &f));
  MotorCommand d;
  ASSERT_EQ(unpack_command(f, r, 2, &d), FrameStatus::ok);
  EXPECT_DOUBLE_EQ(d.position, r.position.max);
  EXPECT_DOUBLE_EQ(d.velocity, r.velocity.min);
  EXPECT_DOUBLE_EQ(d.kp, r.kp.max);
  EXPECT_DOUBLE_EQ(d.kd, 0.0);
  EXPECT_DOUBLE_EQ(d.torque, r.torque.min);  // NaN reads as the bottom of the range
}

TEST(Protocol, SpecialFrames) {
  for (auto kind : {SpecialFrame::enter_motor_mode, SpecialFrame::exit_motor_mode, SpecialFrame::set_zero}) {
    CanFrame f;
    pack_special(kind, 4, &f);
    EXPECT_EQ(special_frame(f), kind);
    MotorCommand d;
    EXPECT_EQ(unpack_command(f, ranges(), 4, &d), FrameStatus::special);
  }
  // The command whose codes would spell "enter motor mode" is moved off it by one code.
  const MotorRanges r = ranges();
  MotorCommand c{r.position.max, r.velocity.max, r.kp.max, r.kd.max,
                 from_code(0xFFC, r.torque, kTorqueBits)};
  CanFrame f;
  pack_command(c, r, 4, &f);
  EXPECT_EQ(special_frame(f), SpecialFrame::none);
  EXPECT_EQ(f.data[1], 0xFE);
}

TEST(Protocol, ReplyRoundTripAndRejections) {
  const MotorRanges r = ranges();
  auto ranges_of = [&r](std::uint8_t id) -> const MotorRanges* { return id == 5 ? &r : nullptr; };
  MotorReply m{5, 1.234, -3.21, 17.0};
  CanFrame f;
  pack_reply(m, r, 0, &f);
  MotorReply d;
  ASSERT_EQ(unpack_reply(f, 0, ranges_of, &d), FrameStatus::ok);
  EXPECT_EQ(d.motor_id, 5);
  EXPECT_NEAR(d.position, 1.234, 25.0 / 65535 / 2 + 1e-12);
  EXPECT_NEAR(d.velocity, -3.21, 90.0 / 4095 / 2 + 1e-12);
  EXPECT_NEAR(d.torque, 17.0, 144.0 / 4095 / 2 + 1e-12);

  CanFrame bad = f;
  bad.length = 5;
  EXPECT_EQ(unpack_reply(bad, 0, ranges_of, &d), FrameStatus::wrong_length);
  bad = f;
  bad.data[0] = 6;
  EXPECT_EQ(unpack_reply(bad, 0, ranges_of, &d), FrameStatus::unknown_id);
  bad = f;
  bad.id = 9;
  EXPECT_EQ(unpack_reply(bad, 0, ranges_of, &d), FrameStatus::unknown_id);
  bad = f;
  bad.error = true;
  EXPECT_EQ(unpack_reply(bad, 0, ranges_of, &d), FrameStatus::not_data);
  // A rejected frame leaves the output alone.
  MotorReply untouched{1, 9.0, 9.0, 9.0};
  EXPECT_NE(unpack_reply(bad, 0, ranges_of, &untouched), FrameStatus::ok);
  EXPECT_EQ(untouched.position, 9.0);
}

TEST(Protocol, RangesValidation) {
  std::string why;
  EXPECT_TRUE(ranges().validate(&why));
  MotorRanges r = ranges();
  r.kp = {1.0, 500.0};
  EXPECT_FALSE(r.validate(&why));
  EXPECT_NE(why.find("kp"), std::string::npos);
  r = ranges();
  r.torque = {5.0, 5.0};
  EXPECT_FALSE(r.validate(&why));
  EXPECT_NE(why.find("torque"), std::string::npos);
}

}  // namespace
}  // namespace stoft::runtime
