#pragma once
// CAN frames over UDP, in the datagram format of cannelloni (the common CAN-over-UDP tunnel),
// so a real bus can be bridged to the emulator with that tool. All integers big-endian:
//
//   byte 0      version, 2
//   byte 1      op code, 0 = DATA
//   byte 2      sequence number (wraps at 256)
//   bytes 3-4   number of frames N
//   N times:    can_id (4 bytes, Linux struct can_frame's id with its flag bits: 0x80000000
//               extended, 0x40000000 remote, 0x20000000 error frame), length (1 byte, 0..8),
//               then `length` data bytes (none for a remote frame).
//
// A datagram that is short, of another version or op code, with a length above 8 or with bytes
// left over is refused whole.

#include <cstddef>
#include <cstdint>

#include "stoft/runtime/can.h"

namespace stoft::runtime {

inline constexpr std::size_t kDatagramHeader = 5;
inline constexpr std::size_t kDatagramFrameMax = 13;  // 4 id + 1 length + 8 data

std::uint32_t linux_can_id(const CanFrame& frame);
CanFrame frame_from_linux_id(std::uint32_t can_id);

// Writes the datagram for `frames` into `buffer` (capacity bytes); returns its size, 0 when it
// does not fit.
std::size_t encode_datagram(std::uint8_t sequence, const CanFrame* frames, int count,
                            std::uint8_t* buffer, std::size_t capacity);
// Decodes into `frames` (capacity entries); returns the number of frames or -1 when refused.
int decode_datagram(const std::uint8_t* buffer, std::size_t size, CanFrame* frames, int capacity);

}  // namespace stoft::runtime
