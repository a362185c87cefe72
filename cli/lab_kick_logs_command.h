#pragma once
// `stoft dataset lab-kick-logs`: kick logs recorded in the floating-foot kick lab with known ball
// parameters (sim/kick_log_recorder.h), the generator of datasets/kick-logs-lab.csv.
//
//   stoft dataset lab-kick-logs [--count N] [--seed S] [--jobs N] --out FILE
//
// Writes the CSV of planners/kick_log.h to FILE and prints one JSON object on stdout: the
// configured parameters the fit should recover, and per kick its episode (angle, distance,
// arrival speed, foot and style), its tracked and skidded samples and why its track ended.
// Exit codes: 0 written; 1 the lab could not produce the set (a kick exhausted its attempts);
// 2 bad input (one line on stderr naming the flag, nothing written). The file does not depend
// on --jobs.

#include <string>

#include "command_support.h"
#include "config_command.h"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace stoft::cli {

class LabKickLogsCommand {
 public:
  // Adds `lab-kick-logs` to the `dataset` subcommand; the object must outlive the parse.
  explicit LabKickLogsCommand(CLI::App& dataset);
  LabKickLogsCommand(const LabKickLogsCommand&) = delete;
  LabKickLogsCommand& operator=(const LabKickLogsCommand&) = delete;

  bool parsed() const;
  int run() const;

 private:
  CLI::App* command_ = nullptr;
  Flag count_, seed_, jobs_, out_;
  ConfigFlags config_;  // lab_logs.* (stoft/reports/command_config.h)
};

}  // namespace stoft::cli
