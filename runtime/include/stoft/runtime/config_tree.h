#pragma once
// The runtime's configuration tree (config/schema.h): the keys `stoft-runtime --config FILE
// --set KEY=VALUE` reads and `stoft config schema --command runtime` lists, from one table.
//
//   runtime.robot.*, runtime.loop.*, runtime.can.*, runtime.udp.*, runtime.imu.*,
//   runtime.operator.*, runtime.startup.*, runtime.safety.*   the robot's file (config.h)
//   runtime.joints.<joint>.<field>    per joint; <joint> is its model::joint_name (left_knee)
//   controller.*, mpc.*               control/'s tables (config/control_tables.h)
//
// A file may leave out the leading "runtime." (the robot's YAML does: its safety.watchdog_ms is
// runtime.safety.watchdog_ms), and must then give every runtime.* key. The JSON stoft-runtime
// prints holds the run's effective tree under "config", so `--config` on it reruns the run.
// Values are in the file's units (watchdog_ms in ms, max_tilt_deg in degrees); a joint's
// ranges.* and soft_limits are [min, max] lists of numbers (text "MIN,MAX").

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "stoft/config/schema.h"
#include "stoft/runtime/config.h"

namespace stoft::runtime {

const config::Table<RuntimeConfig>& runtime_schema();

// The document (a mapping, nested or dotted; or a run's printed JSON, whose "config" member is
// used), then the --set texts, onto a default RuntimeConfig; every check run. A relative
// runtime.robot.urdf in the document is taken from `base_dir`. False with one line naming the
// dotted key in *why ("--set KEY: ..." for a --set, "config: KEY: ..." otherwise).
bool load_runtime_tree(const nlohmann::json& document, const std::string& base_dir,
                       const std::vector<std::string>& sets, RuntimeConfig* config, std::string* why);

// The effective tree of `config`, nested by the dots.
config::Json runtime_tree(const RuntimeConfig& config);

// `stoft config schema --command runtime`'s rows (config::describe over a default
// RuntimeConfig), the default of every runtime.* key shown as "required".
std::vector<std::vector<std::string>> describe_runtime();

}  // namespace stoft::runtime
