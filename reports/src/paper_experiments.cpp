// `stoft report paper`: the planner's experiments (trajectory shape, planning time), the solver
// comparison and the calibration of the impact law's alpha.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "paper_report_parts.h"
#include "stoft/model/assets.h"
#include "stoft/planners/calibration.h"
#include "stoft/planners/kick_log.h"
#include "stoft/planners/stoft.h"
#include "stoft/reports/bench.h"
#include "stoft/reports/comparison_report.h"
#include "stoft/reports/problem_io.h"
#include "stoft/reports/solver_comparison.h"
#include "stoft/reports/svg_plot.h"

namespace stoft::reports::paper {
namespace {

// Axis ranges around the points with equal metres per pixel on both axes of the plot area
// (720 x 360 px), so that a trajectory's shape is not distorted.
// `room_below` (m) leaves space under the curves for the legend.
void equal_aspect(const std::vector<std::vector<svg::Point>>& curves, double room_below, svg::Axis* x,
                  svg::Axis* y) {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const auto& curve : curves) {
    for (const svg::Point& p : curve) {
      x0 = std::min(x0, p.x), x1 = std::max(x1, p.x);
      y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
    }
  }
  const double pad = 0.03;
  x0 -= pad, x1 += pad, y0 -= pad + room_below, y1 += pad;
  constexpr double kRatio = 720.0 / 360.0;  // plot width over height (svg_plot.cpp)
  const double w = std::max(x1 - x0, kRatio * (y1 - y0));
  const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
  x->min = cx - 0.5 * w, x->max = cx + 0.5 * w;
  y->min = cy - 0.5 * w / kRatio, y->max = cy + 0.5 * w / kRatio;
}

struct ShapePlan {
  std::string label;
  planners::SwingSpec spec;
  planners::SwingPlan plan;
};

std::vector<svg::Point> sampled(const planners::Trajectory& t, int a, int b) {
  std::vector<svg::Point> points;
  const int n = 240;
  for (int i = 0; i <= n; ++i) {
    const Eigen::Vector3d p = t.at(t.total_duration() * i / n).p;
    points.push_back({p[a], p[b]});
  }
  return points;
}

// One view of the shape plans: axes a (horizontal) and b (vertical) of the hip frame.
std::string shape_view(const std::vector<ShapePlan>& plans, int a, int b, const std::string& title,
                       const std::string& x_label, const std::string& y_label, const std::string& note,
                       double room_below, svg::Chart::Corner legend) {
  std::vector<std::vector<svg::Point>> curves;
  for (const ShapePlan& s : plans) curves.push_back(sampled(s.plan.trajectory, a, b));
  svg::Axis x{x_label, svg::Scale::linear, 0, 1, 1.0, {}, {}};
  svg::Axis y{y_label, svg::Scale::linear, 0, 1, 1.0, {}, {}};
  equal_aspect(curves, room_below, &x, &y);
  svg::Chart chart(title, x, y);
  std::vector<svg::Point> via, ends;
  for (std::size_t i = 0; i < plans.size(); ++i) {
    chart.add_line(static_cast<int>(i), plans[i].label, curves[i], plans[i].spec.mode == planners::SwingMode::walk);
    via.push_back({plans[i].spec.via[a], plans[i].spec.via[b]});
    ends.push_back({plans[i].spec.start.p[a], plans[i].spec.start.p[b]});
    ends.push_back({plans[i].spec.end.p[a], plans[i].spec.end.p[b]});
  }
  chart.add_points(7, "A start, C foothold", ends);
  chart.add_points(1, "B kick point / apex", via);
  chart.set_legend_corner(legend);
  chart.add_note(note);
  return chart.render();
}

// The furthest the planned point travels against the kick direction before the kick point
// (m, >= 0), from the trajectory sampled every millisecond (PlanCheck::backswing is a bound from
// the pieces' control points, not the value).
double backswing(const ShapePlan& s) {
  const Eigen::Vector3d direction = s.spec.via_velocity.normalized();
  double furthest = 0.0;
  for (double t = 0.0; t <= s.plan.impact_time; t += 1e-3) {
    furthest = std::max(furthest, -(s.plan.trajectory.at(t).p - s.spec.start.p).dot(direction));
  }
  return furthest;
}

bool plan_shape(const std::string& label, planners::SwingSpec spec, std::vector<ShapePlan>* out,
                std::string* why) {
  planners::SwingPlan plan = planners::plan_swing(spec);
  if (!plan.ok()) {
    *why = label + ": the plan was not feasible (" + std::string(planners::to_string(plan.status)) +
           ": " + plan.reason + ")";
    return false;
  }
  out->push_back({label, std::move(spec), std::move(plan)});
  return true;
}

}  // namespace

bool trajectory_shape(Context& c, std::vector<Experiment>* out, std::string* why) {
  const std::vector<double> speeds = {1.0, 2.0, 3.0, 3.5, 4.0};
  std::vector<ShapePlan> side;
  for (double v : speeds) {
    planners::SwingSpec spec = planners::default_kick_spec();
    spec.via_velocity = Eigen::Vector3d(v, 0.0, 0.0);
    if (!plan_shape("toe kick " + fixed(v, 1) + " m/s", spec, &side, why)) return false;
  }
  if (!plan_shape("walking step", planners::default_walk_spec(Eigen::Vector3d(0.25, 0.0, 0.0), 0.08),
                  &side, why)) {
    return false;
  }
  std::vector<ShapePlan> top = {side[3]};
  {
    // The paper's fig:kick (b)(2): a side kick, the foot driven 60 degrees left of the heading.
    planners::SwingSpec spec = planners::default_kick_spec();
    const double angle = 60.0 * M_PI / 180.0;
    spec.via_velocity = 2.4 * Eigen::Vector3d(std::cos(angle), std::sin(angle), 0.0);
    if (!plan_shape("side kick 2.4 m/s, 60 deg left", spec, &top, why)) return false;
  }
  const std::string frame =
      "Hip frame of the kicking leg: x forward, y left, z up (m); the planned point is the centre "
      "of the foot's striker sphere. Default kick problem (stoft plan): ball 0.3 m ahead, a_max 15 "
      "m/s^2, v_max 5 m/s, T_max 1.2 s.";
  if (!c.files->stage(c.dir + "trajectory-side.svg",
                 shape_view(side, 0, 2, "Planned swing, side view (hip frame)", "x, forward (m)",
                            "z, up (m)",
                            "Toe kicks at 1 to 4 m/s through the same kick point B, and a walking "
                            "step (dashed). The faster the kick, the further the foot first swings "
                            "back (x below the start) to gain speed. " + frame,
                            0.3, svg::Chart::Corner::lower_left),
                 why)) {
    return false;
  }
  if (!c.files->stage(c.dir + "trajectory-top.svg",
                      shape_view(top, 0, 1, "Planned swing, top view (hip frame)", "x, forward (m)",
                                 "y, left (m)",
                                 "A straight toe kick (3.5 m/s) and a side kick (2.4 m/s, 60 degrees "
                                 "left): the side kick winds out to the right first. " + frame,
                                 0.0, svg::Chart::Corner::upper_left),
                      why)) {
    return false;
  }
  Experiment e;
  e.id = "trajectory-shape";
  e.title = "Trajectory shape: the backswing";
  e.paper = "the figure fig:kick (l. 139-159: side and top views of the planned kick); the abstract (l. 46): "
            "\"the optimized trajectories closely mimic human kicking behavior, featuring a "
            "backswing motion\"; l. 102: long shots need \"a more pronounced backswing\".";
  e.text = "The planner's default kick problem solved with the in-tree L-BFGS for five impact speeds, "
           "a walking step, and a side kick. Backswing: the furthest travel against the kick "
           "direction before the kick point, sampled every millisecond.";
  for (double v : speeds) e.commands.push_back("stoft plan --kick-vel " + fixed(v, 1) + ",0,0");
  e.commands.push_back("stoft plan --mode walk");
  std::string list;
  bool monotone = true;
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    const double b = backswing(side[i]);
    list += (list.empty() ? "" : ", ") + fixed(100.0 * b, 1) + " cm at " + fixed(speeds[i], 1);
    if (i > 0 && b + 1e-3 < backswing(side[i - 1])) monotone = false;
  }
  const double b35 = 100.0 * backswing(side[3]);
  e.rows.push_back(row("backswing of the 3.5 m/s toe kick", "present (l. 46, fig:kick)", b35, "cm",
                       fixed(b35, 1) + " cm behind the start", b35 > 0.5,
                       b35 > 0.5 ? "the foot swings back before it accelerates through the ball"
                                 : "no backswing: the plan accelerates straight at the ball"));
  const double growth = 100.0 * (backswing(side[4]) - backswing(side[0]));
  e.rows.push_back(row("backswing grows with the kick speed", "\"more pronounced\" for long shots (l. 102)",
                       growth, "cm", list + " m/s", monotone && growth > 0.0,
                       monotone ? "never shrinks as the speed grows" : "not monotone in the speed"));
  e.figures.push_back({"trajectory-side.svg", "Side view of the planned swings in the hip frame: the "
                                              "backswing grows with the impact speed."});
  e.figures.push_back({"trajectory-top.svg", "Top view: straight toe kick and side kick."});
  out->push_back(std::move(e));
  return true;
}

namespace {

// The planning-time figure: the empirical CDF of each named series (ms) on a log axis, with
// the paper's 1 ms.
std::string planning_time_figure(const std::vector<std::pair<std::string, std::vector<double>>>& series,
                                 const std::string& note) {
  svg::Axis x{"time of one plan (ms)", svg::Scale::log10, 0.01, 10.0, 1.0, {}, {}};
  svg::Axis y{"share of plans at most this long", svg::Scale::linear, 0.0, 1.0, 1.0, {}, {}};
  svg::Chart chart("Planning time over the kick problem set", x, y);
  for (std::size_t s = 0; s < series.size(); ++s) {
    std::vector<double> sorted = series[s].second;
    std::sort(sorted.begin(), sorted.end());
    std::vector<svg::Point> cdf;
    for (std::size_t i = 0; i < sorted.size(); ++i) {
      cdf.push_back({sorted[i], static_cast<double>(i + 1) / static_cast<double>(sorted.size())});
    }
    chart.add_steps(static_cast<int>(s), series[s].first, cdf);
  }
  chart.add_vertical_line(1.0, "paper: under 1 ms");
  chart.add_note(note);
  return chart.render();
}

}  // namespace

bool planning_time(Context& c, std::vector<Experiment>* out, std::string* why) {
  const std::string path = model::asset_path("datasets/kicks-200.json");
  std::vector<NamedProblem> problems;
  if (!load_problem_set(path, &problems, why)) return false;
  const int repeats = c.options.quick ? 1 : 10;
  const std::vector<std::string> solvers = {"lbfgs", "nlopt"};
  std::vector<std::vector<double>> ms(solvers.size());
  std::vector<double> two_piece, refined;  // ours, by whether the plan needed free waypoints
  std::vector<double> cpu_ms;                // ours, the planning thread's CPU time
  run_interleaved_plans(problems, solvers, repeats,
                        [&](const TimedPlan& t) {
                          ms[t.solver].push_back(t.wall_us / 1000.0);
                          if (t.solver == 0) {
                            cpu_ms.push_back(t.cpu_us / 1000.0);
                            (t.plan->extra_waypoints > 0 ? refined : two_piece).push_back(t.wall_us / 1000.0);
                          }
                        },
                        {});
  const auto fraction_under = [](const std::vector<double>& v, double limit) {
    return 100.0 * static_cast<double>(std::count_if(v.begin(), v.end(), [&](double x) { return x < limit; })) /
           static_cast<double>(std::max<std::size_t>(v.size(), 1));
  };
  const std::vector<double>& l = ms[0];
  const double p50 = percentile(l, 50), p99 = percentile(l, 99), worst = percentile(l, 100);
  const double cpu_worst = percentile(cpu_ms, 100);
  const double ratio = percentile(ms[1], 50) / p50;

  const MachineInfo machine = machine_info();
  const std::string figure = planning_time_figure(
      {{"in-tree L-BFGS (STOFT)", ms[0]}, {"NLopt L-BFGS", ms[1]}, {"in-tree L-BFGS, the thread's CPU time", cpu_ms}},
      "Empirical CDF of the wall time of one whole plan_swing call (every solve of the plan; for ours "
      "also the planning thread's CPU time over the same call), " +
          std::to_string(problems.size()) + " problems of datasets/kicks-200.json x " + std::to_string(repeats) +
          " repeats per backend, interleaved. Machine: " + machine.cpu_model + ", " +
          std::to_string(machine.cores) + " cores, load average " + fixed(load_average()[0], 1) +
          "; the paper's: Intel Core i7-12700H.");
  if (!c.files->stage(c.dir + "planning-time.svg", figure, why)) return false;

  Experiment e;
  e.id = "planning-time";
  e.title = "Planning time";
  e.paper = "the abstract (l. 46): \"trajectory planning times under 1 ms\"; l. 121 and l. 581: a single "
            "computation in under 1 ms; the machine (l. 552): Intel Core i7-12700H, 32 GB.";
  e.text = "Every problem of datasets/kicks-200.json (the committed, seeded problem set) planned " +
           std::to_string(repeats) + " times by the in-tree L-BFGS, with NLopt's L-BFGS as the "
           "reference measured in the same run (solvers interleaved per problem). On " +
           machine.cpu_model + ".";
  e.commands.push_back("stoft bench plan --solver lbfgs,nlopt --repeats " + std::to_string(repeats));
  e.rows.push_back(row("median planning time", "under 1 ms (l. 46)", p50, "ms", fixed(p50, 3) + " ms",
                       p50 < 1.0, "median of " + std::to_string(l.size()) + " plans"));
  e.rows.push_back(row("99th percentile", "under 1 ms (l. 121)", p99, "ms", fixed(p99, 3) + " ms", p99 < 1.0,
                       (p99 < 1.0 ? std::string("99 % of the plans finish within the paper's bound; ")
                                  : std::string("short of it; ")) +
                           "the two-piece plans (the paper's M = 2): p99 " + fixed(percentile(two_piece, 99), 3) +
                           " ms; the " + fixed(100.0 * refined.size() / std::max<std::size_t>(l.size(), 1), 1) +
                           " % of plans that refine (free waypoints, more solves): median " +
                           fixed(percentile(refined, 50), 3) + " ms; load average " + fixed(load_average()[0], 1)));
  const auto over = [](const std::vector<double>& v) {
    return std::count_if(v.begin(), v.end(), [](double x) { return x >= 1.0; });
  };
  // The wall time decides (the paper's measure); the thread's CPU time beside it tells the
  // computation from the preemption of a shared machine.
  const std::string cpu_text = "the planning thread's CPU time: " + fixed(fraction_under(cpu_ms, 1.0), 2) +
                               " % under 1 ms, slowest " + fixed(cpu_worst, 2) + " ms";
  std::string share_why = "every plan; " + cpu_text;
  if (worst >= 1.0) {
    share_why = std::to_string(over(two_piece)) + " two-piece and " + std::to_string(over(refined)) +
                " refined plans take 1 ms or more, wall time on a shared " + std::to_string(machine.cores) +
                "-core machine at load average " + fixed(load_average()[0], 1) + "; " + cpu_text +
                (cpu_worst < 1.0 ? " (the excess is the machine's, not the computation's)"
                                 : " (the computation itself exceeds it)");
  }
  e.rows.push_back(row("share of plans under 1 ms", "every plan (l. 581)", fraction_under(l, 1.0), "%",
                       fixed(fraction_under(l, 1.0), 2) + " %, slowest " + fixed(worst, 2) + " ms (CPU time: slowest " +
                           fixed(cpu_worst, 2) + " ms)",
                       worst < 1.0, share_why));
  e.rows.push_back(extra_row("NLopt L-BFGS median / ours, same run", "- (the paper uses LBFGS-Lite, l. 507)",
                             ratio, "1", fixed(ratio, 2) + " x", "a reference measured in the same run"));
  e.figures.push_back({"planning-time.svg", "Distribution of the planning time, against the paper's 1 ms."});
  out->push_back(std::move(e));
  return true;
}

bool solver_comparison(Context& c, std::vector<Experiment>* out, std::string* why) {
  std::vector<NamedProblem> problems;
  if (!load_problem_set(model::asset_path("datasets/kicks-200.json"), &problems, why)) return false;
  ReferenceSet references;
  if (!load_reference_set(model::asset_path("datasets/kicks-200-reference.json"), &references, why)) {
    return false;
  }
  std::vector<std::string> solvers = {"lbfgs", "nlopt", "nlopt-slsqp", "ipopt", "ipopt-hard", "ceres"};
  int repeats = 3;
  if (c.options.quick) {
    problems.resize(20);
    solvers = {"lbfgs", "nlopt", "ceres"};
    repeats = 1;
  }
  const std::string sub = "solver-comparison";
  std::string list;
  for (const auto& s : solvers) list += (list.empty() ? "" : ",") + s;
  RunContext context;
  context.problems_file = "datasets/kicks-200.json";
  context.reference_file = "datasets/kicks-200-reference.json";
  context.reference_settings = references.settings;
  context.command_line = "stoft compare --problems datasets/kicks-200.json --solvers " + list +
                         " --reference datasets/kicks-200-reference.json --repeats " +
                         std::to_string(repeats) + " --out " + c.dir + sub +
                         (c.options.quick ? " (the first 20 problems)" : "");
  context.machine = machine_info();
  context.load_start = load_average();
  context.date_utc = utc_now();
  const auto begin = std::chrono::steady_clock::now();
  const Comparison comparison = run_comparison(problems, solvers, references.entries, repeats, {});
  context.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  context.load_end = load_average();
  const std::vector<SolverSummary> summaries = summarize(comparison);
  const std::string d = c.dir + sub + "/";
  OutputFolder folder;
  if (!folder.create(c.dir + sub, why) ||
      !c.files->stage(d + "solver-comparison.csv", comparison_csv(comparison), why) ||
      !c.files->stage(d + kSolveTimeFigure, solve_time_svg(comparison), why) ||
      !c.files->stage(d + kCostGapFigure, cost_gap_svg(comparison), why) ||
      !c.files->stage(d + "solver-comparison.md", comparison_markdown(comparison, summaries, context), why)) {
    return false;
  }
  folder.keep();

  Experiment e;
  e.id = "solver-comparison";
  e.title = "Beyond the paper: the solver comparison";
  e.paper = "the paper solves with L-BFGS (LBFGS-Lite, l. 507) and compares no other solver.";
  e.text = "Every backend on " + std::to_string(problems.size()) + " problems of datasets/kicks-200.json, " +
           std::to_string(repeats) + " repeat(s), against the hard-constrained reference optimum "
           "(datasets/kicks-200-reference.json). The full tables: solver-comparison/solver-comparison.md.";
  e.commands.push_back(context.command_line);
  for (const SolverSummary& s : summaries) {
    e.rows.push_back(extra_row(s.solver + ": feasible plans", "-", 100.0 * s.success_rate, "%",
                               fixed(100.0 * s.success_rate, 1) + " %, median " + fixed(s.median_us / 1000.0, 3) +
                                   " ms (" + fixed(s.ratio_to_lbfgs, 2) + " x L-BFGS), cost within 1 % of the "
                                   "reference on " + fixed(100.0 * s.within_share, 1) + " %",
                               "formulation " + s.formulation));
  }
  e.figures.push_back({sub + "/" + kSolveTimeFigure, "Solve time per backend over the problem set."});
  e.figures.push_back({sub + "/" + kCostGapFigure, "Cost gap to the hard-constrained reference per backend."});
  out->push_back(std::move(e));
  return true;
}

bool calibration(Context& c, std::vector<Experiment>* out, std::string* why) {
  const std::string path = model::asset_path("datasets/kick-logs-lab.csv");
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  std::vector<planners::KickLog> logs;
  if (!in || !planners::parse_kick_logs(text.str(), &logs, why) || logs.empty()) {
    *why = "datasets/kick-logs-lab.csv: " + (why->empty() ? std::string("cannot read") : *why);
    return false;
  }
  const planners::Calibration fit = planners::calibrate_ball(logs);
  if (!fit.ok) {
    *why = "calibrate: " + fit.message;
    return false;
  }
  // The impact law (the paper's eq. at l. 236) solved for the launch: v_out = (1 + alpha) v_foot
  // - alpha v_in, predicted with the fitted and with the paper's alpha.
  std::vector<svg::Point> ours, papers;
  double top = 0.0, low = INFINITY;
  for (const planners::KickLog& k : logs) {
    const double measured = k.ball_velocity_out.norm();
    const auto predicted = [&k](double alpha) {
      return ((1.0 + alpha) * k.foot_velocity - alpha * k.ball_velocity_in).norm();
    };
    ours.push_back({predicted(fit.restitution), measured});
    papers.push_back({predicted(0.65), measured});
    top = std::max({top, measured, predicted(fit.restitution), predicted(0.65)});
    low = std::min({low, measured, predicted(fit.restitution), predicted(0.65)});
  }
  top = std::ceil(top + 0.1);
  low = std::max(0.0, std::floor(low - 0.1));
  svg::Axis x{"launch speed the impact law predicts (m/s)", svg::Scale::linear, low, top, 1.0, {}, {}};
  svg::Axis y{"measured launch speed (m/s)", svg::Scale::linear, low, top, 1.0, {}, {}};
  svg::Chart chart("Calibrating the impact law's alpha on the lab's kick logs", x, y);
  chart.add_line(7, "measured = predicted", {{low, low}, {top, top}}, true);
  chart.add_points(0, "fitted alpha " + fixed(fit.restitution, 3), ours);
  chart.add_points(1, "paper's alpha 0.65", papers);
  chart.add_note("Each dot is one kick of datasets/kick-logs-lab.csv (the MuJoCo floating-foot lab): the "
                 "ball's launch speed against (1 + alpha) v_foot - alpha v_in. The fit (Ceres, "
                 "planners/calibration.h) also estimates the rolling deceleration, " +
                 fixed(fit.rolling_deceleration, 3) + " m/s^2.");
  if (!c.files->stage(c.dir + "calibration.svg", chart.render(), why)) return false;

  Experiment e;
  e.id = "calibration";
  e.title = "Beyond the paper: calibrating alpha";
  e.paper = "l. 552: \"the collision coefficient alpha determined through offline calibration to be "
            "approximately 0.65\" (the impact law, l. 236).";
  e.text = "The ball model's restitution alpha and rolling deceleration fitted to " + std::to_string(fit.kicks) +
           " kick logs recorded in the MuJoCo lab (whose foot-ball contact is configured for 0.65).";
  e.commands.push_back("stoft calibrate --data datasets/kick-logs-lab.csv");
  const double gap = std::abs(fit.restitution - 0.65);
  e.rows.push_back(row("alpha", "about 0.65 (l. 552)", fit.restitution, "1",
                       fixed(fit.restitution, 3) + " +- " + fixed(fit.restitution_std, 3), gap <= 0.05,
                       gap <= 0.05 ? "within 0.05 of the paper's"
                                   : "the lab's soft contact and the foot still accelerating through "
                                     "the ~18 ms contact bias the fit (datasets/README.md)"));
  e.rows.push_back(extra_row("impact residual", "-", fit.impact_rms, "m/s", fixed(fit.impact_rms, 3) + " m/s rms",
                             "of the launch velocity at the fit"));
  e.figures.push_back({"calibration.svg", "Measured against predicted launch speeds, fitted alpha and the "
                                          "paper's 0.65."});
  out->push_back(std::move(e));
  return true;
}

}  // namespace stoft::reports::paper
