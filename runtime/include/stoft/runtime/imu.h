#pragma once
// The IMU source `udp`: one 96-byte datagram per sample on a loopback port, little-endian:
//   bytes 0-3   "SIMU"
//   bytes 4-7   sequence number (uint32)
//   then 11 float64: time (s, the sender's clock), orientation quaternion w x y z (base to
//   world), angular rate x y z (rad/s, base frame), specific force x y z (m/s^2, base frame,
//   +9.81 z at rest).
// A datagram of another size or magic, or with a non-finite or non-unit quaternion, is refused.
// On the robot an IMU driver process (or the emulator) sends them; the runtime keeps the newest.

#include <cstddef>
#include <cstdint>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

struct sockaddr_in;  // <netinet/in.h>

namespace stoft::runtime {

struct ImuSample {
  std::uint32_t sequence = 0;
  double time = 0.0;
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d angular_rate = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d(0.0, 0.0, 9.81);
};

inline constexpr std::size_t kImuDatagramSize = 96;
void encode_imu(const ImuSample& sample, std::uint8_t* buffer);  // kImuDatagramSize bytes
bool decode_imu(const std::uint8_t* buffer, std::size_t size, ImuSample* out);

// Receives on 127.0.0.1:port (or sends to it), non-blocking. No allocation after open().
class ImuSocket {
 public:
  ImuSocket() = default;
  ~ImuSocket();
  ImuSocket(const ImuSocket&) = delete;
  ImuSocket& operator=(const ImuSocket&) = delete;
  bool open_receiver(const std::string& host, int port, std::string* why);
  bool open_sender(const std::string& host, int port, std::string* why);
  // The newest sample waiting, if any; counts refused datagrams.
  bool receive_latest(ImuSample* out);
  bool send(const ImuSample& sample);
  long refused() const { return refused_; }

 private:
  bool open_socket(const std::string& host, int port, sockaddr_in* address, std::string* why);
  int fd_ = -1;
  long refused_ = 0;
};

}  // namespace stoft::runtime
