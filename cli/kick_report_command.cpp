#include "kick_report_command.h"

#include <cstdint>
#include <iostream>

#include <CLI/CLI.hpp>

#include "stoft/reports/command_config.h"
#include "stoft/reports/number_text.h"

namespace stoft::cli {

KickReportCommand::KickReportCommand(CLI::App& report) {
  command_ = report.add_subcommand(
      "kicks",
      "The paper's kick experiments on the whole robot (toe kick at 3.5 m/s, inside-foot kick at "
      "2.4 m/s, the hardware-like 3 m/s kick): logs, episodes, the Fig. 3 figures (SVG) and "
      "report.md in --out");
  command_->add_option("--out", options_.out, "Output folder (default reports/robot-kicks)");
  command_->add_option("--only", options_.only, "Comma-separated experiment names (toe, inside, hardware)");
  add_config_flags(command_, &config_, "report-kicks");
}

bool KickReportCommand::parsed() const { return command_->parsed(); }

int KickReportCommand::run() const {
  reports::KickReportConfig tree;
  std::string why;
  if (config_.given() && !load_config(config_, reports::kick_report_schema(), &tree, &why)) {
    std::cerr << "stoft: " << why << '\n';
    return 2;
  }
  if (command_->count("--out") > 0) tree.report.out = options_.out;
  if (command_->count("--only") > 0) tree.report.only = options_.only;
  // The report writes its config.json beside report.md (reports/config_record.h).
  const int code = reports::write_kick_report(tree.report, std::cout, &why);
  if (code != 0) std::cerr << "stoft: " << why << '\n';
  return code;
}

PaperReportCommand::PaperReportCommand(CLI::App& report) {
  command_ = report.add_subcommand(
      "paper",
      "Every experiment of the paper (trajectory shape, toe and inside-foot kicks, the accuracy "
      "study at 2, 3, 4 and 8 m on the robot and the floating foot, the hardware-like kick, "
      "planning time, the solver comparison, the calibration of alpha): report.md with the "
      "paper's number beside ours per experiment, SVG figures and each experiment's own files "
      "in --out");
  command_->add_option("--out", options_.out, "Output folder (default reports/paper)");
  command_->add_flag("--quick", options_.quick,
                     "The reduced study for CI (fewer angles, trials, problems and repeats; a few "
                     "minutes)");
  command_->add_option("--jobs", jobs_, "Threads for the sweeps (default 2)");
  add_config_flags(command_, &config_, "report-paper");
}

bool PaperReportCommand::parsed() const { return command_->parsed(); }

int PaperReportCommand::run() const {
  reports::PaperReportConfig tree;
  std::string why;
  if (config_.given() && !load_config(config_, reports::paper_report_schema(), &tree, &why)) {
    std::cerr << "stoft: " << why << '\n';
    return 2;
  }
  reports::PaperReportOptions& options = tree.report;
  if (command_->count("--out") > 0) options.out = options_.out;
  if (command_->count("--quick") > 0) options.quick = options_.quick;
  if (!jobs_.empty()) {
    std::uint64_t jobs = 0;
    if (!reports::parse_seed(jobs_, &jobs) || jobs < 1 || jobs > 256) {
      std::cerr << "stoft: --jobs: expected an integer in [1, 256], got '" << jobs_ << "'\n";
      return 2;
    }
    options.jobs = static_cast<int>(jobs);
  }
  if (!options.validate(&why)) {
    std::cerr << "stoft: " << why << '\n';
    return 2;
  }
  // The report writes its config.json beside report.md (reports/config_record.h).
  const int code = reports::write_paper_report(options, std::cout, &why);
  if (code != 0) std::cerr << "stoft: " << why << '\n';
  return code;
}

}  // namespace stoft::cli
