#include "stoft/runtime/operator.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string_view>

#include <nlohmann/json.hpp>

#include "stoft/model/fail.h"

namespace stoft::runtime {
namespace {

// stoft::fail for the parsers that return an optional: names the field in *why, then nothing.
std::nullopt_t refuse(std::string* why, std::string_view message) {
  stoft::fail(why, message);
  return std::nullopt;
}

constexpr double kMaxSpeed = 5.0;     // m/s or rad/s: anything larger is a typo
constexpr double kMaxDistance = 50.0;  // m

bool speed_ok(double v) { return std::isfinite(v) && std::abs(v) <= kMaxSpeed; }
bool point_ok(const Eigen::Vector3d& p) { return p.allFinite() && p.cwiseAbs().maxCoeff() <= kMaxDistance; }

std::optional<OperatorAction> action_from(const std::string& name) {
  if (name == "stand") return OperatorAction::stand;
  if (name == "walk") return OperatorAction::walk;
  if (name == "kick") return OperatorAction::kick;
  if (name == "stop") return OperatorAction::stop;
  if (name == "estop" || name == "e-stop") return OperatorAction::estop;
  return std::nullopt;
}

}  // namespace

const char* to_string(OperatorAction a) {
  switch (a) {
    case OperatorAction::stand: return "stand";
    case OperatorAction::walk: return "walk";
    case OperatorAction::kick: return "kick";
    case OperatorAction::stop: return "stop";
    case OperatorAction::estop: return "estop";
  }
  return "?";
}

std::optional<OperatorCommand> parse_operator_json(const std::string& text, std::string* why) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return refuse(why, "operator: not a JSON object");
  if (!j.contains("cmd") || !j["cmd"].is_string()) return refuse(why, "operator: cmd: missing or not a string");
  const auto action = action_from(j["cmd"].get<std::string>());
  if (!action) return refuse(why, "operator: cmd: unknown '" + j["cmd"].get<std::string>() + "'");
  OperatorCommand c;
  c.action = *action;
  std::vector<std::string> allowed{"cmd"};
  if (c.action == OperatorAction::walk) allowed = {"cmd", "vx", "vy", "yaw"};
  if (c.action == OperatorAction::kick) allowed = {"cmd", "ball", "target"};
  for (const auto& [key, value] : j.items()) {
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      return refuse(why, "operator: " + key + ": unknown key for " + to_string(c.action));
    }
  }
  if (c.action == OperatorAction::walk) {
    for (const auto& [key, out] : {std::pair<const char*, double*>{"vx", &c.vx}, {"vy", &c.vy}, {"yaw", &c.yaw_rate}}) {
      if (!j.contains(key)) continue;
      if (!j[key].is_number() || !speed_ok(j[key].get<double>())) {
        return refuse(why, std::string("operator: ") + key + ": expected a number within +-5");
      }
      *out = j[key].get<double>();
    }
  }
  if (c.action == OperatorAction::kick) {
    for (const auto& [key, out] : {std::pair<const char*, Eigen::Vector3d*>{"ball", &c.ball}, {"target", &c.target}}) {
      if (!j.contains(key) || !j[key].is_array() || j[key].size() != 3) {
        return refuse(why, std::string("operator: ") + key + ": expected [x, y, z]");
      }
      for (int i = 0; i < 3; ++i) {
        if (!j[key][i].is_number()) return refuse(why, std::string("operator: ") + key + ": expected numbers");
        (*out)(i) = j[key][i].get<double>();
      }
      if (!point_ok(*out)) return refuse(why, std::string("operator: ") + key + ": expected finite metres within 50");
    }
  }
  return c;
}

std::optional<OperatorCommand> parse_operator_words(const std::string& text, std::string* why) {
  std::istringstream in(text);
  std::string name;
  in >> name;
  const auto action = action_from(name);
  if (!action) return refuse(why, "unknown command '" + name + "' (stand, walk, kick, stop, estop)");
  OperatorCommand c;
  c.action = *action;
  std::vector<double> numbers;
  std::string word;
  while (in >> word) {
    char* end = nullptr;
    const double v = std::strtod(word.c_str(), &end);
    if (end == word.c_str() || *end != '\0' || !std::isfinite(v)) return refuse(why, "'" + word + "' is not a number");
    numbers.push_back(v);
  }
  const size_t want = c.action == OperatorAction::walk ? 3 : c.action == OperatorAction::kick ? 6 : 0;
  if (numbers.size() != want) {
    return refuse(why, std::string(to_string(c.action)) + " takes " + std::to_string(want) + " numbers");
  }
  if (c.action == OperatorAction::walk) {
    c.vx = numbers[0];
    c.vy = numbers[1];
    c.yaw_rate = numbers[2];
    if (!speed_ok(c.vx) || !speed_ok(c.vy) || !speed_ok(c.yaw_rate)) return refuse(why, "walk: speeds within +-5");
  }
  if (c.action == OperatorAction::kick) {
    c.ball = Eigen::Vector3d(numbers[0], numbers[1], numbers[2]);
    c.target = Eigen::Vector3d(numbers[3], numbers[4], numbers[5]);
    if (!point_ok(c.ball) || !point_ok(c.target)) return refuse(why, "kick: positions within 50 m");
  }
  return c;
}

std::optional<std::vector<OperatorCommand>> load_script(const std::string& path, std::string* why) {
  std::ifstream in(path);
  if (!in) return refuse(why, "--script: cannot read '" + path + "'");
  std::vector<OperatorCommand> commands;
  std::string line;
  int number = 0;
  double last = 0.0;
  while (std::getline(in, line)) {
    ++number;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    std::string time_text;
    if (!(words >> time_text)) continue;
    const std::string where = "--script: " + path + ":" + std::to_string(number) + ": ";
    char* end = nullptr;
    const double t = std::strtod(time_text.c_str(), &end);
    if (end == time_text.c_str() || *end != '\0' || !std::isfinite(t) || t < 0.0) {
      return refuse(why, where + "expected a time in seconds first, got '" + time_text + "'");
    }
    if (t < last) return refuse(why, where + "times must not decrease");
    std::string rest;
    std::getline(words, rest);
    std::string reason;
    auto c = parse_operator_words(rest, &reason);
    if (!c) return refuse(why, where + reason);
    c->time = t;
    last = t;
    commands.push_back(*c);
  }
  return commands;
}

OperatorServer::~OperatorServer() { stop(); }

bool OperatorServer::start(int port, std::string* why) {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  if (fd_ < 0 || ::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    const int e = errno;
    if (why) {
      *why = "operator: cannot bind 127.0.0.1:" + std::to_string(port) + ": errno " + std::to_string(e) +
             " (" + std::strerror(e) + ")";
    }
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    return false;
  }
  running_ = true;
  thread_ = std::thread([this] { serve(); });
  return true;
}

void OperatorServer::stop() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void OperatorServer::serve() {
  char buffer[2048];
  while (running_) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    const ssize_t n = ::recv(fd_, buffer, sizeof buffer - 1, MSG_DONTWAIT);
    if (n <= 0) continue;
    const auto c = parse_operator_json(std::string(buffer, static_cast<size_t>(n)), nullptr);
    if (!c) {
      ++refused_;
      continue;
    }
    ++received_;
    std::lock_guard<std::mutex> lock(mutex_);
    slot_ = *c;
    fresh_ = true;
  }
}

bool OperatorServer::poll(OperatorCommand* out) {
  std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock() || !fresh_) return false;
  *out = slot_;
  fresh_ = false;
  return true;
}

}  // namespace stoft::runtime
