#pragma once
// `stoft perceive`: one kick episode with the head camera on. The kick is planned from what
// the camera sees (the detected ball and goal); then every frame at the camera's rate is
// rendered, detected, localized and filtered, and written against the simulator's truth:
// DIR/frames.csv, DIR/aim.png (visual aiming: the detected ball and goal, the target on the
// goal mouth, the predicted ball path and the planned foot path over the first frame),
// DIR/frame-*.png (a few annotated frames), DIR/kick_request.json and DIR/summary.json.
// --scenario kick: the whole robot with its own head camera (DIR/aim.png and goal_look.png are
// the two looks its kick request is made from; the request is in summary.json). --config/--set
// set the episode's tree as for `stoft sim` (perception.* included); summary.json records it.

#include <cstdint>
#include <string>

#include "config_command.h"
#include "stoft/model/camera.h"

namespace CLI {
class App;
}  // namespace CLI

namespace stoft::cli {

class PerceiveCommand {
 public:
  explicit PerceiveCommand(CLI::App& app);
  bool parsed() const;
  // 0 done, 1 the camera saw no ball or goal to plan from (summary still printed), 2 bad input.
  int run() const;

 private:
  int run_kick(config::RunConfig tree, double angle_deg, const model::CameraConfig& camera, int max_frames) const;
  // The episode's tree: defaults, --config, --set, then this command's flags.
  int load_tree(config::RunConfig* tree) const;
  std::string command_text(std::uint64_t seed, double distance) const;
  CLI::App* command_ = nullptr;
  ConfigFlags config_;  // the kick scenarios' tree (config/run_config.h), as stoft sim's
  std::string frames_;
  std::string scenario_, angle_, camera_ = "head", seed_ = "1", out_ = "perceive", distance_ = "3";
};

}  // namespace stoft::cli
