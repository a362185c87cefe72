#pragma once
// `stoft report runtime`: the deployable runtime's acceptance runs (issue 13) and their report.
//
//   stoft report runtime [--runtime BIN] [--config FILE] [--out DIR] [--only NAME,...]
//
// Each run is the real pair of programs: `stoft-runtime --transport udp` as a child process
// (its JSON on stdout kept) against the emulated robot of `stoft sim --scenario hil` run in
// this process, on the config's loopback ports. The runs: stand 60 s then walk 30 s at 0.5 m/s
// (the committed script), the same pair of short stand-and-walk runs with the MPC on its own
// thread and inside the tick (the overrun reference measured in the same report), 1 % and 5 %
// frame loss, a silent motor, bus-off on can0 and on can1, a mix of loss, malformed frames,
// delay and jitter, and 1e6 fuzzed frames through the decoders. Writes DIR/report.md (the
// figures against the targets) and DIR/runs.json (both programs' JSON of every run),
// atomically. Exit 0 written (whatever the figures), 1 a run could not be made, 2 bad input.
// Takes about four minutes of wall time.

namespace CLI {
class App;
class Option;
}  // namespace CLI

#include <string>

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
};

}  // namespace stoft::cli
