#pragma once
// A committed, seeded generator of the SRB MPC's QPs ("recorded MPC QPs"): the problems the
// controller would hand its QP backend while standing, balancing on one foot, and walking with
// velocity commands, from perturbed states. Tests check the in-tree QP against Ipopt on them and
// `stoft bench mpc` times both backends on the same set. Nothing is stored: the same options,
// count and seed give the same problems bit for bit on this toolchain (the random draws use
// std::mt19937_64 bits directly, not the library's distributions).

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "stoft/control/srb_mpc.h"
#include "stoft/solvers/qp.h"

namespace stoft::control {

enum class MpcScenario {
  stand,           // double support, state perturbed around the standing reference
  single_left,     // left foot in stance over the whole horizon, CoM above it
  single_right,
  walk,            // a 0.5 s gait cycle with double support, velocity commands up to 1 m/s
  walk_turn,       // the same while turning at up to 0.6 rad/s
  push,            // walking in place right after a push (velocity error up to 0.5 m/s)
};
std::string_view to_string(MpcScenario scenario);
const std::vector<MpcScenario>& all_mpc_scenarios();

// One MPC input: what update() is given.
struct MpcCase {
  std::string name;  // "<scenario>-<index>"
  SrbState state;
  SrbReference reference;
  std::vector<MpcKnot> knots;  // options.horizon entries
};

// `per_scenario` cases for every scenario, deterministic in `seed`. Stance feet sit 0.1 m either
// side of the CoM's ground projection at the reference height 0.9 m; in the walking scenarios
// the gait clock starts at a random phase and a swing foot lands on a Raibert foothold.
std::vector<MpcCase> make_mpc_cases(const SrbMpcOptions& options, int per_scenario,
                                    std::uint64_t seed);

struct RecordedQp {
  std::string name;
  solvers::QpData qp;
};

// Runs the MPC (options.qp.backend) over the cases in order and copies each update's QP. A case
// whose update fails is still recorded (its QP is what a backend would have been given).
std::vector<RecordedQp> record_mpc_qps(const SrbMpcOptions& options, std::span<const MpcCase> cases);

}  // namespace stoft::control
