#pragma once
// The configuration trees of the offline commands beside `stoft sim` and `stoft sweep`
// (config/run_config.h): each command's settings and the Options structs it uses, as dotted
// keys under the command's name, through the same schema and loader (config::load_tree), so
// that `--config FILE` and `--set KEY=VALUE` mean the same everywhere. Precedence, lowest first:
// the defaults here, --config, --set, the command's flags. Every output records the effective
// tree, given flags or not, where reports/config_record.h says (a JSON output under "config", a
// directory report in config.json), which reruns it with --config.
//
//   compare.*           stoft compare              (CompareSettings)
//   reference.*         stoft dataset reference    (ReferenceSettings)
//   bench.*             stoft bench plan           (BenchPlanSettings)
//   bench_mpc.*         stoft bench mpc            (BenchMpcSettings; with controller.*, mpc.*)
//   dataset.*           stoft dataset kicks        (KickDatasetSettings)
//   calibrate.*         stoft calibrate            (CalibrateSettings; synthetic logs under
//                                                   calibrate.synthetic.*: SyntheticKickOptions)
//   report.*            stoft report kicks / paper (KickReportOptions, PaperReportOptions)
//   frames.*            stoft frames generate      (FrameGenerateSettings: the count and
//                                                   sim::FrameSetOptions)
//   lab_logs.*          stoft dataset lab-kick-logs (sim::LabKickLogOptions; base.* is the
//                                                   lab's episode tree, whose shot each kick draws)
//   runtime.*, controller.*, mpc.*   stoft-runtime (runtime/config_tree.h)
//   scenario.*, command.*, push.*, ... stoft sim --scenario stand|walk (config/tables.h's
//                                      locomotion_table(), "sim-locomotion")
//   the problem's keys  stoft plan                 (plan_schema(): rho, limits.*, kick_pos, ...)

#include <cstdint>
#include <string>
#include <vector>

#include "stoft/config/schema.h"
#include "stoft/control/biped_controller.h"
#include "stoft/planners/kick_log.h"
#include "stoft/reports/kick_report.h"
#include "stoft/reports/paper_report.h"
#include "stoft/reports/solver_comparison.h"
#include "stoft/sim/frame_set.h"
#include "stoft/sim/kick_log_recorder.h"

namespace stoft::reports {

struct CompareSettings {
  std::string problems;              // problem set; "": datasets/kicks-200.json (asset root)
  std::vector<std::string> solvers;  // backends compared; empty: every registered one
  std::string reference;             // reference optima; "": kicks-200's when present
  int repeats = 3;                   // timed solves per problem and solver (median reported)
  std::string out = "reports/solver-comparison";
};
struct CompareConfig {
  CompareSettings compare;
};

struct ReferenceConfig {
  std::string problems;  // "": datasets/kicks-200.json (asset root)
  ReferenceSettings reference;
};

struct BenchPlanSettings {
  std::string problems;                         // "": datasets/kicks-200.json (asset root)
  std::vector<std::string> solvers = {"lbfgs"};  // interleaved per problem
  int repeats = 0;                              // per problem and solver; 0: 2000 solves each
};
struct BenchPlanConfig {
  BenchPlanSettings bench;
};

struct BenchMpcSettings {
  int count = 20;           // generated MPC states per scenario
  std::uint64_t seed = 1;   // of the generator (control/mpc_scenarios.h)
  int repeats = 20;         // timed in-tree solves per QP
  int ipopt_every = 1;      // Ipopt solves every this many QPs of each set once
  double sim_seconds = 3.0; // simulated seconds of each closed-loop phase (0: generated only)
  std::vector<std::string> backends = {"inhouse", "inhouse_dense", "ipopt"};  // the first is timed
};
// The MPC whose QPs are measured (generated and closed loop) and the controller of the
// closed-loop runs sit beside the bench's own settings.
struct BenchMpcConfig {
  BenchMpcSettings bench_mpc;
  control::BipedControllerOptions options;
};

struct KickDatasetSettings {
  int count = 200;         // problems
  std::uint64_t seed = 1;  // of std::mt19937_64
};
struct KickDatasetConfig {
  KickDatasetSettings dataset;
};

struct CalibrateSettings {
  std::string data;                        // kick logs to fit ("": give --data or --generate)
  planners::SyntheticKickOptions synthetic;  // what --generate draws
};
struct CalibrateConfig {
  CalibrateSettings calibrate;
};

struct FrameGenerateSettings {
  int count = 400;              // frames rendered
  sim::FrameSetOptions scenes;  // what each frame's scene draws (its keys sit beside count)
};
struct FrameGenerateConfig {
  FrameGenerateSettings frames;
};

struct LabKickLogsConfig {
  sim::LabKickLogOptions lab_logs;
};

struct KickReportConfig {
  KickReportOptions report;
};
struct PaperReportConfig {
  PaperReportOptions report;
};

const config::Table<CompareConfig>& compare_schema();
const config::Table<ReferenceConfig>& reference_schema();
const config::Table<BenchPlanConfig>& bench_plan_schema();
const config::Table<BenchMpcConfig>& bench_mpc_schema();
const config::Table<KickDatasetConfig>& kick_dataset_schema();
const config::Table<CalibrateConfig>& calibrate_schema();
const config::Table<KickReportConfig>& kick_report_schema();
const config::Table<PaperReportConfig>& paper_report_schema();
const config::Table<FrameGenerateConfig>& frame_generate_schema();
const config::Table<LabKickLogsConfig>& lab_kick_logs_schema();

// Every command's tree by name (`stoft config schema --command NAME`): its rows as
// config::describe gives them; false for an unknown name. command_config_names() lists them.
const std::vector<std::string>& command_config_names();
bool describe_command(const std::string& name, std::vector<std::vector<std::string>>* rows);

enum class ShowStatus { shown, unknown_command, refused };
// `stoft config show --command NAME`: the command's effective tree, its defaults with the
// `document` (null for none) and then the --set texts applied, as load_tree gives it (*why
// names the key when refused). The runtime's tree needs its file: `document` is then the
// robot's YAML (null: the committed runtime/config/pearl.yaml), read from `base_dir`. plan's
// is a problem file (or a plan's record) and prints the whole problem, as `stoft plan` echoes it.
ShowStatus show_command(const std::string& name, const config::Json& document, const std::string& base_dir,
                        const std::vector<std::string>& sets, config::Json* tree, std::string* why);

}  // namespace stoft::reports
