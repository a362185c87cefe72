#include "lab_kick_logs_command.h"

#include <CLI/CLI.hpp>
#include <cmath>
#include <iostream>
#include <map>
#include <numbers>
#include <nlohmann/json.hpp>
#include <thread>

#include "stoft/reports/command_config.h"
#include "stoft/reports/config_record.h"
#include "stoft/reports/number_text.h"
#include "command_support.h"
#include "stoft/planners/kick_log.h"
#include "stoft/sim/kick_log_recorder.h"

namespace stoft::cli {

// The libraries this command calls (stoft/reports/...).
using namespace stoft::reports;
namespace {

constexpr int kExitNoSet = 1;
constexpr int kExitBadInput = 2;

double degrees(double rad) { return rad * 180.0 / std::numbers::pi; }

}  // namespace

LabKickLogsCommand::LabKickLogsCommand(CLI::App& dataset) {
  command_ = dataset.add_subcommand(
      "lab-kick-logs",
      "Kick logs recorded in the MuJoCo floating-foot kick lab with known ball parameters "
      "(restitution 0.65, rolling deceleration 0.25 m/s^2, no physics noise): the generator of "
      "datasets/kick-logs-lab.csv. Writes the CSV, prints a JSON summary.");
  auto add = [this](Flag& flag, const char* name, const char* type, const char* help) {
    add_flag(command_, flag, name, type, help);
  };
  add(count_, "--count", "N", "Number of kicks (default 40)");
  add(seed_, "--seed", "SEED", "Seed of every draw (default 1)");
  add(jobs_, "--jobs", "N", "Threads (default: the number of cores; the file does not depend on it)");
  add(out_, "--out", "FILE", "Output file (kick-log CSV)");
  out_.option->required();
  add_config_flags(command_, &config_, "lab-kick-logs");
}

bool LabKickLogsCommand::parsed() const { return command_->parsed(); }

int LabKickLogsCommand::run() const {
  try {
    reports::LabKickLogsConfig tree;
    std::string why;
    if (!load_config(config_, reports::lab_kick_logs_schema(), &tree, &why)) throw Refusal{why};
    sim::LabKickLogOptions& options = tree.lab_logs;
    if (given(count_.option)) options.count = bounded_integer(count_.option, count_.value, 1, 100'000);
    if (given(seed_.option) && !parse_seed(seed_.value, &options.seed)) {
      throw Refusal{"--seed: expected a non-negative integer, got '" + seed_.value + "'"};
    }
    int jobs = static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
    if (given(jobs_.option)) jobs = bounded_integer(jobs_.option, jobs_.value, 1, 256);

    sim::LabKickLogs set;
    if (!options.validate(&why)) throw Refusal{"dataset lab-kick-logs: " + why};
    if (!sim::lab_kick_logs(options, jobs, &set, &why)) {
      std::cerr << "stoft: dataset lab-kick-logs: " << why << '\n';
      return kExitNoSet;
    }
    // The CSV and its record (FILE.config.json: `--config` with it records the same set).
    const config::Json record = reports::lab_kick_logs_schema().to_tree(tree);
    write_texts(out_.option, {{out_.value, planners::kick_logs_csv(set.logs)},
                              {reports::config_sidecar(out_.value), reports::config_text(record)}});

    const sim::FootKickConfig& base = options.base;
    nlohmann::ordered_json summary;
    summary["generator"] = "stoft dataset lab-kick-logs --count " + std::to_string(options.count) +
                           " --seed " + std::to_string(options.seed);
    summary["out"] = out_.value;
    summary["restitution"] = base.ball.restitution;
    summary["rolling_deceleration"] = base.ball.rolling_deceleration;
    summary["sliding_friction"] = base.contact.ground_sliding_friction;
    summary["ball_position_sigma"] = base.noise.ball_position_sigma;
    summary["sample_period"] = options.recorder.sample_period;
    int samples = 0, skidded = 0;
    std::map<std::string, int> ends;
    nlohmann::ordered_json kicks = nlohmann::ordered_json::array();
    for (const sim::LabKick& k : set.kicks) {
      samples += k.track_samples;
      skidded += k.skidded_samples;
      ++ends[std::string(sim::to_string(k.track_end))];
      nlohmann::ordered_json j;
      j["kick_id"] = k.kick_id;
      j["angle_deg"] = std::round(degrees(k.angle) * 1e3) / 1e3;
      j["distance"] = std::round(k.distance * 1e4) / 1e4;
      j["arrival_speed"] = std::round(k.arrival_speed * 1e4) / 1e4;
      j["foot"] = std::string(planners::to_string(k.foot));
      j["style"] = std::string(planners::to_string(k.style));
      j["attempt"] = k.attempt;
      j["track_samples"] = k.track_samples;
      j["skidded_samples"] = k.skidded_samples;
      j["track_end"] = std::string(sim::to_string(k.track_end));
      kicks.push_back(j);
    }
    summary["track_samples"] = samples;
    summary["skidded_samples_left_out"] = skidded;
    summary["track_ends"] = ends;
    summary["kicks"] = kicks;
    reports::record_config(&summary, record);
    std::cout << summary.dump(2) << '\n';
    return 0;
  } catch (const Refusal& refusal) {
    std::string line = refusal.message;
    for (char& c : line) {
      if (c == '\n' || c == '\r') c = ' ';
    }
    std::cerr << "stoft: " << line << '\n';
    return kExitBadInput;
  }
}

}  // namespace stoft::cli
