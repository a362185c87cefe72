#pragma once
// Operator commands: stand, walk vx vy yaw, kick at a ball towards a target, stop (end the run:
// damping, then exit motor mode), e-stop (damping at once, latched until the run ends).
//
// Two sources, the same commands:
// - a UDP port on the loopback taking one JSON object per datagram:
//     {"cmd": "stand"}   {"cmd": "walk", "vx": 0.5, "vy": 0, "yaw": 0}   {"cmd": "stop"}
//     {"cmd": "kick", "ball": [x, y, z], "target": [x, y, z]}   {"cmd": "estop"}
//   (speeds in m/s and rad/s in the heading frame, positions in the world frame, m);
// - a script file (--script), one command per line at a time in seconds counted from the end
//   of the stand-up, non-decreasing, '#' starting a comment:
//     0 stand
//     2 walk 0.5 0 0
//     12 kick 0.3 -0.1 0.11 3.0 0 0.3
//     20 stop
// The UDP server parses on its own thread and hands the newest command over through a slot the
// loop reads with try_lock (never blocking, never allocating).

#include <atomic>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>

namespace stoft::runtime {

enum class OperatorAction { stand, walk, kick, stop, estop };
const char* to_string(OperatorAction action);

struct OperatorCommand {
  OperatorAction action = OperatorAction::stand;
  double vx = 0.0, vy = 0.0, yaw_rate = 0.0;  // walk
  Eigen::Vector3d ball = Eigen::Vector3d::Zero(), target = Eigen::Vector3d::Zero();  // kick
  double time = 0.0;  // script only (s after the stand-up)
};

// One JSON object as the UDP port takes it.
std::optional<OperatorCommand> parse_operator_json(const std::string& text, std::string* why);
// "walk 0.5 0 0" (a script line without its time).
std::optional<OperatorCommand> parse_operator_words(const std::string& text, std::string* why);
// The whole script; errors name FILE:LINE.
std::optional<std::vector<OperatorCommand>> load_script(const std::string& path, std::string* why);

class OperatorServer {
 public:
  OperatorServer() = default;
  ~OperatorServer();
  OperatorServer(const OperatorServer&) = delete;
  OperatorServer& operator=(const OperatorServer&) = delete;
  // Binds 127.0.0.1:port and starts the thread.
  bool start(int port, std::string* why);
  void stop();
  // The newest command not yet taken, if any (and the slot is not being written right now).
  bool poll(OperatorCommand* out);
  long received() const { return received_.load(); }
  long refused() const { return refused_.load(); }

 private:
  void serve();
  int fd_ = -1;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::mutex mutex_;
  OperatorCommand slot_;
  bool fresh_ = false;
  std::atomic<long> received_{0}, refused_{0};
};

}  // namespace stoft::runtime
