// The table of a `stoft plan` problem (tables.h, problem_table): the keys of a problem file in
// the order the plan's output writes them (reports/problem_io.h), the swing's settings taken
// from swing_table() and limits_table() so that each is defined once.

#include <cmath>
#include <limits>

#include "stoft/config/tables.h"

namespace stoft::config {
namespace {

using planners::FootState;
using planners::SwingSpec;

// swing_table()'s key `name`, added to `t` as it is.
void copy_swing_key(Table<SwingSpec>& t, const std::string& name) {
  const Key<SwingSpec>* k = swing_table().find(name);
  t.add(k->info, k->get, k->set);
}

void add_vector(Table<SwingSpec>& t, const std::string& name, Eigen::Vector3d SwingSpec::*field,
                const std::string& unit, const std::string& description) {
  t.vector3(name, field, unit, -kUnbounded, kUnbounded, description);
}

void add_foot_state(Table<SwingSpec>& t, const std::string& name, FootState SwingSpec::*field,
                    const std::string& point) {
  Table<FootState> s;
  s.vector3("p", &FootState::p, "m", -kUnbounded, kUnbounded, point + ": position");
  s.vector3("v", &FootState::v, "m/s", -kUnbounded, kUnbounded, point + ": velocity");
  s.vector3("a", &FootState::a, "m/s^2", -kUnbounded, kUnbounded, point + ": acceleration");
  t.mount(name, field, s);
}

}  // namespace

const Table<SwingSpec>& problem_table() {
  static const Table<SwingSpec> t = [] {
    Table<SwingSpec> t;
    t.choice<planners::SwingMode>(
        "mode", &SwingSpec::mode, {"kick", "walk"},
        [](planners::SwingMode m) { return std::string(planners::to_string(m)); },
        [](const std::string& s) { return s == "walk" ? planners::SwingMode::walk : planners::SwingMode::kick; },
        "kick (B pinned in position and velocity) or walk (B the apex); the base problem a file's "
        "other keys apply onto");
    add_foot_state(t, "start", &SwingSpec::start, "A, the foot's state at the start");
    add_vector(t, "kick_pos", &SwingSpec::via, "m", "B: the kick point (walk: the apex), hip frame");
    add_vector(t, "kick_vel", &SwingSpec::via_velocity, "m/s", "B's pinned foot velocity (kick)");
    add_foot_state(t, "foothold", &SwingSpec::end, "C, the foothold after the swing");
    t.mount("limits", &SwingSpec::limits, limits_table());
    copy_swing_key(t, "rho");
    for (const char* w : {"time_bound", "velocity", "acceleration", "collision", "workspace", "floor"}) {
      copy_swing_key(t, std::string("weights.") + w);
    }
    copy_swing_key(t, "samples_per_piece");
    copy_swing_key(t, "foot_radius");
    add_vector(t, "hip_center", &SwingSpec::hip_center, "m", "centre of the leg-workspace sphere");
    copy_swing_key(t, "workspace_radius");
    // The planner's "no floor" is -inf, which JSON cannot spell: null (text "none") stands for it.
    KeyInfo floor{"floor_height", Kind::number, "m", -kUnbounded, kUnbounded, false, false, {},
                  "the foot stays above this height (none: no floor)"};
    floor.nullable = true;
    t.add(floor,
          [](const SwingSpec& s) { return std::isinf(s.floor_height) ? Json(nullptr) : Json(s.floor_height); },
          [](SwingSpec& s, const Json& v) {
            s.floor_height = v.is_null() ? -std::numeric_limits<double>::infinity() : v.get<double>();
          });
    for (const char* name : {"extra_waypoints", "max_extra_waypoints", "penalty_shape", "penalty_smoothing",
                             "penalty_rounds", "penalty_growth"}) {
      copy_swing_key(t, name);
    }
    return t;
  }();
  return t;
}

}  // namespace stoft::config
