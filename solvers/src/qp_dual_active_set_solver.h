#pragma once
// Private to the solvers target: the QpSolver both in-tree backends are, over their Basis
// (qp_dual_active_set.h). It checks sizes, runs dual_active_set with a warm start when the
// sizes have not changed, and fills the summary; the backend's name is its only other trait.

#include <Eigen/Core>
#include <chrono>
#include <string>
#include <string_view>
#include <utility>

#include "qp_backends.h"
#include "qp_constraints.h"
#include "qp_dual_active_set.h"
#include "stoft/solvers/options.h"
#include "stoft/solvers/qp.h"

namespace stoft::solvers::detail {

template <class Basis>
class DualActiveSetQp final : public QpSolver {
 public:
  // `name` must outlive the solver (a string literal).
  DualActiveSetQp(std::string_view name, const QpOptions& options, int n_max, int m_max)
      : name_(name), options_(options), n_max_(n_max), m_max_(m_max), rows_(n_max, m_max),
        set_(n_max, m_max), basis_(n_max, rows_) {
    y_.setZero(m_max);
    zb_.setZero(n_max);
    w_.setZero(n_max);
  }

  std::string_view name() const override { return name_; }

  Eigen::Ref<const Eigen::VectorXd> row_multipliers() const override { return y_.head(m_); }
  Eigen::Ref<const Eigen::VectorXd> bound_multipliers() const override { return zb_.head(n_); }
  void reset() override { set_.forget_previous(); }

  Summary solve(const QpProblem& problem, Eigen::Ref<Eigen::VectorXd> x) override {
    using Clock = std::chrono::steady_clock;
    const Clock::time_point start = Clock::now();
    Summary summary;
    summary.backend = std::string(name_);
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
  std::string_view name_;
  QpOptions options_;
  int n_max_ = 0;
  int m_max_ = 0;
  int n_ = -1;
  int m_ = -1;
  QpConstraints rows_;
  ActiveSet set_;
  Basis basis_;
  Eigen::VectorXd y_, zb_;  // public multipliers
  Eigen::VectorXd w_;       // warm-start scratch
};

}  // namespace stoft::solvers::detail
