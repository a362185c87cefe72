// MINCO (s = 3) against independent constructions: a dense 6x6 solve for the single quintic,
// Hermite quintic pieces for optimality, numerical quadrature for the energy and central
// differences for the adjoint gradients.

#include <gtest/gtest.h>

#include <random>

#include <Eigen/Dense>

#include "stoft/planners/minco.h"
#include "stoft/solvers/gradient_checker.h"
#include "common/random.h"

namespace stoft::planners {
namespace {

using test::uniform;

Eigen::Vector3d random_vec(std::mt19937_64& rng, double scale) {
  return Eigen::Vector3d(uniform(rng, -scale, scale), uniform(rng, -scale, scale),
                         uniform(rng, -scale, scale));
}

BoundaryState random_state(std::mt19937_64& rng) {
  BoundaryState s;
  s << random_vec(rng, 0.5), random_vec(rng, 2.0), random_vec(rng, 5.0);
  return s;
}

// Quintic with the given p, v, a at 0 and T, from a dense solve (independent of the band LU).
Trajectory::Coefficients hermite_quintic(const BoundaryState& a, const BoundaryState& b, double T) {
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 3> rhs;
  for (int k = 0; k < 3; ++k) {
    for (int j = k; j < 6; ++j) {
      double f = 1.0;
      for (int m = 0; m < k; ++m) f *= j - m;
      A(k, j) = j == k ? f : 0.0;
      A(3 + k, j) = f * std::pow(T, j - k);
    }
    rhs.row(k) = a.col(k).transpose();
    rhs.row(3 + k) = b.col(k).transpose();
  }
  return A.fullPivLu().solve(rhs).transpose();
}

double numeric_energy(const Trajectory& traj) {
  // Composite Simpson on |jerk|^2 (a degree-4 polynomial per piece: Simpson is exact up to
  // rounding only for cubics, so use many panels).
  double e = 0.0;
  const int n = 2000;
  for (int i = 0; i < traj.piece_count(); ++i) {
    const double T = traj.durations()[i];
    const double h = T / n;
    for (int k = 0; k <= n; ++k) {
      const double w = (k == 0 || k == n) ? 1.0 : (k % 2 ? 4.0 : 2.0);
      e += w * traj.at_piece(i, k * h).j.squaredNorm() * h / 3.0;
    }
  }
  return e;
}

struct Case {
  BoundaryState head, tail;
  std::vector<Pin> pins;
  Eigen::Matrix3Xd q, w, alpha;
  Eigen::VectorXd T;
};

Case random_case(std::mt19937_64& rng, int pieces, double t_min = 0.08) {
  Case c;
  c.head = random_state(rng);
  c.tail = random_state(rng);
  c.pins.resize(pieces - 1);
  c.q.resize(3, pieces - 1);
  c.w.resize(3, pieces - 1);
  c.alpha.resize(3, pieces - 1);
  c.T.resize(pieces);
  for (int i = 0; i < pieces - 1; ++i) {
    c.pins[i] = static_cast<Pin>(1 + rng() % 3);
    c.q.col(i) = random_vec(rng, 0.6);
    c.w.col(i) = random_vec(rng, 3.0);
    c.alpha.col(i) = random_vec(rng, 10.0);
  }
  for (int i = 0; i < pieces; ++i) c.T(i) = uniform(rng, t_min, 1.5);
  return c;
}

Trajectory generate(const Case& c) {
  Minco minco;
  minco.setup(c.head, c.tail, c.pins);
  minco.generate(c.q, c.w, c.alpha, c.T);
  return minco.trajectory();
}

TEST(Minco, SinglePieceEqualsClosedFormQuintic) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    Case c = random_case(rng, 1);
    const Trajectory::Coefficients expected = hermite_quintic(c.head, c.tail, c.T(0));
    const Trajectory::Coefficients got = generate(c).pieces()[0];
    EXPECT_LT((expected - got).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + expected.cwiseAbs().maxCoeff()));
  }
}

TEST(Minco, BoundaryConditionsPinsAndContinuity) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 60; ++trial) {
    const int pieces = 1 + static_cast<int>(rng() % 6);
    Case c = random_case(rng, pieces);
    const Trajectory traj = generate(c);
    const double tol = 1e-9;
    const TrajectoryPoint s0 = traj.at_piece(0, 0.0);
    EXPECT_LT((s0.p - c.head.col(0)).norm(), tol);
    EXPECT_LT((s0.v - c.head.col(1)).norm(), tol);
    EXPECT_LT((s0.a - c.head.col(2)).norm(), tol);
    const TrajectoryPoint s1 = traj.at_piece(pieces - 1, c.T(pieces - 1));
    EXPECT_LT((s1.p - c.tail.col(0)).norm(), tol);
    EXPECT_LT((s1.v - c.tail.col(1)).norm(), tol);
    EXPECT_LT((s1.a - c.tail.col(2)).norm(), tol * 10);
    for (int i = 0; i + 1 < pieces; ++i) {
      const auto& ci = traj.pieces()[i];
      const auto& cn = traj.pieces()[i + 1];
      const TrajectoryPoint end = traj.at_piece(i, c.T(i));
      const TrajectoryPoint begin = traj.at_piece(i + 1, 0.0);
      EXPECT_LT((end.p - c.q.col(i)).norm(), tol) << "trial " << trial << " junction " << i;
      EXPECT_LT((begin.p - c.q.col(i)).norm(), tol);
      // Snap: 24 c4 + 120 c5 t.
      const Eigen::Vector3d snap_end = 24.0 * ci.col(4) + 120.0 * c.T(i) * ci.col(5);
      const Eigen::Vector3d snap_begin = 24.0 * cn.col(4);
      switch (c.pins[i]) {
        case Pin::position:
          EXPECT_LT((end.v - begin.v).norm(), tol);
          EXPECT_LT((end.a - begin.a).norm(), tol * 10);
          EXPECT_LT((end.j - begin.j).norm(), tol * 100);
          EXPECT_LT((snap_end - snap_begin).norm(), 1e-9 * (1.0 + snap_end.norm()));
          break;
        case Pin::velocity:
          EXPECT_LT((end.v - c.w.col(i)).norm(), tol);
          EXPECT_LT((begin.v - c.w.col(i)).norm(), tol);
          EXPECT_LT((end.a - begin.a).norm(), tol * 10);
          EXPECT_LT((end.j - begin.j).norm(), tol * 100);
          break;
        case Pin::acceleration:
          EXPECT_LT((end.v - c.w.col(i)).norm(), tol);
          EXPECT_LT((begin.v - c.w.col(i)).norm(), tol);
          EXPECT_LT((end.a - c.alpha.col(i)).norm(), tol * 10);
          EXPECT_LT((begin.a - c.alpha.col(i)).norm(), tol * 10);
          break;
      }
    }
  }
}

TEST(Minco, EnergyMatchesQuadrature) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    Case c = random_case(rng, 1 + static_cast<int>(rng() % 4));
    Minco minco;
    minco.setup(c.head, c.tail, c.pins);
    minco.generate(c.q, c.w, c.alpha, c.T);
    const double numeric = numeric_energy(minco.trajectory());
    EXPECT_NEAR(minco.energy(), numeric, 1e-9 * numeric);
  }
}

// The junction's free derivatives (v and a for a position pin; a for a position+velocity pin)
// minimize the jerk energy of two Hermite quintics: perturbing them never lowers the energy.
// (A full-state pin leaves nothing free: the two pieces are the Hermite quintics themselves.)
TEST(Minco, MinimizesJerkOverFreeJunctionDerivatives) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    Case c = random_case(rng, 2);
    Minco minco;
    minco.setup(c.head, c.tail, c.pins);
    minco.generate(c.q, c.w, c.alpha, c.T);
    const Trajectory traj = minco.trajectory();
    const TrajectoryPoint mid = traj.at_piece(0, c.T(0));
    auto energy_with = [&](const Eigen::Vector3d& v, const Eigen::Vector3d& a) {
      BoundaryState m;
      m << c.q.col(0), v, a;
      Trajectory two({c.T(0), c.T(1)}, {hermite_quintic(c.head, m, c.T(0)),
                                         hermite_quintic(m, c.tail, c.T(1))});
      double e = 0.0;
      for (int i = 0; i < 2; ++i) {
        const auto& k = two.pieces()[i];
        const double T = c.T(i);
        for (int d = 0; d < 3; ++d) {
          const double c3 = k(d, 3), c4 = k(d, 4), c5 = k(d, 5);
          e += 36 * c3 * c3 * T + 144 * c3 * c4 * T * T + (192 * c4 * c4 + 240 * c3 * c5) * std::pow(T, 3) +
               720 * c4 * c5 * std::pow(T, 4) + 720 * c5 * c5 * std::pow(T, 5);
        }
      }
      return e;
    };
    const double e0 = energy_with(mid.v, mid.a);
    EXPECT_NEAR(e0, minco.energy(), 1e-8 * e0);
    for (int k = 0; k < 20; ++k) {
      const Eigen::Vector3d dv = c.pins[0] == Pin::position ? random_vec(rng, 0.05) : Eigen::Vector3d::Zero();
      const Eigen::Vector3d da = c.pins[0] == Pin::acceleration ? Eigen::Vector3d::Zero() : random_vec(rng, 0.05);
      if (c.pins[0] == Pin::acceleration) {
        EXPECT_LT((mid.a - c.alpha.col(0)).norm(), 1e-8);
        break;
      }
      EXPECT_GE(energy_with(mid.v + dv, mid.a + da), e0 * (1.0 - 1e-12));
    }
  }
}

// J(c, T) = sum_rows W .* c^2 + sum_i r_i T_i^2: adjoint gradients versus central differences.
TEST(Minco, AdjointGradientMatchesFiniteDifferences) {
  std::mt19937_64 rng(13);
  for (int trial = 0; trial < 20; ++trial) {
    const int pieces = 1 + static_cast<int>(rng() % 5);
    // Durations >= 0.25 s keep the coefficients (and so the cost) small enough for central
    // differences to resolve 1e-6 relative.
    Case c = random_case(rng, pieces, 0.25);
    Eigen::MatrixX3d W(6 * pieces, 3);
    for (int i = 0; i < W.size(); ++i) W.data()[i] = uniform(rng, 0.1, 1.0);
    Eigen::VectorXd r(pieces);
    for (int i = 0; i < pieces; ++i) r(i) = uniform(rng, 0.1, 1.0);

    Minco minco;
    minco.setup(c.head, c.tail, c.pins);
    auto cost = [&](const Case& k) {
      Minco m;
      m.setup(k.head, k.tail, k.pins);
      m.generate(k.q, k.w, k.alpha, k.T);
      return (W.array() * m.coefficients().array().square()).sum() + r.dot(k.T.cwiseAbs2()) +
             m.energy();
    };
    minco.generate(c.q, c.w, c.alpha, c.T);
    Eigen::MatrixX3d gc = 2.0 * (W.array() * minco.coefficients().array()).matrix();
    Eigen::VectorXd gT = 2.0 * r.cwiseProduct(c.T);
    minco.add_energy_gradient(gc, gT);
    Minco::Gradient g;
    minco.propagate_gradient(gc, gT, g);

    // Fourth-order central differences (step 1e-4) against the analytic gradient, over every
    // input laid out in one vector: T, then q, w, alpha (column-major), then head and tail.
    const Eigen::Index nq = c.q.size();
    const Eigen::Index nb = c.head.size();
    auto unpack = [&](const Eigen::VectorXd& x) {
      Case k = c;
      Eigen::Index o = 0;
      k.T = x.segment(o, pieces);
      o += pieces;
      for (Eigen::Matrix3Xd* m : {&k.q, &k.w, &k.alpha}) {
        m->reshaped() = x.segment(o, nq);
        o += nq;
      }
      k.head.reshaped() = x.segment(o, nb);
      k.tail.reshaped() = x.segment(o + nb, nb);
      return k;
    };
    Eigen::VectorXd x0(pieces + 3 * nq + 2 * nb);
    Eigen::RowVectorXd analytic(x0.size());
    x0 << c.T, c.q.reshaped(), c.w.reshaped(), c.alpha.reshaped(), c.head.reshaped(),
        c.tail.reshaped();
    analytic << g.T.transpose(), g.q.reshaped().transpose(), g.w.reshaped().transpose(),
        g.alpha.reshaped().transpose(), g.head.reshaped().transpose(),
        g.tail.reshaped().transpose();
    const solvers::VectorFunction f = [&](const Eigen::VectorXd& x, Eigen::VectorXd* y) {
      *y = Eigen::VectorXd::Constant(1, cost(unpack(x)));
      return true;
    };
    solvers::GradientCheckOptions fd;
    fd.relative_step = 1e-4;
    fd.fourth_order = true;
    fd.tolerance = 1e-6;
    const solvers::DerivativeCheck check = solvers::check_jacobian(f, analytic, x0, fd);
    EXPECT_TRUE(check.passed) << "trial " << trial << ": " << check.message;
  }
}

TEST(Minco, ClosedFormOfDecoupledPiecesEqualsTheBandSolve) {
  std::mt19937_64 rng(29);
  for (int trial = 0; trial < 20; ++trial) {
    const int pieces = 1 + static_cast<int>(rng() % 4);
    Case c = random_case(rng, pieces, 0.25);
    std::fill(c.pins.begin(), c.pins.end(), Pin::acceleration);
    Minco fast, band;
    band.force_band_solve(true);
    fast.setup(c.head, c.tail, c.pins);
    band.setup(c.head, c.tail, c.pins);
    ASSERT_TRUE(fast.decoupled());
    ASSERT_FALSE(band.decoupled());
    fast.generate(c.q, c.w, c.alpha, c.T);
    band.generate(c.q, c.w, c.alpha, c.T);
    const double scale = band.coefficients().cwiseAbs().maxCoeff();
    EXPECT_LT((fast.coefficients() - band.coefficients()).cwiseAbs().maxCoeff(), 1e-12 * scale);

    Eigen::MatrixX3d gc(6 * pieces, 3);
    for (int i = 0; i < gc.size(); ++i) gc.data()[i] = uniform(rng, -1.0, 1.0);
    Eigen::VectorXd gT(pieces);
    for (int i = 0; i < pieces; ++i) gT(i) = uniform(rng, -1.0, 1.0);
    Minco::Gradient gf, gb;
    fast.propagate_gradient(gc, gT, gf);
    band.propagate_gradient(gc, gT, gb);
    auto near = [](const auto& a, const auto& b) {
      if (b.size() == 0) return a.size() == 0;  // no interior waypoints (M = 1)
      const double s = std::max(1.0, b.cwiseAbs().maxCoeff());
      return (a - b).cwiseAbs().maxCoeff() <= 1e-10 * s;
    };
    EXPECT_TRUE(near(gf.T, gb.T)) << gf.T.transpose() << " vs " << gb.T.transpose();
    EXPECT_TRUE(near(gf.q, gb.q));
    EXPECT_TRUE(near(gf.w, gb.w));
    EXPECT_TRUE(near(gf.alpha, gb.alpha));
    EXPECT_TRUE(near(gf.head, gb.head));
    EXPECT_TRUE(near(gf.tail, gb.tail));
  }
}

}  // namespace
}  // namespace stoft::planners
