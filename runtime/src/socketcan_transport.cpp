// SocketCAN (transport.h, socketcan.h): one PF_CAN raw socket per bus, non-blocking, filtered
// to the replies' id plus the controller's error frames.

#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>

#include "frame_core.h"
#include "stoft/runtime/datagram.h"
#include "stoft/runtime/socketcan.h"
#include "stoft/runtime/transport.h"

namespace stoft::runtime {

static_assert(kCanErrorBusOff == CAN_ERR_BUSOFF && kCanErrorController == CAN_ERR_CRTL &&
              kCanErrorRestarted == CAN_ERR_RESTARTED);

can_frame to_linux_frame(const CanFrame& f) {
  can_frame out{};
  out.can_id = linux_can_id(f);
  out.can_dlc = f.length > 8 ? 8 : f.length;
  for (int i = 0; i < out.can_dlc; ++i) out.data[i] = f.data[i];
  return out;
}

bool from_linux_frame(const can_frame& in, long bytes, CanFrame* out) {
  if (bytes != static_cast<long>(sizeof(can_frame)) || in.can_dlc > 8) return false;
  CanFrame f = frame_from_linux_id(in.can_id);
  f.length = in.can_dlc;
  for (int i = 0; i < f.length; ++i) f.data[i] = in.data[i];
  *out = f;
  return true;
}

can_filter reply_filter(std::uint32_t reply_id) {
  can_filter f{};
  f.can_id = reply_id & CAN_SFF_MASK;
  f.can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
  return f;
}

bool passes(const can_filter& filter, const can_frame& frame) {
  return (frame.can_id & filter.can_mask) == (filter.can_id & filter.can_mask);
}

namespace {

struct CanBus {
  SocketCanBus config;
  int fd = -1;
  BusCounters counters;
};

class SocketCanTransport final : public Transport {
 public:
  explicit SocketCanTransport(const std::vector<SocketCanBus>& buses) {
    for (const SocketCanBus& b : buses) buses_.push_back(CanBus{b, -1, {}});
  }
  ~SocketCanTransport() override {
    for (CanBus& b : buses_) {
      if (b.fd >= 0) ::close(b.fd);
    }
  }

  bool start(std::string* why) override {
    for (CanBus& b : buses_) {
      b.fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
      if (b.fd < 0) return error(b, "socket(PF_CAN, SOCK_RAW, CAN_RAW)", why);
      ifreq request{};
      if (b.config.interface.size() >= sizeof request.ifr_name) {
        if (why) *why = "socketcan: " + b.config.interface + ": interface name too long";
        return false;
      }
      std::strncpy(request.ifr_name, b.config.interface.c_str(), sizeof request.ifr_name - 1);
      if (::ioctl(b.fd, SIOCGIFINDEX, &request) != 0) return error(b, "SIOCGIFINDEX", why);
      const can_filter filter = reply_filter(b.config.reply_id);
      if (::setsockopt(b.fd, SOL_CAN_RAW, CAN_RAW_FILTER, &filter, sizeof filter) != 0) {
        return error(b, "CAN_RAW_FILTER", why);
      }
      const can_err_mask_t errors = kSocketCanErrorMask;
      if (::setsockopt(b.fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &errors, sizeof errors) != 0) {
        return error(b, "CAN_RAW_ERR_FILTER", why);
      }
      sockaddr_can address{};
      address.can_family = AF_CAN;
      address.can_ifindex = request.ifr_ifindex;
      if (::bind(b.fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
        return error(b, "bind", why);
      }
    }
    return true;
  }

  int bus_count() const override { return static_cast<int>(buses_.size()); }
  const std::string& bus_name(int bus) const override { return buses_[bus].config.interface; }

  bool send(int bus, const CanFrame& frame) override {
    CanBus& b = buses_[bus];
    const can_frame out = to_linux_frame(frame);
    if (::write(b.fd, &out, sizeof out) != static_cast<ssize_t>(sizeof out)) {
      ++b.counters.send_failures;  // ENOBUFS: tx queue full; ENETDOWN: bus off or down
      return false;
    }
    ++b.counters.frames_sent;
    return true;
  }

  int receive(int bus, CanFrame* frames, int capacity) override {
    CanBus& b = buses_[bus];
    return detail::receive_frames(b.counters, frames, capacity, [&b](CanFrame* f) {
      can_frame in{};
      const ssize_t bytes = ::read(b.fd, &in, sizeof in);
      if (bytes < 0) return detail::Read::none;
      return from_linux_frame(in, bytes, f) ? detail::Read::frame : detail::Read::skipped;
    });
  }

  const BusCounters& counters(int bus) const override { return buses_[bus].counters; }

 private:
  static bool error(const CanBus& b, const char* call, std::string* why) {
    return detail::system_error("socketcan: " + b.config.interface, call, why);
  }
  std::vector<CanBus> buses_;
};

}  // namespace

std::unique_ptr<Transport> make_socketcan_transport(const std::vector<SocketCanBus>& buses) {
  return std::make_unique<SocketCanTransport>(buses);
}

}  // namespace stoft::runtime
