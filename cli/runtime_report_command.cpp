#include "runtime_report_command.h"

#include <filesystem>
#include <iostream>
#include <sstream>
#include <vector>

#include <CLI/CLI.hpp>

#include "stoft/model/assets.h"
#include "stoft/reports/runtime_report.h"

namespace stoft::cli {
namespace {

constexpr int kExitRunFailed = 1;
constexpr int kExitBadInput = 2;

// The stoft-runtime beside this binary (argv[0]'s folder when /proc/self/exe cannot be read).
std::string runtime_beside(const char* argv0) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ((ec ? fs::path(argv0) : self).parent_path() / "stoft-runtime").string();
}

std::vector<std::string> split_names(const std::string& list) {
  std::vector<std::string> names;
  std::stringstream items(list);
  std::string item;
  while (std::getline(items, item, ',')) names.push_back(item);
  return names;
}

}  // namespace

RuntimeReportCommand::RuntimeReportCommand(CLI::App& report) {
  command_ = report.add_subcommand(
      "runtime",
      "The deployable runtime's acceptance runs (stoft-runtime as a child process against the emulated "
      "robot in this one, on the config's loopback ports; about four minutes) and their report: "
      "DIR/report.md and DIR/runs.json.");
  command_->add_option("--runtime", runtime_, "The stoft-runtime binary (default: beside this one)");
  command_->add_option("--config", config_,
                       "The robot's runtime YAML, or a report's config.json (default: "
                       "runtime/config/pearl.yaml)");
  command_->add_option("--set", sets_,
                       "KEY=VALUE over the robot's configuration (keys of `stoft config schema "
                       "--command runtime`; repeatable), for every run and the emulated robot")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  command_->add_option("--out", out_, "Output folder (default reports/runtime)");
  command_->add_option("--only", only_, "Comma list of run names to make (default: all)");
}

bool RuntimeReportCommand::parsed() const { return command_->parsed(); }

int RuntimeReportCommand::run(const char* argv0) const {
  reports::RuntimeReportOptions options;
  // The assets (runtime/config/ among them) under the asset root, stoft/model/assets.h.
  options.config = config_.empty() ? model::asset_root() + "/runtime/config/pearl.yaml" : config_;
  options.runtime = runtime_.empty() ? runtime_beside(argv0) : runtime_;
  options.out = out_;
  options.only = split_names(only_);
  options.sets = sets_;
  if (!config_.empty()) options.command += " --config " + config_;
  for (const std::string& set : sets_) options.command += " --set " + set;
  if (!out_.empty() && out_ != "reports/runtime") options.command += " --out " + out_;
  if (!only_.empty()) options.command += " --only " + only_;
  options.on_run = [](const std::string& name) { std::cerr << "report runtime: " << name << " ..." << std::endl; };
  std::string markdown, why;
  switch (reports::write_runtime_report(options, &markdown, &why)) {
    case reports::RuntimeReportStatus::written:
      std::cout << markdown;
      return 0;
    case reports::RuntimeReportStatus::run_failed:
      std::cerr << "stoft: " << why << '\n';
      return kExitRunFailed;
    case reports::RuntimeReportStatus::bad_input:
      break;
  }
  std::cerr << "stoft: " << why << '\n';
  return kExitBadInput;
}

}  // namespace stoft::cli
