#include "plan_grid.h"

#include <chrono>
#include <cmath>

#include "stoft/config/tables.h"
#include "stoft/reports/number_text.h"
#include "stoft/reports/problem_io.h"
#include "stoft/model/fail.h"

namespace stoft::cli {

using namespace stoft::reports;
namespace {

using nlohmann::json;

constexpr const char* kNotAKey = "not a problem key (see `stoft config schema --command plan`)";

std::string field_text(const config::Json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number()) return format_number(v.get<double>());
  if (v.is_array()) {
    std::string out;
    for (const auto& x : v) {
      if (!out.empty()) out += ' ';
      out += field_text(x);
    }
    return out;
  }
  return v.dump(-1, ' ', false, config::Json::error_handler_t::replace);
}

// CSV-safe free text: no separators or line breaks.
std::string plain(std::string text) {
  for (char& c : text) {
    if (c == ',' || c == '\n' || c == '\r' || c == '"') c = ';';
  }
  return text;
}

}  // namespace

bool problem_from_document(const json& document, const std::optional<planners::SwingMode>& base_mode,
                           planners::SwingSpec* spec, std::string* why) {
  if (!base_mode) return spec_from_document(document, spec, why);
  planners::SwingSpec s = default_spec(*base_mode);
  if (!problem_from_json(document, &s, why)) return false;
  *spec = std::move(s);
  return true;
}

bool apply_problem_sets(const std::vector<std::string>& sets, planners::SwingSpec* spec, std::string* why) {
  for (const auto& text : sets) {
    const auto eq = text.find('=');
    if (eq == std::string::npos || eq == 0) return fail(why, "--set: expected KEY=VALUE, got '" + text + "'");
    if (config::problem_table().find(text.substr(0, eq)) == nullptr) {
      return fail(why, "--set " + text.substr(0, eq) + ": " + kNotAKey);
    }
  }
  std::string reason;
  if (config::load_tree(config::problem_table(), config::Json(), sets, spec, &reason)) return true;
  return fail(why, reason.rfind("--set", 0) == 0 ? reason : "--set " + reason);
}

bool parse_plan_axis(const std::string& text, config::GridAxis* axis, std::string* why) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    return fail(why, "--grid: expected KEY=V1,V2,... or KEY=START:STOP:STEP, got '" + text + "'");
  }
  axis->key = text.substr(0, eq);
  const config::Key<planners::SwingSpec>* key = config::problem_table().find(axis->key);
  if (key == nullptr) return fail(why, "--grid " + axis->key + ": " + kNotAKey);
  return config::parse_axis_values(key->info, text.substr(eq + 1), axis, why);
}

std::string run_plan_grid(const planners::SwingSpec& base, const solvers::Options& options,
                          const std::vector<config::GridAxis>& axes) {
  std::string csv = "cell";
  for (const auto& a : axes) csv += "," + a.key;
  csv += ",status,extra_waypoints,impact_time,swing_time,durations,cost,objective,max_speed,"
         "max_accel,iterations,evaluations,solve_time_s,reason\n";
  std::size_t cells = 1;
  for (const auto& a : axes) cells *= a.values.size();
  for (std::size_t c = 0; c < cells; ++c) {
    std::string row = std::to_string(c);
    const std::vector<int> at = config::cell_at(axes, static_cast<int>(c));
    config::Values values;
    for (std::size_t k = 0; k < axes.size(); ++k) {
      values.emplace_back(axes[k].key, axes[k].values[static_cast<std::size_t>(at[k])]);
      row += ',';
      row += field_text(values.back().second);
    }
    planners::SwingSpec spec = base;
    std::string why;
    // Every value passed its key's check when the axis was read: only validate() can refuse.
    if (!config::problem_table().apply(values, &spec, &why) || !spec.validate(&why)) {
      csv += row + ",invalid_input,,,,,,,,,,,," + plain(why) + "\n";
      continue;
    }
    const auto start = std::chrono::steady_clock::now();
    const auto plan = planners::plan_swing(spec, options);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::string durations;
    for (const double d : plan.durations) {
      if (!durations.empty()) durations += ' ';
      durations += format_number(d);
    }
    auto num = [](double x) { return std::isfinite(x) ? format_number(x) : std::string(); };
    for (const std::string& field :
         {std::string(planners::to_string(plan.status)), std::to_string(plan.extra_waypoints),
          num(plan.impact_time), num(plan.swing_time), durations, num(plan.cost),
          num(plan.objective), num(plan.check.max_speed), num(plan.check.max_accel),
          std::to_string(plan.summary.iterations), std::to_string(plan.summary.evaluations),
          num(seconds), plain(plan.reason)}) {
      row += ',';
      row += field;
    }
    csv += row + "\n";
  }
  return csv;
}

}  // namespace stoft::cli
