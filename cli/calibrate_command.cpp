#include "calibrate_command.h"

#include <CLI/CLI.hpp>
#include <charconv>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command_support.h"
#include "stoft/reports/command_config.h"
#include "stoft/reports/config_record.h"
#include "stoft/reports/problem_io.h"
#include "stoft/planners/calibration.h"
#include "stoft/planners/kick_log.h"

namespace stoft::cli {

// The libraries this command calls (stoft/reports/...).
using namespace stoft::reports;
namespace {

constexpr int kExitUnfitted = 1;
constexpr int kExitBadInput = 2;

double number(CLI::Option* option, const std::string& text, double lo, double hi) {
  double x = 0.0;
  if (!parse_finite(text, &x)) {
    throw Refusal{option->get_name() + ": expected a finite number, got '" + text + "'"};
  }
  if (x < lo || x > hi) {
    std::ostringstream m;
    m << option->get_name() << ": must be in [" << lo << ", " << hi << "], got " << text;
    throw Refusal{m.str()};
  }
  return x;
}

template <typename Integer>
Integer integer(CLI::Option* option, const std::string& text) {
  Integer x{};
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, x);
  if (ec != std::errc() || ptr != end || text.empty()) {
    throw Refusal{option->get_name() + ": expected a non-negative integer, got '" + text + "'"};
  }
  return x;
}

}  // namespace

CalibrateCommand::CalibrateCommand(CLI::App& app) {
  command_ = app.add_subcommand(
      "calibrate",
      "Fit the ball's restitution alpha and rolling deceleration to kick logs with Ceres and "
      "print one JSON object (estimates, standard deviations, residuals); or, with --generate, "
      "write synthetic kick logs from known parameters. Log format: datasets/README.md.");
  auto add = [this](Flag& flag, const char* name, const char* type, const char* help) {
    add_flag(command_, flag, name, type, help);
  };
  add(data_, "--data", "FILE", "Kick-log CSV to fit");
  add(out_, "--out", "FILE", "Also write the fit's JSON to this file (with --data)");
  add(generate_, "--generate", "FILE",
      "Write synthetic kick logs (CSV) to this file instead of fitting");
  add(seed_, "--seed", "SEED", "With --generate: seed of std::mt19937_64 (default 1)");
  add(alpha_, "--alpha", "A", "With --generate: true restitution, in [0, 1] (default 0.65)");
  add(rolling_, "--rolling", "M/S^2", "With --generate: true rolling deceleration (default 0.25)");
  add(noise_, "--noise", "N",
      "With --generate: measurement noise, standard deviation in m/s and m (default 0.02)");
  add(kicks_, "--kicks", "K", "With --generate: number of kicks (default 40, at most 100000)");
  data_.option->excludes(generate_.option);
  add_config_flags(command_, &config_, "calibrate");
}

bool CalibrateCommand::parsed() const { return command_->parsed(); }

int CalibrateCommand::run(std::ostream& out, std::ostream& err) const {
  try {
    reports::CalibrateConfig settings;
    std::string config_why;
    if (config_.given() &&
        !load_config(config_, reports::calibrate_schema(), &settings, &config_why)) {
      throw Refusal{config_why};
    }
    const bool data = given(data_.option) || (!settings.calibrate.data.empty() && !given(generate_.option));
    if (!data && !given(generate_.option)) {
      throw Refusal{"calibrate: give --data FILE (fit) or --generate FILE (synthetic logs)"};
    }
    if (given(generate_.option)) {
      if (given(out_.option)) throw Refusal{"--out: only with --data"};
      planners::SyntheticKickOptions& o = settings.calibrate.synthetic;
      if (given(seed_.option)) o.seed = integer<std::uint64_t>(seed_.option, seed_.value);
      if (given(alpha_.option)) o.restitution = number(alpha_.option, alpha_.value, 0.0, 1.0);
      if (given(rolling_.option)) {
        o.rolling_deceleration = number(rolling_.option, rolling_.value, 0.0, 100.0);
      }
      if (given(noise_.option)) o.noise = number(noise_.option, noise_.value, 0.0, 10.0);
      if (given(kicks_.option)) {
        o.kicks = integer<int>(kicks_.option, kicks_.value);
        // 100000 kicks are about 200 MB while generated (a million took 2.1 GB).
        if (o.kicks < 1 || o.kicks > 100'000) {
          throw Refusal{"--kicks: must be in [1, 100000], got " + kicks_.value};
        }
      }
      std::vector<planners::KickLog> logs;
      std::string why;
      if (!planners::synthetic_kick_logs(o, &logs, &why)) throw Refusal{"--generate: " + why};
      // The logs and their sidecar FILE.config.json (reruns with --config and --generate).
      write_texts(generate_.option,
                  {{generate_.value, planners::kick_logs_csv(logs)},
                   {reports::config_sidecar(generate_.value),
                    reports::config_text(reports::calibrate_schema().to_tree(settings))}});
      return 0;
    }

    for (const Flag* f : {&seed_, &alpha_, &rolling_, &noise_, &kicks_}) {
      if (given(f->option)) throw Refusal{f->option->get_name() + ": only with --generate"};
    }
    const std::string path = given(data_.option) ? data_.value : settings.calibrate.data;
    settings.calibrate.data = path;
    const std::string text = read_text(data_.option, path);
    std::vector<planners::KickLog> logs;
    std::string why;
    if (!planners::parse_kick_logs(text, &logs, &why)) {
      throw Refusal{"--data '" + path + "': " + why};
    }
    if (logs.empty()) throw Refusal{"--data '" + path + "': holds no kicks"};

    const planners::Calibration fit = planners::calibrate_ball(logs);
    if (!fit.ok) {
      err << "stoft: calibrate: " << fit.message << '\n';
      return kExitUnfitted;
    }
    // In the order a reader looks for them, so not the sorted order of nlohmann::json.
    nlohmann::ordered_json report;
    report["alpha"] = fit.restitution;
    report["alpha_std"] = fit.restitution_std;
    report["rolling_deceleration"] = fit.rolling_deceleration;
    report["rolling_std"] = fit.rolling_std;
    report["residual_rms"] = fit.residual_rms;
    report["kicks"] = fit.kicks;
    report["samples"] = fit.samples;
    report["rolling_kicks"] = fit.rolling_kicks;
    report["impact_rms"] = fit.impact_rms;
    report["rolling_rms"] = fit.rolling_rms;
    report["final_cost"] = fit.final_cost;
    report["iterations"] = fit.iterations;
    report["data"] = path;
    report["units"] = "alpha 1; rolling m/s^2; impact_rms m/s; rolling_rms m; stds 1 sigma";
    reports::record_config(&report, reports::calibrate_schema().to_tree(settings));
    const std::string json = report.dump(2) + "\n";
    if (given(out_.option)) write_text(out_.option, out_.value, json);
    out << json;
    return 0;
  } catch (const Refusal& refusal) {
    std::string line = refusal.message;
    for (char& c : line) {
      if (c == '\n' || c == '\r') c = ' ';
    }
    err << "stoft: " << line << '\n';
    return kExitBadInput;
  }
}

}  // namespace stoft::cli
