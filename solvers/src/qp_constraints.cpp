#include "qp_constraints.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stoft::solvers::detail {

QpConstraints::QpConstraints(int n_max, int m_max) {
  const auto m = static_cast<std::size_t>(m_max);
  const auto nm = m * static_cast<std::size_t>(n_max);
  start_.assign(m + 1, 0);
  columns_.assign(nm, 0);
  values_.assign(nm, 0.0);
  first_.assign(m, 0);
}

void QpConstraints::bind(const QpProblem& p) {
  n_ = p.variables();
  m_ = p.rows();
  lower_ = p.lower.data();
  upper_ = p.upper.data();
  x_lower_ = p.x_lower.data();
  x_upper_ = p.x_upper.data();
  const auto& A = p.constraints;
  int k = 0;
  start_[0] = 0;
  if (!p.row_pattern.empty()) {
    const int* row_start = p.row_pattern.row_start.data();
    const int* columns = p.row_pattern.columns.data();
    for (int i = 0; i < m_; ++i) {
      int first = n_;
      for (int e = row_start[i]; e < row_start[i + 1]; ++e) {
        const int j = columns[e];
        columns_[static_cast<std::size_t>(k)] = j;
        values_[static_cast<std::size_t>(k++)] = A(i, j);
        first = std::min(first, j);
      }
      start_[static_cast<std::size_t>(i) + 1] = k;
      first_[static_cast<std::size_t>(i)] = first;
    }
    return;
  }
  for (int i = 0; i < m_; ++i) start_[static_cast<std::size_t>(i) + 1] = 0;
  // Column by column (A is column-major), counting each row's entries first.
  for (int j = 0; j < n_; ++j) {
    for (int i = 0; i < m_; ++i) start_[static_cast<std::size_t>(i) + 1] += A(i, j) != 0.0;
  }
  for (int i = 0; i < m_; ++i) {
    start_[static_cast<std::size_t>(i) + 1] += start_[static_cast<std::size_t>(i)];
  }
  // first_ doubles as each row's fill position while scattering, then takes its real meaning.
  std::vector<int>& fill = first_;
  for (int i = 0; i < m_; ++i) fill[static_cast<std::size_t>(i)] = start_[static_cast<std::size_t>(i)];
  for (int j = 0; j < n_; ++j) {
    for (int i = 0; i < m_; ++i) {
      const double a = A(i, j);
      if (a == 0.0) continue;
      const auto e = static_cast<std::size_t>(fill[static_cast<std::size_t>(i)]++);
      columns_[e] = j;
      values_[e] = a;
    }
  }
  for (int i = 0; i < m_; ++i) {
    const int s = start_[static_cast<std::size_t>(i)];
    fill[static_cast<std::size_t>(i)] =
        s < start_[static_cast<std::size_t>(i) + 1] ? columns_[static_cast<std::size_t>(s)] : n_;
  }
}

void QpConstraints::normal(int id, double* v) const {
  const int c = id / 2;
  const double sign = id % 2 == 0 ? 1.0 : -1.0;
  std::fill(v, v + n_, 0.0);
  if (c >= m_) {
    v[c - m_] = sign;
    return;
  }
  for (int k = start_[c]; k < start_[c + 1]; ++k) v[columns_[k]] += sign * values_[k];
}

double QpConstraints::row_norm(int i) const {
  double sum = 0.0;
  for (int k = start_[i]; k < start_[i + 1]; ++k) sum += values_[k] * values_[k];
  return std::max(std::sqrt(sum), std::numeric_limits<double>::min());
}

int QpConstraints::most_violated(const double* x, const char* is_active, double tolerance,
                                 double* slack) const {
  int best = -1;
  double best_score = 0.0;
  bool best_is_equality = false;
  const auto consider = [&](int c, double value, double lo, double hi) {
    if (is_active[c] != 0) return;
    const double lo_violation = lo - value;  // > 0 when violated
    const double hi_violation = value - hi;
    const int side = lo_violation >= hi_violation ? 0 : 1;
    const double violation = side == 0 ? lo_violation : hi_violation;
    const double b = side == 0 ? lo : hi;
    if (!(violation > tolerance * (1.0 + std::abs(b)))) return;
    const bool equality = lo == hi;
    if (best_is_equality && !equality) return;
    const double score = violation / (c < m_ ? row_norm(c) : 1.0);
    if ((equality && !best_is_equality) || score > best_score) {
      best = 2 * c + side;
      best_score = score;
      best_is_equality = equality;
      *slack = -violation;
    }
  };
  for (int i = 0; i < m_; ++i) consider(i, row_dot(i, x), lower_[i], upper_[i]);
  for (int j = 0; j < n_; ++j) consider(m_ + j, x[j], x_lower_[j], x_upper_[j]);
  return best;
}

double QpConstraints::violation(const double* x) const {
  double worst = 0.0;
  for (int i = 0; i < m_; ++i) {
    const double v = row_dot(i, x);
    worst = std::max({worst, lower_[i] - v, v - upper_[i]});
  }
  for (int j = 0; j < n_; ++j) worst = std::max({worst, x_lower_[j] - x[j], x[j] - x_upper_[j]});
  return worst;
}

}  // namespace stoft::solvers::detail
