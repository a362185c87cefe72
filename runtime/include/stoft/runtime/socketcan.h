#pragma once
// The pieces of the SocketCAN transport that need no CAN socket, public so that tests run them
// where the kernel has no AF_CAN: the conversion to and from the kernel's struct can_frame, the
// per-bus receive filter, and the error classes the socket asks for.

#include <linux/can.h>

#include <cstdint>

#include "stoft/runtime/can.h"

namespace stoft::runtime {

can_frame to_linux_frame(const CanFrame& frame);
// A frame read from a raw socket; `bytes` is what read() returned (anything but
// sizeof(can_frame) is refused: false).
bool from_linux_frame(const can_frame& in, long bytes, CanFrame* out);

// The receive filter: standard data frames from `reply_id` only (CAN_RAW_FILTER). Error frames
// pass through CAN_RAW_ERR_FILTER with kSocketCanErrorMask.
can_filter reply_filter(std::uint32_t reply_id);
inline constexpr std::uint32_t kSocketCanErrorMask =
    kCanErrorController | kCanErrorBusOff | kCanErrorRestarted;
// Whether a received frame passes reply_filter (the kernel's rule: id & mask == filter & mask).
bool passes(const can_filter& filter, const can_frame& frame);

}  // namespace stoft::runtime
