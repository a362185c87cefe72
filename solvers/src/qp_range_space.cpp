// The in-tree QP backend "inhouse": Goldfarb-Idnani's dual active-set method in range-space
// form, doing only the work a problem needs.
//
// With H = L L' (Cholesky) and y = L' x the problem becomes min 1/2 |y|^2 + h'y, h = L^-1 g,
// with constraint normals v = L^-1 n. The active set's transformed normals V = L^-1 N are kept
// as a thin QR factor V = Q R (Q: n x q orthonormal columns, R: q x q upper triangular), which
// is all the dual method needs:
//   primal step  y += t (v - Q Q' v)     (the part of v outside the active span; x = L^-T y),
//   dual step    r = R^-1 Q' v,
//   full step    t = -slack / |v - Q Q' v|^2,  with slack = v'y - b (n'x = v'y).
// This is the dense method's J = L^-T [Q Q2] without ever forming J or Q2: a solve with no
// violated constraint costs the Cholesky factor, two triangular solves for the unconstrained
// minimum x = -L^-T L^-1 g and one pass over the rows; each added constraint costs one forward
// solve started at its first non-zero column (a bound e_j starts at j), one Gram-Schmidt step
// against the q active columns (repeated once, which keeps Q orthonormal to roundoff) and one
// backward solve for x before the rows are checked again (partial steps and warm-start re-adds
// need none); each dropped constraint costs Givens rotations on q columns. The dense method
// spends n^3/3 on J and O(n^2) per rotation sweep on every change instead.
//
// The iteration, the active set's R and the warm start are qp_dual_active_set.h's, shared with
// "inhouse_dense"; rows are gathered through their sparsity by qp_constraints.h (the MPC's rows
// have two non-zeros), variable bounds are constraints with n = +-e_j read straight off x.
// Workspace is sized once for n_max, m_max: solve() allocates nothing.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "backends.h"
#include "dense_kernels.h"
#include "qp_backends.h"
#include "qp_constraints.h"
#include "qp_dual_active_set.h"

namespace stoft::solvers::detail {
namespace {

// The range-space basis (qp_dual_active_set.h's Basis): L, Q, and the problem in y = L' x.
class RangeSpaceBasis {
 public:
  RangeSpaceBasis(int n_max, const QpConstraints& rows) : rows_(rows) {
    const auto n = static_cast<Eigen::Index>(n_max);
    L_.setZero(n, n);
    Q_.setZero(n, n);
    for (Eigen::VectorXd* v : {&h_, &y_, &v_, &w_, &tail_, &t_}) v->setZero(n);
  }

  // L L' = H (lower triangle of H read: contiguous column segments, where the upper one would
  // be read across the column stride; validate holds H symmetric); h = L^-1 g.
  bool factor(const QpProblem& p) {
    n_ = p.variables();
    stale_ = false;
    for (int j = 0; j < n_; ++j) L_.col(j).segment(j, n_ - j) = p.hessian.col(j).segment(j, n_ - j);
    if (!kernels_.cholesky(L_.data(), ld(), n_)) {
      y_.head(n_).setZero();
      return false;
    }
    h_.head(n_) = p.gradient;
    kernels_.forward(L_.data(), ld(), n_, 0, h_.data());
    return true;
  }

  void unconstrained(Eigen::Ref<Eigen::VectorXd> x) {
    y_.head(n_) = -h_.head(n_);
    x_from_y(x);
  }

  // v = L^-1 n_id, by a forward solve from the normal's first non-zero column (v is zero above).
  void load(int id) {
    rows_.normal(id, v_.data());
    const int first = rows_.first_column(id);
    if (first < n_) kernels_.forward(L_.data(), ld(), n_, first, v_.data());
  }

  // w = Q' v and tail = v - Q w, Gram-Schmidt repeated once (twice is enough: Giraud et al.).
  // The primal direction L^-T tail is never formed: a step moves y = L'x by tail, and x follows
  // in sync() by one backward solve per added constraint, not one per step.
  double project(int q, bool* dependent) {
    const auto v = v_.head(n_);
    auto tail = tail_.head(n_);
    tail = v;
    if (q > 0) {
      const auto Q = Q_.topLeftCorner(n_, q);
      w_.head(q).noalias() = Q.transpose() * tail;
      tail.noalias() -= Q * w_.head(q);
      t_.head(q).noalias() = Q.transpose() * tail;
      tail.noalias() -= Q * t_.head(q);
      w_.head(q) += t_.head(q);
    }
    const double tail2 = tail.squaredNorm();
    *dependent = !(std::sqrt(tail2) > kDependence * v.norm()) || tail2 == 0.0;
    return tail2;
  }
  const double* w() const { return w_.data(); }

  void step(double t, Eigen::Ref<Eigen::VectorXd> /*x: follows in sync*/) {
    y_.head(n_).noalias() += t * tail_.head(n_);
    stale_ = true;
  }
  void sync(Eigen::Ref<Eigen::VectorXd> x) {
    if (stale_) x_from_y(x);
    stale_ = false;
  }
  // n'x = (L^-1 n)' (L' x) = v'y
  double loaded_value(const Eigen::Ref<Eigen::VectorXd>&) const {
    return v_.head(n_).dot(y_.head(n_));
  }

  // Q gains tail / |tail|.
  void append(int q, double tail_norm) { Q_.col(q).head(n_) = tail_.head(n_) / tail_norm; }

  void rotate(int i, int j, double c, double s) {
    double* __restrict qa = Q_.col(i).data();
    double* __restrict qb = Q_.col(j).data();
    for (int k = 0; k < n_; ++k) {
      const double ak = qa[k];
      const double bk = qb[k];
      qa[k] = c * ak + s * bk;
      qb[k] = -s * ak + c * bk;
    }
  }

  // w = Q' h
  void active_gradient(int q, double* w) {
    Eigen::Map<Eigen::VectorXd>(w, q).noalias() = Q_.topLeftCorner(n_, q).transpose() * h_.head(n_);
  }
  // y = Q R^-T b - (I - Q Q') h = Q (s + Q'h) - h, with w = Q'h from active_gradient.
  void minimum_on_active(int q, double* s, const double* w, Eigen::Ref<Eigen::VectorXd> x) {
    for (int i = 0; i < q; ++i) s[i] += w[i];
    y_.head(n_) = -h_.head(n_);
    y_.head(n_).noalias() += Q_.topLeftCorner(n_, q) * Eigen::Map<const Eigen::VectorXd>(s, q);
    x_from_y(x);
  }

  // x'Hx = |L'x|^2 = |y|^2, y tracked along x.
  double cost(const QpProblem& p, const Eigen::Ref<const Eigen::VectorXd>& x) const {
    return 0.5 * y_.head(n_).squaredNorm() + p.gradient.dot(x);
  }

 private:
  int ld() const { return static_cast<int>(L_.outerStride()); }
  // x = L^-T y
  void x_from_y(Eigen::Ref<Eigen::VectorXd> x) {
    x = y_.head(n_);
    kernels_.backward(L_.data(), ld(), n_, x.data());
    stale_ = false;
  }

  const QpConstraints& rows_;
  const DenseKernels& kernels_ = dense_kernels();
  int n_ = 0;
  Eigen::MatrixXd L_;  // Cholesky factor of H (lower)
  Eigen::MatrixXd Q_;  // orthonormal basis of the active L^-1 N, first q columns
  Eigen::VectorXd h_;  // L^-1 g
  Eigen::VectorXd y_;  // L' x
  Eigen::VectorXd v_, w_, tail_, t_;  // see load, project
  bool stale_ = false;                // x behind y (see step)
};

class RangeSpaceQp final : public QpSolver {
 public:
  RangeSpaceQp(const QpOptions& options, int n_max, int m_max)
      : options_(options), n_max_(n_max), m_max_(m_max), rows_(n_max, m_max),
        set_(n_max, m_max), basis_(n_max, rows_) {
    y_rows_.setZero(m_max);
    zb_.setZero(n_max);
    w_.setZero(n_max);
  }

  std::string_view name() const override { return "inhouse"; }

  Eigen::Ref<const Eigen::VectorXd> row_multipliers() const override { return y_rows_.head(m_); }
  Eigen::Ref<const Eigen::VectorXd> bound_multipliers() const override { return zb_.head(n_); }
  void reset() override { set_.forget_previous(); }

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
    summary.termination = dual_active_set(basis_, set_, rows_, problem, options_,
                                          options_.warm_start && !sizes_changed, x, w_.data(),
                                          summary, y_rows_.head(m_), zb_.head(n_));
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
  RangeSpaceBasis basis_;
  Eigen::VectorXd y_rows_, zb_;  // public multipliers
  Eigen::VectorXd w_;            // warm-start scratch
};

}  // namespace

std::unique_ptr<QpSolver> make_range_space_qp(const QpOptions& options, int n_max, int m_max) {
  return std::make_unique<RangeSpaceQp>(options, n_max, m_max);
}

}  // namespace stoft::solvers::detail
