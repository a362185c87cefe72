#pragma once
// Private to the solvers target: Goldfarb-Idnani's dual active-set method (Math. Programming
// 27, 1983), the iteration both in-tree QP backends run. They differ only in how they keep the
// active normals N after the transform by the Cholesky factor H = L L' (the Basis):
//   "inhouse"       (qp_range_space.cpp): a thin QR factor L^-1 N = Q R, built as rows enter;
//   "inhouse_dense" (qp_inhouse.cpp):     the explicit J = L^-T Q_full, rotated as rows enter.
// Both give, for a normal n in the transformed space: its coordinates w in the active basis
// (the first q entries of J' n, or Q' L^-1 n), the squared norm of its part outside that
// span, and the primal direction z (H^-1 (I - projection) n). R (q x q, upper triangular,
// V = Q R) and the multipliers are the same in both, and live here.
//
// A Basis provides (q = the active count, ids as in qp_constraints.h):
//   bool factor(const QpProblem&)              H = L L' (false: H not positive definite)
//   void unconstrained(x)                      x = -H^-1 g
//   void load(id)                              takes n_id for project()
//   double project(q, bool* dependent)         |outside part|^2; w() then holds q coordinates,
//                                              and the primal direction is ready unless dependent
//   const double* w()
//   void step(t, x)                            x += t z (or a representation of x, see sync)
//   void sync(x)                               x up to date after steps (before rows are read)
//   double loaded_value(x)                     n'x for the loaded normal n, x after sync or not
//   void append(q, tail_norm)                  the loaded normal becomes basis column q
//   void rotate(i, j, c, s)                    basis columns (i, j) take a Givens rotation
//   void active_gradient(q, double* w)         w = coordinates of L^-1 g in the active basis
//   void minimum_on_active(q, s, w, x)         x = the minimum on the active set, s = R^-T b,
//                                              w from active_gradient (s may be overwritten)
//   double cost(const QpProblem&, x)           1/2 x'Hx + g'x
// Nothing here allocates after construction; ties break by index, so results are deterministic.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "qp_constraints.h"
#include "stoft/solvers/options.h"
#include "stoft/solvers/qp.h"

namespace stoft::solvers::detail {

// The active set: ids in R's column order, R, the multipliers u (>= 0 on inequalities), and the
// previous converged set for the warm start.
class ActiveSet {
 public:
  ActiveSet(int n_max, int m_max) {
    const auto n = static_cast<Eigen::Index>(n_max);
    R_.setZero(n, n);
    u_.setZero(n);
    r_.setZero(n);
    s_.setZero(n);
    active_.assign(static_cast<std::size_t>(n_max), 0);
    previous_.assign(static_cast<std::size_t>(n_max), 0);
    is_active_.assign(static_cast<std::size_t>(m_max + n_max), 0);
  }

  int size() const { return q_; }
  int id(int i) const { return active_[static_cast<std::size_t>(i)]; }
  const char* flags() const { return is_active_.data(); }
  bool contains(int c) const { return is_active_[static_cast<std::size_t>(c)] != 0; }
  double& u(int i) { return u_[i]; }
  double r(int i) const { return r_[i]; }
  double* s() { return s_.data(); }
  int previous_count() const { return previous_count_; }
  int previous(int k) const { return previous_[static_cast<std::size_t>(k)]; }
  void forget_previous() { previous_count_ = 0; }

  void clear(int constraints) {
    q_ = 0;
    std::fill(is_active_.begin(), is_active_.begin() + constraints, 0);
  }

  // R gains the column [w; tail_norm] for constraint id.
  void append(int id, const double* w, double tail_norm) {
    for (int i = 0; i < q_; ++i) R_(i, q_) = w[i];
    R_(q_, q_) = tail_norm;
    active_[static_cast<std::size_t>(q_)] = id;
    is_active_[static_cast<std::size_t>(id / 2)] = 1;
    ++q_;
  }

  // Removes active constraint l: R loses column l and is made triangular again by rotations on
  // rows (l, l+1), ...; basis.rotate takes the same rotations (V = Q R = (Q G')(G R)).
  template <class Basis>
  void drop(int l, Basis& basis) {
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
      basis.rotate(j, j + 1, c, s);
    }
    R_.col(q_).head(q_ + 1).setZero();
  }

  // r = R^-1 w
  void dual_direction(const double* w) {
    for (int i = q_ - 1; i >= 0; --i) {
      double sum = w[i];
      for (int k = i + 1; k < q_; ++k) sum -= R_(i, k) * r_[k];
      r_[i] = sum / R_(i, i);
    }
  }
  // s = R^-T b (the active constraints' bounds)
  void bounds_through_r(const QpConstraints& rows) {
    for (int i = 0; i < q_; ++i) {
      double sum = rows.bound_of(active_[static_cast<std::size_t>(i)]);
      for (int k = 0; k < i; ++k) sum -= R_(k, i) * s_[k];
      s_[i] = sum / R_(i, i);
    }
  }
  // u = R^-1 (s + w)
  void multipliers_from(const double* w) {
    for (int i = q_ - 1; i >= 0; --i) {
      double sum = s_[i] + w[i];
      for (int k = i + 1; k < q_; ++k) sum -= R_(i, k) * u_[k];
      u_[i] = sum / R_(i, i);
    }
  }

  // Keeps the set for the next warm start; writes the multipliers in the public sign (qp.h).
  void finish(int m, Eigen::Ref<Eigen::VectorXd> rows, Eigen::Ref<Eigen::VectorXd> bounds) {
    previous_count_ = q_;
    for (int i = 0; i < q_; ++i) {
      const int id = active_[static_cast<std::size_t>(i)];
      previous_[static_cast<std::size_t>(i)] = id;
      const int c = id / 2;
      const double multiplier = id % 2 == 0 ? -u_[i] : u_[i];
      if (c < m) {
        rows[c] = multiplier;
      } else {
        bounds[c - m] = multiplier;
      }
    }
  }

 private:
  int q_ = 0;
  Eigen::MatrixXd R_;
  Eigen::VectorXd u_, r_, s_;
  std::vector<int> active_;
  std::vector<int> previous_;
  int previous_count_ = 0;
  std::vector<char> is_active_;  // per constraint (either side)
};

// A normal whose part outside the active normals' span (after the L^-1 transform) is below
// this fraction of its norm is treated as dependent on them.
inline constexpr double kDependence = 1e-12;

// Re-adds the previous solve's active set (in its order), takes the minimum on it in closed
// form, and drops wrong-signed inequality multipliers until the point is dual feasible.
template <class Basis>
void warm_start(Basis& basis, ActiveSet& set, const QpConstraints& rows,
                Eigen::Ref<Eigen::VectorXd> x, double* w) {
  for (int k = 0; k < set.previous_count(); ++k) {
    const int id = set.previous(k);
    if (set.contains(id / 2)) continue;
    if (!std::isfinite(rows.bound_of(id))) continue;  // that side has no bound any more
    basis.load(id);
    bool dependent = false;
    const double tail2 = basis.project(set.size(), &dependent);
    if (dependent) continue;  // a now dependent normal is left out
    basis.append(set.size(), std::sqrt(tail2));
    set.append(id, basis.w(), std::sqrt(tail2));
  }
  while (set.size() > 0) {
    set.bounds_through_r(rows);
    basis.active_gradient(set.size(), w);
    set.multipliers_from(w);
    int worst = -1;
    double most_negative = 0.0;
    for (int i = 0; i < set.size(); ++i) {
      if (!rows.is_equality(set.id(i) / 2) && set.u(i) < most_negative) {
        most_negative = set.u(i);
        worst = i;
      }
    }
    if (worst < 0) {
      basis.minimum_on_active(set.size(), set.s(), w, x);
      return;
    }
    set.drop(worst, basis);
  }
  basis.unconstrained(x);
}

// The whole solve after check_sizes: factor, start (cold or warm), iterate. `w` is scratch of
// n_max entries. Fills summary's iterations and message; the multipliers on convergence.
template <class Basis>
Termination dual_active_set(Basis& basis, ActiveSet& set, QpConstraints& rows,
                            const QpProblem& p, const QpOptions& options, bool warm,
                            Eigen::Ref<Eigen::VectorXd> x, double* w, Summary& summary,
                            Eigen::Ref<Eigen::VectorXd> row_multipliers,
                            Eigen::Ref<Eigen::VectorXd> bound_multipliers) {
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  row_multipliers.setZero();  // those of an unsuccessful solve must not pass for a certificate
  bound_multipliers.setZero();
  rows.bind(p);
  set.clear(p.rows() + p.variables());
  if (!basis.factor(p)) {
    set.forget_previous();
    x.setZero();
    summary.message = "hessian: not positive definite (the in-tree solver needs H > 0)";
    return Termination::failed;
  }
  if (warm && set.previous_count() > 0) {
    warm_start(basis, set, rows, x, w);
  } else {
    basis.unconstrained(x);
  }
  int iterations = 0;
  Termination outcome = Termination::max_iterations;
  while (iterations < options.max_iterations) {
    basis.sync(x);
    double slack = 0.0;
    const int id = rows.most_violated(x.data(), set.flags(), options.constraint_tolerance, &slack);
    if (id < 0) {
      outcome = Termination::converged;
      break;
    }
    basis.load(id);  // fixed while constraints drop: only its projection changes
    double u_new = 0.0;  // multiplier of the constraint being added
    bool added = false;
    while (!added && iterations < options.max_iterations) {
      ++iterations;
      bool dependent = false;
      const double tail2 = basis.project(set.size(), &dependent);
      set.dual_direction(basis.w());
      // Partial step: the first active inequality whose multiplier reaches zero.
      double t1 = kInfinity;
      int drop = -1;
      for (int i = 0; i < set.size(); ++i) {
        if (set.r(i) > 0.0 && !rows.is_equality(set.id(i) / 2)) {
          const double ratio = set.u(i) / set.r(i);
          if (ratio < t1) {
            t1 = ratio;
            drop = i;
          }
        }
      }
      const double t2 = dependent ? kInfinity : -slack / tail2;
      const double t = std::min(t1, t2);
      if (t == kInfinity) {
        basis.sync(x);
        set.forget_previous();
        summary.iterations = iterations;
        summary.message = "constraints are infeasible (a violated constraint cannot be met)";
        return Termination::infeasible;
      }
      for (int i = 0; i < set.size(); ++i) set.u(i) -= t * set.r(i);
      u_new += t;
      if (!dependent) basis.step(t, x);
      if (t == t2) {
        basis.append(set.size(), std::sqrt(tail2));
        set.append(id, basis.w(), std::sqrt(tail2));
        set.u(set.size() - 1) = u_new;
        added = true;
      } else {
        set.drop(drop, basis);
        slack = basis.loaded_value(x) - rows.bound_of(id);
      }
    }
  }
  basis.sync(x);
  summary.iterations = iterations;
  if (outcome != Termination::converged) {
    set.forget_previous();
    summary.message = "iteration limit reached (max_iterations)";
    return outcome;
  }
  set.finish(p.rows(), row_multipliers, bound_multipliers);
  summary.gradient_norm = 0.0;
  return outcome;
}

}  // namespace stoft::solvers::detail
