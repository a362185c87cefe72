#pragma once
// The MIT mini-cheetah "motor mode" CAN protocol (NOTES.md), as many actuators speak it.
//
// Command, 8 bytes to CAN id = motor id: position 16 bits, velocity 12, kp 12, kd 12, torque
// feed-forward 12, big-endian bit fields in that order. Reply, 6 bytes (to the master id): motor
// id, position 16, velocity 12, torque 12. Each field is the linear map of a configured range
// [min, max] onto 0 .. 2^bits - 1, rounded to the nearest code, so a value in range survives a
// round trip within half a quantization step (max - min) / (2^bits - 1) / 2; a value outside is
// clamped to the range first, so no packed frame ever leaves it. The motor applies
//   tau = kp (p_des - p) + kd (v_des - v) + t_ff,  clipped to its own torque limit.
// Special frames FF FF FF FF FF FF FF FC / FD / FE: enter motor mode / exit / set zero. A
// command whose codes would spell one of them has its position code lowered by one step.
//
// Everything here is in the motor's own units (after its internal gearbox); the joint mapping
// (direction, zero offset, gear ratio) is config.h's. Nothing allocates.

#include <cstdint>
#include <string>

#include "stoft/runtime/can.h"

namespace stoft::runtime {

struct Range {
  double min = 0.0;
  double max = 0.0;
  bool contains(double x) const { return x >= min && x <= max; }
};

// The ranges one motor model's firmware maps its fields onto.
struct MotorRanges {
  Range position{-12.5, 12.5};  // rad
  Range velocity{-45.0, 45.0};  // rad/s
  Range torque{-18.0, 18.0};    // N m
  Range kp{0.0, 500.0};         // N m / rad
  Range kd{0.0, 5.0};           // N m s / rad
  // Each range finite with min < max; kp and kd start at 0 (damping needs kp = 0).
  bool validate(std::string* why) const;
};

inline constexpr int kPositionBits = 16;
inline constexpr int kVelocityBits = 12;
inline constexpr int kTorqueBits = 12;
inline constexpr int kGainBits = 12;
inline constexpr int kCommandLength = 8;
inline constexpr int kReplyLength = 6;

// Code of x in [r.min, r.max] (clamped) on `bits` bits, and back.
std::uint32_t to_code(double x, const Range& r, int bits);
double from_code(std::uint32_t code, const Range& r, int bits);
// One code's width: (max - min) / (2^bits - 1).
double quantization_step(const Range& r, int bits);

struct MotorCommand {
  double position = 0.0;
  double velocity = 0.0;
  double kp = 0.0;
  double kd = 0.0;
  double torque = 0.0;  // feed-forward
};

struct MotorReply {
  std::uint8_t motor_id = 0;
  double position = 0.0;
  double velocity = 0.0;
  double torque = 0.0;
};

enum class SpecialFrame { none, enter_motor_mode, exit_motor_mode, set_zero };

// Why a frame was not applied. Every decoder returns one of these and writes its output only
// on `ok`.
enum class FrameStatus { ok, wrong_length, unknown_id, out_of_range, special, not_data };
const char* to_string(FrameStatus status);

// Writes an 8-byte command to `motor_id`. Returns true when a field had to be clamped to its
// range (the frame is still valid and in range).
bool pack_command(const MotorCommand& command, const MotorRanges& ranges, std::uint32_t motor_id,
                  CanFrame* out);
void pack_special(SpecialFrame kind, std::uint32_t motor_id, CanFrame* out);
SpecialFrame special_frame(const CanFrame& frame);
// The motor's side: a command addressed to `motor_id`. Special frames return `special`.
FrameStatus unpack_command(const CanFrame& frame, const MotorRanges& ranges,
                           std::uint32_t motor_id, MotorCommand* out);

void pack_reply(const MotorReply& reply, const MotorRanges& ranges, std::uint32_t master_id,
                CanFrame* out);
// The controller's side: a reply on the bus. It must come from `master_id` with exactly
// kReplyLength bytes; `ranges_of(motor_id)` returns the motor's ranges, or null for an id not
// configured on this bus (unknown_id). Decoded values are checked finite and within the ranges.
template <class RangesOf>
FrameStatus unpack_reply(const CanFrame& frame, std::uint32_t master_id, RangesOf&& ranges_of,
                         MotorReply* out);

// Decodes the three fields of a 6-byte reply with given ranges (no id checks).
void decode_reply_fields(const CanFrame& frame, const MotorRanges& ranges, MotorReply* out);

template <class RangesOf>
FrameStatus unpack_reply(const CanFrame& frame, std::uint32_t master_id, RangesOf&& ranges_of,
                         MotorReply* out) {
  if (frame.error || frame.remote || frame.extended) return FrameStatus::not_data;
  if (frame.id != master_id) return FrameStatus::unknown_id;
  if (frame.length != kReplyLength) return FrameStatus::wrong_length;
  const MotorRanges* ranges = ranges_of(frame.data[0]);
  if (ranges == nullptr) return FrameStatus::unknown_id;
  MotorReply r;
  decode_reply_fields(frame, *ranges, &r);
  if (!ranges->position.contains(r.position) || !ranges->velocity.contains(r.velocity) ||
      !ranges->torque.contains(r.torque)) {
    return FrameStatus::out_of_range;
  }
  *out = r;
  return FrameStatus::ok;
}

}  // namespace stoft::runtime
