#include "plan_grid.h"

#include <chrono>
#include <cmath>

#include "stoft/config/grid.h"
#include "stoft/reports/number_text.h"
#include "stoft/reports/problem_io.h"
#include "stoft/model/fail.h"

namespace stoft::cli {

using namespace stoft::reports;
namespace {

using nlohmann::json;

const json* leaf(const json& problem, const std::string& key) {
  const json* node = &problem;
  for (const auto& part : config::split(key, '.')) {
    if (!node->is_object() || !node->contains(part)) return nullptr;
    node = &node->at(part);
  }
  return node;
}

std::string field_text(const json& v) {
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
  return v.dump();
}

// CSV-safe free text: no separators or line breaks.
std::string plain(std::string text) {
  for (char& c : text) {
    if (c == ',' || c == '\n' || c == '\r' || c == '"') c = ';';
  }
  return text;
}

}  // namespace

bool parse_plan_axis(const json& problem, const std::string& text, bool single, PlanAxis* axis,
                     std::string* why) {
  const std::string flag = single ? "--set" : "--grid";
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    return fail(why, flag + ": expected KEY=" + (single ? "VALUE" : "V1,V2,...") + ", got '" + text + "'");
  }
  axis->key = text.substr(0, eq);
  axis->values.clear();
  const std::string body = text.substr(eq + 1);
  const std::string where = flag + " " + axis->key + ": ";
  const json* current = leaf(problem, axis->key);
  if (current == nullptr || current->is_object() || axis->key == "other_leg" ||
      axis->key == "name" || axis->key == "id") {
    return fail(why, where + "not a problem key (see the \"problem\" of `stoft plan`'s output)");
  }
  const bool vector = current->is_array();
  const bool text_key = current->is_string();
  const bool integer = current->is_number_integer();
  auto number = [&](const std::string& s, double* x) { return parse_finite(s, x); };
  const auto range = config::split(body, ':');
  if (!single && range.size() == 3 && !vector && !text_key) {
    double a = 0, b = 0, step = 0;
    if (!number(range[0], &a) || !number(range[1], &b) || !number(range[2], &step) ||
        !(step > 0.0) || b < a) {
      return fail(why, where + "expected START:STOP:STEP with STEP > 0 and STOP >= START, got '" + body + "'");
    }
    const double count = std::floor((b - a) / step + 1e-9) + 1.0;
    if (count > 10000) return fail(why, where + "more than 10000 values");
    for (int k = 0; k < static_cast<int>(count); ++k) {
      const double x = std::round((a + k * step) * 1e9) / 1e9;
      if (integer && x != std::floor(x)) return fail(why, where + "expected integers");
      axis->values.push_back(integer ? json(static_cast<long long>(x)) : json(x));
    }
  } else {
    const auto parts = single ? std::vector<std::string>{body} : config::split(body, vector ? ';' : ',');
    for (const auto& part : parts) {
      if (text_key) {
        axis->values.push_back(part);
      } else if (vector) {
        Eigen::Vector3d v;
        if (!parse_vector3(part, &v)) return fail(why, where + "expected X,Y,Z vectors, got '" + part + "'");
        axis->values.push_back(json::array({v.x(), v.y(), v.z()}));
      } else {
        double x = 0;
        if (!number(part, &x)) return fail(why, where + "expected a finite number, got '" + part + "'");
        if (integer && x != std::floor(x)) return fail(why, where + "expected an integer, got '" + part + "'");
        axis->values.push_back(integer ? json(static_cast<long long>(x)) : json(x));
      }
    }
  }
  for (std::size_t i = 0; i < axis->values.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (axis->values[i] == axis->values[j]) {
        return fail(why, where + "value " + field_text(axis->values[i]) + " listed twice");
      }
    }
  }
  // Each value must make a problem the reader accepts (types and finiteness; ranges are the
  // planner's, and a refused cell is a row of its own).
  for (const auto& v : axis->values) {
    json probe = problem;
    set_problem_key(&probe, axis->key, v);
    planners::SwingSpec spec;
    std::string reason;
    if (!spec_from_document(probe, &spec, &reason)) return fail(why, where + reason);
  }
  return true;
}

void set_problem_key(json* problem, const std::string& key, const json& value) {
  json* node = problem;
  for (const auto& part : config::split(key, '.')) node = &(*node)[part];
  *node = value;
}

std::string run_plan_grid(const planners::SwingSpec& base, const solvers::Options& options,
                          const std::vector<PlanAxis>& axes) {
  const json problem = problem_to_json(base);
  std::string csv = "cell";
  for (const auto& a : axes) csv += "," + a.key;
  csv += ",status,extra_waypoints,impact_time,swing_time,durations,cost,objective,max_speed,"
         "max_accel,iterations,evaluations,solve_time_s,reason\n";
  std::size_t cells = 1;
  for (const auto& a : axes) cells *= a.values.size();
  for (std::size_t c = 0; c < cells; ++c) {
    json doc = problem;
    std::string row = std::to_string(c);
    std::size_t rest = c;
    std::vector<std::size_t> at(axes.size());
    for (std::size_t k = axes.size(); k-- > 0;) {
      at[k] = rest % axes[k].values.size();
      rest /= axes[k].values.size();
    }
    for (std::size_t k = 0; k < axes.size(); ++k) {
      set_problem_key(&doc, axes[k].key, axes[k].values[at[k]]);
      row += ',';
      row += field_text(axes[k].values[at[k]]);
    }
    planners::SwingSpec spec;
    std::string why;
    if (!spec_from_document(doc, &spec, &why) || !spec.validate(&why)) {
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
