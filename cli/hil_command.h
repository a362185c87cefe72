#pragma once
// `stoft sim --scenario hil`: the emulated robot (sim/hil.h) for stoft-runtime, printed as one
// JSON object at the end. Exit 0 the run ended, 1 it could not start (a port taken), 2 bad
// input (one line naming the flag).

#include <string>
#include <vector>

namespace stoft::cli {

struct HilArgs {
  std::string config;     // empty: the source tree's runtime/config/pearl.yaml
  std::string transport;  // empty or udp
  std::string faults;
  std::string duration;   // empty: 30 s
  std::string measure;    // FROM,TO
  std::string seed;
  std::vector<std::string> sets;  // --set KEY=VALUE over the robot's tree (runtime/config_tree.h)
};

int run_hil_scenario(const HilArgs& args);

}  // namespace stoft::cli
