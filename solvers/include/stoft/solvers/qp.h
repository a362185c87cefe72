#pragma once
// Dense convex quadratic programs and the backends that solve them:
//
//   minimize    1/2 x' H x + g' x
//   subject to  lower   <= A x <= upper      (m general rows; lower_i == upper_i is an equality)
//               x_lower <=  x  <= x_upper    (n variable bounds; +-infinity means none)
//
// Beside SmoothProblem (problem.h) for the planners; this is the shape the SRB MPC produces every
// control period. The problem is a view (Eigen::Ref) so that a caller can pass the top-left
// blocks of workspace sized once for its largest problem: the MPC's size changes with the
// number of feet in stance, and nothing may allocate in the control loop.
//
// Backends are chosen by name (`qp_backend_names()`: "inhouse", "inhouse_dense", "ipopt"), set up
// once for the largest sizes they will see (`make_qp_solver`), then called repeatedly. The
// in-tree backends allocate nothing in `solve` and warm-start from the previous solve's active
// set; Ipopt is the independent reference and allocates per solve.
//
// A caller that knows where A's non-zeros are says so in QpProblem::row_pattern (compressed
// rows); a backend may then touch A only there. The MPC's rows have two non-zeros each.
//
// Outcomes use Summary/Termination (options.h): converged (optimal within tolerance),
// infeasible, max_iterations, failed (numerics, e.g. H not positive definite for "inhouse"),
// invalid_input (bad options or sizes, with the field named in Summary::message).

#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "stoft/solvers/options.h"

namespace stoft::solvers {

// Where A's non-zeros are, row by row: row i's columns are
// columns[row_start[i] .. row_start[i + 1]). Entries of A outside the pattern must be zero (a
// backend may skip them). Empty (the default): A is dense as far as anyone knows.
struct QpRowPattern {
  std::span<const int> row_start;  // m + 1 entries, non-decreasing, starting at 0
  std::span<const int> columns;    // row_start[m] entries, each in [0, n)

  bool empty() const { return row_start.empty(); }
};

struct QpProblem {
  Eigen::Ref<const Eigen::MatrixXd> hessian;      // H, n x n, symmetric (validate: to 1e-9)
  Eigen::Ref<const Eigen::VectorXd> gradient;     // g, n
  Eigen::Ref<const Eigen::MatrixXd> constraints;  // A, m x n (m may be 0)
  Eigen::Ref<const Eigen::VectorXd> lower;        // m entries, -inf allowed
  Eigen::Ref<const Eigen::VectorXd> upper;        // m entries, +inf allowed
  Eigen::Ref<const Eigen::VectorXd> x_lower;      // n entries, -inf allowed
  Eigen::Ref<const Eigen::VectorXd> x_upper;      // n entries, +inf allowed
  QpRowPattern row_pattern{};                     // optional sparsity of A (see above)

  int variables() const { return static_cast<int>(gradient.size()); }
  int rows() const { return static_cast<int>(lower.size()); }

  // Sizes agree, entries are finite (bounds may be infinite), lower <= upper, H symmetric to
  // 1e-9 relative, a row pattern (if any) well formed (its zeros outside are the caller's
  // promise, not checked). On failure *why names the field ("hessian: ...", "lower: entry 3 ...").
  bool validate(std::string* why) const;
};

// Owning storage for one QP (tests, recorded problems, benchmarks); view() is the QpProblem.
struct QpData {
  Eigen::MatrixXd hessian;
  Eigen::VectorXd gradient;
  Eigen::MatrixXd constraints;
  Eigen::VectorXd lower;
  Eigen::VectorXd upper;
  Eigen::VectorXd x_lower;
  Eigen::VectorXd x_upper;
  std::vector<int> row_start;    // QpRowPattern, empty for none
  std::vector<int> row_columns;

  QpProblem view() const {
    return QpProblem{hessian, gradient, constraints, lower, upper, x_lower, x_upper,
                     QpRowPattern{row_start, row_columns}};
  }
  // A copy of `problem` (its pattern included).
  static QpData copy_of(const QpProblem& problem);
};

struct QpOptions {
  // "inhouse" (Goldfarb-Idnani dual active set in range-space form, in-tree: the loop's),
  // "inhouse_dense" (the same method on the dense factor J = L^-T, its predecessor, kept as the
  // speed reference) or "ipopt" (interior point, the accuracy reference).
  std::string backend = "inhouse";

  // Active-set changes ("inhouse") or interior-point iterations ("ipopt"). The MPC's QPs need
  // 5-60 active-set changes; the cap only guards against cycling on degenerate problems.
  int max_iterations = 500;

  // A constraint counts as violated when it is off by more than this (absolute, in the units of
  // the row); also Ipopt's constr_viol_tol. The MPC's rows are in newtons.
  double constraint_tolerance = 1e-9;

  // Ipopt's tol (scaled KKT error). The in-tree solver is exact up to roundoff at termination.
  double optimality_tolerance = 1e-10;

  // In-tree backends: start from the previous solve's active set when the sizes match.
  bool warm_start = true;

  bool validate(std::string* why) const;
};

class QpSolver {
 public:
  virtual ~QpSolver() = default;
  virtual std::string_view name() const = 0;

  // Solves `problem` (at most the n_max x m_max given at creation) into x, which must have n
  // entries (a segment of a longer vector is fine). Never throws.
  virtual Summary solve(const QpProblem& problem, Eigen::Ref<Eigen::VectorXd> x) = 0;

  // Multipliers of the last converged solve, for KKT checks: H x + g + A' y + z = 0 with
  // y (size m) > 0 on rows at their upper bound and < 0 at their lower bound, and z (size n) the
  // same for the variable bounds. Views into the solver's storage, valid until the next solve.
  virtual Eigen::Ref<const Eigen::VectorXd> row_multipliers() const = 0;
  virtual Eigen::Ref<const Eigen::VectorXd> bound_multipliers() const = 0;

  // Forgets the warm start (the next solve starts cold).
  virtual void reset() = 0;
};

std::vector<std::string> qp_backend_names();

// A solver for problems of up to n_max variables and m_max general rows. nullptr with *why
// naming the field for invalid options, an unknown backend or non-positive sizes.
std::unique_ptr<QpSolver> make_qp_solver(const QpOptions& options, int n_max, int m_max,
                                         std::string* why);

}  // namespace stoft::solvers
