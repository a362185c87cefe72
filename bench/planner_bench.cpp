// Micro benchmarks of the planner's inner pieces (Google Benchmark prints medians with
// --benchmark_repetitions=N --benchmark_report_aggregates_only=true). Whole-plan timing over the
// dataset is `stoft bench plan`.

#include <benchmark/benchmark.h>

#include "stoft/planners/minco.h"
#include "stoft/planners/stoft.h"
#include "stoft/planners/swing_problem.h"

namespace {

using namespace stoft::planners;

void BM_MincoGenerate(benchmark::State& state) {
  const SwingSpec spec = default_kick_spec();
  Minco minco;
  BoundaryState head, tail;
  head << spec.start.p, spec.start.v, spec.start.a;
  tail << spec.end.p, spec.end.v, spec.end.a;
  minco.setup(head, tail, {Pin::acceleration});
  Eigen::Matrix3Xd q(3, 1), w(3, 1), alpha = Eigen::Matrix3Xd::Zero(3, 1);
  q.col(0) = spec.via;
  w.col(0) = spec.via_velocity;
  Eigen::VectorXd T(2);
  T << 0.45, 0.35;
  for (auto _ : state) {
    minco.generate(q, w, alpha, T);
    benchmark::DoNotOptimize(minco.coefficients().data());
  }
}
BENCHMARK(BM_MincoGenerate);

void BM_KickCost(benchmark::State& state) {
  SwingProblem problem(default_kick_spec());
  const Eigen::VectorXd x = problem.initial_point();
  Eigen::VectorXd g(x.size());
  double f = 0.0;
  const bool with_gradient = state.range(0) != 0;
  for (auto _ : state) {
    problem.evaluate(x.data(), &f, with_gradient ? g.data() : nullptr);
    benchmark::DoNotOptimize(f);
  }
}
BENCHMARK(BM_KickCost)->Arg(0)->Arg(1);

void BM_PlanDefaultKick(benchmark::State& state) {
  const SwingSpec spec = default_kick_spec();
  for (auto _ : state) {
    SwingPlan plan = plan_swing(spec);
    benchmark::DoNotOptimize(plan.cost);
  }
}
BENCHMARK(BM_PlanDefaultKick)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
