#include "stoft/runtime/config.h"

#include <cmath>
#include <filesystem>
#include <numbers>

#include "stoft/config/document.h"
#include "stoft/model/fail.h"
#include "stoft/runtime/config_tree.h"

namespace stoft::runtime {

std::array<JointConfig, model::kBipedDofs> RuntimeConfig::named_joints() {
  std::array<JointConfig, model::kBipedDofs> joints;
  for (int s = 0; s < model::kBipedDofs; ++s) joints[s].name = model::joint_name(s);
  return joints;
}

int RuntimeConfig::joint_of(int bus, std::uint32_t motor_id) const {
  for (int s = 0; s < model::kBipedDofs; ++s) {
    if (joints[s].bus == bus && joints[s].motor_id == motor_id) return s;
  }
  return -1;
}

bool RuntimeConfig::validate(std::string* why) const {
  if (urdf.empty()) return fail(why, "config: robot.urdf: empty");
  if (udp_host.empty()) return fail(why, "config: udp.host: empty");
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
    if (buses[i].empty()) return fail(why, "config: can.buses: an empty interface name");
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
    if (!std::isfinite(j.soft_limits.min) || !std::isfinite(j.soft_limits.max) ||
        !(j.soft_limits.min < j.soft_limits.max)) {
      return fail(why, p + "soft_limits: needs finite min < max");
    }
    if (j.bus < 0 || j.bus >= nb) return fail(why, p + "bus: '" + j.bus_name + "' is not in can.buses");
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
  nlohmann::json document;
  std::string reason;
  if (!config::parse_document(yaml, false, "the runtime's YAML", &document, &reason)) {
    fail(why, "config: " + reason);
    return std::nullopt;
  }
  RuntimeConfig c;
  if (!load_runtime_tree(document, base_dir, {}, &c, why)) return std::nullopt;
  return c;
}

std::optional<RuntimeConfig> load_config(const std::string& path, std::string* why,
                                         const std::vector<std::string>& sets) {
  nlohmann::json document;
  std::string reason;
  if (!config::read_document(path, &document, &reason)) {
    fail(why, "config: " + reason);
    return std::nullopt;
  }
  const std::string dir = std::filesystem::absolute(path).parent_path().string();
  RuntimeConfig c;
  if (!load_runtime_tree(document, dir, sets, &c, why)) return std::nullopt;
  return c;
}

}  // namespace stoft::runtime
