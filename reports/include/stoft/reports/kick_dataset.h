#pragma once
// The seeded generator behind `stoft dataset kicks` and datasets/kicks-200.json.
//
// Output depends only on (count, seed): std::mt19937_64 is fully specified by the standard,
// and the uniform draws come from its raw 64-bit output (std::uniform_real_distribution is
// implementation-defined across standard libraries). Values are rounded to 0.1 mm, 0.1 mm/s
// so the committed file reads well and does not hinge on the last bit of libm.

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "stoft/planners/stoft.h"

namespace stoft::reports {

// Room a kick needs around its kick point B, from a bound that holds for every trajectory
// whose acceleration stays within `acceleration`: moving through B with velocity v = s d,
// along any unit direction u the foot reaches at least
//   (B - hip).u + k (d.u)^2,   k = s^2 / (2 acceleration)
// before or after B (the stopping distance of the velocity component along u; the square
// makes it hold in whichever time direction moves the foot along +u). Each margin is >= 0
// when the kick leaves that room; negative means no such trajectory exists. The other leg is
// taken to stand on the +y side (the right foot kicks, as in default_kick_spec()).
struct KickRoom {
  double workspace = 0.0;  // workspace_radius - max_u of the bound above (m)
  double floor = 0.0;      // (B_z - floor_height) - k d_z^2 (m)
  // Inner plane of the standing leg (its capsules' lowest y minus radius, minus foot_radius)
  // minus B_y + k d_y^2: the foot must not swing across in front of or behind the other leg.
  double other_leg = 0.0;
  double min() const;
};
KickRoom kick_room(const planners::SwingSpec& spec, double acceleration);

// Share of a_max the generator's room rule grants a swing. A minimum-jerk swing cannot hold
// its peak acceleration: even a constant-jerk ramp to the peak, the best finite-jerk start,
// gains speed over a distance 4/3 of the bang-bang one, i.e. at 3/4 of the peak.
inline constexpr double kRoomAccelerationShare = 0.75;

// {"generator": "stoft dataset kicks", "seed": .., "count": .., "problems": [...]}, each
// problem in the problem_io schema with "id" and a descriptive "name". Every problem starts
// from default_kick_spec() (other leg, floor, workspace, limits, weights) and changes only
// the kick point and the kick velocity; it passes SwingSpec::validate and has
// kick_room(spec, kRoomAccelerationShare * a_max).min() >= 0. False (with *why) only when
// the default spec leaves no room for any kick of the sampling ranges.
bool generate_kick_dataset(int count, std::uint64_t seed, nlohmann::json* dataset,
                           std::string* why);

// The file text: one problem per line, so that diffs of a regenerated set stay readable.
std::string kick_dataset_text(const nlohmann::json& dataset);

}  // namespace stoft::reports
