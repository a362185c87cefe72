#include "stoft/reports/comparison_report.h"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <map>

#include "stoft/reports/bench.h"
#include "stoft/reports/svg_plot.h"

namespace stoft::reports {
namespace {

// --- number text ------------------------------------------------------------------------------

std::string printf_text(const char* format, double x) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, x);
  return buffer;
}

// CSV numbers: the shortest text that reads back to the same double; empty for none.
std::string exact(double x) {
  if (std::isnan(x)) return "";
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
  return std::string(buffer, result.ptr);
}

std::string duration_text(double us) {
  if (us < 1e3) return printf_text("%.0f µs", us);
  if (us < 1e6) return printf_text("%.3g ms", us * 1e-3);
  return printf_text("%.3g s", us * 1e-6);
}

std::string gap_text(double gap) {
  if (std::isnan(gap)) return "n/a";
  const double percent = 100.0 * gap;
  return printf_text(std::abs(percent) < 10.0 ? "%+.3f %%" : "%+.1f %%", percent);
}

std::string share_text(double share) {
  return std::isnan(share) ? "n/a" : printf_text("%.1f %%", 100.0 * share);
}

std::string ratio_text(double ratio) {
  return std::isnan(ratio) ? "n/a" : printf_text(ratio < 10.0 ? "%.2fx" : "%.0fx", ratio);
}

std::string violation_text(const LimitViolation& v) {
  if (v.limit.empty()) return "none";
  const bool relative = v.limit == "v_max" || v.limit == "a_max" || v.limit == "t_max";
  return relative ? printf_text("%.2f %%", 100.0 * v.value) + " over " + v.limit
                  : printf_text("%.2f cm", v.value) + " past " + v.limit;
}

std::string joined(const std::vector<std::string>& items, const char* separator) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : separator) + item;
  return out;
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// What the first solver's rows say about the references (they are the same for every solver).
struct ReferenceCounts {
  std::map<ReferenceState, std::vector<std::string>> ids;
  int count(ReferenceState s) const {
    const auto found = ids.find(s);
    return found == ids.end() ? 0 : static_cast<int>(found->second.size());
  }
};

ReferenceCounts reference_counts(const Comparison& c) {
  ReferenceCounts counts;
  if (c.solvers.empty()) return counts;
  for (std::size_t p = 0; p < c.problem_ids.size(); ++p) {
    counts.ids[c.row(p, 0).reference].push_back(c.problem_ids[p]);
  }
  return counts;
}

std::string id_list(const std::vector<std::string>& ids, std::size_t most) {
  std::vector<std::string> shown(ids.begin(), ids.begin() + std::min(most, ids.size()));
  std::string out = joined(shown, ", ");
  if (ids.size() > most) out += ", ... (" + std::to_string(ids.size() - most) + " more)";
  return out;
}

const SolverSummary* find_summary(const std::vector<SolverSummary>& summaries,
                                  const std::string& solver) {
  for (const SolverSummary& m : summaries) {
    if (m.solver == solver) return &m;
  }
  return nullptr;
}

std::string load_text(const std::array<double, 3>& load) {
  if (load[0] < 0.0) return "unavailable";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.2f, %.2f, %.2f", load[0], load[1], load[2]);
  return buffer;
}

}  // namespace

MachineInfo machine_info() {
  MachineInfo m;
  m.cpu_model = "unknown";
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) != 0) continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    m.cpu_model = line.substr(line.find_first_not_of(' ', colon + 1));
    break;
  }
  m.cores = static_cast<int>(::sysconf(_SC_NPROCESSORS_ONLN));
  return m;
}

std::array<double, 3> load_average() {
  std::array<double, 3> load{-1.0, -1.0, -1.0};
  if (::getloadavg(load.data(), 3) != 3) load = {-1.0, -1.0, -1.0};
  return load;
}

std::string utc_now() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  ::gmtime_r(&now, &utc);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%d %H:%M:%S UTC", &utc);
  return buffer;
}

std::string comparison_csv(const Comparison& c) {
  std::string out =
      "problem_id,solver,formulation,status,ok,solve_time_us,iterations,evaluations,objective,"
      "cost,reference_status,reference_objective,cost_gap,max_speed,max_accel,min_clearance,"
      "max_hip_distance,min_floor_margin,max_duration,extra_waypoints,worst_violation,"
      "worst_limit,termination\n";
  for (const ComparisonRow& r : c.rows) {
    const std::vector<std::string> fields = {
        csv_field(r.problem_id),
        csv_field(r.solver),
        std::string(planners::to_string(r.formulation)),
        std::string(planners::to_string(r.status)),
        r.ok ? "true" : "false",
        exact(r.solve_time_us),
        std::to_string(r.iterations),
        std::to_string(r.evaluations),
        exact(r.objective),
        exact(r.cost),
        std::string(to_string(r.reference)),
        exact(r.reference_objective),
        exact(r.cost_gap),
        exact(r.check.max_speed),
        exact(r.check.max_accel),
        exact(r.check.min_clearance),
        exact(r.check.max_hip_distance),
        exact(r.check.min_floor_margin),
        exact(r.check.max_duration),
        std::to_string(r.extra_waypoints),
        exact(r.violation.value),
        r.violation.limit,
        r.termination,
    };
    out += joined(fields, ",") + "\n";
  }
  return out;
}

std::string comparison_findings(const Comparison& c, const std::vector<SolverSummary>& summaries) {
  if (summaries.empty()) return "No solver ran.";
  std::vector<const SolverSummary*> by_speed;
  for (const SolverSummary& m : summaries) by_speed.push_back(&m);
  std::stable_sort(by_speed.begin(), by_speed.end(),
                   [](const SolverSummary* a, const SolverSummary* b) {
                     return a->median_us < b->median_us;
                   });
  const SolverSummary& fastest = *by_speed.front();
  const SolverSummary* lbfgs = find_summary(summaries, "lbfgs");
  std::string out;

  if (lbfgs == &fastest) {
    out += "lbfgs is the fastest backend by median solve time (" + duration_text(lbfgs->median_us) +
           ")";
    if (by_speed.size() > 1) {
      out += "; the next, " + by_speed[1]->solver + ", takes " +
             ratio_text(by_speed[1]->ratio_to_lbfgs) + " as long (" +
             duration_text(by_speed[1]->median_us) + ")";
    }
    out += ". ";
  } else {
    out += fastest.solver + " is the fastest backend by median solve time (" +
           duration_text(fastest.median_us) + ")";
    if (lbfgs != nullptr) {
      out += ", " + ratio_text(fastest.ratio_to_lbfgs) + " of lbfgs's " +
             duration_text(lbfgs->median_us);
    }
    out += ". ";
  }

  if (lbfgs != nullptr && lbfgs->with_reference > 0) {
    const bool met = lbfgs == &fastest && lbfgs->within_share >= 0.95;
    out += "lbfgs plans are within 1 % of the reference on " + share_text(lbfgs->within_share) +
           " of the problems with a converged reference (" + std::to_string(lbfgs->within_target) +
           " of " + std::to_string(lbfgs->with_reference) + "; median gap " +
           gap_text(lbfgs->median_gap) + ", worst " + gap_text(lbfgs->worst_gap) + " on problem " +
           (lbfgs->worst_gap_problem.empty() ? "n/a" : lbfgs->worst_gap_problem) +
           "), so the acceptance target (fastest by median, within 1 % on at least 95 %) is " +
           (met ? "met" : "not met") + ". ";
  }

  if (lbfgs != nullptr) {
    std::vector<std::string> wins;
    for (const SolverSummary& m : summaries) {
      if (&m == lbfgs) continue;
      std::vector<std::string> where;
      if (m.success_rate > lbfgs->success_rate) {
        where.push_back("succeeds more often (" + share_text(m.success_rate) + " vs " +
                        share_text(lbfgs->success_rate) + ")");
      }
      if (m.p99_us < lbfgs->p99_us) {
        where.push_back("has the shorter p99 time (" + duration_text(m.p99_us) + " vs " +
                        duration_text(lbfgs->p99_us) + ")");
      }
      if (!std::isnan(m.within_share) && !std::isnan(lbfgs->within_share) &&
          m.within_share > lbfgs->within_share) {
        where.push_back("is within 1 % more often (" + share_text(m.within_share) + " vs " +
                        share_text(lbfgs->within_share) + ")");
      }
      if (!std::isnan(m.median_gap) && !std::isnan(lbfgs->median_gap) &&
          m.median_gap < lbfgs->median_gap) {
        where.push_back("has the smaller median gap (" + gap_text(m.median_gap) + " vs " +
                        gap_text(lbfgs->median_gap) + ")");
      }
      if (!where.empty()) wins.push_back(m.solver + " " + joined(where, ", "));
    }
    out += wins.empty() ? "No other solver beats lbfgs on success rate, p99 time, median cost gap "
                          "or the share within 1 %. "
                        : "Where another solver wins over lbfgs: " + joined(wins, "; ") + ". ";
  }

  const auto least = std::min_element(
      summaries.begin(), summaries.end(),
      [](const SolverSummary& a, const SolverSummary& b) { return a.success_rate < b.success_rate; });
  if (least->success_rate < 1.0) {
    std::map<std::string, int> statuses;
    const auto s = static_cast<std::size_t>(least - summaries.begin());
    for (std::size_t p = 0; p < c.problem_ids.size(); ++p) {
      const ComparisonRow& r = c.row(p, s);
      if (!r.ok) ++statuses[std::string(planners::to_string(r.status))];
    }
    std::vector<std::string> parts;
    for (const auto& [status, n] : statuses) parts.push_back(std::to_string(n) + " " + status);
    out += "The least reliable is " + least->solver + " (" + share_text(least->success_rate) +
           " of the problems planned within the limits; " + joined(parts, ", ") + "). ";
  }

  const ReferenceCounts refs = reference_counts(c);
  const int unusable = static_cast<int>(c.problem_ids.size()) - refs.count(ReferenceState::converged);
  if (unusable > 0) {
    out += std::to_string(unusable) +
           " problem(s) have no converged reference and stay out of the cost gaps (listed under "
           "\"How it was produced\").";
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

std::string comparison_markdown(const Comparison& c, const std::vector<SolverSummary>& summaries,
                                const RunContext& ctx) {
  std::string md;
  md += "# Solver comparison: the STOFT kick planner on " +
        std::to_string(c.problem_ids.size()) + " problems\n\n";
  md += "Generated by `stoft compare` (cli/compare_command.cpp); regenerate rather than edit.\n\n";

  md += "## How it was produced\n\n";
  md += "- Command: `" + ctx.command_line + "`\n";
  if (!ctx.config_line.empty()) md += "- " + ctx.config_line + "\n";
  md += "- Date: " + ctx.date_utc + "; the run took " + printf_text("%.0f s", ctx.elapsed_s) + ".\n";
  md += "- Machine: " + ctx.machine.cpu_model + ", " + std::to_string(ctx.machine.cores) +
        " cores online (nproc). Load average (1, 5, 15 min) at the start " +
        load_text(ctx.load_start) + ", at the end " + load_text(ctx.load_end) +
        ": a shared machine, so absolute times carry the load; the ratios between solvers, "
        "measured interleaved in one run, are the figures to compare.\n";
  md += "- Problems: `" + ctx.problems_file + "`, " + std::to_string(c.problem_ids.size()) +
        " problems; " + std::to_string(c.repeats) +
        " timed repeats per problem and solver, the solvers interleaved per problem with their "
        "order rotated each repeat, after one untimed warm-up pass. A time is the wall time of "
        "one whole `plan_swing` call (setup, every solve and refinement, the dense limit check); "
        "every solver runs with the defaults of `solvers::Options` but for the backend.\n";
  const ReferenceCounts refs = reference_counts(c);
  if (ctx.reference_file.empty()) {
    md += "- Reference: no reference file was read; no cost gaps.\n";
  } else {
    md += "- Reference: `" + ctx.reference_file + "`" +
          (ctx.reference_settings.empty() ? "" : " (settings " + ctx.reference_settings + ")") +
          ", the hard-constrained optimum of each problem (`stoft dataset reference`). " +
          std::to_string(refs.count(ReferenceState::converged)) + " of " +
          std::to_string(c.problem_ids.size()) + " problems have a converged reference.";
    for (ReferenceState s :
         {ReferenceState::not_converged, ReferenceState::missing, ReferenceState::mismatch}) {
      const auto found = refs.ids.find(s);
      if (found == refs.ids.end()) continue;
      md += " Reference " + std::string(to_string(s)) + " (" +
            std::to_string(found->second.size()) + "): problems " + id_list(found->second, 20) +
            ".";
    }
    md += "\n";
  }
  md += "\n";

  md += "## Time and effort per solver\n\n";
  md += "Success: share of problems whose plan holds every limit (`SwingPlan::ok()`). Times: "
        "nearest-rank percentiles over every solve (problems x repeats). Iterations and "
        "evaluations: medians over problems, summed over the plan's solves.\n\n";
  md += "| solver | formulation | success | median | p90 | p99 | median vs lbfgs | median "
        "iterations | median evaluations |\n";
  md += "|---|---|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const SolverSummary& m : summaries) {
    md += "| " + m.solver + " | " + m.formulation + " | " + share_text(m.success_rate) + " (" +
          std::to_string(m.successes) + "/" + std::to_string(m.problems) + ") | " +
          duration_text(m.median_us) + " | " + duration_text(m.p90_us) + " | " +
          duration_text(m.p99_us) + " | " + ratio_text(m.ratio_to_lbfgs) + " | " +
          printf_text("%g", m.median_iterations) + " | " + printf_text("%g", m.median_evaluations) +
          " |\n";
  }
  md += "\n## Cost against the reference, and the limits\n\n";
  md += "Cost gap: objective / reference objective - 1, where the objective is int |jerk|^2 + "
        "rho sum T (penalties left out, so both formulations compare), over the solver's ok "
        "plans on problems with a converged reference. Within 1 %: share of the problems with a "
        "converged reference whose plan is ok and at most 1 % above it. Worst violation: over "
        "every plan, ok or not, as a fraction of v_max, a_max or t_max, or in centimetres for "
        "the clearance, workspace and floor (a plan is ok within 1 % of v_max, 2 % of a_max, "
        "0.1 cm of the lengths).\n\n";
  md += "| solver | median gap | worst gap (problem) | within 1 % | worst violation (problem) |\n";
  md += "|---|---:|---:|---:|---:|\n";
  for (const SolverSummary& m : summaries) {
    md += "| " + m.solver + " | " + gap_text(m.median_gap) + " | " + gap_text(m.worst_gap) +
          (m.worst_gap_problem.empty() ? "" : " (" + m.worst_gap_problem + ")") + " | " +
          share_text(m.within_share) + " (" + std::to_string(m.within_target) + "/" +
          std::to_string(m.with_reference) + ") | " + violation_text(m.worst_violation) +
          (m.worst_violation_problem.empty() ? "" : " (" + m.worst_violation_problem + ")") +
          " |\n";
  }

  md += "\n## Findings\n\n" + comparison_findings(c, summaries) + "\n\n";

  md += "## Figures\n\n";
  md += std::string("![Solve time per solver](") + kSolveTimeFigure + ")\n\n";
  md += std::string("![Cost gap to the reference per solver](") + kCostGapFigure + ")\n\n";

  md += "## Plans that are not ok\n\n";
  for (std::size_t s = 0; s < c.solvers.size(); ++s) {
    std::vector<std::string> failures;
    for (std::size_t p = 0; p < c.problem_ids.size(); ++p) {
      const ComparisonRow& r = c.row(p, s);
      if (!r.ok) {
        failures.push_back(r.problem_id + " (" + std::string(planners::to_string(r.status)) +
                           ", " + violation_text(r.violation) + ")");
      }
    }
    md += "- " + c.solvers[s] + ": " + (failures.empty() ? "none" : id_list(failures, 12)) + "\n";
  }
  md += "\nEvery plan, one row per problem and solver: `solver-comparison.csv` (solve_time_us is "
        "the median over the repeats; the other columns are of the first repeat's plan; "
        "worst_violation in the units above, 0 when every limit holds).\n";
  return md;
}

std::string solve_time_svg(const Comparison& c) {
  // A log axis because the backends differ by orders of magnitude; per solver a box for the
  // quartiles and every problem as a dot, so that the slow tail (refinements, restorations)
  // and the failed plans (open rings) stay visible, which overlapping CDFs of several solvers
  // would hide.
  double lo = 0.0, hi = 0.0;
  for (const ComparisonRow& r : c.rows) {
    if (!(r.solve_time_us > 0.0)) continue;
    lo = lo > 0.0 ? std::min(lo, r.solve_time_us) : r.solve_time_us;
    hi = std::max(hi, r.solve_time_us);
  }
  if (!(lo > 0.0)) lo = hi = 1.0;
  svg::Axis x;
  x.label = "solve time: one whole plan_swing call (log scale)";
  x.scale = svg::Scale::log10;
  x.min = std::pow(10.0, std::floor(std::log10(lo)));
  x.max = std::pow(10.0, std::ceil(std::log10(hi * 1.0001)));
  x.tick_label = [](double us) { return duration_text(us); };
  svg::Chart chart("Solve time per solver, " + std::to_string(c.problem_ids.size()) + " problems",
                   x, c.solvers);
  for (std::size_t s = 0; s < c.solvers.size(); ++s) {
    std::vector<double> times;
    std::vector<bool> failed;
    for (std::size_t p = 0; p < c.problem_ids.size(); ++p) {
      times.push_back(c.row(p, s).solve_time_us);
      failed.push_back(!c.row(p, s).ok);
    }
    const int row = static_cast<int>(s);
    chart.add_strip(row, times, failed);
    chart.add_box(row, {percentile(times, 5), percentile(times, 25), percentile(times, 50),
                        percentile(times, 75), percentile(times, 95)});
  }
  chart.add_note("Dot: one problem, median of " + std::to_string(c.repeats) +
                 " repeats; open ring: the plan is not ok. Box: quartiles and median; whiskers: "
                 "5th to 95th percentile.");
  return chart.render();
}

std::string cost_gap_svg(const Comparison& c) {
  // An empirical CDF per solver, read at the dashed 1 % line as the share within the target. The
  // axis is symmetric-log: gaps span from about 1e-6 (the same optimum) to tens of percent,
  // and may be negative (a plan with a free waypoint more than its reference).
  constexpr double kLinearWidth = 0.01;  // percent
  double lo = 0.0, hi = 1.0;
  std::size_t with_reference = 0;
  for (std::size_t p = 0; p < c.problem_ids.size(); ++p) {
    if (!c.solvers.empty() && c.row(p, 0).reference == ReferenceState::converged) ++with_reference;
  }
  for (const ComparisonRow& r : c.rows) {
    if (!r.ok || std::isnan(r.cost_gap)) continue;
    lo = std::min(lo, 100.0 * r.cost_gap);
    hi = std::max(hi, 100.0 * r.cost_gap);
  }
  auto decade = [&](double v) {
    return kLinearWidth * std::pow(10.0, std::ceil(std::log10(std::max(v, kLinearWidth) /
                                                              kLinearWidth) - 1e-9));
  };
  svg::Axis x;
  x.label = "cost gap to the hard-constrained reference, % (symmetric log scale)";
  x.scale = svg::Scale::symlog;
  x.linear_width = kLinearWidth;
  x.min = -decade(-lo);
  x.max = decade(hi);
  x.tick_label = [](double t) { return t == 0.0 ? std::string("0") : printf_text("%+g", t); };
  svg::Axis y;
  y.label = "share of problems with a reference";
  y.min = 0.0;
  y.max = 1.0;
  svg::Chart chart("Cost gap per solver, " + std::to_string(with_reference) +
                       " problems with a converged reference",
                   x, y);
  chart.add_vertical_line(100.0 * kGapTarget, "1 % target");
  for (std::size_t s = 0; s < c.solvers.size(); ++s) {
    std::vector<double> gaps;
    for (std::size_t p = 0; p < c.problem_ids.size(); ++p) {
      const ComparisonRow& r = c.row(p, s);
      if (r.ok && r.reference == ReferenceState::converged) gaps.push_back(100.0 * r.cost_gap);
    }
    std::sort(gaps.begin(), gaps.end());
    std::vector<svg::Point> points;
    for (std::size_t i = 0; i < gaps.size(); ++i) {
      points.push_back({gaps[i], double(i + 1) / double(std::max<std::size_t>(with_reference, 1))});
    }
    chart.add_steps(static_cast<int>(s), c.solvers[s], points);
  }
  chart.add_note("y: share of the problems with a converged reference whose plan is ok and at "
                 "most x above the reference; a curve ends below 1 by the plans that are not ok.");
  return chart.render();
}

}  // namespace stoft::reports
