#pragma once
// Private to the solvers target: a QpProblem's constraints as the in-tree dual active-set
// solvers ("inhouse", "inhouse_dense") see them, shared by both.
//
// Constraint c in [0, m + n): c < m is row c of A, otherwise the bound on x_(c - m). An id is
// 2c + side: side 0 is n'x >= lower, side 1 is -n'x >= -upper (n = a_c, or e_j for a bound), so
// every two-sided row is up to two one-sided constraints; lower == upper is an equality.
//
// bind() gathers A's non-zeros row by row into compact storage (through the problem's
// row_pattern, or a pattern extracted from the dense A in one pass): every later product with a
// row then reads a few contiguous entries instead of a strided row of the column-major A. The
// MPC's rows have two non-zeros, so a pass over all rows costs ~2m multiply-adds.
// Workspace is sized once for n_max, m_max: nothing allocates after construction.

#include <vector>

#include "stoft/solvers/qp.h"

namespace stoft::solvers::detail {

class QpConstraints {
 public:
  QpConstraints(int n_max, int m_max);

  // Reads p's constraints (p must outlive the use of this object, and be validated).
  void bind(const QpProblem& p);

  int rows() const { return m_; }
  int variables() const { return n_; }

  bool is_equality(int c) const {
    return c < m_ ? lower_[c] == upper_[c] : x_lower_[c - m_] == x_upper_[c - m_];
  }
  // b of n_id' x >= b (may be -infinity: that side has no bound)
  double bound_of(int id) const {
    const int c = id / 2;
    if (c < m_) return id % 2 == 0 ? lower_[c] : -upper_[c];
    return id % 2 == 0 ? x_lower_[c - m_] : -x_upper_[c - m_];
  }
  double row_dot(int i, const double* x) const {
    double sum = 0.0;
    for (int k = start_[i]; k < start_[i + 1]; ++k) sum += values_[k] * x[columns_[k]];
    return sum;
  }
  // n_id' x
  double normal_dot(int id, const double* x) const {
    const int c = id / 2;
    const double value = c < m_ ? row_dot(c, x) : x[c - m_];
    return id % 2 == 0 ? value : -value;
  }
  // The first column where n_id may be non-zero (n for an empty row).
  int first_column(int id) const {
    const int c = id / 2;
    return c < m_ ? first_[static_cast<std::size_t>(c)] : c - m_;
  }
  // v = n_id (v has n entries; every entry is written).
  void normal(int id, double* v) const;
  // |a_i| (at least the smallest normal double, so that it divides safely)
  double row_norm(int i) const;

  // The most violated inactive constraint (equalities first, then the largest violation per
  // unit normal), with its slack n'x - b < 0 in *slack; -1 when every constraint holds within
  // tolerance (1 + |b|). is_active has an entry per constraint c (either side).
  int most_violated(const double* x, const char* is_active, double tolerance,
                    double* slack) const;

  // max over the rows and bounds of how far x lies outside them (0 when feasible).
  double violation(const double* x) const;

 private:
  int n_ = 0;
  int m_ = 0;
  const double* lower_ = nullptr;
  const double* upper_ = nullptr;
  const double* x_lower_ = nullptr;
  const double* x_upper_ = nullptr;
  std::vector<int> start_;     // m + 1
  std::vector<int> columns_;   // the gathered pattern
  std::vector<double> values_;
  std::vector<int> first_;     // per row
};

}  // namespace stoft::solvers::detail
