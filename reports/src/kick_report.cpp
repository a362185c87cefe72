#include "stoft/reports/kick_report.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <vector>

#include "stoft/reports/atomic_output.h"
#include "stoft/reports/command_config.h"
#include "stoft/reports/config_record.h"
#include "stoft/reports/number_text.h"
#include "stoft/reports/episode_records.h"
#include "stoft/sim/robot_kick_experiments.h"
#include "stoft/reports/svg_plot.h"
#include "kick_log_table.h"

namespace stoft::reports {
namespace {

// The log of one episode, column by column (the numeric ones; kick_phase as text).
using Log = KickLogTable;

Log parse_log(const std::string& text) { return parse_kick_log_table(text); }

struct Window {
  size_t begin = 0, end = 0;    // rows shown
  double impact = std::nan("");  // time of the first foot-ball contact
  double lift = std::nan(""), touchdown = std::nan("");
};

// From 0.3 s before the lift-off to 0.5 s after the touchdown.
Window window_of(const Log& log) {
  Window w;
  const std::vector<double>& t = log.column.at("t");
  const std::vector<double>& impact = log.column.at("impact");
  size_t lift = log.rows(), down = log.rows();
  for (size_t i = 0; i < log.rows(); ++i) {
    if (lift == log.rows() && log.phase[i] == "swing") lift = i;
    if (lift < log.rows() && down == log.rows() && log.phase[i] != "swing") down = i;
    if (std::isnan(w.impact) && impact[i] > 0.5) w.impact = t[i];
  }
  if (lift == log.rows()) {
    w.end = log.rows();
    return w;
  }
  if (down == log.rows()) down = log.rows() - 1;
  w.lift = t[lift];
  w.touchdown = t[down];
  w.begin = lift;
  while (w.begin > 0 && t[w.begin] > w.lift - 0.3) --w.begin;
  w.end = down;
  while (w.end < log.rows() && t[w.end] < w.touchdown + 0.5) ++w.end;
  return w;
}

struct Series {
  std::string column;
  std::string label;
  int colour;
  bool dashed;
  double scale = 1.0;
};

std::string chart(const Log& log, const Window& w, const std::string& title, const std::string& unit,
                  const std::vector<Series>& series, const std::string& note) {
  const std::vector<double>& t = log.column.at("t");
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Series& s : series) {
    const std::vector<double>& v = log.column.at(s.column);
    for (size_t i = w.begin; i < w.end; ++i) {
      if (!std::isfinite(v[i])) continue;
      lo = std::min(lo, s.scale * v[i]);
      hi = std::max(hi, s.scale * v[i]);
    }
  }
  if (!std::isfinite(lo)) lo = -1.0, hi = 1.0;
  const double pad = std::max(0.08 * (hi - lo), 1e-3);
  svg::Axis x{"time (s)", svg::Scale::linear, t[w.begin], t[std::max(w.end, w.begin + 1) - 1], 1.0, {}, {}};
  svg::Axis y{unit, svg::Scale::linear, lo - pad, hi + pad, 1.0, {}, {}};
  svg::Chart c(title, x, y);
  for (const Series& s : series) {
    const std::vector<double>& v = log.column.at(s.column);
    std::vector<svg::Point> points;
    for (size_t i = w.begin; i < w.end; ++i) {
      if (std::isfinite(v[i])) points.push_back({t[i], s.scale * v[i]});
    }
    c.add_line(s.colour, s.label, points, s.dashed);
  }
  if (std::isfinite(w.lift)) c.add_vertical_line(w.lift, "lift-off");
  if (std::isfinite(w.impact)) c.add_vertical_line(w.impact, "impact");
  if (std::isfinite(w.touchdown)) c.add_vertical_line(w.touchdown, "touchdown");
  c.add_note(note);
  return c.render();
}

std::string command_line(const sim::RobotKickExperiment& e) {
  const sim::RobotKickConfig& c = e.config;
  std::string s = "stoft sim --scenario kick --angle " + format_number(e.angle_deg) +
                  " --impact-speed " + format_number(c.impact_speed);
  if (c.style) s += " --style " + std::string(planners::to_string(*c.style));
  if (c.chain.ball_ahead > 0.0) s += " --ball-ahead " + format_number(c.chain.ball_ahead);
  if (c.chain.a_max > 0.0) s += " --a-max " + format_number(c.chain.a_max);
  s += " --rho " + format_number(c.chain.rho);
  return s + " --seed " + std::to_string(c.kick.seed) + " --log " + e.name + ".csv";
}

std::string number_or_dash(double x, int digits) {
  if (!std::isfinite(x)) return "-";
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, x);
  return buffer;
}

}  // namespace

namespace {

// The experiments named in `only` (comma-separated; empty: all), in the order given.
bool select_experiments(const std::string& only_, std::vector<sim::RobotKickExperiment>* out,
                        std::string* why) {
  std::vector<sim::RobotKickExperiment> experiments = sim::robot_kick_experiments();
  if (!only_.empty()) {
    std::vector<sim::RobotKickExperiment> chosen;
    std::stringstream names(only_);
    for (std::string name; std::getline(names, name, ',');) {
      const auto it = std::find_if(experiments.begin(), experiments.end(),
                                   [&](const sim::RobotKickExperiment& e) { return e.name == name; });
      if (it == experiments.end()) {
        *why = "--only: unknown experiment '" + name + "' (valid: toe, inside, hardware)";
        return false;
      }
      chosen.push_back(*it);
    }
    experiments = chosen;
  }
  *out = experiments;
  return true;
}

// The Fig. 3 charts of one kick: (file suffix, SVG text).
std::vector<std::pair<std::string, std::string>> kick_figures(const Log& parsed, const Window& w,
                                                              const sim::RobotKickExperiment& e) {
  const std::string frame = "Kick frame at the kicking hip at lift-off (x forward, y left, z up).";
  return {
      {"foot-position",
       chart(parsed, w, e.title + ": foot position", "position (m)",
             {{"foot_x", "x", 0, false}, {"foot_ref_x", "x reference", 0, true},
              {"foot_y", "y", 1, false}, {"foot_ref_y", "y reference", 1, true},
              {"foot_z", "z", 2, false}, {"foot_ref_z", "z reference", 2, true}},
             frame)},
      {"foot-velocity",
       chart(parsed, w, e.title + ": foot velocity", "velocity (m/s)",
             {{"foot_vx", "vx", 0, false}, {"foot_ref_vx", "vx reference", 0, true},
              {"foot_vy", "vy", 1, false}, {"foot_ref_vy", "vy reference", 1, true},
              {"foot_vz", "vz", 2, false}, {"foot_ref_vz", "vz reference", 2, true}},
             frame)},
      {"body-velocity",
       chart(parsed, w, e.title + ": body velocity", "velocity (m/s)",
             {{"base_vx", "vx", 0, false}, {"base_vy", "vy", 1, false}, {"base_vz", "vz", 2, false}},
             "The base's linear velocity in the world frame (x along the heading at the start).")},
      {"foot-euler",
       chart(parsed, w, e.title + ": foot orientation", "angle (deg)",
             {{"foot_roll", "roll", 0, false, 180.0 / M_PI},
              {"foot_pitch", "pitch", 1, false, 180.0 / M_PI},
              {"foot_yaw", "yaw", 2, false, 180.0 / M_PI}},
             "The kicking foot's roll, pitch and yaw relative to the kick frame; the line foot's "
             "roll is free, its yaw turns to the strike and back.")},
  };
}

// One kick's section of report.md, up to its figures.
void kick_section(const sim::RobotKickExperiment& e, const sim::RobotKickResult& r, std::ostringstream& md) {
  const sim::FootKickResult& s = r.shot;
  md << "## " << e.title << "\n\n"
     << "`" << command_line(e) << "`\n\n"
     << "The paper: " << e.paper << "\n\nOur reading: " << e.reading << "\n\n"
     << "| | planned | measured |\n|---|---:|---:|\n"
     << "| foot speed at impact (m/s) | " << number_or_dash(s.planned_impact_speed, 3) << " | "
     << number_or_dash(s.measured_impact_speed, 3) << " |\n"
     << "| impact after lift-off (s) | " << number_or_dash(s.planned_impact_time, 3) << " | "
     << number_or_dash(s.measured_impact_time, 3) << " |\n"
     << "| swing = single support (s) | " << number_or_dash(r.planned_swing_time, 3) << " | "
     << number_or_dash(r.single_support, 3) << " |\n"
     << "| ball speed after the hit (m/s) | " << number_or_dash(s.predicted_ball_speed, 3)
     << " | " << number_or_dash(s.ball_speed_after, 3) << " |\n\n"
     << "Impact point " << number_or_dash(1000.0 * r.impact_point_error, 1)
     << " mm from the plan; foot speed " << number_or_dash(100.0 * r.impact_speed_error, 1)
     << " % off the plan; " << r.plans << " plan(s); outcome " << sim::to_string(s.outcome)
     << "; " << (r.fell ? "the robot fell" : "the robot stayed up")
     << ", peak tilt after the hit " << number_or_dash(r.peak_tilt_after * 180.0 / M_PI, 2)
     << " deg, largest body velocity change " << number_or_dash(r.velocity_disturbance, 3)
     << " m/s, settled " << number_or_dash(r.settle_time, 2) << " s after the hit.\n\n";
}

}  // namespace

int write_kick_report(const KickReportOptions& options, std::ostream& progress, std::string* why) {
  const std::string& out_ = options.out;
  const std::string& only_ = options.only;
  std::vector<sim::RobotKickExperiment> experiments;
  if (!select_experiments(only_, &experiments, why)) return 2;
  OutputFolder folder;
  if (!folder.create(out_, why)) {
    *why = "--out: " + *why;
    return 2;
  }
  AtomicFiles files;
  const std::string dir = out_ + "/";
  std::ostringstream md;
  md << "# The paper's kicks on the whole robot\n\n"
     << "The PEARL-like biped in MuJoCo 2.2 kicks from standing (truth estimator, seed 1): it "
        "shifts its weight onto the standing foot, swings the kicking leg on the STOFT plan "
        "through the ball while the MPC balances it on one line foot, lands and stands. Each "
        "figure shows the striking point (the centre of the foot's striker sphere) in the kick "
        "frame: origin at the kicking hip at lift-off, x along the heading, y left, z up; "
        "references dashed, measurements solid. Regenerate with `stoft report kicks --out "
     << out_ << "`; each kick alone with the command under its title.\n\n"
     << configuration_line(dir + kConfigFile, "stoft report kicks") << "\n\n";
  for (const sim::RobotKickExperiment& e : experiments) {
    std::ostringstream log_text;
    log_text.precision(6);
    sim::MjcfCompiler compiler;
    const sim::RobotKickResult r = sim::run_robot_kick(e.config, compiler, &log_text);
    if (r.shot.outcome == sim::Outcome::error) {
      *why = e.name + ": " + r.shot.error;
      return 2;
    }
    const std::string log = log_text.str();
    const Log parsed = parse_log(log);
    const Window w = window_of(parsed);
    const nlohmann::ordered_json episode = robot_episode_json(e.angle_deg, r);
    // The committed log holds the rows the figures show.
    std::string shown;
    {
      std::istringstream in(log);
      std::string line;
      for (size_t row = 0; std::getline(in, line); ++row) {
        if (row == 0 || (row - 1 >= w.begin && row - 1 < w.end)) shown += line + "\n";
      }
    }
    if (!files.stage(dir + e.name + ".csv", shown, why) ||
        !files.stage(dir + e.name + ".json", episode.dump(2) + "\n", why)) {
      *why = "--out: " + *why;
      return 2;
    }
    const auto figures = kick_figures(parsed, w, e);
    for (const auto& [suffix, svg_text] : figures) {
      if (!files.stage(dir + e.name + "-" + suffix + ".svg", svg_text, why)) {
        *why = "--out: " + *why;
        return 2;
      }
    }
    kick_section(e, r, md);
    for (const auto& [suffix, svg_text] : figures) {
      md << "![" << e.name << " " << suffix << "](" << e.name << "-" << suffix << ".svg)\n\n";
    }
    progress << e.name << ": " << sim::to_string(r.shot.outcome) << (r.fell ? ", fell" : "")
             << ", foot " << number_or_dash(r.shot.measured_impact_speed, 3) << " m/s (plan "
             << number_or_dash(r.shot.planned_impact_speed, 3) << "), swing "
             << number_or_dash(r.single_support, 3) << " s\n";
  }
  const config::Json tree = kick_report_schema().to_tree(KickReportConfig{options});
  if (!files.stage(dir + "report.md", md.str(), why) ||
      !files.stage(dir + kConfigFile, config_text(tree), why) || !files.commit(why)) {
    *why = "--out: " + *why;
    return 2;
  }
  folder.keep();
  return 0;
}

}  // namespace stoft::reports
