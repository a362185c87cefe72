#include "kick_report_command.h"

#include <cstdint>
#include <iostream>

#include <CLI/CLI.hpp>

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
}

bool KickReportCommand::parsed() const { return command_->parsed(); }

int KickReportCommand::run() const {
  std::string why;
  const int code = reports::write_kick_report(options_, std::cout, &why);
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
  command_->add_option("--jobs", jobs_, "Threads for the sweeps (default: the number of cores)");
}

bool PaperReportCommand::parsed() const { return command_->parsed(); }

int PaperReportCommand::run() const {
  reports::PaperReportOptions options = options_;
  if (!jobs_.empty()) {
    std::uint64_t jobs = 0;
    if (!reports::parse_seed(jobs_, &jobs) || jobs < 1 || jobs > 256) {
      std::cerr << "stoft: --jobs: expected an integer in [1, 256], got '" << jobs_ << "'\n";
      return 2;
    }
    options.jobs = static_cast<int>(jobs);
  }
  std::string why;
  if (!options.validate(&why)) {
    std::cerr << "stoft: " << why << '\n';
    return 2;
  }
  const int code = reports::write_paper_report(options, std::cout, &why);
  if (code != 0) std::cerr << "stoft: " << why << '\n';
  return code;
}

}  // namespace stoft::cli
