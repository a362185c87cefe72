// --config FILE / --set KEY=VALUE on the commands beside sim and sweep (dataset kicks, bench
// plan, calibrate, compare, dataset reference, report kicks/paper, plan): the precedence
// (flags over --set over --config over the defaults), each checked against the same run given
// by flags alone; the refusal of unknown keys and wrong types (exit 2, one line naming the dotted
// key, nothing written); and the output's record of the effective configuration rerunning it.

#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "stoft/config/tables.h"
#include "stoft/reports/command_config.h"
#include "run_stoft.h"

namespace stoft::testing {
namespace {

using nlohmann::json;

json parse(const std::string& text) { return json::parse(text); }

bool exists(const std::string& path) { return std::filesystem::exists(path); }

// A refusal: exit code 2, one line on stderr that names `key`, nothing on stdout.
void expect_refused(const RunResult& r, const std::string& key) {
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_EQ(r.err_lines(), 1) << r.err;
  EXPECT_NE(r.err.find(key), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

// A small problem set for the solver commands (three problems of the committed generator).
std::string small_problem_set() {
  const std::string path = test_dir() + "/problems.json";
  const RunResult r = run_stoft({"dataset", "kicks", "--count", "3", "--out", path});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return path;
}

TEST(CommandConfig, DatasetKicksPrecedence) {
  const std::string dir = test_dir();
  const std::string file = write_file("dataset.yaml", "dataset:\n  count: 3\n  seed: 7\n");
  // The file alone, then --set over it, then a flag over both: each the same problems as the
  // flags alone give.
  struct Case {
    std::vector<std::string> config;
    std::vector<std::string> flags;
  };
  const Case cases[] = {
      {{"--config", file}, {"--count", "3", "--seed", "7"}},
      {{"--config", file, "--set", "dataset.count=4"}, {"--count", "4", "--seed", "7"}},
      {{"--config", file, "--set", "dataset.count=4", "--count", "2"}, {"--count", "2", "--seed", "7"}},
      {{"--set", "dataset.seed=9"}, {"--count", "200", "--seed", "9"}},
  };
  for (const Case& c : cases) {
    std::vector<std::string> a = {"dataset", "kicks", "--out", dir + "/a.json"};
    a.insert(a.end(), c.config.begin(), c.config.end());
    std::vector<std::string> b = {"dataset", "kicks", "--out", dir + "/b.json"};
    b.insert(b.end(), c.flags.begin(), c.flags.end());
    ASSERT_EQ(run_stoft(a).exit_code, 0);
    ASSERT_EQ(run_stoft(b).exit_code, 0);
    const json configured = parse(read_file(dir + "/a.json"));
    const json plain = parse(read_file(dir + "/b.json"));
    EXPECT_EQ(configured.at("problems"), plain.at("problems"));
    EXPECT_EQ(configured.at("count"), plain.at("count"));
    EXPECT_EQ(configured.at("seed"), plain.at("seed"));
    // The record holds the effective values, flags included, and the flags alone record the
    // same tree.
    EXPECT_EQ(configured.at("config").at("dataset").at("count"), plain.at("count"));
    EXPECT_EQ(configured.at("config").at("dataset").at("seed"), plain.at("seed"));
    EXPECT_EQ(plain.at("config"), configured.at("config"));
  }
  // The output reruns itself.
  ASSERT_EQ(run_stoft({"dataset", "kicks", "--config", file, "--out", dir + "/a.json"}).exit_code, 0);
  ASSERT_EQ(run_stoft({"dataset", "kicks", "--config", dir + "/a.json", "--out", dir + "/c.json"}).exit_code, 0);
  EXPECT_EQ(read_file(dir + "/a.json"), read_file(dir + "/c.json"));
}

TEST(CommandConfig, DatasetKicksRefusals) {
  const std::string out = test_dir() + "/x.json";
  expect_refused(run_stoft({"dataset", "kicks", "--set", "dataset.cuont=4", "--out", out}), "dataset.cuont");
  expect_refused(run_stoft({"dataset", "kicks", "--set", "dataset.count=many", "--out", out}), "dataset.count");
  expect_refused(run_stoft({"dataset", "kicks", "--set", "dataset.count=0", "--out", out}), "dataset.count");
  const std::string file = write_file("bad.yaml", "dataset:\n  seed: true\n");
  expect_refused(run_stoft({"dataset", "kicks", "--config", file, "--out", out}), "dataset.seed");
  EXPECT_FALSE(exists(out));
}

TEST(CommandConfig, BenchPlanPrecedenceAndRecord) {
  const std::string problems = small_problem_set();
  const std::string file = write_file("bench.yaml", "bench:\n  repeats: 2\n  solvers: [lbfgs]\n");
  auto repeats = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = {"bench", "plan", "--problems", problems};
    a.insert(a.end(), extra.begin(), extra.end());
    const RunResult r = run_stoft(a);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.exit_code == 0 ? parse(r.out) : json();
  };
  EXPECT_EQ(repeats({"--config", file}).at("repeats"), 2);
  EXPECT_EQ(repeats({"--config", file, "--set", "bench.repeats=3"}).at("repeats"), 3);
  const json flagged = repeats({"--config", file, "--set", "bench.repeats=3", "--repeats", "4"});
  EXPECT_EQ(flagged.at("repeats"), 4);
  EXPECT_EQ(flagged.at("config").at("bench").at("repeats"), 4);
  EXPECT_EQ(flagged.at("config").at("bench").at("problems"), problems);
  // Without --config/--set the record holds the defaults and the flags.
  const json plain = repeats({"--repeats", "2"});
  EXPECT_EQ(plain.at("config").at("bench").at("repeats"), 2);
  EXPECT_EQ(plain.at("config").at("bench").at("solvers"), json::array({"lbfgs"}));
  expect_refused(run_stoft({"bench", "plan", "--set", "bench.solvers=lbfgs;simplex"}), "bench.solvers");
  expect_refused(run_stoft({"bench", "plan", "--set", "bench.repeat=3"}), "bench.repeat");
}

TEST(CommandConfig, CalibratePrecedenceAndRecord) {
  const std::string dir = test_dir();
  // Synthetic logs: the tree's values give the same file as the flags.
  const std::string file =
      write_file("cal.yaml", "calibrate:\n  synthetic:\n    kicks: 5\n    seed: 3\n    restitution: 0.6\n");
  ASSERT_EQ(run_stoft({"calibrate", "--generate", dir + "/a.csv", "--config", file}).exit_code, 0);
  ASSERT_EQ(run_stoft({"calibrate", "--generate", dir + "/b.csv", "--kicks", "5", "--seed", "3",
                       "--alpha", "0.6"}).exit_code, 0);
  EXPECT_EQ(read_file(dir + "/a.csv"), read_file(dir + "/b.csv"));
  ASSERT_EQ(run_stoft({"calibrate", "--generate", dir + "/a.csv", "--config", file, "--set",
                       "calibrate.synthetic.kicks=6", "--seed", "4"}).exit_code, 0);
  ASSERT_EQ(run_stoft({"calibrate", "--generate", dir + "/b.csv", "--kicks", "6", "--seed", "4",
                       "--alpha", "0.6"}).exit_code, 0);
  EXPECT_EQ(read_file(dir + "/a.csv"), read_file(dir + "/b.csv"));

  // The fit: the data file from the tree is the --data file; the JSON records the tree.
  const RunResult configured = run_stoft({"calibrate", "--set", "calibrate.data=" + dir + "/b.csv"});
  const RunResult plain = run_stoft({"calibrate", "--data", dir + "/b.csv"});
  ASSERT_EQ(configured.exit_code, 0) << configured.err;
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const json c = parse(configured.out), p = parse(plain.out);
  EXPECT_EQ(c.at("alpha"), p.at("alpha"));
  EXPECT_EQ(c.at("kicks"), 6);
  EXPECT_EQ(c.at("config").at("calibrate").at("data"), dir + "/b.csv");
  EXPECT_EQ(p.at("config"), c.at("config"));  // the flag's run records the same tree

  expect_refused(run_stoft({"calibrate", "--generate", dir + "/x.csv", "--set",
                            "calibrate.synthetic.noise=-1"}), "calibrate.synthetic.noise");
  expect_refused(run_stoft({"calibrate", "--set", "calibrate.alpha=0.5"}), "calibrate.alpha");
  EXPECT_FALSE(exists(dir + "/x.csv"));
}

TEST(CommandConfig, ComparePrecedenceAndRecord) {
  const std::string problems = small_problem_set();
  const std::string dir = test_dir();
  const std::string file = write_file(
      "compare.yaml", "compare:\n  solvers: [lbfgs, nlopt]\n  repeats: 2\n  problems: " + problems + "\n");
  const RunResult r = run_stoft({"compare", "--config", file, "--set", "compare.repeats=1",
                                 "--solvers", "lbfgs", "--out", dir + "/cmp"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json recorded = parse(read_file(dir + "/cmp/config.json"));
  EXPECT_EQ(recorded.at("compare").at("solvers"), json::array({"lbfgs"}));  // the flag
  EXPECT_EQ(recorded.at("compare").at("repeats"), 1);                        // --set
  EXPECT_EQ(recorded.at("compare").at("problems"), problems);                // the file
  // The CSV has one row per problem and solver: 3 problems, the flag's one solver.
  const std::string csv = read_file(dir + "/cmp/solver-comparison.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 3);
  ASSERT_EQ(run_stoft({"compare", "--problems", problems, "--solvers", "lbfgs", "--repeats", "1",
                       "--out", dir + "/plain"}).exit_code, 0);
  // The flags alone record their tree too (the problems as given, the flag's one solver).
  const json plain = parse(read_file(dir + "/plain/config.json"));
  EXPECT_EQ(plain.at("compare").at("solvers"), json::array({"lbfgs"}));
  EXPECT_EQ(plain.at("compare").at("problems"), problems);

  expect_refused(run_stoft({"compare", "--set", "compare.repeats=0", "--out", dir + "/bad"}),
                 "compare.repeats");
  expect_refused(run_stoft({"compare", "--set", "compare.solver=lbfgs", "--out", dir + "/bad"}),
                 "compare.solver");
  EXPECT_FALSE(exists(dir + "/bad"));
}

TEST(CommandConfig, DatasetReferencePrecedenceAndRefusals) {
  const std::string problems = small_problem_set();
  const std::string other = test_dir() + "/one.json";
  ASSERT_EQ(run_stoft({"dataset", "kicks", "--count", "1", "--seed", "5", "--out", other}).exit_code, 0);
  const std::string out = test_dir() + "/ref.json";
  const std::string file = write_file("ref.yaml", "reference:\n  solver: nlopt-slsqp\n  max_iterations: 1000\n");
  ASSERT_EQ(run_stoft({"dataset", "reference", "--config", file, "--set",
                       "reference.problems=" + problems, "--set", "reference.max_iterations=2000",
                       "--problems", other, "--out", out})
                .exit_code, 0);
  const json ref = parse(read_file(out));
  EXPECT_EQ(ref.at("count"), 1);  // the flag's set, not --set's
  EXPECT_EQ(ref.at("settings").at("max_iterations"), 2000);   // --set over the file
  EXPECT_EQ(ref.at("settings").at("solver"), "nlopt-slsqp");  // the file over the default
  expect_refused(run_stoft({"dataset", "reference", "--set", "reference.solver=lbfgs", "--out", out}),
                 "reference.solver");
  expect_refused(run_stoft({"dataset", "reference", "--set", "reference.max_iterations=0", "--out", out}),
                 "reference.max_iterations");
}

TEST(CommandConfig, ReportRefusals) {
  const std::string dir = test_dir();
  expect_refused(run_stoft({"report", "kicks", "--set", "report.only=toe;volley", "--out", dir + "/k"}),
                 "report.only");
  expect_refused(run_stoft({"report", "kicks", "--set", "report.quick=true", "--out", dir + "/k"}),
                 "report.quick");
  expect_refused(run_stoft({"report", "paper", "--set", "report.jobs=0", "--out", dir + "/p"}),
                 "report.jobs");
  expect_refused(run_stoft({"report", "paper", "--set", "report.quick=often", "--out", dir + "/p"}),
                 "report.quick");
  const std::string file = write_file("paper.yaml", "report:\n  out: ''\n");
  expect_refused(run_stoft({"report", "paper", "--config", file}), "report.out");
  EXPECT_FALSE(exists(dir + "/k"));
  EXPECT_FALSE(exists(dir + "/p"));
}

TEST(CommandConfig, PlanConfigIsItsProblemFile) {
  const std::string file = write_file("plan.yaml", "rho: 3000\nlimits:\n  v_max: 4.5\n");
  const RunResult r = run_stoft({"plan", "--config", file, "--set", "rho=2500", "--v-max", "4.8"});
  ASSERT_LE(r.exit_code, 1) << r.err;
  const json out = parse(r.out);
  EXPECT_EQ(out.at("problem").at("rho"), 2500.0);                 // --set over the file
  EXPECT_EQ(out.at("problem").at("limits").at("v_max"), 4.8);     // the flag over both
  // The plan's own output reruns it: the same problem.
  const std::string record = write_file("plan-out.json", r.out);
  const RunResult again = run_stoft({"plan", "--config", record});
  ASSERT_LE(again.exit_code, 1) << again.err;
  EXPECT_EQ(parse(again.out).at("problem"), out.at("problem"));
  expect_refused(run_stoft({"plan", "--config", file, "--problem", file}), "--config");
  expect_refused(run_stoft({"plan", "--config", write_file("bad.yaml", "rhoo: 3\n")}), "rhoo");
}

TEST(CommandConfig, SchemaListsEveryCommandsTree) {
  for (const char* command : {"compare", "reference", "bench", "dataset", "calibrate", "report-kicks",
                              "report-paper", "runtime", "sim-locomotion", "bench-mpc"}) {
    const RunResult r = run_stoft({"config", "schema", "--command", command, "--format", "tsv"});
    ASSERT_EQ(r.exit_code, 0) << command << ": " << r.err;
    EXPECT_GT(std::count(r.out.begin(), r.out.end(), '\n'), 1) << command;
  }
  const RunResult dataset = run_stoft({"config", "schema", "--command", "dataset", "--format", "tsv"});
  EXPECT_NE(dataset.out.find("dataset.count\tinteger\t\t200\t"), std::string::npos) << dataset.out;
  expect_refused(run_stoft({"config", "schema", "--command", "volley"}), "--command");
  const RunResult reference = run_stoft({"config", "schema", "--command", "reference", "--format", "tsv"});
  EXPECT_NE(reference.out.find("reference.gradient_tolerances\tnumbers\t\t1e-10 1e-09 1e-08 1e-07\t[0, 1]\t"),
            std::string::npos)
      << reference.out;
  const RunResult runtime = run_stoft({"config", "schema", "--command", "runtime", "--format", "tsv"});
  EXPECT_NE(runtime.out.find("runtime.safety.watchdog_ms\tnumber\tms\trequired\t(0, 500]\t"), std::string::npos)
      << runtime.out;
  EXPECT_NE(runtime.out.find("runtime.joints.left_knee.ranges.kp\tnumbers[2]\tN m/rad\trequired\t"),
            std::string::npos);
  EXPECT_NE(runtime.out.find("\nmpc.mu\tnumber\t"), std::string::npos);
}

// `config show --command NAME` prints that command's effective tree (defaults, the file, --set),
// the same one the command itself records; an unknown key's hint names the command's tree.
TEST(CommandConfig, ShowPrintsAnyCommandsEffectiveTree) {
  const RunResult bench = run_stoft({"config", "show", "--command", "bench-mpc", "--set", "bench_mpc.count=4"});
  ASSERT_EQ(bench.exit_code, 0) << bench.err;
  const json b = parse(bench.out);
  EXPECT_EQ(b.at("bench_mpc").at("count"), 4);
  EXPECT_EQ(b.at("mpc").at("qp").at("backend"), "inhouse");
  EXPECT_EQ(b, reports::bench_mpc_schema().to_tree([] {
    reports::BenchMpcConfig c;
    c.bench_mpc.count = 4;
    return c;
  }()));
  const std::string file = write_file("walk.yaml", "command:\n  vx: 0.4\npush: {force: 50, duration: 0.1, period: 2}\n");
  const RunResult walk = run_stoft({"config", "show", "--command", "sim-locomotion", "--config", file});
  ASSERT_EQ(walk.exit_code, 0) << walk.err;
  EXPECT_EQ(parse(walk.out).at("command").at("vx"), 0.4);
  EXPECT_EQ(parse(walk.out).at("push").at("period"), 2.0);
  // The runtime's tree needs the robot's file: the committed one by default.
  const RunResult runtime = run_stoft({"config", "show", "--command", "runtime", "--set", "runtime.safety.watchdog_ms=4"});
  ASSERT_EQ(runtime.exit_code, 0) << runtime.err;
  EXPECT_EQ(parse(runtime.out).at("runtime").at("safety").at("watchdog_ms"), 4.0);
  EXPECT_EQ(parse(runtime.out).at("runtime").at("loop").at("rate_hz"), 1000.0);

  // plan's tree is the problem `stoft plan` echoes for the same settings.
  const RunResult shown = run_stoft({"config", "show", "--command", "plan", "--set", "rho=123"});
  ASSERT_EQ(shown.exit_code, 0) << shown.err;
  const RunResult planned = run_stoft({"plan", "--set", "rho=123"});
  ASSERT_LE(planned.exit_code, 1) << planned.err;
  EXPECT_EQ(parse(shown.out), parse(planned.out).at("problem"));
  EXPECT_EQ(parse(shown.out).at("rho"), 123.0);

  expect_refused(run_stoft({"config", "show", "--command", "volley"}), "--command");
  const RunResult unknown = run_stoft({"config", "show", "--command", "sim-locomotion", "--set", "command.vq=1"});
  expect_refused(unknown, "command.vq: unknown key (see `stoft config schema --command sim-locomotion`)");
  expect_refused(run_stoft({"bench", "mpc", "--set", "bench_mpc.cont=1"}), "(see `stoft config schema --command bench-mpc`)");
  expect_refused(run_stoft({"sim", "--scenario", "walk", "--set", "command.vq=1"}),
                 "(see `stoft config schema --command sim-locomotion`)");
}

// report runtime's --set is stoft-runtime's: a bad key or value is refused by its name before
// any run starts or its folder is made.
TEST(CommandConfig, ReportRuntimeRefusesABadSetBeforeWriting) {
  const std::string out = test_dir() + "/runtime-report";
  std::filesystem::remove_all(out);
  expect_refused(run_stoft({"report", "runtime", "--set", "runtime.loop.rate_hzz=500", "--out", out}),
                 "runtime.loop.rate_hzz: unknown key");
  expect_refused(run_stoft({"report", "runtime", "--set", "runtime.loop.rate_hz=5", "--out", out}),
                 "runtime.loop.rate_hz: must be in [100, 4000]");
  EXPECT_FALSE(exists(out));
}

// reference.gradient_tolerances, a list of numbers: a file's list and --set's "A,B,..." land
// on the ladder in order, an entry out of range or not a number is refused by the key.
TEST(CommandConfig, GradientTolerancesAreAListOfNumbers) {
  const auto& table = reports::reference_schema();
  reports::ReferenceConfig c;
  std::string why;
  const config::Json file = {{"reference", {{"gradient_tolerances", {1e-9, 1e-8}}}}};
  ASSERT_TRUE(config::load_tree(table, file, {}, &c, &why)) << why;
  EXPECT_EQ(c.reference.gradient_tolerances, (std::vector<double>{1e-9, 1e-8}));
  ASSERT_TRUE(config::load_tree(table, file, {"reference.gradient_tolerances=1e-6,1e-7,1e-8"}, &c, &why)) << why;
  EXPECT_EQ(c.reference.gradient_tolerances, (std::vector<double>{1e-6, 1e-7, 1e-8}));
  EXPECT_EQ(table.to_tree(c).at("reference").at("gradient_tolerances"), config::Json({1e-6, 1e-7, 1e-8}));
  EXPECT_FALSE(config::load_tree(table, nullptr, {"reference.gradient_tolerances=1e-8,2"}, &c, &why));
  EXPECT_EQ(why, "reference.gradient_tolerances: must be in [0, 1], got [1e-08,2.0]");
  EXPECT_FALSE(config::load_tree(table, nullptr, {"reference.gradient_tolerances=1e-8;1e-7"}, &c, &why));
  EXPECT_EQ(why, "--set reference.gradient_tolerances: expected A,B,... (finite numbers), got '1e-8;1e-7'");
  EXPECT_FALSE(config::load_tree(table, config::Json{{"reference.gradient_tolerances", config::Json::array()}}, {},
                                 &c, &why));
  EXPECT_EQ(why, "reference.gradient_tolerances: expected a list of finite numbers, got []");
  EXPECT_EQ(c.reference.gradient_tolerances, (std::vector<double>{1e-6, 1e-7, 1e-8}));  // unchanged
}

// Every key of a command's tree reads back what it wrote: the defaults' tree loads onto a
// default struct unchanged, and each key alone refuses a value of the wrong type by name.
template <class T>
void expect_round_trip(const config::Table<T>& table) {
  const T defaults{};
  const config::Json tree = table.to_tree(defaults);
  T loaded{};
  std::string why;
  ASSERT_TRUE(config::load_tree(table, tree, {}, &loaded, &why)) << why;
  EXPECT_EQ(table.to_tree(loaded), tree);
  for (const auto& key : table.keys()) {
    T probe{};
    const config::Json wrong = key.info.kind == config::Kind::boolean ? config::Json("yes") : config::Json(true);
    EXPECT_FALSE(config::load_tree(table, config::Json{{key.info.name, wrong}}, {}, &probe, &why))
        << key.info.name;
    EXPECT_EQ(why.rfind(key.info.name + ":", 0), 0u) << why;
  }
}

TEST(CommandConfig, EveryKeyRoundTrips) {
  expect_round_trip(reports::compare_schema());
  expect_round_trip(reports::reference_schema());
  expect_round_trip(reports::bench_plan_schema());
  expect_round_trip(reports::kick_dataset_schema());
  expect_round_trip(reports::calibrate_schema());
  expect_round_trip(reports::kick_report_schema());
  expect_round_trip(reports::paper_report_schema());
  expect_round_trip(reports::frame_generate_schema());
  expect_round_trip(reports::lab_kick_logs_schema());
  expect_round_trip(reports::bench_mpc_schema());
  expect_round_trip(config::locomotion_table());
}

}  // namespace
}  // namespace stoft::testing
