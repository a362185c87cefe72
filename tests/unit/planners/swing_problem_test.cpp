// Every STOFT cost term's gradient against central differences, through MINCO and the time
// map, plus the small smooth pieces (penalty, time map, capsule distance).

#include <gtest/gtest.h>

#include <random>

#include "stoft/planners/penalty.h"
#include "stoft/planners/swing_problem.h"
#include "stoft/solvers/gradient_checker.h"
#include "common/random.h"

namespace stoft::planners {
namespace {

using test::uniform;

TEST(Penalty, SmoothedL1IsC2AndMatchesDerivative) {
  const Penalty p;
  double d0 = 0.0, d1 = 0.0;
  EXPECT_EQ(p.value(-1.0, &d0), 0.0);
  EXPECT_EQ(d0, 0.0);
  // Value, slope and curvature agree across g = 0 and g = mu.
  for (double g0 : {0.0, p.mu}) {
    const double e = 1e-7;
    const double fm = p.value(g0 - e, &d0), fp = p.value(g0 + e, &d1);
    EXPECT_NEAR(fm, fp, 1e-6);
    EXPECT_NEAR(d0, d1, 1e-4);
  }
  EXPECT_NEAR(p.value(p.mu, &d0), 0.5 * p.mu, 1e-15);
  EXPECT_NEAR(d0, 1.0, 1e-12);
  EXPECT_NEAR(p.value(1.0, &d0), 1.0 - 0.5 * p.mu, 1e-15);
  for (double g : {1e-3, 4e-3, 9e-3, 0.5}) {
    const double h = 1e-8;
    double unused = 0.0;
    const double fd = (p.value(g + h, &unused) - p.value(g - h, &unused)) / (2 * h);
    p.value(g, &d0);
    EXPECT_NEAR(d0, fd, 1e-6);
  }
  const Penalty cubic{PenaltyShape::cubic, 0.0};
  EXPECT_NEAR(cubic.value(0.3, &d0), 0.027, 1e-15);
  EXPECT_NEAR(d0, 0.27, 1e-15);
}

TEST(TimeMap, PositiveMonotoneC2AndInvertible) {
  double prev = 0.0;
  for (double tau = -20.0; tau <= 20.0; tau += 0.37) {
    double d = 0.0;
    const double T = time_from_tau(tau, &d);
    EXPECT_GT(T, 0.0);
    EXPECT_GT(T, prev);
    EXPECT_GT(d, 0.0);
    prev = T;
    EXPECT_NEAR(tau_from_time(T), tau, 1e-9 * std::max(1.0, std::abs(tau)));
    const double h = 1e-6;
    EXPECT_NEAR(d, (time_from_tau(tau + h, nullptr) - time_from_tau(tau - h, nullptr)) / (2 * h),
                1e-6 * std::max(1.0, d));
  }
  // Across tau = 0: T = 1, T' = 1, T'' = 1 from both sides.
  double dl = 0.0, dr = 0.0;
  const double e = 1e-5;
  time_from_tau(-e, &dl);
  time_from_tau(e, &dr);
  EXPECT_NEAR(time_from_tau(0.0, nullptr), 1.0, 1e-15);
  EXPECT_NEAR((dr - dl) / (2 * e), 1.0, 1e-4);
}

TEST(CapsuleDistance, MatchesBruteForceAndGradient) {
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 200; ++trial) {
    Capsule c{Eigen::Vector3d(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1)),
              Eigen::Vector3d(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1)),
              uniform(rng, 0.0, 0.2)};
    const Eigen::Vector3d p(uniform(rng, -1.5, 1.5), uniform(rng, -1.5, 1.5), uniform(rng, -1.5, 1.5));
    double brute = 1e9;
    for (int k = 0; k <= 20000; ++k) {
      const double s = k / 20000.0;
      brute = std::min(brute, (p - (c.a + s * (c.b - c.a))).norm());
    }
    Eigen::Vector3d g;
    const double d = capsule_distance(c, p, &g);
    EXPECT_NEAR(d, brute - c.radius, 1e-6);
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e(k) = h;
      EXPECT_NEAR(g(k), (capsule_distance(c, p + e, nullptr) - capsule_distance(c, p - e, nullptr)) / (2 * h),
                  1e-6);
    }
  }
}

// Random points where the penalties are active: durations from 0.12 s to 5 s, the strike's
// acceleration up to 2 a_max, free waypoints scattered around the hip (so that the workspace,
// floor and collision terms all see violations) with speeds up to 3 m/s and accelerations up to
// 1.5 a_max.
Eigen::VectorXd random_point(std::mt19937_64& rng, const SwingProblem& problem) {
  Eigen::VectorXd x(problem.dimension());
  const int pieces = problem.piece_count();
  for (int i = 0; i < pieces; ++i) x(i) = uniform(rng, -3.0, 2.0);
  const int accel = problem.spec().mode == SwingMode::kick ? 3 : 0;
  for (int i = pieces; i < pieces + accel; ++i) x(i) = uniform(rng, -2.0, 2.0);
  // Per free waypoint: p / 0.15 m (SwingProblem's length unit) (3), v (3), a / a_max (3).
  const double unit = 0.15;
  for (int i = pieces + accel; i < x.size(); i += 9) {
    x(i) = uniform(rng, -0.6, 0.6) / unit;
    x(i + 1) = uniform(rng, -0.3, 0.4) / unit;
    x(i + 2) = uniform(rng, -0.9, -0.2) / unit;
    for (int k = 3; k < 6; ++k) x(i + k) = uniform(rng, -1.7, 1.7);
    for (int k = 6; k < 9; ++k) x(i + k) = uniform(rng, -0.9, 0.9);
  }
  return x;
}

// A spec with its kick point, speed and direction drawn at random (near the other leg at times)
// so that every term of the cost is exercised; validity is not needed for the derivatives.
SwingSpec random_spec(std::mt19937_64& rng, SwingMode mode) {
  SwingSpec spec = mode == SwingMode::kick
                       ? default_kick_spec()
                       : default_walk_spec(Eigen::Vector3d(0.25, 0.05, 0.0), 0.12);
  spec.via += Eigen::Vector3d(uniform(rng, -0.2, 0.2), uniform(rng, -0.05, 0.15), uniform(rng, -0.05, 0.3));
  if (mode == SwingMode::kick) {
    const double yaw = uniform(rng, -1.5, 1.5);
    spec.via_velocity = uniform(rng, 0.5, 4.5) * Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.1);
  }
  return spec;
}

void expect_gradient_matches(SwingProblem& problem, const Eigen::VectorXd& x, const char* what) {
  solvers::GradientCheckOptions options;
  options.fourth_order = true;
  options.relative_step = 1e-5;
  options.scale_by_largest = true;
  const solvers::DerivativeCheck check = solvers::check_gradient(problem, x, options);
  EXPECT_TRUE(check.passed) << what << ": " << check.message << "\nanalytic " << check.analytic
                            << "\nnumeric  " << check.numeric;
}

class TermGradient : public ::testing::TestWithParam<int> {};

TEST_P(TermGradient, MatchesCentralDifferences) {
  const CostTerm term = static_cast<CostTerm>(GetParam());
  std::mt19937_64 rng(100 + GetParam());
  const PenaltyShape shapes[] = {PenaltyShape::smoothed_l1, PenaltyShape::cubic};
  for (int extra : {0, 1, 2}) {
    for (SwingMode mode : {SwingMode::kick, SwingMode::walk}) {
     for (PenaltyShape shape : shapes) {
      int active = 0;
      for (int trial = 0; trial < 12; ++trial) {
        SwingSpec spec = random_spec(rng, mode);
        spec.extra_waypoints = extra;
        spec.penalty_shape = shape;
        // A wide smoothing keeps the finite differences off the penalty's C2 seams (whose third
        // derivative jumps by ~1/mu^2); the derivative code is the same for every mu.
        spec.penalty_smoothing = 1.0;
        SwingProblem problem(spec);
        std::array<bool, kCostTermCount> only{};
        only[static_cast<size_t>(term)] = true;
        problem.set_terms(only);
        const Eigen::VectorXd x = random_point(rng, problem);
        double f = 0.0;
        ASSERT_TRUE(problem.evaluate(x.data(), &f, nullptr));
        if (f != 0.0) ++active;
        expect_gradient_matches(problem, x, std::string(to_string(term)).c_str());
      }
      // Energy and time are always on; each penalty must be active somewhere in the draws.
      EXPECT_GT(active, 0) << to_string(term) << " never active (extra " << extra << ")";
     }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllTerms, TermGradient, ::testing::Range(0, kCostTermCount),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return std::string(to_string(static_cast<CostTerm>(info.param)));
                         });

TEST(SwingProblem, FullCostGradientAndTermsSum) {
  std::mt19937_64 rng(9);
  SwingSpec spec = default_kick_spec();
  spec.extra_waypoints = 1;
  SwingProblem problem(spec);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd x = random_point(rng, problem);
    double f = 0.0;
    ASSERT_TRUE(problem.evaluate(x.data(), &f, nullptr));
    double sum = 0.0;
    for (double v : problem.term_values()) sum += v;
    EXPECT_NEAR(sum * problem.cost_scale(), f, 1e-12 * std::abs(f));
  }
  const Eigen::VectorXd x0 = problem.initial_point();
  expect_gradient_matches(problem, x0, "full cost at the initial point");
}

// The sampled penalty integrals, summed over every quadrature sample without the cost's cheap
// screen (the trajectory evaluated through Trajectory, distances through capsule_distance):
// the screen may only skip samples whose terms are zero.
std::array<double, kCostTermCount> brute_force_sampled_terms(SwingProblem& problem,
                                                            const Eigen::VectorXd& x) {
  const SwingSpec& spec = problem.spec();
  const Trajectory traj = problem.trajectory(x);
  const Penalty penalty{spec.penalty_shape, spec.penalty_smoothing};
  const PenaltyWeights& w = spec.weights;
  const double length = 0.01;  // the cost's 1 cm length unit
  const int kappa = spec.samples_per_piece;
  std::array<double, kCostTermCount> terms{};
  auto add = [&](CostTerm term, double weight, double g, double dt) {
    double d = 0.0;
    terms[static_cast<size_t>(term)] += dt * weight * penalty.value(g, &d);
  };
  for (int i = 0; i < traj.piece_count(); ++i) {
    const double T = traj.durations()[static_cast<size_t>(i)];
    const double h = T / kappa, h2 = h * h;
    const double margin = spec.limits.a_max * h2 / 8.0;
    for (int j = 0; j <= kappa; ++j) {
      const double dt = h * ((j == 0 || j == kappa) ? 0.5 : 1.0);
      const double t = j * h;
      const TrajectoryPoint s = traj.at_piece(i, t);
      const Trajectory::Coefficients& c = traj.pieces()[static_cast<size_t>(i)];
      const Eigen::Vector3d snap = 24.0 * c.col(4) + 120.0 * t * c.col(5);
      const double vb = s.v.norm() + s.j.norm() * h2 / 8.0;
      const double ab = s.a.norm() + snap.norm() * h2 / 8.0;
      if (vb > spec.limits.v_max) {
        add(CostTerm::velocity, w.velocity, vb * vb / (spec.limits.v_max * spec.limits.v_max) - 1.0, dt);
      }
      if (ab > spec.limits.a_max) {
        add(CostTerm::acceleration, w.acceleration,
            ab * ab / (spec.limits.a_max * spec.limits.a_max) - 1.0, dt);
      }
      for (const Capsule& cap : spec.other_leg) {
        const double chord = s.v.squaredNorm() * h2 / (8.0 * (cap.radius + spec.foot_radius));
        add(CostTerm::collision, w.collision,
            (spec.foot_radius + margin + chord - capsule_distance(cap, s.p, nullptr)) / length, dt);
      }
      const double bound = spec.workspace_radius - margin - SwingProblem::kWorkspaceAim;
      add(CostTerm::workspace, w.workspace, ((s.p - spec.hip_center).norm() - bound) / length, dt);
      // The floor sees the lowest point of z + vz t + az t^2/2 over the sample's window (half
      // a step either side, within the piece): the lower end, the upper end, or the vertex.
      const double lo = j == 0 ? 0.0 : -0.5 * h, hi = j == kappa ? 0.0 : 0.5 * h;
      auto z_at = [&](double u) { return s.p.z() + s.v.z() * u + 0.5 * s.a.z() * u * u; };
      double z_low = std::min(z_at(lo), z_at(hi));
      if (s.a.z() > 0.0) {
        const double vertex = -s.v.z() / s.a.z();
        if (vertex > lo && vertex < hi) z_low = std::min(z_low, z_at(vertex));
      }
      add(CostTerm::floor, w.floor, (spec.floor_height - z_low) / length, dt);
    }
  }
  return terms;
}

// floor_dip against the quadratic sampled densely over its window, and its partials against
// central differences (away from the ends' tie, where the lowest point jumps).
TEST(SwingProblem, FloorDipIsTheWindowMinimum) {
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int vertices = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const double z = 0.1 * u(rng), vz = 0.5 * u(rng), az = 20.0 * u(rng), h = 0.02 + 0.03 * (u(rng) + 1.0);
    const int side = trial % 3;  // both sides, lower end pinned at 0, upper end pinned at 0
    const double dlo = side == 1 ? 0.0 : -0.5, dhi = side == 2 ? 0.0 : 0.5;
    auto dip_at = [&](double zz, double v, double a, double step) {
      return floor_dip(zz, v, a, dlo * step, dhi * step, dlo, dhi);
    };
    const FloorDip dip = dip_at(z, vz, az, h);
    double lowest = std::numeric_limits<double>::infinity();
    constexpr int kDense = 20000;
    for (int k = 0; k <= kDense; ++k) {
      const double t = dlo * h + (dhi - dlo) * h * k / kDense;
      lowest = std::min(lowest, z + vz * t + 0.5 * az * t * t);
    }
    EXPECT_NEAR(dip.z, lowest, 1e-9) << "trial " << trial;
    EXPECT_GE(dip.t, dlo * h - 1e-15);
    EXPECT_LE(dip.t, dhi * h + 1e-15);
    EXPECT_NEAR(dip.z, z + vz * dip.t + 0.5 * az * dip.t * dip.t, 1e-15);
    const double e = 1e-7;
    const double lo_end = (vz + 0.5 * az * dlo * h) * dlo * h, hi_end = (vz + 0.5 * az * dhi * h) * dhi * h;
    if (std::abs(lo_end - hi_end) < 1e-4) continue;  // the lowest point may jump between the ends
    if (dip.t > dlo * h && dip.t < dhi * h) ++vertices;
    EXPECT_NEAR((dip_at(z, vz + e, az, h).z - dip_at(z, vz - e, az, h).z) / (2 * e), dip.t, 1e-6);
    EXPECT_NEAR((dip_at(z, vz, az + e, h).z - dip_at(z, vz, az - e, h).z) / (2 * e),
                0.5 * dip.t * dip.t, 1e-6);
    EXPECT_NEAR((dip_at(z, vz, az, h + e).z - dip_at(z, vz, az, h - e).z) / (2 * e), dip.dz_dh, 1e-6);
  }
  EXPECT_GT(vertices, 20);  // the draws reach the vertex case, not only the ends
}

TEST(SwingProblem, ScreenedSampledPenaltiesEqualTheUnscreenedSum) {
  std::mt19937_64 rng(31);
  int compared = 0;
  for (int extra : {0, 1}) {
    for (SwingMode mode : {SwingMode::kick, SwingMode::walk}) {
      for (int trial = 0; trial < 40; ++trial) {
        SwingSpec spec = random_spec(rng, mode);
        spec.extra_waypoints = extra;
        SwingProblem problem(spec);
        // Half the draws at random (many samples violate), half near the start point (most
        // samples clear, so the screen skips them).
        Eigen::VectorXd x = random_point(rng, problem);
        if (trial % 2 == 1) x = problem.initial_point();
        double f = 0.0;
        ASSERT_TRUE(problem.evaluate(x.data(), &f, nullptr));
        const auto expected = brute_force_sampled_terms(problem, x);
        for (CostTerm term : {CostTerm::velocity, CostTerm::acceleration, CostTerm::collision,
                              CostTerm::workspace, CostTerm::floor}) {
          const double want = expected[static_cast<size_t>(term)];
          const double got = problem.term_values()[static_cast<size_t>(term)];
          EXPECT_NEAR(got, want, 1e-9 * std::max(1.0, std::abs(want)))
              << to_string(term) << " extra " << extra << " trial " << trial;
          if (want > 0.0) ++compared;
        }
      }
    }
  }
  EXPECT_GT(compared, 100);  // the draws do exercise the penalties
}

// A finer problem started from a two-piece plan starts on that plan: its free waypoints carry
// the plan's whole state, so each of its pieces is a stretch of one old quintic. Checked
// against the old plan sampled densely, for the default kick (which backswings, so the
// waypoints go to its turning points) and a walking swing (evenly split times).
TEST(SwingProblem, RefinedStartReproducesTheCoarserPlan) {
  for (SwingMode mode : {SwingMode::kick, SwingMode::walk}) {
    SwingSpec coarse_spec = mode == SwingMode::kick
                                ? default_kick_spec()
                                : default_walk_spec(Eigen::Vector3d(0.25, 0.05, 0.0), 0.12);
    SwingProblem coarse(coarse_spec);
    Eigen::VectorXd xc = coarse.initial_point();
    xc(0) += 0.3;  // an uneven split, away from the start's symmetry
    if (mode == SwingMode::kick) xc.segment<3>(2) = Eigen::Vector3d(-0.2, 0.1, 0.4);
    const Trajectory previous = coarse.trajectory(xc);
    for (int extra : {1, 2}) {
      SwingSpec spec = coarse_spec;
      spec.extra_waypoints = extra;
      SwingProblem fine(spec);
      const Trajectory start = fine.trajectory(fine.initial_point_from(previous, coarse.impact_piece()));
      ASSERT_EQ(start.piece_count(), 2 * (extra + 1));
      EXPECT_NEAR(start.total_duration(), previous.total_duration(), 1e-12);
      EXPECT_NEAR(start.piece_start(fine.impact_piece() + 1), previous.piece_start(1), 1e-12);
      double worst = 0.0;
      for (int i = 0; i <= 400; ++i) {
        const double t = previous.total_duration() * i / 400.0;
        const TrajectoryPoint a = previous.at(t), b = start.at(t);
        worst = std::max({worst, (a.p - b.p).norm(), (a.v - b.v).norm() / 10.0, (a.a - b.a).norm() / 100.0});
      }
      EXPECT_LT(worst, 1e-9) << "mode " << static_cast<int>(mode) << ", extra " << extra;
    }
  }
}

TEST(SwingProblem, RefusesNonFinitePoints) {
  SwingProblem problem(default_kick_spec());
  Eigen::VectorXd x = problem.initial_point();
  x(0) = std::numeric_limits<double>::quiet_NaN();
  double f = 0.0;
  EXPECT_FALSE(problem.evaluate(x.data(), &f, nullptr));
}

}  // namespace
}  // namespace stoft::planners

namespace stoft::planners {
namespace {

// The hard-constrained formulation: its cost is only jerk + time, and every constraint's row
// of the Jacobian matches fourth-order central differences.
TEST(ConstrainedFormulation, JacobianMatchesFiniteDifferences) {
  std::mt19937_64 rng(41);
  for (int extra : {0, 1}) {
    for (SwingMode mode : {SwingMode::kick, SwingMode::walk}) {
      for (int trial = 0; trial < 4; ++trial) {
        SwingSpec spec = random_spec(rng, mode);
        spec.extra_waypoints = extra;
        SwingProblem problem(spec, Formulation::constrained);
        const int n = problem.dimension();
        const int m = problem.constraint_count();
        // Unique samples: kappa per piece plus the start, less A and C; B drops its capsule and
        // workspace rows (its floor row stays: the window's lowest point moves with a_B), and its
        // speed row in kick mode.
        const int unique = problem.piece_count() * spec.samples_per_piece - 1;
        const int position_rows = 2 + static_cast<int>(spec.other_leg.size());  // with the floor
        ASSERT_EQ(m, 2 + unique * (2 + position_rows) - (position_rows - 1) -
                         (mode == SwingMode::kick ? 1 : 0));
        const Eigen::VectorXd x = random_point(rng, problem);
        // Length constraints are normalized by 1 cm, so the 1e-12 m rounding of the MINCO solve
        // becomes ~1e-5 after the division by the step: that is the tolerance.
        solvers::GradientCheckOptions options;
        options.fourth_order = true;
        options.relative_step = 1e-5;
        options.tolerance = 2e-5;
        const solvers::DerivativeCheck check = solvers::check_constraint_jacobian(problem, x, options);
        EXPECT_TRUE(check.passed) << check.message << " (n " << n << ")";
        double f = 0.0;
        ASSERT_TRUE(problem.evaluate(x.data(), &f, nullptr));
        EXPECT_EQ(problem.term_values()[static_cast<size_t>(CostTerm::velocity)], 0.0);
        EXPECT_GT(problem.term_values()[static_cast<size_t>(CostTerm::energy)], 0.0);
      }
    }
  }
}

TEST(ConstrainedFormulation, PenaltyFormulationHasNoConstraints) {
  SwingProblem problem(default_kick_spec());
  EXPECT_EQ(problem.constraint_count(), 0);
}

}  // namespace
}  // namespace stoft::planners
