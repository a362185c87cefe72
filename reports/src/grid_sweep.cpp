#include "stoft/reports/grid_sweep.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "stoft/config/grid.h"
#include "stoft/reports/atomic_output.h"
#include "stoft/reports/number_text.h"
#include "stoft/reports/episode_records.h"
#include "stoft/planners/kick.h"
#include "stoft/reports/svg_heatmap.h"
#include "stoft/reports/svg_plot.h"
#include "stoft/model/fail.h"
#include "sweep_files.h"

namespace stoft::reports {

namespace {

using config::Json;
using sweep_files::planner_label;
using sweep_files::read_text;
using sweep_files::spread;
using sweep_files::spread_json;
using sweep_files::Spread;

bool robot(const GridTable& t) { return t.config.scenario == "kick"; }

const std::vector<std::string>& episode_columns(const GridTable& t) {
  return robot(t) ? robot_episode_csv_columns() : episode_csv_columns();
}

// The swept keys that get a column of their own (the angle has the episode's).
bool own_column(const std::string& key) { return key != "angle"; }

std::vector<int> planner_ids(const config::SweepSettings& s) {
  std::vector<int> ids;
  for (const auto& name : s.planners) {
    int i = 0;
    for (const auto p : planners::kKickPlanners) {
      if (planners::to_string(p) == name) ids.push_back(i);
      ++i;
    }
  }
  return ids;
}

// --- figures from the rows ---------------------------------------------------------------

// What a group of episodes (one planner, a set of cells) scored and how well it hit.
struct Group {
  int episodes = 0, scored = 0;
  std::vector<double> impact, ball, direction;
  std::map<std::string, int> outcomes;
  double rate() const { return episodes > 0 ? static_cast<double>(scored) / episodes : std::nan(""); }
};

class Figures : sweep_files::Columns {
 public:
  explicit Figures(const GridTable& t) : Columns(grid_columns(t)), t_(t) {
    const auto episodes = config::grid_episodes(t.axes, t.config.sweep.trials,
                                                planner_ids(t.config.sweep), t.config.sweep.seed);
    cells_.reserve(t.rows.size());
    planners_.reserve(t.rows.size());
    for (const auto& row : t.rows) {
      const auto& e = episodes.at(static_cast<std::size_t>(std::stoi(row[0])));
      cells_.push_back(e.cell);
      planners_.push_back(e.planner);
    }
  }
  // Episodes of planner p in the cells that `keep(cell)` accepts.
  template <class Keep>
  Group group(int p, const Keep& keep) const {
    Group g;
    for (std::size_t i = 0; i < t_.rows.size(); ++i) {
      if (planners_[i] != p || !keep(cells_[i])) continue;
      const auto& row = t_.rows[i];
      ++g.episodes;
      if (text(row, "scored") == "1") ++g.scored;
      g.outcomes[text(row, "outcome")] += 1;
      const double planned = number(row, "planned_impact_speed");
      const double measured = number(row, "measured_impact_speed");
      if (std::isfinite(measured) && planned > 0.0) g.impact.push_back(std::abs(measured / planned - 1.0));
      const double predicted = number(row, "predicted_ball_speed");
      const double after = number(row, "ball_speed_after");
      if (std::isfinite(after) && predicted > 0.0) g.ball.push_back(std::abs(after / predicted - 1.0));
      const double dir = number(row, "ball_direction_error_deg");
      if (std::isfinite(dir)) g.direction.push_back(std::abs(dir));
    }
    return g;
  }

 private:
  const GridTable& t_;
  std::vector<int> cells_, planners_;
};

std::string value_label(const config::GridAxis& axis, std::size_t i) {
  return config::value_text(axis.values[i]);
}

Json summary_json(const GridTable& t, const std::optional<sim::Shard>& shard) {
  const Figures f(t);
  Json j;
  Json keys = Json::array();
  for (const auto& a : t.axes) keys.push_back(a.key);
  j["keys"] = keys;
  Json cells = Json::array();
  const int n = config::cell_count(t.axes);
  for (int c = 0; c < n; ++c) {
    const auto at = config::cell_at(t.axes, c);
    Json cell;
    cell["cell"] = c;
    Json values = Json::object();
    for (std::size_t k = 0; k < t.axes.size(); ++k) {
      values[t.axes[k].key] = t.axes[k].values[static_cast<std::size_t>(at[k])];
    }
    cell["values"] = values;
    Json per = Json::object();
    for (std::size_t p = 0; p < t.config.sweep.planners.size(); ++p) {
      const Group g = f.group(static_cast<int>(p), [c](int cc) { return cc == c; });
      if (g.episodes == 0) continue;
      Json q;
      q["episodes"] = g.episodes;
      q["scored"] = g.scored;
      q["success_rate"] = g.rate();
      q["foot_speed_at_impact_vs_plan"] = spread_json(spread(g.impact));
      q["ball_speed_after_vs_model"] = spread_json(spread(g.ball));
      q["launch_direction_error_deg"] = spread_json(spread(g.direction));
      Json outcomes = Json::object();
      for (const auto& [name, count] : g.outcomes) outcomes[name] = count;
      q["outcomes"] = outcomes;
      per[t.config.sweep.planners[p]] = q;
    }
    cell["planners"] = per;
    cells.push_back(cell);
  }
  j["cells"] = cells;
  j["episodes"] = t.rows.size();
  if (shard) j["shard"] = {{"index", shard->index}, {"count", shard->count}};
  j["config"] = config::run_schema().to_tree(t.config);
  return j;
}

std::string trials_csv(const GridTable& t) { return sweep_files::csv_text(grid_columns(t), t.rows); }

// --- figures -------------------------------------------------------------------------------

std::string file_key(const std::string& key) {
  std::string out = key;
  for (char& c : out) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) c = '_';
  }
  return out;
}

// Success rate (or the median impact error) per value pair of axes i (rows) and j (columns),
// over every other axis, for planner p.
std::vector<std::vector<double>> pair_values(const GridTable& t, const Figures& f, std::size_t i,
                                             std::size_t j, int p, bool impact) {
  std::vector<std::vector<double>> v(t.axes[i].values.size(),
                                     std::vector<double>(t.axes[j].values.size(), std::nan("")));
  for (std::size_t a = 0; a < t.axes[i].values.size(); ++a) {
    for (std::size_t b = 0; b < t.axes[j].values.size(); ++b) {
      const Group g = f.group(p, [&](int cell) {
        const auto at = config::cell_at(t.axes, cell);
        return at[i] == static_cast<int>(a) && at[j] == static_cast<int>(b);
      });
      if (g.episodes == 0) continue;
      v[a][b] = impact ? spread(g.impact).median : g.rate();
    }
  }
  return v;
}

std::string heatmap_svg(const GridTable& t, const Figures& f, std::size_t i, std::size_t j,
                        bool impact) {
  svg::Heatmap h;
  const std::string what = impact ? "Median foot speed error at impact vs the plan"
                                  : "Scoring success rate";
  h.title = what + " over " + t.axes[i].key + " and " + t.axes[j].key + " (" +
            std::to_string(t.config.sweep.trials) + " trials per cell and planner)";
  h.y_label = t.axes[i].key;
  h.x_label = t.axes[j].key;
  for (std::size_t a = 0; a < t.axes[i].values.size(); ++a) h.rows.push_back(value_label(t.axes[i], a));
  for (std::size_t b = 0; b < t.axes[j].values.size(); ++b) h.columns.push_back(value_label(t.axes[j], b));
  h.label_scale = 100.0;
  if (impact) {
    h.min = 0.0;
    h.max = 0.05;
    h.decimals = 1;
    h.high_is_good = false;
    h.value_unit = "error (%)";
  } else {
    h.value_unit = "success (%)";
  }
  for (std::size_t p = 0; p < t.config.sweep.planners.size(); ++p) {
    h.panels.push_back(svg::HeatmapPanel{planner_label(t.config.sweep.planners[p]),
                                         pair_values(t, f, i, j, static_cast<int>(p), impact)});
  }
  return h.render();
}

bool numeric(const config::GridAxis& axis) {
  for (const auto& v : axis.values) {
    if (!v.is_number()) return false;
  }
  return true;
}

std::vector<double> axis_rates(const GridTable& t, const Figures& f, std::size_t k, int p) {
  std::vector<double> out;
  for (std::size_t a = 0; a < t.axes[k].values.size(); ++a) {
    out.push_back(f.group(p, [&](int cell) {
                     return config::cell_at(t.axes, cell)[k] == static_cast<int>(a);
                   }).rate());
  }
  return out;
}

std::string line_svg(const GridTable& t, const Figures& f, std::size_t k) {
  const auto& axis = t.axes[k];
  svg::Axis x;
  x.label = axis.key;
  const bool by_value = numeric(axis);
  if (by_value) {
    x.min = axis.values.front().get<double>();
    x.max = axis.values.back().get<double>();
    for (const auto& v : axis.values) {
      x.min = std::min(x.min, v.get<double>());
      x.max = std::max(x.max, v.get<double>());
    }
    if (!(x.max > x.min)) {
      x.min -= 1.0;
      x.max += 1.0;
    }
  } else {
    x.min = -0.5;
    x.max = static_cast<double>(axis.values.size()) - 0.5;
    for (std::size_t a = 0; a < axis.values.size(); ++a) x.ticks.push_back(static_cast<double>(a));
    x.tick_label = [axis](double v) {
      const auto i = static_cast<std::size_t>(std::lround(v));
      return i < axis.values.size() ? config::value_text(axis.values[i]) : std::string();
    };
  }
  if (by_value) {
    for (const auto& v : axis.values) x.ticks.push_back(v.get<double>());
  }
  // A little room above 100 % and below 0 %, so that a line at either is not hidden by the frame.
  svg::Axis y;
  y.label = "success rate (%)";
  y.min = -3.0;
  y.max = 103.0;
  y.ticks = {0.0, 20.0, 40.0, 60.0, 80.0, 100.0};
  svg::Chart chart("Scoring success rate over " + axis.key + (t.axes.size() > 1 ? " (over every other swept key)" : ""),
                   x, y);
  for (std::size_t p = 0; p < t.config.sweep.planners.size(); ++p) {
    const auto rates = axis_rates(t, f, k, static_cast<int>(p));
    std::vector<svg::Point> points;
    for (std::size_t a = 0; a < rates.size(); ++a) {
      if (!std::isfinite(rates[a])) continue;
      points.push_back({by_value ? axis.values[a].get<double>() : static_cast<double>(a), 100.0 * rates[a]});
    }
    chart.add_line(static_cast<int>(p), planner_label(t.config.sweep.planners[p]), points);
  }
  return chart.render();
}

std::string percent_cell(const Group& g) {
  if (g.episodes == 0) return "-";
  return fixed(100.0 * g.rate(), 0) + " % (" + std::to_string(g.scored) + "/" +
         std::to_string(g.episodes) + ")";
}

// The title, the shard, the grid's keys and values, and the settings beyond the defaults.
void report_intro(std::ostream& m, const GridTable& t, const std::optional<sim::Shard>& shard) {
  const auto& s = t.config.sweep;
  m << "# Grid sweep: " << t.config.scenario << "\n\n";
  if (shard) {
    m << "**Shard " << shard->index << " of " << shard->count << "**: these rows are every "
      << shard->count << "th episode; `stoft merge` joins the shards into the whole sweep.\n\n";
  }
  const int cells = config::cell_count(t.axes);
  m << (t.config.scenario == "kick" ? "The whole PEARL-like biped kicks"
                                    : "The floating-foot kick lab (MuJoCo, a planned swing of a foot "
                                      "fixed to its hip)")
    << " over a grid of " << cells << " cells, " << s.trials << " trials per cell and planner ("
    << s.planners.size() << " planners: ";
  for (std::size_t p = 0; p < s.planners.size(); ++p) m << (p ? ", " : "") << s.planners[p];
  m << "), base seed " << s.seed << "; each episode's noise comes from a seed derived from its "
    << "cell and trial.\n\n| swept key | values | unit | description |\n|---|---|---|---|\n";
  for (const auto& a : t.axes) {
    const auto* key = config::run_schema().find(a.key);
    std::string values;
    for (std::size_t i = 0; i < a.values.size(); ++i) values += (i ? ", " : "") + value_label(a, i);
    m << "| `" << a.key << "` | " << values << " | " << key->info.unit << " | "
      << key->info.description << " |\n";
  }
  // The settings that differ from the defaults (besides the grid itself).
  const config::RunConfig defaults;
  const auto now = config::run_schema().to_values(t.config);
  const auto base = config::run_schema().to_values(defaults);
  std::string changed;
  for (std::size_t i = 0; i < now.size(); ++i) {
    if (now[i].first == "sweep.grid" || now[i].second == base[i].second) continue;
    changed += "- `" + now[i].first + "` = " + config::value_text(now[i].second) + " (default " +
               config::value_text(base[i].second) + ")\n";
  }
  m << "\nSettings that differ from the defaults: " << (changed.empty() ? "none.\n" : "\n\n" + changed);

}

// Success rate tables per pair of swept keys and planner (over every other key), with the
// pair's heatmaps.
void report_pairs(std::ostream& m, const GridTable& t, const Figures& f) {
  const auto& s = t.config.sweep;
  m << "\n## Success rate\n\nA goal: the ball's centre crosses the goal line between the posts "
       "and under the bar (0.9 m x 0.6 m). Each entry: rate (goals / episodes), over every "
       "other swept key.\n";
  for (std::size_t i = 0; i < t.axes.size(); ++i) {
    for (std::size_t j = i + 1; j < t.axes.size(); ++j) {
      const std::string name = file_key(t.axes[i].key) + "-" + file_key(t.axes[j].key);
      m << "\n### " << t.axes[i].key << " x " << t.axes[j].key << "\n\n";
      for (std::size_t p = 0; p < s.planners.size(); ++p) {
        m << planner_label(s.planners[p]) << ":\n\n| " << t.axes[i].key << " \\ " << t.axes[j].key;
        for (std::size_t b = 0; b < t.axes[j].values.size(); ++b) m << " | " << value_label(t.axes[j], b);
        m << " |\n|---";
        for (std::size_t b = 0; b < t.axes[j].values.size(); ++b) m << "|---:";
        m << "|\n";
        for (std::size_t a = 0; a < t.axes[i].values.size(); ++a) {
          m << "| " << value_label(t.axes[i], a);
          for (std::size_t b = 0; b < t.axes[j].values.size(); ++b) {
            m << " | " << percent_cell(f.group(static_cast<int>(p), [&](int cell) {
              const auto at = config::cell_at(t.axes, cell);
              return at[i] == static_cast<int>(a) && at[j] == static_cast<int>(b);
            }));
          }
          m << " |\n";
        }
        m << "\n";
      }
      m << "![success rate](success-" << name << ".svg)\n\n![impact error](impact-" << name
        << ".svg)\n";
    }
  }
}

// Success rate per value of each swept key and planner, with its line plot.
void report_keys(std::ostream& m, const GridTable& t, const Figures& f) {
  const auto& s = t.config.sweep;
  for (std::size_t k = 0; k < t.axes.size(); ++k) {
    m << "\n### " << t.axes[k].key << "\n\n| " << t.axes[k].key;
    for (const auto& p : s.planners) m << " | " << planner_label(p);
    m << " |\n|---";
    for (std::size_t p = 0; p < s.planners.size(); ++p) m << "|---:";
    m << "|\n";
    for (std::size_t a = 0; a < t.axes[k].values.size(); ++a) {
      m << "| " << value_label(t.axes[k], a);
      for (std::size_t p = 0; p < s.planners.size(); ++p) {
        m << " | " << percent_cell(f.group(static_cast<int>(p), [&](int cell) {
          return config::cell_at(t.axes, cell)[k] == static_cast<int>(a);
        }));
      }
      m << " |\n";
    }
    m << "\n![success rate over " << t.axes[k].key << "](success-" << file_key(t.axes[k].key)
      << ".svg)\n";
  }

}

// The impact figures and outcomes per planner over the whole grid.
void report_impact(std::ostream& m, const GridTable& t, const Figures& f) {
  const auto& s = t.config.sweep;
  m << "\n## Impact figures and outcomes\n\nPer planner over the whole grid, median / max over the "
       "kicked episodes: the foot's speed at the first foot-ball contact against the plan's "
       "|v_B|, the ball's speed after the contact against the impact law, the launch direction "
       "against the shot's (per cell in summary.json).\n\n"
       "| planner | episodes | foot speed vs plan | ball speed vs model | launch direction (deg) | outcomes |\n"
       "|---|---:|---:|---:|---:|---|\n";
  for (std::size_t p = 0; p < s.planners.size(); ++p) {
    const Group g = f.group(static_cast<int>(p), [](int) { return true; });
    auto pct = [](const std::vector<double>& v) {
      const Spread x = spread(v);
      return x.n ? fixed(100.0 * x.median, 1) + " % / " + fixed(100.0 * x.max, 1) + " %" : std::string("-");
    };
    const Spread d = spread(g.direction);
    std::string outcomes;
    for (const auto& [name, count] : g.outcomes) {
      outcomes += (outcomes.empty() ? "" : ", ") + name + " " + std::to_string(count);
    }
    m << "| " << planner_label(s.planners[p]) << " | " << g.episodes << " | " << pct(g.impact)
      << " | " << pct(g.ball) << " | "
      << (d.n ? fixed(d.median, 2) + " / " + fixed(d.max, 2) : std::string("-")) << " | "
      << outcomes << " |\n";
  }
}

std::string report_md(const GridTable& t, const std::optional<sim::Shard>& shard) {
  const Figures f(t);
  std::ostringstream m;
  report_intro(m, t, shard);
  report_pairs(m, t, f);
  report_keys(m, t, f);
  report_impact(m, t, f);
  m << "\n## Configuration\n\nThe full effective configuration (`stoft config show` with the "
       "same --config and --set prints it; `stoft sweep --config run.json --out DIR` reruns "
       "this sweep from its run.json, which holds the same tree). How the files were made "
       "(commands, wall time) is in run.json alone, so that this report is the same however the "
       "sweep was split.\n\n```json\n"
    << config::run_schema().to_tree(t.config).dump(2) << "\n```\n";
  return m.str();
}

}  // namespace

std::vector<std::string> grid_columns(const GridTable& t) {
  std::vector<std::string> c = {"index", "cell"};
  for (const auto& a : t.axes) {
    if (own_column(a.key)) c.push_back(a.key);
  }
  c.push_back("trial");
  const auto& e = episode_columns(t);
  c.insert(c.end(), e.begin(), e.end());
  return c;
}

bool run_grid_sweep(GridTable* table, const std::optional<sim::Shard>& shard, int jobs,
                    const std::function<void(int, int)>& progress, std::string* why) {
  const auto& s = table->config.sweep;
  const int cells = config::cell_count(table->axes);
  std::vector<config::RunConfig> cell_configs(static_cast<std::size_t>(cells));
  for (int c = 0; c < cells; ++c) {
    if (!config::cell_config(table->config, table->axes, c, &cell_configs[static_cast<std::size_t>(c)], why)) {
      return false;
    }
  }
  const auto ids = planner_ids(s);
  std::vector<config::GridEpisode> episodes;
  for (const auto& e : config::grid_episodes(table->axes, s.trials, ids, s.seed)) {
    if (!shard || shard->contains(e.index)) episodes.push_back(e);
  }
  auto kick_config = [&](const config::GridEpisode& e) {
    sim::FootKickConfig k = cell_configs[static_cast<std::size_t>(e.cell)].robot.kick;
    k.planner = planners::kKickPlanners[ids[static_cast<std::size_t>(e.planner)]];
    k.seed = e.seed;
    return k;
  };
  auto prefix = [&](const config::GridEpisode& e) {
    std::vector<std::string> row = {std::to_string(e.index), std::to_string(e.cell)};
    const auto at = config::cell_at(table->axes, e.cell);
    for (std::size_t k = 0; k < table->axes.size(); ++k) {
      if (own_column(table->axes[k].key)) row.push_back(value_label(table->axes[k], static_cast<std::size_t>(at[k])));
    }
    row.push_back(std::to_string(e.trial));
    return row;
  };
  auto angle_deg = [&](const config::GridEpisode& e) {
    return config::run_schema().find("angle")->get(cell_configs[static_cast<std::size_t>(e.cell)]).get<double>();
  };
  table->rows.clear();
  if (robot(*table)) {
    std::vector<sim::RobotKickConfig> configs;
    for (const auto& e : episodes) {
      sim::RobotKickConfig r = cell_configs[static_cast<std::size_t>(e.cell)].robot;
      r.kick = kick_config(e);
      configs.push_back(std::move(r));
    }
    const auto results = sim::run_robot_kicks(configs, jobs, progress);
    for (std::size_t i = 0; i < episodes.size(); ++i) {
      if (results[i].shot.outcome == sim::Outcome::error) {
        return fail(why, "episode " + std::to_string(episodes[i].index) + ": " + results[i].shot.error);
      }
      auto row = prefix(episodes[i]);
      const auto fields = config::split(robot_episode_csv_row(angle_deg(episodes[i]), results[i]), ',');
      row.insert(row.end(), fields.begin(), fields.end());
      table->rows.push_back(std::move(row));
    }
  } else {
    std::vector<sim::FootKickConfig> configs;
    for (const auto& e : episodes) configs.push_back(kick_config(e));
    const auto results = sim::run_foot_kicks(configs, jobs, progress);
    for (std::size_t i = 0; i < episodes.size(); ++i) {
      if (results[i].outcome == sim::Outcome::error) {
        return fail(why, "episode " + std::to_string(episodes[i].index) + ": " + results[i].error);
      }
      auto row = prefix(episodes[i]);
      const auto fields = config::split(episode_csv_row(angle_deg(episodes[i]), results[i]), ',');
      row.insert(row.end(), fields.begin(), fields.end());
      table->rows.push_back(std::move(row));
    }
  }
  return true;
}

bool write_grid_sweep(const std::string& dir, const GridTable& table,
                      const std::optional<sim::Shard>& shard, const SweepRun& run, std::string* why) {
  OutputFolder folder;
  if (!folder.create(dir, why)) return false;
  const std::filesystem::path d(dir);
  Json run_json = sweep_files::run_record(run);
  run_json["config"] = config::run_schema().to_tree(table.config);
  const Figures f(table);
  AtomicFiles files;
  bool ok = files.stage((d / "trials.csv").string(), trials_csv(table), why) &&
            files.stage((d / "summary.json").string(), summary_json(table, shard).dump(2) + "\n", why) &&
            files.stage((d / "report.md").string(), report_md(table, shard), why) &&
            files.stage((d / "run.json").string(), run_json.dump(2) + "\n", why);
  for (std::size_t i = 0; ok && i < table.axes.size(); ++i) {
    for (std::size_t j = i + 1; ok && j < table.axes.size(); ++j) {
      const std::string name = file_key(table.axes[i].key) + "-" + file_key(table.axes[j].key);
      ok = files.stage((d / ("success-" + name + ".svg")).string(), heatmap_svg(table, f, i, j, false), why) &&
           files.stage((d / ("impact-" + name + ".svg")).string(), heatmap_svg(table, f, i, j, true), why);
    }
    ok = ok && files.stage((d / ("success-" + file_key(table.axes[i].key) + ".svg")).string(),
                           line_svg(table, f, i), why);
  }
  ok = ok && files.commit(why);
  if (ok) folder.keep();
  return ok;
}

bool is_grid_sweep(const std::string& dir) {
  std::string text;
  if (!read_text(std::filesystem::path(dir) / "summary.json", &text, nullptr)) return false;
  try {
    const Json j = Json::parse(text);
    return j.contains("cells") && j.contains("keys");
  } catch (const nlohmann::json::exception&) {
    return false;
  }
}

bool merge_grid_sweeps(const std::vector<std::string>& dirs, GridTable* table, SweepRun* run,
                       std::string* why) {
  sweep_files::ShardFormat format;
  format.check = [](const Json& summary, std::string* reason) {
    if (summary.contains("config") && summary.contains("cells")) return true;
    *reason = "not a grid sweep's summary";
    return false;
  };
  std::vector<std::string> header;
  format.header = [table, &header](const Json& tree, std::vector<std::string>* expected,
                                   std::string* reason) {
    table->config = config::RunConfig{};
    if (!config::load(tree, {}, &table->config, reason) ||
        !config::parse_grid(table->config.sweep.grid, &table->axes, reason)) {
      return false;
    }
    header = *expected = grid_columns(*table);
    return true;
  };
  sweep_files::Shards shards;
  if (!sweep_files::read_shards(dirs, format, &shards, run, why)) return false;
  const auto& rows = shards.rows;
  const auto& s = table->config.sweep;
  const auto episodes = config::grid_episodes(table->axes, s.trials, planner_ids(s), s.seed);
  if (rows.size() != episodes.size()) {
    return fail(why, std::to_string(rows.size()) + " episodes in the shards, the sweep has " +
                         std::to_string(episodes.size()));
  }
  std::map<std::string, std::size_t> column;
  for (std::size_t i = 0; i < header.size(); ++i) column[header[i]] = i;
  table->rows.clear();
  for (const auto& e : episodes) {
    const auto found = rows.find(e.index);
    if (found == rows.end()) return fail(why, "episode " + std::to_string(e.index) + " is missing");
    const auto& row = found->second;
    if (row[column.at("cell")] != std::to_string(e.cell) ||
        row[column.at("trial")] != std::to_string(e.trial) ||
        row[column.at("planner")] != s.planners[static_cast<std::size_t>(e.planner)] ||
        row[column.at("seed")] != std::to_string(e.seed)) {
      return fail(why, "episode " + std::to_string(e.index) +
                           ": cell, trial, planner or seed differ from the sweep's");
    }
    table->rows.push_back(row);
  }
  return true;
}

}  // namespace stoft::reports
