#include "config_command.h"

#include <algorithm>
#include <filesystem>
#include <iostream>

#include <CLI/CLI.hpp>

#include "stoft/reports/command_config.h"
#include "stoft/reports/problem_io.h"
#include "stoft/config/schema.h"

namespace stoft::cli {

using namespace stoft::reports;
namespace {

constexpr int kExitBadInput = 2;

int refuse(const std::string& message) {
  std::string line = message;
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  std::cerr << "stoft: " << line << '\n';
  return kExitBadInput;
}

// The commands with a tree of their own, comma-separated (for --command's help and refusal).
std::string command_names() {
  std::string names;
  for (const auto& n : command_config_names()) names += (names.empty() ? "" : ", ") + n;
  return names;
}

int refuse_unknown_command(const std::string& name) {
  return refuse("--command: unknown command '" + name + "' (valid: " + command_names() + ")");
}

}  // namespace

bool ConfigFlags::given() const {
  return (file_option != nullptr && file_option->count() > 0) ||
         (set_option != nullptr && set_option->count() > 0);
}

void add_config_flags(CLI::App* app, ConfigFlags* flags, const std::string& tree) {
  flags->tree = tree;
  flags->file_option =
      app->add_option("--config", flags->file,
                      "Configuration file (YAML or JSON; keys as `stoft config schema` lists them, "
                      "nested or dotted; a sweep's run.json reruns that sweep); --set and the "
                      "flags override it")
          ->type_name("FILE");
  flags->set_option = app->add_option("--set", flags->sets,
                                      "KEY=VALUE over the configuration (repeatable; vectors "
                                      "X,Y,Z, lists ';'-separated); the flags override it")
                          ->type_name("KEY=VALUE")
                          ->allow_extra_args(false);
}

bool config_document(const ConfigFlags& flags, config::Json* out, std::string* why) {
  nlohmann::json document;
  if (flags.file_option != nullptr && flags.file_option->count() > 0) {
    std::string reason;
    if (!read_document(flags.file, &document, &reason)) {
      *why = "--config: " + reason;
      return false;
    }
  }
  *out = document.is_null() ? config::Json() : config::Json(document);
  return true;
}

std::string config_refusal(const ConfigFlags& flags, const std::string& given) {
  // An unknown key's hint names the command's own tree.
  std::string reason = given;
  const std::string generic = "(see `stoft config schema`)";
  if (const auto at = reason.find(generic); at != std::string::npos && !flags.tree.empty()) {
    reason.replace(at, generic.size(), "(see `stoft config schema --command " + flags.tree + "`)");
  }
  // A --set's message names its flag already; the rest came from the file.
  const bool file = flags.file_option != nullptr && flags.file_option->count() > 0;
  if (reason.rfind("--set", 0) == 0) return reason;
  if (!file) return "--set " + reason;
  // From the file, or a --set value the checks refused after both were applied.
  return (flags.sets.empty() ? "--config '" + flags.file + "': " : std::string()) + reason;
}

bool load_config(const ConfigFlags& flags, config::RunConfig* out, std::string* why) {
  return load_config(flags, config::run_schema(), out, why);
}

ConfigCommand::ConfigCommand(CLI::App& app) {
  CLI::App* c = app.add_subcommand("config", "The configuration trees: `stoft sim`'s and `stoft sweep`'s, or another command's with --command NAME");
  c->require_subcommand(1);
  show_ = c->add_subcommand(
      "show", "Print the full effective configuration (defaults, then --config, then --set) as JSON");
  add_config_flags(show_, &flags_);
  show_->add_option("--command", show_command_,
                    "Another command's tree instead of sim's and sweep's (runtime: --config is the "
                    "robot's YAML, default runtime/config/pearl.yaml): " +
                        command_names());
  schema_ = c->add_subcommand(
      "schema", "Print every key: name, type, unit, default, range and a one-line description");
  schema_->add_option("--format", format_, "text (aligned columns, default), md (a Markdown table) or tsv");
  schema_->add_option("--command", command_,
                      "The tree of another command's --config/--set instead of sim's and sweep's: " +
                          command_names());
}

bool ConfigCommand::parsed() const { return show_->parsed() || schema_->parsed(); }

int ConfigCommand::run() const {
  if (show_->parsed()) {
    std::string why;
    if (show_->count("--command") > 0) {
      config::Json document, tree;
      if (!config_document(flags_, &document, &why)) return refuse(why);
      const std::string base = std::filesystem::path(flags_.file).parent_path().string();
      switch (show_command(show_command_, document, base, flags_.sets, &tree, &why)) {
        case ShowStatus::shown:
          std::cout << tree.dump(2) << '\n';
          return 0;
        case ShowStatus::refused: {
          ConfigFlags named = flags_;
          named.tree = show_command_;
          return refuse(config_refusal(named, why));
        }
        case ShowStatus::unknown_command: break;
      }
      return refuse_unknown_command(show_command_);
    }
    config::RunConfig c;
    if (!load_config(flags_, &c, &why)) return refuse(why);
    std::cout << config::run_schema().to_tree(c).dump(2) << '\n';
    return 0;
  }
  if (format_ != "text" && format_ != "md" && format_ != "tsv") {
    return refuse("--format: expected text, md or tsv, got '" + format_ + "'");
  }
  const std::vector<std::string> header = {"key", "type", "unit", "default", "range", "description"};
  auto rows = config::describe(config::run_schema(), config::RunConfig{});
  if (schema_->count("--command") > 0 && !describe_command(command_, &rows)) {
    return refuse_unknown_command(command_);
  }
  if (format_ == "tsv" || format_ == "md") {
    const std::string sep = format_ == "tsv" ? "\t" : " | ";
    const std::string open = format_ == "md" ? "| " : "", close = format_ == "md" ? " |" : "";
    auto line = [&](const std::vector<std::string>& r) {
      std::string out = open;
      for (std::size_t i = 0; i < r.size(); ++i) out += (i ? sep : "") + r[i];
      return out + close;
    };
    std::cout << line(header) << '\n';
    if (format_ == "md") std::cout << "|---|---|---|---|---|---|\n";
    for (const auto& r : rows) std::cout << line(r) << '\n';
    return 0;
  }
  std::vector<std::size_t> width(header.size() - 1, 0);
  rows.insert(rows.begin(), header);
  for (const auto& r : rows) {
    for (std::size_t i = 0; i + 1 < r.size(); ++i) width[i] = std::max(width[i], r[i].size());
  }
  for (const auto& r : rows) {
    std::string out;
    for (std::size_t i = 0; i + 1 < r.size(); ++i) {
      out += r[i] + std::string(width[i] - r[i].size() + 2, ' ');
    }
    std::cout << out << r.back() << '\n';
  }
  return 0;
}

}  // namespace stoft::cli
