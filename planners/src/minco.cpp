#include "stoft/planners/minco.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <utility>

namespace stoft::planners {
namespace {

// Row of the "k-th derivative at local time t" functional over one piece's six coefficients:
// d^k/dt^k sum_j c_j t^j = sum_{j>=k} j!/(j-k)! c_j t^(j-k).
Eigen::Matrix<double, 1, 6> derivative_row(int k, double t) {
  Eigen::Matrix<double, 1, 6> row = Eigen::Matrix<double, 1, 6>::Zero();
  for (int j = k; j < 6; ++j) {
    double falling = 1.0;
    for (int m = 0; m < k; ++m) falling *= static_cast<double>(j - m);
    double power = 1.0;
    for (int m = 0; m < j - k; ++m) power *= t;
    row(j) = falling * power;
  }
  return row;
}

// k-th derivative of piece `i` at local time t (3-vector), k up to 5.
Eigen::RowVector3d piece_derivative(const Eigen::MatrixX3d& c, int i, int k, double t) {
  return derivative_row(k, t) * c.middleRows<6>(6 * i);
}

// One junction row: the k-th derivative of the current piece at its end (k < 0: none), minus or
// plus a multiple of one coefficient of the next piece, equal to a waypoint value (or zero).
enum class Rhs { zero, q, w, alpha };
struct JunctionRow {
  int k_current;
  int next_column;  // coefficient index in the next piece, -1 for none
  double next_value;
  Rhs rhs;
};
using JunctionRows = std::array<JunctionRow, 6>;

// Rows 0-2 have their pivots on the current piece's c3, c4, c5 and rows 3-5 on the next
// piece's c0, c1, c2, so every pivot of the unpivoted band LU is a structural nonzero.
const JunctionRows& junction_rows(Pin pin) {
  static const JunctionRows position = {{{3, 3, -6.0, Rhs::zero},    // jerk continuity
                                         {4, 4, -24.0, Rhs::zero},   // snap continuity
                                         {0, -1, 0.0, Rhs::q},       // p_i(T) = q
                                         {0, 0, -1.0, Rhs::zero},    // position continuity
                                         {1, 1, -1.0, Rhs::zero},    // velocity continuity
                                         {2, 2, -2.0, Rhs::zero}}};  // acceleration continuity
  static const JunctionRows velocity = {{{3, 3, -6.0, Rhs::zero},    // jerk continuity
                                         {1, -1, 0.0, Rhs::w},       // v_i(T) = w
                                         {0, -1, 0.0, Rhs::q},       // p_i(T) = q
                                         {-1, 0, 1.0, Rhs::q},       // p_{i+1}(0) = q
                                         {-1, 1, 1.0, Rhs::w},       // v_{i+1}(0) = w
                                         {2, 2, -2.0, Rhs::zero}}};  // acceleration continuity
  static const JunctionRows acceleration = {{{2, -1, 0.0, Rhs::alpha},   // a_i(T) = alpha
                                             {1, -1, 0.0, Rhs::w},       // v_i(T) = w
                                             {0, -1, 0.0, Rhs::q},       // p_i(T) = q
                                             {-1, 0, 1.0, Rhs::q},       // p_{i+1}(0) = q
                                             {-1, 1, 1.0, Rhs::w},       // v_{i+1}(0) = w
                                             {-1, 2, 2.0, Rhs::alpha}}};  // a_{i+1}(0) = alpha
  switch (pin) {
    case Pin::position: return position;
    case Pin::velocity: return velocity;
    case Pin::acceleration: return acceleration;
  }
  return position;
}

}  // namespace

void Minco::setup(const BoundaryState& head, const BoundaryState& tail, const std::vector<Pin>& pins) {
  head_ = head;
  tail_ = tail;
  pins_ = pins;
  pieces_ = static_cast<int>(pins.size()) + 1;
  n_ = 6 * pieces_;
  band_.setZero(n_, 2 * kBand + 1);
  b_.setZero(n_, 3);
  c_.setZero(n_, 3);
  adj_.setZero(n_, 3);
  T_.setOnes(pieces_);
}

void Minco::fill_matrix() {
  band_.setZero();
  auto set = [&](int row, int col, double value) { band_(row, col - row + kBand) = value; };
  auto set_row = [&](int row, int col0, const Eigen::Matrix<double, 1, 6>& values) {
    for (int j = 0; j < 6; ++j) {
      if (values(j) != 0.0) set(row, col0 + j, values(j));
    }
  };

  // Head: p, v, a of piece 0 at t = 0.
  set(0, 0, 1.0);
  set(1, 1, 1.0);
  set(2, 2, 2.0);
  for (int i = 0; i + 1 < pieces_; ++i) {
    const JunctionRows& rows = junction_rows(pins_[static_cast<size_t>(i)]);
    for (int j = 0; j < 6; ++j) {
      const JunctionRow& row = rows[static_cast<size_t>(j)];
      if (row.k_current >= 0) set_row(6 * i + 3 + j, 6 * i, derivative_row(row.k_current, T_(i)));
      if (row.next_column >= 0) set(6 * i + 3 + j, 6 * (i + 1) + row.next_column, row.next_value);
    }
  }
  // Tail: p, v, a of the last piece at its end.
  const int last = 6 * (pieces_ - 1);
  const double T = T_(pieces_ - 1);
  set_row(n_ - 3, last, derivative_row(0, T));
  set_row(n_ - 2, last, derivative_row(1, T));
  set_row(n_ - 1, last, derivative_row(2, T));
}

// LU without pivoting inside the band (as GCOPTER does): the junction rows are ordered so that
// every pivot is a nonzero structural entry, and the fill-in stays within the band.
void Minco::factorize() {
  for (int k = 0; k < n_; ++k) {
    const double pivot = band_(k, kBand);
    const int last_row = std::min(n_ - 1, k + kBand);
    const int last_col = std::min(n_ - 1, k + kBand);
    for (int i = k + 1; i <= last_row; ++i) {
      double& l = band_(i, k - i + kBand);
      if (l == 0.0) continue;
      l /= pivot;
      for (int j = k + 1; j <= last_col; ++j) band_(i, j - i + kBand) -= l * band_(k, j - k + kBand);
    }
  }
}

void Minco::solve_in_place(Eigen::MatrixX3d& b) const {
  for (int i = 0; i < n_; ++i) {
    for (int j = std::max(0, i - kBand); j < i; ++j) b.row(i) -= band_(i, j - i + kBand) * b.row(j);
  }
  for (int i = n_ - 1; i >= 0; --i) {
    for (int j = i + 1; j <= std::min(n_ - 1, i + kBand); ++j) {
      b.row(i) -= band_(i, j - i + kBand) * b.row(j);
    }
    b.row(i) /= band_(i, kBand);
  }
}

void Minco::solve_transposed_in_place(Eigen::MatrixX3d& b) const {
  for (int i = 0; i < n_; ++i) {
    for (int j = std::max(0, i - kBand); j < i; ++j) b.row(i) -= band_(j, i - j + kBand) * b.row(j);
    b.row(i) /= band_(i, kBand);
  }
  for (int i = n_ - 1; i >= 0; --i) {
    for (int j = i + 1; j <= std::min(n_ - 1, i + kBand); ++j) {
      b.row(i) -= band_(j, i - j + kBand) * b.row(j);
    }
  }
}

void Minco::generate(const Eigen::Matrix3Xd& q, const Eigen::Matrix3Xd& w,
                     const Eigen::Matrix3Xd& alpha, const Eigen::VectorXd& T) {
  assert(q.cols() == pieces_ - 1 && w.cols() == pieces_ - 1 && alpha.cols() == pieces_ - 1);
  assert(T.size() == pieces_);
  T_ = T;
  fill_matrix();
  factorize();

  b_.setZero();
  b_.row(0) = head_.col(0).transpose();
  b_.row(1) = head_.col(1).transpose();
  b_.row(2) = head_.col(2).transpose();
  for (int i = 0; i + 1 < pieces_; ++i) {
    const JunctionRows& rows = junction_rows(pins_[static_cast<size_t>(i)]);
    for (int j = 0; j < 6; ++j) {
      switch (rows[static_cast<size_t>(j)].rhs) {
        case Rhs::zero: break;
        case Rhs::q: b_.row(6 * i + 3 + j) = q.col(i).transpose(); break;
        case Rhs::w: b_.row(6 * i + 3 + j) = w.col(i).transpose(); break;
        case Rhs::alpha: b_.row(6 * i + 3 + j) = alpha.col(i).transpose(); break;
      }
    }
  }
  b_.row(n_ - 3) = tail_.col(0).transpose();
  b_.row(n_ - 2) = tail_.col(1).transpose();
  b_.row(n_ - 1) = tail_.col(2).transpose();

  c_ = b_;
  solve_in_place(c_);
}

double Minco::energy() const {
  double e = 0.0;
  for (int i = 0; i < pieces_; ++i) {
    const double t1 = T_(i), t2 = t1 * t1, t3 = t2 * t1, t4 = t3 * t1, t5 = t4 * t1;
    const auto c3 = c_.row(6 * i + 3), c4 = c_.row(6 * i + 4), c5 = c_.row(6 * i + 5);
    e += 36.0 * c3.squaredNorm() * t1 + 144.0 * c3.dot(c4) * t2 +
         (192.0 * c4.squaredNorm() + 240.0 * c3.dot(c5)) * t3 + 720.0 * c4.dot(c5) * t4 +
         720.0 * c5.squaredNorm() * t5;
  }
  return e;
}

void Minco::add_energy_gradient(Eigen::MatrixX3d& dE_dc, Eigen::VectorXd& dE_dT) const {
  for (int i = 0; i < pieces_; ++i) {
    const double t1 = T_(i), t2 = t1 * t1, t3 = t2 * t1, t4 = t3 * t1, t5 = t4 * t1;
    const auto c3 = c_.row(6 * i + 3), c4 = c_.row(6 * i + 4), c5 = c_.row(6 * i + 5);
    dE_dc.row(6 * i + 3) += 72.0 * c3 * t1 + 144.0 * c4 * t2 + 240.0 * c5 * t3;
    dE_dc.row(6 * i + 4) += 144.0 * c3 * t2 + 384.0 * c4 * t3 + 720.0 * c5 * t4;
    dE_dc.row(6 * i + 5) += 240.0 * c3 * t3 + 720.0 * c4 * t4 + 1440.0 * c5 * t5;
    // dE/dT_i is the integrand at the end of the piece.
    dE_dT(i) += piece_derivative(c_, i, 3, t1).squaredNorm();
  }
}

void Minco::propagate_gradient(const Eigen::MatrixX3d& dJ_dc, const Eigen::VectorXd& dJ_dT_explicit,
                               Gradient& g) {
  // c = A(T)^-1 b(q, w, alpha): with G = A^-T dJ/dc, dJ/db = G and
  // dJ/dT = explicit - G^T (dA/dT) c.
  adj_ = dJ_dc;
  solve_transposed_in_place(adj_);

  g.q.setZero(3, pieces_ - 1);
  g.w.setZero(3, pieces_ - 1);
  g.alpha.setZero(3, pieces_ - 1);
  g.T = dJ_dT_explicit;
  // A row evaluating the k-th derivative of piece i at T_i contributes d/dT_i of that
  // evaluation, which is the (k+1)-th derivative there.
  auto row_term = [&](int row, int i, int k) {
    return adj_.row(row).dot(piece_derivative(c_, i, k + 1, T_(i)));
  };
  for (int i = 0; i + 1 < pieces_; ++i) {
    const JunctionRows& rows = junction_rows(pins_[static_cast<size_t>(i)]);
    for (int j = 0; j < 6; ++j) {
      const JunctionRow& row = rows[static_cast<size_t>(j)];
      const int r = 6 * i + 3 + j;
      if (row.k_current >= 0) g.T(i) -= row_term(r, i, row.k_current);
      switch (row.rhs) {
        case Rhs::zero: break;
        case Rhs::q: g.q.col(i) += adj_.row(r).transpose(); break;
        case Rhs::w: g.w.col(i) += adj_.row(r).transpose(); break;
        case Rhs::alpha: g.alpha.col(i) += adj_.row(r).transpose(); break;
      }
    }
  }
  const int m = pieces_ - 1;
  g.T(m) -= row_term(n_ - 3, m, 0) + row_term(n_ - 2, m, 1) + row_term(n_ - 1, m, 2);
  for (int k = 0; k < 3; ++k) {
    g.head.col(k) = adj_.row(k).transpose();
    g.tail.col(k) = adj_.row(n_ - 3 + k).transpose();
  }
}

Trajectory Minco::trajectory() const {
  std::vector<double> durations(static_cast<size_t>(pieces_));
  std::vector<Trajectory::Coefficients> pieces(static_cast<size_t>(pieces_));
  for (int i = 0; i < pieces_; ++i) {
    durations[static_cast<size_t>(i)] = T_(i);
    pieces[static_cast<size_t>(i)] = c_.middleRows<6>(6 * i).transpose();
  }
  return Trajectory(std::move(durations), std::move(pieces));
}

}  // namespace stoft::planners
