#include "stoft/runtime/config_tree.h"

#include <filesystem>
#include <numbers>

#include "stoft/config/control_tables.h"
#include "stoft/model/fail.h"

namespace stoft::runtime {
namespace {

using config::Json;
using config::KeyInfo;
using config::Kind;
using config::kUnbounded;
using config::Table;

constexpr double kDegree = std::numbers::pi / 180.0;

KeyInfo key(std::string name, Kind kind, std::string unit, double lo, double hi,
            std::string description, bool lo_open = false, bool hi_open = false) {
  return KeyInfo{std::move(name), kind, std::move(unit), lo, hi, lo_open, hi_open, {},
                 std::move(description), kind == Kind::numbers ? 2u : 0u};
}
KeyInfo text_key(std::string name, std::string description) {
  return key(std::move(name), Kind::text, "", -kUnbounded, kUnbounded, std::move(description));
}

Json range_json(const Range& r) { return Json::array({r.min, r.max}); }
Range range_of(const Json& v) { return Range{v[0].get<double>(), v[1].get<double>()}; }

// Each joint's bus index from its name (-1 when the name is not one of the buses).
void resolve_buses(RuntimeConfig& c) {
  for (JointConfig& j : c.joints) {
    j.bus = -1;
    for (std::size_t i = 0; i < c.buses.size(); ++i) {
      if (c.buses[i] == j.bus_name) j.bus = static_cast<int>(i);
    }
  }
}

// The sections of the robot's file but the joints.
void add_sections(Table<RuntimeConfig>& t) {
  using C = RuntimeConfig;
  auto number = [&t](std::string name, double C::*field, std::string unit, double lo, double hi,
                     std::string description, bool lo_open = false, bool hi_open = false) {
    t.add(key("runtime." + name, Kind::number, std::move(unit), lo, hi, std::move(description), lo_open, hi_open),
          [field](const C& c) { return Json(c.*field); },
          [field](C& c, const Json& v) { c.*field = v.get<double>(); });
  };
  auto integer = [&t](std::string name, int C::*field, double lo, double hi, std::string description) {
    t.add(key("runtime." + name, Kind::integer, "", lo, hi, std::move(description)),
          [field](const C& c) { return Json(c.*field); },
          [field](C& c, const Json& v) { c.*field = v.get<int>(); });
  };
  auto text = [&t](std::string name, std::string C::*field, std::string description) {
    t.add(text_key("runtime." + name, std::move(description)), [field](const C& c) { return Json(c.*field); },
          [field](C& c, const Json& v) { c.*field = v.get<std::string>(); });
  };
  text("robot.urdf", &C::urdf, "robot description (relative: to the file's folder)");
  number("robot.stand_hip_height", &C::stand_hip_height, "m", 0.2, 2.0,
         "hip height of the stand pose the start-up moves to", true);
  number("loop.rate_hz", &C::rate_hz, "Hz", 100.0, 4000.0, "control loop rate (the controller's 1 / control_dt)");
  integer("loop.realtime_priority", &C::realtime_priority, 1, 99, "SCHED_FIFO priority, when permitted");
  t.add(KeyInfo{"runtime.can.buses", Kind::list, "", -kUnbounded, kUnbounded, false, false, {},
                "SocketCAN interface names, in bus index order (1 to 8)"},
        [](const C& c) { return Json(c.buses); },
        [](C& c, const Json& v) {
          c.buses = v.get<std::vector<std::string>>();
          resolve_buses(c);
        });
  t.add(key("runtime.can.master_id", Kind::integer, "", 0, 0x7FF, "CAN id the motors' replies carry"),
        [](const C& c) { return Json(c.master_id); },
        [](C& c, const Json& v) { c.master_id = v.get<std::uint32_t>(); });
  text("udp.host", &C::udp_host, "--transport udp: the emulated robot's host");
  integer("udp.runtime_port", &C::runtime_port, 1024, 65535, "--transport udp: bus i's port here is this + i");
  integer("udp.robot_port", &C::robot_port, 1024, 65535, "--transport udp: bus i's port at the robot is this + i");
  t.add(KeyInfo{"runtime.imu.source", Kind::choice, "", -kUnbounded, kUnbounded, false, false, {"udp"},
                "IMU samples: UDP datagrams (runtime/imu.h)"},
        [](const C& c) { return Json(c.imu_source); },
        [](C& c, const Json& v) { c.imu_source = v.get<std::string>(); });
  integer("imu.port", &C::imu_port, 1024, 65535, "UDP port of the IMU datagrams");
  integer("operator.port", &C::operator_port, 1024, 65535, "UDP port of the operator's JSON commands (loopback)");
  number("operator.max_acceleration", &C::max_acceleration, "m/s^2", 0.0, kUnbounded,
         "ramp of the walking command", true);
  number("operator.max_yaw_acceleration", &C::max_yaw_acceleration, "rad/s^2", 0.0, kUnbounded,
         "ramp of the turning command", true);
  number("startup.enable_timeout_s", &C::enable_timeout, "s", 0.0, kUnbounded,
         "wait for every motor's first reply", true);
  number("startup.stand_time_s", &C::stand_time, "s", 0.0, kUnbounded,
         "from the read pose to the stand pose (joint PD)", true);
  number("startup.blend_time_s", &C::blend_time, "s", 0.0, kUnbounded,
         "the controller's torques replace the stand-up PD over this time");
  t.add(key("runtime.safety.watchdog_ms", Kind::number, "ms", 0.0, 500.0,
            "a motor's reply (or an IMU sample) older than this: damping; at least one loop period", true),
        [](const C& c) { return Json(c.watchdog * 1e3); },
        [](C& c, const Json& v) { c.watchdog = v.get<double>() * 1e-3; });
  number("safety.damping_kd", &C::damping_kd, "N m s/rad", 0.0, kUnbounded, "joint damping in damping mode", true);
  t.add(key("runtime.safety.max_tilt_deg", Kind::number, "deg", 0.0, 90.0,
            "roll or pitch past this: damping", true, true),
        [](const C& c) { return Json(c.max_tilt / kDegree); },
        [](C& c, const Json& v) { c.max_tilt = v.get<double>() * kDegree; });
}

// One joint's keys, read and written on the joint of `slot`.
void add_joint(Table<RuntimeConfig>& t, int slot) {
  using C = RuntimeConfig;
  using J = JointConfig;
  const std::string p = "runtime.joints." + std::string(model::joint_name(slot)) + ".";
  auto number = [&](const std::string& name, double J::*field, std::string unit, double lo, double hi,
                    std::string description, bool lo_open = false) {
    t.add(key(p + name, Kind::number, std::move(unit), lo, hi, std::move(description), lo_open),
          [slot, field](const C& c) { return Json(c.joints[slot].*field); },
          [slot, field](C& c, const Json& v) { c.joints[slot].*field = v.get<double>(); });
  };
  auto range = [&](const std::string& name, Range J::*field, MotorRanges J::*ranges, Range MotorRanges::*sub,
                   std::string unit, std::string description) {
    auto get = [=](const C& c) -> const Range& {
      const J& j = c.joints[slot];
      return field != nullptr ? j.*field : j.*ranges.*sub;
    };
    t.add(key(p + name, Kind::numbers, std::move(unit), -kUnbounded, kUnbounded, std::move(description)),
          [get](const C& c) { return range_json(get(c)); },
          [=](C& c, const Json& v) {
            J& j = c.joints[slot];
            (field != nullptr ? j.*field : j.*ranges.*sub) = range_of(v);
          });
  };
  t.add(text_key(p + "bus", "the bus (one of runtime.can.buses) the joint's motor is on"),
        [slot](const C& c) { return Json(c.joints[slot].bus_name); },
        [slot](C& c, const Json& v) {
          c.joints[slot].bus_name = v.get<std::string>();
          resolve_buses(c);
        });
  t.add(key(p + "motor_id", Kind::integer, "", 1, 255, "the motor's CAN id on its bus"),
        [slot](const C& c) { return Json(c.joints[slot].motor_id); },
        [slot](C& c, const Json& v) { c.joints[slot].motor_id = v.get<std::uint32_t>(); });
  t.add(key(p + "direction", Kind::integer, "", -1, 1, "+1 or -1: joint = direction (motor - zero_offset) / gear_ratio"),
        [slot](const C& c) { return Json(c.joints[slot].direction); },
        [slot](C& c, const Json& v) { c.joints[slot].direction = v.get<int>(); });
  number("zero_offset", &J::zero_offset, "rad", -kUnbounded, kUnbounded, "motor position at joint zero (motor units)");
  number("gear_ratio", &J::gear_ratio, "", 0.0, kUnbounded, "motor turns per joint turn beyond the motor's gearbox", true);
  range("ranges.position", nullptr, &J::ranges, &MotorRanges::position, "rad", "the firmware's position range [min, max]");
  range("ranges.velocity", nullptr, &J::ranges, &MotorRanges::velocity, "rad/s", "the firmware's velocity range [min, max]");
  range("ranges.torque", nullptr, &J::ranges, &MotorRanges::torque, "N m", "the firmware's torque range [min, max]");
  range("ranges.kp", nullptr, &J::ranges, &MotorRanges::kp, "N m/rad", "the firmware's kp range [0, max]");
  range("ranges.kd", nullptr, &J::ranges, &MotorRanges::kd, "N m s/rad", "the firmware's kd range [0, max]");
  number("torque_limit", &J::torque_limit, "N m", 0.0, kUnbounded, "commands stay within it (motor units, inside ranges.torque)", true);
  range("soft_limits", &J::soft_limits, nullptr, nullptr, "rad", "joint range [min, max]; past it, damping");
  number("velocity_limit", &J::velocity_limit, "rad/s", 0.0, kUnbounded, "joint speed past which damping", true);
  number("kp", &J::kp, "N m/rad", 0.0, kUnbounded, "joint stiffness of the stand-up", true);
  number("kd", &J::kd, "N m s/rad", 0.0, kUnbounded, "joint damping of the stand-up");
}

bool starts_with(const std::string& text, const std::string& prefix) {
  return text.compare(0, prefix.size(), prefix) == 0;
}

// The tree's name of a file's key: runtime.* unless it is controller.* or mpc.* already.
std::string tree_name(const std::string& key) {
  if (starts_with(key, "runtime.") || starts_with(key, "controller.") || starts_with(key, "mpc.")) return key;
  return "runtime." + key;
}

// A file's key the table does not hold, named with the table's hint.
std::string unknown_key(const std::string& name) {
  const std::string joints = "runtime.joints.";
  if (starts_with(name, joints)) {
    const std::string joint = name.substr(joints.size(), name.find('.', joints.size()) - joints.size());
    bool known = false;
    for (int s = 0; s < model::kBipedDofs; ++s) known = known || joint == model::joint_name(s);
    if (!known) return joints + joint + ": not a joint of the biped";
  }
  RuntimeConfig probe;
  std::string reason;
  runtime_schema().apply({{name, Json()}}, &probe, &reason);
  return reason;
}

// The document's values under their tree names, the file's urdf taken from base_dir, every
// runtime.* key present; false with the message (no "config: " yet).
bool file_values(const nlohmann::json& document, const std::string& base_dir, Json* flat, std::string* why) {
  Json tree(document);
  if (tree.is_object() && tree.contains("config") && tree.at("config").is_object()) tree = tree.at("config");
  config::Values values;
  if (!config::flatten(tree, &values, why)) return false;
  *flat = Json::object();
  for (auto& [file_key, value] : values) {
    const std::string name = tree_name(file_key);
    if (runtime_schema().find(name) == nullptr) return fail(why, unknown_key(name));
    if (flat->contains(name)) return fail(why, name + ": given twice");
    if (name == "runtime.robot.urdf" && value.is_string() && !value.get<std::string>().empty() &&
        !std::filesystem::path(value.get<std::string>()).is_absolute()) {
      value = (std::filesystem::path(base_dir) / value.get<std::string>()).lexically_normal().string();
    }
    (*flat)[name] = value;
  }
  for (const auto& k : runtime_schema().keys()) {
    if (starts_with(k.info.name, "runtime.") && !flat->contains(k.info.name)) return fail(why, k.info.name + ": missing");
  }
  return true;
}

}  // namespace

const Table<RuntimeConfig>& runtime_schema() {
  static const Table<RuntimeConfig> t = [] {
    Table<RuntimeConfig> t;
    add_sections(t);
    for (int s = 0; s < model::kBipedDofs; ++s) add_joint(t, s);
    // validate() names the file's keys ("config: safety.watchdog_ms: ...").
    t.check([](const RuntimeConfig& c, std::string* why) { return c.validate(why); }, {{"config: ", "runtime."}});
    t.mount("controller", &RuntimeConfig::controller, config::controller_table());
    t.mount("mpc", &RuntimeConfig::mpc, config::mpc_table());
    return t;
  }();
  return t;
}

bool load_runtime_tree(const nlohmann::json& document, const std::string& base_dir,
                       const std::vector<std::string>& sets, RuntimeConfig* config, std::string* why) {
  auto refuse = [why, &sets](std::string message) {
    const std::string generic = "(see `stoft config schema`)";
    if (const auto at = message.find(generic); at != std::string::npos) {
      message.replace(at, generic.size(), "(see `stoft config schema --command runtime`)");
    }
    // A value a --set gave, refused after parsing (its range), is named as that --set's.
    for (const std::string& set : sets) {
      const std::string key = set.substr(0, set.find('='));
      if (!key.empty() && starts_with(message, key + ":")) return fail(why, "--set " + message);
    }
    return fail(why, starts_with(message, "--set") ? message : "config: " + message);
  };
  Json flat;
  std::string reason;
  if (!file_values(document, base_dir, &flat, &reason)) return refuse(reason);
  RuntimeConfig c;
  if (!config::load_tree(runtime_schema(), flat, sets, &c, &reason)) return refuse(reason);
  *config = std::move(c);
  return true;
}

config::Json runtime_tree(const RuntimeConfig& config) { return runtime_schema().to_tree(config); }

std::vector<std::vector<std::string>> describe_runtime() {
  const RuntimeConfig defaults;
  auto rows = config::describe(runtime_schema(), defaults);
  // A file must give every runtime.* key: the struct's in-code value is no default of the file's.
  for (auto& row : rows) {
    if (starts_with(row[0], "runtime.")) row[3] = "required";
  }
  return rows;
}

}  // namespace stoft::runtime
