#include "runtime_report_command.h"

#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <time.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "stoft/reports/atomic_output.h"
#include "stoft/model/assets.h"
#include "stoft/runtime/config.h"
#include "stoft/sim/hil.h"


extern char** environ;

namespace stoft::cli {

// The libraries this command calls (stoft/reports/...).
using namespace stoft::reports;
namespace {

using json = nlohmann::ordered_json;

constexpr int kExitRunFailed = 1;
constexpr int kExitBadInput = 2;

// One acceptance run: the runtime's flags beyond --config/--transport/--no-operator, and the
// emulator's faults and window. A fuzz run has no emulator.
struct Scenario {
  std::string name, title;
  double runtime_duration = 0.0;
  std::string script;  // relative to the asset root (laid out as the source tree)
  bool inline_mpc = false;
  std::string faults;
  double measure_from = 0.0, measure_to = -1.0;
  long fuzz_frames = 0;
};

std::vector<Scenario> scenarios() {
  std::vector<Scenario> s;
  s.push_back({"stand60-walk30", "Stand 60 s, then walk at 0.5 m/s for 30 s (MPC on its thread)", 92.0,
               "runtime/config/stand60-walk30.txt", false, "", 62.0, 91.0, 0});
  s.push_back({"walk-thread", "Stand 5 s, walk 15 s at 0.5 m/s, MPC on its own thread", 20.0,
               "runtime/config/stand5-walk15.txt", false, "", 7.0, 19.0, 0});
  s.push_back({"walk-inline", "The same with the MPC solved inside the tick (reference)", 20.0,
               "runtime/config/stand5-walk15.txt", true, "", 7.0, 19.0, 0});
  s.push_back({"loss-1", "Standing with 1 % frame loss each way", 20.0, "", false, "loss=0.01", 0.0, -1.0, 0});
  s.push_back({"loss-5", "Standing with 5 % frame loss each way", 20.0, "", false, "loss=0.05", 0.0, -1.0, 0});
  s.push_back({"mix", "Standing with 5 % loss, 1 % malformed replies, 1 ms delay + 1 ms jitter", 20.0, "",
               false, "loss=0.05,malformed=0.01,delay_ms=1,jitter_ms=1", 0.0, -1.0, 0});
  for (const char* joint : {"right_knee", "left_hip_pitch", "right_ankle_pitch"}) {
    s.push_back({std::string("silent-") + joint, std::string("Motor ") + joint + " silent at 3 s", 6.0, "",
                 false, std::string("silent=") + joint + "@3", 0.0, -1.0, 0});
  }
  for (const char* bus : {"can0", "can1"}) {
    s.push_back({std::string("busoff-") + bus, std::string("Bus-off on ") + bus + " at 3 s", 6.0, "", false,
                 std::string("busoff=") + bus + "@3", 0.0, -1.0, 0});
  }
  s.push_back({"kick", "Stand 2 s, then kick the ball told at (0.25, -0.08) towards (3, 1) (no ball in the emulator)",
               12.0, "runtime/config/kick.txt", false, "", 0.0, -1.0, 0});
  s.push_back({"fuzz", "1e6 random and mutated frames through the decoders", 0.0, "", false, "", 0.0, -1.0,
               1000000});
  return s;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string load_average() {
  std::string text = read_file("/proc/loadavg");
  const auto cut = text.find(' ', text.find(' ', text.find(' ') + 1) + 1);
  return cut == std::string::npos ? text : text.substr(0, cut);
}

// Runs `args` with stdout and stderr into files; the exit status (-1 if it could not run).
struct Child {
  pid_t pid = -1;
};

bool spawn(const std::vector<std::string>& args, const std::string& out, const std::string& err, Child* child,
           std::string* why) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const int rc = posix_spawn(&child->pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    *why = "cannot run '" + args[0] + "': " + std::strerror(rc);
    return false;
  }
  return true;
}

// The platform's own wake-up lateness during a run, the reference for the runtime's overruns:
// a thread at the runtime's SCHED_FIFO priority that only sleeps to 1 ms absolute deadlines, and
// counts the deadlines it woke a whole period late for (the runtime's missed deadlines).
class WakeProbe {
 public:
  void start(int priority) {
    thread_ = std::thread([this, priority] {
      sched_param p{};
      p.sched_priority = priority;
      pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);  // normal priority if refused
      timespec next;
      clock_gettime(CLOCK_MONOTONIC, &next);
      while (!stop_.load()) {
        next.tv_nsec += 1000000;
        if (next.tv_nsec >= 1000000000L) {
          next.tv_nsec -= 1000000000L;
          ++next.tv_sec;
        }
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
        timespec now;
        clock_gettime(CLOCK_MONOTONIC, &now);
        const double late = 1e6 * static_cast<double>(now.tv_sec - next.tv_sec) + 1e-3 * static_cast<double>(now.tv_nsec - next.tv_nsec);
        ++ticks_;
        max_late_us_ = std::max(max_late_us_, late);
        if (late > 1000.0) {
          missed_ += static_cast<long>(late / 1000.0);
          next = now;
        }
      }
    });
  }
  json stop() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
    return {{"ticks", ticks_}, {"missed_deadlines", missed_}, {"max_late_us", max_late_us_}};
  }

 private:
  std::thread thread_;
  std::atomic<bool> stop_{false};
  long ticks_ = 0, missed_ = 0;
  double max_late_us_ = 0.0;
};

int wait_child(const Child& child) {
  int status = 0;
  if (waitpid(child.pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

json hil_json(const sim::HilResult& r) {
  json damping = json::array();
  for (const sim::HilDamping& d : r.damping) {
    damping.push_back({{"fault", d.fault}, {"watchdog_expiry", d.expiry}, {"latency_ms", d.latency_ms},
                       {"joints_damped", d.joints_damped}, {"dead_bus_latency_ms", d.dead_bus_latency_ms},
                       {"already_damped", d.already_damped}});
  }
  return {{"started", r.started},
          {"fell", r.fell},
          {"fall_time", r.fall_time},
          {"all_damped_time", r.all_damped_time},
          {"fell_before_damping", r.fell && (r.all_damped_time < 0.0 || r.fall_time < r.all_damped_time)},
          {"run_time", r.run_time},
          {"ended_by_runtime", r.ended_by_runtime},
          {"frames_received", r.frames_received},
          {"commands", r.commands},
          {"rejected", r.rejected},
          {"commands_out_of_range", r.commands_out_of_range},
          {"replies_sent", r.replies_sent},
          {"faults_injected", {{"total", r.faults_injected()}, {"lost", r.lost}, {"malformed", r.malformed},
                               {"delayed", r.delayed}, {"silent", r.silent_events}, {"bus_off", r.bus_off_events}}},
          {"firmware_timeouts", r.firmware_timeouts},
          {"mean_vx", r.mean_vx},
          {"mean_vy", r.mean_vy},
          {"distance_x", r.distance_x},
          {"max_lag_ms", r.max_lag_ms},
          {"late_steps", r.late_steps},
          {"damping", damping},
          {"warnings", r.warnings}};
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

double num(const json& j, const char* key, double otherwise = 0.0) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : otherwise;
}

const char* verdict(bool ok) { return ok ? "**met**" : "**not met**"; }

std::string report_markdown(const std::vector<Scenario>& runs, const json& results, const std::string& command,
                            const std::string& load_before, const std::string& load_after) {
  std::ostringstream md;
  md << "# The deployable runtime against the emulated robot: acceptance figures\n\n"
     << "Generated by `" << command << "`. Every run is `stoft-runtime --transport udp` (a child "
     << "process, SCHED_FIFO and mlockall when permitted) against `stoft sim --scenario hil` (this "
     << "process) on the loopback, with the committed `runtime/config/pearl.yaml` (watchdog "
     << "5 ms). Load average before " << load_before << ", after " << load_after
     << " (2 shared cores).\n\n";

  auto find = [&](const std::string& name) -> const json* {
    return results.contains(name) ? &results[name] : nullptr;
  };
  auto runtime_ok = [](const json& r) {
    return r.contains("runtime") && r["runtime"].is_object() && r["runtime"].contains("ticks");
  };

  md << "## Summary against the issue's targets\n\n| target | figure | verdict |\n|---|---|---|\n";
  if (const json* r = find("stand60-walk30"); r && runtime_ok(*r) && (*r)["hil"].is_object()) {
    const json& h = (*r)["hil"];
    const json& rt = (*r)["runtime"];
    const bool kept = !h["fell_before_damping"].get<bool>() && rt["fault"] == "none";
    md << "| stand 60 s then walk 30 s, no fall, no fault | fell before damping: "
       << (h["fell_before_damping"].get<bool>() ? "yes" : "no") << ", runtime fault: " << rt["fault"].get<std::string>()
       << " | " << verdict(kept) << " |\n";
    const double vx = num(h, "mean_vx");
    md << "| mean speed within 10 % of 0.5 m/s (62-91 s, emulator's ground truth) | " << fixed(vx, 4) << " m/s ("
       << fixed(100.0 * (vx - 0.5) / 0.5, 1) << " %) | " << verdict(std::abs(vx - 0.5) <= 0.05) << " |\n";
    const json& p = rt["period_us"];
    md << "| loop period p50 / p99 / p99.9 / max | " << fixed(num(p, "p50"), 0) << " / " << fixed(num(p, "p99"), 0)
       << " / " << fixed(num(p, "p99.9"), 0) << " / " << fixed(num(p, "max"), 0) << " us | (reported) |\n";
    const double frac = num(rt, "overrun_fraction");
    md << "| overruns under 0.1 % of ticks | " << rt["overruns"].get<long>() << " of " << rt["ticks"].get<long>()
       << " (" << fixed(100.0 * frac, 3) << " %), " << rt["missed_deadlines"].get<long>()
       << " of them deadlines missed by waking a whole period late; compute max "
       << fixed(num(rt["compute_us"], "max"), 0) << " us; an idle thread at the same priority missed "
       << (r->contains("probe") ? std::to_string((*r)["probe"]["missed_deadlines"].get<long>()) : std::string("?"))
       << " in the same run) | " << verdict(frac < 0.001) << " |\n";
  }
  for (const char* name : {"loss-1", "loss-5"}) {
    if (const json* r = find(name); r && runtime_ok(*r) && (*r)["hil"].is_object()) {
      const json& h = (*r)["hil"];
      const json& rt = (*r)["runtime"];
      const bool kept = !h["fell_before_damping"].get<bool>() && rt["fault"] == "none";
      md << "| " << (std::string(name) == "loss-1" ? "1 %" : "5 %") << " frame loss: keeps standing (20 s) | "
         << h["faults_injected"]["lost"].get<long>() << " frames lost, runtime fault: "
         << rt["fault"].get<std::string>() << " | " << verdict(kept) << " |\n";
    }
  }
  double worst_latency = -1e9;
  int latencies = 0, missing = 0;
  for (const Scenario& s : runs) {
    const json* r = find(s.name);
    if (!r || !(*r)["hil"].is_object() || (s.name.rfind("silent", 0) != 0 && s.name.rfind("busoff", 0) != 0)) continue;
    for (const json& d : (*r)["hil"]["damping"]) {
      const double l = d["latency_ms"].get<double>();
      if (d["already_damped"].get<bool>()) continue;
      if (l == -1.0) {
        ++missing;
        continue;
      }
      ++latencies;
      worst_latency = std::max(worst_latency, l);
    }
  }
  md << "| silent motor / bus-off: every live joint in damping within 5 ms of the watchdog expiry | worst "
     << (latencies > 0 ? fixed(worst_latency, 2) : std::string("-")) << " ms over " << latencies << " faults"
     << (missing > 0 ? ", " + std::to_string(missing) + " never damped" : std::string()) << " | "
     << verdict(latencies > 0 && missing == 0 && worst_latency <= 5.0) << " |\n";
  long faults = 0, out_of_range = 0;
  for (const Scenario& s : runs) {
    const json* r = find(s.name);
    if (!r || !r->contains("hil") || !(*r)["hil"].is_object()) continue;
    faults += (*r)["hil"]["faults_injected"]["total"].get<long>();
    out_of_range += (*r)["hil"]["commands_out_of_range"].get<long>();
  }
  md << "| >= 1000 injected faults, 0 commands out of range (all runs) | " << faults << " faults, " << out_of_range
     << " out of range | " << verdict(faults >= 1000 && out_of_range == 0) << " |\n";
  if (const json* r = find("fuzz"); r && (*r)["runtime"].is_object()) {
    const json& f = (*r)["runtime"];
    md << "| 1e6 fuzzed frames: no crash, each rejected or decoded in range | " << f["frames"].get<long>()
       << " frames: " << f["decoded_in_range"].get<long>() << " decoded in range, " << f["rejected"].get<long>()
       << " rejected, " << f["violations"].get<long>() << " violations | "
       << verdict((*r)["exit"].get<int>() == 0 && f["violations"].get<long>() == 0) << " |\n";
  }
  const json* thread = find("walk-thread");
  const json* inl = find("walk-inline");
  if (thread && inl && runtime_ok(*thread) && runtime_ok(*inl)) {
    const long a = (*thread)["runtime"]["overruns"].get<long>(), b = (*inl)["runtime"]["overruns"].get<long>();
    md << "\nThe MPC off the tick, same short stand-and-walk run back to back: overruns " << a << " with the MPC "
       << "on its thread vs " << b << " inside the tick; compute p99.9 "
       << fixed(num((*thread)["runtime"]["compute_us"], "p99.9"), 0) << " vs "
       << fixed(num((*inl)["runtime"]["compute_us"], "p99.9"), 0) << " us ("
       << (num((*inl)["runtime"]["compute_us"], "p99.9") > 0
               ? fixed(num((*thread)["runtime"]["compute_us"], "p99.9") /
                           num((*inl)["runtime"]["compute_us"], "p99.9"),
                       2) + "x"
               : std::string("-"))
       << ").\n";
  }

  if (const json* r = find("kick"); r && runtime_ok(*r) && (*r)["runtime"].contains("kick")) {
    const json& rt = (*r)["runtime"];
    md << "\nThe kick run: runtime fault " << rt["fault"].get<std::string>();
    if (!rt["fault_joint"].get<std::string>().empty()) md << " on " << rt["fault_joint"].get<std::string>();
    if (rt["fault_time"].is_number()) md << " at " << fixed(rt["fault_time"].get<double>(), 2) << " s";
    md << ", the controller's kick in phase `" << rt["kick"]["phase"].get<std::string>() << "` then ("
       << rt["kick"]["plans"].get<int>() << " plan(s)).\n";
  }

  md << "\n## Every run\n\n"
     << "| run | runtime fault | fell before damping | period p50/p99/p99.9/max (us) | compute p50/p99/p99.9/max "
        "(us) | overruns | idle probe's missed deadlines | repeated commands | MPC age p99 (us) | faults injected | out of range | mean vx "
        "| emulator max lag (ms) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Scenario& s : runs) {
    const json* r = find(s.name);
    if (!r || s.fuzz_frames > 0) continue;
    md << "| " << s.name << " | ";
    if (!runtime_ok(*r) || !(*r)["hil"].is_object()) {
      md << "run failed: " << (*r).value("error", std::string("?")) << " ||||||||||||\n";
      continue;
    }
    const json& rt = (*r)["runtime"];
    const json& h = (*r)["hil"];
    auto t4 = [](const json& t) {
      return fixed(num(t, "p50"), 0) + " / " + fixed(num(t, "p99"), 0) + " / " + fixed(num(t, "p99.9"), 0) + " / " +
             fixed(num(t, "max"), 0);
    };
    md << rt["fault"].get<std::string>() << (rt["fault_joint"].get<std::string>().empty() ? "" : " " + rt["fault_joint"].get<std::string>())
       << " | " << (h["fell_before_damping"].get<bool>() ? "yes" : "no") << " | " << t4(rt["period_us"]) << " | "
       << t4(rt["compute_us"]) << " | " << rt["overruns"].get<long>() << " / " << rt["ticks"].get<long>() << " | "
       << (r->contains("probe") ? std::to_string((*r)["probe"]["missed_deadlines"].get<long>()) + " / " +
                                      std::to_string((*r)["probe"]["ticks"].get<long>())
                                : std::string("-"))
       << " | "
       << rt.value("commands_repeated", 0L) << " | "
       << (rt["mpc"]["thread"].get<bool>() ? fixed(num(rt["mpc"]["age_us"], "p99"), 0) : std::string("inline")) << " | "
       << h["faults_injected"]["total"].get<long>() << " | " << h["commands_out_of_range"].get<long>() << " | "
       << fixed(num(h, "mean_vx"), 3) << " | " << fixed(num(h, "max_lag_ms"), 2) << " |\n";
  }
  md << "\n## Damping latency per fault (emulator's clock)\n\n"
     << "From the watchdog's expiry (fault time + 5 ms) to the last live joint's first damping command "
     << "(kp = 0, kd > 0, t_ff = 0); a bus-off is reported by the controller at once, so damping comes "
     << "before the expiry (negative), and the dead bus's own joints hear it when the bus recovers.\n\n"
     << "| run | fault | latency (ms) | joints damped | dead bus's joints (ms) | runtime fault |\n|---|---|---|---|---|---|\n";
  for (const Scenario& s : runs) {
    const json* r = find(s.name);
    if (!r || !r->contains("hil") || !(*r)["hil"].is_object() || (*r)["hil"]["damping"].empty()) continue;
    for (const json& d : (*r)["hil"]["damping"]) {
      md << "| " << s.name << " | " << d["fault"].get<std::string>() << " | " << fixed(d["latency_ms"].get<double>(), 2)
         << " | " << d["joints_damped"].get<int>() << " | "
         << (d["fault"].get<std::string>().rfind("busoff", 0) == 0 ? fixed(d["dead_bus_latency_ms"].get<double>(), 2)
                                                                    : std::string("-"))
         << " | "
         << (runtime_ok(*r) ? (*r)["runtime"]["fault"].get<std::string>() + " " + (*r)["runtime"]["fault_joint"].get<std::string>()
                            : std::string("?"))
         << " |\n";
    }
  }
  md << "\n## Runs\n\n";
  for (const Scenario& s : runs) {
    md << "- `" << s.name << "`: " << s.title;
    if (!s.faults.empty()) md << " (`--faults " << s.faults << "`)";
    md << "\n";
  }
  md << "\nThe raw JSON of both programs for every run is in `runs.json`.\n";
  return md.str();
}

}  // namespace

RuntimeReportCommand::RuntimeReportCommand(CLI::App& report) {
  command_ = report.add_subcommand(
      "runtime",
      "The deployable runtime's acceptance runs (stoft-runtime as a child process against the emulated "
      "robot in this one, on the config's loopback ports; about four minutes) and their report: "
      "DIR/report.md and DIR/runs.json.");
  command_->add_option("--runtime", runtime_, "The stoft-runtime binary (default: beside this one)");
  command_->add_option("--config", config_, "The robot's runtime YAML (default: runtime/config/pearl.yaml)");
  command_->add_option("--out", out_, "Output folder (default reports/runtime)");
  command_->add_option("--only", only_, "Comma list of run names to make (default: all)");
}

bool RuntimeReportCommand::parsed() const { return command_->parsed(); }

int RuntimeReportCommand::run(const char* argv0) const {
  namespace fs = std::filesystem;
  // The assets (runtime/config/ among them) under the asset root, stoft/model/assets.h.
  const std::string source = model::asset_root();
  const std::string config_path = config_.empty() ? source + "/runtime/config/pearl.yaml" : config_;
  std::string why;
  const auto robot = runtime::load_config(config_path, &why);
  if (!robot) {
    std::cerr << "stoft: " << why << '\n';
    return kExitBadInput;
  }
  std::string binary = runtime_;
  if (binary.empty()) {
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    binary = ((ec ? fs::path(argv0) : self).parent_path() / "stoft-runtime").string();
  }
  if (access(binary.c_str(), X_OK) != 0) {
    std::cerr << "stoft: --runtime: '" << binary << "' is not an executable\n";
    return kExitBadInput;
  }
  std::vector<Scenario> runs = scenarios();
  if (!only_.empty()) {
    std::vector<Scenario> chosen;
    std::stringstream items(only_);
    std::string item;
    while (std::getline(items, item, ',')) {
      bool found = false;
      for (const Scenario& s : runs) {
        if (s.name == item) {
          chosen.push_back(s);
          found = true;
        }
      }
      if (!found) {
        std::cerr << "stoft: --only: unknown run '" << item << "'\n";
        return kExitBadInput;
      }
    }
    runs = chosen;
  }
  char scratch_template[] = "/tmp/stoft-runtime-report-XXXXXX";
  if (!mkdtemp(scratch_template)) {
    std::cerr << "stoft: report runtime: cannot make a scratch folder in /tmp\n";
    return kExitRunFailed;
  }
  const std::string scratch = scratch_template;
  const std::string load_before = load_average();
  json results = json::object();
  for (const Scenario& s : runs) {
    std::cerr << "report runtime: " << s.name << " ..." << std::endl;
    std::vector<std::string> args = {binary, "--config", config_path};
    if (s.fuzz_frames > 0) {
      args.insert(args.end(), {"--fuzz-frames", std::to_string(s.fuzz_frames), "--seed", "1"});
    } else {
      args.insert(args.end(), {"--transport", "udp", "--no-operator", "--duration", fixed(s.runtime_duration, 3)});
      if (!s.script.empty()) args.insert(args.end(), {"--script", source + "/" + s.script});
      if (s.inline_mpc) args.push_back("--inline-mpc");
    }
    json entry;
    std::string command;
    for (size_t i = 1; i < args.size(); ++i) command += (i > 1 ? " " : "") + args[i];
    entry["runtime_args"] = command;
    entry["faults"] = s.faults;
    std::optional<sim::HilResult> emulated;
    std::string hil_why;
    std::atomic<bool> stop{false};
    std::thread emulator;
    if (s.fuzz_frames == 0) {
      sim::HilConfig hil;
      hil.robot = *robot;
      if (!s.faults.empty()) {
        const auto faults = sim::parse_faults(s.faults, *robot, &hil_why);
        if (!faults) {
          std::cerr << "stoft: report runtime: " << s.name << ": " << hil_why << '\n';
          return kExitRunFailed;
        }
        hil.faults = *faults;
      }
      hil.duration = s.runtime_duration + 20.0;
      hil.measure_from = s.measure_from;
      hil.measure_to = s.measure_to;
      emulator = std::thread([&emulated, &hil_why, &stop, hil] { emulated = sim::run_hil(hil, &stop, &hil_why); });
      // The emulator builds its world before it listens; the runtime re-sends its enable frames
      // for enable_timeout anyway.
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
    }
    const std::string out = scratch + "/" + s.name + ".json", err = scratch + "/" + s.name + ".err";
    Child child;
    int exit_code = -1;
    WakeProbe probe;
    if (s.fuzz_frames == 0) probe.start(robot->realtime_priority);
    if (spawn(args, out, err, &child, &why)) exit_code = wait_child(child);
    if (s.fuzz_frames == 0) entry["probe"] = probe.stop();
    if (emulator.joinable()) {
      // The emulator ends when the runtime leaves motor mode; a runtime that never started
      // leaves it waiting.
      for (int i = 0; i < 40 && !emulated && exit_code != 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (exit_code != 0) stop.store(true);
      emulator.join();
    }
    entry["exit"] = exit_code;
    entry["stderr"] = read_file(err);
    const std::string text = read_file(out);
    const json parsed = json::parse(text, nullptr, false);
    entry["runtime"] = parsed.is_discarded() ? json(nullptr) : json(parsed);
    if (s.fuzz_frames == 0) {
      entry["hil"] = emulated ? hil_json(*emulated) : json(nullptr);
      if (!emulated) entry["error"] = "emulator: " + hil_why;
    }
    if (exit_code != 0 && s.fuzz_frames == 0) entry["error"] = "stoft-runtime exit " + std::to_string(exit_code);
    results[s.name] = entry;
  }
  const std::string load_after = load_average();
  std::string invocation = "stoft report runtime";
  if (!out_.empty() && out_ != "reports/runtime") invocation += " --out " + out_;
  if (!only_.empty()) invocation += " --only " + only_;
  const std::string md = report_markdown(runs, results, invocation, load_before, load_after);
  fs::remove_all(scratch);

  OutputFolder folder;
  AtomicFiles files;
  if (!folder.create(out_, &why) || !files.stage(out_ + "/report.md", md, &why) ||
      !files.stage(out_ + "/runs.json", results.dump(2) + "\n", &why) || !files.commit(&why)) {
    std::cerr << "stoft: report runtime: " << why << '\n';
    return kExitBadInput;
  }
  folder.keep();
  std::cout << md;
  return 0;
}

}  // namespace stoft::cli
