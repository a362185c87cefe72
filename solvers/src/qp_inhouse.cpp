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
// The iteration, the active set's R and the warm start are qp_dual_active_set.h's, shared with
// "inhouse"; the rows are qp_constraints.h's. This file is the basis: J = L^-T, with
// J' n = [coordinates in the active span; the rest], rotated as constraints enter and leave.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "backends.h"
#include "qp_backends.h"
#include "qp_constraints.h"
#include "qp_dual_active_set.h"

namespace stoft::solvers::detail {
namespace {

// The dense basis (qp_dual_active_set.h's Basis): J, whose first q columns span the active
// normals after the transform.
class DenseBasis {
 public:
  DenseBasis(int n_max, const QpConstraints& rows) : rows_(rows) {
    const auto n = static_cast<Eigen::Index>(n_max);
    L_.setZero(n, n);
    J_.setZero(n, n);
    for (Eigen::VectorXd* v : {&d_, &z_, &np_}) v->setZero(n);
  }

  // L L' = H (upper triangle of H read), then J = L^-T. False when H is not positive definite.
  bool factor(const QpProblem& p) {
    n_ = p.variables();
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
    g_ = p.gradient.data();
    return true;
  }

  // x = -J J' g
  void unconstrained(Eigen::Ref<Eigen::VectorXd> x) {
    const auto J = J_.topLeftCorner(n_, n_);
    d_.head(n_).noalias() = J.transpose() * gradient();
    x.setZero();
    x.noalias() -= J * d_.head(n_);  // a negated product would evaluate into a heap temporary
  }

  void load(int id) { rows_.normal(id, np_.data()); }

  // d = J' n: its first q entries are the coordinates, the rest the part outside the span;
  // z = J2 d2 (J2 the last n - q columns).
  double project(int q, bool* dependent) {
    d_.head(n_).noalias() = J_.topLeftCorner(n_, n_).transpose() * np_.head(n_);
    const double tail2 = d_.segment(q, n_ - q).squaredNorm();
    *dependent = !(std::sqrt(tail2) > kDependence * d_.head(n_).norm()) || tail2 == 0.0;
    if (!*dependent) z_.head(n_).noalias() = J_.block(0, q, n_, n_ - q) * d_.segment(q, n_ - q);
    return tail2;
  }
  const double* w() const { return d_.data(); }

  void step(double t, Eigen::Ref<Eigen::VectorXd> x) { x.noalias() += t * z_.head(n_); }
  void sync(Eigen::Ref<Eigen::VectorXd>) {}
  double loaded_value(const Eigen::Ref<Eigen::VectorXd>& x) const { return np_.head(n_).dot(x); }

  // Rotates d[q..n) onto d[q] (the same rotations on J's columns): J's column q joins the span.
  void append(int q, double /*tail_norm*/) {
    for (int j = n_ - 1; j > q; --j) {
      const double a = d_[j - 1];
      const double b = d_[j];
      if (b == 0.0) continue;
      const double h = std::hypot(a, b);
      d_[j - 1] = h;
      d_[j] = 0.0;
      rotate(j - 1, j, a / h, b / h);
    }
  }

  void rotate(int i, int j, double c, double s) {
    double* __restrict a = J_.col(i).data();
    double* __restrict b = J_.col(j).data();
    for (int k = 0; k < n_; ++k) {
      const double ak = a[k];
      const double bk = b[k];
      a[k] = c * ak + s * bk;
      b[k] = -s * ak + c * bk;
    }
  }

  // d = J' g; w = its first q entries.
  void active_gradient(int q, double* w) {
    d_.head(n_).noalias() = J_.topLeftCorner(n_, n_).transpose() * gradient();
    std::copy(d_.data(), d_.data() + q, w);
  }
  // x = J1 s - J2 (J2' g): x = J [s; -d2].
  void minimum_on_active(int q, double* s, const double* /*w*/, Eigen::Ref<Eigen::VectorXd> x) {
    std::copy(s, s + q, d_.data());
    d_.segment(q, n_ - q) = -d_.segment(q, n_ - q);
    x.noalias() = J_.topLeftCorner(n_, n_) * d_.head(n_);
  }

  double cost(const QpProblem& p, const Eigen::Ref<const Eigen::VectorXd>& x) {
    z_.head(n_).noalias() = p.hessian.selfadjointView<Eigen::Upper>() * x;
    return 0.5 * x.dot(z_.head(n_)) + p.gradient.dot(x);
  }

 private:
  Eigen::Map<const Eigen::VectorXd> gradient() const { return {g_, n_}; }

  const QpConstraints& rows_;
  int n_ = 0;
  const double* g_ = nullptr;
  Eigen::MatrixXd L_;
  Eigen::MatrixXd J_;
  Eigen::VectorXd d_, z_, np_;
};

class InhouseQp final : public QpSolver {
 public:
  InhouseQp(const QpOptions& options, int n_max, int m_max)
      : options_(options), n_max_(n_max), m_max_(m_max), rows_(n_max, m_max),
        set_(n_max, m_max), basis_(n_max, rows_) {
    y_.setZero(m_max);
    zb_.setZero(n_max);
    w_.setZero(n_max);
  }

  std::string_view name() const override { return "inhouse_dense"; }

  Eigen::Ref<const Eigen::VectorXd> row_multipliers() const override { return y_.head(m_); }
  Eigen::Ref<const Eigen::VectorXd> bound_multipliers() const override { return zb_.head(n_); }
  void reset() override { set_.forget_previous(); }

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
    const bool sizes_changed = problem.variables() != n_ || problem.rows() != m_;
    n_ = problem.variables();
    m_ = problem.rows();
    summary.termination = dual_active_set(basis_, set_, rows_, problem, options_,
                                          options_.warm_start && !sizes_changed, x, w_.data(),
                                          summary, y_.head(m_), zb_.head(n_));
    summary.final_cost = basis_.cost(problem, x);
    summary.initial_cost = summary.final_cost;
    summary.max_constraint_violation = rows_.violation(x.data());
    summary.wall_time_s = std::chrono::duration<double>(Clock::now() - start).count();
    return summary;
  }

 private:
  QpOptions options_;
  int n_max_ = 0;
  int m_max_ = 0;
  int n_ = -1;
  int m_ = -1;
  QpConstraints rows_;
  ActiveSet set_;
  DenseBasis basis_;
  Eigen::VectorXd y_, zb_;  // public multipliers
  Eigen::VectorXd w_;       // warm-start scratch
};

}  // namespace

std::unique_ptr<QpSolver> make_inhouse_qp(const QpOptions& options, int n_max, int m_max) {
  return std::make_unique<InhouseQp>(options, n_max, m_max);
}

}  // namespace stoft::solvers::detail
