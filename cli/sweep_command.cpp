#include "sweep_command.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <thread>

#include <CLI/CLI.hpp>

#include "cli_number.h"
#include "problem_io.h"
#include "sim_command.h"
#include "sweep_report.h"

namespace stoft::cli {
namespace {

constexpr int kExitBadInput = 2;
// The most episodes one sweep may run (angles x trials x planners, before sharding): 50 times
// the paper's study, about half an hour of the foot-kick lab or several hours of the whole robot
// on two cores. A larger study is several sweeps with their own --seed.
constexpr int kMaxEpisodes = 20'000;
constexpr int kMaxTrials = 1'000;

int refuse(const std::string& field, const std::string& reason) {
  std::string line = field + ": " + reason;  // one line, whatever the echoed value holds
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  std::cerr << "stoft: " << line << '\n';
  return kExitBadInput;
}

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> out;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t end = text.find(sep, begin);
    out.push_back(text.substr(begin, end == std::string::npos ? std::string::npos : end - begin));
    if (end == std::string::npos) return out;
    begin = end + 1;
  }
}

// "A:B:S" (A to B inclusive in steps of S), a comma list, or one angle; degrees in [-90, 90].
bool parse_angles(const std::string& text, std::vector<double>* angles, std::string* why) {
  angles->clear();
  const auto range = split(text, ':');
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
    for (const auto& part : split(text, ',')) {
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
  c->add_option("--out", out_, "Output directory")->required();
  c->add_option("--perception", perception_,
                "truth (default: the planner is given the nominal ball and goal) or camera (the "
                "kick is planned from the head camera's rendered frame: detected ball and goal)");
}

bool SweepCommand::parsed() const { return command_->parsed(); }

int SweepCommand::run() const {
  const auto& scenarios = scenario_names();
  if (std::find(scenarios.begin(), scenarios.end(), scenario_) == scenarios.end()) {
    std::string list;
    for (const auto& s : scenarios) list += (list.empty() ? "" : ", ") + s;
    return refuse("--scenario", "unknown scenario '" + scenario_ + "' (valid: " + list + ")");
  }
  const bool robot = scenario_ == "kick";
  sim::RobotKickConfig robot_config;
  if (!robot) {
    for (const char* flag : {"--approach", "--estimator"}) {
      if (command_->count(flag) > 0) return refuse(flag, "only for --scenario kick");
    }
  } else {
    const auto approach = sim::kick_approach_from_string(approach_);
    if (!approach) return refuse("--approach", "expected stand or walk, got '" + approach_ + "'");
    robot_config.approach = *approach;
    const auto estimator = control::estimator_from_string(estimator_);
    if (!estimator) return refuse("--estimator", "expected truth or kf, got '" + estimator_ + "'");
    robot_config.estimator = *estimator;
  }
  sim::SweepSpec spec;
  std::string why;
  if (!parse_angles(angles_, &spec.angles_deg, &why)) return refuse("--angles", why);
  if (!parse_int(trials_, 1, kMaxTrials, &spec.trials)) {
    return refuse("--trials", "expected an integer in [1, " + std::to_string(kMaxTrials) +
                                  "], got '" + trials_ + "'");
  }
  if (!parse_finite(distance_, &spec.base.distance) || spec.base.distance <= 0.0 ||
      spec.base.distance > 50.0) {
    return refuse("--distance", "expected a number of metres in (0, 50], got '" + distance_ + "'");
  }
  spec.planners.clear();
  for (const auto& name : split(planners_, ',')) {
    const auto p = planners::kick_planner_from_string(name);
    if (!p) return refuse("--planners", "unknown planner '" + name + "' (known: stoft, baseline)");
    if (std::find(spec.planners.begin(), spec.planners.end(), *p) != spec.planners.end()) {
      return refuse("--planners", "planner '" + name + "' listed twice");
    }
    spec.planners.push_back(*p);
  }
  int jobs = static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  if (!jobs_.empty() && !parse_int(jobs_, 1, 256, &jobs)) {
    return refuse("--jobs", "expected an integer in [1, 256], got '" + jobs_ + "'");
  }
  if (!parse_seed(seed_, &spec.seed)) {
    return refuse("--seed", "expected a non-negative integer, got '" + seed_ + "'");
  }
  std::optional<sim::Shard> shard;
  if (command_->count("--shard") > 0) {
    const auto parts = split(shard_, '/');
    sim::Shard s;
    if (parts.size() != 2 || !parse_int(parts[0], 1, kMaxEpisodes, &s.index) ||
        !parse_int(parts[1], 1, kMaxEpisodes, &s.count) || !s.validate(&why)) {
      return refuse("--shard", "expected I/N with 1 <= I <= N, got '" + shard_ + "'");
    }
    shard = s;
  }
  const double episodes_total =
      static_cast<double>(spec.angles_deg.size()) * spec.trials * static_cast<double>(spec.planners.size());
  if (episodes_total > kMaxEpisodes) {
    return refuse("--trials", std::to_string(spec.angles_deg.size()) + " angles x " +
                                  std::to_string(spec.trials) + " trials x " +
                                  std::to_string(spec.planners.size()) + " planners is " +
                                  format_number(episodes_total) + " episodes, more than the " +
                                  std::to_string(kMaxEpisodes) +
                                  " a sweep may run (run several sweeps with their own --seed)");
  }
  const auto perception = sim::perception_from_string(perception_);
  if (!perception) return refuse("--perception", "expected truth or camera, got '" + perception_ + "'");
  spec.base.perception.mode = *perception;
  if (!spec.validate(&why)) return refuse("sweep", why);

  std::vector<sim::SweepEpisode> episodes;
  for (const auto& e : sim::sweep_episodes(spec)) {
    if (!shard || shard->contains(e.index)) episodes.push_back(e);
  }
  const auto start = std::chrono::steady_clock::now();
  const ProgressBar bar(::isatty(STDERR_FILENO) != 0);
  const auto progress = [&bar](int done, int total) { bar.update(done, total); };
  SweepTable table;
  table.config = sweep_config_json(spec, scenario_);
  if (robot) {
    table.config["approach"] = approach_;
    table.config["estimator"] = estimator_;
    table.config["placement_spread"] = robot_config.placement_spread;
    table.config["rho"] = robot_config.rho;
    robot_config.kick = spec.base;
    const auto results = sim::run_robot_sweep(spec, robot_config, episodes, jobs, progress);
    for (std::size_t i = 0; i < episodes.size(); ++i) {
      if (results[i].shot.outcome == sim::Outcome::error) {
        return refuse("sweep", "episode " + std::to_string(episodes[i].index) + ": " +
                                   results[i].shot.error);
      }
      table.rows.push_back(trial_row(episodes[i], results[i]));
    }
  } else {
    const auto results = sim::run_sweep(spec, episodes, jobs, progress);
    for (std::size_t i = 0; i < episodes.size(); ++i) {
      if (results[i].outcome == sim::Outcome::error) {
        return refuse("sweep", "episode " + std::to_string(episodes[i].index) + ": " + results[i].error);
      }
      table.rows.push_back(trial_row(episodes[i], results[i]));
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  SweepRun run;
  std::string command = "stoft sweep --angles " + angles_ + " --trials " + trials_ +
                        " --distance " + distance_ + " --planners " + planners_ + " --scenario " +
                        scenario_ + " --jobs " + std::to_string(jobs) + " --seed " + seed_ +
                        " --perception " + perception_;
  if (robot) command += " --approach " + approach_ + " --estimator " + estimator_;
  if (shard) command += " --shard " + shard_;
  run.commands = {command + " --out " + out_};
  run.wall_time_s = wall;
  run.jobs = jobs;
  if (!write_sweep(out_, table, shard, run, &why)) return refuse("--out", why);
  std::cout << "sweep: " << episodes.size() << " episodes in " << std::lround(wall) << " s; report "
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
  if (!merge_sweeps(dirs_, &table, &run, &why)) return refuse("merge", why);
  if (!write_sweep(out_, table, std::nullopt, run, &why)) return refuse("--out", why);
  std::cout << "merge: " << table.rows.size() << " episodes from " << dirs_.size()
            << " directories; report " << out_ << "/report.md\n";
  return 0;
}

}  // namespace stoft::cli
