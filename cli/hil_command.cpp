#include "hil_command.h"

#include <signal.h>

#include <atomic>
#include <cmath>
#include <iostream>

#include <nlohmann/json.hpp>

#include "stoft/reports/config_record.h"
#include "stoft/reports/number_text.h"
#include "stoft/reports/runtime_report.h"
#include "stoft/model/assets.h"
#include "stoft/runtime/config.h"
#include "stoft/runtime/config_tree.h"
#include "stoft/sim/hil.h"


namespace stoft::cli {

// The libraries this command calls (stoft/reports/...).
using namespace stoft::reports;
namespace {

std::atomic<bool> g_hil_stop{false};
void on_signal(int) { g_hil_stop.store(true); }

int refuse(const std::string& message) {
  std::cerr << "stoft: " << message << '\n';
  return 2;
}

bool number(const std::string& text, double* out) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

}  // namespace

int run_hil_scenario(const HilArgs& a) {
  if (!a.transport.empty() && a.transport != "udp") {
    return refuse("--transport: the emulator speaks udp only (this machine has no CAN), got '" + a.transport + "'");
  }
  const std::string path = a.config.empty() ? model::asset_path("runtime/config/pearl.yaml") : a.config;
  std::string why;
  const auto robot = runtime::load_config(path, &why, a.sets);
  if (!robot) return refuse(why);
  sim::HilConfig config;
  config.robot = *robot;
  if (!a.faults.empty()) {
    const auto faults = sim::parse_faults(a.faults, *robot, &why);
    if (!faults) return refuse(why);
    config.faults = *faults;
  }
  if (!a.duration.empty() && (!number(a.duration, &config.duration) || config.duration <= 0.0 || config.duration > 3600.0)) {
    return refuse("--duration: expected seconds in (0, 3600], got '" + a.duration + "'");
  }
  if (!a.measure.empty()) {
    const auto comma = a.measure.find(',');
    if (comma == std::string::npos || !number(a.measure.substr(0, comma), &config.measure_from) ||
        !number(a.measure.substr(comma + 1), &config.measure_to)) {
      return refuse("--measure: expected FROM,TO seconds after the physics start, got '" + a.measure + "'");
    }
  }
  if (!a.seed.empty() && !parse_seed(a.seed, &config.seed)) {
    return refuse("--seed: expected a non-negative integer, got '" + a.seed + "'");
  }
  if (!config.validate(&why)) return refuse(why);

  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  const auto result = sim::run_hil(config, &g_hil_stop, &why);
  if (!result) {
    std::cerr << "stoft: hil: " << why << '\n';
    return 1;
  }
  nlohmann::ordered_json j = {{"scenario", "hil"}, {"transport", "udp"}};
  const nlohmann::ordered_json hil = hil_result_json(*result, config.measure_from, config.measure_to);
  for (const auto& item : hil.items()) j[item.key()] = item.value();
  // The emulated robot's effective tree (file and --set), as stoft-runtime records its own.
  reports::record_config(&j, runtime::runtime_tree(*robot));
  std::cout << j.dump(2) << '\n';
  return 0;
}

}  // namespace stoft::cli
