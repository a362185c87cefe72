#pragma once
// `stoft report runtime`: the deployable runtime's acceptance runs and their report.
//
//   stoft report runtime [--runtime BIN] [--config FILE] [--set KEY=VALUE ...] [--out DIR]
//                        [--only NAME,...]
//
// --config and --set are stoft-runtime's (the robot's tree, `stoft config schema --command
// runtime`): every run's child and the emulated robot get them; DIR/config.json records the
// effective tree, which reruns the report with --config.
// The runs and the report are stoft::reports' (stoft/reports/runtime_report.h); this parses the
// flags and calls it. Exit 0 written (whatever the figures), 1 a run could not be made, 2 bad
// input. Takes about four minutes of wall time.

namespace CLI {
class App;
class Option;
}  // namespace CLI

#include <string>
#include <vector>

namespace stoft::cli {

class RuntimeReportCommand {
 public:
  // Adds `runtime` to the `report` subcommand; the object must outlive the parse.
  explicit RuntimeReportCommand(CLI::App& report);
  RuntimeReportCommand(const RuntimeReportCommand&) = delete;
  RuntimeReportCommand& operator=(const RuntimeReportCommand&) = delete;

  bool parsed() const;
  int run(const char* argv0) const;

 private:
  CLI::App* command_ = nullptr;
  std::string runtime_, config_, out_ = "reports/runtime", only_;
  std::vector<std::string> sets_;
};

}  // namespace stoft::cli
