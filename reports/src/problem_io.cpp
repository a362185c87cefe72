#include "stoft/reports/problem_io.h"

#include <cerrno>
#include <charconv>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <sstream>
#include <string_view>

#include "stoft/config/document.h"
#include "stoft/config/tables.h"

namespace stoft::reports {
namespace {

using nlohmann::json;
using planners::FootState;
using planners::SwingMode;
using planners::SwingSpec;

// --- JSON -> SwingSpec -----------------------------------------------------------------------

std::string describe(const json& value) {
  if (value.is_string()) return "string \"" + config::shown_text(value.get<std::string>()) + "\"";
  return std::string(value.type_name());
}

// Walks one problem document, naming every field by its dotted path.
class Reader {
 public:
  explicit Reader(std::string* why) : why_(why) {}

  bool fail(const std::string& field, const std::string& reason) {
    if (why_ != nullptr) *why_ = field.empty() ? reason : field + ": " + reason;
    return false;
  }

  // Checks that `value` is an object whose keys all belong to `keys`.
  bool object(const json& value, const std::string& field,
              std::initializer_list<std::string_view> keys) {
    if (!value.is_object()) return fail(field, "expected a mapping, got " + describe(value));
    for (const auto& item : value.items()) {
      bool known = false;
      for (auto key : keys) known = known || item.key() == key;
      if (!known) return fail("", "unknown key '" + config::shown_text(join(field, item.key())) + "'");
    }
    return true;
  }

  bool number(const json& value, const std::string& field, double* out) {
    if (!value.is_number()) return fail(field, "expected a number, got " + describe(value));
    double x = value.get<double>();
    if (!std::isfinite(x)) return fail(field, "not a finite number (or out of range)");
    *out = x;
    return true;
  }

  bool vector3(const json& value, const std::string& field, Eigen::Vector3d* out) {
    if (!value.is_array() || value.size() != 3) {
      return fail(field, "expected a list of 3 numbers, got " +
                             (value.is_array() ? std::to_string(value.size()) + " entries"
                                               : describe(value)));
    }
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) {
      if (!number(value[i], field + "[" + std::to_string(i) + "]", &v[i])) return false;
    }
    *out = v;
    return true;
  }

  static std::string join(const std::string& prefix, const std::string& key) {
    return prefix.empty() ? key : prefix + "." + key;
  }

 private:
  std::string* why_;
};

bool read_mode(Reader& r, const json& value, SwingMode* mode) {
  if (value.is_string()) {
    const auto& text = value.get_ref<const std::string&>();
    if (text == "kick") return *mode = SwingMode::kick, true;
    if (text == "walk") return *mode = SwingMode::walk, true;
  }
  return r.fail("mode", "expected \"kick\" or \"walk\", got " + describe(value));
}

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json foot_state_json(const FootState& s) {
  return json{{"p", vec(s.p)}, {"v", vec(s.v)}, {"a", vec(s.a)}};
}

// The other leg's capsules (a list, replacing the whole list): not a table's setting.
bool read_other_leg(Reader& r, const json& value, std::vector<planners::Capsule>* out) {
  if (!value.is_array()) return r.fail("other_leg", "expected a list of capsules, got " + describe(value));
  std::vector<planners::Capsule> capsules;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::string field = "other_leg[" + std::to_string(i) + "]";
    const json& c = value[i];
    planners::Capsule capsule;
    if (!r.object(c, field, {"a", "b", "radius"})) return false;
    for (const char* part : {"a", "b", "radius"}) {
      if (!c.contains(part)) return r.fail(field + "." + part, "missing");
    }
    if (!r.vector3(c["a"], field + ".a", &capsule.a) || !r.vector3(c["b"], field + ".b", &capsule.b) ||
        !r.number(c["radius"], field + ".radius", &capsule.radius)) {
      return false;
    }
    capsules.push_back(capsule);
  }
  *out = std::move(capsules);
  return true;
}

bool peek_mode(const json& problem, SwingMode* mode, std::string* why) {
  *mode = SwingMode::kick;
  if (!problem.is_object() || !problem.contains("mode")) return true;
  Reader r(why);
  return read_mode(r, problem["mode"], mode);
}

}  // namespace

bool parse_finite(const std::string& text, double* value) {
  double x = 0.0;
  if (!config::parse_plain_double(text, &x) || !std::isfinite(x)) return false;
  *value = x;
  return true;
}

bool parse_vector3(const std::string& text, Eigen::Vector3d* value) {
  Eigen::Vector3d v;
  std::size_t begin = 0;
  for (int i = 0; i < 3; ++i) {
    std::size_t comma = text.find(',', begin);
    if ((i < 2) != (comma != std::string::npos)) return false;
    std::string part = text.substr(begin, i < 2 ? comma - begin : std::string::npos);
    if (!parse_finite(part, &v[i])) return false;
    begin = comma + 1;
  }
  *value = v;
  return true;
}

bool read_document(const std::string& path, json* document, std::string* why) {
  return config::read_document(path, document, why);
}

bool problem_from_json(const json& problem, SwingSpec* spec, std::string* why) {
  Reader r(why);
  if (!problem.is_object()) return r.fail("", "expected a mapping, got " + describe(problem));
  if (problem.contains("name") && !problem["name"].is_string()) {
    return r.fail("name", "expected a string, got " + describe(problem["name"]));
  }
  if (problem.contains("id") && !problem["id"].is_string() && !problem["id"].is_number_integer()) {
    return r.fail("id", "expected a string or an integer, got " + describe(problem["id"]));
  }
  // Every key but the bookkeeping and the capsules through the problem's schema table.
  config::Json settings(problem);
  for (const char* key : {"name", "id", "other_leg"}) settings.erase(key);
  // JSON cannot spell -inf, the planner's "no floor": null stands for it (YAML's -.inf too).
  if (settings.contains("floor_height") && settings["floor_height"].is_number() &&
      settings["floor_height"].get<double>() == -std::numeric_limits<double>::infinity()) {
    settings["floor_height"] = nullptr;
  }
  config::Values values;
  if (!config::flatten(settings, &values, why)) return false;
  // Fill a copy so that a refused document leaves *spec untouched.
  SwingSpec s = *spec;
  std::string reason;
  if (!config::problem_table().apply(values, &s, &reason)) {
    const std::string generic = "(see `stoft config schema`)";
    if (const auto at = reason.find(generic); at != std::string::npos) {
      reason.replace(at, generic.size(), "(see `stoft config schema --command plan`)");
    }
    return r.fail("", reason);
  }
  if (problem.contains("other_leg") && !read_other_leg(r, problem["other_leg"], &s.other_leg)) return false;
  *spec = std::move(s);
  return true;
}

bool load_problem(const std::string& path, SwingSpec* spec, std::string* why) {
  json document;
  if (!read_document(path, &document, why)) return false;
  std::string detail;
  if (!problem_from_json(document, spec, &detail)) {
    *why = "'" + path + "': " + detail;
    return false;
  }
  return true;
}

SwingSpec default_spec(SwingMode mode) {
  if (mode == SwingMode::walk) {
    // A forward step of a typical gait for this size of robot, apex as in Hector's swing.
    return planners::default_walk_spec(Eigen::Vector3d(0.2, 0.0, 0.0), 0.08);
  }
  return planners::default_kick_spec();
}

bool spec_from_document(const json& problem, SwingSpec* spec, std::string* why) {
  SwingMode mode = SwingMode::kick;
  if (!peek_mode(problem, &mode, why)) return false;
  SwingSpec s = default_spec(mode);
  if (!problem_from_json(problem, &s, why)) return false;
  *spec = std::move(s);
  return true;
}

json problem_to_json(const SwingSpec& spec) {
  json other_leg = json::array();
  for (const auto& c : spec.other_leg) {
    other_leg.push_back(json{{"a", vec(c.a)}, {"b", vec(c.b)}, {"radius", c.radius}});
  }
  const auto& w = spec.weights;
  return json{
      {"mode", std::string(planners::to_string(spec.mode))},
      {"start", foot_state_json(spec.start)},
      {"kick_pos", vec(spec.via)},
      {"kick_vel", vec(spec.via_velocity)},
      {"foothold", foot_state_json(spec.end)},
      {"limits",
       {{"v_max", spec.limits.v_max}, {"a_max", spec.limits.a_max}, {"t_max", spec.limits.t_max}}},
      {"rho", spec.rho},
      {"weights",
       {{"time_bound", w.time_bound},
        {"velocity", w.velocity},
        {"acceleration", w.acceleration},
        {"collision", w.collision},
        {"workspace", w.workspace},
        {"floor", w.floor}}},
      {"samples_per_piece", spec.samples_per_piece},
      {"foot_radius", spec.foot_radius},
      {"hip_center", vec(spec.hip_center)},
      {"workspace_radius", spec.workspace_radius},
      {"floor_height", std::isinf(spec.floor_height) ? json(nullptr) : json(spec.floor_height)},
      {"extra_waypoints", spec.extra_waypoints},
      {"max_extra_waypoints", spec.max_extra_waypoints},
      {"penalty_shape", std::string(planners::to_string(spec.penalty_shape))},
      {"penalty_smoothing", spec.penalty_smoothing},
      {"penalty_rounds", spec.penalty_rounds},
      {"penalty_growth", spec.penalty_growth},
      {"other_leg", std::move(other_leg)},
  };
}

json solver_options_to_json(const solvers::Options& o) {
  return json{{"backend", o.backend},
              {"max_iterations", o.max_iterations},
              {"max_evaluations", o.max_evaluations},
              {"gradient_tolerance", o.gradient_tolerance},
              {"relative_cost_tolerance", o.relative_cost_tolerance},
              {"past", o.past},
              {"time_limit_s", o.time_limit_s},
              {"memory", o.memory},
              {"armijo", o.armijo},
              {"wolfe", o.wolfe},
              {"max_line_search", o.max_line_search},
              {"constraint_tolerance", o.constraint_tolerance}};
}

json plan_to_json(const SwingSpec& spec, const solvers::Options& options,
                  const planners::SwingPlan& plan, int samples) {
  const auto& c = plan.check;
  json out{
      {"status", std::string(planners::to_string(plan.status))},
      {"reason", plan.reason},
      {"solver", options.backend},
      {"mode", std::string(planners::to_string(spec.mode))},
      {"durations", plan.durations},
      {"impact_time", plan.impact_time},
      {"swing_time", plan.swing_time},
      {"cost", plan.cost},
      {"iterations", plan.summary.iterations},
      {"evaluations", plan.summary.evaluations},
      {"solve_time_us", plan.summary.wall_time_s * 1e6},
      {"max_speed", c.max_speed},
      {"max_accel", c.max_accel},
      {"min_clearance", c.min_clearance},
      {"max_hip_distance", c.max_hip_distance},
      {"min_floor_margin", c.min_floor_margin},
      {"max_duration", c.max_duration},
      {"backswing", c.backswing},
      {"termination", std::string(solvers::to_string(plan.summary.termination))},
      {"termination_message", plan.summary.message},
      {"problem", problem_to_json(spec)},
      {"solver_options", solver_options_to_json(options)},
  };
  if (samples >= 2) {
    json list = json::array();
    // A plan that failed before producing a trajectory has no states to report; zeros from
    // the empty trajectory would read as a real foot path.
    if (plan.trajectory.piece_count() == 0) samples = 0;
    const double total = plan.swing_time;
    for (int k = 0; k < samples; ++k) {
      // The last sample sits exactly at swing_time rather than at a rounded k * dt.
      const double t = k == samples - 1 ? total : total * k / (samples - 1);
      const auto point = plan.trajectory.at(t);
      list.push_back(json{{"t", t}, {"p", vec(point.p)}, {"v", vec(point.v)}, {"a", vec(point.a)}});
    }
    out["samples"] = std::move(list);
  }
  return out;
}

bool load_problem_set(const std::string& path, std::vector<NamedProblem>* problems,
                      std::string* why) {
  json document;
  if (!read_document(path, &document, why)) return false;
  const json* list = &document;
  if (document.is_object()) {
    std::string detail;
    Reader checker(&detail);
    if (!checker.object(document, "",
                        {"generator", "seed", "count", "config", "description", "problems"})) {
      *why = "'" + path + "': " + detail;
      return false;
    }
    if (!document.contains("problems")) {
      *why = "'" + path + "': problems: missing";
      return false;
    }
    list = &document["problems"];
  }
  if (!list->is_array()) {
    *why = "'" + path + "': problems: expected a list of problems, got " + describe(*list);
    return false;
  }
  std::vector<NamedProblem> out;
  out.reserve(list->size());
  for (std::size_t i = 0; i < list->size(); ++i) {
    const json& entry = (*list)[i];
    NamedProblem named;
    named.id = std::string("#") + std::to_string(i);
    if (entry.is_object() && entry.contains("id")) {
      const json& id = entry["id"];
      named.id = id.is_string() ? id.get<std::string>() : id.dump();
    }
    std::string detail;
    if (!spec_from_document(entry, &named.spec, &detail) || !named.spec.validate(&detail)) {
      *why = "'" + path + "': problems[" + std::to_string(i) + "] (id " + named.id + "): " + detail;
      return false;
    }
    out.push_back(std::move(named));
  }
  *problems = std::move(out);
  return true;
}

}  // namespace stoft::reports
