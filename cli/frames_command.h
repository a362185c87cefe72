#pragma once
// `stoft frames generate|evaluate|bench`: the head camera's frame set (sim/frame_set.h) and
// the perception figures measured on it: detection recall where at least half the ball is
// visible, false detections on frames without a ball, localization error by distance, the
// goal's figures (reports/goal_evaluation.h), and the time per frame of detection +
// localization.

#include <string>
#include <vector>

#include "config_command.h"

namespace CLI {
class App;
}  // namespace CLI

namespace stoft::cli {

class FramesCommand {
 public:
  explicit FramesCommand(CLI::App& app);
  bool parsed() const;
  // 0 done, 1 a figure could not be measured (rendering unavailable), 2 bad input.
  int run() const;

 private:
  int generate() const;
  int evaluate() const;
  int bench() const;
  CLI::App* generate_ = nullptr;
  CLI::App* evaluate_ = nullptr;
  CLI::App* bench_ = nullptr;
  // evaluate, bench: --config/--set, whose perception.* keys set the detectors' options.
  ConfigFlags config_, bench_config_, generate_config_;  // generate's: frames.* (reports/command_config.h)
  std::string out_, count_ = "400", seed_ = "1", dir_, json_, annotate_, misses_, files_, repeats_ = "5";
};

}  // namespace stoft::cli
