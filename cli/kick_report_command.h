#pragma once
// `stoft report kicks` and `stoft report paper`: their flags; the reports themselves are
// stoft::reports (reports/include/stoft/reports/kick_report.h, paper_report.h).
//
//   stoft report kicks [--out DIR] [--only NAME[,NAME...]]
//   stoft report paper [--out DIR] [--quick] [--jobs N]
//
// Exit codes: 0 written; 1 (paper) an experiment could not run; 2 bad input (one line naming
// the flag, nothing written).

#include <string>

#include "stoft/reports/kick_report.h"
#include "stoft/reports/paper_report.h"

#include "config_command.h"

namespace CLI {
class App;
}  // namespace CLI

namespace stoft::cli {

class KickReportCommand {
 public:
  // Adds `kicks` to the `report` subcommand; the object must outlive the parse.
  explicit KickReportCommand(CLI::App& report);
  KickReportCommand(const KickReportCommand&) = delete;
  KickReportCommand& operator=(const KickReportCommand&) = delete;

  bool parsed() const;
  int run() const;

 private:
  CLI::App* command_ = nullptr;
  reports::KickReportOptions options_;
  ConfigFlags config_;  // report.* (stoft/reports/command_config.h)
};

class PaperReportCommand {
 public:
  // Adds `paper` to the `report` subcommand; the object must outlive the parse.
  explicit PaperReportCommand(CLI::App& report);
  PaperReportCommand(const PaperReportCommand&) = delete;
  PaperReportCommand& operator=(const PaperReportCommand&) = delete;

  bool parsed() const;
  int run() const;

 private:
  CLI::App* command_ = nullptr;
  reports::PaperReportOptions options_;
  std::string jobs_;
  ConfigFlags config_;  // report.* (stoft/reports/command_config.h)
};

}  // namespace stoft::cli
