// report.md of the runtime's acceptance runs (runtime_report.h), from runs.json's entries: the
// summary against the runtime's acceptance targets, then every run, every fault's damping latency and the list
// of runs.

#include <iomanip>
#include <sstream>

#include "stoft/reports/runtime_report.h"

namespace stoft::reports {
namespace {

using json = nlohmann::ordered_json;

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

double num(const json& j, const char* key, double otherwise = 0.0) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : otherwise;
}

const char* verdict(bool ok) { return ok ? "**met**" : "**not met**"; }

// The runs made and their entries, as each section reads them.
struct Runs {
  const std::vector<RuntimeScenario>& runs;
  const json& results;
  const json* find(const std::string& name) const { return results.contains(name) ? &results[name] : nullptr; }
};

// The runtime printed its report (it ran its loop).
bool runtime_ok(const json& r) {
  return r.contains("runtime") && r["runtime"].is_object() && r["runtime"].contains("ticks");
}

// The emulator's part of an entry; null for a run without one (the fuzz run). (A const json's
// operator[] must not be given a missing key.)
const json& hil_of(const json& r) {
  static const json none;
  return r.contains("hil") ? r["hil"] : none;
}

// A run that lost the robot to its watchdog while an idle thread at the runtime's priority (the
// probe, which does no work) woke later than the watchdog's 5 ms: the host stopped both, so
// the verdict says so beside "not met" rather than blaming the runtime's work.
constexpr double kWatchdogUs = 5000.0;
std::string stall_note(const json& r) {
  if (!r.contains("probe") || !r["probe"].is_object() || !runtime_ok(r)) return "";
  const std::string fault = r["runtime"].value("fault", std::string());
  const double late = num(r["probe"], "max_late_us");
  if ((fault != "watchdog" && fault != "imu_timeout") || late <= kWatchdogUs) return "";
  return " (host stall: the idle probe woke " + fixed(late / 1000.0, 1) + " ms late, longer than the watchdog)";
}

// The long run: no fall, no fault, the walking speed, the loop period and its overruns.
void summary_long_run(const Runs& in, std::ostringstream& md) {
  if (const json* r = in.find("stand60-walk30"); r && runtime_ok(*r) && hil_of(*r).is_object()) {
    const json& h = hil_of(*r);
    const json& rt = (*r)["runtime"];
    const bool kept = !h["fell_before_damping"].get<bool>() && rt["fault"] == "none";
    md << "| stand 60 s then walk 30 s, no fall, no fault | fell before damping: "
       << (h["fell_before_damping"].get<bool>() ? "yes" : "no") << ", runtime fault: " << rt["fault"].get<std::string>()
       << " | " << verdict(kept) << (kept ? "" : stall_note(*r)) << " |\n";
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
}

// Frame loss: the robot keeps standing.
void summary_loss(const Runs& in, std::ostringstream& md) {
  for (const char* name : {"loss-1", "loss-5"}) {
    if (const json* r = in.find(name); r && runtime_ok(*r) && hil_of(*r).is_object()) {
      const json& h = hil_of(*r);
      const json& rt = (*r)["runtime"];
      const bool kept = !h["fell_before_damping"].get<bool>() && rt["fault"] == "none";
      md << "| " << (std::string(name) == "loss-1" ? "1 %" : "5 %") << " frame loss: keeps standing (20 s) | "
         << h["faults_injected"]["lost"].get<long>() << " frames lost, runtime fault: "
         << rt["fault"].get<std::string>() << " | " << verdict(kept) << (kept ? "" : stall_note(*r)) << " |\n";
    }
  }
}

// Silent motors and bus-offs: the worst damping latency after the watchdog expired.
void summary_damping(const Runs& in, std::ostringstream& md) {
  double worst_latency = -1e9;
  int latencies = 0, missing = 0;
  for (const RuntimeScenario& s : in.runs) {
    const json* r = in.find(s.name);
    if (!r || !hil_of(*r).is_object() || (s.name.rfind("silent", 0) != 0 && s.name.rfind("busoff", 0) != 0)) continue;
    for (const json& d : hil_of(*r)["damping"]) {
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
}

// Injected faults and commands out of range over every run, then the decoder fuzz.
void summary_faults(const Runs& in, std::ostringstream& md) {
  long faults = 0, out_of_range = 0;
  for (const RuntimeScenario& s : in.runs) {
    const json* r = in.find(s.name);
    if (!r || !r->contains("hil") || !hil_of(*r).is_object()) continue;
    faults += hil_of(*r)["faults_injected"]["total"].get<long>();
    out_of_range += hil_of(*r)["commands_out_of_range"].get<long>();
  }
  md << "| >= 1000 injected faults, 0 commands out of range (all runs) | " << faults << " faults, " << out_of_range
     << " out of range | " << verdict(faults >= 1000 && out_of_range == 0) << " |\n";
  if (const json* r = in.find("fuzz"); r && (*r)["runtime"].is_object()) {
    const json& f = (*r)["runtime"];
    md << "| 1e6 fuzzed frames: no crash, each rejected or decoded in range | " << f["frames"].get<long>()
       << " frames: " << f["decoded_in_range"].get<long>() << " decoded in range, " << f["rejected"].get<long>()
       << " rejected, " << f["violations"].get<long>() << " violations | "
       << verdict((*r)["exit"].get<int>() == 0 && f["violations"].get<long>() == 0) << " |\n";
  }
}

// The MPC on its own thread against inside the tick, the same short run back to back.
void mpc_comparison(const Runs& in, std::ostringstream& md) {
  const json* thread = in.find("walk-thread");
  const json* inl = in.find("walk-inline");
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
}

// Where the kick run ended.
void kick_paragraph(const Runs& in, std::ostringstream& md) {
  if (const json* r = in.find("kick"); r && runtime_ok(*r) && (*r)["runtime"].contains("kick")) {
    const json& rt = (*r)["runtime"];
    md << "\nThe kick run: runtime fault " << rt["fault"].get<std::string>();
    if (!rt["fault_joint"].get<std::string>().empty()) md << " on " << rt["fault_joint"].get<std::string>();
    if (rt["fault_time"].is_number()) md << " at " << fixed(rt["fault_time"].get<double>(), 2) << " s";
    md << ", the controller's kick in phase `" << rt["kick"]["phase"].get<std::string>() << "` then ("
       << rt["kick"]["plans"].get<int>() << " plan(s)).\n";
  }
}

// One row per emulated run: faults, timing, overruns, frames.
void every_run_table(const Runs& in, std::ostringstream& md) {
  md << "\n## Every run\n\n"
     << "| run | runtime fault | fell before damping | period p50/p99/p99.9/max (us) | compute p50/p99/p99.9/max "
        "(us) | overruns | idle probe's missed deadlines | repeated commands | MPC age p99 (us) | faults injected | out of range | mean vx "
        "| emulator max lag (ms) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const RuntimeScenario& s : in.runs) {
    const json* r = in.find(s.name);
    if (!r || s.fuzz_frames > 0) continue;
    md << "| " << s.name << " | ";
    if (!runtime_ok(*r) || !hil_of(*r).is_object()) {
      md << "run failed: " << (*r).value("error", std::string("?")) << " ||||||||||||\n";
      continue;
    }
    const json& rt = (*r)["runtime"];
    const json& h = hil_of(*r);
    auto t4 = [](const json& t) {
      return fixed(num(t, "p50"), 0) + " / " + fixed(num(t, "p99"), 0) + " / " + fixed(num(t, "p99.9"), 0) + " / " +
             fixed(num(t, "max"), 0);
    };
    const std::string& joint = rt["fault_joint"].get_ref<const std::string&>();
    md << rt["fault"].get<std::string>() << (joint.empty() ? "" : " ") << joint << " | " << (h["fell_before_damping"].get<bool>() ? "yes" : "no") << " | " << t4(rt["period_us"]) << " | "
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
}

// One row per injected silent motor or bus-off.
void damping_table(const Runs& in, std::ostringstream& md) {
  md << "\n## Damping latency per fault (emulator's clock)\n\n"
     << "From the watchdog's expiry (fault time + 5 ms) to the last live joint's first damping command "
     << "(kp = 0, kd > 0, t_ff = 0); a bus-off is reported by the controller at once, so damping comes "
     << "before the expiry (negative), and the dead bus's own joints hear it when the bus recovers.\n\n"
     << "| run | fault | latency (ms) | joints damped | dead bus's joints (ms) | runtime fault |\n|---|---|---|---|---|---|\n";
  for (const RuntimeScenario& s : in.runs) {
    const json* r = in.find(s.name);
    if (!r || !r->contains("hil") || !hil_of(*r).is_object() || hil_of(*r)["damping"].empty()) continue;
    for (const json& d : hil_of(*r)["damping"]) {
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
}

}  // namespace

std::string runtime_report_markdown(const std::vector<RuntimeScenario>& runs, const json& results,
                                    const std::string& command, const std::string& load_before,
                                    const std::string& load_after, const std::string& config_line) {
  std::ostringstream md;
  md << "# The deployable runtime against the emulated robot: acceptance figures\n\n"
     << "Generated by `" << command << "`. Every run is `stoft-runtime --transport udp` (a child "
     << "process, SCHED_FIFO and mlockall when permitted) against `stoft sim --scenario hil` (this "
     << "process) on the loopback, with the robot's configuration below (by default the committed "
     << "`runtime/config/pearl.yaml`, watchdog 5 ms). Load average before " << load_before << ", after "
     << load_after << " (2 shared cores).\n\n"
     << config_line << "\n\n";
  const Runs in{runs, results};
  md << "## Summary against the acceptance targets\n\n| target | figure | verdict |\n|---|---|---|\n";
  summary_long_run(in, md);
  summary_loss(in, md);
  summary_damping(in, md);
  summary_faults(in, md);
  mpc_comparison(in, md);
  kick_paragraph(in, md);
  every_run_table(in, md);
  damping_table(in, md);
  md << "\n## Runs\n\n";
  for (const RuntimeScenario& s : runs) {
    md << "- `" << s.name << "`: " << s.title;
    if (!s.faults.empty()) md << " (`--faults " << s.faults << "`)";
    md << "\n";
  }
  md << "\nThe raw JSON of both programs for every run is in `runs.json`.\n";
  return md.str();
}

}  // namespace stoft::reports
