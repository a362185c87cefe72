#include "stoft/reports/sweep_report.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "stoft/reports/atomic_output.h"
#include "stoft/reports/number_text.h"
#include "stoft/reports/episode_records.h"
#include "stoft/config/grid.h"
#include "stoft/model/fail.h"
#include "sweep_files.h"


namespace stoft::reports {
namespace {

using Json = nlohmann::ordered_json;
using sweep_files::planner_label;
using sweep_files::read_text;
using sweep_files::spread;
using sweep_files::spread_json;
using sweep_files::Spread;

// Column access by name on trials.csv rows.
class Rows : public sweep_files::Columns {
 public:
  explicit Rows(const SweepTable& table)
      : Columns(trial_columns(table.config.value("scenario", std::string("foot-kick")))), table_(table) {}
  const std::vector<std::vector<std::string>>& all() const { return table_.rows; }

 private:
  const SweepTable& table_;
};

std::vector<std::string> config_planners(const SweepTable& t) {
  return t.config.at("planners").get<std::vector<std::string>>();
}
std::vector<double> config_angles(const SweepTable& t) {
  return t.config.at("angles").get<std::vector<double>>();
}

// Per planner and angle: episodes and goals, in config order.
struct Tally {
  std::map<std::string, std::map<std::string, std::pair<int, int>>> by_planner;  // scored, total
};

Tally tally(const SweepTable& table) {
  const Rows rows(table);
  Tally t;
  for (const auto& row : rows.all()) {
    auto& cell = t.by_planner[rows.text(row, "planner")][rows.text(row, "angle")];
    cell.second += 1;
    if (rows.text(row, "scored") == "1") cell.first += 1;
  }
  return t;
}

// The accuracy study's acceptance figures, per planner, over the kicked episodes.
struct ImpactFigures {
  Spread impact_speed_error;  // |measured foot speed at first contact / planned - 1|
  Spread ball_speed_error;    // |ball speed after / model prediction - 1|
  Spread direction_error;     // |launch direction - shot direction| (deg)
  std::map<std::string, int> outcomes;
  std::map<std::string, int> plan_status;
};

ImpactFigures impact_figures(const SweepTable& table, const std::string& planner) {
  const Rows rows(table);
  ImpactFigures f;
  std::vector<double> impact, ball, direction;
  for (const auto& row : rows.all()) {
    if (rows.text(row, "planner") != planner) continue;
    f.outcomes[rows.text(row, "outcome")] += 1;
    f.plan_status[rows.text(row, "plan_status")] += 1;
    const double planned = rows.number(row, "planned_impact_speed");
    const double measured = rows.number(row, "measured_impact_speed");
    if (std::isfinite(measured) && planned > 0.0) impact.push_back(std::abs(measured / planned - 1.0));
    const double predicted = rows.number(row, "predicted_ball_speed");
    const double after = rows.number(row, "ball_speed_after");
    if (std::isfinite(after) && predicted > 0.0) ball.push_back(std::abs(after / predicted - 1.0));
    const double dir = rows.number(row, "ball_direction_error_deg");
    if (std::isfinite(dir)) direction.push_back(std::abs(dir));
  }
  f.impact_speed_error = spread(impact);
  f.ball_speed_error = spread(ball);
  f.direction_error = spread(direction);
  return f;
}

// The whole robot's figures per planner (scenario kick).
struct RobotFigures {
  int episodes = 0, fell = 0, stood_after = 0, kicked = 0;
  Spread impact_point_error;  // m
  Spread single_support;      // s
  Spread peak_tilt;           // deg
  Spread settle_time;         // s
  Spread heading_change;      // deg
};

bool is_robot(const SweepTable& table) {
  return table.config.value("scenario", std::string("foot-kick")) == "kick";
}

RobotFigures robot_figures(const SweepTable& table, const std::string& planner) {
  const Rows rows(table);
  RobotFigures f;
  std::vector<double> point, support, tilt, settle, heading;
  for (const auto& row : rows.all()) {
    if (rows.text(row, "planner") != planner) continue;
    ++f.episodes;
    if (rows.text(row, "fell") == "1") ++f.fell;
    if (rows.text(row, "stood_after") == "1") ++f.stood_after;
    const double e = rows.number(row, "impact_point_error");
    if (std::isfinite(e)) {
      ++f.kicked;
      point.push_back(e);
    }
    for (auto [column, out] : {std::pair{"single_support", &support}, std::pair{"peak_tilt_after_deg", &tilt},
                               std::pair{"settle_time", &settle}, std::pair{"max_heading_change_deg", &heading}}) {
      const double x = rows.number(row, column);
      if (std::isfinite(x) && (std::string(column) != "single_support" || x > 0.0)) out->push_back(x);
    }
  }
  f.impact_point_error = spread(point);
  f.single_support = spread(support);
  f.peak_tilt = spread(tilt);
  f.settle_time = spread(settle);
  f.heading_change = spread(heading);
  return f;
}

Json summary_json(const SweepTable& table, const std::optional<sim::Shard>& shard) {
  const Tally t = tally(table);
  Json success = Json::object();
  Json minimum = Json::object();
  for (const auto& planner : config_planners(table)) {
    Json per_angle = Json::object();
    double lowest = std::nan("");
    for (const double angle : config_angles(table)) {
      const std::string key = format_number(angle);
      const auto p = t.by_planner.find(planner);
      if (p == t.by_planner.end() || p->second.count(key) == 0) continue;
      const auto [scored, total] = p->second.at(key);
      const double rate = static_cast<double>(scored) / total;
      per_angle[key] = rate;
      lowest = std::isnan(lowest) ? rate : std::min(lowest, rate);
    }
    success[planner] = per_angle;
    minimum[planner] = std::isfinite(lowest) ? Json(lowest) : Json(nullptr);
  }
  Json j;
  j["success_rate"] = success;
  j["min_success_rate"] = minimum;
  Json impact = Json::object();
  for (const auto& planner : config_planners(table)) {
    const ImpactFigures f = impact_figures(table, planner);
    Json p;
    p["foot_speed_at_impact_vs_plan"] = spread_json(f.impact_speed_error);
    p["ball_speed_after_vs_model"] = spread_json(f.ball_speed_error);
    p["launch_direction_error_deg"] = spread_json(f.direction_error);
    Json outcomes = Json::object();
    for (const auto& [name, count] : f.outcomes) outcomes[name] = count;
    p["outcomes"] = outcomes;
    Json status = Json::object();
    for (const auto& [name, count] : f.plan_status) status[name] = count;
    p["plan_status"] = status;
    impact[planner] = p;
  }
  j["relative_errors"] = impact;
  if (is_robot(table)) {
    Json robot = Json::object();
    for (const auto& planner : config_planners(table)) {
      const RobotFigures f = robot_figures(table, planner);
      robot[planner] = {{"episodes", f.episodes},
                        {"fell", f.fell},
                        {"stood_after", f.stood_after},
                        {"impact_point_error_m", spread_json(f.impact_point_error)},
                        {"single_support_s", spread_json(f.single_support)},
                        {"peak_tilt_after_deg", spread_json(f.peak_tilt)},
                        {"settle_time_s", spread_json(f.settle_time)},
                        {"max_heading_change_deg", spread_json(f.heading_change)}};
    }
    j["robot"] = robot;
  }
  j["episodes"] = table.rows.size();
  if (shard) j["shard"] = {{"index", shard->index}, {"count", shard->count}};
  j["config"] = table.config;
  return j;
}

std::string trials_csv(const SweepTable& table) {
  return sweep_files::csv_text(trial_columns(table.config.value("scenario", std::string("foot-kick"))),
                               table.rows);
}

// --- the figure --------------------------------------------------------------------------

const char* planner_colour(std::size_t i) {
  static const char* colours[] = {"#1f5fa8", "#e8892b", "#3a9b4a", "#9b3a8c"};
  return colours[i % 4];
}

std::string success_svg(const SweepTable& table) {
  const Tally t = tally(table);
  const auto angles = config_angles(table);
  const auto planners = config_planners(table);
  const double width = 960, height = 440;
  const double left = 70, right = 20, top = 50, bottom = 70;
  const double plot_w = width - left - right, plot_h = height - top - bottom;
  const double group = plot_w / static_cast<double>(angles.size());
  const double bar = 0.8 * group / static_cast<double>(planners.size());
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
    << "\" viewBox=\"0 0 " << width << ' ' << height << "\" font-family=\"sans-serif\" "
       "font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << width / 2 << "\" y=\"24\" text-anchor=\"middle\" font-size=\"15\">"
       "Scoring success rate per kick angle (goal "
    << fixed(table.config.at("distance").get<double>(), 1) << " m away, "
    << table.config.at("trials").get<int>() << " trials per bar)</text>\n";
  for (int k = 0; k <= 5; ++k) {
    const double y = top + plot_h * (1.0 - k / 5.0);
    s << "<line x1=\"" << left << "\" y1=\"" << fixed(y, 1) << "\" x2=\"" << width - right
      << "\" y2=\"" << fixed(y, 1) << "\" stroke=\"#dddddd\"/>\n"
      << "<text x=\"" << left - 8 << "\" y=\"" << fixed(y + 4, 1) << "\" text-anchor=\"end\">"
      << k * 20 << "</text>\n";
  }
  for (std::size_t a = 0; a < angles.size(); ++a) {
    const std::string key = format_number(angles[a]);
    const double x0 = left + group * static_cast<double>(a) + 0.1 * group;
    for (std::size_t p = 0; p < planners.size(); ++p) {
      const auto planner = t.by_planner.find(planners[p]);
      if (planner == t.by_planner.end() || planner->second.count(key) == 0) continue;
      const auto [scored, total] = planner->second.at(key);
      const double rate = static_cast<double>(scored) / total;
      const double h = plot_h * rate;
      s << "<rect x=\"" << fixed(x0 + bar * static_cast<double>(p), 2) << "\" y=\""
        << fixed(top + plot_h - h, 2) << "\" width=\"" << fixed(bar, 2) << "\" height=\""
        << fixed(h, 2) << "\" fill=\"" << planner_colour(p) << "\"><title>" << planners[p] << ' '
        << key << " deg: " << scored << '/' << total << "</title></rect>\n";
    }
    s << "<text x=\"" << fixed(x0 + 0.4 * group, 2) << "\" y=\"" << fixed(top + plot_h + 18, 1)
      << "\" text-anchor=\"middle\">" << key << "</text>\n";
  }
  s << "<line x1=\"" << left << "\" y1=\"" << top + plot_h << "\" x2=\"" << width - right
    << "\" y2=\"" << top + plot_h << "\" stroke=\"black\"/>\n"
    << "<line x1=\"" << left << "\" y1=\"" << top << "\" x2=\"" << left << "\" y2=\""
    << top + plot_h << "\" stroke=\"black\"/>\n"
    << "<text x=\"" << left + plot_w / 2 << "\" y=\"" << height - 30
    << "\" text-anchor=\"middle\">goal angle from the robot's heading (deg, positive left)</text>\n"
    << "<text transform=\"translate(18 " << top + plot_h / 2
    << ") rotate(-90)\" text-anchor=\"middle\">success rate (%)</text>\n";
  for (std::size_t p = 0; p < planners.size(); ++p) {
    const double x = left + 10 + 230.0 * static_cast<double>(p);
    s << "<rect x=\"" << x << "\" y=\"" << height - 18 << "\" width=\"12\" height=\"12\" fill=\""
      << planner_colour(p) << "\"/>\n"
      << "<text x=\"" << x + 18 << "\" y=\"" << height - 8 << "\">" << planner_label(planners[p])
      << "</text>\n";
  }
  s << "</svg>\n";
  return s.str();
}

// --- the report --------------------------------------------------------------------------

std::string percent(double fraction) { return fixed(100.0 * fraction, 1) + " %"; }

std::string spread_text(const Spread& s) {
  if (s.n == 0) return "-";
  return percent(s.median) + " / " + percent(s.max);
}

// The title, the shard, the settings beyond the defaults and what was simulated.
void report_intro(std::ostream& m, const SweepTable& table, const std::optional<sim::Shard>& shard) {
  const Json& c = table.config;
  m << "# Accuracy sweep: " << c.at("scenario").get<std::string>() << "\n\n";
  if (shard) {
    m << "**Shard " << shard->index << " of " << shard->count
      << "**: these rows are every " << shard->count << "th episode; `stoft merge` joins the "
      << "shards into the whole sweep.\n\n";
  }
  // Settings given by --config/--set beyond what the record below spells out (none for the
  // defaults, whose report stays as it was).
  if (c.contains("settings")) {
    m << "Settings that differ from the defaults (the full tree is in run.json):";
    for (const auto& [key, value] : c.at("settings").items()) m << " `" << key << "` = " << value.dump() << ";";
    m << "\n\n";
  }
  if (is_robot(table)) {
    m << "The whole PEARL-like biped in MuJoCo " << c.at("mujoco").get<std::string>()
      << " (approach " << c.value("approach", std::string("stand")) << ", estimator "
      << c.value("estimator", std::string("truth"))
      << "): a size-5 ball on grass placed within +-"
      << format_number(100.0 * c.value("placement_spread", 0.0))
      << " cm of its spot, a 0.9 m x 0.6 m x 0.6 m goal "
      << format_number(c.at("distance").get<double>())
      << " m from the ball at each angle from the robot's heading. The controller steps to its "
         "stance, shifts its weight, swings the kicking leg on the planned swing through the "
         "ball while the MPC balances it on the other leg, lands and stands. A goal: the ball's "
         "centre crosses the goal line between the posts and under the bar. ";
  } else {
    m << "The floating-foot kick lab (MuJoCo " << c.at("mujoco").get<std::string>()
      << "): a size-5 ball on grass, a 0.9 m x 0.6 m x 0.6 m goal "
      << format_number(c.at("distance").get<double>())
      << " m from the ball at each angle from the robot's heading, and the kicking foot driven "
         "along the planned swing in a fixed hip frame. A goal: the ball's centre crosses the goal "
         "line between the posts and under the bar. ";
  }
  m
    << c.at("trials").get<int>() << " trials per angle and planner, seed "
    << c.at("seed").get<std::uint64_t>() << ", " << table.rows.size() << " episodes.\n\n";

}

// Success rate per angle and planner, the lowest per planner, and the figure.
void report_success(std::ostream& m, const SweepTable& table) {
  const Tally t = tally(table);
  const auto angles = config_angles(table);
  const auto planners = config_planners(table);
  m << "## Success rate\n\n| angle (deg) |";
  for (const auto& p : planners) m << ' ' << planner_label(p) << " |";
  m << "\n|---:|";
  for (std::size_t i = 0; i < planners.size(); ++i) m << "---:|";
  m << '\n';
  std::map<std::string, double> lowest;
  for (const double angle : angles) {
    const std::string key = format_number(angle);
    m << "| " << key << " |";
    for (const auto& p : planners) {
      const auto planner = t.by_planner.find(p);
      if (planner == t.by_planner.end() || planner->second.count(key) == 0) {
        m << " - |";
        continue;
      }
      const auto [scored, total] = planner->second.at(key);
      const double rate = static_cast<double>(scored) / total;
      lowest[p] = lowest.count(p) ? std::min(lowest[p], rate) : rate;
      m << ' ' << percent(rate) << " (" << scored << '/' << total << ") |";
    }
    m << '\n';
  }
  m << "| **lowest** |";
  for (const auto& p : planners) m << ' ' << (lowest.count(p) ? percent(lowest[p]) : "-") << " |";
  m << "\n\n![success rate per angle](success-rate.svg)\n\n";

}

// The planned impact against the measured one, per planner.
void report_impact(std::ostream& m, const SweepTable& table) {
  const auto planners = config_planners(table);
  m << (is_robot(table) ? "## The planned impact on the robot\n\n" : "## The planned impact in the lab\n\n")
    << "Relative errors over the episodes whose foot touched the ball, median / max: the foot's "
       "speed at the first foot-ball contact against the plan's |v_B|; the ball's speed when "
       "the contact ends against the impact law (1 + alpha) |v_foot| with the planner's nominal "
       "alpha; the launch direction against the shot direction.\n\n"
       "| planner | kicked | foot speed vs plan | ball speed vs model | launch direction (deg) |\n"
       "|---|---:|---:|---:|---:|\n";
  for (const auto& p : planners) {
    const ImpactFigures f = impact_figures(table, p);
    m << "| " << planner_label(p) << " | " << f.impact_speed_error.n << " | "
      << spread_text(f.impact_speed_error) << " | " << spread_text(f.ball_speed_error) << " | "
      << (f.direction_error.n ? fixed(f.direction_error.median, 2) + " / " +
                                    fixed(f.direction_error.max, 2)
                              : "-")
      << " |\n";
  }
}

// The whole robot's figures (falls, standing after, impact point, support, tilt, settling).
void report_robot(std::ostream& m, const SweepTable& table) {
  const auto planners = config_planners(table);
  m << "\n## The robot\n\nFalls, standing for the run's time after the kick, and median / max "
       "over the episodes: the striking point's distance from the planned impact point at the "
       "first foot-ball contact, the kick's single support, the base's tilt from the impact "
       "on, the time from the impact until tilt < 2 deg and speed < 5 cm/s, and the largest "
       "heading change.\n\n"
       "| planner | fell | stood after | impact point (mm) | single support (s) | peak tilt "
       "(deg) | settle (s) | heading (deg) |\n|---|---:|---:|---:|---:|---:|---:|---:|\n";
  auto mm = [](const Spread& s) {
    return s.n ? fixed(1000.0 * s.median, 1) + " / " + fixed(1000.0 * s.max, 1) : std::string("-");
  };
  auto plain = [](const Spread& s) {
    return s.n ? fixed(s.median, 2) + " / " + fixed(s.max, 2) : std::string("-");
  };
  for (const auto& p : planners) {
    const RobotFigures f = robot_figures(table, p);
    m << "| " << planner_label(p) << " | " << f.fell << "/" << f.episodes << " | "
      << f.stood_after << "/" << f.episodes << " | " << mm(f.impact_point_error) << " | "
      << plain(f.single_support) << " | " << plain(f.peak_tilt) << " | "
      << plain(f.settle_time) << " | " << plain(f.heading_change) << " |\n";
  }
}

// Outcomes and plan statuses per planner.
void report_outcomes(std::ostream& m, const SweepTable& table) {
  const auto planners = config_planners(table);
  m << "\n## Outcomes\n\n| planner | outcomes | plan status |\n|---|---|---|\n";
  for (const auto& p : planners) {
    const ImpactFigures f = impact_figures(table, p);
    std::string outcomes, status;
    for (const auto& [name, count] : f.outcomes) {
      outcomes += (outcomes.empty() ? "" : ", ") + name + " " + std::to_string(count);
    }
    for (const auto& [name, count] : f.plan_status) {
      status += (status.empty() ? "" : ", ") + name + " " + std::to_string(count);
    }
    m << "| " << planner_label(p) << " | " << outcomes << " | " << status << " |\n";
  }

}

// The noise model and the planners compared.
void report_noise_and_planners(std::ostream& m, const SweepTable& table) {
  const Json& c = table.config;
  const Json& n = c.at("noise");
  const Json& b = c.at("ball");
  m << "\n## Noise (each episode draws its own from its seed)\n\n";
  if (!n.at("enabled").get<bool>()) {
    m << "Off: every trial of an angle is the same episode.\n";
  } else {
    m << "- Ball position: the planner is given the nominal position; the real ball is off by "
         "a normal error of sigma "
      << format_number(1000.0 * n.at("ball_position_sigma").get<double>())
      << " mm per horizontal axis (truncated at 3 sigma).\n"
      << "- Restitution (foot-ball and ground): uniform in " << format_number(b.at("restitution").get<double>())
      << " +- " << format_number(n.at("restitution_spread").get<double>())
      << "; the planner's impact law assumes " << format_number(b.at("restitution").get<double>())
      << ".\n"
      << "- Rolling deceleration: uniform in " << format_number(b.at("rolling_deceleration").get<double>())
      << " m/s^2 x (1 +- " << format_number(n.at("rolling_spread").get<double>()) << ").\n"
      << "- Ball-grass sliding friction: uniform in ["
      << format_number(n.at("sliding_friction_lo").get<double>()) << ", "
      << format_number(n.at("sliding_friction_hi").get<double>()) << "].\n";
  }
  m << "\nPlanners: STOFT chooses the foot and the kick style from the angle (toe kick within "
       "+-30 deg, the right foot's inside kick to the left, the left foot's inside kick below "
       "-60 deg, the right toe turned out in between), asks for a ground shot at the goal "
       "centre arriving at "
    << format_number(c.at("arrival_speed").get<double>())
    << " m/s (its ball model: a skid with grass friction "
    << format_number(c.at("ball").value("skid_friction", 0.0))
    << ", then rolling at the nominal deceleration), and plans the swing with plan_swing; the baseline kicks straight ahead at "
    << format_number(c.at("baseline_kick_speed").get<double>())
    << " m/s with a fixed Bezier swing. Plans that break a limit are not executed.\n";

}

// How the files were made (run.json's commands, time and threads).
void report_run(std::ostream& m, const SweepTable& table, const SweepRun& run) {
  const Json& c = table.config;
  m << "\n## Run\n\n";
  for (const auto& command : run.commands) m << "    " << command << '\n';
  m << "\nWall time " << fixed(run.wall_time_s, 1) << " s";
  if (run.commands.size() > 1) m << " (summed over " << run.commands.size() << " processes)";
  m << ", " << run.jobs << " thread(s) per process; physics timestep "
    << format_number(1000.0 * c.at("timestep").get<double>()) << " ms.\n";
}

std::string report_md(const SweepTable& table, const std::optional<sim::Shard>& shard,
                      const SweepRun& run) {
  std::ostringstream m;
  report_intro(m, table, shard);
  report_success(m, table);
  report_impact(m, table);
  if (is_robot(table)) report_robot(m, table);
  report_outcomes(m, table);
  report_noise_and_planners(m, table);
  report_run(m, table, run);
  return m.str();
}

// A SweepSpec with what sweep_episodes needs, from a config record.
bool spec_from_config(const Json& c, sim::SweepSpec* spec, std::string* why) {
  try {
    spec->angles_deg = c.at("angles").get<std::vector<double>>();
    spec->trials = c.at("trials").get<int>();
    spec->seed = c.at("seed").get<std::uint64_t>();
    spec->planners.clear();
    for (const auto& name : c.at("planners").get<std::vector<std::string>>()) {
      const auto p = planners::kick_planner_from_string(name);
      if (!p) return fail(why, "unknown planner '" + name + "'");
      spec->planners.push_back(*p);
    }
  } catch (const nlohmann::json::exception& e) {
    return fail(why, std::string("config: ") + e.what());
  }
  return true;
}

}  // namespace

nlohmann::ordered_json sweep_config_json(const sim::SweepSpec& spec, const std::string& scenario) {
  const sim::FootKickConfig& b = spec.base;
  Json c;
  c["scenario"] = scenario;
  c["angles"] = spec.angles_deg;
  c["trials"] = spec.trials;
  c["distance"] = b.distance;
  std::vector<std::string> planners;
  for (const auto p : spec.planners) planners.emplace_back(planners::to_string(p));
  c["planners"] = planners;
  c["seed"] = spec.seed;
  c["noise"] = {{"enabled", b.noise.enabled},
                {"ball_position_sigma", b.noise.ball_position_sigma},
                {"restitution_spread", b.noise.restitution_spread},
                {"rolling_spread", b.noise.rolling_spread},
                {"sliding_friction_lo", b.noise.sliding_friction_lo},
                {"sliding_friction_hi", b.noise.sliding_friction_hi}};
  c["ball"] = {{"radius", b.ball.radius},
               {"mass", b.ball.mass},
               {"restitution", b.ball.restitution},
               {"rolling_deceleration", b.ball.rolling_deceleration},
               {"skid_friction", b.ball.skid_friction}};
  c["arrival_speed"] = b.arrival_speed;
  c["baseline_kick_speed"] = b.baseline_kick_speed;
  c["timestep"] = b.timestep;
  c["contact_stiffness"] = b.contact.stiffness;
  c["solver"] = b.solver.backend;
  c["mujoco"] = mj_versionString();
  return c;
}

const std::vector<std::string>& trial_columns(const std::string& scenario) {
  static const std::vector<std::string> lab = [] {
    std::vector<std::string> c = {"index", "angle_index", "trial"};
    const auto& episode = episode_csv_columns();
    c.insert(c.end(), episode.begin(), episode.end());
    return c;
  }();
  static const std::vector<std::string> robot = [] {
    std::vector<std::string> c = {"index", "angle_index", "trial"};
    const auto& episode = robot_episode_csv_columns();
    c.insert(c.end(), episode.begin(), episode.end());
    return c;
  }();
  return scenario == "kick" ? robot : lab;
}

std::vector<std::string> trial_row(const sim::SweepEpisode& e, const sim::RobotKickResult& r) {
  std::vector<std::string> row = {std::to_string(e.index), std::to_string(e.angle_index),
                                  std::to_string(e.trial)};
  const auto fields = config::split(robot_episode_csv_row(e.angle_deg, r), ',');
  row.insert(row.end(), fields.begin(), fields.end());
  return row;
}

std::vector<std::string> trial_row(const sim::SweepEpisode& e, const sim::FootKickResult& r) {
  std::vector<std::string> row = {std::to_string(e.index), std::to_string(e.angle_index),
                                  std::to_string(e.trial)};
  const auto fields = config::split(episode_csv_row(e.angle_deg, r), ',');
  row.insert(row.end(), fields.begin(), fields.end());
  return row;
}

bool write_sweep(const std::string& dir, const SweepTable& table, const std::optional<sim::Shard>& shard,
                 const SweepRun& run, std::string* why) {
  OutputFolder folder;
  if (!folder.create(dir, why)) return false;
  const std::filesystem::path d(dir);
  Json run_json = sweep_files::run_record(run);
  if (!run.config.is_null()) run_json["config"] = run.config;
  // All five files or none (stoft/reports/atomic_output.h).
  AtomicFiles files;
  const bool written =
      files.stage((d / "trials.csv").string(), trials_csv(table), why) &&
      files.stage((d / "summary.json").string(), summary_json(table, shard).dump(2) + "\n", why) &&
      files.stage((d / "success-rate.svg").string(), success_svg(table), why) &&
      files.stage((d / "report.md").string(), report_md(table, shard, run), why) &&
      files.stage((d / "run.json").string(), run_json.dump(2) + "\n", why) && files.commit(why);
  if (written) folder.keep();
  return written;
}

bool merge_sweeps(const std::vector<std::string>& dirs, SweepTable* table, SweepRun* run,
                  std::string* why) {
  sweep_files::ShardFormat format;
  format.check = [](const Json& summary, std::string* reason) {
    if (summary.contains("config")) return true;
    *reason = "no config";
    return false;
  };
  format.header = [](const Json& config, std::vector<std::string>* header, std::string*) {
    *header = trial_columns(config.value("scenario", std::string("foot-kick")));
    return true;
  };
  format.keep_run_config = true;
  sweep_files::Shards shards;
  if (!sweep_files::read_shards(dirs, format, &shards, run, why)) return false;
  const Json* config = &shards.config;
  const auto& rows = shards.rows;
  sim::SweepSpec spec;
  if (!spec_from_config(*config, &spec, why)) return false;
  const auto episodes = sim::sweep_episodes(spec);
  if (rows.size() != episodes.size()) {
    return fail(why, std::to_string(rows.size()) + " episodes in the shards, the sweep has " +
                         std::to_string(episodes.size()));
  }
  table->config = *config;
  const Rows columns(*table);
  table->rows.clear();
  for (const auto& e : episodes) {
    const auto found = rows.find(e.index);
    if (found == rows.end()) return fail(why, "episode " + std::to_string(e.index) + " is missing");
    const auto& row = found->second;
    if (columns.text(row, "angle_index") != std::to_string(e.angle_index) ||
        columns.text(row, "trial") != std::to_string(e.trial) ||
        columns.text(row, "planner") != planners::to_string(e.planner) ||
        columns.text(row, "seed") != std::to_string(e.seed)) {
      return fail(why, "episode " + std::to_string(e.index) +
                           ": angle, trial, planner or seed differ from the sweep's");
    }
    table->rows.push_back(row);
  }
  return true;
}

bool run_sweep_table(const sim::SweepSpec& spec, const std::string& scenario,
                     const sim::RobotKickConfig& robot,
                     const std::vector<sim::SweepEpisode>& episodes, int jobs,
                     const std::function<void(int, int)>& progress, SweepTable* table,
                     std::string* why) {
  table->config = sweep_config_json(spec, scenario);
  table->rows.clear();
  if (scenario == "kick") {
    table->config["approach"] = std::string(sim::to_string(robot.approach));
    table->config["estimator"] = std::string(control::to_string(robot.estimator));
    table->config["placement_spread"] = robot.placement_spread;
    table->config["rho"] = robot.chain.rho;
    sim::RobotKickConfig config = robot;
    config.kick = spec.base;
    const auto results = sim::run_robot_sweep(spec, config, episodes, jobs, progress);
    for (std::size_t i = 0; i < episodes.size(); ++i) {
      if (results[i].shot.outcome == sim::Outcome::error) {
        *why = "episode " + std::to_string(episodes[i].index) + ": " + results[i].shot.error;
        return false;
      }
      table->rows.push_back(trial_row(episodes[i], results[i]));
    }
    return true;
  }
  const auto results = sim::run_sweep(spec, episodes, jobs, progress);
  for (std::size_t i = 0; i < episodes.size(); ++i) {
    if (results[i].outcome == sim::Outcome::error) {
      *why = "episode " + std::to_string(episodes[i].index) + ": " + results[i].error;
      return false;
    }
    table->rows.push_back(trial_row(episodes[i], results[i]));
  }
  return true;
}

}  // namespace stoft::reports
