#include "stoft/planners/minco.h"

#include <algorithm>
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

}  // namespace

void Minco::setup(const BoundaryState& head, const BoundaryState& tail,
                  const std::vector<bool>& velocity_pinned) {
  head_ = head;
  tail_ = tail;
  pinned_ = velocity_pinned;
  pieces_ = static_cast<int>(velocity_pinned.size()) + 1;
  n_ = 6 * pieces_;
  band_.setZero(n_, 2 * kBand + 1);
  b_.setZero(n_, 3);
  c_.setZero(n_, 3);
  adj_.setZero(n_, 3);
  T_.setOnes(pieces_);
}

void Minco::fill_matrix() {
  band_.setZero();
  auto set_row = [&](int row, int col0, const Eigen::Matrix<double, 1, 6>& values) {
    for (int j = 0; j < 6; ++j) {
      if (values(j) != 0.0) band_(row, col0 + j - row + kBand) = values(j);
    }
  };
  auto set = [&](int row, int col, double value) { band_(row, col - row + kBand) = value; };

  // Head: p, v, a of piece 0 at t = 0.
  set(0, 0, 1.0);
  set(1, 1, 1.0);
  set(2, 2, 2.0);
  for (int i = 0; i + 1 < pieces_; ++i) {
    const double T = T_(i);
    const int r = 6 * i + 3;  // first row of junction i
    const int cur = 6 * i;
    const int nxt = 6 * (i + 1);
    // Jerk continuity in both cases.
    set_row(r, cur, derivative_row(3, T));
    set(r, nxt + 3, -6.0);
    if (!pinned_[static_cast<size_t>(i)]) {
      set_row(r + 1, cur, derivative_row(4, T));  // snap continuity
      set(r + 1, nxt + 4, -24.0);
      set_row(r + 2, cur, derivative_row(0, T));  // p_i(T) = q_i
      set_row(r + 3, cur, derivative_row(0, T));  // position continuity
      set(r + 3, nxt + 0, -1.0);
      set_row(r + 4, cur, derivative_row(1, T));  // velocity continuity
      set(r + 4, nxt + 1, -1.0);
    } else {
      set_row(r + 1, cur, derivative_row(1, T));  // v_i(T) = w_i
      set_row(r + 2, cur, derivative_row(0, T));  // p_i(T) = q_i
      set(r + 3, nxt + 0, 1.0);                   // p_{i+1}(0) = q_i
      set(r + 4, nxt + 1, 1.0);                   // v_{i+1}(0) = w_i
    }
    set_row(r + 5, cur, derivative_row(2, T));  // acceleration continuity
    set(r + 5, nxt + 2, -2.0);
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
                     const Eigen::VectorXd& T) {
  assert(q.cols() == pieces_ - 1 && w.cols() == pieces_ - 1 && T.size() == pieces_);
  T_ = T;
  fill_matrix();
  factorize();

  b_.setZero();
  b_.row(0) = head_.col(0).transpose();
  b_.row(1) = head_.col(1).transpose();
  b_.row(2) = head_.col(2).transpose();
  for (int i = 0; i + 1 < pieces_; ++i) {
    const int r = 6 * i + 3;
    b_.row(r + 2) = q.col(i).transpose();
    if (pinned_[static_cast<size_t>(i)]) {
      b_.row(r + 1) = w.col(i).transpose();
      b_.row(r + 3) = q.col(i).transpose();
      b_.row(r + 4) = w.col(i).transpose();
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
                               Eigen::Matrix3Xd& dJ_dq, Eigen::Matrix3Xd& dJ_dw,
                               Eigen::VectorXd& dJ_dT, BoundaryState* dJ_dhead,
                               BoundaryState* dJ_dtail) {
  // c = A(T)^-1 b(q, w): with G = A^-T dJ/dc, dJ/db = G and dJ/dT = explicit - G^T (dA/dT) c.
  adj_ = dJ_dc;
  solve_transposed_in_place(adj_);

  dJ_dq.setZero(3, pieces_ - 1);
  dJ_dw.setZero(3, pieces_ - 1);
  dJ_dT = dJ_dT_explicit;
  // Each row evaluating the k-th derivative of piece i at T_i contributes d/dT_i of that
  // evaluation, which is the (k+1)-th derivative there.
  auto row_term = [&](int row, int i, int k) {
    return adj_.row(row).dot(piece_derivative(c_, i, k + 1, T_(i)));
  };
  for (int i = 0; i + 1 < pieces_; ++i) {
    const int r = 6 * i + 3;
    double d = row_term(r, i, 3) + row_term(r + 2, i, 0) + row_term(r + 5, i, 2);
    if (!pinned_[static_cast<size_t>(i)]) {
      d += row_term(r + 1, i, 4) + row_term(r + 3, i, 0) + row_term(r + 4, i, 1);
      dJ_dq.col(i) = adj_.row(r + 2).transpose();
    } else {
      d += row_term(r + 1, i, 1);
      dJ_dq.col(i) = (adj_.row(r + 2) + adj_.row(r + 3)).transpose();
      dJ_dw.col(i) = (adj_.row(r + 1) + adj_.row(r + 4)).transpose();
    }
    dJ_dT(i) -= d;
  }
  const int m = pieces_ - 1;
  dJ_dT(m) -= row_term(n_ - 3, m, 0) + row_term(n_ - 2, m, 1) + row_term(n_ - 1, m, 2);

  if (dJ_dhead) {
    for (int k = 0; k < 3; ++k) dJ_dhead->col(k) = adj_.row(k).transpose();
  }
  if (dJ_dtail) {
    for (int k = 0; k < 3; ++k) dJ_dtail->col(k) = adj_.row(n_ - 3 + k).transpose();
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
