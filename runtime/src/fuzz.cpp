#include "stoft/runtime/fuzz.h"

#include <cmath>
#include <random>
#include <vector>

#include "stoft/runtime/datagram.h"

namespace stoft::runtime {
namespace {

bool in(double x, const Range& r) { return std::isfinite(x) && r.contains(x); }

}  // namespace

FuzzCounts fuzz_decoders(const RuntimeConfig& config, long frames, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto below = [&rng](std::uint64_t n) { return static_cast<std::uint64_t>(rng() % n); };
  FuzzCounts c;
  const int buses = static_cast<int>(config.buses.size());
  std::vector<CanFrame> batch(16);
  std::vector<std::uint8_t> buffer(kDatagramHeader + 16 * kDatagramFrameMax + 8);
  std::vector<CanFrame> decoded(16);
  for (long i = 0; i < frames; ++i) {
    const int bus = static_cast<int>(below(static_cast<std::uint64_t>(buses)));
    const JointConfig& j = config.joints[below(model::kBipedDofs)];
    CanFrame f;
    if (i % 2 == 0) {
      // A valid frame, then mutated.
      if (below(2) == 0) {
        MotorReply r;
        r.motor_id = static_cast<std::uint8_t>(j.motor_id);
        r.position = j.ranges.position.min + (j.ranges.position.max - j.ranges.position.min) * (below(1000) / 999.0);
        pack_reply(r, j.ranges, config.master_id, &f);
      } else {
        MotorCommand m;
        m.position = 30.0 * (below(1000) / 999.0 - 0.5);
        m.kp = 600.0 * (below(1000) / 999.0);
        m.torque = 200.0 * (below(1000) / 999.0 - 0.5);
        pack_command(m, j.ranges, j.motor_id, &f);
      }
      const int mutations = 1 + static_cast<int>(below(3));
      for (int k = 0; k < mutations; ++k) {
        switch (below(5)) {
          case 0: f.data[below(8)] ^= static_cast<std::uint8_t>(1u << below(8)); break;
          case 1: f.length = static_cast<std::uint8_t>(below(9)); break;
          case 2: f.id = static_cast<std::uint32_t>(below(0x800)); break;
          case 3: f.data[below(8)] = static_cast<std::uint8_t>(rng()); break;
          case 4: f.data[0] = static_cast<std::uint8_t>(below(2) ? j.motor_id : rng()); break;
        }
      }
    } else {
      f.id = static_cast<std::uint32_t>(below(8) == 0 ? config.master_id : below(0x800));
      f.length = static_cast<std::uint8_t>(below(9));
      for (auto& b : f.data) b = static_cast<std::uint8_t>(rng());
      f.extended = below(16) == 0;
      f.remote = below(16) == 0;
    }
    ++c.frames;
    auto ranges_of = [&](std::uint8_t id) -> const MotorRanges* {
      const int s = config.joint_of(bus, id);
      return s < 0 ? nullptr : &config.joints[s].ranges;
    };
    bool accepted = false;
    MotorReply reply;
    if (unpack_reply(f, config.master_id, ranges_of, &reply) == FrameStatus::ok) {
      accepted = true;
      const MotorRanges& r = *ranges_of(reply.motor_id);
      if (!in(reply.position, r.position) || !in(reply.velocity, r.velocity) || !in(reply.torque, r.torque)) {
        ++c.violations;
      }
    }
    MotorCommand command;
    const FrameStatus cs = unpack_command(f, j.ranges, j.motor_id, &command);
    if (cs == FrameStatus::ok) {
      accepted = true;
      if (!in(command.position, j.ranges.position) || !in(command.velocity, j.ranges.velocity) ||
          !in(command.kp, j.ranges.kp) || !in(command.kd, j.ranges.kd) || !in(command.torque, j.ranges.torque)) {
        ++c.violations;
      }
    }
    if (special_frame(f) != SpecialFrame::none) ++c.special;
    if (accepted) {
      ++c.decoded;
    } else {
      ++c.rejected;
    }
    // Every 16 frames: a datagram of them, truncated or bit-flipped half the time.
    batch[static_cast<size_t>(i % 16)] = f;
    if (i % 16 == 15) {
      std::size_t size = encode_datagram(static_cast<std::uint8_t>(i), batch.data(), 16, buffer.data(), buffer.size());
      if (below(2) == 0 && size > 0) {
        if (below(2) == 0) {
          size = static_cast<std::size_t>(below(size + 1));
        } else {
          buffer[below(size)] ^= static_cast<std::uint8_t>(1u << below(8));
        }
      }
      ++c.datagrams;
      const int n = decode_datagram(buffer.data(), size, decoded.data(), 16);
      if (n < 0) {
        ++c.datagrams_refused;
      } else {
        for (int k = 0; k < n; ++k) {
          if (decoded[static_cast<size_t>(k)].length > 8) ++c.violations;
        }
      }
    }
  }
  return c;
}

}  // namespace stoft::runtime
