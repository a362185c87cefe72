#include "stoft/config/run_config.h"

#include "stoft/config/tables.h"
#include "stoft/planners/kick.h"
#include "stoft/model/fail.h"

namespace stoft::config {

const Table<RunConfig>& run_schema() {
  static const Table<RunConfig> t = [] {
    Table<RunConfig> t;
    t.add(KeyInfo{"scenario.name", Kind::choice, "", -kUnbounded, kUnbounded, false, false,
                  {"foot-kick", "kick"}, "foot-kick (the floating-foot lab) or kick (the whole robot)"},
          [](const RunConfig& c) { return Json(c.scenario); },
          [](RunConfig& c, const Json& v) { c.scenario = v.get<std::string>(); });
    Table<SweepSettings> sweep;
    sweep.integer("trials", &SweepSettings::trials, "", 1, 1000, "episodes per grid cell and planner");
    sweep.add(KeyInfo{"seed", Kind::integer, "", 0, 9007199254740992.0, false, false, {},
                      "base seed; each episode's is derived from it, its cell and its trial"},
              [](const SweepSettings& s) { return Json(s.seed); },
              [](SweepSettings& s, const Json& v) { s.seed = v.get<std::uint64_t>(); });
    std::vector<std::string> planner_names;
    for (const auto p : planners::kKickPlanners) planner_names.emplace_back(planners::to_string(p));
    sweep.add(KeyInfo{"planners", Kind::list, "", -kUnbounded, kUnbounded, false, false, planner_names,
                      "planners every cell runs, in order"},
              [](const SweepSettings& s) { return Json(s.planners); },
              [](SweepSettings& s, const Json& v) { s.planners = v.get<std::vector<std::string>>(); });
    sweep.add(KeyInfo{"grid", Kind::list, "", -kUnbounded, kUnbounded, false, false, {},
                      "swept keys, KEY=V1,V2,... or KEY=START:STOP:STEP each, first the slowest"},
              [](const SweepSettings& s) { return Json(s.grid); },
              [](SweepSettings& s, const Json& v) { s.grid = v.get<std::vector<std::string>>(); });
    sweep.check([](const SweepSettings& s, std::string* why) {
      if (s.planners.empty()) return fail(why, "planners: at least one planner");
      return true;
    });
    t.mount("sweep", &RunConfig::sweep, sweep);
    t.mount("", &RunConfig::robot, robot_kick_table());
    return t;
  }();
  return t;
}

bool sweepable(const std::string& key) {
  // scenario.planner and scenario.seed are sim's alone: a sweep runs sweep.planners and derives
  // every episode's seed from sweep.seed.
  return key != "scenario.name" && key != "scenario.planner" && key != "scenario.seed" &&
         key.rfind("sweep.", 0) != 0 && run_schema().find(key) != nullptr;
}

bool load(const Json& document, const std::vector<std::string>& sets, RunConfig* config,
          std::string* why) {
  return load_tree(run_schema(), document, sets, config, why);
}

}  // namespace stoft::config
