// CAN over UDP on the loopback (transport.h, datagram.h): one non-blocking socket per bus,
// frames queued by send() leave in one datagram per bus at flush().

#include <arpa/inet.h>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>

#include "frame_core.h"
#include "stoft/runtime/datagram.h"
#include "stoft/runtime/transport.h"

namespace stoft::runtime {
namespace {

constexpr int kQueue = 64;
constexpr std::size_t kDatagramMax = kDatagramHeader + kQueue * kDatagramFrameMax;

struct UdpBus {
  UdpBusPorts ports;
  int fd = -1;
  sockaddr_in remote{};
  std::array<CanFrame, kQueue> out{};
  int queued = 0;
  std::array<CanFrame, kQueue> in{};
  int pending = 0, next = 0;
  std::uint8_t sequence = 0;
  BusCounters counters;
};

class UdpTransport final : public Transport {
 public:
  UdpTransport(std::string host, const std::vector<UdpBusPorts>& buses) : host_(std::move(host)) {
    buses_.resize(buses.size());
    for (size_t i = 0; i < buses.size(); ++i) buses_[i].ports = buses[i];
  }
  ~UdpTransport() override {
    for (UdpBus& b : buses_) {
      if (b.fd >= 0) ::close(b.fd);
    }
  }

  bool start(std::string* why) override {
    in_addr address{};
    if (inet_pton(AF_INET, host_.c_str(), &address) != 1) {
      if (why) *why = "udp: host '" + host_ + "' is not an IPv4 address";
      return false;
    }
    for (UdpBus& b : buses_) {
      b.fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
      if (b.fd < 0) return error(b, "socket", why);
      sockaddr_in local{};
      local.sin_family = AF_INET;
      local.sin_addr = address;
      local.sin_port = htons(static_cast<std::uint16_t>(b.ports.local_port));
      if (::bind(b.fd, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0) {
        return error(b, "bind port " + std::to_string(b.ports.local_port), why);
      }
      b.remote.sin_family = AF_INET;
      b.remote.sin_addr = address;
      b.remote.sin_port = htons(static_cast<std::uint16_t>(b.ports.remote_port));
    }
    return true;
  }

  int bus_count() const override { return static_cast<int>(buses_.size()); }
  const std::string& bus_name(int bus) const override { return buses_[bus].ports.name; }

  bool send(int bus, const CanFrame& frame) override {
    UdpBus& b = buses_[bus];
    if (b.queued == kQueue) flush_bus(b);
    b.out[b.queued++] = frame;
    return true;
  }

  void flush() override {
    for (UdpBus& b : buses_) flush_bus(b);
  }

  int receive(int bus, CanFrame* frames, int capacity) override {
    UdpBus& b = buses_[bus];
    return detail::receive_frames(b.counters, frames, capacity, [&b](CanFrame* f) {
      if (b.next < b.pending) {
        *f = b.in[b.next++];
        return detail::Read::frame;
      }
      b.pending = b.next = 0;
      std::uint8_t buffer[kDatagramMax];
      const ssize_t size = ::recv(b.fd, buffer, sizeof buffer, MSG_DONTWAIT);
      if (size < 0) return detail::Read::none;  // EAGAIN: nothing waiting (other errors read as nothing too)
      const int count = decode_datagram(buffer, static_cast<std::size_t>(size), b.in.data(), kQueue);
      if (count < 0) {
        ++b.counters.malformed_datagrams;
      } else {
        b.pending = count;
      }
      return detail::Read::skipped;  // the datagram's frames come on the next calls
    });
  }

  const BusCounters& counters(int bus) const override { return buses_[bus].counters; }

 private:
  static bool error(const UdpBus& b, const std::string& call, std::string* why) {
    return detail::system_error("udp: bus " + b.ports.name, call, why);
  }

  void flush_bus(UdpBus& b) {
    if (b.queued == 0 || b.fd < 0) {
      b.queued = 0;
      return;
    }
    std::uint8_t buffer[kDatagramMax];
    const std::size_t size = encode_datagram(b.sequence++, b.out.data(), b.queued, buffer, sizeof buffer);
    const ssize_t sent = ::sendto(b.fd, buffer, size, MSG_DONTWAIT,
                                  reinterpret_cast<const sockaddr*>(&b.remote), sizeof b.remote);
    if (sent == static_cast<ssize_t>(size)) {
      b.counters.frames_sent += b.queued;
    } else {
      b.counters.send_failures += b.queued;  // nobody listening yet (ECONNREFUSED) or full
    }
    b.queued = 0;
  }

  std::string host_;
  std::vector<UdpBus> buses_;
};

}  // namespace

std::unique_ptr<Transport> make_udp_transport(const std::string& host,
                                              const std::vector<UdpBusPorts>& buses) {
  return std::make_unique<UdpTransport>(host, buses);
}

}  // namespace stoft::runtime
