#pragma once
// Every output records the full effective configuration it was made with (the defaults, then
// --config, --set and the flags applied), so that `--config <that record>` reruns it exactly.
// One place per kind of output, whether or not --config/--set was given:
//   a JSON output         its "config" member (config::load_tree reads it from there)
//   a directory report    DIR/config.json, the tree itself, named by report.md's
//                         "Configuration" line (a sweep keeps it inside DIR/run.json)
//   a CSV-only output     the sidecar FILE.config.json beside FILE
// The commands build the tree with their table's to_tree; these helpers put it in its place.

#include <string>

#include <nlohmann/json.hpp>

#include "stoft/config/schema.h"

namespace stoft::reports {

// The name of a directory report's record.
inline constexpr const char* kConfigFile = "config.json";

// Puts `tree` under (*output)["config"], for either flavour of nlohmann JSON.
template <class J>
void record_config(J* output, const config::Json& tree) {
  (*output)["config"] = J::parse(tree.dump());
}

// The text of a config.json or a sidecar: the tree indented by two, one final newline.
std::string config_text(const config::Json& tree);

// The sidecar's path of a CSV-only output: FILE.config.json.
std::string config_sidecar(const std::string& file);

// report.md's pointer to its record, one line without the newline: "Configuration:
// `config.json` beside this report holds ...; `RERUN --config RECORD` reruns it." (RECORD: the
// record's path as the command line would give it).
std::string configuration_line(const std::string& record, const std::string& rerun);

}  // namespace stoft::reports
