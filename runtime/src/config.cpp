#include "stoft/runtime/config.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <numbers>
#include <set>
#include <sstream>

#include "stoft/model/fail.h"

namespace stoft::runtime {
namespace {

// Strict reading: every map must hold exactly the listed keys, every scalar the right type;
// errors name the dotted key.
class Reader {
 public:
  explicit Reader(std::string* why) : why_(why) {}

  bool map(const YAML::Node& node, const std::string& path, std::initializer_list<const char*> keys) {
    if (!node.IsMap()) return error(path, "expected a map");
    std::set<std::string> allowed;
    for (const char* k : keys) allowed.insert(k);
    for (const auto& kv : node) {
      const std::string key = kv.first.as<std::string>();
      if (!allowed.count(key)) return error(join(path, key), "unknown key");
    }
    for (const char* k : keys) {
      if (!node[k]) return error(join(path, k), "missing");
    }
    return true;
  }

  bool number(const YAML::Node& node, const std::string& path, double* out) {
    if (!node.IsScalar()) return error(path, "expected a number");
    const std::string text = node.Scalar();
    try {
      size_t used = 0;
      const double v = std::stod(text, &used);
      if (used != text.size() || !std::isfinite(v)) return error(path, "expected a finite number, got '" + text + "'");
      *out = v;
      return true;
    } catch (const std::exception&) {
      return error(path, "expected a number, got '" + text + "'");
    }
  }

  bool integer(const YAML::Node& node, const std::string& path, long min, long max, long* out) {
    double v = 0.0;
    if (!number(node, path, &v)) return false;
    if (v != std::floor(v) || v < static_cast<double>(min) || v > static_cast<double>(max)) {
      return error(path, "expected an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
    }
    *out = static_cast<long>(v);
    return true;
  }

  bool text(const YAML::Node& node, const std::string& path, std::string* out) {
    if (!node.IsScalar() || node.Scalar().empty()) return error(path, "expected a non-empty string");
    *out = node.Scalar();
    return true;
  }

  bool range(const YAML::Node& node, const std::string& path, Range* out) {
    if (!node.IsSequence() || node.size() != 2) return error(path, "expected [min, max]");
    return number(node[0], path + "[0]", &out->min) && number(node[1], path + "[1]", &out->max) &&
           (out->min < out->max || error(path, "needs min < max"));
  }

  bool error(const std::string& path, const std::string& message) {
    return fail(why_, "config: " + path + ": " + message);
  }
  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

 private:
  std::string* why_;
};

bool read_joint(Reader& r, const YAML::Node& n, const std::string& path,
                const std::vector<std::string>& buses, JointConfig* j) {
  if (!r.map(n, path, {"bus", "motor_id", "direction", "zero_offset", "gear_ratio", "ranges",
                       "torque_limit", "soft_limits", "velocity_limit", "kp", "kd"})) {
    return false;
  }
  std::string bus;
  if (!r.text(n["bus"], path + ".bus", &bus)) return false;
  j->bus = -1;
  for (size_t i = 0; i < buses.size(); ++i) {
    if (buses[i] == bus) j->bus = static_cast<int>(i);
  }
  if (j->bus < 0) return r.error(path + ".bus", "'" + bus + "' is not in can.buses");
  long id = 0, direction = 0;
  if (!r.integer(n["motor_id"], path + ".motor_id", 1, 255, &id)) return false;
  j->motor_id = static_cast<std::uint32_t>(id);
  if (!r.integer(n["direction"], path + ".direction", -1, 1, &direction)) return false;
  if (direction == 0) return r.error(path + ".direction", "expected 1 or -1");
  j->direction = static_cast<int>(direction);
  const YAML::Node ranges = n["ranges"];
  const std::string rp = path + ".ranges";
  if (!r.map(ranges, rp, {"position", "velocity", "torque", "kp", "kd"})) return false;
  return r.number(n["zero_offset"], path + ".zero_offset", &j->zero_offset) &&
         r.number(n["gear_ratio"], path + ".gear_ratio", &j->gear_ratio) &&
         r.range(ranges["position"], rp + ".position", &j->ranges.position) &&
         r.range(ranges["velocity"], rp + ".velocity", &j->ranges.velocity) &&
         r.range(ranges["torque"], rp + ".torque", &j->ranges.torque) &&
         r.range(ranges["kp"], rp + ".kp", &j->ranges.kp) &&
         r.range(ranges["kd"], rp + ".kd", &j->ranges.kd) &&
         r.number(n["torque_limit"], path + ".torque_limit", &j->torque_limit) &&
         r.range(n["soft_limits"], path + ".soft_limits", &j->soft_limits) &&
         r.number(n["velocity_limit"], path + ".velocity_limit", &j->velocity_limit) &&
         r.number(n["kp"], path + ".kp", &j->kp) && r.number(n["kd"], path + ".kd", &j->kd);
}

int slot_of(const std::string& name) {
  for (int s = 0; s < model::kBipedDofs; ++s) {
    if (name == model::joint_name(s)) return s;
  }
  return -1;
}

bool port(Reader& r, const YAML::Node& n, const std::string& path, int* out) {
  long v = 0;
  if (!r.integer(n, path, 1024, 65535, &v)) return false;
  *out = static_cast<int>(v);
  return true;
}

}  // namespace

int RuntimeConfig::joint_of(int bus, std::uint32_t motor_id) const {
  for (int s = 0; s < model::kBipedDofs; ++s) {
    if (joints[s].bus == bus && joints[s].motor_id == motor_id) return s;
  }
  return -1;
}

bool RuntimeConfig::validate(std::string* why) const {
  if (urdf.empty()) return fail(why, "config: robot.urdf: empty");
  if (!std::isfinite(stand_hip_height) || stand_hip_height <= 0.2 || stand_hip_height > 2.0) {
    return fail(why, "config: robot.stand_hip_height: expected metres in (0.2, 2]");
  }
  if (!std::isfinite(rate_hz) || rate_hz < 100.0 || rate_hz > 4000.0) {
    return fail(why, "config: loop.rate_hz: expected a rate in [100, 4000] Hz");
  }
  if (realtime_priority < 1 || realtime_priority > 99) {
    return fail(why, "config: loop.realtime_priority: expected 1..99");
  }
  if (buses.empty() || buses.size() > 8) return fail(why, "config: can.buses: expected 1 to 8 interfaces");
  for (size_t i = 0; i < buses.size(); ++i) {
    for (size_t k = 0; k < i; ++k) {
      if (buses[i] == buses[k]) return fail(why, "config: can.buses: '" + buses[i] + "' twice");
    }
  }
  if (master_id > 0x7FF) return fail(why, "config: can.master_id: expected an 11-bit id");
  if (imu_source != "udp") return fail(why, "config: imu.source: only 'udp' is implemented");
  const int nb = static_cast<int>(buses.size());
  const std::pair<const char*, int> ports[] = {{"udp.runtime_port", runtime_port},
                                              {"udp.robot_port", robot_port},
                                              {"imu.port", imu_port},
                                              {"operator.port", operator_port}};
  for (const auto& [name, p] : ports) {
    if (p < 1024 || p + nb > 65535) return fail(why, std::string("config: ") + name + ": out of range");
  }
  if (std::abs(runtime_port - robot_port) < nb) {
    return fail(why, "config: udp.robot_port: overlaps udp.runtime_port's " + std::to_string(nb) + " ports");
  }
  for (const auto& [name, p] : {ports[2], ports[3]}) {
    for (int base : {runtime_port, robot_port}) {
      if (p >= base && p < base + nb) return fail(why, std::string("config: ") + name + ": overlaps a bus port");
    }
  }
  if (imu_port == operator_port) return fail(why, "config: operator.port: equals imu.port");
  const std::pair<const char*, double> positive[] = {
      {"operator.max_acceleration", max_acceleration},
      {"operator.max_yaw_acceleration", max_yaw_acceleration},
      {"startup.enable_timeout_s", enable_timeout},
      {"startup.stand_time_s", stand_time},
      {"safety.watchdog_ms", watchdog},
      {"safety.damping_kd", damping_kd},
      {"safety.max_tilt_deg", max_tilt}};
  for (const auto& [name, v] : positive) {
    if (!std::isfinite(v) || v <= 0.0) return fail(why, std::string("config: ") + name + ": must be > 0");
  }
  if (!std::isfinite(blend_time) || blend_time < 0.0) return fail(why, "config: startup.blend_time_s: must be >= 0");
  if (watchdog > 0.5) return fail(why, "config: safety.watchdog_ms: at most 500");
  if (watchdog * rate_hz < 1.0) return fail(why, "config: safety.watchdog_ms: shorter than one loop period");
  if (max_tilt >= std::numbers::pi / 2) return fail(why, "config: safety.max_tilt_deg: must be < 90");

  for (int s = 0; s < model::kBipedDofs; ++s) {
    const JointConfig& j = joints[s];
    const std::string p = "config: joints." + j.name + ".";
    std::string w;
    if (!j.ranges.validate(&w)) return fail(why, p + "ranges." + w);
    if (j.bus < 0 || j.bus >= nb) return fail(why, p + "bus: not in can.buses");
    if (j.motor_id == master_id || j.motor_id > 255) return fail(why, p + "motor_id: must be 1..255 and not can.master_id");
    for (int k = 0; k < s; ++k) {
      if (joints[k].bus == j.bus && joints[k].motor_id == j.motor_id) {
        return fail(why, p + "motor_id: also used by " + joints[k].name + " on the same bus");
      }
    }
    if (j.direction != 1 && j.direction != -1) return fail(why, p + "direction: expected 1 or -1");
    if (!std::isfinite(j.gear_ratio) || j.gear_ratio <= 0.0) return fail(why, p + "gear_ratio: must be > 0");
    if (!std::isfinite(j.torque_limit) || j.torque_limit <= 0.0 ||
        j.torque_limit > std::min(-j.ranges.torque.min, j.ranges.torque.max)) {
      return fail(why, p + "torque_limit: must be > 0 and inside ranges.torque");
    }
    const double lo = j.motor_position(j.soft_limits.min), hi = j.motor_position(j.soft_limits.max);
    if (!j.ranges.position.contains(std::min(lo, hi)) || !j.ranges.position.contains(std::max(lo, hi))) {
      return fail(why, p + "soft_limits: outside ranges.position at the motor");
    }
    if (!std::isfinite(j.velocity_limit) || j.velocity_limit <= 0.0 ||
        !j.ranges.velocity.contains(j.velocity_limit * j.gear_ratio) ||
        !j.ranges.velocity.contains(-j.velocity_limit * j.gear_ratio)) {
      return fail(why, p + "velocity_limit: must be > 0 and inside ranges.velocity at the motor");
    }
    if (!std::isfinite(j.kp) || j.kp <= 0.0 || !j.ranges.kp.contains(j.motor_gain(j.kp))) {
      return fail(why, p + "kp: must be > 0 and inside ranges.kp at the motor");
    }
    if (!std::isfinite(j.kd) || j.kd < 0.0 || !j.ranges.kd.contains(j.motor_gain(j.kd))) {
      return fail(why, p + "kd: must be >= 0 and inside ranges.kd at the motor");
    }
    if (!j.ranges.kd.contains(j.motor_gain(damping_kd))) {
      return fail(why, p + "ranges.kd: does not hold safety.damping_kd at the motor");
    }
  }
  return true;
}

std::optional<RuntimeConfig> parse_config(const std::string& yaml, const std::string& base_dir,
                                          std::string* why) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    fail(why, std::string("config: not YAML: ") + e.what());
    return std::nullopt;
  }
  Reader r(why);
  RuntimeConfig c;
  if (!r.map(root, "", {"robot", "loop", "can", "udp", "imu", "operator", "startup", "safety", "joints"})) {
    return std::nullopt;
  }
  const YAML::Node robot = root["robot"], loop = root["loop"], can = root["can"], udp = root["udp"],
                   imu = root["imu"], op = root["operator"], start = root["startup"],
                   safety = root["safety"], joints = root["joints"];
  long priority = 0, master = 0;
  double watchdog_ms = 0.0, tilt_deg = 0.0;
  const bool ok =
      r.map(robot, "robot", {"urdf", "stand_hip_height"}) && r.text(robot["urdf"], "robot.urdf", &c.urdf) &&
      r.number(robot["stand_hip_height"], "robot.stand_hip_height", &c.stand_hip_height) &&
      r.map(loop, "loop", {"rate_hz", "realtime_priority"}) &&
      r.number(loop["rate_hz"], "loop.rate_hz", &c.rate_hz) &&
      r.integer(loop["realtime_priority"], "loop.realtime_priority", 1, 99, &priority) &&
      r.map(can, "can", {"buses", "master_id"}) &&
      r.integer(can["master_id"], "can.master_id", 0, 0x7FF, &master) &&
      r.map(udp, "udp", {"host", "runtime_port", "robot_port"}) &&
      r.text(udp["host"], "udp.host", &c.udp_host) &&
      port(r, udp["runtime_port"], "udp.runtime_port", &c.runtime_port) &&
      port(r, udp["robot_port"], "udp.robot_port", &c.robot_port) &&
      r.map(imu, "imu", {"source", "port"}) && r.text(imu["source"], "imu.source", &c.imu_source) &&
      port(r, imu["port"], "imu.port", &c.imu_port) &&
      r.map(op, "operator", {"port", "max_acceleration", "max_yaw_acceleration"}) &&
      port(r, op["port"], "operator.port", &c.operator_port) &&
      r.number(op["max_acceleration"], "operator.max_acceleration", &c.max_acceleration) &&
      r.number(op["max_yaw_acceleration"], "operator.max_yaw_acceleration", &c.max_yaw_acceleration) &&
      r.map(start, "startup", {"enable_timeout_s", "stand_time_s", "blend_time_s"}) &&
      r.number(start["enable_timeout_s"], "startup.enable_timeout_s", &c.enable_timeout) &&
      r.number(start["stand_time_s"], "startup.stand_time_s", &c.stand_time) &&
      r.number(start["blend_time_s"], "startup.blend_time_s", &c.blend_time) &&
      r.map(safety, "safety", {"watchdog_ms", "damping_kd", "max_tilt_deg"}) &&
      r.number(safety["watchdog_ms"], "safety.watchdog_ms", &watchdog_ms) &&
      r.number(safety["damping_kd"], "safety.damping_kd", &c.damping_kd) &&
      r.number(safety["max_tilt_deg"], "safety.max_tilt_deg", &tilt_deg);
  if (!ok) return std::nullopt;
  c.realtime_priority = static_cast<int>(priority);
  c.master_id = static_cast<std::uint32_t>(master);
  c.watchdog = watchdog_ms * 1e-3;
  c.max_tilt = tilt_deg * std::numbers::pi / 180.0;
  const YAML::Node buses = can["buses"];
  if (!buses.IsSequence() || buses.size() == 0) {
    r.error("can.buses", "expected a list of interface names");
    return std::nullopt;
  }
  for (size_t i = 0; i < buses.size(); ++i) {
    std::string name;
    if (!r.text(buses[i], "can.buses[" + std::to_string(i) + "]", &name)) return std::nullopt;
    c.buses.push_back(name);
  }
  if (!joints.IsMap()) {
    r.error("joints", "expected a map");
    return std::nullopt;
  }
  for (const auto& kv : joints) {
    const std::string key = kv.first.as<std::string>();
    if (slot_of(key) < 0) {
      r.error("joints." + key, "unknown key (not a joint of the biped)");
      return std::nullopt;
    }
  }
  for (int s = 0; s < model::kBipedDofs; ++s) {
    const std::string name = model::joint_name(s);
    c.joints[s].name = name;
    if (!joints[name]) {
      r.error("joints." + name, "missing");
      return std::nullopt;
    }
    if (!read_joint(r, joints[name], "joints." + name, c.buses, &c.joints[s])) return std::nullopt;
  }
  if (!std::filesystem::path(c.urdf).is_absolute()) {
    c.urdf = (std::filesystem::path(base_dir) / c.urdf).lexically_normal().string();
  }
  if (!c.validate(why)) return std::nullopt;
  return c;
}

std::optional<RuntimeConfig> load_config(const std::string& path, std::string* why) {
  std::ifstream in(path);
  if (!in) {
    fail(why, "config: cannot read '" + path + "'");
    return std::nullopt;
  }
  std::ostringstream text;
  text << in.rdbuf();
  const std::string dir = std::filesystem::absolute(path).parent_path().string();
  return parse_config(text.str(), dir, why);
}

}  // namespace stoft::runtime
