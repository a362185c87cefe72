#pragma once
// MINCO for s = 3 (minimum jerk) in three dimensions (Wang et al. 2022, the paper's eq. for
// c = M(q, T)).
//
// M pieces of quintic polynomials. The head and tail states (p, v, a) are fixed. Each of the
// M-1 interior waypoints pins its position q_i and, where asked, its velocity w_i and its
// acceleration alpha_i. The remaining junction conditions are the ones minimum-jerk optimality
// implies (derivative k is conjugate to derivative 5-k in the Euler-Lagrange boundary terms of
// the jerk energy, so pinning k releases the continuity of 5-k):
//   Pin::position     : v, a, jerk and snap continuous
//   Pin::velocity     : p, v pinned; a and jerk continuous
//   Pin::acceleration : p, v, a pinned; the two pieces decouple
// Each junction contributes 6 rows. The coefficients solve a 6M x 6M banded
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

// How many derivatives an interior waypoint pins (position; position and velocity; p, v, a).
enum class Pin { position = 1, velocity = 2, acceleration = 3 };

class Minco {
 public:
  // `pins[i]` says what interior waypoint i (0..M-2) pins; M = pins.size() + 1.
  void setup(const BoundaryState& head, const BoundaryState& tail, const std::vector<Pin>& pins);

  int piece_count() const { return pieces_; }
  const std::vector<Pin>& pins() const { return pins_; }

  // Solves for the coefficients. q, w, alpha: 3 x (M-1) positions, velocities, accelerations of
  // the interior waypoints (columns a waypoint does not pin are ignored); T: M positive
  // durations.
  void generate(const Eigen::Matrix3Xd& q, const Eigen::Matrix3Xd& w,
                const Eigen::Matrix3Xd& alpha, const Eigen::VectorXd& T);

  // 6M x 3; row 6i+k holds the t^k coefficient of piece i.
  const Eigen::MatrixX3d& coefficients() const { return c_; }
  const Eigen::VectorXd& durations() const { return T_; }

  // Jerk energy sum_i int_0^{T_i} |phi_i'''(t)|^2 dt, with its partials at fixed T (dE/dc) and
  // at fixed c (dE/dT), accumulated (+=) into the given buffers.
  double energy() const;
  void add_energy_gradient(Eigen::MatrixX3d& dE_dc, Eigen::VectorXd& dE_dT) const;

  // Given the total partials dJ/dc (6M x 3) and the explicit dJ/dT (size M) of some cost J,
  // returns through the adjoint solve the total gradients with respect to the waypoint
  // positions, pinned velocities and pinned accelerations (3 x (M-1) each; zero columns where
  // not pinned) and the durations (size M). The head and tail gradients are returned too when
  // asked (3 x 3, columns p v a).
  struct Gradient {
    Eigen::Matrix3Xd q, w, alpha;
    Eigen::VectorXd T;
    BoundaryState head = BoundaryState::Zero();
    BoundaryState tail = BoundaryState::Zero();
  };
  void propagate_gradient(const Eigen::MatrixX3d& dJ_dc, const Eigen::VectorXd& dJ_dT_explicit,
                          Gradient& gradient);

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
  std::vector<Pin> pins_;
  BoundaryState head_ = BoundaryState::Zero();
  BoundaryState tail_ = BoundaryState::Zero();
  Eigen::Matrix<double, Eigen::Dynamic, 2 * kBand + 1> band_;
  Eigen::MatrixX3d b_;
  Eigen::MatrixX3d c_;
  Eigen::MatrixX3d adj_;
  Eigen::VectorXd T_;
};

}  // namespace stoft::planners
