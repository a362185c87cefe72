#pragma once
// The deployable runtime's acceptance runs and their report (`stoft report runtime`).
//
// Each run is the real pair of programs: `stoft-runtime --transport udp` as a child process
// (its JSON on stdout kept) against the emulated robot of sim/hil.h run in this process, on the
// config's loopback ports. The runs: stand 60 s then walk 30 s at 0.5 m/s (the committed
// script), the same pair of short stand-and-walk runs with the MPC on its own thread and inside
// the tick (the overrun reference measured in the same report), 1 % and 5 % frame loss, a
// silent motor, bus-off on can0 and on can1, a mix of loss, malformed frames, delay and jitter,
// a kick, and 1e6 fuzzed frames through the decoders. Writes DIR/report.md (the figures against
// the acceptance targets) and DIR/runs.json (both programs' JSON of every run), atomically. Takes
// about four minutes of wall time.

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "stoft/sim/hil.h"

namespace stoft::reports {

// One acceptance run: the runtime's flags beyond --config/--transport/--no-operator, and the
// emulator's faults and window. A fuzz run has no emulator.
struct RuntimeScenario {
  std::string name, title;
  double runtime_duration = 0.0;
  std::string script;  // relative to the asset root (laid out as the source tree)
  bool inline_mpc = false;
  std::string faults;  // sim::parse_faults' spec
  double measure_from = 0.0, measure_to = -1.0;
  long fuzz_frames = 0;
};

// Every run of the report, in its order.
std::vector<RuntimeScenario> runtime_scenarios();

// The emulator's result as one JSON object: what `stoft sim --scenario hil` prints after its
// scenario and transport, and each run's "hil" in runs.json. `measure_from`/`measure_to` are
// the window of the mean velocities (HilConfig's).
nlohmann::ordered_json hil_result_json(const sim::HilResult& r, double measure_from, double measure_to);

// report.md from the runs made (in order) and runs.json's object of their entries; `command`
// and the load averages go into its first paragraph, `config_line` (config_record.h's
// configuration_line) after it.
std::string runtime_report_markdown(const std::vector<RuntimeScenario>& runs, const nlohmann::ordered_json& results,
                                    const std::string& command, const std::string& load_before,
                                    const std::string& load_after, const std::string& config_line);

struct RuntimeReportOptions {
  std::string runtime;                  // the stoft-runtime binary
  std::string config;                   // the robot's runtime YAML
  std::string out = "reports/runtime";  // the output folder
  std::vector<std::string> only;        // the names of the runs to make; empty: every run
  std::vector<std::string> sets;        // --set KEY=VALUE over the config, for every run and the emulator
  std::string command = "stoft report runtime";  // the invocation quoted in report.md
  std::function<void(const std::string& run)> on_run;  // told each run's name as it begins
};

enum class RuntimeReportStatus {
  written,     // DIR/report.md and DIR/runs.json, whatever the figures
  bad_input,   // the config, the binary, a run's name or the output folder: *why names it
  run_failed,  // a run could not be made (no scratch folder, a fault spec refused)
};

// Makes the runs and writes the report; *markdown gets report.md's text when written. *why is
// one line without a program prefix.
RuntimeReportStatus write_runtime_report(const RuntimeReportOptions& options, std::string* markdown,
                                         std::string* why);

}  // namespace stoft::reports
