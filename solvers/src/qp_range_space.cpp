// The in-tree QP backend "inhouse": Goldfarb-Idnani's dual active-set method in range-space
// form, doing only the work a problem needs.
//
// With H = L L' (Cholesky) and y = L' x the problem becomes min 1/2 |y|^2 + h'y, h = L^-1 g,
// with constraint normals v = L^-1 n. The active set's transformed normals V = L^-1 N are kept
// as a thin QR factor V = Q R (Q: n x q orthonormal columns, R: q x q upper triangular), which
// is all the dual method needs:
//   primal step  z = L^-T (v - Q Q' v)   (the part of v outside the active span, mapped back),
//   dual step    r = R^-1 Q' v,
//   full step    t = -slack / |v - Q Q' v|^2.
// This is the dense method's J = L^-T [Q Q2] without ever forming J or Q2: a solve with no
// violated constraint costs the Cholesky factor, two triangular solves for the unconstrained
// minimum x = -L^-T L^-1 g and one pass over the rows; each added constraint costs one forward
// solve started at its first non-zero column (a bound e_j starts at j), one Gram-Schmidt step
// against the q active columns (repeated once, which keeps Q orthonormal to roundoff) and one
// backward solve; each dropped constraint costs Givens rotations on q columns. The dense method
// spends n^3/3 on J and O(n^2) per rotation sweep on every change instead.
//
// Rows are read through QpProblem::row_pattern when one is given (the MPC's rows have two
// non-zeros), otherwise through a pattern this solver extracts from the dense A (one pass).
// Variable bounds are constraints with n = +-e_j, read straight off x. Every row lower <= a'x <=
// upper is up to two one-sided constraints n'x >= b; lower == upper is an equality, added first
// and never dropped. Warm start: the previous active set is re-added (in its order) and the
// minimum on it taken in closed form; wrong-signed multipliers are dropped until the point is
// dual feasible. Workspace is sized once for n_max, m_max: solve() allocates nothing.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "backends.h"
#include "dense_kernels.h"
#include "qp_backends.h"

namespace stoft::solvers::detail {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

class RangeSpaceQp final : public QpSolver {
 public:
  RangeSpaceQp(const QpOptions& options, int n_max, int m_max)
      : options_(options), n_max_(n_max), m_max_(m_max) {
    const auto n = static_cast<Eigen::Index>(n_max);
    L_.setZero(n, n);
    Q_.setZero(n, n);
    R_.setZero(n, n);
    for (Eigen::VectorXd* v : {&h_, &y_, &v_, &w_, &tail_, &z_, &r_, &u_, &s_, &zb_}) {
      v->setZero(n);
    }
    y_rows_.setZero(m_max);
    active_.assign(static_cast<std::size_t>(n_max), 0);
    previous_.assign(static_cast<std::size_t>(n_max), 0);
    is_active_.assign(static_cast<std::size_t>(m_max + n_max), 0);
    own_start_.assign(static_cast<std::size_t>(m_max) + 1, 0);
    own_columns_.assign(static_cast<std::size_t>(m_max) * static_cast<std::size_t>(n_max), 0);
    first_column_.assign(static_cast<std::size_t>(m_max), 0);
  }

  std::string_view name() const override { return "inhouse"; }

  Eigen::Ref<const Eigen::VectorXd> row_multipliers() const override { return y_rows_.head(m_); }
  Eigen::Ref<const Eigen::VectorXd> bound_multipliers() const override { return zb_.head(n_); }
  void reset() override { previous_count_ = 0; }

  Summary solve(const QpProblem& problem, Eigen::Ref<Eigen::VectorXd> x) override {
    const Clock::time_point start = Clock::now();
    Summary summary;
    summary.backend = "inhouse";
    std::string why;
    if (!check_sizes(problem, x, n_max_, m_max_, &why)) {
      summary.termination = Termination::invalid_input;
      summary.message = std::move(why);
      return summary;
    }
    const bool sizes_changed = problem.variables() != n_ || problem.rows() != m_;
    n_ = problem.variables();
    m_ = problem.rows();
    // Multipliers of an unsuccessful solve must not pass for a certificate.
    y_rows_.head(m_).setZero();
    zb_.head(n_).setZero();
    use_pattern(problem);
    summary.termination = run(problem, x, options_.warm_start && !sizes_changed, summary);
    // x'Hx = |L'x|^2 = |y|^2, y tracked along x.
    summary.final_cost = 0.5 * y_.head(n_).squaredNorm() + problem.gradient.dot(x);
    summary.initial_cost = summary.final_cost;
    summary.max_constraint_violation = violation(problem, x);
    summary.wall_time_s = std::chrono::duration<double>(Clock::now() - start).count();
    return summary;
  }

 private:
  // --- rows through their pattern ----------------------------------------------------------
  // The caller's pattern, or one extracted from the dense A; first_column_ per row for the
  // forward solves.
  void use_pattern(const QpProblem& p) {
    if (!p.row_pattern.empty()) {
      start_ = p.row_pattern.row_start.data();
      columns_ = p.row_pattern.columns.data();
    } else {
      int k = 0;
      own_start_[0] = 0;
      for (int i = 0; i < m_; ++i) {
        for (int j = 0; j < n_; ++j) {
          if (p.constraints(i, j) != 0.0) own_columns_[static_cast<std::size_t>(k++)] = j;
        }
        own_start_[static_cast<std::size_t>(i) + 1] = k;
      }
      start_ = own_start_.data();
      columns_ = own_columns_.data();
    }
    for (int i = 0; i < m_; ++i) {
      int first = n_;
      for (int k = start_[i]; k < start_[i + 1]; ++k) first = std::min(first, columns_[k]);
      first_column_[static_cast<std::size_t>(i)] = first;
    }
  }

  double row_dot(const QpProblem& p, int i, const Eigen::Ref<const Eigen::VectorXd>& x) const {
    double sum = 0.0;
    for (int k = start_[i]; k < start_[i + 1]; ++k) sum += p.constraints(i, columns_[k]) * x[columns_[k]];
    return sum;
  }
  double row_norm(const QpProblem& p, int i) const {
    double sum = 0.0;
    for (int k = start_[i]; k < start_[i + 1]; ++k) {
      const double a = p.constraints(i, columns_[k]);
      sum += a * a;
    }
    return std::max(std::sqrt(sum), std::numeric_limits<double>::min());
  }

  // --- constraint access ------------------------------------------------------------------
  // Constraint c in [0, m + n): c < m is row c of A, otherwise the bound on x_(c - m). An id is
  // 2c + side: side 0 is n'x >= lower, side 1 is -n'x >= -upper.
  bool is_equality(const QpProblem& p, int c) const {
    return c < m_ ? p.lower[c] == p.upper[c] : p.x_lower[c - m_] == p.x_upper[c - m_];
  }
  double bound_of(const QpProblem& p, int id) const {
    const int c = id / 2;
    if (c < m_) return id % 2 == 0 ? p.lower[c] : -p.upper[c];
    return id % 2 == 0 ? p.x_lower[c - m_] : -p.x_upper[c - m_];
  }
  double normal_dot(const QpProblem& p, int id, const Eigen::Ref<const Eigen::VectorXd>& x) const {
    const int c = id / 2;
    const double value = c < m_ ? row_dot(p, c, x) : x[c - m_];
    return id % 2 == 0 ? value : -value;
  }

  // v = L^-1 n_id, by a forward solve from the normal's first non-zero column (v is zero above).
  void transformed_normal(const QpProblem& p, int id) {
    const int c = id / 2;
    const double sign = id % 2 == 0 ? 1.0 : -1.0;
    const int first = c < m_ ? first_column_[static_cast<std::size_t>(c)] : c - m_;
    v_.head(n_).setZero();
    if (first >= n_) return;  // an empty row
    if (c < m_) {
      for (int k = start_[c]; k < start_[c + 1]; ++k) {
        v_[columns_[k]] += sign * p.constraints(c, columns_[k]);
      }
    } else {
      v_[first] = sign;
    }
    kernels_.forward(L_.data(), ld(), n_, first, v_.data());
  }

  // w = Q' v and tail = v - Q w, Gram-Schmidt repeated once (twice is enough: Giraud et al.).
  // Returns |tail|^2; *dependent when tail is below kDependence |v| (n in the active span).
  double project(bool* dependent) {
    const auto v = v_.head(n_);
    auto tail = tail_.head(n_);
    tail = v;
    if (q_ > 0) {
      const auto Q = Q_.topLeftCorner(n_, q_);
      w_.head(q_).noalias() = Q.transpose() * tail;
      tail.noalias() -= Q * w_.head(q_);
      s_.head(q_).noalias() = Q.transpose() * tail;
      tail.noalias() -= Q * s_.head(q_);
      w_.head(q_) += s_.head(q_);
    }
    const double tail2 = tail.squaredNorm();
    *dependent = !(std::sqrt(tail2) > kDependence * v.norm()) || tail2 == 0.0;
    return tail2;
  }

  // Appends the constraint whose projection is in w_, tail_ (|tail| = tail_norm): Q gains
  // tail / |tail|, R the column [w; |tail|].
  void add_to_factorization(int id, double tail_norm) {
    Q_.col(q_).head(n_) = tail_.head(n_) / tail_norm;
    R_.col(q_).head(q_) = w_.head(q_);
    R_(q_, q_) = tail_norm;
    active_[static_cast<std::size_t>(q_)] = id;
    is_active_[static_cast<std::size_t>(id / 2)] = 1;
    ++q_;
  }

  // Removes active constraint l: R loses column l and is made triangular again by rotations on
  // rows (l, l+1), ...; Q's columns take the same rotations (V = Q R = (Q G')(G R)), and the
  // last column, now outside the active span, is dropped.
  void drop_from_factorization(int l) {
    is_active_[static_cast<std::size_t>(active_[static_cast<std::size_t>(l)] / 2)] = 0;
    for (int k = l; k + 1 < q_; ++k) {
      R_.col(k).head(k + 2) = R_.col(k + 1).head(k + 2);
      active_[static_cast<std::size_t>(k)] = active_[static_cast<std::size_t>(k + 1)];
      u_[k] = u_[k + 1];
    }
    --q_;
    for (int j = l; j < q_; ++j) {
      const double a = R_(j, j);
      const double b = R_(j + 1, j);
      if (b == 0.0) continue;
      const double h = std::hypot(a, b);
      const double c = a / h;
      const double s = b / h;
      for (int k = j; k < q_; ++k) {
        const double rj = R_(j, k);
        const double rj1 = R_(j + 1, k);
        R_(j, k) = c * rj + s * rj1;
        R_(j + 1, k) = -s * rj + c * rj1;
      }
      R_(j + 1, j) = 0.0;
      double* __restrict qa = Q_.col(j).data();
      double* __restrict qb = Q_.col(j + 1).data();
      for (int k = 0; k < n_; ++k) {
        const double ak = qa[k];
        const double bk = qb[k];
        qa[k] = c * ak + s * bk;
        qb[k] = -s * ak + c * bk;
      }
    }
    R_.col(q_).head(q_ + 1).setZero();
  }

  // r = R^-1 w
  void dual_direction() {
    for (int i = q_ - 1; i >= 0; --i) {
      double sum = w_[i];
      for (int k = i + 1; k < q_; ++k) sum -= R_(i, k) * r_[k];
      r_[i] = sum / R_(i, i);
    }
  }

  // --- setup ------------------------------------------------------------------------------
  // L L' = H (lower triangle of H read: contiguous column segments, where the upper one would
  // be read across the column stride; validate holds H symmetric). False when H is not
  // positive definite.
  bool factor(const QpProblem& p) {
    for (int j = 0; j < n_; ++j) L_.col(j).segment(j, n_ - j) = p.hessian.col(j).segment(j, n_ - j);
    return kernels_.cholesky(L_.data(), ld(), n_);
  }
  int ld() const { return static_cast<int>(L_.outerStride()); }

  // x = L^-T y
  void x_from_y(Eigen::Ref<Eigen::VectorXd> x) {
    x = y_.head(n_);
    kernels_.backward(L_.data(), ld(), n_, x.data());
  }

  // Re-adds the previous solve's active set, then sets y (and x) and u to the minimum on that
  // set, y = Q R^-T b - (I - Q Q') h, u = R^-1 (R^-T b + Q' h), dropping wrong-signed inequality
  // multipliers until none is left.
  void warm_start(const QpProblem& p, Eigen::Ref<Eigen::VectorXd> x) {
    for (int k = 0; k < previous_count_; ++k) {
      const int id = previous_[static_cast<std::size_t>(k)];
      if (is_active_[static_cast<std::size_t>(id / 2)] != 0) continue;
      if (!std::isfinite(bound_of(p, id))) continue;  // that side has no bound any more
      transformed_normal(p, id);
      bool dependent = false;
      const double tail2 = project(&dependent);
      if (!dependent) add_to_factorization(id, std::sqrt(tail2));  // a dependent one is left out
    }
    while (q_ > 0) {
      // s = R^-T b (forward substitution), w = Q' h.
      for (int i = 0; i < q_; ++i) {
        double sum = bound_of(p, active_[static_cast<std::size_t>(i)]);
        for (int k = 0; k < i; ++k) sum -= R_(k, i) * s_[k];
        s_[i] = sum / R_(i, i);
      }
      const auto Q = Q_.topLeftCorner(n_, q_);
      w_.head(q_).noalias() = Q.transpose() * h_.head(n_);
      for (int i = q_ - 1; i >= 0; --i) {
        double sum = s_[i] + w_[i];
        for (int k = i + 1; k < q_; ++k) sum -= R_(i, k) * u_[k];
        u_[i] = sum / R_(i, i);
      }
      int worst = -1;
      double most_negative = 0.0;
      for (int i = 0; i < q_; ++i) {
        const int c = active_[static_cast<std::size_t>(i)] / 2;
        if (!is_equality(p, c) && u_[i] < most_negative) {
          most_negative = u_[i];
          worst = i;
        }
      }
      if (worst < 0) {
        s_.head(q_) += w_.head(q_);  // y = Q (s + Q'h) - h
        y_.head(n_) = -h_.head(n_);
        y_.head(n_).noalias() += Q * s_.head(q_);
        x_from_y(x);
        return;
      }
      drop_from_factorization(worst);
    }
    y_.head(n_) = -h_.head(n_);
    x_from_y(x);
  }

  // --- the iteration ----------------------------------------------------------------------
  // The most violated inactive constraint (equalities first, then the largest violation per
  // unit normal), its slack n'x - b < 0 in *slack; -1 when every constraint holds.
  int most_violated(const QpProblem& p, const Eigen::Ref<const Eigen::VectorXd>& x, double* slack) {
    int best = -1;
    double best_score = 0.0;
    bool best_is_equality = false;
    const auto consider = [&](int c, double value, double lo, double hi) {
      if (is_active_[static_cast<std::size_t>(c)] != 0) return;
      const double lo_violation = lo - value;  // > 0 when violated
      const double hi_violation = value - hi;
      const int side = lo_violation >= hi_violation ? 0 : 1;
      const double violation = side == 0 ? lo_violation : hi_violation;
      const double b = side == 0 ? lo : hi;
      if (!(violation > options_.constraint_tolerance * (1.0 + std::abs(b)))) return;
      const bool equality = lo == hi;
      if (best_is_equality && !equality) return;
      const double score = violation / (c < m_ ? row_norm(p, c) : 1.0);
      if ((equality && !best_is_equality) || score > best_score) {
        best = 2 * c + side;
        best_score = score;
        best_is_equality = equality;
        *slack = -violation;
      }
    };
    for (int i = 0; i < m_; ++i) consider(i, row_dot(p, i, x), p.lower[i], p.upper[i]);
    for (int j = 0; j < n_; ++j) consider(m_ + j, x[j], p.x_lower[j], p.x_upper[j]);
    return best;
  }

  Termination run(const QpProblem& p, Eigen::Ref<Eigen::VectorXd> x, bool warm, Summary& summary) {
    q_ = 0;
    std::fill(is_active_.begin(), is_active_.begin() + (m_ + n_), 0);
    if (!factor(p)) {
      previous_count_ = 0;
      y_.head(n_).setZero();
      x.setZero();
      summary.message = "hessian: not positive definite (the in-tree solver needs H > 0)";
      return Termination::failed;
    }
    h_.head(n_) = p.gradient;
    kernels_.forward(L_.data(), ld(), n_, 0, h_.data());
    if (warm && previous_count_ > 0) {
      warm_start(p, x);
    } else {
      y_.head(n_) = -h_.head(n_);
      x_from_y(x);
    }
    int iterations = 0;
    Termination outcome = Termination::max_iterations;
    while (iterations < options_.max_iterations) {
      double slack = 0.0;
      const int id = most_violated(p, x, &slack);
      if (id < 0) {
        outcome = Termination::converged;
        break;
      }
      transformed_normal(p, id);  // fixed while constraints drop: only its projection changes
      double u_new = 0.0;  // multiplier of the constraint being added
      bool added = false;
      while (!added && iterations < options_.max_iterations) {
        ++iterations;
        bool dependent = false;
        const double tail2 = project(&dependent);
        if (!dependent) {
          z_.head(n_) = tail_.head(n_);
          kernels_.backward(L_.data(), ld(), n_, z_.data());
        }
        dual_direction();
        // Partial step: the first active inequality whose multiplier reaches zero.
        double t1 = kInfinity;
        int drop = -1;
        for (int i = 0; i < q_; ++i) {
          if (r_[i] > 0.0 && !is_equality(p, active_[static_cast<std::size_t>(i)] / 2)) {
            const double ratio = u_[i] / r_[i];
            if (ratio < t1) {
              t1 = ratio;
              drop = i;
            }
          }
        }
        const double t2 = dependent ? kInfinity : -slack / tail2;
        const double t = std::min(t1, t2);
        if (t == kInfinity) {
          previous_count_ = 0;
          summary.iterations = iterations;
          summary.message = "constraints are infeasible (a violated constraint cannot be met)";
          return Termination::infeasible;
        }
        for (int i = 0; i < q_; ++i) u_[i] -= t * r_[i];
        u_new += t;
        if (!dependent) {
          x.noalias() += t * z_.head(n_);
          y_.head(n_).noalias() += t * tail_.head(n_);
        }
        if (t == t2) {
          add_to_factorization(id, std::sqrt(tail2));
          u_[q_ - 1] = u_new;
          added = true;
        } else {
          drop_from_factorization(drop);
          slack = normal_dot(p, id, x) - bound_of(p, id);
        }
      }
    }
    summary.iterations = iterations;
    if (outcome != Termination::converged) {
      previous_count_ = 0;
      summary.message = "iteration limit reached (max_iterations)";
      return outcome;
    }
    // Keep the active set for the next warm start; report multipliers in the public sign.
    previous_count_ = q_;
    for (int i = 0; i < q_; ++i) {
      const int id = active_[static_cast<std::size_t>(i)];
      previous_[static_cast<std::size_t>(i)] = id;
      const int c = id / 2;
      const double multiplier = id % 2 == 0 ? -u_[i] : u_[i];
      if (c < m_) {
        y_rows_[c] = multiplier;
      } else {
        zb_[c - m_] = multiplier;
      }
    }
    summary.gradient_norm = 0.0;
    return outcome;
  }

  double violation(const QpProblem& p, const Eigen::Ref<const Eigen::VectorXd>& x) const {
    double worst = 0.0;
    for (int i = 0; i < m_; ++i) {
      const double v = row_dot(p, i, x);
      worst = std::max({worst, p.lower[i] - v, v - p.upper[i]});
    }
    for (int j = 0; j < n_; ++j) {
      worst = std::max({worst, p.x_lower[j] - x[j], x[j] - p.x_upper[j]});
    }
    return worst;
  }

  // A normal whose part outside the active normals' span (after the L^-1 transform) is below
  // this fraction of its norm is treated as dependent on them.
  static constexpr double kDependence = 1e-12;

  QpOptions options_;
  const DenseKernels& kernels_ = dense_kernels();
  int n_max_ = 0;
  int m_max_ = 0;
  int n_ = -1;
  int m_ = -1;
  int q_ = 0;  // active constraints
  Eigen::MatrixXd L_;  // Cholesky factor of H (lower)
  Eigen::MatrixXd Q_;  // orthonormal basis of the active L^-1 N, first q_ columns
  Eigen::MatrixXd R_;  // L^-1 N = Q R, upper triangular q_ x q_
  Eigen::VectorXd h_;  // L^-1 g
  Eigen::VectorXd y_;  // L' x
  Eigen::VectorXd v_, w_, tail_, z_, r_, u_, s_;  // see transformed_normal, project; u: multipliers
  Eigen::VectorXd y_rows_, zb_;  // public multipliers
  std::vector<int> active_;     // ids of the active constraints, in R's column order
  std::vector<int> previous_;   // the last converged active set (warm start)
  int previous_count_ = 0;
  std::vector<char> is_active_;  // per constraint (either side)
  const int* start_ = nullptr;   // the row pattern in use
  const int* columns_ = nullptr;
  std::vector<int> own_start_, own_columns_;  // extracted when the problem gives none
  std::vector<int> first_column_;             // per row
};

}  // namespace

std::unique_ptr<QpSolver> make_range_space_qp(const QpOptions& options, int n_max, int m_max) {
  return std::make_unique<RangeSpaceQp>(options, n_max, m_max);
}

}  // namespace stoft::solvers::detail
