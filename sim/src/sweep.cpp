#include "stoft/sim/sweep.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <numbers>
#include <thread>

#include "stoft/sim/random.h"
#include "stoft/model/fail.h"

namespace stoft::sim {
namespace {

std::uint64_t planner_index(KickPlannerKind planner) {
  std::uint64_t i = 0;
  for (const KickPlannerKind p : planners::kKickPlanners) {
    if (p == planner) return i;
    ++i;
  }
  return i;
}

}  // namespace

bool Shard::validate(std::string* why) const {
  if (count < 1) return fail(why, "shard: the count N of I/N must be >= 1");
  if (index < 1 || index > count) return fail(why, "shard: the index I of I/N must be in 1..N");
  return true;
}

bool SweepSpec::validate(std::string* why) const {
  if (angles_deg.empty()) return fail(why, "angles: at least one angle");
  for (const double a : angles_deg) {
    if (!std::isfinite(a) || std::abs(a) > 90.0) return fail(why, "angles: each within [-90, 90] deg");
  }
  if (trials < 1) return fail(why, "trials: must be >= 1");
  if (planners.empty()) return fail(why, "planners: at least one planner");
  for (std::size_t i = 0; i < planners.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (planners[i] == planners[j]) {
        return fail(why, "planners: '" + std::string(to_string(planners[i])) + "' listed twice");
      }
    }
  }
  FootKickConfig probe = base;
  probe.angle = 0.0;
  return probe.validate(why);
}

std::vector<SweepEpisode> sweep_episodes(const SweepSpec& spec) {
  std::vector<SweepEpisode> episodes;
  episodes.reserve(spec.angles_deg.size() * static_cast<std::size_t>(spec.trials) *
                   spec.planners.size());
  for (std::size_t a = 0; a < spec.angles_deg.size(); ++a) {
    for (int t = 0; t < spec.trials; ++t) {
      for (const KickPlannerKind p : spec.planners) {
        SweepEpisode e;
        e.index = static_cast<int>(episodes.size());
        e.angle_index = static_cast<int>(a);
        e.angle_deg = spec.angles_deg[a];
        e.trial = t;
        e.planner = p;
        e.seed = derive_seed(spec.seed, {static_cast<std::uint64_t>(a), static_cast<std::uint64_t>(t),
                                         planner_index(p)});
        episodes.push_back(e);
      }
    }
  }
  return episodes;
}

FootKickConfig episode_config(const SweepSpec& spec, const SweepEpisode& episode) {
  FootKickConfig c = spec.base;
  c.angle = episode.angle_deg * std::numbers::pi / 180.0;
  c.planner = episode.planner;
  c.seed = episode.seed;
  return c;
}

namespace {

// Runs `run(i)` for i in [0, total) on `jobs` threads, results by index.
template <class Result, class Run>
std::vector<Result> run_pool(int total, int jobs, const Run& run,
                             const std::function<void(int, int)>& progress) {
  std::vector<Result> results(static_cast<std::size_t>(total));
  std::atomic<int> next{0};
  std::mutex progress_mutex;
  int done = 0;
  auto worker = [&]() {
    for (;;) {
      const int i = next.fetch_add(1);
      if (i >= total) return;
      results[static_cast<std::size_t>(i)] = run(i);
      if (progress) {
        const std::lock_guard<std::mutex> lock(progress_mutex);
        progress(++done, total);
      }
    }
  };
  const int threads = std::clamp(jobs, 1, std::max(total, 1));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& thread : pool) thread.join();
  return results;
}

}  // namespace

std::vector<FootKickResult> run_sweep(const SweepSpec& spec, const std::vector<SweepEpisode>& episodes,
                                      int jobs, const std::function<void(int, int)>& progress) {
  MjcfCompiler compiler;
  return run_pool<FootKickResult>(
      static_cast<int>(episodes.size()), jobs,
      [&](int i) { return run_foot_kick(episode_config(spec, episodes[static_cast<std::size_t>(i)]), compiler); },
      progress);
}

std::vector<RobotKickResult> run_robot_sweep(const SweepSpec& spec, const RobotKickConfig& robot,
                                             const std::vector<SweepEpisode>& episodes, int jobs,
                                             const std::function<void(int, int)>& progress) {
  MjcfCompiler compiler;
  return run_pool<RobotKickResult>(
      static_cast<int>(episodes.size()), jobs,
      [&](int i) {
        RobotKickConfig c = robot;
        c.kick = episode_config(spec, episodes[static_cast<std::size_t>(i)]);
        return run_robot_kick(c, compiler);
      },
      progress);
}

std::vector<FootKickResult> run_foot_kicks(const std::vector<FootKickConfig>& configs, int jobs,
                                           const std::function<void(int, int)>& progress) {
  MjcfCompiler compiler;
  return run_pool<FootKickResult>(
      static_cast<int>(configs.size()), jobs,
      [&](int i) { return run_foot_kick(configs[static_cast<std::size_t>(i)], compiler); }, progress);
}

std::vector<RobotKickResult> run_robot_kicks(const std::vector<RobotKickConfig>& configs, int jobs,
                                             const std::function<void(int, int)>& progress) {
  MjcfCompiler compiler;
  return run_pool<RobotKickResult>(
      static_cast<int>(configs.size()), jobs,
      [&](int i) { return run_robot_kick(configs[static_cast<std::size_t>(i)], compiler); }, progress);
}

}  // namespace stoft::sim
