// `stoft report paper`: the experiments on the simulated robot and the floating-foot lab (the
// toe, inside-foot and hardware-like kicks; the accuracy study).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "paper_report_parts.h"
#include "stoft/control/gait.h"
#include "stoft/reports/kick_report.h"
#include "stoft/reports/number_text.h"
#include "stoft/reports/svg_plot.h"
#include "stoft/reports/sweep_report.h"
#include "kick_log_table.h"

namespace stoft::reports::paper {
namespace {

bool read_text(const std::string& path, std::string* text, std::string* why) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  if (!in) {
    *why = "cannot read '" + path + "'";
    return false;
  }
  *text = s.str();
  return true;
}

bool read_json(const std::string& path, nlohmann::json* j, std::string* why) {
  std::string text;
  if (!read_text(path, &text, why)) return false;
  *j = nlohmann::json::parse(text, nullptr, false);
  if (j->is_discarded()) {
    *why = "'" + path + "' is not JSON";
    return false;
  }
  return true;
}

// A kick log (the `stoft sim --scenario kick --log` columns), numeric columns by name.
using Log = KickLogTable;

bool read_log(const std::string& path, Log* log, std::string* why) {
  std::string text;
  if (!read_text(path, &text, why)) return false;
  *log = parse_kick_log_table(text);
  for (const char* name : {"t", "impact", "foot_x", "foot_ref_x", "left_contact", "right_contact"}) {
    if (log->at(name).size() != log->rows() || log->rows() == 0) {
      *why = "'" + path + "': missing column " + name;
      return false;
    }
  }
  return true;
}

// The first row of the first foot-ball contact, or rows() when none.
std::size_t impact_row(const Log& log) {
  const auto& impact = log.at("impact");
  for (std::size_t i = 0; i < log.rows(); ++i) {
    if (impact[i] > 0.5) return i;
  }
  return log.rows();
}

// The first row at or after time t (rows() - 1 when past the end).
std::size_t row_at(const Log& log, double t) {
  const auto& time = log.at("t");
  for (std::size_t i = 0; i < log.rows(); ++i) {
    if (time[i] >= t) return i;
  }
  return log.rows() - 1;
}

Eigen::Vector3d vec(const Log& log, const std::string& prefix, std::size_t i) {
  return {log.at(prefix + "x")[i], log.at(prefix + "y")[i], log.at(prefix + "z")[i]};
}

// The largest distance of the foot from its reference over rows [from, to).
double tracking_error(const Log& log, std::size_t from, std::size_t to) {
  double worst = 0.0;
  for (std::size_t i = from; i < std::min(to, log.rows()); ++i) {
    const double e = (vec(log, "foot_", i) - vec(log, "foot_ref_", i)).norm();
    if (std::isfinite(e)) worst = std::max(worst, e);
  }
  return worst;
}

double number(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
}

std::vector<Figure> kick_figures(const std::string& name, const std::string& title) {
  std::vector<Figure> f;
  for (const auto& [suffix, what] :
       std::vector<std::pair<std::string, std::string>>{{"foot-position", "foot position"},
                                                       {"foot-velocity", "foot velocity"},
                                                       {"body-velocity", "body velocity"},
                                                       {"foot-euler", "foot Euler angles"}}) {
    f.push_back({"robot-kicks/" + name + "-" + suffix + ".svg",
                 title + ": " + what + ", reference dashed and measured solid, the hit marked."});
  }
  return f;
}

bool near(double ours, double paper, double share) { return std::abs(ours - paper) <= share * paper; }

std::string percent_off(double ours, double paper) {
  return fixed(100.0 * (ours - paper) / paper, 1) + " % from the paper's";
}

// A kick experiment of `stoft report kicks --only NAME` with its first row: the foot's speed at
// the hit against the paper's (`line` cites it), within 5 %.
Experiment kick_experiment(const std::string& id, const std::string& title, const std::string& paper,
                           const std::string& text, const std::string& only, const nlohmann::json& j,
                           double paper_speed, const std::string& line) {
  Experiment e;
  e.id = id;
  e.title = title;
  e.paper = paper;
  e.text = text;
  e.commands = {"stoft report kicks --only " + only + " --out robot-kicks"};
  const double speed = number(j, "measured_impact_speed");
  e.rows.push_back(row("foot speed at the hit", fixed(paper_speed, 1) + " m/s (" + line + ")", speed, "m/s",
                       fixed(speed, 3) + " m/s", near(speed, paper_speed, 0.05),
                       percent_off(speed, paper_speed) + " (criterion: within 5 %)"));
  e.figures = kick_figures(only, title.substr(0, title.find(" (")));
  return e;
}

// The log row of the first foot-ball contact and its time (NaN when the foot never hit).
std::size_t hit_row(const Log& log, double* t_hit) {
  const std::size_t hit = impact_row(log);
  *t_hit = hit < log.rows() ? log.at("t")[hit] : std::nan("");
  return hit;
}

Experiment toe_kick(const nlohmann::json& j, const Log& log) {
  Experiment e = kick_experiment(
      "toe-kick", "Toe kick (ball 0.3 m ahead, 3.5 m/s)",
      "Section IV-B (l. 557-558) and the figure exp:simKicking (l. 359-397, first row).",
      "The robot kicks from standing, on the truth estimator, seed 1 (stoft report kicks). The "
      "figures show the striking point in the kick frame at the kicking hip.",
      "toe", j, 3.5, "l. 558");
  double t_hit = 0.0;
  const std::size_t hit = hit_row(log, &t_hit);
  const double at_hit = hit < log.rows() ? vec(log, "foot_v", hit).norm() : std::nan("");
  const std::size_t later = row_at(log, t_hit + 0.03);
  const double after = hit < log.rows() ? vec(log, "foot_v", later).norm() : std::nan("");
  e.rows.push_back(row("the foot slows after the hit", "\"had already begun to decelerate\" (l. 558)", after,
                       "m/s", fixed(at_hit, 2) + " m/s at the hit, " + fixed(after, 2) + " m/s 30 ms later",
                       after < at_hit, "the measured foot speed 30 ms after the first contact"));
  const bool up = j.value("stood_after", false) && !j.value("fell", true);
  const double disturbance = number(j, "velocity_disturbance");
  e.rows.push_back(row("body disturbance, stability restored", "\"transient ... quickly restored\" (l. 558)",
                       disturbance, "m/s",
                       "largest body velocity change " + fixed(disturbance, 3) + " m/s, settled " +
                           fixed(number(j, "settle_time"), 2) + " s after the hit, " +
                           (up ? "stood" : "fell"),
                       up, up ? "the robot stands after the kick" : "the robot fell"));
  e.rows.push_back(extra_row("ball speed after the hit", "- (not reported)", number(j, "ball_speed_after"), "m/s",
                             fixed(number(j, "ball_speed_after"), 2) + " m/s (the impact law: " +
                                 fixed(number(j, "predicted_ball_speed"), 2) + "), " +
                                 j.value("outcome", std::string("?")),
                             "the goal 3 m straight ahead"));
  return e;
}

Experiment inside_kick(const nlohmann::json& j, const Log& log) {
  Experiment e = kick_experiment(
      "inside-kick", "Inside-foot kick (front-left, 2.4 m/s)",
      "Section IV-C (l. 560-561) and the figure exp:simKicking (l. 359-397, second row).",
      "The robot kicks a ball to its front-left with the inside of the foot, from standing, on "
      "the truth estimator, seed 1.",
      "inside", j, 2.4, "l. 561");
  double t_hit = 0.0;
  const std::size_t hit = hit_row(log, &t_hit);
  // The error after the hit: its peak, and when it is back under 0.5 cm for the rest of the swing.
  std::size_t down = hit;
  while (down < log.rows() && log.phase[down] == "swing") ++down;
  const double peak = 100.0 * tracking_error(log, hit, down);
  std::size_t back = hit;
  for (std::size_t i = hit; i < down; ++i) {
    if (tracking_error(log, i, i + 1) >= 0.005) back = i + 1;
  }
  const double recovered = back < down ? log.at("t")[back] - t_hit : std::nan("");
  e.rows.push_back(row("the foot catches up with its reference after the hit",
                       "\"quickly recovers and catches up\" (l. 561)", recovered, "s",
                       "up to " + fixed(peak, 1) + " cm off after the hit, back within 0.5 cm " +
                           fixed(recovered, 2) + " s after it, before touchdown",
                       std::isfinite(recovered),
                       "position of the striking point against its reference (criterion: back within "
                       "0.5 cm before the foot lands)"));
  const bool scored = j.value("scored", false);
  e.rows.push_back(row("the inside kick scores", "100 % success for side goals (l. 569)", scored ? 100.0 : 0.0,
                       "%", j.value("outcome", std::string("?")) + (j.value("fell", true) ? ", fell" : ", stood"),
                       scored, "one kick; the sweep below has the rates"));
  return e;
}

// The gait schedule of a kick: each leg's stance and swing, the support, the kick's phases.
std::string schedule_svg(const Log& log, double hit) {
  const auto& t = log.at("t");
  std::vector<double> ticks;
  for (double tick = std::ceil(t.front() / 0.2) * 0.2; tick <= t.back(); tick += 0.2) ticks.push_back(tick);
  svg::Axis x{"time (s)", svg::Scale::linear, t.front(), t.back(), 1.0, ticks,
              [](double v) { return fixed(v, 1); }};
  svg::Chart chart("Hardware-like kick: the gait schedule", x,
                   std::vector<std::string>{"right leg", "left leg", "support", "kick phase"});
  const auto runs = [&](const std::function<std::string(std::size_t)>& state, int row,
                        const std::map<std::string, int>& series) {
    std::size_t begin = 0;
    for (std::size_t i = 1; i <= log.rows(); ++i) {
      if (i < log.rows() && state(i) == state(begin)) continue;
      const std::string s = state(begin);
      const auto it = series.find(s);
      if (it != series.end()) chart.add_interval(row, t[begin], t[i - 1], it->second, s);
      begin = i;
    }
  };
  const auto& left = log.at("left_contact");
  const auto& right = log.at("right_contact");
  const std::map<std::string, int> leg = {{"stance", 3}, {"swing", 0}};
  runs([&](std::size_t i) { return right[i] > 0.5 ? std::string("stance") : std::string("swing"); }, 0, leg);
  runs([&](std::size_t i) { return left[i] > 0.5 ? std::string("stance") : std::string("swing"); }, 1, leg);
  runs([&](std::size_t i) {
    return left[i] > 0.5 && right[i] > 0.5 ? std::string("double support") : std::string("single support");
  }, 2, {{"double support", 7}, {"single support", 5}});
  runs([&](std::size_t i) { return "kick: " + log.phase[i]; }, 3,
       {{"kick: shift", 4}, {"kick: swing", 1}, {"kick: recover", 2}});
  if (std::isfinite(hit)) chart.add_vertical_line(hit, "hit");
  chart.set_legend_corner(svg::Chart::Corner::below);
  chart.add_note("Measured foot contacts of the simulated robot. The kick extends the swing of the kicking "
                 "leg to the planned swing time and the standing leg holds its stance (stance_hold) "
                 "until the kicking foot lands; the regular walking swing is " +
                 fixed(control::GaitOptions{}.swing_duration, 2) + " s.");
  return chart.render();
}

// The foot's path in the kick frame (side view), reference and measured.
std::string path_svg(const Log& log, std::size_t from, std::size_t to, std::size_t hit) {
  std::vector<svg::Point> ref, foot, mark;
  for (std::size_t i = from; i < to; ++i) {
    ref.push_back({log.at("foot_ref_x")[i], log.at("foot_ref_z")[i]});
    foot.push_back({log.at("foot_x")[i], log.at("foot_z")[i]});
  }
  if (hit < log.rows()) mark.push_back({log.at("foot_x")[hit], log.at("foot_z")[hit]});
  double x0 = INFINITY, x1 = -INFINITY, z0 = INFINITY, z1 = -INFINITY;
  for (const auto* c : {&ref, &foot}) {
    for (const auto& p : *c) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
      x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), z0 = std::min(z0, p.y), z1 = std::max(z1, p.y);
    }
  }
  const double w = std::max(x1 - x0 + 0.06, 2.0 * (z1 - z0 + 0.06));
  const double cx = 0.5 * (x0 + x1), cz = 0.5 * (z0 + z1);
  svg::Axis x{"x, forward (m)", svg::Scale::linear, cx - 0.5 * w, cx + 0.5 * w, 1.0, {}, {}};
  svg::Axis y{"z, up (m)", svg::Scale::linear, cz - 0.25 * w, cz + 0.25 * w, 1.0, {}, {}};
  svg::Chart chart("Hardware-like kick: the foot's path, side view", x, y);
  chart.add_line(0, "reference", ref, true);
  chart.add_line(1, "measured", foot);
  chart.add_points(2, "first foot-ball contact", mark);
  chart.set_legend_corner(svg::Chart::Corner::upper_left);
  chart.add_note("The striking point in the kick frame (origin at the kicking hip at lift-off, x along the "
                 "heading, z up), from lift-off to touchdown; equal scales on both axes.");
  return chart.render();
}

Experiment hardware_kick(const nlohmann::json& j, const Log& log, Context& c, std::string* why) {
  Experiment e;
  e.id = "hardware-kick";
  e.title = "Hardware-like kick (3 m/s, ball 0.2 m ahead)";
  e.paper = "Section IV-E (l. 572-576) and the figure fig:trajandgait (l. 517-544).";
  e.text = "The paper's hardware kick, on the simulated robot: 3 m/s at a ball 0.2 m ahead, from "
           "standing (the paper's robot walked into it).";
  e.commands = {"stoft report kicks --only hardware --out robot-kicks"};
  const double swing = number(j, "single_support");
  e.rows.push_back(row("kick (swing) duration", "0.59 s (l. 576)", swing, "s", fixed(swing, 3) + " s",
                       near(swing, 0.59, 0.10),
                       percent_off(swing, 0.59) + " (criterion: within 10 %; the duration is the "
                       "planner's optimum for this robot's limits)"));
  const double speed = number(j, "measured_impact_speed");
  e.rows.push_back(row("foot speed at the hit", "3 m/s (l. 573)", speed, "m/s", fixed(speed, 3) + " m/s",
                       near(speed, 3.0, 0.05), percent_off(speed, 3.0) + " (criterion: within 5 %)"));
  const double extended = swing / control::GaitOptions{}.swing_duration;
  e.rows.push_back(row("the stance phase is extended for the kick", "\"adaptively extended\" (l. 576)", extended,
                       "1", fixed(extended, 2) + " x the walking swing (" +
                                fixed(control::GaitOptions{}.swing_duration, 2) + " s)",
                       extended > 1.0, "single support over the regular swing duration"));
  std::size_t lift = 0, down = log.rows();
  for (std::size_t i = 0; i < log.rows(); ++i) {
    if (lift == 0 && log.phase[i] == "swing") lift = i;
    if (lift > 0 && down == log.rows() && log.phase[i] != "swing") down = i;
  }
  const std::size_t hit = impact_row(log);
  const double t_hit = hit < log.rows() ? log.at("t")[hit] : std::nan("");
  const double error = 100.0 * tracking_error(log, hit, row_at(log, t_hit + 0.1));
  e.rows.push_back(row("the hit disturbs the foot's path little", "\"limited disturbance\" (l. 574)", error, "cm",
                       fixed(error, 1) + " cm from the reference within 0.1 s of the hit", error < 3.0,
                       "criterion: under 3 cm (the paper gives no number)"));
  if (!c.files->stage(c.dir + "hardware-path.svg", path_svg(log, lift, down, hit), why) ||
      !c.files->stage(c.dir + "hardware-schedule.svg", schedule_svg(log, t_hit), why)) {
    return e;
  }
  e.figures.push_back({"hardware-path.svg", "The foot's path in the kick frame, reference and measured (the "
                                            "paper's fig:traj)."});
  e.figures.push_back({"hardware-schedule.svg", "The gait schedule around the kick: stance and swing per leg, "
                                                "single and double support (the paper's fig:gait)."});
  e.figures.push_back({"robot-kicks/hardware-foot-position.svg", "Foot position against time, reference dashed."});
  return e;
}

}  // namespace

bool robot_kicks(Context& c, std::vector<Experiment>* out, std::string* why) {
  KickReportOptions options;
  options.out = c.dir + "robot-kicks";
  if (write_kick_report(options, *c.progress, why) != 0) return false;
  const std::string d = options.out + "/";
  nlohmann::json toe, inside, hardware;
  Log toe_log, inside_log, hardware_log;
  if (!read_json(d + "toe.json", &toe, why) || !read_json(d + "inside.json", &inside, why) ||
      !read_json(d + "hardware.json", &hardware, why) || !read_log(d + "toe.csv", &toe_log, why) ||
      !read_log(d + "inside.csv", &inside_log, why) || !read_log(d + "hardware.csv", &hardware_log, why)) {
    return false;
  }
  out->push_back(toe_kick(toe, toe_log));
  out->push_back(inside_kick(inside, inside_log));
  why->clear();
  Experiment h = hardware_kick(hardware, hardware_log, c, why);
  if (!why->empty()) return false;
  out->push_back(std::move(h));
  for (std::size_t i = out->size() - 3; i < out->size(); ++i) {
    for (std::string& command : (*out)[i].commands) {
      command.replace(command.find("--out robot-kicks"), 17, "--out " + options.out);
    }
  }
  return true;
}

namespace {

struct SweepResult {
  std::string dir;  // relative to the report
  std::string command;
  std::map<std::string, std::map<double, double>> rate;  // planner -> angle -> success (0..1)
};

bool sweep(Context& c, const std::string& sub, const std::string& scenario, double distance,
           SweepResult* result, std::string* why) {
  sim::SweepSpec spec;
  const int step = c.options.quick ? 30 : 10;
  for (int a = -90; a <= 90; a += step) spec.angles_deg.push_back(a);
  spec.trials = c.options.quick ? 2 : 10;
  spec.base.distance = distance;
  const sim::RobotKickConfig robot;
  const auto episodes = sim::sweep_episodes(spec);
  const auto begin = std::chrono::steady_clock::now();
  SweepTable table;
  if (!spec.validate(why) ||
      !run_sweep_table(spec, scenario, robot, episodes, c.options.jobs, {}, &table, why)) {
    return false;
  }
  SweepRun run;
  result->dir = sub;
  result->command = "stoft sweep --angles -90:90:" + std::to_string(step) + " --trials " + std::to_string(spec.trials) + " --distance " +
                    format_number(distance) + " --planners stoft,baseline --scenario " + scenario +
                    " --jobs " + std::to_string(c.options.jobs) + " --seed 1" +
                    (scenario == "kick" ? " --approach stand --estimator truth" : "") + " --out " + c.dir + sub;
  run.commands = {result->command};
  run.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  run.jobs = c.options.jobs;
  if (!write_sweep(c.dir + sub, table, std::nullopt, run, why)) return false;
  nlohmann::json summary;
  if (!read_json(c.dir + sub + "/summary.json", &summary, why)) return false;
  for (const auto& [planner, angles] : summary.at("success_rate").items()) {
    for (const auto& [angle, rate] : angles.items()) {
      result->rate[planner][std::strtod(angle.c_str(), nullptr)] = rate.get<double>();
    }
  }
  *c.progress << "paper: " << sub << " in " << fixed(run.wall_time_s, 0) << " s\n";
  return true;
}

// The lowest and mean success (%) of `planner` over angles in [lo, hi].
std::pair<double, double> rates(const SweepResult& s, const std::string& planner, double lo, double hi) {
  double low = INFINITY, sum = 0.0;
  int n = 0;
  for (const auto& [angle, rate] : s.rate.at(planner)) {
    if (angle < lo - 1e-9 || angle > hi + 1e-9) continue;
    low = std::min(low, 100.0 * rate), sum += 100.0 * rate, ++n;
  }
  return {low, n > 0 ? sum / n : std::nan("")};
}

std::vector<svg::Point> curve(const SweepResult& s, const std::string& planner) {
  std::vector<svg::Point> points;
  for (const auto& [angle, rate] : s.rate.at(planner)) points.push_back({angle, 100.0 * rate});
  return points;
}

Experiment robot_accuracy(const SweepResult& robot) {
  Experiment e;
  e.id = "accuracy-robot";
  e.title = "Accuracy study on the robot (3 m, -90..90 deg)";
  e.paper = "Section IV-D (l. 563-570) and the figure fig:accuracy (l. 509-514).";
  e.text = "The whole robot kicks from standing at goals 3 m away, -90..90 deg in 10 deg steps (15 with --quick), with "
           "the sweep's noise (ball placement, restitution, rolling, grass friction), STOFT beside the "
           "straight-kick baseline; the per-angle rates are in " + robot.dir + "/report.md.";
  e.commands = {robot.command};
  const auto [all_low, all_mean] = rates(robot, "stoft", -90, 90);
  e.rows.push_back(row("STOFT success over -90..90 deg", "\"nearly 100 %\" (l. 46)", all_mean, "%",
                       fixed(all_mean, 1) + " % (lowest angle " + fixed(all_low, 0) + " %)", all_mean >= 95.0,
                       "criterion: at least 95 %"));
  const double mid = std::min(rates(robot, "stoft", -30, 30).first, rates(robot, "stoft", 60, 90).first);
  e.rows.push_back(row("STOFT at -30..30 and 60..90 deg", "100 % (l. 570)", mid, "%", "lowest " + fixed(mid, 0) + " %",
                       mid >= 100.0 - 1e-9, mid >= 100.0 - 1e-9 ? "every trial scores" : "some trials miss"));
  const double left = rates(robot, "stoft", -90, -60).first;
  e.rows.push_back(row("STOFT at -90..-60 deg (the other foot)", "\"the same high success rate\" (l. 570)", left,
                       "%", "lowest " + fixed(left, 0) + " %", left >= 100.0 - 1e-9,
                       left >= 100.0 - 1e-9 ? "every trial scores" : "some trials miss"));
  int better = 0, angles = 0;
  for (const auto& [angle, rate] : robot.rate.at("stoft")) {
    ++angles;
    if (rate >= robot.rate.at("baseline").at(angle)) ++better;
  }
  const double share = 100.0 * better / std::max(angles, 1);
  e.rows.push_back(row("STOFT at least the baseline's rate at every angle", "\"consistently\" higher (l. 512)",
                       share, "%",
                       std::to_string(better) + " of " + std::to_string(angles) + " angles; baseline over all " +
                           fixed(rates(robot, "baseline", -90, 90).second, 1) + " %",
                       better == angles, "the baseline scores only near straight ahead"));
  e.figures.push_back({robot.dir + "/success-rate.svg",
                       "Success rate per goal angle, STOFT and the baseline, on the robot (the paper's fig:accuracy)."});
  return e;
}

Experiment foot_accuracy(const std::vector<std::pair<double, SweepResult>>& feet) {
  Experiment e;
  e.id = "accuracy-distance";
  e.title = "Accuracy study at 2, 3, 4 and 8 m (floating foot)";
  e.paper = "the paper tests 3 m only (l. 565); its abstract: \"nearly 100 %\" over -90..90 deg (l. 46).";
  e.text = "The floating-foot lab (the planned swing on a foot driven in MuJoCo, the ball, the goal) at "
           "four goal distances, the same angles, trials and noise.";
  for (const auto& [d, s] : feet) {
    e.commands.push_back(s.command);
    const auto [low, mean] = rates(s, "stoft", -90, 90);
    const std::string ours = fixed(mean, 1) + " % (lowest angle " + fixed(low, 0) + " %); baseline " +
                             fixed(rates(s, "baseline", -90, 90).second, 1) + " %";
    const std::string claim = "STOFT success at " + format_number(d) + " m";
    if (d == 3.0) {
      e.rows.push_back(row(claim, "\"nearly 100 %\" (l. 46)", mean, "%", ours, mean >= 95.0, "criterion: at least 95 %"));
    } else {
      e.rows.push_back(extra_row(claim, "- (3 m only)", mean, "%", ours,
                                 mean >= 95.0 ? "as at 3 m"
                                              : "at 8 m the ball's 5 mm placement noise tilts the launch by a "
                                                "few degrees, enough to hit a post; see " + s.dir + "/report.md"));
    }
    e.figures.push_back({s.dir + "/success-rate.svg", "Success rate per angle at " + format_number(d) + " m."});
  }
  e.figures.insert(e.figures.begin(), {"accuracy-distance.svg", "STOFT's success rate per angle at every distance, "
                                                                "the robot's at 3 m beside it."});
  return e;
}

}  // namespace

bool accuracy(Context& c, std::vector<Experiment>* out, std::string* why) {
  SweepResult robot;
  if (!sweep(c, "robot-accuracy-sweep", "kick", 3.0, &robot, why)) return false;
  std::vector<std::pair<double, SweepResult>> feet;
  for (double d : {2.0, 3.0, 4.0, 8.0}) {
    SweepResult s;
    if (!sweep(c, "foot-sweep-" + format_number(d) + "m", "foot-kick", d, &s, why)) return false;
    feet.emplace_back(d, std::move(s));
  }
  svg::Axis x{"goal angle (deg, positive left)", svg::Scale::linear, -90.0, 90.0, 1.0,
              {-90, -60, -30, 0, 30, 60, 90}, {}};
  svg::Axis y{"success rate (%)", svg::Scale::linear, 0.0, 105.0, 1.0, {0, 20, 40, 60, 80, 100}, {}};
  svg::Chart chart("Accuracy: STOFT's success rate per goal angle", x, y);
  for (std::size_t i = 0; i < feet.size(); ++i) {
    chart.add_line(static_cast<int>(i), "floating foot, " + format_number(feet[i].first) + " m",
                   curve(feet[i].second, "stoft"));
  }
  chart.add_line(4, "robot, 3 m", curve(robot, "stoft"));
  chart.add_line(7, "robot, 3 m, baseline", curve(robot, "baseline"), true);
  chart.add_note(std::to_string(c.options.quick ? 2 : 10) + " trials per angle and planner, noise on, seed 1; "
                 "curves at 100 % lie on top of each other. The paper's study: the robot at 3 m, 10 "
                 "trials per angle.");
  if (!c.files->stage(c.dir + "accuracy-distance.svg", chart.render(), why)) return false;
  out->push_back(robot_accuracy(robot));
  out->push_back(foot_accuracy(feet));
  return true;
}

}  // namespace stoft::reports::paper
