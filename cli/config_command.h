#pragma once
// `stoft config show` (the full effective configuration tree, defaults included) and `stoft
// config schema` (every key: type, unit, default, range, description), both from
// config/run_config.h's table or, with --command NAME, another command's
// (stoft/reports/command_config.h); and the --config FILE / --set KEY=VALUE flags the commands
// share.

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
  // `stoft config schema --command NAME`'s name of the tree (empty: sim's and sweep's), which
  // a refusal's hint names.
  std::string tree;
  CLI::Option* file_option = nullptr;
  CLI::Option* set_option = nullptr;
  bool given() const;
};

// Adds --config FILE and --set KEY=VALUE (repeatable) to `app`; `tree` as ConfigFlags::tree.
void add_config_flags(CLI::App* app, ConfigFlags* flags, const std::string& tree = "");

// Defaults, then the file (YAML or JSON, a run.json too), then the --set values, onto *config.
// False with one line in *why naming the flag and the dotted key.
bool load_config(const ConfigFlags& flags, config::RunConfig* config, std::string* why);

// The --config file's document (null without one); false with "--config: ..." in *why.
bool config_document(const ConfigFlags& flags, config::Json* document, std::string* why);
// The one line of a refused load: a --set's message as it is, the file's with its name.
std::string config_refusal(const ConfigFlags& flags, const std::string& reason);

// load_config over any table (the commands' own trees, stoft/reports/command_config.h).
template <class T>
bool load_config(const ConfigFlags& flags, const config::Table<T>& table, T* out, std::string* why) {
  config::Json document;
  if (!config_document(flags, &document, why)) return false;
  std::string reason;
  if (config::load_tree(table, document, flags.sets, out, &reason)) return true;
  *why = config_refusal(flags, reason);
  return false;
}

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
  std::string command_;       // schema --command NAME: that command's tree
  std::string show_command_;  // show --command NAME
};

}  // namespace stoft::cli
