#include "sweep_command.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <optional>
#include <thread>

#include <CLI/CLI.hpp>

#include "command_support.h"
#include "stoft/reports/number_text.h"
#include "stoft/reports/grid_sweep.h"
#include "stoft/config/grid.h"
#include "stoft/reports/problem_io.h"
#include "sim_command.h"
#include "stoft/reports/sweep_report.h"

namespace stoft::cli {

// The libraries this command calls (stoft/reports/...).
using namespace stoft::reports;
namespace {

constexpr int kExitBadInput = 2;
// The most episodes one sweep may run (angles x trials x planners, before sharding): 50 times
// the paper's study, about half an hour of the foot-kick lab or several hours of the whole robot
// on two cores. A larger study is several sweeps with their own --seed.
constexpr int kMaxEpisodes = 20'000;
constexpr int kMaxTrials = 1'000;

// "A:B:S" (A to B inclusive in steps of S), a comma list, or one angle; degrees in [-90, 90].
bool parse_angles(const std::string& text, std::vector<double>* angles, std::string* why) {
  angles->clear();
  const auto range = config::split(text, ':');
  if (range.size() == 3) {
    double a = 0, b = 0, step = 0;
    if (!parse_finite(range[0], &a) || !parse_finite(range[1], &b) || !parse_finite(range[2], &step)) {
      *why = "expected START:STOP:STEP in degrees, got '" + text + "'";
      return false;
    }
    if (!(step > 0.0) || b < a) {
      *why = "STEP must be > 0 and STOP >= START, got '" + text + "'";
      return false;
    }
    const double count = std::floor((b - a) / step + 1e-9) + 1.0;
    if (count > 10000) {
      *why = "more than 10000 angles in '" + text + "'";
      return false;
    }
    for (int k = 0; k < static_cast<int>(count); ++k) {
      // Rounded to 1e-9 deg so that 0:1:0.1 gives 0.3, not 0.30000000000000004.
      angles->push_back(std::round((a + k * step) * 1e9) / 1e9);
    }
  } else if (range.size() == 1) {
    for (const auto& part : config::split(text, ',')) {
      double a = 0;
      if (!parse_finite(part, &a)) {
        *why = "expected START:STOP:STEP or a comma list of degrees, got '" + text + "'";
        return false;
      }
      angles->push_back(a);
    }
  } else {
    *why = "expected START:STOP:STEP or a comma list of degrees, got '" + text + "'";
    return false;
  }
  for (std::size_t i = 0; i < angles->size(); ++i) {
    if (std::abs((*angles)[i]) > 90.0) {
      *why = "every angle must be within [-90, 90] degrees, got " + format_number((*angles)[i]);
      return false;
    }
    for (std::size_t j = 0; j < i; ++j) {
      if ((*angles)[i] == (*angles)[j]) {
        *why = "angle " + format_number((*angles)[i]) + " listed twice";
        return false;
      }
    }
  }
  return true;
}

bool parse_int(const std::string& text, long long lo, long long hi, int* value) {
  std::uint64_t x = 0;
  if (!parse_seed(text, &x) || x < static_cast<std::uint64_t>(lo) || x > static_cast<std::uint64_t>(hi)) {
    return false;
  }
  *value = static_cast<int>(x);
  return true;
}

class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled), start_(std::chrono::steady_clock::now()) {}
  void update(int done, int total) const {
    if (!enabled_) return;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const int width = 30;
    const int filled = total > 0 ? done * width / total : width;
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(width, '.');
    const double eta = done > 0 ? elapsed * (total - done) / done : 0.0;
    std::fprintf(stderr, "\rsweep [%s] %d/%d episodes, %.0f s, ~%.0f s left ", bar.c_str(), done,
                 total, elapsed, eta);
    if (done == total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  bool enabled_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

SweepCommand::SweepCommand(CLI::App& app) {
  command_ = app.add_subcommand(
      "sweep",
      "The accuracy study: every (angle, trial, planner) episode of a scenario, on a pool of "
      "threads, with noise per episode from a seed derived from (--seed, angle index, trial, "
      "planner); identical results for any --jobs. Writes DIR/trials.csv, summary.json, "
      "report.md, success-rate.svg and run.json.");
  auto* c = command_;
  c->add_option("--angles", angles_,
                "Goal angles in DEGREES: START:STOP:STEP inclusive, or a comma list "
                "(default -90:90:10)");
  c->add_option("--trials", trials_,
                "Trials per angle and planner (default 10, at most 1000; at most 20000 episodes "
                "in all)");
  c->add_option("--distance", distance_, "Ball to goal centre (m; default 3)");
  c->add_option("--planners", planners_, "Comma list of planners: stoft, baseline (default both)");
  c->add_option("--scenario", scenario_,
                "Scenario: foot-kick (default: the floating-foot lab) or kick (the whole robot)");
  c->add_option("--approach", approach_,
                "kick: stand (default: starts at its stance) or walk (walks up to the ball)");
  c->add_option("--estimator", estimator_,
                "kick: truth (default) or kf (IMU + encoders through the Kalman filter)");
  c->add_option("--jobs", jobs_, "Threads (default: the number of cores)");
  c->add_option("--seed", seed_, "Base seed (default 1)");
  c->add_option("--shard", shard_,
                "Run only shard I of N (I in 1..N): episodes i with i mod N = I - 1; join the "
                "shards' directories with `stoft merge`");
  c->add_option("--grid", grid_,
                "KEY=V1,V2,... or KEY=START:STOP:STEP: sweep a configuration key (`stoft config "
                "schema`; the goal angle is `angle`, in degrees), repeatable: the cells are the "
                "Cartesian product, each run for --trials trials per planner with seeds from the "
                "cell and the trial. Writes the grid files (trials.csv with a column per key, "
                "summary.json per cell, report.md with tables, heatmaps and line plots) unless "
                "only the angle is swept")
      ->type_name("KEY=VALUES")
      ->allow_extra_args(false);
  add_config_flags(c, &config_);
  c->add_option("--out", out_, "Output directory")->required();
  c->add_option("--perception", perception_,
                "truth (default: the planner is given the nominal ball and goal) or camera (the "
                "kick is planned from the head camera's rendered frame: detected ball and goal)");
}

bool SweepCommand::parsed() const { return command_->parsed(); }

namespace {

// The key of a "KEY=..." grid text ("" when malformed; parse_axis says why later).
std::string grid_key(const std::string& text) {
  const auto eq = text.find('=');
  return eq == std::string::npos ? std::string() : text.substr(0, eq);
}

// The keys summary.json's "config" of an angle-only sweep records already (sweep_config_json
// and the robot's additions); others that differ from the defaults go under "settings".
bool recorded_by_angle_sweep(const std::string& key) {
  static const std::vector<std::string> recorded = {
      "scenario.name", "angle", "scenario.distance", "scenario.arrival_speed",
      "scenario.baseline_kick_speed", "scenario.timestep", "contact.stiffness", "solver.backend",
      "ball.radius", "ball.mass", "ball.restitution", "ball.rolling_deceleration",
      "ball.skid_friction", "robot.approach", "robot.estimator", "robot.placement_spread",
      "robot.rho"};
  return key.rfind("sweep.", 0) == 0 || key.rfind("noise.", 0) == 0 ||
         std::find(recorded.begin(), recorded.end(), key) != recorded.end();
}

}  // namespace

bool SweepCommand::given(const char* flag) const { return command_->count(flag) > 0; }

int SweepCommand::apply_scenario_flags(bool configured, config::RunConfig* rc) const {
  if (given("--scenario") || !configured) {
    const auto& scenarios = scenario_names();
    if (std::find(scenarios.begin(), scenarios.end(), scenario_) == scenarios.end()) {
      std::string list;
      for (const auto& s : scenarios) list += (list.empty() ? "" : ", ") + s;
      return refuse_field("--scenario", "unknown scenario '" + scenario_ + "' (valid: " + list + ")");
    }
    rc->scenario = scenario_;
  }
  if (given("--perception") || !configured) {
    const auto perception = sim::perception_from_string(perception_);
    if (!perception) return refuse_field("--perception", "expected truth or camera, got '" + perception_ + "'");
    rc->robot.kick.perception.mode = *perception;
  }
  if (rc->scenario != "kick") {
    for (const char* flag : {"--approach", "--estimator"}) {
      if (given(flag)) return refuse_field(flag, "only for --scenario kick");
    }
    return 0;
  }
  if (given("--approach") || !configured) {
    const auto approach = sim::kick_approach_from_string(approach_);
    if (!approach) return refuse_field("--approach", "expected stand or walk, got '" + approach_ + "'");
    rc->robot.approach = *approach;
  }
  if (given("--estimator") || !configured) {
    const auto estimator = control::estimator_from_string(estimator_);
    if (!estimator) return refuse_field("--estimator", "expected truth or kf, got '" + estimator_ + "'");
    rc->robot.estimator = *estimator;
  }
  return 0;
}

int SweepCommand::apply_axis_flags(bool configured, config::RunConfig* rc) const {
  std::string why;
  if (given("--angles") || !configured) {
    std::vector<double> angles;
    if (!parse_angles(angles_, &angles, &why)) return refuse_field("--angles", why);
    std::string text = "angle=";
    for (std::size_t i = 0; i < angles.size(); ++i) text += (i ? "," : "") + config::value_text(config::Json(angles[i]));
    for (auto& g : rc->sweep.grid) {
      if (grid_key(g) == "angle") g = text;
    }
    if (std::none_of(rc->sweep.grid.begin(), rc->sweep.grid.end(),
                     [](const std::string& g) { return grid_key(g) == "angle"; })) {
      rc->sweep.grid.insert(rc->sweep.grid.begin(), text);
    }
  }
  // --grid flags replace the configuration's axes of the same keys and add the others.
  for (const auto& g : grid_) {
    const std::string key = grid_key(g);
    if (key == "angle" && given("--angles")) return refuse_field("--grid", "angle: give --angles or --grid angle=..., not both");
    auto same = std::find_if(rc->sweep.grid.begin(), rc->sweep.grid.end(),
                             [&key](const std::string& e) { return grid_key(e) == key; });
    for (const auto* h = grid_.data(); h != &g; ++h) {
      if (grid_key(*h) == key) return refuse_field("--grid " + key, "swept twice");
    }
    if (same != rc->sweep.grid.end()) {
      *same = g;
    } else {
      rc->sweep.grid.push_back(g);
    }
  }
  return 0;
}

int SweepCommand::apply_study_flags(bool configured, config::RunConfig* rc) const {
  if (given("--trials") || !configured) {
    if (!parse_int(trials_, 1, kMaxTrials, &rc->sweep.trials)) {
      return refuse_field("--trials", "expected an integer in [1, " + std::to_string(kMaxTrials) +
                                    "], got '" + trials_ + "'");
    }
  }
  if (given("--distance") || !configured) {
    if (!parse_finite(distance_, &rc->robot.kick.distance) || rc->robot.kick.distance <= 0.0 ||
        rc->robot.kick.distance > 50.0) {
      return refuse_field("--distance", "expected a number of metres in (0, 50], got '" + distance_ + "'");
    }
  }
  if (given("--planners") || !configured) {
    rc->sweep.planners.clear();
    for (const auto& name : config::split(planners_, ',')) {
      if (!planners::kick_planner_from_string(name)) {
        return refuse_field("--planners", "unknown planner '" + name + "' (known: stoft, baseline)");
      }
      if (std::find(rc->sweep.planners.begin(), rc->sweep.planners.end(), name) != rc->sweep.planners.end()) {
        return refuse_field("--planners", "planner '" + name + "' listed twice");
      }
      rc->sweep.planners.push_back(name);
    }
  }
  if ((given("--seed") || !configured) && !parse_seed(seed_, &rc->sweep.seed)) {
    return refuse_field("--seed", "expected a non-negative integer, got '" + seed_ + "'");
  }
  return 0;
}

int SweepCommand::parse_execution(int* jobs, std::optional<sim::Shard>* shard) const {
  *jobs = static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  if (!jobs_.empty() && !parse_int(jobs_, 1, 256, jobs)) {
    return refuse_field("--jobs", "expected an integer in [1, 256], got '" + jobs_ + "'");
  }
  if (given("--shard")) {
    const auto parts = config::split(shard_, '/');
    sim::Shard s;
    std::string why;
    if (parts.size() != 2 || !parse_int(parts[0], 1, kMaxEpisodes, &s.index) ||
        !parse_int(parts[1], 1, kMaxEpisodes, &s.count) || !s.validate(&why)) {
      return refuse_field("--shard", "expected I/N with 1 <= I <= N, got '" + shard_ + "'");
    }
    *shard = s;
  }
  return 0;
}

std::string SweepCommand::command_line(bool configured, bool robot, int jobs, bool sharded) const {
  // The angle-only defaults keep today's spelling of every flag.
  std::string command;
  if (!configured) {
    command = "stoft sweep --angles " + angles_ + " --trials " + trials_ + " --distance " +
              distance_ + " --planners " + planners_ + " --scenario " + scenario_ + " --jobs " +
              std::to_string(jobs) + " --seed " + seed_;
    if (robot) command += " --approach " + approach_ + " --estimator " + estimator_;
    if (given("--perception")) command += " --perception " + perception_;
  } else {
    command = "stoft sweep";
    if (given("--config")) command += " --config " + config_.file;
    for (const auto& set : config_.sets) command += " --set " + set;
    for (const auto& g : grid_) command += " --grid " + g;
    for (const auto& [flag, value] :
         {std::pair{"--angles", &angles_}, std::pair{"--trials", &trials_},
          std::pair{"--distance", &distance_}, std::pair{"--planners", &planners_},
          std::pair{"--scenario", &scenario_}, std::pair{"--seed", &seed_},
          std::pair{"--approach", &approach_}, std::pair{"--estimator", &estimator_},
          std::pair{"--perception", &perception_}}) {
      if (given(flag)) command += std::string(" ") + flag + " " + *value;
    }
    command += " --jobs " + std::to_string(jobs);
  }
  if (sharded) command += " --shard " + shard_;
  return command + " --out " + out_;
}

namespace {

// The episode count a sweep's axes, trials and planners make: 0 when within kMaxEpisodes,
// otherwise the refusal's exit code (printed).
int check_size(const config::RunConfig& rc, const std::vector<config::GridAxis>& axes) {
  const bool angle_only = axes.size() == 1 && axes.front().key == "angle";
  const double cells = config::cell_count(axes);
  const double episodes_total =
      cells * rc.sweep.trials * static_cast<double>(rc.sweep.planners.size());
  if (episodes_total <= kMaxEpisodes && cells != 0) return 0;
  return refuse_field("--trials", (angle_only ? std::to_string(axes.front().values.size()) + " angles x "
                                        : format_number(cells) + " grid cells x ") +
                                std::to_string(rc.sweep.trials) + " trials x " +
                                std::to_string(rc.sweep.planners.size()) + " planners is " +
                                format_number(episodes_total) + " episodes, more than the " +
                                std::to_string(kMaxEpisodes) +
                                " a sweep may run (run several sweeps with their own --seed)");
}

// Settings from --config/--set that an angle-only sweep's record does not hold (the keys a
// sweep sets itself, such as sim's scenario.seed, are not settings of the sweep).
nlohmann::ordered_json unrecorded_settings(const config::RunConfig& rc) {
  const auto now = config::run_schema().to_values(rc);
  const auto defaults = config::run_schema().to_values(config::RunConfig{});
  nlohmann::ordered_json settings = nlohmann::ordered_json::object();
  for (std::size_t i = 0; i < now.size(); ++i) {
    if (!recorded_by_angle_sweep(now[i].first) && config::sweepable(now[i].first) &&
        now[i].second != defaults[i].second) {
      settings[now[i].first] = now[i].second;
    }
  }
  return settings;
}

// The angle-only study (today's files): the episodes of the angle axis (this shard's), run and
// written into `out`. 0, or the refusal's exit code (printed); *ran the episodes run.
int run_angle_sweep(const config::RunConfig& rc, const config::GridAxis& angles,
                    const std::optional<sim::Shard>& shard, int jobs,
                    const std::function<void(int, int)>& progress,
                    const std::chrono::steady_clock::time_point& start, const std::string& out,
                    SweepRun* run, std::size_t* ran) {
  sim::SweepSpec spec;
  for (const auto& v : angles.values) spec.angles_deg.push_back(v.get<double>());
  spec.trials = rc.sweep.trials;
  spec.seed = rc.sweep.seed;
  spec.planners.clear();
  for (const auto& name : rc.sweep.planners) spec.planners.push_back(*planners::kick_planner_from_string(name));
  spec.base = rc.robot.kick;
  spec.base.angle = 0.0;
  std::string why;
  if (!spec.validate(&why)) return refuse_field("sweep", why);
  std::vector<sim::SweepEpisode> episodes;
  for (const auto& e : sim::sweep_episodes(spec)) {
    if (!shard || shard->contains(e.index)) episodes.push_back(e);
  }
  SweepTable table;
  if (!run_sweep_table(spec, rc.scenario, rc.robot, episodes, jobs, progress, &table, &why)) {
    return refuse_field("sweep", why);
  }
  if (const auto settings = unrecorded_settings(rc); !settings.empty()) {
    table.config["settings"] = settings;
  }
  run->wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!write_sweep(out, table, shard, *run, &why)) return refuse_field("--out", why);
  *ran = episodes.size();
  return 0;
}

}  // namespace

int SweepCommand::run() const {
  const bool configured = config_.given() || !grid_.empty();
  config::RunConfig rc;
  std::string why;
  if (config_.given() && !load_config(config_, &rc, &why)) {
    std::cerr << "stoft: " << why << '\n';
    return kExitBadInput;
  }
  if (const int code = apply_scenario_flags(configured, &rc)) return code;
  if (const int code = apply_axis_flags(configured, &rc)) return code;
  if (const int code = apply_study_flags(configured, &rc)) return code;
  int jobs = 1;
  std::optional<sim::Shard> shard;
  if (const int code = parse_execution(&jobs, &shard)) return code;
  if (!config::run_schema().validate(rc, &why)) {
    std::cerr << "stoft: " << why << '\n';
    return kExitBadInput;
  }
  std::vector<config::GridAxis> axes;
  if (!config::parse_grid(rc.sweep.grid, &axes, &why)) {
    std::cerr << "stoft: " << why << '\n';
    return kExitBadInput;
  }
  if (const int code = check_size(rc, axes)) return code;
  const bool angle_only = axes.size() == 1 && axes.front().key == "angle";

  const auto start = std::chrono::steady_clock::now();
  const ProgressBar bar(::isatty(STDERR_FILENO) != 0);
  const auto progress = [&bar](int done, int total) { bar.update(done, total); };
  SweepRun run;
  run.commands = {command_line(configured, rc.scenario == "kick", jobs, shard.has_value())};
  run.jobs = jobs;
  run.config = config::run_schema().to_tree(rc);
  std::size_t ran = 0;
  if (angle_only) {
    if (const int code = run_angle_sweep(rc, axes.front(), shard, jobs, progress, start, out_, &run, &ran)) {
      return code;
    }
  } else {
    GridTable table{rc, axes, {}};
    if (!run_grid_sweep(&table, shard, jobs, progress, &why)) return refuse_field("sweep", why);
    run.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!write_grid_sweep(out_, table, shard, run, &why)) return refuse_field("--out", why);
    ran = table.rows.size();
  }
  std::cout << "sweep: " << ran << " episodes in " << std::lround(run.wall_time_s) << " s; report "
            << out_ << "/report.md\n";
  return 0;
}

MergeCommand::MergeCommand(CLI::App& app) {
  command_ = app.add_subcommand(
      "merge",
      "Merge the output directories of `stoft sweep --shard I/N` (all N shards of one sweep) "
      "into one directory, identical to the unsharded sweep's (run.json and the report's Run "
      "section excepted: they list the shards' commands and summed time)");
  command_->add_option("dirs", dirs_, "Shard directories")->required();
  command_->add_option("--out", out_, "Output directory")->required();
}

bool MergeCommand::parsed() const { return command_->parsed(); }

int MergeCommand::run() const {
  SweepTable table;
  SweepRun run;
  std::string why;
  if (!dirs_.empty() && is_grid_sweep(dirs_.front())) {
    GridTable grid;
    if (!merge_grid_sweeps(dirs_, &grid, &run, &why)) return refuse_field("merge", why);
    if (!write_grid_sweep(out_, grid, std::nullopt, run, &why)) return refuse_field("--out", why);
    std::cout << "merge: " << grid.rows.size() << " episodes from " << dirs_.size()
              << " directories; report " << out_ << "/report.md\n";
    return 0;
  }
  if (!merge_sweeps(dirs_, &table, &run, &why)) return refuse_field("merge", why);
  if (!write_sweep(out_, table, std::nullopt, run, &why)) return refuse_field("--out", why);
  std::cout << "merge: " << table.rows.size() << " episodes from " << dirs_.size()
            << " directories; report " << out_ << "/report.md\n";
  return 0;
}

}  // namespace stoft::cli
