// The "ipopt" QP backend: the same QpProblem through Ipopt 3.11's TNLP interface with the exact
// (constant) Hessian and the constant Jacobian of A, as an independent reference for the in-tree
// solver. It is cold-started every time (an interior point does not warm-start usefully) and
// allocates per solve; it is not meant for the control loop.
//
// The sparsity given to Ipopt is the nonzero pattern of the problem at hand (MPC rows have two
// nonzeros), so MUMPS is not handed a dense matrix it would not see in a sparse formulation.
// bound_relax_factor is 0 so that Ipopt's solution meets the bounds as stated, and the acceptable
// levels equal the requested ones, so "solved to acceptable level" never means looser.
// Every solve holds detail::mumps_mutex() (MUMPS is not thread-safe; see ipopt_backend.cpp).

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <vector>

#include "backends.h"
#include "qp_backends.h"

namespace stoft::solvers::detail {
namespace {

using Ipopt::Index;
using Ipopt::Number;

class QpTnlp final : public Ipopt::TNLP {
 public:
  QpTnlp(const QpProblem& problem, Eigen::Ref<Eigen::VectorXd> x, Eigen::VectorXd& y, Eigen::VectorXd& z)
      : p_(problem), x_(x), y_(y), z_(z), n_(problem.variables()), m_(problem.rows()) {
    for (int j = 0; j < n_; ++j) {
      for (int i = 0; i < m_; ++i) {
        if (p_.constraints(i, j) != 0.0) jac_.push_back({i, j});
      }
      for (int i = j; i < n_; ++i) {  // Ipopt reads the lower triangle: (i >= j)
        if (p_.hessian(j, i) != 0.0) hess_.push_back({i, j});
      }
    }
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = n_;
    m = m_;
    nnz_jac_g = static_cast<Index>(jac_.size());
    nnz_h_lag = static_cast<Index>(hess_.size());
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number* g_l, Number* g_u) override {
    // Infinite entries fall beyond nlp_lower/upper_bound_inf (+-1e19): no bound.
    for (int j = 0; j < n_; ++j) {
      x_l[j] = p_.x_lower[j];
      x_u[j] = p_.x_upper[j];
    }
    for (int i = 0; i < m_; ++i) {
      g_l[i] = p_.lower[i];
      g_u[i] = p_.upper[i];
    }
    return true;
  }

  bool get_starting_point(Index, bool init_x, Number* x, bool init_z, Number*, Number*, Index,
                          bool init_lambda, Number*) override {
    if (init_z || init_lambda) return false;
    if (init_x) {
      for (int j = 0; j < n_; ++j) x[j] = 0.0;
    }
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& f) override {
    const Eigen::Map<const Eigen::VectorXd> v(x, n_);
    f = 0.5 * v.dot(p_.hessian.selfadjointView<Eigen::Upper>() * v) + p_.gradient.dot(v);
    return true;
  }

  bool eval_grad_f(Index, const Number* x, bool, Number* grad) override {
    const Eigen::Map<const Eigen::VectorXd> v(x, n_);
    Eigen::Map<Eigen::VectorXd>(grad, n_) = p_.hessian.selfadjointView<Eigen::Upper>() * v +
                                            p_.gradient;
    return true;
  }

  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    if (m_ > 0) {
      Eigen::Map<Eigen::VectorXd>(g, m_) =
          p_.constraints * Eigen::Map<const Eigen::VectorXd>(x, n_);
    }
    return true;
  }

  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index* rows, Index* cols,
                  Number* values) override {
    for (std::size_t k = 0; k < jac_.size(); ++k) {
      if (values == nullptr) {
        rows[k] = jac_[k].row;
        cols[k] = jac_[k].col;
      } else {
        values[k] = p_.constraints(jac_[k].row, jac_[k].col);
      }
    }
    return true;
  }

  bool eval_h(Index, const Number*, bool, Number obj_factor, Index, const Number*, bool, Index,
              Index* rows, Index* cols, Number* values) override {
    // The constraints are linear: the Lagrangian's Hessian is obj_factor * H.
    for (std::size_t k = 0; k < hess_.size(); ++k) {
      if (values == nullptr) {
        rows[k] = hess_[k].row;
        cols[k] = hess_[k].col;
      } else {
        values[k] = obj_factor * p_.hessian(hess_[k].col, hess_[k].row);
      }
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index, const Number* x, const Number* z_l,
                         const Number* z_u, Index, const Number*, const Number* lambda, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    for (int j = 0; j < n_; ++j) {
      x_[j] = x[j];
      z_[j] = z_u[j] - z_l[j];
    }
    for (int i = 0; i < m_; ++i) y_[i] = lambda[i];
  }

 private:
  struct Entry {
    int row;
    int col;
  };
  const QpProblem& p_;
  Eigen::Ref<Eigen::VectorXd> x_;
  Eigen::VectorXd& y_;
  Eigen::VectorXd& z_;
  int n_;
  int m_;
  std::vector<Entry> jac_;
  std::vector<Entry> hess_;
};

class IpoptQp final : public QpSolver {
 public:
  IpoptQp(const QpOptions& options, int n_max, int m_max)
      : options_(options), n_max_(n_max), m_max_(m_max) {
    y_.setZero(m_max);
    z_.setZero(n_max);
  }

  std::string_view name() const override { return "ipopt"; }
  Eigen::Ref<const Eigen::VectorXd> row_multipliers() const override { return y_.head(m_); }
  Eigen::Ref<const Eigen::VectorXd> bound_multipliers() const override { return z_.head(n_); }
  void reset() override {}

  Summary solve(const QpProblem& problem, Eigen::Ref<Eigen::VectorXd> x) override {
    std::string why;
    if (!check_sizes(problem, x, n_max_, m_max_, &why)) {
      Summary summary;
      summary.backend = "ipopt";
      summary.termination = Termination::invalid_input;
      summary.message = std::move(why);
      return summary;
    }
    try {
      const std::scoped_lock lock(mumps_mutex());
      return guarded_solve("ipopt", "Ipopt", [&](Summary& summary, Clock::time_point) {
        run(problem, x, summary);
      });
    } catch (const std::exception& error) {  // the lock itself
      Summary summary;
      summary.backend = "ipopt";
      summary.termination = Termination::failed;
      summary.message = std::string("Ipopt: could not serialize the solve: ") + error.what();
      return summary;
    }
  }

 private:
  bool configure(Ipopt::OptionsList& o, std::string* why) const {
    const double tol = options_.optimality_tolerance;
    const double ctol = options_.constraint_tolerance;
    const bool ok =
        o.SetNumericValue("tol", tol) && o.SetNumericValue("acceptable_tol", tol) &&
        o.SetNumericValue("dual_inf_tol", std::max(tol, 1e-12)) &&
        o.SetNumericValue("acceptable_dual_inf_tol", std::max(tol, 1e-12)) &&
        o.SetNumericValue("constr_viol_tol", ctol) &&
        o.SetNumericValue("acceptable_constr_viol_tol", ctol) &&
        o.SetNumericValue("compl_inf_tol", std::max(tol, 1e-12)) &&
        o.SetNumericValue("acceptable_compl_inf_tol", std::max(tol, 1e-12)) &&
        o.SetNumericValue("bound_relax_factor", 0.0) &&
        o.SetIntegerValue("max_iter", options_.max_iterations) &&
        o.SetIntegerValue("print_level", 0) && o.SetStringValue("sb", "yes") &&
        o.SetStringValue("hessian_constant", "yes") && o.SetStringValue("jac_c_constant", "yes") &&
        o.SetStringValue("jac_d_constant", "yes") && o.SetStringValue("mu_strategy", "adaptive") &&
        // Fixed variables stay in the problem, so that their bound multipliers are reported.
        o.SetStringValue("fixed_variable_treatment", "make_constraint");
    if (!ok) *why = "optimality_tolerance/constraint_tolerance/max_iterations: refused by Ipopt";
    return ok;
  }

  void run(const QpProblem& problem, Eigen::Ref<Eigen::VectorXd> x, Summary& summary) {
    n_ = problem.variables();
    m_ = problem.rows();
    y_.setZero();
    z_.setZero();
    const Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(false);
    std::string why;
    if (!configure(*app->Options(), &why)) {
      summary.termination = Termination::invalid_input;
      summary.message = std::move(why);
      return;
    }
    if (app->Initialize("") != Ipopt::Solve_Succeeded) {
      summary.termination = Termination::failed;
      summary.message = "Ipopt: initialization failed";
      return;
    }
    Eigen::VectorXd y(m_);
    Eigen::VectorXd z(n_);
    const Ipopt::SmartPtr<QpTnlp> tnlp = new QpTnlp(problem, x, y, z);
    const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(GetRawPtr(tnlp));
    y_.head(m_) = y;
    z_.head(n_) = z;
    if (Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app->Statistics(); IsValid(stats)) {
      summary.iterations = stats->IterationCount();
    }
    summary.final_cost = 0.5 * x.dot(problem.hessian.selfadjointView<Eigen::Upper>() * x) +
                         problem.gradient.dot(x);
    switch (status) {
      case Ipopt::Solve_Succeeded:
      case Ipopt::Solved_To_Acceptable_Level:
        summary.termination = Termination::converged;
        break;
      case Ipopt::Infeasible_Problem_Detected:
        summary.termination = Termination::infeasible;
        summary.message = "Ipopt: infeasible problem detected";
        break;
      case Ipopt::Maximum_Iterations_Exceeded:
        summary.termination = Termination::max_iterations;
        summary.message = "Ipopt: iteration limit reached (max_iterations)";
        break;
      default:
        summary.termination = Termination::failed;
        summary.message = "Ipopt: solve failed with status " + std::to_string(status);
        break;
    }
    double worst = 0.0;
    for (int i = 0; i < m_; ++i) {
      const double v = problem.constraints.row(i).dot(x);
      worst = std::max({worst, problem.lower[i] - v, v - problem.upper[i]});
    }
    for (int j = 0; j < n_; ++j) {
      worst = std::max({worst, problem.x_lower[j] - x[j], x[j] - problem.x_upper[j]});
    }
    summary.max_constraint_violation = worst;
  }

  QpOptions options_;
  int n_max_;
  int m_max_;
  int n_ = 0;
  int m_ = 0;
  Eigen::VectorXd y_;
  Eigen::VectorXd z_;
};

}  // namespace

std::unique_ptr<QpSolver> make_ipopt_qp(const QpOptions& options, int n_max, int m_max) {
  return std::make_unique<IpoptQp>(options, n_max, m_max);
}

}  // namespace stoft::solvers::detail
