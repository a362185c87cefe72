#pragma once
// Random and mutated CAN frames through the runtime's decoders (the reply decoder, the command
// decoder the emulated motors use, the special-frame test and the UDP datagram decoder), with
// the invariant checked on every one: a frame is either rejected with a status, or decoded with
// every field finite and within the motor's configured ranges. Half the frames are valid
// replies or commands with bits flipped, bytes dropped or ids changed; half are random bytes.
// Deterministic for a seed.

#include <cstdint>

#include "stoft/runtime/config.h"

namespace stoft::runtime {

struct FuzzCounts {
  long frames = 0;
  long decoded = 0;     // accepted as a reply or a command, every field in range
  long rejected = 0;    // refused with a status
  long special = 0;     // read as a special frame
  long datagrams = 0, datagrams_refused = 0;
  long violations = 0;  // decoded with a value outside the ranges: must stay 0
};

FuzzCounts fuzz_decoders(const RuntimeConfig& config, long frames, std::uint64_t seed);

}  // namespace stoft::runtime
