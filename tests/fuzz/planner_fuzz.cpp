// Random kick and walk specs through plan_swing, each returned plan re-checked by an evaluation
// of its own: the pieces' polynomials at check_samples + 1 points each (Horner, independent of
// Trajectory and of the planner's check), distances to the capsules by a point-segment formula
// of its own.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include <time.h>

#include <nlohmann/json.hpp>

#include "fuzz.h"
#include "stoft/reports/problem_io.h"
#include "stoft/planners/stoft.h"
#include "stoft/solvers/registry.h"
#include "common/random.h"

namespace stoft::fuzz {
namespace {

using planners::Capsule;
using planners::SwingPlan;
using planners::SwingSpec;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

class Draw {
 public:
  explicit Draw(std::uint64_t seed) : rng_(seed) {}
  double uniform(double lo, double hi) { return test::uniform(rng_, lo, hi); }
  double log_uniform(double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
  int integer(int lo, int hi) { return lo + static_cast<int>(rng_() % std::uint64_t(hi - lo + 1)); }
  Eigen::Vector3d direction() {
    Eigen::Vector3d v;
    do {
      v = Eigen::Vector3d(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
    } while (v.norm() < 1e-3 || v.norm() > 1.0);
    return v.normalized();
  }
  // A value no limit expects: non-finite, huge, tiny, zero or negative.
  double wild() {
    static constexpr double kValues[] = {kNan, kInf, -kInf, 0.0, -1.0, 1e-300, 4.9e-324,
                                         1e300, 1.7976931348623157e308, -1e-12, 1e12, 1e20};
    return kValues[integer(0, static_cast<int>(std::size(kValues)) - 1)];
  }

 private:
  std::mt19937_64 rng_;
};

// A point inside the workspace sphere, above the floor (when `inside`), or anywhere near it.
Eigen::Vector3d point(Draw& d, const SwingSpec& s, bool inside) {
  for (int tries = 0; tries < 100; ++tries) {
    const Eigen::Vector3d p =
        s.hip_center + d.direction() * s.workspace_radius * (inside ? d.uniform(0.3, 1.0)
                                                                    : d.uniform(0.0, 1.4));
    if (!inside || p.z() >= s.floor_height) return p;
  }
  return s.start.p;
}

SwingSpec random_spec(Draw& d) {
  const bool walk = d.chance(0.15);
  SwingSpec s = walk ? planners::default_walk_spec(Eigen::Vector3d(d.uniform(-0.3, 0.4),
                                                                   d.uniform(-0.2, 0.2), 0.0),
                                                   d.uniform(0.0, 0.15))
                     : planners::default_kick_spec();
  const bool inside = d.chance(0.8);
  // Kick point and velocity: anywhere in reach (or beyond), at any speed up to the limit.
  if (d.chance(0.7)) s.via = point(d, s, inside);
  if (!walk) s.via_velocity = d.direction() * s.limits.v_max * d.uniform(0.0, 1.05);
  if (d.chance(0.3)) s.start.p = point(d, s, inside);
  if (d.chance(0.3)) s.end.p = point(d, s, inside);
  if (d.chance(0.1)) s.start.v = d.direction() * d.uniform(0.0, 2.0);
  if (d.chance(0.1)) s.end.a = d.direction() * d.uniform(0.0, 10.0);
  // Degenerate points: all three together, or the kick point on the start or the floor.
  if (d.chance(0.03)) s.via = s.start.p;
  if (d.chance(0.03)) s.end.p = s.start.p;
  if (d.chance(0.02)) s.via = s.end.p = s.start.p;
  if (d.chance(0.02)) s.via.z() = s.floor_height;
  if (d.chance(0.02)) s.via_velocity *= 1e-12;
  // Extreme limits and weights, log-uniform over many decades.
  if (d.chance(0.2)) s.limits.v_max = d.log_uniform(1e-3, 1e3);
  if (d.chance(0.2)) s.limits.a_max = d.log_uniform(1e-3, 1e6);
  if (d.chance(0.2)) s.limits.t_max = d.log_uniform(1e-5, 1e3);
  if (d.chance(0.1)) s.rho = d.chance(0.2) ? 0.0 : d.log_uniform(1e-6, 1e14);
  for (double* w : {&s.weights.time_bound, &s.weights.velocity, &s.weights.acceleration,
                    &s.weights.collision, &s.weights.workspace, &s.weights.floor}) {
    if (d.chance(0.05)) *w = d.chance(0.2) ? 0.0 : d.log_uniform(1e-6, 1e14);
  }
  if (d.chance(0.05)) s.penalty_smoothing = d.log_uniform(1e-8, 10.0);
  if (d.chance(0.05)) s.penalty_growth = d.log_uniform(0.5, 1e4);
  if (d.chance(0.05)) s.penalty_rounds = d.integer(0, 25);
  if (d.chance(0.1)) s.samples_per_piece = d.integer(1, 1100);
  if (d.chance(0.1)) s.extra_waypoints = d.integer(0, 5);
  if (d.chance(0.1)) s.max_extra_waypoints = d.integer(0, 5);
  if (d.chance(0.05)) s.penalty_shape = planners::PenaltyShape::cubic;
  if (d.chance(0.05)) s.floor_height = -kInf;
  if (d.chance(0.03)) s.other_leg.clear();
  if (d.chance(0.03) && !s.other_leg.empty()) s.other_leg[0].b = s.other_leg[0].a;  // a sphere
  if (d.chance(0.03)) s.foot_radius = d.uniform(0.0, 0.2);
  // One field made wild: non-finite, zero, negative, huge or tiny.
  if (d.chance(0.08)) {
    double* fields[] = {&s.limits.v_max, &s.limits.a_max, &s.limits.t_max, &s.rho,
                        &s.weights.velocity, &s.foot_radius, &s.workspace_radius,
                        &s.floor_height, &s.penalty_smoothing, &s.penalty_growth,
                        &s.via.x(), &s.via_velocity.y(), &s.start.p.z(), &s.end.v.x(),
                        &s.hip_center.x()};
    *fields[d.integer(0, static_cast<int>(std::size(fields)) - 1)] = d.wild();
  }
  return s;
}

// Own point-to-segment distance (the core of a capsule).
double core_distance(const Capsule& c, const Eigen::Vector3d& p) {
  const Eigen::Vector3d ab = c.b - c.a, ap = p - c.a;
  const double len2 = ab.squaredNorm();
  double u = len2 > 0.0 ? ap.dot(ab) / len2 : 0.0;
  u = u < 0.0 ? 0.0 : (u > 1.0 ? 1.0 : u);
  return (ap - u * ab).norm();
}

struct Dense {
  double speed = 0, accel = 0, hip = 0;
  double clearance = kInf, floor_margin = kInf;
  double seg0 = 0, seg1 = 0;
  bool finite = true;
  double pin_error = 0;  // the largest miss of a pinned state, relative
};

Dense dense_check(const SwingSpec& s, const SwingPlan& plan, int samples) {
  Dense out;
  const auto& pieces = plan.trajectory.pieces();
  const auto& T = plan.trajectory.durations();
  const int n = static_cast<int>(T.size());
  const int impact_piece = n / 2 - 1;  // two segments of n / 2 pieces each
  auto miss = [&](const Eigen::Vector3d& got, const Eigen::Vector3d& want) {
    out.pin_error = std::max(out.pin_error, (got - want).norm() / std::max(1.0, want.norm()));
  };
  for (int i = 0; i < n; ++i) {
    (i < n / 2 ? out.seg0 : out.seg1) += T[static_cast<size_t>(i)];
    for (int j = 0; j <= samples; ++j) {
      const double t = T[static_cast<size_t>(i)] * j / samples;
      Eigen::Vector3d p, v, a;
      for (int d = 0; d < 3; ++d) {
        const auto& c = pieces[static_cast<size_t>(i)];
        p[d] = ((((c(d, 5) * t + c(d, 4)) * t + c(d, 3)) * t + c(d, 2)) * t + c(d, 1)) * t + c(d, 0);
        v[d] = (((5 * c(d, 5) * t + 4 * c(d, 4)) * t + 3 * c(d, 3)) * t + 2 * c(d, 2)) * t + c(d, 1);
        a[d] = ((20 * c(d, 5) * t + 12 * c(d, 4)) * t + 6 * c(d, 3)) * t + 2 * c(d, 2);
      }
      if (!p.allFinite() || !v.allFinite() || !a.allFinite()) out.finite = false;
      out.speed = std::max(out.speed, v.norm());
      out.accel = std::max(out.accel, a.norm());
      out.hip = std::max(out.hip, (p - s.hip_center).norm());
      out.floor_margin = std::min(out.floor_margin, p.z() - s.floor_height);
      for (const Capsule& c : s.other_leg) {
        out.clearance = std::min(out.clearance, core_distance(c, p) - c.radius - s.foot_radius);
      }
      if (i == 0 && j == 0) {
        miss(p, s.start.p);
        miss(v, s.start.v);
      }
      if (i == impact_piece && j == samples) {
        miss(p, s.via);
        if (s.mode == planners::SwingMode::kick) miss(v, s.via_velocity);
      }
      if (i == n - 1 && j == samples) {
        miss(p, s.end.p);
        miss(v, s.end.v);
      }
    }
  }
  return out;
}

bool finite_plan(const SwingSpec& s, const SwingPlan& p) {
  const auto& c = p.check;
  bool ok = std::isfinite(p.cost) && std::isfinite(p.objective) && std::isfinite(p.impact_time) &&
            std::isfinite(p.swing_time) && std::isfinite(c.max_speed) &&
            std::isfinite(c.max_accel) && std::isfinite(c.max_hip_distance) &&
            std::isfinite(c.max_duration) && std::isfinite(c.backswing);
  ok = ok && (s.other_leg.empty() || std::isfinite(c.min_clearance));
  ok = ok && (!std::isfinite(s.floor_height) || std::isfinite(c.min_floor_margin));
  for (double t : p.durations) ok = ok && std::isfinite(t);
  for (const auto& piece : p.trajectory.pieces()) ok = ok && piece.allFinite();
  return ok && p.trajectory.piece_count() > 0;
}

// Relative and absolute slack for rounding between the two evaluations.
bool within(double value, double bound) {
  if (std::isinf(bound)) return bound > 0.0 || value == bound;
  return value <= bound + 1e-9 * std::max(1.0, std::abs(bound));
}

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

PlannerFuzzCounts fuzz_planner(const PlannerFuzzOptions& options) {
  PlannerFuzzCounts counts;
  Draw d(options.seed);
  const planners::FeasibilityTolerance tol;
  auto note = [&](const std::string& what, const SwingSpec& spec, const std::string& solver) {
    if (static_cast<int>(counts.examples.size()) >= options.keep_examples) return;
    counts.examples.push_back(what + " (solver " + solver + "): " +
                              reports::problem_to_json(spec).dump());
  };
  for (long k = 0; k < options.count; ++k) {
    const SwingSpec spec = random_spec(d);
    solvers::Options so;
    so.backend = options.solvers.front();
    if (options.solvers.size() > 1 && d.chance(0.1)) {
      so.backend = options.solvers[static_cast<size_t>(
          d.integer(1, static_cast<int>(options.solvers.size()) - 1))];
    }
    so.time_limit_s = options.time_limit_s;
    ++counts.specs;
    SwingPlan plan;
    const auto begin = std::chrono::steady_clock::now();
    const double cpu_begin = thread_cpu_seconds();
    try {
      plan = planners::plan_swing(spec, so);
    } catch (...) {
      ++counts.exceptions;
      note("plan_swing threw", spec, so.backend);
      continue;
    }
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    const double cpu = thread_cpu_seconds() - cpu_begin;
    const solvers::Backend* backend = solvers::find_backend(so.backend);
    if (backend != nullptr && backend->handles_constraints()) {
      counts.worst_time_constrained_s = std::max(counts.worst_time_constrained_s, elapsed);
      if (elapsed > options.time_limit_s + options.budget_slack_s) ++counts.over_time_constrained;
    } else {
      counts.worst_time_s = std::max(counts.worst_time_s, elapsed);
      counts.worst_cpu_time_s = std::max(counts.worst_cpu_time_s, cpu);
      if (cpu > options.time_limit_s + options.budget_slack_s) ++counts.over_time_cpu;
      if (elapsed > options.time_limit_s + options.budget_slack_s) {
        ++counts.over_time;
        note("over time (" + std::to_string(elapsed) + " s)", spec, so.backend);
      }
    }
    ++counts.by_status[static_cast<int>(plan.status)];
    if (plan.status == planners::PlanStatus::invalid_input) continue;
    if (!plan.ok()) {
      // The reason up to its first number or colon: the kind, not the figures.
      const std::string& why = plan.reason;
      const std::size_t cut = std::min(why.find_first_of("0123456789:("), std::size_t{48});
      ++counts.reasons[std::string(planners::to_string(plan.status)) + ": " + why.substr(0, cut)];
    }
    const bool finite = finite_plan(spec, plan);
    if (!finite) {
      if (plan.ok()) {
        ++counts.non_finite_ok;
        note("non-finite ok plan", spec, so.backend);
      } else if (plan.status == planners::PlanStatus::failed) {
        ++counts.non_finite_failed;
        note("non-finite failed plan (" + plan.reason + ")", spec, so.backend);
      } else {
        ++counts.non_finite_other;
        note("non-finite infeasible plan", spec, so.backend);
      }
      continue;
    }
    const Dense dense = dense_check(spec, plan, options.check_samples);
    const auto& c = plan.check;
    // The plan's figures must bound what the dense evaluation sees.
    const bool conservative =
        dense.finite && within(dense.speed, c.max_speed) && within(dense.accel, c.max_accel) &&
        within(dense.hip, c.max_hip_distance) && within(-dense.clearance, -c.min_clearance) &&
        within(-dense.floor_margin, -c.min_floor_margin) &&
        within(std::max(dense.seg0, dense.seg1), c.max_duration);
    if (!conservative && plan.status != planners::PlanStatus::failed) {
      ++counts.check_not_conservative;
      std::ostringstream m;
      m << "check not conservative: speed " << dense.speed << " vs " << c.max_speed << ", accel "
        << dense.accel << " vs " << c.max_accel << ", hip " << dense.hip << " vs "
        << c.max_hip_distance << ", clearance " << dense.clearance << " vs " << c.min_clearance
        << ", floor " << dense.floor_margin << " vs " << c.min_floor_margin;
      note(m.str(), spec, so.backend);
    }
    if (!plan.ok()) continue;
    const auto& L = spec.limits;
    const bool holds =
        dense.finite && within(dense.speed, L.v_max * (1 + tol.speed)) &&
        within(dense.accel, L.a_max * (1 + tol.accel)) &&
        within(std::max(dense.seg0, dense.seg1), L.t_max * (1 + tol.duration)) &&
        within(-dense.clearance, tol.clearance) &&
        within(dense.hip, spec.workspace_radius + tol.workspace) &&
        within(-dense.floor_margin, tol.floor) && dense.pin_error < 1e-6;
    if (!holds) {
      ++counts.contradicted;
      std::ostringstream m;
      m << "ok plan breaks a limit: speed " << dense.speed << ", accel " << dense.accel
        << ", clearance " << dense.clearance << ", hip " << dense.hip << ", floor "
        << dense.floor_margin << ", segments " << dense.seg0 << "/" << dense.seg1 << ", pin "
        << dense.pin_error;
      note(m.str(), spec, so.backend);
    }
  }
  return counts;
}

}  // namespace stoft::fuzz
