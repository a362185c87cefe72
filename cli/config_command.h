#pragma once
// `stoft config show` (the full effective configuration tree, defaults included) and `stoft
// config schema` (every key: type, unit, default, range, description), both from
// config/run_config.h's table; and the --config FILE / --set KEY=VALUE flags the commands share.

#include <string>
#include <vector>

#include "stoft/config/run_config.h"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace stoft::cli {

struct ConfigFlags {
  std::string file;
  std::vector<std::string> sets;
  CLI::Option* file_option = nullptr;
  CLI::Option* set_option = nullptr;
  bool given() const;
};

// Adds --config FILE and --set KEY=VALUE (repeatable) to `app`.
void add_config_flags(CLI::App* app, ConfigFlags* flags);

// Defaults, then the file (YAML or JSON, a run.json too), then the --set values, onto *config.
// False with one line in *why naming the flag and the dotted key.
bool load_config(const ConfigFlags& flags, config::RunConfig* config, std::string* why);

class ConfigCommand {
 public:
  explicit ConfigCommand(CLI::App& app);
  bool parsed() const;
  // 0 printed, 2 bad input.
  int run() const;

 private:
  CLI::App* show_ = nullptr;
  CLI::App* schema_ = nullptr;
  ConfigFlags flags_;
  std::string format_ = "text";
};

}  // namespace stoft::cli
