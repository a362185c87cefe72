#include "mpc_phases.h"

#include <cmath>

namespace stoft::cli {

// The libraries this command calls (stoft/reports/...).
using namespace stoft::reports;

namespace {

sim::LocomotionConfig walking(double seconds, double vx, double yaw_rate) {
  sim::LocomotionConfig c;
  c.scenario = sim::LocomotionScenario::walk;
  c.vx = vx;
  c.yaw_rate = yaw_rate;
  c.duration = seconds;
  c.settle_time = 0.0;
  return c;
}

// The pushes of the acceptance run (tests/sim/locomotion_test.cpp): 60 N for 0.1 s every 1 s.
constexpr double kPushPeriod = 1.0;

}  // namespace

const std::vector<MpcPhase>& mpc_phases() {
  using control::MpcScenario;
  static const std::vector<MpcPhase> phases{
      {"standing",
       {MpcScenario::stand},
       true,
       [](double s) {
         sim::LocomotionConfig c;
         c.duration = s;
         c.settle_time = 0.0;
         return c;
       },
       nullptr, nullptr},
      {"single", {MpcScenario::single_left, MpcScenario::single_right}, false, nullptr, nullptr, nullptr},
      {"walking", {MpcScenario::walk}, true, [](double s) { return walking(s, 0.5, 0.0); },
       nullptr, nullptr},
      {"turning", {MpcScenario::walk_turn}, true, [](double s) { return walking(s, 0.3, 0.5); },
       nullptr, nullptr},
      {"pushed",
       {MpcScenario::push},
       true,
       [](double s) {
         sim::LocomotionConfig c = walking(std::max(s, kPushPeriod + 0.5), 0.0, 0.0);
         c.push = sim::PushSpec{60.0, 0.1, kPushPeriod};
         return c;
       },
       // The half second after each push's onset.
       [](double t) { return t >= kPushPeriod && std::fmod(t, kPushPeriod) < 0.5; }, nullptr},
      // The kick (stoft sim --scenario kick): the weight shift in double support, the single
      // support of the swing up to the impact, the 0.2 s from the impact, and the recovery.
      {"kick-shift", {}, true, nullptr, nullptr,
       [](control::KickPhase p, double) { return p == control::KickPhase::shift; }},
      {"kick-single", {}, true, nullptr, nullptr,
       [](control::KickPhase p, double since) { return p == control::KickPhase::swing && std::isnan(since); }},
      {"kick-impact", {}, true, nullptr, nullptr,
       [](control::KickPhase, double since) { return since >= 0.0 && since < 0.2; }},
      {"kick-recover", {}, true, nullptr, nullptr,
       [](control::KickPhase p, double since) { return p == control::KickPhase::recover && !(since < 0.2); }},
  };
  return phases;
}

std::optional<std::vector<MpcBenchSet>> make_mpc_bench_sets(
    int per_scenario, std::uint64_t seed, double sim_seconds,
    const control::BipedControllerOptions& options, std::string* why) {
  const auto cases = control::make_mpc_cases(options.mpc, per_scenario, seed);
  const auto recorded = control::record_mpc_qps(options.mpc, cases);
  std::vector<MpcBenchSet> sets;
  // The kick phases share one kick, at a goal 30 degrees off the heading, 3 m away, from
  // standing: its QPs are recorded once with their phase and time since the impact.
  struct KickQp {
    control::KickPhase phase;
    double since_impact;
    double time;
    control::RecordedQp qp;
  };
  std::optional<std::vector<KickQp>> kick_qps;
  const auto kick_run = [&](std::vector<control::RecordedQp>& out, const MpcPhase& phase) {
    if (!kick_qps) {
      kick_qps.emplace();
      sim::RobotKickConfig kick;
      kick.kick.angle = 30.0 * M_PI / 180.0;
      kick.options = options;
      sim::MjcfCompiler compiler;
      const sim::RobotKickResult r = sim::run_robot_kick(
          kick, compiler, nullptr,
          [&](const control::SrbMpcPlanner& planner, double t, control::KickPhase p, double since) {
            const solvers::QpProblem qp = planner.mpc().last_qp();
            if (qp.variables() > 0) kick_qps->push_back({p, since, t, {"", solvers::QpData::copy_of(qp)}});
          });
      if (r.shot.outcome == sim::Outcome::error || r.fell) {
        if (why) *why = "kick: " + (r.fell ? std::string("the robot fell") : r.shot.error);
        return false;
      }
    }
    for (const KickQp& k : *kick_qps) {
      if (!phase.keep_kick(k.phase, k.since_impact)) continue;
      char name[64];
      std::snprintf(name, sizeof(name), "%s-t%.3f", phase.name.c_str(), k.time);
      out.push_back({name, k.qp.qp});
    }
    return true;
  };
  for (const MpcPhase& phase : mpc_phases()) {
    MpcBenchSet generated{phase.name, "generated", false, {}};
    for (const control::RecordedQp& r : recorded) {
      for (control::MpcScenario s : phase.generated) {
        const std::string prefix = std::string(control::to_string(s)) + "-";
        // "<scenario>-<index>": the index must follow directly (walk- is not walk-turn-).
        if (r.name.rfind(prefix, 0) == 0 &&
            r.name.find('-', prefix.size()) == std::string::npos) {
          generated.qps.push_back(r);
        }
      }
    }
    if (!generated.qps.empty()) sets.push_back(std::move(generated));
    if (!phase.closed_loop || sim_seconds <= 0.0) continue;
    MpcBenchSet loop{phase.name, "closed-loop", true, {}};
    const auto record = [&](const control::SrbMpcPlanner& planner, double t) {
      if (phase.keep && !phase.keep(t)) return;
      const solvers::QpProblem qp = planner.mpc().last_qp();
      if (qp.variables() == 0) return;
      char name[64];
      std::snprintf(name, sizeof(name), "%s-t%.3f", phase.name.c_str(), t);
      loop.qps.push_back({name, solvers::QpData::copy_of(qp)});
    };
    if (phase.keep_kick) {
      if (!kick_run(loop.qps, phase)) return std::nullopt;
    } else {
      sim::LocomotionConfig config = phase.config(sim_seconds);
      config.options = options;
      const auto run = sim::run_locomotion(config, nullptr, why, record);
      if (!run) return std::nullopt;
    }
    if (!loop.qps.empty()) sets.push_back(std::move(loop));
  }
  return sets;
}

}  // namespace stoft::cli
