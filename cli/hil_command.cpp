#include "hil_command.h"

#include <signal.h>

#include <atomic>
#include <cmath>
#include <iostream>

#include <nlohmann/json.hpp>

#include "stoft/reports/number_text.h"
#include "stoft/model/assets.h"
#include "stoft/runtime/config.h"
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
  const auto robot = runtime::load_config(path, &why);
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
  const sim::HilResult& r = *result;
  nlohmann::ordered_json damping = nlohmann::ordered_json::array();
  for (const sim::HilDamping& d : r.damping) {
    nlohmann::ordered_json j = {{"fault", d.fault}, {"watchdog_expiry", d.expiry},
                                {"latency_ms", d.latency_ms}, {"joints_damped", d.joints_damped},
                                {"already_damped", d.already_damped}};
    if (d.fault.rfind("busoff", 0) == 0) j["dead_bus_latency_ms"] = d.dead_bus_latency_ms;
    damping.push_back(j);
  }
  nlohmann::ordered_json j = {
      {"scenario", "hil"},
      {"transport", "udp"},
      {"started", r.started},
      {"fell", r.fell},
      {"fall_time", r.fall_time},
      {"all_damped_time", r.all_damped_time},
      {"fell_before_damping", r.fell && (r.all_damped_time < 0.0 || r.fall_time < r.all_damped_time)},
      {"run_time", r.run_time},
      {"ended_by_runtime", r.ended_by_runtime},
      {"frames_received", r.frames_received},
      {"commands", r.commands},
      {"special_frames", r.special_frames},
      {"rejected", r.rejected},
      {"commands_out_of_range", r.commands_out_of_range},
      {"replies_sent", r.replies_sent},
      {"imu_sent", r.imu_sent},
      {"faults_injected", {{"total", r.faults_injected()},
                           {"lost", r.lost},
                           {"malformed", r.malformed},
                           {"delayed", r.delayed},
                           {"silent", r.silent_events},
                           {"bus_off", r.bus_off_events}}},
      {"firmware_timeouts", r.firmware_timeouts},
      {"measure", {{"from", config.measure_from}, {"to", config.measure_to}}},
      {"mean_vx", r.mean_vx},
      {"mean_vy", r.mean_vy},
      {"mean_yaw_rate", r.mean_yaw_rate},
      {"distance_x", r.distance_x},
      {"max_lag_ms", r.max_lag_ms},
      {"late_steps", r.late_steps},
      {"damping", damping},
      {"warnings", r.warnings}};
  std::cout << j.dump(2) << '\n';
  return 0;
}

}  // namespace stoft::cli
