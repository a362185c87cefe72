#pragma once
// `stoft sweep` (the accuracy study: every angle x trial x planner episode of a scenario) and
// `stoft merge` (shards of one sweep into the whole). Files: see sweep_report.h.

#include <optional>
#include <string>
#include <vector>

#include "config_command.h"
#include "stoft/sim/sweep.h"

namespace CLI {
class App;
}  // namespace CLI

namespace stoft::cli {

class SweepCommand {
 public:
  explicit SweepCommand(CLI::App& app);
  bool parsed() const;
  // 0 written, 2 bad input (one line on stderr naming the flag).
  int run() const;

 private:
  // The steps of run(): each applies its flags onto *rc (a flag always; its default unless a
  // configuration was given) and returns 0, or the exit code of the refusal it printed.
  bool given(const char* flag) const;
  int apply_scenario_flags(bool configured, config::RunConfig* rc) const;  // --scenario, kick's
  int apply_axis_flags(bool configured, config::RunConfig* rc) const;      // --angles, --grid
  int apply_study_flags(bool configured, config::RunConfig* rc) const;  // trials, distance, ...
  int parse_execution(int* jobs, std::optional<sim::Shard>* shard) const;  // --jobs, --shard
  // The command as run.json records it.
  std::string command_line(bool configured, bool robot, int jobs, bool sharded) const;

  CLI::App* command_ = nullptr;
  std::string angles_ = "-90:90:10", trials_ = "10", distance_ = "3", planners_ = "stoft,baseline",
              scenario_ = "foot-kick", jobs_, seed_ = "1", shard_, out_, approach_ = "stand",
              estimator_ = "truth";
  ConfigFlags config_;
  std::vector<std::string> grid_;
};

class MergeCommand {
 public:
  explicit MergeCommand(CLI::App& app);
  bool parsed() const;
  int run() const;

 private:
  CLI::App* command_ = nullptr;
  std::vector<std::string> dirs_;
  std::string out_;
};

}  // namespace stoft::cli
