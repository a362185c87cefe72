#pragma once
// How CAN frames reach the motors: a small interface and its two implementations.
//
// - SocketCAN (the robot): one PF_CAN raw socket per bus, non-blocking, a receive filter per
//   bus that passes only the replies' master id, and the error frames of the controller
//   (bus-off, controller problems) delivered as CanFrame::error frames.
// - UDP on the loopback (the emulated robot, tests): each bus is a pair of UDP ports carrying
//   datagrams of datagram.h's format (cannelloni's). Error frames travel in them too, so the
//   runtime reads a bus-off the same way from either transport.
//
// Use: start() once (may allocate, returns false and why naming the interface), then per tick
// send() frames, flush() (the UDP transport sends one datagram per bus and tick), and
// receive() until it returns 0. send/flush/receive never allocate and never block.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "stoft/runtime/can.h"

namespace stoft::runtime {

struct BusCounters {
  long frames_sent = 0;
  long send_failures = 0;     // the kernel refused the frame (tx queue full, bus down)
  long frames_received = 0;   // data frames handed up
  long error_frames = 0;      // error frames handed up
  long malformed_datagrams = 0;  // UDP only: datagrams datagram.h's decoder refused
};

class Transport {
 public:
  virtual ~Transport() = default;
  virtual bool start(std::string* why) = 0;
  virtual int bus_count() const = 0;
  virtual const std::string& bus_name(int bus) const = 0;
  // Queues (UDP) or writes (SocketCAN) a frame; false when it could not be sent.
  virtual bool send(int bus, const CanFrame& frame) = 0;
  virtual void flush() {}
  // Copies up to `capacity` received frames of `bus` into `frames`; returns how many (0: none
  // waiting).
  virtual int receive(int bus, CanFrame* frames, int capacity) = 0;
  virtual const BusCounters& counters(int bus) const = 0;
};

// One UDP bus: frames go from local_port to remote_port on `host` (IPv4 text).
struct UdpBusPorts {
  std::string name;
  int local_port = 0;
  int remote_port = 0;
};
std::unique_ptr<Transport> make_udp_transport(const std::string& host,
                                              const std::vector<UdpBusPorts>& buses);

// One SocketCAN bus: the interface name (can0) and the reply id its filter passes.
struct SocketCanBus {
  std::string interface;
  std::uint32_t reply_id = 0;
};
std::unique_ptr<Transport> make_socketcan_transport(const std::vector<SocketCanBus>& buses);

}  // namespace stoft::runtime
