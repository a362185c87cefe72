#pragma once
// MINCO for s = 3 (minimum jerk) in three dimensions (Wang et al. 2022, the paper's eq. for
// c = M(q, T)).
//
// M pieces of quintic polynomials. The head and tail states (p, v, a) are fixed. Each of the
// M-1 interior waypoints pins its position q_i and, where asked, its velocity w_i. The remaining
// junction conditions are the ones minimum-jerk optimality implies:
//   position-only pin : v, a, jerk and snap continuous        (6 rows per junction)
//   position+velocity : a and jerk continuous                  (6 rows per junction)
// (a pinned velocity releases snap continuity: snap is the conjugate of the velocity in the
// Euler-Lagrange boundary terms of the jerk energy). The coefficients solve a 6M x 6M banded
// system (lower and upper bandwidth 6) by LU in O(M); gradients of any cost J(c, T) flow back
// to the waypoints and durations through one adjoint (transposed) banded solve.
//
// Setup once, then `generate` many times: nothing allocates after `setup`.

#include <vector>

#include <Eigen/Core>

#include "stoft/planners/trajectory.h"

namespace stoft::planners {

// Head or tail state: columns p, v, a.
using BoundaryState = Eigen::Matrix3d;

class Minco {
 public:
  // `velocity_pinned[i]` says whether interior waypoint i (0..M-2) pins its velocity.
  void setup(const BoundaryState& head, const BoundaryState& tail,
             const std::vector<bool>& velocity_pinned);

  int piece_count() const { return pieces_; }
  const std::vector<bool>& velocity_pinned() const { return pinned_; }

  // Solves for the coefficients. q: 3 x (M-1) positions; w: 3 x (M-1) velocities (columns of
  // unpinned waypoints are ignored); T: M positive durations.
  void generate(const Eigen::Matrix3Xd& q, const Eigen::Matrix3Xd& w, const Eigen::VectorXd& T);

  // 6M x 3; row 6i+k holds the t^k coefficient of piece i.
  const Eigen::MatrixX3d& coefficients() const { return c_; }
  const Eigen::VectorXd& durations() const { return T_; }

  // Jerk energy sum_i int_0^{T_i} |phi_i'''(t)|^2 dt, with its partials at fixed T (dE/dc) and
  // at fixed c (dE/dT), accumulated (+=) into the given buffers.
  double energy() const;
  void add_energy_gradient(Eigen::MatrixX3d& dE_dc, Eigen::VectorXd& dE_dT) const;

  // Given the total partials dJ/dc (6M x 3) and the explicit dJ/dT (size M) of some cost J,
  // returns through the adjoint solve the total gradients with respect to the waypoint
  // positions (3 x (M-1)), the pinned velocities (3 x (M-1); zero columns where unpinned) and
  // the durations (size M). The head and tail gradients are returned too (3 x 3, columns p v a).
  void propagate_gradient(const Eigen::MatrixX3d& dJ_dc, const Eigen::VectorXd& dJ_dT_explicit,
                          Eigen::Matrix3Xd& dJ_dq, Eigen::Matrix3Xd& dJ_dw, Eigen::VectorXd& dJ_dT,
                          BoundaryState* dJ_dhead = nullptr, BoundaryState* dJ_dtail = nullptr);

  Trajectory trajectory() const;

 private:
  void fill_matrix();
  void factorize();
  void solve_in_place(Eigen::MatrixX3d& b) const;            // A x = b
  void solve_transposed_in_place(Eigen::MatrixX3d& b) const; // A^T x = b

  // Band storage: band_(r, c - r + kBand) holds A(r, c) for |c - r| <= kBand.
  static constexpr int kBand = 6;
  int pieces_ = 0;
  int n_ = 0;
  std::vector<bool> pinned_;
  BoundaryState head_ = BoundaryState::Zero();
  BoundaryState tail_ = BoundaryState::Zero();
  Eigen::Matrix<double, Eigen::Dynamic, 2 * kBand + 1> band_;
  Eigen::MatrixX3d b_;
  Eigen::MatrixX3d c_;
  Eigen::MatrixX3d adj_;
  Eigen::VectorXd T_;
};

}  // namespace stoft::planners
