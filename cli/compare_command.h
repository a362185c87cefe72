#pragma once
// `stoft compare` (every backend on a problem set, a Markdown/CSV/SVG report) and
// `stoft dataset reference` (the hard-constrained reference optimum of every problem), in their
// own file so that main.cpp only registers and dispatches them.
//
//   stoft compare [--problems FILE] [--solvers LIST] [--reference FILE] [--repeats N] [--out DIR]
//   stoft dataset reference [--problems FILE] [--solver NAME] --out FILE
//
// Exit codes as for every subcommand: 0 success (a report is written whatever the solvers did;
// references that did not converge are recorded as such); 2 bad input: one line on stderr naming
// the flag, nothing written. Progress goes to stderr only when it is a terminal.

#include <string>

#include "config_command.h"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace stoft::cli {

class CompareCommand {
 public:
  // Adds `compare` to `app` and `reference` to the `dataset` subcommand. The object must outlive
  // app's parse (CLI11 writes the flag values into it).
  CompareCommand(CLI::App& app, CLI::App& dataset);
  CompareCommand(const CompareCommand&) = delete;
  CompareCommand& operator=(const CompareCommand&) = delete;

  // True when either subcommand was parsed.
  bool parsed() const;
  int run() const;

 private:
  struct Flag {
    std::string value;
    CLI::Option* option = nullptr;
  };
  int run_compare() const;
  int run_reference() const;

  CLI::App* compare_ = nullptr;
  CLI::App* reference_ = nullptr;
  Flag problems_, solvers_, reference_file_, repeats_, out_dir_;
  Flag reference_problems_, reference_solver_, reference_out_;
  ConfigFlags compare_config_, reference_config_;  // compare.*, reference.* (reports/command_config.h)
};

}  // namespace stoft::cli
