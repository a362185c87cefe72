#pragma once
// Problem files and plan output for the `stoft` command line: one place maps YAML/JSON onto
// planners::SwingSpec (refusing unknown keys by name) and one maps a plan back to JSON.
//
// Problem schema (every key optional; absent keys keep the value of the spec passed in), the
// keys of config::problem_table() (typed and range-checked there; `stoft config schema
// --command plan`) but other_leg and the bookkeeping name/id, which are read here:
//   mode: "kick" | "walk"
//   start:    {p: [3], v: [3], a: [3]}        A, the current foot state
//   kick_pos: [3]                             B (SwingSpec::via): kick point, or walking apex
//   kick_vel: [3]                             B's pinned velocity (SwingSpec::via_velocity)
//   foothold: {p: [3], v: [3], a: [3]}        C (SwingSpec::end)
//   limits:   {v_max, a_max, t_max}
//   rho
//   weights:  {time_bound, velocity, acceleration, collision, workspace, floor}
//   samples_per_piece, foot_radius, hip_center: [3], workspace_radius, extra_waypoints
//   floor_height                              null (YAML also -.inf) means no floor
//   other_leg: [{a: [3], b: [3], radius}, ...]  replaces the whole list; each capsule needs all
//   name, id                                  dataset bookkeeping, ignored by the planner
// Positions in metres in the kicking leg's hip frame, velocities m/s, accelerations m/s^2.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "stoft/planners/stoft.h"
#include "stoft/solvers/options.h"

namespace stoft::reports {

// Reads a YAML or JSON document into JSON (config/document.h's reader). The format follows
// the extension (.json, .yaml, .yml) and otherwise the content (a leading '{' or '[' means
// JSON). YAML scalars become integers, floats (.inf/.nan included, so they can be refused by
// name later), booleans, null or strings; quoted scalars always stay strings.
bool read_document(const std::string& path, nlohmann::json* document, std::string* why);

// Overwrites the fields of *spec that `problem` names (nested or dotted). Refuses unknown keys,
// wrong types, non-finite numbers, malformed vectors and values outside a key's range with the
// dotted key in *why ("limits.v_max: ..."). Checks across keys belong to SwingSpec::validate,
// which the caller runs on the final spec.
bool problem_from_json(const nlohmann::json& problem, planners::SwingSpec* spec, std::string* why);

// The base a problem document is applied onto: default_kick_spec() for kicks; for walks
// default_walk_spec() with a 0.2 m forward step and a 0.08 m apex.
planners::SwingSpec default_spec(planners::SwingMode mode);

// problem_from_json onto default_spec(the document's mode, kick when absent).
bool spec_from_document(const nlohmann::json& problem, planners::SwingSpec* spec,
                        std::string* why);

// read_document + problem_from_json. The base of *spec is the caller's choice (usually
// default_kick_spec()).
bool load_problem(const std::string& path, planners::SwingSpec* spec, std::string* why);

// Every field of the spec, in the schema above, so that problem_from_json restores it exactly.
nlohmann::json problem_to_json(const planners::SwingSpec& spec);

nlohmann::json solver_options_to_json(const solvers::Options& options);

// The plan report of `stoft plan`. `samples` >= 2 adds that many trajectory states evenly
// spaced over [0, swing_time], both ends included (an empty list when the plan has no
// trajectory); 0 adds none.
nlohmann::json plan_to_json(const planners::SwingSpec& spec, const solvers::Options& options,
                            const planners::SwingPlan& plan, int samples);

// A problem of a problem set, with the bookkeeping the planner ignores.
struct NamedProblem {
  std::string id;  // the "id" key as text (numbers printed), or "#<index>" when absent
  planners::SwingSpec spec;
};

// A problem set: a JSON/YAML object with a "problems" array (the dataset files), or a bare
// array (beside it the generator's generator, seed, count, config and description). Each entry
// is applied onto default_kick_spec() and must pass SwingSpec::validate.
bool load_problem_set(const std::string& path, std::vector<NamedProblem>* problems,
                      std::string* why);

// Strict number parsing for command-line values: the whole text must be one finite number.
bool parse_finite(const std::string& text, double* value);
// "X,Y,Z" with exactly three finite numbers.
bool parse_vector3(const std::string& text, Eigen::Vector3d* value);

}  // namespace stoft::reports
