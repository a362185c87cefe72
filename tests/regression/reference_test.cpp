// The committed reference optimum (datasets/kicks-200-reference.json) and the in-tree L-BFGS
// plans judged against it.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "stoft/reports/problem_io.h"
#include "stoft/reports/solver_comparison.h"

namespace stoft::reports {
namespace {

const std::string kSource = STOFT_SOURCE_DIR;
// The set the planner's defaults were chosen on, and one the generator drew with another seed
// that no choice was made on (datasets/README.md).
const std::string kDataset = kSource + "/datasets/kicks-200.json";
const std::string kReference = kSource + "/datasets/kicks-200-reference.json";
const std::string kHoldout = kSource + "/datasets/kicks-holdout-200.json";
const std::string kHoldoutReference = kSource + "/datasets/kicks-holdout-200-reference.json";

// Every tenth kick of the 200: slow and fast, straight and sideways, flat and lofted.
constexpr int kSubsetStride = 10;

// How far above the reference objective an lbfgs plan of the subset may be. See
// LbfgsPlans.StayCloseToTheReferenceOnTheSubset for what was measured.
// Measured on the subset: every gap within 0.13 % (most within 1e-4, a few plans slightly
// below the reference because the constrained form holds the speed and acceleration limits at
// the samples only). 1 % is the acceptance bar.
constexpr double kObjectiveTolerance = 0.01;

struct Fixture {
  std::vector<NamedProblem> problems;
  ReferenceSet reference;
  std::map<std::string, const ReferenceEntry*> by_id;
};

Fixture load_fixture(const std::string& dataset, const std::string& reference) {
  Fixture out;
  std::string why;
  EXPECT_TRUE(load_problem_set(dataset, &out.problems, &why)) << why;
  EXPECT_TRUE(load_reference_set(reference, &out.reference, &why)) << why;
  for (const ReferenceEntry& e : out.reference.entries) out.by_id[e.id] = &e;
  return out;
}

const Fixture& fixture() {
  static const Fixture f = load_fixture(kDataset, kReference);
  return f;
}

const Fixture& holdout() {
  static const Fixture f = load_fixture(kHoldout, kHoldoutReference);
  return f;
}

// The in-tree L-BFGS plan of `problem`, its limits checked with plan_swing's own tolerances.
planners::SwingPlan expect_plan_within_limits(const NamedProblem& problem) {
  const planners::SwingPlan plan = planners::plan_swing(problem.spec, solvers::Options{});
  EXPECT_TRUE(plan.ok()) << "problem " << problem.id << ": " << plan.reason;
  const planners::Limits& limits = problem.spec.limits;
  const planners::FeasibilityTolerance tolerance;
  EXPECT_LE(plan.check.max_speed, limits.v_max * (1.0 + tolerance.speed)) << problem.id;
  EXPECT_LE(plan.check.max_accel, limits.a_max * (1.0 + tolerance.accel)) << problem.id;
  EXPECT_LE(plan.check.max_duration, limits.t_max * (1.0 + tolerance.duration)) << problem.id;
  EXPECT_GE(plan.check.min_clearance, -tolerance.clearance) << problem.id;
  EXPECT_LE(plan.check.max_hip_distance, problem.spec.workspace_radius + tolerance.workspace)
      << problem.id;
  EXPECT_GE(plan.check.min_floor_margin, -tolerance.floor) << problem.id;
  return plan;
}

TEST(ReferenceOptimum, CoversEveryProblemOfTheDataset) {
  const Fixture& f = fixture();
  ASSERT_EQ(f.reference.entries.size(), f.problems.size());
  int converged = 0;
  for (std::size_t i = 0; i < f.problems.size(); ++i) {
    const ReferenceEntry& e = f.reference.entries[i];
    EXPECT_EQ(e.id, f.problems[i].id);
    // A dataset regenerated without its reference fails here: regenerate both
    // (datasets/README.md).
    EXPECT_EQ(e.fingerprint, problem_fingerprint(f.problems[i].spec)) << "problem " << e.id;
    converged += e.converged ? 1 : 0;
  }
  // The reference is the optimum the penalty answers are judged against: it must exist for
  // nearly every problem (measured: 197 of 200 converge within every limit; Ipopt leaves
  // problems 15 and 50 at a 1e-2 violation of a sampled margin, and 74 below the floor).
  EXPECT_GE(converged, 195);
}

TEST(ReferenceOptimum, TheCommittedCommandReproducesIt) {
  const Fixture& f = fixture();
  ASSERT_FALSE(f.problems.empty());
  ReferenceSettings settings;  // the defaults `stoft dataset reference` uses
  std::string why;
  ASSERT_TRUE(settings.validate(&why)) << why;
  for (std::size_t i : {std::size_t{0}, std::size_t{1}}) {
    const ReferenceEntry fresh = solve_reference(f.problems[i], settings);
    const ReferenceEntry& committed = f.reference.entries[i];
    EXPECT_EQ(fresh.status, committed.status);
    EXPECT_EQ(fresh.extra_waypoints, committed.extra_waypoints);
    EXPECT_NEAR(fresh.objective, committed.objective, 1e-6 * committed.objective)
        << "problem " << committed.id;
  }
}

TEST(LbfgsPlans, StayCloseToTheReferenceOnTheSubset) {
  const Fixture& f = fixture();
  int checked = 0;
  for (std::size_t i = 0; i < f.problems.size(); i += kSubsetStride) {
    const NamedProblem& problem = f.problems[i];
    const auto found = f.by_id.find(problem.id);
    ASSERT_NE(found, f.by_id.end()) << problem.id;
    const ReferenceEntry& reference = *found->second;
    if (!reference.converged) continue;
    ++checked;
    // The in-tree L-BFGS with its defaults, as `stoft plan` runs it.
    const planners::SwingPlan plan = expect_plan_within_limits(problem);
    EXPECT_LE(plan.objective, reference.objective * (1.0 + kObjectiveTolerance))
        << "problem " << problem.id << ": gap " << plan.objective / reference.objective - 1.0;
  }
  // Problem 50 of the subset has no converged reference (see above).
  EXPECT_GE(checked, 200 / kSubsetStride - 1) << "the subset problems have converged references";
}

// The held-out set: same generator, another seed, nothing tuned on it. Its reference covers it
// (by fingerprint), every one of its kicks plans within the limits, and the plans sit within
// 1 % of the reference for at least 98 % of the kicks whose reference converged. A few penalty
// plans settle in another local optimum than the constrained reference (kicks-200 has two such,
// this set three, the worst 22 % dearer): the bound on the worst gap catches a plan that is not
// merely a neighbouring optimum.
TEST(HeldOutSet, ItsReferenceCoversEveryProblem) {
  const Fixture& f = holdout();
  ASSERT_EQ(f.problems.size(), 200u);
  ASSERT_EQ(f.reference.entries.size(), f.problems.size());
  int converged = 0;
  for (std::size_t i = 0; i < f.problems.size(); ++i) {
    EXPECT_EQ(f.reference.entries[i].id, f.problems[i].id);
    EXPECT_EQ(f.reference.entries[i].fingerprint, problem_fingerprint(f.problems[i].spec))
        << "problem " << f.problems[i].id;
    converged += f.reference.entries[i].converged ? 1 : 0;
  }
  EXPECT_GE(converged, 195);
}

TEST(HeldOutSet, EveryKickPlansAndNearlyAllWithinOnePercentOfTheReference) {
  const Fixture& f = holdout();
  int compared = 0, within = 0;
  double worst = 0.0;
  for (const NamedProblem& problem : f.problems) {
    const planners::SwingPlan plan = expect_plan_within_limits(problem);
    const auto found = f.by_id.find(problem.id);
    ASSERT_NE(found, f.by_id.end()) << problem.id;
    const ReferenceEntry& reference = *found->second;
    if (!reference.converged || !plan.ok()) continue;
    ++compared;
    const double gap = plan.objective / reference.objective - 1.0;
    within += gap <= kObjectiveTolerance ? 1 : 0;
    worst = std::max(worst, gap);
  }
  EXPECT_GE(compared, 195);
  EXPECT_GE(within, 0.98 * compared) << within << " of " << compared << " within 1 %";
  EXPECT_LE(worst, 0.3);
}

}  // namespace
}  // namespace stoft::reports
