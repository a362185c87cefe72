#include "stoft/runtime/imu.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>

namespace stoft::runtime {

static_assert(std::endian::native == std::endian::little, "imu.h's datagrams are little-endian");

namespace {
constexpr char kMagic[4] = {'S', 'I', 'M', 'U'};

bool socket_error(const std::string& what, std::string* why) {
  const int e = errno;
  if (why) *why = "imu: " + what + ": errno " + std::to_string(e) + " (" + std::strerror(e) + ")";
  return false;
}
}  // namespace

void encode_imu(const ImuSample& s, std::uint8_t* b) {
  std::memcpy(b, kMagic, 4);
  std::memcpy(b + 4, &s.sequence, 4);
  const double v[11] = {s.time,
                        s.orientation.w(), s.orientation.x(), s.orientation.y(), s.orientation.z(),
                        s.angular_rate.x(), s.angular_rate.y(), s.angular_rate.z(),
                        s.acceleration.x(), s.acceleration.y(), s.acceleration.z()};
  std::memcpy(b + 8, v, sizeof v);
}

bool decode_imu(const std::uint8_t* b, std::size_t size, ImuSample* out) {
  if (size != kImuDatagramSize || std::memcmp(b, kMagic, 4) != 0) return false;
  double v[11];
  std::memcpy(v, b + 8, sizeof v);
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  ImuSample s;
  std::memcpy(&s.sequence, b + 4, 4);
  s.time = v[0];
  s.orientation = Eigen::Quaterniond(v[1], v[2], v[3], v[4]);
  if (std::abs(s.orientation.norm() - 1.0) > 1e-3) return false;
  s.orientation.normalize();
  s.angular_rate = Eigen::Vector3d(v[5], v[6], v[7]);
  s.acceleration = Eigen::Vector3d(v[8], v[9], v[10]);
  *out = s;
  return true;
}

ImuSocket::~ImuSocket() {
  if (fd_ >= 0) ::close(fd_);
}

// A non-blocking UDP socket into fd_ and the address host:port; false with *why.
bool ImuSocket::open_socket(const std::string& host, int port, sockaddr_in* address, std::string* why) {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) return socket_error("socket", why);
  *address = sockaddr_in{};
  address->sin_family = AF_INET;
  address->sin_port = htons(static_cast<std::uint16_t>(port));
  if (inet_pton(AF_INET, host.c_str(), &address->sin_addr) != 1) {
    if (why) *why = "imu: host '" + host + "' is not an IPv4 address";
    return false;
  }
  return true;
}

bool ImuSocket::open_receiver(const std::string& host, int port, std::string* why) {
  sockaddr_in a;
  if (!open_socket(host, port, &a, why)) return false;
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    return socket_error("bind port " + std::to_string(port), why);
  }
  return true;
}

bool ImuSocket::open_sender(const std::string& host, int port, std::string* why) {
  sockaddr_in a;
  if (!open_socket(host, port, &a, why)) return false;
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    return socket_error("connect port " + std::to_string(port), why);
  }
  return true;
}

bool ImuSocket::receive_latest(ImuSample* out) {
  bool got = false;
  std::uint8_t buffer[kImuDatagramSize + 1];
  for (;;) {
    const ssize_t n = ::recv(fd_, buffer, sizeof buffer, MSG_DONTWAIT);
    if (n < 0) break;
    ImuSample s;
    if (!decode_imu(buffer, static_cast<std::size_t>(n), &s)) {
      ++refused_;
      continue;
    }
    *out = s;
    got = true;
  }
  return got;
}

bool ImuSocket::send(const ImuSample& sample) {
  std::uint8_t buffer[kImuDatagramSize];
  encode_imu(sample, buffer);
  return ::send(fd_, buffer, sizeof buffer, MSG_DONTWAIT) == static_cast<ssize_t>(sizeof buffer);
}

}  // namespace stoft::runtime
