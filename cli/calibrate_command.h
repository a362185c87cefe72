#pragma once
// `stoft calibrate`: fits the ball model's restitution and rolling deceleration to kick logs
// (planners/calibration.h), or writes synthetic logs from known parameters
// (planners/kick_log.h). Its own file so that main.cpp only registers and dispatches it.
//
//   stoft calibrate --data FILE [--out FILE]
//   stoft calibrate --generate FILE [--seed S] [--alpha A] [--rolling D] [--noise N] [--kicks K]
//
// Exit codes as for every subcommand: 0 success; 1 well-formed logs that cannot be fitted
// (one line on stderr); 2 bad input: flags, or a malformed log (one line on stderr naming the
// line and field), nothing on stdout.

#include <iosfwd>
#include <string>

#include "config_command.h"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace stoft::cli {

class CalibrateCommand {
 public:
  // Adds the subcommand to `app`; the object must outlive app's parse (CLI11 writes the flag
  // values into it).
  explicit CalibrateCommand(CLI::App& app);
  CalibrateCommand(const CalibrateCommand&) = delete;
  CalibrateCommand& operator=(const CalibrateCommand&) = delete;

  bool parsed() const;
  // Runs the parsed command: the fit's JSON to `out`, refusals and failures to `err`.
  int run(std::ostream& out, std::ostream& err) const;

 private:
  struct Flag {
    std::string value;
    CLI::Option* option = nullptr;
  };
  CLI::App* command_ = nullptr;
  Flag data_, out_, generate_, seed_, alpha_, rolling_, noise_, kicks_;
  ConfigFlags config_;  // calibrate.* (stoft/reports/command_config.h)
};

}  // namespace stoft::cli
