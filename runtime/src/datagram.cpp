#include "stoft/runtime/datagram.h"

namespace stoft::runtime {
namespace {
constexpr std::uint32_t kEff = 0x80000000u, kRtr = 0x40000000u, kErr = 0x20000000u;
constexpr std::uint32_t kEffMask = 0x1FFFFFFFu, kSffMask = 0x7FFu;
}  // namespace

std::uint32_t linux_can_id(const CanFrame& f) {
  if (f.error) return kErr | (f.id & kEffMask);
  std::uint32_t id = f.extended ? (kEff | (f.id & kEffMask)) : (f.id & kSffMask);
  if (f.remote) id |= kRtr;
  return id;
}

CanFrame frame_from_linux_id(std::uint32_t can_id) {
  CanFrame f;
  f.error = (can_id & kErr) != 0;
  f.extended = !f.error && (can_id & kEff) != 0;
  f.remote = !f.error && (can_id & kRtr) != 0;
  f.id = f.error || f.extended ? (can_id & kEffMask) : (can_id & kSffMask);
  return f;
}

std::size_t encode_datagram(std::uint8_t sequence, const CanFrame* frames, int count,
                            std::uint8_t* b, std::size_t capacity) {
  if (count < 0 || count > 0xFFFF || capacity < kDatagramHeader) return 0;
  b[0] = 2;
  b[1] = 0;
  b[2] = sequence;
  b[3] = static_cast<std::uint8_t>(count >> 8);
  b[4] = static_cast<std::uint8_t>(count & 0xFF);
  std::size_t at = kDatagramHeader;
  for (int i = 0; i < count; ++i) {
    const CanFrame& f = frames[i];
    const std::size_t length = f.length > 8 ? 8 : f.length;
    const std::size_t payload = f.remote ? 0 : length;
    if (at + 5 + payload > capacity) return 0;
    const std::uint32_t id = linux_can_id(f);
    b[at++] = static_cast<std::uint8_t>(id >> 24);
    b[at++] = static_cast<std::uint8_t>(id >> 16);
    b[at++] = static_cast<std::uint8_t>(id >> 8);
    b[at++] = static_cast<std::uint8_t>(id);
    b[at++] = static_cast<std::uint8_t>(length);
    for (std::size_t k = 0; k < payload; ++k) b[at++] = f.data[k];
  }
  return at;
}

int decode_datagram(const std::uint8_t* b, std::size_t size, CanFrame* frames, int capacity) {
  if (size < kDatagramHeader || b[0] != 2 || b[1] != 0) return -1;
  const int count = (int{b[3]} << 8) | b[4];
  if (count > capacity) return -1;
  std::size_t at = kDatagramHeader;
  for (int i = 0; i < count; ++i) {
    if (at + 5 > size) return -1;
    const std::uint32_t id = (std::uint32_t{b[at]} << 24) | (std::uint32_t{b[at + 1]} << 16) |
                             (std::uint32_t{b[at + 2]} << 8) | std::uint32_t{b[at + 3]};
    const std::uint8_t length = b[at + 4];
    at += 5;
    if (length > 8) return -1;
    CanFrame f = frame_from_linux_id(id);
    f.length = length;
    const std::size_t payload = f.remote ? 0 : length;
    if (at + payload > size) return -1;
    for (std::size_t k = 0; k < payload; ++k) f.data[k] = b[at + k];
    at += payload;
    frames[i] = f;
  }
  return at == size ? count : -1;
}

}  // namespace stoft::runtime
