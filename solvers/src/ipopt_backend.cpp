// Ipopt 3.11 (primal-dual interior point, filter line search) through its C++ TNLP interface,
// with exact gradients and Ipopt's limited-memory (L-BFGS) Hessian, in two forms:
//   "ipopt"       the objective alone (Ipopt sees m = 0); finite bounds are honoured;
//   "ipopt-hard"  also c(x) <= 0 (g_l = -inf, g_u = 0) with the dense Jacobian of
//                 SmoothProblem::evaluate_constraints; without constraints it is "ipopt".
//
// How Options reach Ipopt (an option Ipopt lacks is applied from intermediate_callback, where
// it makes sense, or listed here as not honoured):
//   max_iterations          -> max_iter (Ipopt counts restoration-phase iterations too)
//   gradient_tolerance      -> tol (Ipopt's scaled overall KKT error) and dual_inf_tol (the
//                              unscaled Lagrangian gradient, max norm), both absolute; at every
//                              iterate we also apply the shared relative test (on the Lagrangian
//                              gradient with least-squares multipliers when bounds or constraints
//                              are near, detail::kkt_test_passes), which usually stops first.
//                              Ipopt needs tol > 0: 0 becomes the smallest positive double, i.e.
//                              no tolerance test can pass.
//   relative_cost_tolerance -> our relative decrease test over `past` iterations, applied only
//   and past                   when Ipopt sees neither bounds nor constraints: with them the
//                              iterates follow the barrier path, where f is not monotone and a
//                              small decrease says nothing about optimality.
//   constraint_tolerance    -> constr_viol_tol, and bound_relax_factor <= 0.1 x it (Ipopt
//                              measures violation against bounds it relaxed by that factor);
//                              the returned point is checked again by us.
//   time_limit_s            -> max_cpu_time (CPU time), plus our wall-clock check per iteration.
//   max_evaluations         -> applied by us: past the budget the callbacks refuse evaluation
//                              and the solve stops at the next iteration boundary.
//   memory                  -> limited_memory_max_history.
//   armijo                  -> eta_phi (Ipopt's Armijo factor; Ipopt requires it < 0.5).
//   wolfe, max_line_search  -> not honoured: Ipopt's backtracking has no curvature condition
//                              and no cap on trial steps. When it finds no decrease Ipopt may
//                              accept a roundoff-sized step and carry on (watchdog); such a step
//                              ends the solve as failed unless the gradient test passes.
// The "acceptable" termination levels are set to the requested tolerances, so that
// Solved_To_Acceptable_Level never means "looser than asked". compl_inf_tol keeps Ipopt's
// default (1e-4, unscaled); tol bounds the scaled complementarity as well.
//
// Ipopt never prints: the application is created without a console journal, print_level 0 and
// sb (banner) yes, and no options file is read. Exceptions never cross Ipopt's frames.
//
// Threads: Debian's Ipopt 3.11 factors with sequential MUMPS 5.5, whose Fortran modules keep
// process-wide state (concurrent solves crashed in dmumps_load, measured with four threads).
// Every Ipopt solve in the process therefore holds one lock, so parallel sweeps run their Ipopt
// solves one at a time. The wait for the lock is not counted in wall_time_s or time_limit_s.
//
// Cost: each Ipopt iteration pays about a millisecond inside MUMPS (dmumps_compute_memory_save,
// run on every factorization and solve), which dominates small problems.

#include <Eigen/Core>
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

#include "backends.h"
#include "qp_backends.h"

namespace stoft::solvers {
namespace {

using detail::Clock;
using Ipopt::Index;
using Ipopt::Number;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Why our callbacks stopped Ipopt (or refused to evaluate); Ipopt itself then reports
// User_Requested_Stop or whatever its line search made of the refusals.
enum class StopReason {
  none,
  gradient_test,
  relative_decrease,
  evaluation_limit,
  time_limit,
  no_progress,  // Ipopt accepted a step that left x where it was
  initial_point,
  exception,
};

// One point with its cost and gradient.
struct Point {
  Eigen::VectorXd x;
  Eigen::VectorXd g;
  double f = kNaN;
  bool set = false;
};

class IpoptProblem final : public Ipopt::TNLP {
 public:
  IpoptProblem(SmoothProblem& problem, const Options& options, bool enforce_constraints,
               const Eigen::VectorXd& x0, const Eigen::VectorXd& lower,
               const Eigen::VectorXd& upper, bool bounded, Clock::time_point start,
               std::vector<IterationRecord>* history)
      : problem_(problem),
        options_(options),
        n_(problem.dimension()),
        m_(enforce_constraints ? problem.constraint_count() : 0),
        bounded_(bounded),
        start_(start),
        x0_(x0),
        lower_(lower),
        upper_(upper),
        past_costs_(static_cast<std::size_t>(options.past), 0.0),
        history_(history) {
    previous_x_.resize(n_);
    for (Point* point : {&cache_, &iterate_, &best_}) {
      point->x.resize(n_);
      point->g.resize(n_);
    }
    if (m_ > 0) {
      constraint_x_.resize(n_);
      c_.resize(m_);
      jacobian_.resize(static_cast<Eigen::Index>(m_) * n_);
    }
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = n_;
    m = m_;
    nnz_jac_g = m_ * n_;
    nnz_h_lag = 0;  // limited-memory Hessian: eval_h is never called
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index /*n*/, Number* x_l, Number* x_u, Index /*m*/, Number* g_l,
                       Number* g_u) override {
    // Infinite entries fall below/above nlp_lower/upper_bound_inf (+-1e19): no bound.
    Eigen::Map<Eigen::VectorXd>(x_l, n_) = lower_;
    Eigen::Map<Eigen::VectorXd>(x_u, n_) = upper_;
    for (int i = 0; i < m_; ++i) {
      g_l[i] = -kInfinity;
      g_u[i] = 0.0;
    }
    return true;
  }

  bool get_starting_point(Index /*n*/, bool init_x, Number* x, bool init_z, Number* /*z_L*/,
                          Number* /*z_U*/, Index /*m*/, bool init_lambda,
                          Number* /*lambda*/) override {
    // No warm start of the multipliers is configured, so Ipopt asks for x only.
    if (init_z || init_lambda) return false;
    if (init_x) Eigen::Map<Eigen::VectorXd>(x, n_) = x0_;
    return true;
  }

  bool eval_f(Index /*n*/, const Number* x, bool /*new_x*/, Number& obj_value) override {
    if (!evaluate_at(x)) return false;
    obj_value = cache_.f;
    return true;
  }

  bool eval_grad_f(Index /*n*/, const Number* x, bool /*new_x*/, Number* grad_f) override {
    if (!evaluate_at(x)) return false;
    Eigen::Map<Eigen::VectorXd>(grad_f, n_) = cache_.g;
    // Ipopt asks for the gradient only at iterates (trial points need f alone), so this is the
    // point the next intermediate_callback reports on.
    iterate_ = cache_;
    return true;
  }

  bool eval_g(Index /*n*/, const Number* x, bool /*new_x*/, Index /*m*/, Number* g) override {
    if (!constraints_at(x, false)) return false;
    Eigen::Map<Eigen::VectorXd>(g, m_) = c_;
    return true;
  }

  bool eval_jac_g(Index /*n*/, const Number* x, bool /*new_x*/, Index /*m*/, Index /*nele_jac*/,
                  Index* iRow, Index* jCol, Number* values) override {
    if (values == nullptr) {
      // Dense, row-major: entry k is (k / n, k % n), the layout evaluate_constraints writes.
      for (Index k = 0; k < m_ * n_; ++k) {
        iRow[k] = k / n_;
        jCol[k] = k % n_;
      }
      return true;
    }
    if (!constraints_at(x, true)) return false;
    Eigen::Map<Eigen::VectorXd>(values, static_cast<Eigen::Index>(m_) * n_) = jacobian_;
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn /*status*/, Index /*n*/, const Number* x,
                         const Number* /*z_L*/, const Number* /*z_U*/, Index /*m*/,
                         const Number* /*g*/, const Number* /*lambda*/, Number /*obj_value*/,
                         const Ipopt::IpoptData* /*ip_data*/,
                         Ipopt::IpoptCalculatedQuantities* /*ip_cq*/) override {
    final_x_ = Eigen::Map<const Eigen::VectorXd>(x, n_);
    have_final_ = true;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode mode, Index iter, Number obj_value,
                             Number /*inf_pr*/, Number /*inf_du*/, Number /*mu*/, Number /*d_norm*/,
                             Number /*regularization_size*/, Number /*alpha_du*/, Number alpha_pr,
                             Index /*ls_trials*/, const Ipopt::IpoptData* /*ip_data*/,
                             Ipopt::IpoptCalculatedQuantities* /*ip_cq*/) override {
    if (stop_ != StopReason::none) return false;
    iterations_ = std::max(iterations_, static_cast<int>(iter));
    // In the restoration phase Ipopt minimizes infeasibility and asks for no cost gradient.
    const bool regular = mode == Ipopt::RegularMode && iterate_.set;
    if (history_ != nullptr && iter > 0) {
      history_->push_back(IterationRecord{static_cast<int>(iter), regular ? iterate_.f : obj_value,
                                          regular ? iterate_.g.lpNorm<Eigen::Infinity>() : kNaN,
                                          alpha_pr, evaluations_});
    }
    if (regular) {
      const bool stalled = iter > 0 && no_progress();
      previous_x_ = iterate_.x;
      // Ipopt relaxes the bounds slightly (bound_relax_factor); only iterates inside the
      // original ones may be returned.
      if (m_ == 0 && (!best_.set || iterate_.f < best_.f) && within_bounds(iterate_.x)) {
        best_ = iterate_;
      }
      if (iterate_passes_gradient_test()) return request_stop(StopReason::gradient_test);
      if (stalled) return request_stop(StopReason::no_progress);
      if (m_ == 0 && !bounded_ && relative_decrease_test_passes(static_cast<int>(iter))) {
        return request_stop(StopReason::relative_decrease);
      }
    }
    if (options_.time_limit_s > 0.0 &&
        std::chrono::duration<double>(Clock::now() - start_).count() >= options_.time_limit_s) {
      return request_stop(StopReason::time_limit);
    }
    return true;
  }

  // After OptimizeTNLP: picks the returned point and fills the Summary.
  void finish(Ipopt::ApplicationReturnStatus status, Eigen::VectorXd& x, Summary& summary) {
    summary.iterations = iterations_;
    summary.initial_cost = initial_cost_;
    set_termination(status, summary);
    // A refused start leaves x as given.
    const Point* chosen = stop_ == StopReason::initial_point ? nullptr : returned_point();
    if (chosen != nullptr) {
      x = chosen->x;
      summary.final_cost = chosen->f;
      summary.gradient_norm = chosen->g.lpNorm<Eigen::Infinity>();
      if (m_ > 0 && stop_ != StopReason::exception &&
          summary.termination != Termination::invalid_input) {
        detail::judge_feasibility(violation_at(chosen->x), options_.constraint_tolerance, summary);
      }
    }
    summary.evaluations = evaluations_;
    const bool budget_stop = summary.termination == Termination::max_iterations ||
                             summary.termination == Termination::stopped;
    if (budget_stop && (m_ > 0 || bounded_) && options_.relative_cost_tolerance > 0.0) {
      summary.message +=
          "; relative_cost_tolerance is not applied with bounds or constraints (barrier iterates "
          "are not monotone in f)";
    }
  }

 private:
  bool request_stop(StopReason reason) {
    stop_ = reason;
    return false;
  }

  // The problem's cost and gradient at x, evaluated once per distinct point: Ipopt asks for f
  // at trial points and for the gradient again at the accepted one, and both come from one
  // SmoothProblem::evaluate call.
  bool evaluate_at(const Number* x) {
    if (cache_.set && detail::same_point(cache_.x, x)) return cache_ok_;
    if (stop_ != StopReason::none) return false;
    if (evaluations_ >= options_.max_evaluations) {
      stop_ = StopReason::evaluation_limit;
      return false;
    }
    return evaluate_fresh(x);
  }

  bool evaluate_fresh(const Number* x) {
    try {
      ++evaluations_;
      cache_.x = Eigen::Map<const Eigen::VectorXd>(x, n_);
      cache_.f = kInfinity;
      const bool evaluated = problem_.evaluate(x, &cache_.f, cache_.g.data());
      cache_.set = true;
      cache_ok_ = evaluated && std::isfinite(cache_.f) && cache_.g.allFinite();
      if (evaluations_ == 1) {
        initial_cost_ = evaluated ? cache_.f : kNaN;
        if (!cache_ok_) {
          initial_failure_ = evaluated ? "non-finite cost or gradient at the initial point"
                                       : "evaluate failed at the initial point";
          stop_ = StopReason::initial_point;
        }
      }
      return cache_ok_;
    } catch (const std::exception& error) {
      record_exception(error.what());
    } catch (...) {
      record_exception("unknown exception");
    }
    cache_.set = false;
    return false;
  }

  // c (and the Jacobian when asked) at x, cached per point; constraint calls are not counted in
  // Summary::evaluations, which counts SmoothProblem::evaluate.
  bool constraints_at(const Number* x, bool want_jacobian) {
    if (constraints_set_ && detail::same_point(constraint_x_, x) &&
        (!want_jacobian || jacobian_set_)) {
      return constraints_ok_;
    }
    if (stop_ != StopReason::none) return false;
    const bool first = !constraints_tried_;
    const bool ok = evaluate_constraints_fresh(x, want_jacobian);
    if (first && !ok && stop_ == StopReason::none) {
      initial_failure_ = "constraint evaluation failed or was not finite at the initial point";
      stop_ = StopReason::initial_point;
    }
    return ok;
  }

  bool evaluate_constraints_fresh(const Number* x, bool want_jacobian) {
    constraints_tried_ = true;
    try {
      double* jacobian = want_jacobian ? jacobian_.data() : nullptr;
      constraints_ok_ = problem_.evaluate_constraints(x, c_.data(), jacobian) && c_.allFinite() &&
                        (!want_jacobian || jacobian_.allFinite());
      constraint_x_ = Eigen::Map<const Eigen::VectorXd>(x, n_);
      constraints_set_ = true;
      jacobian_set_ = want_jacobian;
      return constraints_ok_;
    } catch (const std::exception& error) {
      record_exception(error.what());
    } catch (...) {
      record_exception("unknown exception");
    }
    constraints_set_ = false;
    return false;
  }

  // max(0, max_i c_i(x)) and the bound violation; +inf when c cannot be evaluated at x.
  double violation_at(const Eigen::VectorXd& x) {
    const bool known = constraints_set_ && detail::same_point(constraint_x_, x.data());
    double violation = kInfinity;
    if ((known && constraints_ok_) || (!known && evaluate_constraints_fresh(x.data(), false))) {
      violation = std::max(0.0, c_.maxCoeff());
    }
    // Ipopt honours the bounds (honor_original_bounds); the report covers them all the same.
    return std::max({violation, (lower_ - x).maxCoeff(), (x - upper_).maxCoeff()});
  }

  void record_exception(const char* what) {
    std::snprintf(error_, sizeof(error_), "%s", what);
    stop_ = StopReason::exception;
  }

  bool within_bounds(const Eigen::VectorXd& x) const {
    return (x.array() >= lower_.array()).all() && (x.array() <= upper_.array()).all();
  }

  // Options::gradient_tolerance at the current iterate, on the Lagrangian gradient with
  // least-squares multipliers when bounds or constraints are near (detail::kkt_test_passes).
  // Needs the constraint Jacobian at the iterate, which Ipopt asks for at every iterate.
  bool iterate_passes_gradient_test() const {
    if (!iterate_.set) return false;
    const bool have_constraints = constraints_set_ && constraints_ok_ && jacobian_set_ &&
                                  detail::same_point(constraint_x_, iterate_.x.data());
    if (m_ > 0 && !have_constraints) return false;
    detail::KktPoint point;
    point.x = &iterate_.x;
    point.gradient = &iterate_.g;
    point.m = m_;
    point.c = c_.data();
    point.jacobian = jacobian_.data();
    if (bounded_) {
      point.lower = &lower_;
      point.upper = &upper_;
    }
    return detail::kkt_test_passes(point, options_);
  }

  // When its line search finds no acceptable step, Ipopt may still accept one of roundoff size
  // (and then let its watchdog take full, cost-increasing steps). A step below Ipopt's own
  // tiny_step_tol (10 eps, relative) is no progress; it ends the solve, honestly reported.
  bool no_progress() const {
    const double x_norm = std::max(1.0, iterate_.x.lpNorm<Eigen::Infinity>());
    return (iterate_.x - previous_x_).lpNorm<Eigen::Infinity>() <=
           10.0 * std::numeric_limits<double>::epsilon() * x_norm;
  }

  // (f_{k-past} - f_k) / max(1, |f_k|) <= relative_cost_tolerance, as in the in-tree L-BFGS;
  // a cost that went up over the window (Ipopt's watchdog allows that) is not convergence.
  bool relative_decrease_test_passes(int iteration) {
    const int past = options_.past;
    const auto slot = static_cast<std::size_t>(iteration % past);
    const double f = iterate_.f;
    bool passes = false;
    if (iteration >= past) {
      const double decrease = past_costs_[slot] - f;
      passes = decrease >= 0.0 &&
               decrease <= options_.relative_cost_tolerance * std::max(1.0, std::abs(f));
    }
    past_costs_[slot] = f;
    return passes;
  }

  // Ipopt's final point, unless (penalty form) a recorded iterate is cheaper. The final point
  // can differ from every evaluated one (Ipopt projects it into the original bounds after
  // relaxing them), and is then evaluated once more, within the budget.
  const Point* returned_point() {
    const Point* final_point = nullptr;
    if (have_final_) {
      for (const Point* known : {&iterate_, &best_, &cache_}) {
        if (known->set && detail::same_point(known->x, final_x_.data()) &&
            (known != &cache_ || cache_ok_)) {
          final_point = known;
          break;
        }
      }
      if (final_point == nullptr && evaluations_ < options_.max_evaluations &&
          stop_ != StopReason::exception && evaluate_fresh(final_x_.data())) {
        final_point = &cache_;
      }
    }
    if (m_ > 0 || !best_.set) {
      return final_point != nullptr ? final_point : (iterate_.set ? &iterate_ : nullptr);
    }
    return final_point == nullptr || best_.f < final_point->f ? &best_ : final_point;
  }

  void set_termination(Ipopt::ApplicationReturnStatus status, Summary& summary) const {
    auto outcome = [&summary](Termination termination, std::string message) {
      summary.termination = termination;
      summary.message = std::move(message);
    };
    switch (stop_) {
      case StopReason::exception:
        return outcome(Termination::failed, std::string("exception from the problem: ") + error_);
      case StopReason::initial_point:
        return outcome(Termination::failed, initial_failure_);
      case StopReason::gradient_test: {
        std::string message = iterations_ == 0 ? "gradient tolerance reached at the initial point"
                                               : "gradient tolerance reached";
        if (m_ > 0 || bounded_) message += " (Lagrangian gradient, least-squares multipliers)";
        return outcome(Termination::converged, std::move(message));
      }
      case StopReason::relative_decrease: {
        char buffer[96];
        std::snprintf(buffer, sizeof(buffer),
                      "relative cost decrease below tolerance over %d iteration%s", options_.past,
                      options_.past == 1 ? "" : "s");
        return outcome(Termination::converged, buffer);
      }
      case StopReason::evaluation_limit:
        return outcome(Termination::max_iterations, "evaluation limit reached");
      case StopReason::time_limit:
        return outcome(Termination::stopped, "time limit reached");
      case StopReason::no_progress:
        // The gradient test, applied before this stop, did not pass at this point.
        return outcome(Termination::failed,
                       "Ipopt: its line search found no decrease (the accepted step left x "
                       "unchanged)");
      case StopReason::none:
        break;
    }
    switch (status) {
      case Ipopt::Solve_Succeeded:
        return outcome(Termination::converged, "Ipopt: optimal solution found (tol)");
      case Ipopt::Solved_To_Acceptable_Level:
        return outcome(Termination::converged,
                       "Ipopt: solved to its acceptable level (set to the requested tolerances)");
      case Ipopt::Infeasible_Problem_Detected:
        return outcome(Termination::infeasible,
                       "Ipopt: converged to a point of local infeasibility");
      case Ipopt::Search_Direction_Becomes_Too_Small:
        if (iterate_passes_gradient_test()) {
          return outcome(Termination::converged,
                         "Ipopt: search direction too small at a point that passes the gradient "
                         "test");
        }
        return outcome(Termination::failed,
                       "Ipopt: search direction became too small before a convergence test "
                       "passed");
      case Ipopt::Maximum_Iterations_Exceeded:
        return outcome(Termination::max_iterations, "iteration limit reached (Ipopt max_iter)");
      case Ipopt::Maximum_CpuTime_Exceeded:
        return outcome(Termination::stopped, "time limit reached (Ipopt max_cpu_time)");
      case Ipopt::Diverging_Iterates:
        return outcome(Termination::failed, "Ipopt: iterates diverging");
      case Ipopt::Restoration_Failed:
        return outcome(Termination::failed, "Ipopt: restoration phase failed");
      case Ipopt::Error_In_Step_Computation:
        return outcome(Termination::failed, "Ipopt: error in step computation");
      case Ipopt::Invalid_Number_Detected:
        return outcome(Termination::failed, "Ipopt: invalid number detected");
      case Ipopt::Invalid_Problem_Definition:
        return outcome(Termination::invalid_input, "Ipopt: invalid problem definition");
      case Ipopt::Invalid_Option:
        return outcome(Termination::invalid_input, "Ipopt: invalid option");
      case Ipopt::Not_Enough_Degrees_Of_Freedom:
        return outcome(Termination::invalid_input, "Ipopt: not enough degrees of freedom");
      case Ipopt::User_Requested_Stop:
        return outcome(Termination::failed, "Ipopt: stopped without a recorded reason");
      case Ipopt::Feasible_Point_Found:
        return outcome(Termination::failed, "Ipopt: feasible point found (square problem mode)");
      case Ipopt::Insufficient_Memory:
        return outcome(Termination::failed, "Ipopt: insufficient memory");
      case Ipopt::Unrecoverable_Exception:
      case Ipopt::NonIpopt_Exception_Thrown:
      case Ipopt::Internal_Error:
      default: {
        char buffer[64];
        std::snprintf(buffer, sizeof(buffer), "Ipopt: internal error (status %d)",
                      static_cast<int>(status));
        return outcome(Termination::failed, buffer);
      }
    }
  }

  SmoothProblem& problem_;
  const Options& options_;
  const int n_;
  const int m_;
  const bool bounded_;
  const Clock::time_point start_;
  const Eigen::VectorXd x0_;
  const Eigen::VectorXd lower_;
  const Eigen::VectorXd upper_;

  Point cache_;  // the last evaluated point
  bool cache_ok_ = false;
  Point iterate_;  // Ipopt's current iterate (the last point whose gradient it asked for)
  Point best_;     // cheapest iterate (penalty form only)
  Eigen::VectorXd previous_x_;  // the iterate before iterate_

  Eigen::VectorXd constraint_x_;
  Eigen::VectorXd c_;
  Eigen::VectorXd jacobian_;  // row-major m x n
  bool constraints_tried_ = false;
  bool constraints_set_ = false;
  bool constraints_ok_ = false;
  bool jacobian_set_ = false;

  Eigen::VectorXd final_x_;
  bool have_final_ = false;

  int evaluations_ = 0;
  int iterations_ = 0;
  double initial_cost_ = kNaN;
  const char* initial_failure_ = "";
  std::vector<double> past_costs_;
  std::vector<IterationRecord>* history_;

  StopReason stop_ = StopReason::none;
  char error_[192] = {};
};

// Ipopt's tolerances must be > 0; 0 (allowed by Options) asks for no tolerance to pass.
double ipopt_tolerance(double tolerance) {
  return tolerance > 0.0 ? tolerance : std::numeric_limits<double>::min();
}

// Sets every Ipopt option we rely on; false with *why naming the Options field on refusal.
bool configure(Ipopt::OptionsList& ipopt, const Options& options, std::string* why) {
  if (!(options.armijo < 0.5)) {
    char buffer[128];
    std::snprintf(buffer, sizeof(buffer),
                  "armijo: Ipopt's Armijo factor (eta_phi) must be < 0.5 (got %g)", options.armijo);
    *why = buffer;
    return false;
  }
  const double tol = ipopt_tolerance(options.gradient_tolerance);
  const double constraint_tol = ipopt_tolerance(options.constraint_tolerance);
  struct Numeric {
    const char* name;
    double value;
    const char* field;
  };
  const Numeric numeric[] = {
      {"tol", tol, "gradient_tolerance"},
      {"dual_inf_tol", tol, "gradient_tolerance"},
      {"constr_viol_tol", constraint_tol, "constraint_tolerance"},
      {"acceptable_tol", tol, "gradient_tolerance"},
      {"acceptable_dual_inf_tol", tol, "gradient_tolerance"},
      {"acceptable_constr_viol_tol", constraint_tol, "constraint_tolerance"},
      {"acceptable_compl_inf_tol", 1e-4, nullptr},  // = compl_inf_tol's default
      // Ipopt relaxes every bound by this factor (default 1e-8, relative) and measures
      // constr_viol_tol against the relaxed bounds; kept well inside constraint_tolerance.
      {"bound_relax_factor", std::min(1e-8, 0.1 * options.constraint_tolerance),
       "constraint_tolerance"},
      {"eta_phi", options.armijo, "armijo"},
      {"max_cpu_time", options.time_limit_s > 0.0 ? options.time_limit_s : 1e20, "time_limit_s"},
  };
  struct Integer {
    const char* name;
    int value;
    const char* field;
  };
  const Integer integer[] = {
      {"max_iter", options.max_iterations, "max_iterations"},
      {"limited_memory_max_history", options.memory, "memory"},
      {"print_level", 0, nullptr},
  };
  const auto refused = [why](const char* field, const char* name) {
    *why = field != nullptr ? std::string(field) + ": refused by Ipopt as " + name
                            : std::string("Ipopt refused its option ") + name;
    return false;
  };
  for (const Numeric& option : numeric) {
    if (!ipopt.SetNumericValue(option.name, option.value)) {
      return refused(option.field, option.name);
    }
  }
  for (const Integer& option : integer) {
    if (!ipopt.SetIntegerValue(option.name, option.value)) {
      return refused(option.field, option.name);
    }
  }
  if (!ipopt.SetStringValue("hessian_approximation", "limited-memory")) {
    return refused(nullptr, "hessian_approximation");
  }
  return ipopt.SetStringValue("sb", "yes") || refused(nullptr, "sb");
}

void solve_with_ipopt(SmoothProblem& problem, const Options& options, Eigen::VectorXd& x,
                      bool enforce_constraints, Clock::time_point start, Summary& summary) {
  const int n = problem.dimension();
  Eigen::VectorXd lower;
  Eigen::VectorXd upper;
  problem.bounds(&lower, &upper);
  std::string why;
  bool bounded = false;
  if (!detail::bounds_are_valid(lower, upper, n, &why, &bounded)) {
    summary.termination = Termination::invalid_input;
    summary.message = std::move(why);
    return;
  }
  // No console journal: nothing Ipopt (or MUMPS through it) reports can reach stdout.
  const Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(false);
  if (!configure(*app->Options(), options, &why)) {
    summary.termination = Termination::invalid_input;
    summary.message = std::move(why);
    return;
  }
  if (app->Initialize("") != Ipopt::Solve_Succeeded) {  // "": no ipopt.opt file is read
    summary.termination = Termination::failed;
    summary.message = "Ipopt: initialization failed";
    return;
  }
  if (options.record_history) summary.history.reserve(detail::history_capacity(options));
  const Ipopt::SmartPtr<IpoptProblem> tnlp =
      new IpoptProblem(problem, options, enforce_constraints, x, lower, upper, bounded, start,
                       options.record_history ? &summary.history : nullptr);
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(GetRawPtr(tnlp));
  tnlp->finish(status, x, summary);
}

// "ipopt" and "ipopt-hard": the same solve, with or without the constraints.
class IpoptBackend final : public Backend {
 public:
  IpoptBackend(std::string_view name, std::string_view description, bool enforce_constraints)
      : name_(name), description_(description), enforce_constraints_(enforce_constraints) {}
  std::string_view name() const override { return name_; }
  std::string_view description() const override { return description_; }
  bool handles_constraints() const override { return enforce_constraints_; }
  // Ipopt's iterates stay inside the bounds, and the returned point inside the original ones.
  bool honours_bounds() const override { return true; }
  Summary solve(SmoothProblem& problem, const Options& options, Eigen::VectorXd& x) const override {
    try {
      const std::scoped_lock lock(detail::mumps_mutex());
      return detail::guarded_solve(name_, "Ipopt", [&](Summary& summary, Clock::time_point start) {
        solve_with_ipopt(problem, options, x, enforce_constraints_, start, summary);
      });
    } catch (const std::exception& error) {  // the lock itself (std::system_error)
      Summary summary;
      summary.backend = name_;
      summary.termination = Termination::failed;
      summary.message = std::string("Ipopt: could not serialize the solve: ") + error.what();
      return summary;
    }
  }

 private:
  std::string_view name_;
  std::string_view description_;
  bool enforce_constraints_;
};

}  // namespace

namespace detail {
// The one lock around every Ipopt solve (see the top of the file), shared with the QP backend.
std::mutex& mumps_mutex() {
  static std::mutex mutex;
  return mutex;
}

const Backend& ipopt_backend() {
  static const IpoptBackend backend(
      "ipopt",
      "Ipopt 3.11 interior point with a limited-memory Hessian on the objective alone; honours "
      "simple bounds, ignores inequality constraints",
      false);
  return backend;
}
const Backend& ipopt_hard_backend() {
  static const IpoptBackend backend(
      "ipopt-hard",
      "Ipopt 3.11 interior point with a limited-memory Hessian; enforces inequality constraints "
      "(dense Jacobian) and simple bounds",
      true);
  return backend;
}
}  // namespace detail

}  // namespace stoft::solvers
