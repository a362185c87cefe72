#include "stoft/runtime/protocol.h"

#include <cmath>

#include "stoft/model/fail.h"

namespace stoft::runtime {
namespace {

std::uint32_t max_code(int bits) { return (std::uint32_t{1} << bits) - 1u; }

bool clamped(double x, const Range& r) { return !(x >= r.min && x <= r.max); }

}  // namespace

const char* to_string(FrameStatus status) {
  switch (status) {
    case FrameStatus::ok: return "ok";
    case FrameStatus::wrong_length: return "wrong_length";
    case FrameStatus::unknown_id: return "unknown_id";
    case FrameStatus::out_of_range: return "out_of_range";
    case FrameStatus::special: return "special";
    case FrameStatus::not_data: return "not_data";
  }
  return "?";
}

bool MotorRanges::validate(std::string* why) const {
  const struct {
    const char* name;
    const Range* r;
  } fields[] = {{"position", &position}, {"velocity", &velocity}, {"torque", &torque},
                {"kp", &kp},             {"kd", &kd}};
  for (const auto& f : fields) {
    if (!std::isfinite(f.r->min) || !std::isfinite(f.r->max) || !(f.r->min < f.r->max)) {
      return fail(why, std::string(f.name) + ": needs finite min < max");
    }
  }
  if (kp.min != 0.0) return fail(why, "kp: min must be 0 (damping sends kp = 0)");
  if (kd.min != 0.0) return fail(why, "kd: min must be 0");
  return true;
}

std::uint32_t to_code(double x, const Range& r, int bits) {
  if (!(x >= r.min)) x = r.min;  // also NaN
  if (x > r.max) x = r.max;
  const double scaled = (x - r.min) / (r.max - r.min) * static_cast<double>(max_code(bits));
  const auto code = static_cast<std::uint32_t>(std::lround(scaled));
  return code > max_code(bits) ? max_code(bits) : code;
}

double from_code(std::uint32_t code, const Range& r, int bits) {
  const std::uint32_t c = code > max_code(bits) ? max_code(bits) : code;
  return r.min + static_cast<double>(c) * (r.max - r.min) / static_cast<double>(max_code(bits));
}

double quantization_step(const Range& r, int bits) {
  return (r.max - r.min) / static_cast<double>(max_code(bits));
}

bool pack_command(const MotorCommand& c, const MotorRanges& ranges, std::uint32_t motor_id,
                  CanFrame* out) {
  const bool any_clamped = clamped(c.position, ranges.position) ||
                           clamped(c.velocity, ranges.velocity) || clamped(c.kp, ranges.kp) ||
                           clamped(c.kd, ranges.kd) || clamped(c.torque, ranges.torque);
  std::uint32_t p = to_code(c.position, ranges.position, kPositionBits);
  const std::uint32_t v = to_code(c.velocity, ranges.velocity, kVelocityBits);
  const std::uint32_t kp = to_code(c.kp, ranges.kp, kGainBits);
  const std::uint32_t kd = to_code(c.kd, ranges.kd, kGainBits);
  const std::uint32_t t = to_code(c.torque, ranges.torque, kTorqueBits);
  // All-ones fields with torque FFC..FFE would read as a special frame.
  if (p == 0xFFFF && v == 0xFFF && kp == 0xFFF && kd == 0xFFF && t >= 0xFFC && t <= 0xFFE) p = 0xFFFE;
  *out = CanFrame{};
  out->id = motor_id;
  out->length = kCommandLength;
  out->data[0] = static_cast<std::uint8_t>(p >> 8);
  out->data[1] = static_cast<std::uint8_t>(p & 0xFF);
  out->data[2] = static_cast<std::uint8_t>(v >> 4);
  out->data[3] = static_cast<std::uint8_t>(((v & 0xF) << 4) | (kp >> 8));
  out->data[4] = static_cast<std::uint8_t>(kp & 0xFF);
  out->data[5] = static_cast<std::uint8_t>(kd >> 4);
  out->data[6] = static_cast<std::uint8_t>(((kd & 0xF) << 4) | (t >> 8));
  out->data[7] = static_cast<std::uint8_t>(t & 0xFF);
  return any_clamped;
}

void pack_special(SpecialFrame kind, std::uint32_t motor_id, CanFrame* out) {
  *out = CanFrame{};
  out->id = motor_id;
  out->length = kCommandLength;
  for (int i = 0; i < 7; ++i) out->data[i] = 0xFF;
  switch (kind) {
    case SpecialFrame::enter_motor_mode: out->data[7] = 0xFC; break;
    case SpecialFrame::exit_motor_mode: out->data[7] = 0xFD; break;
    case SpecialFrame::set_zero: out->data[7] = 0xFE; break;
    case SpecialFrame::none: out->data[7] = 0x00; break;
  }
}

SpecialFrame special_frame(const CanFrame& f) {
  if (f.error || f.remote || f.length != kCommandLength) return SpecialFrame::none;
  for (int i = 0; i < 7; ++i) {
    if (f.data[i] != 0xFF) return SpecialFrame::none;
  }
  switch (f.data[7]) {
    case 0xFC: return SpecialFrame::enter_motor_mode;
    case 0xFD: return SpecialFrame::exit_motor_mode;
    case 0xFE: return SpecialFrame::set_zero;
    default: return SpecialFrame::none;
  }
}

FrameStatus unpack_command(const CanFrame& f, const MotorRanges& ranges, std::uint32_t motor_id,
                           MotorCommand* out) {
  if (f.error || f.remote || f.extended) return FrameStatus::not_data;
  if (f.id != motor_id) return FrameStatus::unknown_id;
  if (f.length != kCommandLength) return FrameStatus::wrong_length;
  if (special_frame(f) != SpecialFrame::none) return FrameStatus::special;
  const std::uint32_t p = (std::uint32_t{f.data[0]} << 8) | f.data[1];
  const std::uint32_t v = (std::uint32_t{f.data[2]} << 4) | (f.data[3] >> 4);
  const std::uint32_t kp = ((std::uint32_t{f.data[3]} & 0xF) << 8) | f.data[4];
  const std::uint32_t kd = (std::uint32_t{f.data[5]} << 4) | (f.data[6] >> 4);
  const std::uint32_t t = ((std::uint32_t{f.data[6]} & 0xF) << 8) | f.data[7];
  MotorCommand c;
  c.position = from_code(p, ranges.position, kPositionBits);
  c.velocity = from_code(v, ranges.velocity, kVelocityBits);
  c.kp = from_code(kp, ranges.kp, kGainBits);
  c.kd = from_code(kd, ranges.kd, kGainBits);
  c.torque = from_code(t, ranges.torque, kTorqueBits);
  if (!ranges.position.contains(c.position) || !ranges.velocity.contains(c.velocity) ||
      !ranges.kp.contains(c.kp) || !ranges.kd.contains(c.kd) || !ranges.torque.contains(c.torque)) {
    return FrameStatus::out_of_range;
  }
  *out = c;
  return FrameStatus::ok;
}

void pack_reply(const MotorReply& r, const MotorRanges& ranges, std::uint32_t master_id,
                CanFrame* out) {
  const std::uint32_t p = to_code(r.position, ranges.position, kPositionBits);
  const std::uint32_t v = to_code(r.velocity, ranges.velocity, kVelocityBits);
  const std::uint32_t t = to_code(r.torque, ranges.torque, kTorqueBits);
  *out = CanFrame{};
  out->id = master_id;
  out->length = kReplyLength;
  out->data[0] = r.motor_id;
  out->data[1] = static_cast<std::uint8_t>(p >> 8);
  out->data[2] = static_cast<std::uint8_t>(p & 0xFF);
  out->data[3] = static_cast<std::uint8_t>(v >> 4);
  out->data[4] = static_cast<std::uint8_t>(((v & 0xF) << 4) | (t >> 8));
  out->data[5] = static_cast<std::uint8_t>(t & 0xFF);
}

void decode_reply_fields(const CanFrame& f, const MotorRanges& ranges, MotorReply* out) {
  const std::uint32_t p = (std::uint32_t{f.data[1]} << 8) | f.data[2];
  const std::uint32_t v = (std::uint32_t{f.data[3]} << 4) | (f.data[4] >> 4);
  const std::uint32_t t = ((std::uint32_t{f.data[4]} & 0xF) << 8) | f.data[5];
  out->motor_id = f.data[0];
  out->position = from_code(p, ranges.position, kPositionBits);
  out->velocity = from_code(v, ranges.velocity, kVelocityBits);
  out->torque = from_code(t, ranges.torque, kTorqueBits);
}

}  // namespace stoft::runtime
