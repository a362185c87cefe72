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

#include "stoft/runtime/config_tree.h"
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

struct Flags {
  std::string config_path, transport = "udp", log_path, duration_text, script_path, fuzz_text, seed_text = "1";
  std::vector<std::string> sets;
  bool no_realtime = false, no_operator = false, inline_mpc = false;
};

void add_flags(CLI::App& app, Flags* f) {
  app.add_option("--config", f->config_path,
                 "The robot's YAML (runtime/config/pearl.yaml), or the JSON a run printed (its "
                 "\"config\" reruns it)")
      ->required();
  app.add_option("--set", f->sets,
                 "KEY=VALUE over the file (repeatable; runtime.safety.watchdog_ms=4, "
                 "runtime.joints.left_knee.kp=200, controller.mpc_every=5; lists of numbers "
                 "MIN,MAX, of names ';'-separated): `stoft config schema --command runtime` lists "
                 "every key")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  app.add_option("--transport", f->transport, "socketcan (the robot) or udp (the emulator; default)");
  app.add_option("--log", f->log_path, "Write one CSV row per tick (and the loop statistics) to FILE");
  app.add_option("--duration", f->duration_text, "Seconds from start-up to the end of the run (default: until stopped)");
  app.add_option("--script", f->script_path, "Operator commands at times after the stand-up, one per line");
  app.add_flag("--no-realtime", f->no_realtime, "Skip mlockall and SCHED_FIFO");
  app.add_flag("--no-operator", f->no_operator, "Do not listen for UDP JSON commands");
  app.add_flag("--inline-mpc", f->inline_mpc,
               "Solve the MPC inside the tick instead of on its own thread (for comparison)");
  app.add_option("--fuzz-frames", f->fuzz_text,
                 "Instead of running: decode N random and mutated frames and print the counts");
  app.add_option("--seed", f->seed_text, "Seed of --fuzz-frames (default 1)");
}

// --fuzz-frames N: the decoders' counts as JSON; exit 1 when a frame decoded out of range.
int run_fuzz(const stoft::runtime::RuntimeConfig& config, const Flags& f) {
  double n = 0.0, seed = 0.0;
  if (!parse_number(f.fuzz_text, &n) || n < 1 || n > 1e9 || n != std::floor(n)) {
    return bad("--fuzz-frames: expected a count in [1, 1e9], got '" + f.fuzz_text + "'");
  }
  if (!parse_number(f.seed_text, &seed) || seed < 0 || seed != std::floor(seed)) {
    return bad("--seed: expected a non-negative integer, got '" + f.seed_text + "'");
  }
  const stoft::runtime::FuzzCounts c =
      stoft::runtime::fuzz_decoders(config, static_cast<long>(n), static_cast<std::uint64_t>(seed));
  nlohmann::ordered_json j = {{"frames", c.frames},       {"decoded_in_range", c.decoded},
                              {"rejected", c.rejected},   {"special", c.special},
                              {"datagrams", c.datagrams}, {"datagrams_refused", c.datagrams_refused},
                              {"violations", c.violations}};
  std::cout << j.dump(2) << '\n';
  return c.violations == 0 ? 0 : 1;
}

// The run's options from the flags; false with *why naming the flag.
bool runtime_options(const Flags& f, stoft::runtime::RuntimeOptions* options, std::string* why) {
  options->transport = f.transport;
  options->realtime = !f.no_realtime;
  options->operator_port = !f.no_operator;
  options->mpc_thread = !f.inline_mpc;
  options->keep_log = !f.log_path.empty();
  if (!f.duration_text.empty() && (!parse_number(f.duration_text, &options->duration) || options->duration <= 0.0)) {
    *why = "--duration: expected seconds > 0, got '" + f.duration_text + "'";
    return false;
  }
  if (!f.script_path.empty()) {
    auto script = stoft::runtime::load_script(f.script_path, why);
    if (!script) return false;
    options->script = std::move(*script);
  }
  return options->validate(why);
}

// The JSON printed at exit: loop timing, frames, faults, the MPC and the kick, and the run's
// effective configuration tree (--config on this JSON reruns it).
nlohmann::ordered_json report_json(const stoft::runtime::RuntimeReport& r, const std::string& transport,
                                   const stoft::runtime::RuntimeConfig& config) {
  using namespace stoft::runtime;
  using json = nlohmann::ordered_json;
  const double overrun_fraction = r.ticks > 0 ? static_cast<double>(r.overruns) / static_cast<double>(r.ticks) : 0.0;
  return {
      {"transport", transport},
      {"duration", r.duration},
      {"ticks", r.ticks},
      {"rate_hz", config.rate_hz},
      {"mode_at_end", to_string(r.mode)},
      {"fault", to_string(r.fault)},
      {"fault_joint", r.fault_joint},
      {"fault_time", r.fault == Fault::none ? json(nullptr) : json(r.fault_time)},
      {"damping_time", r.mode == Mode::damping || r.mode == Mode::stopped ? json(r.fault_time) : json(nullptr)},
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
      {"warnings", r.warnings},
      {"config", stoft::runtime::runtime_tree(config)}};
}

void print_warnings(const stoft::runtime::Runtime& runtime) {
  for (const std::string& w : runtime.report().warnings) std::cerr << "stoft-runtime: warning: " << w << '\n';
}

}  // namespace

int main(int argc, char** argv) {
  using namespace stoft::runtime;
  CLI::App app{
      "The deployable runtime: the biped controller at the configured rate driving the motors "
      "(MIT protocol) over SocketCAN, or over CAN-in-UDP on the loopback against `stoft sim "
      "--scenario hil`. Prints one JSON object at exit (loop timing, frames, faults). Exit 0 the "
      "run ended, 1 it could not start, 2 bad input."};
  Flags flags;
  add_flags(app, &flags);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    return bad(std::string(e.what()) + " (see --help)");
  }

  std::string why;
  const auto config = load_config(flags.config_path, &why, flags.sets);
  if (!config) return bad(why);
  if (!flags.fuzz_text.empty()) return run_fuzz(*config, flags);

  RuntimeOptions options;
  if (!runtime_options(flags, &options, &why)) return bad(why);
  std::ofstream log;
  if (!flags.log_path.empty()) {
    log.open(flags.log_path);
    if (!log) return bad("--log: cannot write '" + flags.log_path + "'");
  }
  auto runtime = Runtime::create(*config, options, &why);
  if (!runtime) return bad(why);

  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);

  if (!runtime->start(&why)) {
    print_warnings(*runtime);
    std::cerr << "stoft-runtime: " << why << '\n';
    return 1;
  }
  print_warnings(*runtime);
  runtime->run(&g_stop);
  const nlohmann::ordered_json j = report_json(runtime->report(), flags.transport, *config);
  if (log.is_open()) {
    log << "# " << j.dump() << '\n';
    runtime->write_log(log);
  }
  std::cout << j.dump(2) << '\n';
  return 0;
}
