// The in-tree dense QP backend "inhouse_dense": Goldfarb-Idnani's dual active-set method on the
// explicit factor J = L^-T. It was "inhouse" until the range-space form (qp_range_space.cpp) took
// that name; it stays as the speed reference `stoft bench mpc` measures the new one against.
//
// Why a dual active set and not ADMM or a primal active set, for the problems it is built for
// (the condensed SRB MPC: horizon 10, up to 2 stance feet x 5 inputs per step, so n <= 100
// variables; 8 rows per stance foot and step, so m <= 160, plus fz bounds; H dense and positive
// definite because every input carries a force/moment weight R > 0):
//   - It is exact: it ends on the optimal active set, so the answer matches Ipopt to roundoff
//     and the MPC's wrenches do not jitter with an iteration count. ADMM needs hundreds of
//     iterations for 1e-5 relative accuracy on these poorly conditioned H (forces in newtons
//     next to moments in newton-metres) and a refactorization whenever H changes (every update).
//   - It needs no feasible starting point (a primal active set needs a phase 1): it starts at
//     the unconstrained minimum, which the Cholesky factor gives for free, and adds violated
//     constraints. The MPC's optimum has few active rows (5-30), so it takes few iterations.
//   - Each iteration costs O(n^2) (one J' n_p product and Givens rotations on J = L^-T Q); the
//     setup is one n^3/3 Cholesky and one triangular inverse. At n = 100 that is ~0.7 Mflop.
//   - It warm-starts from the previous active set: the constraints that were active are
//     re-added to the factorization without moving x, the equality-constrained minimum on that
//     set is computed in closed form, and constraints with wrong-signed multipliers are dropped
//     until the point is dual feasible; from there the usual iteration continues. Successive MPC
//     problems share most of their active set, so this saves most of the add steps.
//   - Workspace (J, R, L, a few vectors) is sized once for n_max, m_max: solve() allocates
//     nothing, and the order of operations is fixed, so results are deterministic.
//
// Every row lower <= a'x <= upper becomes up to two one-sided constraints n'x >= b (a, lower) and
// (-a, -upper); a row with lower == upper is an equality, added first and never dropped. The
// variable bounds are the same with n = +-e_j, whose products with J are rows of J.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "backends.h"
#include "qp_backends.h"

namespace stoft::solvers::detail {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

class InhouseQp final : public QpSolver {
 public:
  InhouseQp(const QpOptions& options, int n_max, int m_max)
      : options_(options), n_max_(n_max), m_max_(m_max) {
    const auto n = static_cast<Eigen::Index>(n_max);
    const auto c = static_cast<Eigen::Index>(m_max + n_max);
    L_.setZero(n, n);
    J_.setZero(n, n);
    R_.setZero(n, n);
    d_.setZero(n);
    z_.setZero(n);
    r_.setZero(n);
    u_.setZero(n);
    np_.setZero(n);
    ax_.setZero(m_max);
    row_norm_.setZero(m_max);
    y_.setZero(m_max);
    zb_.setZero(n);
    active_.assign(static_cast<std::size_t>(n_max), 0);
    previous_.assign(static_cast<std::size_t>(n_max), 0);
    is_active_.assign(static_cast<std::size_t>(c), 0);
  }

  std::string_view name() const override { return "inhouse_dense"; }

  Eigen::Ref<const Eigen::VectorXd> row_multipliers() const override { return y_.head(m_); }
  Eigen::Ref<const Eigen::VectorXd> bound_multipliers() const override { return zb_.head(n_); }
  void reset() override { previous_count_ = 0; }

  Summary solve(const QpProblem& problem, Eigen::Ref<Eigen::VectorXd> x) override {
    const Clock::time_point start = Clock::now();
    Summary summary;
    summary.backend = "inhouse_dense";
    std::string why;
    if (!check_sizes(problem, x, n_max_, m_max_, &why)) {
      summary.termination = Termination::invalid_input;
      summary.message = std::move(why);
      return summary;
    }
    // Multipliers of an unsuccessful solve must not pass for a certificate.
    y_.setZero();
    zb_.setZero();
    const bool sizes_changed = problem.variables() != n_ || problem.rows() != m_;
    n_ = problem.variables();
    m_ = problem.rows();
    summary.termination = run(problem, x, options_.warm_start && !sizes_changed, summary);
    z_.head(n_).noalias() = problem.hessian.selfadjointView<Eigen::Upper>() * x;
    summary.final_cost = 0.5 * x.dot(z_.head(n_)) + problem.gradient.dot(x);
    summary.initial_cost = summary.final_cost;
    summary.max_constraint_violation = violation(problem, x);
    summary.wall_time_s = std::chrono::duration<double>(Clock::now() - start).count();
    return summary;
  }

 private:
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
  // n_id' x
  double normal_dot(const QpProblem& p, int id, const Eigen::Ref<const Eigen::VectorXd>& v) const {
    const int c = id / 2;
    const double value = c < m_ ? p.constraints.row(c).dot(v.head(n_)) : v[c - m_];
    return id % 2 == 0 ? value : -value;
  }
  // d = J' n_id
  void normal_times_j(const QpProblem& p, int id) {
    const int c = id / 2;
    const double sign = id % 2 == 0 ? 1.0 : -1.0;
    const auto J = J_.topLeftCorner(n_, n_);
    if (c < m_) {
      np_.head(n_) = sign * p.constraints.row(c).transpose();
      d_.head(n_).noalias() = J.transpose() * np_.head(n_);
    } else {
      d_.head(n_) = sign * J.row(c - m_).transpose();
    }
  }

  // --- factorization updates -------------------------------------------------------------
  // Appends the constraint whose d = J' n is in d_: rotates d[q..n) onto d[q] (the same
  // rotations on J's columns), so that R gains column q. False when n is (numerically) in the
  // span of the active normals.
  bool add_to_factorization(int id) {
    const double tail = d_.segment(q_, n_ - q_).norm();
    if (!(tail > kDependence * d_.head(n_).norm()) || tail == 0.0) return false;
    for (int j = n_ - 1; j > q_; --j) {
      const double a = d_[j - 1];
      const double b = d_[j];
      if (b == 0.0) continue;
      const double h = std::hypot(a, b);
      const double c = a / h;
      const double s = b / h;
      d_[j - 1] = h;
      d_[j] = 0.0;
      rotate_columns(j - 1, j, c, s);
    }
    R_.col(q_).head(q_ + 1) = d_.head(q_ + 1);
    active_[static_cast<std::size_t>(q_)] = id;
    is_active_[static_cast<std::size_t>(id / 2)] = 1;
    ++q_;
    return true;
  }

  // Removes active constraint at position l: R loses column l and is made triangular again by
  // rotations on rows (l, l+1), ..., applied to J's columns as well.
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
      rotate_columns(j, j + 1, c, s);
    }
    R_.col(q_).setZero();
  }

  void rotate_columns(int i, int j, double c, double s) {
    double* __restrict a = J_.col(i).data();
    double* __restrict b = J_.col(j).data();
    for (int k = 0; k < n_; ++k) {
      const double ak = a[k];
      const double bk = b[k];
      a[k] = c * ak + s * bk;
      b[k] = -s * ak + c * bk;
    }
  }

  // r = R^-1 d[0..q)
  void dual_direction() {
    for (int i = q_ - 1; i >= 0; --i) {
      double sum = d_[i];
      for (int k = i + 1; k < q_; ++k) sum -= R_(i, k) * r_[k];
      r_[i] = sum / R_(i, i);
    }
  }

  // --- setup ------------------------------------------------------------------------------
  // L L' = H (upper triangle of H read), then J = L^-T. False when H is not positive definite.
  bool factor(const QpProblem& p) {
    auto L = L_.topLeftCorner(n_, n_);
    L.triangularView<Eigen::Lower>() = p.hessian.transpose();  // lower of H' = upper of H
    // Left-looking, column by column: each column is one matrix-vector product.
    for (int j = 0; j < n_; ++j) {
      const int below = n_ - j;
      if (j > 0) {
        L.col(j).tail(below).noalias() -=
            L.block(j, 0, below, j) * L.row(j).head(j).transpose();
      }
      const double pivot = L(j, j);
      if (!(pivot > 0.0) || !std::isfinite(pivot)) return false;
      L(j, j) = std::sqrt(pivot);
      L.col(j).tail(below - 1) /= L(j, j);
    }
    // L' J = I column by column (J upper triangular).
    J_.topLeftCorner(n_, n_).setZero();
    for (int col = 0; col < n_; ++col) {
      for (int i = col; i >= 0; --i) {
        double sum = i == col ? 1.0 : 0.0;
        for (int k = i + 1; k <= col; ++k) sum -= L_(k, i) * J_(k, col);
        J_(i, col) = sum / L_(i, i);
      }
    }
    return true;
  }

  // x = -J J' g (the unconstrained minimum) into x.
  void unconstrained_minimum(const QpProblem& p, Eigen::Ref<Eigen::VectorXd> x) {
    const auto J = J_.topLeftCorner(n_, n_);
    d_.head(n_).noalias() = J.transpose() * p.gradient;
    x.setZero();
    x.noalias() -= J * d_.head(n_);  // a negated product would evaluate into a heap temporary
  }

  // Re-adds the previous solve's active set, then sets x and u to the minimum on that set
  // (x = J1 R^-T b - J2 J2' g, u = R^-1 (R^-T b + J1' g)) and drops wrong-signed inequality
  // multipliers until none is left.
  void warm_start(const QpProblem& p, Eigen::Ref<Eigen::VectorXd> x) {
    for (int k = 0; k < previous_count_; ++k) {
      const int id = previous_[static_cast<std::size_t>(k)];
      const int c = id / 2;
      if (is_active_[static_cast<std::size_t>(c)] != 0) continue;
      if (!std::isfinite(bound_of(p, id))) continue;  // that side has no bound any more
      normal_times_j(p, id);
      add_to_factorization(id);  // a now dependent normal is simply left out
    }
    while (q_ > 0) {
      const auto J = J_.topLeftCorner(n_, n_);
      // w = R^-T b (forward substitution), kept in z_ temporarily.
      for (int i = 0; i < q_; ++i) {
        double sum = bound_of(p, active_[static_cast<std::size_t>(i)]);
        for (int k = 0; k < i; ++k) sum -= R_(k, i) * z_[k];
        z_[i] = sum / R_(i, i);
      }
      d_.head(n_).noalias() = J.transpose() * p.gradient;  // J' g
      // u = R^-1 (w + J1' g)
      for (int i = q_ - 1; i >= 0; --i) {
        double sum = z_[i] + d_[i];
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
        // x = J1 w - J2 (J2' g): y = [w; -J2' g], x = J y.
        d_.head(q_) = z_.head(q_);
        d_.segment(q_, n_ - q_) = -d_.segment(q_, n_ - q_);
        x.noalias() = J * d_.head(n_);
        return;
      }
      drop_from_factorization(worst);
    }
    unconstrained_minimum(p, x);
  }

  // --- the iteration ----------------------------------------------------------------------
  // The most violated inactive constraint (equalities first), with its slack n'x - b < 0 in
  // *slack; -1 when every constraint holds within tolerance.
  int most_violated(const QpProblem& p, const Eigen::Ref<Eigen::VectorXd> x, double* slack) {
    if (m_ > 0) ax_.head(m_).noalias() = p.constraints * x;
    int best = -1;
    double best_score = 0.0;
    bool best_is_equality = false;
    const auto consider = [&](int c, double value, double lo, double hi, double norm) {
      if (is_active_[static_cast<std::size_t>(c)] != 0) return;
      const bool equality = lo == hi;
      if (best_is_equality && !equality) return;
      const double lo_violation = lo - value;  // > 0 when violated
      const double hi_violation = value - hi;
      const int side = lo_violation >= hi_violation ? 0 : 1;
      const double violation = side == 0 ? lo_violation : hi_violation;
      const double b = side == 0 ? lo : hi;
      if (!(violation > options_.constraint_tolerance * (1.0 + std::abs(b)))) return;
      const double score = violation / norm;
      if ((equality && !best_is_equality) || score > best_score) {
        best = 2 * c + side;
        best_score = score;
        best_is_equality = equality;
        *slack = -violation;
      }
    };
    for (int i = 0; i < m_; ++i) consider(i, ax_[i], p.lower[i], p.upper[i], row_norm_[i]);
    for (int j = 0; j < n_; ++j) consider(m_ + j, x[j], p.x_lower[j], p.x_upper[j], 1.0);
    return best;
  }

  Termination run(const QpProblem& p, Eigen::Ref<Eigen::VectorXd> x, bool warm, Summary& summary) {
    q_ = 0;
    std::fill(is_active_.begin(), is_active_.begin() + (m_ + n_), 0);
    R_.topLeftCorner(n_, n_).setZero();
    if (!factor(p)) {
      previous_count_ = 0;
      summary.message = "hessian: not positive definite (the in-tree solver needs H > 0)";
      return Termination::failed;
    }
    for (int i = 0; i < m_; ++i) {
      row_norm_[i] = std::max(p.constraints.row(i).norm(), std::numeric_limits<double>::min());
    }
    if (warm && previous_count_ > 0) {
      warm_start(p, x);
    } else {
      unconstrained_minimum(p, x);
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
      double u_new = 0.0;  // multiplier of the constraint being added
      bool added = false;
      while (!added && iterations < options_.max_iterations) {
        ++iterations;
        normal_times_j(p, id);
        const double tail2 = d_.segment(q_, n_ - q_).squaredNorm();
        const bool dependent = !(std::sqrt(tail2) > kDependence * d_.head(n_).norm());
        if (!dependent) {
          z_.head(n_).noalias() = J_.block(0, q_, n_, n_ - q_) * d_.segment(q_, n_ - q_);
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
        if (!dependent) x.noalias() += t * z_.head(n_);
        if (t == t2) {
          add_to_factorization(id);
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
      const double y = id % 2 == 0 ? -u_[i] : u_[i];
      if (c < m_) {
        y_[c] = y;
      } else {
        zb_[c - m_] = y;
      }
    }
    summary.gradient_norm = 0.0;
    return outcome;
  }

  static double violation(const QpProblem& p, const Eigen::Ref<Eigen::VectorXd> x) {
    double worst = 0.0;
    for (Eigen::Index i = 0; i < p.lower.size(); ++i) {
      const double v = p.constraints.row(i).dot(x);
      worst = std::max({worst, p.lower[i] - v, v - p.upper[i]});
    }
    for (Eigen::Index j = 0; j < x.size(); ++j) {
      worst = std::max({worst, p.x_lower[j] - x[j], x[j] - p.x_upper[j]});
    }
    return worst;
  }

  // A normal whose component outside the active normals' span is below this fraction of its
  // norm (after the J transform) is treated as dependent on them.
  static constexpr double kDependence = 1e-12;

  QpOptions options_;
  int n_max_ = 0;
  int m_max_ = 0;
  int n_ = -1;
  int m_ = -1;
  int q_ = 0;  // active constraints
  Eigen::MatrixXd L_;
  Eigen::MatrixXd J_;
  Eigen::MatrixXd R_;
  Eigen::VectorXd d_, z_, r_, u_, np_, ax_, row_norm_, y_, zb_;
  std::vector<int> active_;     // ids of the active constraints, in R's column order
  std::vector<int> previous_;   // the last converged active set (warm start)
  int previous_count_ = 0;
  std::vector<char> is_active_;  // per constraint (either side)
};

}  // namespace

std::unique_ptr<QpSolver> make_inhouse_qp(const QpOptions& options, int n_max, int m_max) {
  return std::make_unique<InhouseQp>(options, n_max, m_max);
}

}  // namespace stoft::solvers::detail
