#pragma once
// Private to the solvers target: the QP backends behind make_qp_solver.

#include <memory>
#include <mutex>
#include <string>

#include "stoft/solvers/qp.h"

namespace stoft::solvers::detail {

std::unique_ptr<QpSolver> make_range_space_qp(const QpOptions& options, int n_max, int m_max);
std::unique_ptr<QpSolver> make_inhouse_qp(const QpOptions& options, int n_max, int m_max);
std::unique_ptr<QpSolver> make_ipopt_qp(const QpOptions& options, int n_max, int m_max);

// QpProblem::validate, the size of x, and the solver's capacity: false with *why naming the field.
bool check_sizes(const QpProblem& problem, const Eigen::Ref<Eigen::VectorXd>& x, int n_max,
                 int m_max, std::string* why);

// The one lock around every Ipopt solve in the process (MUMPS keeps process-wide state; see
// ipopt_backend.cpp).
std::mutex& mumps_mutex();

}  // namespace stoft::solvers::detail
