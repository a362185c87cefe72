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
  band_.assign(static_cast<size_t>(n_) * kWidth, 0.0);
  rhs_.assign(static_cast<size_t>(n_) * 3, 0.0);
  c_.setZero(n_, 3);
  adj_.setZero(n_, 3);
  T_.setOnes(pieces_);
  decoupled_ = !force_band_ && std::all_of(pins_.begin(), pins_.end(),
                                           [](Pin pin) { return pin == Pin::acceleration; });
  ends_.assign(static_cast<size_t>(2 * pieces_), BoundaryState::Zero());
}

void Minco::piece_ends(int i, const Eigen::Matrix3Xd& q, const Eigen::Matrix3Xd& w,
                       const Eigen::Matrix3Xd& alpha, BoundaryState& from, BoundaryState& to) const {
  if (i == 0) {
    from = head_;
  } else {
    from << q.col(i - 1), w.col(i - 1), alpha.col(i - 1);
  }
  if (i == pieces_ - 1) {
    to = tail_;
  } else {
    to << q.col(i), w.col(i), alpha.col(i);
  }
}

// The quintic with p, v, a = (p0, v0, a0) at 0 and (p1, v1, a1) at T, h = p1 - p0:
//   c0 = p0, c1 = v0, c2 = a0 / 2,
//   c3 =  10 h / T^3 - (6 v0 + 4 v1) / T^2 - (3 a0 - a1) / (2 T),
//   c4 = -15 h / T^4 + (8 v0 + 7 v1) / T^3 + (3 a0 - 2 a1) / (2 T^2),
//   c5 =   6 h / T^5 - 3 (v0 + v1) / T^4 + (a1 - a0) / (2 T^3).
void Minco::generate_decoupled(const Eigen::Matrix3Xd& q, const Eigen::Matrix3Xd& w,
                               const Eigen::Matrix3Xd& alpha) {
  for (int i = 0; i < pieces_; ++i) {
    BoundaryState& from = ends_[static_cast<size_t>(2 * i)];
    BoundaryState& to = ends_[static_cast<size_t>(2 * i + 1)];
    piece_ends(i, q, w, alpha, from, to);
    const double t1 = 1.0 / T_(i), t2 = t1 * t1, t3 = t2 * t1, t4 = t3 * t1, t5 = t4 * t1;
    const Eigen::Vector3d h = to.col(0) - from.col(0);
    const Eigen::Vector3d &v0 = from.col(1), &v1 = to.col(1), &a0 = from.col(2), &a1 = to.col(2);
    c_.row(6 * i) = from.col(0).transpose();
    c_.row(6 * i + 1) = v0.transpose();
    c_.row(6 * i + 2) = (0.5 * a0).transpose();
    c_.row(6 * i + 3) = (10.0 * t3 * h - t2 * (6.0 * v0 + 4.0 * v1) - 0.5 * t1 * (3.0 * a0 - a1)).transpose();
    c_.row(6 * i + 4) =
        (-15.0 * t4 * h + t3 * (8.0 * v0 + 7.0 * v1) + 0.5 * t2 * (3.0 * a0 - 2.0 * a1)).transpose();
    c_.row(6 * i + 5) = (6.0 * t5 * h - 3.0 * t4 * (v0 + v1) + 0.5 * t3 * (a1 - a0)).transpose();
  }
}

void Minco::propagate_decoupled(const Eigen::MatrixX3d& dJ_dc, Gradient& g) const {
  for (int i = 0; i < pieces_; ++i) {
    const BoundaryState& from = ends_[static_cast<size_t>(2 * i)];
    const BoundaryState& to = ends_[static_cast<size_t>(2 * i + 1)];
    const double t1 = 1.0 / T_(i), t2 = t1 * t1, t3 = t2 * t1, t4 = t3 * t1, t5 = t4 * t1,
                 t6 = t5 * t1;
    const Eigen::Vector3d G0 = dJ_dc.row(6 * i).transpose(), G1 = dJ_dc.row(6 * i + 1).transpose(),
                          G2 = dJ_dc.row(6 * i + 2).transpose(), G3 = dJ_dc.row(6 * i + 3).transpose(),
                          G4 = dJ_dc.row(6 * i + 4).transpose(), G5 = dJ_dc.row(6 * i + 5).transpose();
    // Partials of the coefficients (above) with respect to the end states, transposed onto G.
    const Eigen::Vector3d dp1 = 10.0 * t3 * G3 - 15.0 * t4 * G4 + 6.0 * t5 * G5;
    BoundaryState d_from, d_to;
    d_from.col(0) = G0 - dp1;
    d_to.col(0) = dp1;
    d_from.col(1) = G1 - 6.0 * t2 * G3 + 8.0 * t3 * G4 - 3.0 * t4 * G5;
    d_to.col(1) = -4.0 * t2 * G3 + 7.0 * t3 * G4 - 3.0 * t4 * G5;
    d_from.col(2) = 0.5 * G2 - 1.5 * t1 * G3 + 1.5 * t2 * G4 - 0.5 * t3 * G5;
    d_to.col(2) = 0.5 * t1 * G3 - t2 * G4 + 0.5 * t3 * G5;
    // And with respect to T.
    const Eigen::Vector3d h = to.col(0) - from.col(0);
    const Eigen::Vector3d &v0 = from.col(1), &v1 = to.col(1), &a0 = from.col(2), &a1 = to.col(2);
    const Eigen::Vector3d dc3 = -30.0 * t4 * h + 2.0 * t3 * (6.0 * v0 + 4.0 * v1) + 0.5 * t2 * (3.0 * a0 - a1);
    const Eigen::Vector3d dc4 =
        60.0 * t5 * h - 3.0 * t4 * (8.0 * v0 + 7.0 * v1) - t3 * (3.0 * a0 - 2.0 * a1);
    const Eigen::Vector3d dc5 = -30.0 * t6 * h + 12.0 * t5 * (v0 + v1) - 1.5 * t4 * (a1 - a0);
    g.T(i) += G3.dot(dc3) + G4.dot(dc4) + G5.dot(dc5);
    if (i == 0) {
      g.head = d_from;
    } else {
      g.q.col(i - 1) += d_from.col(0);
      g.w.col(i - 1) += d_from.col(1);
      g.alpha.col(i - 1) += d_from.col(2);
    }
    if (i == pieces_ - 1) {
      g.tail = d_to;
    } else {
      g.q.col(i) += d_to.col(0);
      g.w.col(i) += d_to.col(1);
      g.alpha.col(i) += d_to.col(2);
    }
  }
}

void Minco::fill_matrix() {
  std::fill(band_.begin(), band_.end(), 0.0);
  double* band = band_.data();
  auto set = [&](int row, int col, double value) { band[row * kWidth + (col - row + kBand)] = value; };
  auto set_row = [&](int row, int col0, const Eigen::Matrix<double, 1, 6>& values) {
    double* out = band + row * kWidth + (col0 - row + kBand);
    for (int j = 0; j < 6; ++j) out[j] = values(j);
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
// every pivot is a nonzero structural entry, and the fill-in stays within the band. Rows are
// stored contiguously (row r, column c at r * kWidth + c - r + kBand), so the elimination's
// inner loop runs over consecutive doubles.
void Minco::factorize() {
  double* band = band_.data();
  for (int k = 0; k < n_; ++k) {
    const double* pivot_row = band + k * kWidth + kBand;  // A(k, k), A(k, k + 1), ...
    const double inv_pivot = 1.0 / pivot_row[0];
    const int last_row = std::min(n_ - 1, k + kBand);
    const int width = std::min(n_ - 1, k + kBand) - k;  // columns right of the pivot
    for (int i = k + 1; i <= last_row; ++i) {
      double* row = band + i * kWidth + (k - i + kBand);  // A(i, k), A(i, k + 1), ...
      if (row[0] == 0.0) continue;
      const double l = row[0] * inv_pivot;
      row[0] = l;
      for (int j = 1; j <= width; ++j) row[j] -= l * pivot_row[j];
    }
  }
}

void Minco::solve_in_place(double* b) const {
  const double* band = band_.data();
  for (int i = 0; i < n_; ++i) {
    const double* row = band + i * kWidth + kBand;  // row[j - i] = A(i, j)
    double* bi = b + 3 * i;
    for (int j = std::max(0, i - kBand); j < i; ++j) {
      const double l = row[j - i];
      bi[0] -= l * b[3 * j];
      bi[1] -= l * b[3 * j + 1];
      bi[2] -= l * b[3 * j + 2];
    }
  }
  for (int i = n_ - 1; i >= 0; --i) {
    const double* row = band + i * kWidth + kBand;
    double* bi = b + 3 * i;
    for (int j = i + 1; j <= std::min(n_ - 1, i + kBand); ++j) {
      const double u = row[j - i];
      bi[0] -= u * b[3 * j];
      bi[1] -= u * b[3 * j + 1];
      bi[2] -= u * b[3 * j + 2];
    }
    const double inv = 1.0 / row[0];
    bi[0] *= inv;
    bi[1] *= inv;
    bi[2] *= inv;
  }
}

void Minco::solve_transposed_in_place(double* b) const {
  // A = L U, A^T = U^T L^T: forward with U^T (column i of U is read down the band), then
  // backward with L^T (unit diagonal).
  const double* band = band_.data();
  auto at = [band](int r, int c) { return band[r * kWidth + (c - r + kBand)]; };
  for (int i = 0; i < n_; ++i) {
    double* bi = b + 3 * i;
    for (int j = std::max(0, i - kBand); j < i; ++j) {
      const double u = at(j, i);
      bi[0] -= u * b[3 * j];
      bi[1] -= u * b[3 * j + 1];
      bi[2] -= u * b[3 * j + 2];
    }
    const double inv = 1.0 / at(i, i);
    bi[0] *= inv;
    bi[1] *= inv;
    bi[2] *= inv;
  }
  for (int i = n_ - 1; i >= 0; --i) {
    double* bi = b + 3 * i;
    for (int j = i + 1; j <= std::min(n_ - 1, i + kBand); ++j) {
      const double l = at(j, i);
      bi[0] -= l * b[3 * j];
      bi[1] -= l * b[3 * j + 1];
      bi[2] -= l * b[3 * j + 2];
    }
  }
}

void Minco::generate(const Eigen::Matrix3Xd& q, const Eigen::Matrix3Xd& w,
                     const Eigen::Matrix3Xd& alpha, const Eigen::VectorXd& T) {
  assert(q.cols() == pieces_ - 1 && w.cols() == pieces_ - 1 && alpha.cols() == pieces_ - 1);
  assert(T.size() == pieces_);
  T_ = T;
  if (decoupled_) {
    generate_decoupled(q, w, alpha);
    return;
  }
  fill_matrix();
  factorize();

  double* b = rhs_.data();
  std::fill(rhs_.begin(), rhs_.end(), 0.0);
  auto put = [b](int row, const auto& value) {
    b[3 * row] = value(0);
    b[3 * row + 1] = value(1);
    b[3 * row + 2] = value(2);
  };
  for (int k = 0; k < 3; ++k) put(k, head_.col(k));
  for (int i = 0; i + 1 < pieces_; ++i) {
    const JunctionRows& rows = junction_rows(pins_[static_cast<size_t>(i)]);
    for (int j = 0; j < 6; ++j) {
      switch (rows[static_cast<size_t>(j)].rhs) {
        case Rhs::zero: break;
        case Rhs::q: put(6 * i + 3 + j, q.col(i)); break;
        case Rhs::w: put(6 * i + 3 + j, w.col(i)); break;
        case Rhs::alpha: put(6 * i + 3 + j, alpha.col(i)); break;
      }
    }
  }
  for (int k = 0; k < 3; ++k) put(n_ - 3 + k, tail_.col(k));

  solve_in_place(b);
  for (int r = 0; r < n_; ++r) c_.row(r) = Eigen::Map<const Eigen::RowVector3d>(b + 3 * r);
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
  if (decoupled_) {
    g.q.setZero(3, pieces_ - 1);
    g.w.setZero(3, pieces_ - 1);
    g.alpha.setZero(3, pieces_ - 1);
    g.T = dJ_dT_explicit;
    propagate_decoupled(dJ_dc, g);
    return;
  }
  // c = A(T)^-1 b(q, w, alpha): with G = A^-T dJ/dc, dJ/db = G and
  // dJ/dT = explicit - G^T (dA/dT) c.
  double* b = rhs_.data();
  for (int r = 0; r < n_; ++r) Eigen::Map<Eigen::RowVector3d>(b + 3 * r) = dJ_dc.row(r);
  solve_transposed_in_place(b);
  for (int r = 0; r < n_; ++r) adj_.row(r) = Eigen::Map<const Eigen::RowVector3d>(b + 3 * r);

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
