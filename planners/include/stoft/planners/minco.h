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
// When every interior waypoint pins its acceleration (the kick's A -> B -> C, and M = 1) the
// pieces decouple: each is the quintic Hermite interpolant of its two end states, and
// `generate` and `propagate_gradient` use that closed form instead of the band solve (the
// same numbers, a fraction of the work; the tests hold the two to each other).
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
  // True when the closed form applies (see above) and was not switched off.
  bool decoupled() const { return decoupled_; }
  // Forces the band solve even for decoupled pieces (for tests that compare the two). Call
  // before setup.
  void force_band_solve(bool force) { force_band_ = force; }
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
  // Closed form of decoupled pieces: the end states of piece i, and the Hermite solve.
  void piece_ends(int i, const Eigen::Matrix3Xd& q, const Eigen::Matrix3Xd& w,
                  const Eigen::Matrix3Xd& alpha, BoundaryState& from, BoundaryState& to) const;
  void generate_decoupled(const Eigen::Matrix3Xd& q, const Eigen::Matrix3Xd& w,
                          const Eigen::Matrix3Xd& alpha);
  void propagate_decoupled(const Eigen::MatrixX3d& dJ_dc, Gradient& gradient) const;
  void fill_matrix();
  void factorize();
  // On n x 3 right-hand sides stored row after row (b[3 r + d]).
  void solve_in_place(double* b) const;            // A x = b
  void solve_transposed_in_place(double* b) const; // A^T x = b

  // Band storage, row after row: band_[r * kWidth + c - r + kBand] holds A(r, c) for
  // |c - r| <= kBand (after factorize, L below the diagonal and U on and above it).
  static constexpr int kBand = 6;
  static constexpr int kWidth = 2 * kBand + 1;
  int pieces_ = 0;
  int n_ = 0;
  std::vector<Pin> pins_;
  bool decoupled_ = false;
  bool force_band_ = false;
  // The end states of every piece at the last generate (decoupled form), 2 per piece.
  std::vector<BoundaryState> ends_;
  BoundaryState head_ = BoundaryState::Zero();
  BoundaryState tail_ = BoundaryState::Zero();
  std::vector<double> band_;
  std::vector<double> rhs_;  // n x 3, row after row: the right-hand side, then the solution
  Eigen::MatrixX3d c_;
  Eigen::MatrixX3d adj_;
  Eigen::VectorXd T_;
};

}  // namespace stoft::planners
