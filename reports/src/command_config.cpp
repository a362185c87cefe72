#include "stoft/reports/command_config.h"

#include <functional>
#include <map>
#include <optional>

#include "stoft/config/control_tables.h"
#include "stoft/config/grid.h"
#include "stoft/config/tables.h"
#include "stoft/reports/problem_io.h"
#include "stoft/model/assets.h"
#include "stoft/model/fail.h"
#include "stoft/runtime/config_tree.h"
#include "stoft/solvers/qp.h"
#include "stoft/solvers/registry.h"

namespace stoft::reports {
namespace {

using config::Json;
using config::Kind;
using config::KeyInfo;
using config::kUnbounded;
using config::Table;

KeyInfo list_key(std::string name, std::vector<std::string> choices, std::string description) {
  return KeyInfo{std::move(name), Kind::list, "", -kUnbounded, kUnbounded, false, false,
                 std::move(choices), std::move(description)};
}

KeyInfo seed_key(std::string name, std::string description) {
  return KeyInfo{std::move(name), Kind::integer, "", 0, 9007199254740992.0, false, false, {},
                 std::move(description)};
}

// Backends listed by a list key, with the check that at least one is given.
template <class T>
void add_solvers(Table<T>* t, const std::string& name, std::vector<std::string> T::*field,
                 const std::string& description) {
  t->add(list_key(name, solvers::backend_names(), description),
         [field](const T& s) { return Json(s.*field); },
         [field](T& s, const Json& v) { s.*field = v.get<std::vector<std::string>>(); });
}

const Table<planners::SyntheticKickOptions>& synthetic_table() {
  static const Table<planners::SyntheticKickOptions> t = [] {
    using S = planners::SyntheticKickOptions;
    Table<S> t;
    t.add(seed_key("seed", "seed of the synthetic kicks (std::mt19937_64)"),
          [](const S& s) { return Json(s.seed); },
          [](S& s, const Json& v) { s.seed = v.get<std::uint64_t>(); });
    t.integer("kicks", &S::kicks, "", 1, 100'000, "number of kicks");
    t.number("restitution", &S::restitution, "", 0.0, 1.0, "true restitution alpha");
    t.number("rolling_deceleration", &S::rolling_deceleration, "m/s^2", 0.0, 100.0,
             "true rolling deceleration");
    t.number("noise", &S::noise, "m/s, m", 0.0, 10.0, "measurement noise, standard deviation");
    t.number("foot_speed_min", &S::foot_speed_min, "m/s", 0.0, 20.0, "slowest foot at impact", true);
    t.number("foot_speed_max", &S::foot_speed_max, "m/s", 0.0, 20.0, "fastest foot at impact", true);
    t.number("foot_yaw_max", &S::foot_yaw_max, "rad", 0.0, 3.14159265358979, "foot yaw either side of +x");
    t.number("ball_speed_in_max", &S::ball_speed_in_max, "m/s", 0.0, 20.0, "incoming ball speed, any direction");
    t.number("sample_period", &S::sample_period, "s", 0.0, 10.0, "ball tracker period", true);
    t.number("track_duration", &S::track_duration, "s", 0.0, 60.0, "tracked after the impact", true);
    t.check([](const S& s, std::string* why) { return s.validate(why); });
    return t;
  }();
  return t;
}

}  // namespace

const Table<CompareConfig>& compare_schema() {
  static const Table<CompareConfig> t = [] {
    Table<CompareSettings> s;
    s.text("problems", &CompareSettings::problems, "problem set (\"\": datasets/kicks-200.json under the asset root)");
    add_solvers(&s, "solvers", &CompareSettings::solvers, "backends compared (empty: every registered one)");
    s.text("reference", &CompareSettings::reference,
           "reference optima of `stoft dataset reference` (\"\": kicks-200's when present)");
    s.integer("repeats", &CompareSettings::repeats, "", 1, 100'000, "timed solves per problem and solver");
    s.text("out", &CompareSettings::out, "report folder");
    s.check([](const CompareSettings& c, std::string* why) {
      return c.out.empty() ? fail(why, "out: must name a folder") : true;
    });
    Table<CompareConfig> t;
    t.mount("compare", &CompareConfig::compare, s);
    return t;
  }();
  return t;
}

const Table<ReferenceConfig>& reference_schema() {
  static const Table<ReferenceConfig> t = [] {
    Table<ReferenceSettings> s;
    std::vector<std::string> constrained;
    for (const solvers::Backend* b : solvers::backends()) {
      if (b->handles_constraints()) constrained.emplace_back(b->name());
    }
    s.add(KeyInfo{"solver", Kind::choice, "", -kUnbounded, kUnbounded, false, false, constrained,
                  "a backend that handles constraints"},
          [](const ReferenceSettings& r) { return Json(r.solver); },
          [](ReferenceSettings& r, const Json& v) { r.solver = v.get<std::string>(); });
    s.numbers("gradient_tolerances", &ReferenceSettings::gradient_tolerances, "", 0.0, 1.0,
              "gradient tolerances tried in order until a plan converges");
    s.number("constraint_tolerance", &ReferenceSettings::constraint_tolerance, "", 0.0, 1.0,
             "constraint tolerance (normalized constraints)", true);
    s.number("relative_cost_tolerance", &ReferenceSettings::relative_cost_tolerance, "", 0.0, 1.0,
             "relative cost decrease that stops the solve", true);
    s.integer("max_iterations", &ReferenceSettings::max_iterations, "", 1, 1'000'000, "iterations per solve");
    s.integer("max_evaluations", &ReferenceSettings::max_evaluations, "", 1, 10'000'000, "evaluations per solve");
    s.check([](const ReferenceSettings& r, std::string* why) { return r.validate(why); });
    Table<ReferenceConfig> t;
    t.add(KeyInfo{"reference.problems", Kind::text, "", -kUnbounded, kUnbounded, false, false, {},
                  "problem set (\"\": datasets/kicks-200.json under the asset root)"},
          [](const ReferenceConfig& c) { return Json(c.problems); },
          [](ReferenceConfig& c, const Json& v) { c.problems = v.get<std::string>(); });
    t.mount("reference", &ReferenceConfig::reference, s);
    return t;
  }();
  return t;
}

const Table<BenchPlanConfig>& bench_plan_schema() {
  static const Table<BenchPlanConfig> t = [] {
    Table<BenchPlanSettings> s;
    s.text("problems", &BenchPlanSettings::problems, "problem set (\"\": datasets/kicks-200.json under the asset root)");
    add_solvers(&s, "solvers", &BenchPlanSettings::solvers, "backends timed, interleaved per problem");
    s.integer("repeats", &BenchPlanSettings::repeats, "", 0, 100'000,
              "solves per problem and solver (0: enough for 2000 per solver)");
    s.check([](const BenchPlanSettings& b, std::string* why) {
      return b.solvers.empty() ? fail(why, "solvers: at least one backend") : true;
    });
    Table<BenchPlanConfig> t;
    t.mount("bench", &BenchPlanConfig::bench, s);
    return t;
  }();
  return t;
}

const Table<BenchMpcConfig>& bench_mpc_schema() {
  static const Table<BenchMpcConfig> t = [] {
    using B = BenchMpcSettings;
    Table<B> s;
    s.integer("count", &B::count, "", 1, 10'000, "generated MPC states per scenario (stand, single-left/right, walk, ...)");
    s.add(seed_key("seed", "seed of the MPC state generator"), [](const B& b) { return Json(b.seed); },
          [](B& b, const Json& v) { b.seed = v.get<std::uint64_t>(); });
    s.integer("repeats", &B::repeats, "", 1, 100'000, "timed in-tree solves per QP");
    s.integer("ipopt_every", &B::ipopt_every, "", 1, 100'000,
              "Ipopt (the accuracy reference) solves every this many QPs of each set once");
    s.number("sim_seconds", &B::sim_seconds, "s", 0.0, 60.0,
             "simulated seconds of each closed-loop phase (0: generated QPs only)");
    s.add(list_key("backends", solvers::qp_backend_names(), "QP backends, the first timed against inhouse_dense"),
          [](const B& b) { return Json(b.backends); },
          [](B& b, const Json& v) { b.backends = v.get<std::vector<std::string>>(); });
    s.check([](const B& b, std::string* why) {
      if (b.backends.empty()) return fail(why, "backends: at least one QP backend");
      for (std::size_t i = 0; i < b.backends.size(); ++i) {
        for (std::size_t j = 0; j < i; ++j) {
          if (b.backends[i] == b.backends[j]) return fail(why, "backends: '" + b.backends[i] + "' listed twice");
        }
      }
      // Every phase's QPs are solved `repeats` times: at most a million timed solves per phase.
      if (static_cast<double>(b.count) * b.repeats > 1e6) {
        return fail(why, "repeats: count " + std::to_string(b.count) + " x repeats " + std::to_string(b.repeats) +
                             " is more than 1000000 solves per phase");
      }
      return true;
    });
    Table<BenchMpcConfig> t;
    t.mount("bench_mpc", &BenchMpcConfig::bench_mpc, s);
    t.mount("", &BenchMpcConfig::options, config::biped_controller_table());
    return t;
  }();
  return t;
}

const Table<KickDatasetConfig>& kick_dataset_schema() {
  static const Table<KickDatasetConfig> t = [] {
    Table<KickDatasetSettings> s;
    s.integer("count", &KickDatasetSettings::count, "", 1, 100'000, "number of problems");
    s.add(seed_key("seed", "seed of std::mt19937_64"),
          [](const KickDatasetSettings& d) { return Json(d.seed); },
          [](KickDatasetSettings& d, const Json& v) { d.seed = v.get<std::uint64_t>(); });
    Table<KickDatasetConfig> t;
    t.mount("dataset", &KickDatasetConfig::dataset, s);
    return t;
  }();
  return t;
}

const Table<CalibrateConfig>& calibrate_schema() {
  static const Table<CalibrateConfig> t = [] {
    Table<CalibrateSettings> s;
    s.text("data", &CalibrateSettings::data, "kick logs (CSV) to fit");
    s.mount("synthetic", &CalibrateSettings::synthetic, synthetic_table());
    Table<CalibrateConfig> t;
    t.mount("calibrate", &CalibrateConfig::calibrate, s);
    return t;
  }();
  return t;
}

const Table<KickReportConfig>& kick_report_schema() {
  static const Table<KickReportConfig> t = [] {
    Table<KickReportOptions> s;
    s.text("out", &KickReportOptions::out, "report folder");
    // KickReportOptions::only is the --only text (comma-separated); the tree holds the list.
    s.add(list_key("only", {"toe", "inside", "hardware"}, "experiments to run (empty: all)"),
          [](const KickReportOptions& o) {
            return o.only.empty() ? Json::array() : Json(config::split(o.only, ','));
          },
          [](KickReportOptions& o, const Json& v) {
            o.only.clear();
            for (const auto& name : v) o.only += (o.only.empty() ? "" : ",") + name.get<std::string>();
          });
    s.check([](const KickReportOptions& o, std::string* why) {
      return o.out.empty() ? fail(why, "out: must name a folder") : true;
    });
    Table<KickReportConfig> t;
    t.mount("report", &KickReportConfig::report, s);
    return t;
  }();
  return t;
}

const Table<PaperReportConfig>& paper_report_schema() {
  static const Table<PaperReportConfig> t = [] {
    Table<PaperReportOptions> s;
    s.text("out", &PaperReportOptions::out, "report folder");
    s.boolean("quick", &PaperReportOptions::quick, "the reduced study (fewer angles, trials, problems, repeats)");
    s.integer("jobs", &PaperReportOptions::jobs, "", 1, 256, "threads for the sweeps and the comparison");
    s.check([](const PaperReportOptions& o, std::string* why) { return o.validate(why); },
            {{"--out", "out"}, {"--jobs", "jobs"}});
    Table<PaperReportConfig> t;
    t.mount("report", &PaperReportConfig::report, s);
    return t;
  }();
  return t;
}

const Table<FrameGenerateConfig>& frame_generate_schema() {
  static const Table<FrameGenerateConfig> t = [] {
    using S = FrameGenerateSettings;
    using O = sim::FrameSetOptions;
    Table<S> s;
    s.integer("count", &S::count, "", 1, 100'000, "frames rendered");
    s.add(seed_key("seed", "seed of the frames' scenes"),
          [](const S& f) { return Json(f.scenes.seed); },
          [](S& f, const Json& v) { f.scenes.seed = v.get<std::uint64_t>(); });
    auto number = [&s](const char* name, double O::*field, const char* unit, double lo, double hi,
                       const char* description) {
      s.add(KeyInfo{name, Kind::number, unit, lo, hi, false, false, {}, description},
            [field](const S& f) { return Json(f.scenes.*field); },
            [field](S& f, const Json& v) { f.scenes.*field = v.get<double>(); });
    };
    number("min_distance", &O::min_distance, "m", 0.0, 10.0, "nearest ball, horizontal from the camera");
    number("max_distance", &O::max_distance, "m", 0.0, 10.0, "farthest ball, horizontal from the camera");
    number("no_ball_fraction", &O::no_ball_fraction, "", 0.0, 1.0, "share of frames without a ball");
    number("occluder_fraction", &O::occluder_fraction, "", 0.0, 1.0,
           "share of ball frames with a foot, a leg or the goal drawn before the ball");
    number("line_fraction", &O::line_fraction, "", 0.0, 1.0, "share of frames with field lines");
    number("goal_fraction", &O::goal_fraction, "", 0.0, 1.0, "share of frames with a goal in the scene");
    s.check([](const S& f, std::string* why) { return f.scenes.validate(why); });
    Table<FrameGenerateConfig> t;
    t.mount("frames", &FrameGenerateConfig::frames, s);
    return t;
  }();
  return t;
}

const Table<LabKickLogsConfig>& lab_kick_logs_schema() {
  static const Table<LabKickLogsConfig> t = [] {
    using R = sim::KickLogRecorderOptions;
    Table<R> r;
    r.number("sample_period", &R::sample_period, "s", 0.0, 10.0, "time between tracked ball positions", true);
    r.number("slip_tolerance", &R::slip_tolerance, "m/s", 0.0, 10.0,
             "speed of the ball's lowest point below which it rolls without skidding");
    r.number("ground_tolerance", &R::ground_tolerance, "m", 0.0, 1.0, "centre height above its radius that is still on the grass");
    r.number("field_half_extent", &R::field_half_extent, "m", 0.0, 1000.0, "the field's half width and length", true);
    r.number("min_track_speed", &R::min_track_speed, "m/s", 0.0, 100.0, "the track ends below this ball speed");
    r.check([](const R& o, std::string* why) { return o.validate(why); });

    using O = sim::LabKickLogOptions;
    Table<O> s;
    s.integer("count", &O::count, "", 1, 100'000, "kicks in the set");
    s.add(seed_key("seed", "seed of every draw"), [](const O& o) { return Json(o.seed); },
          [](O& o, const Json& v) { o.seed = v.get<std::uint64_t>(); });
    s.number("angle_max", &O::angle_max, "rad", 0.0, 1.5707963267948966, "goal angles drawn in [-angle_max, angle_max]");
    s.number("distance_min", &O::distance_min, "m", 0.0, 50.0, "nearest goal drawn", true);
    s.number("distance_max", &O::distance_max, "m", 0.0, 50.0, "farthest goal drawn", true);
    s.number("arrival_speed_min", &O::arrival_speed_min, "m/s", 0.0, 20.0, "slowest arrival at the goal line drawn");
    s.number("arrival_speed_max", &O::arrival_speed_max, "m/s", 0.0, 20.0, "fastest arrival at the goal line drawn");
    s.integer("max_attempts", &O::max_attempts, "", 1, 1000, "draws per kick before the set fails");
    s.integer("min_track_samples", &O::min_track_samples, "", 1, 1000, "tracked positions a kick needs");
    s.mount("base", &O::base, config::foot_kick_table());
    s.mount("recorder", &O::recorder, r);
    s.check([](const O& o, std::string* why) { return o.validate(why); });
    Table<LabKickLogsConfig> t;
    t.mount("lab_logs", &LabKickLogsConfig::lab_logs, s);
    return t;
  }();
  return t;
}

const std::vector<std::string>& command_config_names() {
  static const std::vector<std::string> names = {"compare", "reference", "bench", "dataset",
                                                 "calibrate", "report-kicks", "report-paper",
                                                 "runtime", "plan", "frames-generate",
                                                 "lab-kick-logs", "sim-locomotion", "bench-mpc"};
  return names;
}

bool describe_command(const std::string& name, std::vector<std::vector<std::string>>* rows) {
  if (name == "compare") *rows = config::describe(compare_schema(), CompareConfig{});
  else if (name == "reference") *rows = config::describe(reference_schema(), ReferenceConfig{});
  else if (name == "bench") *rows = config::describe(bench_plan_schema(), BenchPlanConfig{});
  else if (name == "dataset") *rows = config::describe(kick_dataset_schema(), KickDatasetConfig{});
  else if (name == "calibrate") *rows = config::describe(calibrate_schema(), CalibrateConfig{});
  else if (name == "report-kicks") *rows = config::describe(kick_report_schema(), KickReportConfig{});
  else if (name == "report-paper") *rows = config::describe(paper_report_schema(), PaperReportConfig{});
  else if (name == "runtime") *rows = runtime::describe_runtime();
  else if (name == "lab-kick-logs") *rows = config::describe(lab_kick_logs_schema(), LabKickLogsConfig{});
  else if (name == "bench-mpc") *rows = config::describe(bench_mpc_schema(), BenchMpcConfig{});
  else if (name == "sim-locomotion") *rows = config::describe(config::locomotion_table(), sim::LocomotionConfig{});
  else if (name == "frames-generate") *rows = config::describe(frame_generate_schema(), FrameGenerateConfig{});
  else if (name == "plan") *rows = config::describe(config::problem_table(), default_spec(planners::SwingMode::kick));
  else return false;
  return true;
}

namespace {

template <class T>
ShowStatus show(const Table<T>& table, T start, const config::Json& document, const std::vector<std::string>& sets,
                config::Json* tree, std::string* why) {
  if (!config::load_tree(table, document, sets, &start, why)) return ShowStatus::refused;
  *tree = table.to_tree(start);
  return ShowStatus::shown;
}

}  // namespace

ShowStatus show_command(const std::string& name, const config::Json& document, const std::string& base_dir,
                        const std::vector<std::string>& sets, config::Json* tree, std::string* why) {
  const config::Json& d = document;
  if (name == "compare") return show(compare_schema(), CompareConfig{}, d, sets, tree, why);
  if (name == "reference") return show(reference_schema(), ReferenceConfig{}, d, sets, tree, why);
  if (name == "bench") return show(bench_plan_schema(), BenchPlanConfig{}, d, sets, tree, why);
  if (name == "bench-mpc") return show(bench_mpc_schema(), BenchMpcConfig{}, d, sets, tree, why);
  if (name == "dataset") return show(kick_dataset_schema(), KickDatasetConfig{}, d, sets, tree, why);
  if (name == "calibrate") return show(calibrate_schema(), CalibrateConfig{}, d, sets, tree, why);
  if (name == "report-kicks") return show(kick_report_schema(), KickReportConfig{}, d, sets, tree, why);
  if (name == "report-paper") return show(paper_report_schema(), PaperReportConfig{}, d, sets, tree, why);
  if (name == "frames-generate") return show(frame_generate_schema(), FrameGenerateConfig{}, d, sets, tree, why);
  if (name == "lab-kick-logs") return show(lab_kick_logs_schema(), LabKickLogsConfig{}, d, sets, tree, why);
  if (name == "sim-locomotion") return show(config::locomotion_table(), sim::LocomotionConfig{}, d, sets, tree, why);
  if (name == "plan") {
    // A problem file as `stoft plan --problem` reads it (other_leg too), or a plan's record.
    planners::SwingSpec spec = default_spec(planners::SwingMode::kick);
    if (!d.is_null()) {
      nlohmann::json problem = nlohmann::json::parse(d.dump());
      if (problem.is_object() && problem.contains("problem") && problem.at("problem").is_object()) {
        problem = problem.at("problem");
      }
      if (!spec_from_document(problem, &spec, why)) return ShowStatus::refused;
    }
    if (!config::load_tree(config::problem_table(), nullptr, sets, &spec, why)) return ShowStatus::refused;
    *tree = config::Json::parse(problem_to_json(spec).dump());
    return ShowStatus::shown;
  }
  if (name == "runtime") {
    std::optional<runtime::RuntimeConfig> robot;
    if (document.is_null()) {
      robot = runtime::load_config(model::asset_path("runtime/config/pearl.yaml"), why, sets);
    } else {
      runtime::RuntimeConfig c;
      if (runtime::load_runtime_tree(nlohmann::json::parse(document.dump()), base_dir, sets, &c, why)) robot = c;
    }
    if (!robot) return ShowStatus::refused;
    *tree = runtime::runtime_tree(*robot);
    return ShowStatus::shown;
  }
  return ShowStatus::unknown_command;
}

}  // namespace stoft::reports
