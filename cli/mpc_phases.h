#pragma once
// The phases `stoft bench mpc` measures the MPC's QP in, each from two sources: the seeded
// generator's states (control/mpc_scenarios.h) and a closed-loop sequence recorded from the
// simulated biped under the controller (sim/locomotion.h). A new phase is one more entry in
// mpc_phases() (mpc_phases.cpp).

#include <functional>
#include <string>
#include <vector>

#include "stoft/reports/bench.h"
#include "stoft/control/mpc_scenarios.h"
#include "stoft/sim/locomotion.h"
#include "stoft/sim/robot_kick.h"

namespace stoft::cli {

struct MpcPhase {
  std::string name;
  std::vector<control::MpcScenario> generated;  // generator scenarios of this phase (may be none)
  bool closed_loop = true;                      // also record a closed-loop sequence
  // The closed-loop run (`seconds` simulated); `keep(t)` selects the QPs of the phase by their
  // simulated time (null: all).
  std::function<sim::LocomotionConfig(double seconds)> config;
  std::function<bool(double time)> keep;
  // A kick phase instead: the closed-loop sequence is one robot kick (sim/robot_kick.h), its QPs
  // selected by the kick's phase and the time since the impact (NaN before it).
  std::function<bool(control::KickPhase phase, double since_impact)> keep_kick;
};

const std::vector<MpcPhase>& mpc_phases();

// The sets of every phase: `per_scenario` generated states per scenario (seed `seed`) and the
// closed-loop sequences of `sim_seconds` each (none when 0; a kick phase runs one whole kick),
// all with `options`' MPC, the closed-loop runs under its controller. Nothing, with *why, when
// a simulation could not run.
std::optional<std::vector<reports::MpcBenchSet>> make_mpc_bench_sets(
    int per_scenario, std::uint64_t seed, double sim_seconds,
    const control::BipedControllerOptions& options, std::string* why);

}  // namespace stoft::cli
