// The runtime's acceptance runs (runtime_report.h): stoft-runtime as a child process against
// the emulated robot on a thread of this process, one run at a time, and the files they make.

#include "stoft/reports/runtime_report.h"

#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <optional>
#include <sstream>
#include <thread>

#include "stoft/model/assets.h"
#include "stoft/reports/atomic_output.h"
#include "stoft/reports/config_record.h"
#include "stoft/runtime/config_tree.h"
#include "stoft/runtime/config.h"

extern char** environ;

namespace stoft::reports {
namespace {

using json = nlohmann::ordered_json;

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The first three fields of /proc/loadavg (1, 5 and 15 minutes).
std::string load_average() {
  std::string text = read_text("/proc/loadavg");
  const auto cut = text.find(' ', text.find(' ', text.find(' ') + 1) + 1);
  return cut == std::string::npos ? text : text.substr(0, cut);
}

std::string seconds_text(double v) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(3) << v;
  return s.str();
}

// Starts `args` with stdout and stderr into files; false with *why when it could not.
bool spawn(const std::vector<std::string>& args, const std::string& out, const std::string& err, pid_t* pid,
           std::string* why) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const int rc = posix_spawn(pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    *why = "cannot run '" + args[0] + "': " + std::strerror(rc);
    return false;
  }
  return true;
}

// The child's exit status; 128 + the signal when a signal ended it, -1 when it cannot be told.
int wait_child(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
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
        const double late = 1e6 * static_cast<double>(now.tv_sec - next.tv_sec) +
                            1e-3 * static_cast<double>(now.tv_nsec - next.tv_nsec);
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

// The emulated robot of one run on its own thread, from start() to finish().
class EmulatorRun {
 public:
  // False with *why when the run's fault spec is refused.
  bool start(const runtime::RuntimeConfig& robot, const RuntimeScenario& s, std::string* why) {
    sim::HilConfig hil;
    hil.robot = robot;
    if (!s.faults.empty()) {
      const auto faults = sim::parse_faults(s.faults, robot, why);
      if (!faults) return false;
      hil.faults = *faults;
    }
    hil.duration = s.runtime_duration + 20.0;
    hil.measure_from = s.measure_from;
    hil.measure_to = s.measure_to;
    thread_ = std::thread([this, hil] { result_ = sim::run_hil(hil, &stop_, &why_); });
    // The emulator builds its world before it listens; the runtime re-sends its enable frames
    // for enable_timeout anyway.
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    return true;
  }
  // Waits for the emulator, which ends when the runtime leaves motor mode; a runtime that
  // failed (exit != 0) may never have started it, so it is stopped after a grace period.
  void finish(int runtime_exit) {
    if (!thread_.joinable()) return;
    for (int i = 0; i < 40 && !result_ && runtime_exit != 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (runtime_exit != 0) stop_.store(true);
    thread_.join();
  }
  const std::optional<sim::HilResult>& result() const { return result_; }
  const std::string& why() const { return why_; }

 private:
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::optional<sim::HilResult> result_;
  std::string why_;
};

std::vector<std::string> runtime_args(const RuntimeReportOptions& o, const RuntimeScenario& s) {
  std::vector<std::string> args = {o.runtime, "--config", o.config};
  for (const std::string& set : o.sets) args.insert(args.end(), {"--set", set});
  if (s.fuzz_frames > 0) {
    args.insert(args.end(), {"--fuzz-frames", std::to_string(s.fuzz_frames), "--seed", "1"});
    return args;
  }
  args.insert(args.end(), {"--transport", "udp", "--no-operator", "--duration", seconds_text(s.runtime_duration)});
  if (!s.script.empty()) args.insert(args.end(), {"--script", model::asset_root() + "/" + s.script});
  if (s.inline_mpc) args.push_back("--inline-mpc");
  return args;
}

// One run's entry of runs.json; false with *why when the run could not be made.
bool make_run(const RuntimeReportOptions& o, const runtime::RuntimeConfig& robot, const RuntimeScenario& s,
              const std::string& scratch, json* entry, std::string* why) {
  const std::vector<std::string> args = runtime_args(o, s);
  std::string command;
  for (size_t i = 1; i < args.size(); ++i) command += (i > 1 ? " " : "") + args[i];
  (*entry)["runtime_args"] = command;
  (*entry)["faults"] = s.faults;
  const bool emulated = s.fuzz_frames == 0;
  EmulatorRun emulator;
  if (emulated && !emulator.start(robot, s, why)) {
    *why = s.name + ": " + *why;
    return false;
  }
  const std::string out = scratch + "/" + s.name + ".json", err = scratch + "/" + s.name + ".err";
  WakeProbe probe;
  if (emulated) probe.start(robot.realtime_priority);
  pid_t pid = -1;
  std::string spawn_why;
  const int exit_code = spawn(args, out, err, &pid, &spawn_why) ? wait_child(pid) : -1;
  if (emulated) (*entry)["probe"] = probe.stop();
  emulator.finish(exit_code);
  (*entry)["exit"] = exit_code;
  (*entry)["stderr"] = read_text(err);
  const json parsed = json::parse(read_text(out), nullptr, false);
  (*entry)["runtime"] = parsed.is_discarded() ? json(nullptr) : json(parsed);
  if (emulated) {
    (*entry)["hil"] = emulator.result() ? hil_result_json(*emulator.result(), s.measure_from, s.measure_to)
                                        : json(nullptr);
    if (!emulator.result()) (*entry)["error"] = "emulator: " + emulator.why();
    if (exit_code != 0) (*entry)["error"] = "stoft-runtime exit " + std::to_string(exit_code);
  }
  return true;
}

// The robot description as the report's config.json names it: relative to the report's folder
// (as a file's relative path is read), so that the record names no machine's checkout. An
// asset's copy under the asset root (build/share/stoft/...) is named by the same asset in the
// working directory's tree when that exists (the repository's model/assets/...).
std::string recorded_urdf(const std::string& urdf, const std::string& out) {
  namespace fs = std::filesystem;
  const fs::path file = fs::absolute(urdf).lexically_normal();
  const fs::path root = fs::absolute(model::asset_root()).lexically_normal();
  const fs::path inside = file.lexically_relative(root);
  fs::path named = file;
  if (!inside.empty() && *inside.begin() != "..") {
    std::error_code ec;
    const fs::path source = fs::current_path(ec) / inside;
    if (!ec && fs::exists(source, ec)) named = source.lexically_normal();
  }
  return named.lexically_relative(fs::absolute(out).lexically_normal()).string();
}

// The runs named in `only` (every run when empty), in the report's order of names given.
bool choose_runs(const std::vector<std::string>& only, std::vector<RuntimeScenario>* runs, std::string* why) {
  const std::vector<RuntimeScenario> all = runtime_scenarios();
  if (only.empty()) {
    *runs = all;
    return true;
  }
  for (const std::string& name : only) {
    bool found = false;
    for (const RuntimeScenario& s : all) {
      if (s.name == name) {
        runs->push_back(s);
        found = true;
      }
    }
    if (!found) {
      *why = "--only: unknown run '" + name + "'";
      return false;
    }
  }
  return true;
}

}  // namespace

std::vector<RuntimeScenario> runtime_scenarios() {
  std::vector<RuntimeScenario> s;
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

nlohmann::ordered_json hil_result_json(const sim::HilResult& r, double measure_from, double measure_to) {
  json damping = json::array();
  for (const sim::HilDamping& d : r.damping) {
    json j = {{"fault", d.fault}, {"watchdog_expiry", d.expiry}, {"latency_ms", d.latency_ms},
              {"joints_damped", d.joints_damped}, {"already_damped", d.already_damped}};
    if (d.fault.rfind("busoff", 0) == 0) j["dead_bus_latency_ms"] = d.dead_bus_latency_ms;
    damping.push_back(j);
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
          {"measure", {{"from", measure_from}, {"to", measure_to}}},
          {"mean_vx", r.mean_vx},
          {"mean_vy", r.mean_vy},
          {"mean_yaw_rate", r.mean_yaw_rate},
          {"distance_x", r.distance_x},
          {"max_lag_ms", r.max_lag_ms},
          {"late_steps", r.late_steps},
          {"damping", damping},
          {"warnings", r.warnings}};
}

RuntimeReportStatus write_runtime_report(const RuntimeReportOptions& o, std::string* markdown, std::string* why) {
  const auto robot = runtime::load_config(o.config, why, o.sets);
  if (!robot) return RuntimeReportStatus::bad_input;
  if (access(o.runtime.c_str(), X_OK) != 0) {
    *why = "--runtime: '" + o.runtime + "' is not an executable";
    return RuntimeReportStatus::bad_input;
  }
  std::vector<RuntimeScenario> runs;
  if (!choose_runs(o.only, &runs, why)) return RuntimeReportStatus::bad_input;
  char scratch_template[] = "/tmp/stoft-runtime-report-XXXXXX";
  if (!mkdtemp(scratch_template)) {
    *why = "report runtime: cannot make a scratch folder in /tmp";
    return RuntimeReportStatus::run_failed;
  }
  const std::string scratch = scratch_template;
  const std::string load_before = load_average();
  json results = json::object();
  for (const RuntimeScenario& s : runs) {
    if (o.on_run) o.on_run(s.name);
    json entry;
    if (!make_run(o, *robot, s, scratch, &entry, why)) {
      std::filesystem::remove_all(scratch);
      *why = "report runtime: " + *why;
      return RuntimeReportStatus::run_failed;
    }
    results[s.name] = entry;
  }
  const std::string load_after = load_average();
  const std::string record = o.out + "/" + kConfigFile;
  const std::string md = runtime_report_markdown(runs, results, o.command, load_before, load_after,
                                                 configuration_line(record, "stoft report runtime"));
  std::filesystem::remove_all(scratch);
  config::Json tree = runtime::runtime_tree(*robot);
  tree["runtime"]["robot"]["urdf"] = recorded_urdf(robot->urdf, o.out);

  OutputFolder folder;
  AtomicFiles files;
  if (!folder.create(o.out, why) || !files.stage(o.out + "/report.md", md, why) ||
      !files.stage(o.out + "/runs.json", results.dump(2) + "\n", why) ||
      !files.stage(record, config_text(tree), why) || !files.commit(why)) {
    *why = "report runtime: " + *why;
    return RuntimeReportStatus::bad_input;
  }
  folder.keep();
  *markdown = md;
  return RuntimeReportStatus::written;
}

}  // namespace stoft::reports
