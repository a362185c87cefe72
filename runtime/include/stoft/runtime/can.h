#pragma once
// One classic CAN frame as the transports carry it, independent of the kernel's struct
// can_frame (so the protocol and the tests build where <linux/can.h> is of no use).

#include <array>
#include <cstdint>

namespace stoft::runtime {

struct CanFrame {
  std::uint32_t id = 0;    // 11-bit (or 29-bit when extended) identifier, no flag bits
  bool extended = false;   // 29-bit identifier
  bool remote = false;     // remote transmission request
  // An error frame reported by the CAN controller (SocketCAN's CAN_ERR_FLAG): `id` holds the
  // error class bits of <linux/can/error.h>, data the details.
  bool error = false;
  std::uint8_t length = 0;  // 0..8 data bytes
  std::array<std::uint8_t, 8> data{};
};

// Error classes of <linux/can/error.h> the runtime acts on (the same values, so that both
// transports hand error frames up unchanged).
inline constexpr std::uint32_t kCanErrorController = 0x04;  // CAN_ERR_CRTL
inline constexpr std::uint32_t kCanErrorBusOff = 0x40;      // CAN_ERR_BUSOFF
inline constexpr std::uint32_t kCanErrorRestarted = 0x100;  // CAN_ERR_RESTARTED

inline bool is_bus_off(const CanFrame& f) { return f.error && (f.id & kCanErrorBusOff) != 0; }

}  // namespace stoft::runtime
