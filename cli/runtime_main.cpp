// `stoft-runtime`: the deployable runtime (runtime/runtime.h) on the robot's CAN buses or, with
// --transport udp, against the emulated robot of `stoft sim --scenario hil`.
//
// Exit codes: 0 the run ended (at --duration, on `stop`, or on SIGINT/SIGTERM; a damping fault
// is in the JSON); 1 it could not start (transport, a motor silent, a joint outside its limits;
// one line on stderr); 2 bad input (flags, config, script: one line naming the field).

#include <signal.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "stoft/runtime/fuzz.h"
#include "stoft/runtime/runtime.h"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

nlohmann::ordered_json timing(const stoft::runtime::TimingSummary& s) {
  return {{"p50", s.p50}, {"p99", s.p99}, {"p99.9", s.p999}, {"max", s.max}, {"count", s.count}};
}

bool parse_number(const std::string& text, double* out) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

int bad(const std::string& message) {
  std::cerr << "stoft-runtime: " << message << '\n';
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace stoft::runtime;
  CLI::App app{
      "The deployable runtime: the biped controller at the configured rate driving the motors "
      "(MIT protocol) over SocketCAN, or over CAN-in-UDP on the loopback against `stoft sim "
      "--scenario hil`. Prints one JSON object at exit (loop timing, frames, faults). Exit 0 the "
      "run ended, 1 it could not start, 2 bad input."};
  std::string config_path, transport = "udp", log_path, duration_text, script_path, fuzz_text, seed_text = "1";
  bool no_realtime = false, no_operator = false, inline_mpc = false;
  app.add_option("--config", config_path, "The robot's YAML (runtime/config/pearl.yaml)")->required();
  app.add_option("--transport", transport, "socketcan (the robot) or udp (the emulator; default)");
  app.add_option("--log", log_path, "Write one CSV row per tick (and the loop statistics) to FILE");
  app.add_option("--duration", duration_text, "Seconds from start-up to the end of the run (default: until stopped)");
  app.add_option("--script", script_path, "Operator commands at times after the stand-up, one per line");
  app.add_flag("--no-realtime", no_realtime, "Skip mlockall and SCHED_FIFO");
  app.add_flag("--no-operator", no_operator, "Do not listen for UDP JSON commands");
  app.add_flag("--inline-mpc", inline_mpc,
               "Solve the MPC inside the tick instead of on its own thread (for comparison)");
  app.add_option("--fuzz-frames", fuzz_text,
                 "Instead of running: decode N random and mutated frames and print the counts");
  app.add_option("--seed", seed_text, "Seed of --fuzz-frames (default 1)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    return bad(std::string(e.what()) + " (see --help)");
  }

  std::string why;
  const auto config = load_config(config_path, &why);
  if (!config) return bad(why);

  if (!fuzz_text.empty()) {
    double n = 0.0, seed = 0.0;
    if (!parse_number(fuzz_text, &n) || n < 1 || n > 1e9 || n != std::floor(n)) {
      return bad("--fuzz-frames: expected a count in [1, 1e9], got '" + fuzz_text + "'");
    }
    if (!parse_number(seed_text, &seed) || seed < 0 || seed != std::floor(seed)) {
      return bad("--seed: expected a non-negative integer, got '" + seed_text + "'");
    }
    const FuzzCounts c = fuzz_decoders(*config, static_cast<long>(n), static_cast<std::uint64_t>(seed));
    nlohmann::ordered_json j = {{"frames", c.frames},       {"decoded_in_range", c.decoded},
                                {"rejected", c.rejected},   {"special", c.special},
                                {"datagrams", c.datagrams}, {"datagrams_refused", c.datagrams_refused},
                                {"violations", c.violations}};
    std::cout << j.dump(2) << '\n';
    return c.violations == 0 ? 0 : 1;
  }

  RuntimeOptions options;
  options.transport = transport;
  options.realtime = !no_realtime;
  options.operator_port = !no_operator;
  options.mpc_thread = !inline_mpc;
  options.keep_log = !log_path.empty();
  if (!duration_text.empty() && (!parse_number(duration_text, &options.duration) || options.duration <= 0.0)) {
    return bad("--duration: expected seconds > 0, got '" + duration_text + "'");
  }
  if (!script_path.empty()) {
    auto script = load_script(script_path, &why);
    if (!script) return bad(why);
    options.script = std::move(*script);
  }
  if (!options.validate(&why)) return bad(why);
  std::ofstream log;
  if (!log_path.empty()) {
    log.open(log_path);
    if (!log) return bad("--log: cannot write '" + log_path + "'");
  }
  auto runtime = Runtime::create(*config, options, &why);
  if (!runtime) return bad(why);

  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);

  if (!runtime->start(&why)) {
    for (const std::string& w : runtime->report().warnings) std::cerr << "stoft-runtime: warning: " << w << '\n';
    std::cerr << "stoft-runtime: " << why << '\n';
    return 1;
  }
  for (const std::string& w : runtime->report().warnings) std::cerr << "stoft-runtime: warning: " << w << '\n';
  runtime->run(&g_stop);
  const RuntimeReport r = runtime->report();
  const double overrun_fraction = r.ticks > 0 ? static_cast<double>(r.overruns) / static_cast<double>(r.ticks) : 0.0;
  nlohmann::ordered_json j = {
      {"transport", transport},
      {"duration", r.duration},
      {"ticks", r.ticks},
      {"rate_hz", config->rate_hz},
      {"mode_at_end", to_string(r.mode)},
      {"fault", to_string(r.fault)},
      {"fault_joint", r.fault_joint},
      {"fault_time", r.fault == Fault::none ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(r.fault_time)},
      {"damping_time", r.mode == Mode::damping || r.mode == Mode::stopped ? nlohmann::ordered_json(r.fault_time)
                                                                          : nlohmann::ordered_json(nullptr)},
      {"stand_up_done", r.stand_up_done},
      {"period_us", timing(r.period_us)},
      {"compute_us", timing(r.compute_us)},
      {"overruns", r.overruns},
      {"overrun_fraction", overrun_fraction},
      {"missed_deadlines", r.missed_deadlines},
      {"commands_sent", r.commands_sent},
      {"commands_clamped", r.commands_clamped},
      {"commands_repeated", r.commands_repeated},
      {"send_failures", r.send_failures},
      {"replies", {{"ok", r.replies.ok},
                   {"wrong_length", r.replies.wrong_length},
                   {"unknown_id", r.replies.unknown_id},
                   {"out_of_range", r.replies.out_of_range},
                   {"other", r.replies.other}}},
      {"error_frames", r.error_frames},
      {"bus_off", r.bus_off},
      {"malformed_datagrams", r.malformed_datagrams},
      {"imu_samples", r.imu_samples},
      {"imu_refused", r.imu_refused},
      {"operator_commands", r.operator_commands},
      {"operator_refused", r.operator_refused},
      {"script_commands", r.script_commands},
      {"mean_vx_estimate", r.mean_vx_estimate},
      {"kick", {{"phase", r.kick_phase}, {"reason", r.kick_reason}, {"plans", r.kick_plans}}},
      {"mpc", {{"thread", r.mpc_thread},
               {"requests", r.mpc.requests},
               {"solves", r.mpc.solves},
               {"failed", r.mpc.failed},
               {"solve_us", timing(r.mpc.solve_us)},
               {"age_us", timing(r.mpc_age_us)}}},
      {"warnings", r.warnings}};
  if (log.is_open()) {
    log << "# " << j.dump() << '\n';
    runtime->write_log(log);
  }
  std::cout << j.dump(2) << '\n';
  return 0;
}
