// In-tree limited-memory BFGS, the default backend.
//
// Two-loop recursion with the Shanno-Phua initial scaling gamma = s'y / y'y, a Lewis-Overton
// weak-Wolfe line search (bisection once a bracket exists, doubling before that), and a cautious
// (Li-Fukushima) memory update. The kick and walk costs are penalty integrals that are only
// piecewise smooth; weak Wolfe with bisection needs no interpolation model of f, so it does not
// break down at the kinks the way cubic-interpolating strong-Wolfe searches do.
//
// The problems are 2-10 dimensional and solve in microseconds, so a dozen separate vector
// allocations would be a visible share of a solve: all storage is one block allocated at solve
// start and viewed through Eigen::Map. Iterates move between buffers by pointer swaps, never by
// copies, and the iteration loop does not allocate (history records go into a vector reserved
// up front).

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <exception>
#include <limits>
#include <memory>
#include <string>
#include <utility>

#include "backends.h"

namespace stoft::solvers {
namespace {

using Clock = std::chrono::steady_clock;
using Vector = Eigen::Map<Eigen::VectorXd>;
using Matrix = Eigen::Map<Eigen::MatrixXd>;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Li-Fukushima cautious update: keep (s, y) only when s'y > eps * ||g||_inf * s's (exponent 1 on
// the gradient norm). Far from a minimizer this drops pairs of non-positive or negligible
// curvature, which a nonconvex or kinked cost produces, so the implicit inverse Hessian stays
// positive definite; near a minimizer the threshold vanishes with ||g|| and every pair is kept,
// which keeps the superlinear rate.
constexpr double kCautiousFactor = 1e-6;

enum class SearchOutcome {
  accepted,  // a weak-Wolfe point was found
  failed,    // trial budget spent or the bracket shrank below the resolution of x
  budget,    // Options::max_evaluations reached
};

struct SearchResult {
  SearchOutcome outcome = SearchOutcome::failed;
  double step = 0.0;
  int trials = 0;
  // On a non-accepted outcome: a trial that did satisfy sufficient decrease (kept in the low
  // buffers), so the solve can still return the best point it has seen.
  bool have_low = false;
};

class LbfgsSolve {
 public:
  LbfgsSolve(SmoothProblem& problem, const Options& options, CurvatureMemory* memory)
      : problem_(problem),
        options_(options),
        carried_(memory),
        n_(problem.dimension()),
        memory_(options.memory),
        storage_(std::make_unique_for_overwrite<double[]>(
            static_cast<std::size_t>(n_) * (7 + 2 * static_cast<std::size_t>(memory_)) +
            2 * static_cast<std::size_t>(memory_) + static_cast<std::size_t>(options.past))) {
    double* next = storage_.get();
    const auto take = [&next](std::size_t count) {
      double* block = next;
      next += count;
      return block;
    };
    const auto n = static_cast<std::size_t>(n_);
    const auto m = static_cast<std::size_t>(memory_);
    x_ = take(n);
    g_ = take(n);
    x_trial_ = take(n);
    g_trial_ = take(n);
    x_low_ = take(n);
    g_low_ = take(n);
    d_ = take(n);
    s_ = take(n * m);
    y_ = take(n * m);
    rho_ = take(m);
    alpha_ = take(m);
    past_costs_ = take(static_cast<std::size_t>(options.past));
  }

  void run(Eigen::VectorXd& x, Summary& summary) {
    const Clock::time_point start = Clock::now();
    summary.backend = "lbfgs";
    try {
      iterate(x, summary, start);
    } catch (const std::exception& error) {
      finish_with_exception(summary, error.what());
    } catch (...) {
      finish_with_exception(summary, "unknown exception");
    }
    // x_ holds the last accepted point whatever happened: line-search trials never touch it.
    if (started_) x = vec(x_);
    if (started_ && carried_ != nullptr) save_memory();
    summary.evaluations = evaluations_;
    summary.wall_time_s = std::chrono::duration<double>(Clock::now() - start).count();
  }

 private:
  Vector vec(double* data) const { return Vector(data, n_); }

  // Evaluates the start point; false (with the summary's termination set) when the solve ends
  // there, a failed evaluation or a gradient already within tolerance.
  bool begin(const Eigen::VectorXd& x0, Summary& summary, double* g_norm_out) {
    vec(x_) = x0;
    ++evaluations_;
    const bool evaluated = problem_.evaluate(x_, &f_, g_);
    if (!evaluated || !std::isfinite(f_) || !vec(g_).allFinite()) {
      const double nan = std::numeric_limits<double>::quiet_NaN();
      summary.initial_cost = evaluated ? f_ : nan;
      summary.final_cost = summary.initial_cost;
      summary.gradient_norm = nan;
      summary.termination = Termination::failed;
      summary.message = evaluated ? "non-finite cost or gradient at the initial point"
                                  : "evaluate failed at the initial point";
      return false;
    }
    started_ = true;
    summary.initial_cost = f_;
    past_costs_[0] = f_;
    const double g_norm = vec(g_).lpNorm<Eigen::Infinity>();
    *g_norm_out = g_norm;
    set_result(summary, g_norm);

    if (detail::gradient_test_passes(vec(x_), vec(g_), options_.gradient_tolerance)) {
      summary.termination = Termination::converged;
      summary.message = "gradient tolerance reached at the initial point";
      return false;
    }
    return true;
  }

  // The iteration and time limits, checked before each iteration.
  bool limit_reached(int iteration, Summary& summary, Clock::time_point start) const {
    if (iteration >= options_.max_iterations) {
      summary.termination = Termination::max_iterations;
      summary.message = "iteration limit reached";
      return true;
    }
    if (options_.time_limit_s > 0.0 &&
        std::chrono::duration<double>(Clock::now() - start).count() >= options_.time_limit_s) {
      summary.termination = Termination::stopped;
      summary.message = "time limit reached";
      return true;
    }
    return false;
  }

  // The convergence tests after an iteration: the gradient, then the relative decrease.
  bool converged(int iteration, Summary& summary) {
    if (detail::gradient_test_passes(vec(x_), vec(g_), options_.gradient_tolerance)) {
      summary.termination = Termination::converged;
      summary.message = "gradient tolerance reached";
      return true;
    }
    if (relative_decrease_test_passes(iteration)) {
      summary.termination = Termination::converged;
      char buffer[96];
      std::snprintf(buffer, sizeof(buffer),
                    "relative cost decrease below tolerance over %d iteration%s", options_.past,
                    options_.past == 1 ? "" : "s");
      summary.message = buffer;
      return true;
    }
    return false;
  }

  void iterate(const Eigen::VectorXd& x0, Summary& summary, Clock::time_point start) {
    const bool record = options_.record_history;
    if (record) summary.history.reserve(detail::history_capacity(options_));
    double g_norm = 0.0;
    if (!begin(x0, summary, &g_norm)) return;

    // Steepest descent with a step of at most 1 / ||g||_inf, unless carried curvature gives a
    // quasi-Newton direction, whose natural step is 1.
    vec(d_).noalias() = -vec(g_);
    double step = std::min(1.0, 1.0 / g_norm);
    if (carried_ != nullptr) load_memory(g_norm);
    if (pairs_ > 0) {
      two_loop_direction();
      step = 1.0;
    }
    int iteration = 0;

    for (;;) {
      if (limit_reached(iteration, summary, start)) return;

      double slope = vec(g_).dot(vec(d_));
      if (!(slope < 0.0)) {
        // Roundoff in the two-loop recursion can cost descent; steepest descent always has it.
        pairs_ = 0;
        vec(d_).noalias() = -vec(g_);
        slope = -vec(g_).squaredNorm();
        step = std::min(1.0, 1.0 / g_norm);
      }

      start_cost_ = f_;
      const SearchResult search = line_search(step, slope);
      const bool accepted = search.outcome == SearchOutcome::accepted;
      if (!accepted && !search.have_low) {
        finish_line_search(summary, search, step, slope);
        return;
      }
      // The previous iterate lands in the trial (or low) buffers, where the memory update reads
      // it.
      double*& x_old = accepted ? x_trial_ : x_low_;
      double*& g_old = accepted ? g_trial_ : g_low_;
      std::swap(x_, x_old);
      std::swap(g_, g_old);
      f_ = accepted ? f_trial_ : f_low_;
      ++iteration;
      g_norm = vec(g_).lpNorm<Eigen::Infinity>();
      summary.iterations = iteration;
      set_result(summary, g_norm);
      if (record) {
        summary.history.push_back(
            IterationRecord{iteration, f_, g_norm, search.step, evaluations_});
      }

      if (converged(iteration, summary)) return;
      if (!accepted) {
        finish_line_search(summary, search, step, slope);
        return;
      }
      if (options_.on_iteration && !options_.on_iteration(iteration, x_, f_)) {
        summary.termination = Termination::stopped;
        summary.message = "stopped by the iteration callback";
        return;
      }

      update_memory(x_old, g_old, g_norm);
      two_loop_direction();
      step = pairs_ > 0 ? 1.0 : std::min(1.0, 1.0 / g_norm);
    }
  }

  // Lewis-Overton bracketing: [low, high] always contains a weak-Wolfe step for a function
  // bounded below along d (also for piecewise-smooth f), so bisection terminates without any
  // smoothness assumption. Failed or non-finite evaluations count as f = +inf.
  SearchResult line_search(double step, double slope) {
    const double armijo_slope = options_.armijo * slope;
    const double wolfe_slope = options_.wolfe * slope;
    // Below this bracket width x + t*d no longer changes in floating point.
    const double min_width = std::numeric_limits<double>::epsilon() *
                             std::max(1.0, vec(x_).lpNorm<Eigen::Infinity>()) /
                             vec(d_).lpNorm<Eigen::Infinity>();
    double low = 0.0;
    double high = kInfinity;
    SearchResult result;
    while (result.trials < options_.max_line_search) {
      if (evaluations_ >= options_.max_evaluations) {
        result.outcome = SearchOutcome::budget;
        result.step = low;
        return result;
      }
      vec(x_trial_).noalias() = vec(x_) + step * vec(d_);
      ++result.trials;
      ++evaluations_;
      double f_trial = kInfinity;
      const bool evaluated = problem_.evaluate(x_trial_, &f_trial, g_trial_);
      if (!evaluated || !std::isfinite(f_trial) || !vec(g_trial_).allFinite() ||
          f_trial > f_ + step * armijo_slope) {
        high = step;
      } else if (vec(g_trial_).dot(vec(d_)) < wolfe_slope) {
        low = step;
        f_low_ = f_trial;
        std::swap(x_low_, x_trial_);
        std::swap(g_low_, g_trial_);
        result.have_low = true;
      } else {
        f_trial_ = f_trial;
        result.outcome = SearchOutcome::accepted;
        result.step = step;
        return result;
      }
      if (high < kInfinity) {
        if (high - low <= min_width) break;
        step = 0.5 * (low + high);
      } else {
        step *= 2.0;
      }
    }
    result.outcome = SearchOutcome::failed;
    result.step = low;
    return result;
  }

  void update_memory(double* x_old, double* g_old, double g_norm) {
    // Measured from the stored iterates rather than step * d: what enters the secant equation is
    // the displacement that actually happened in floating point.
    const Vector x = vec(x_);
    const Vector g = vec(g_);
    const double sy = (x - vec(x_old)).dot(g - vec(g_old));
    const double ss = (x - vec(x_old)).squaredNorm();
    if (!(sy > kCautiousFactor * g_norm * ss)) return;
    head_ = (head_ + 1) % memory_;
    Matrix s = ring(s_);
    Matrix y = ring(y_);
    s.col(head_) = x - vec(x_old);
    y.col(head_) = g - vec(g_old);
    rho_[head_] = 1.0 / sy;
    gamma_ = sy / y.col(head_).squaredNorm();
    pairs_ = std::min(pairs_ + 1, memory_);
  }

  // The newest pairs of the carried memory that fit, oldest first, each through the cautious
  // test at the starting gradient: a pair the new cost no longer curves along is dropped.
  void load_memory(double g_norm) {
    const CurvatureMemory& m = *carried_;
    if (m.dimension() != n_ || m.pairs() == 0 || m.y.rows() != n_ || m.y.cols() != m.pairs()) return;
    Matrix s = ring(s_);
    Matrix y = ring(y_);
    for (int k = std::max(0, m.pairs() - memory_); k < m.pairs(); ++k) {
      const double sy = m.s.col(k).dot(m.y.col(k));
      const double ss = m.s.col(k).squaredNorm();
      if (!(sy > kCautiousFactor * g_norm * ss)) continue;
      head_ = (head_ + 1) % memory_;
      s.col(head_) = m.s.col(k);
      y.col(head_) = m.y.col(k);
      rho_[head_] = 1.0 / sy;
      gamma_ = sy / m.y.col(k).squaredNorm();
      pairs_ = std::min(pairs_ + 1, memory_);
    }
  }

  // The solve's pairs, oldest first (allocates: once per solve, outside the iterations).
  void save_memory() {
    CurvatureMemory& m = *carried_;
    m.s.resize(n_, pairs_);
    m.y.resize(n_, pairs_);
    const Matrix s = ring(s_);
    const Matrix y = ring(y_);
    for (int k = 0; k < pairs_; ++k) {
      const int slot = ((head_ - pairs_ + 1 + k) % memory_ + memory_) % memory_;
      m.s.col(k) = s.col(slot);
      m.y.col(k) = y.col(slot);
    }
  }

  void two_loop_direction() {
    const Matrix s = ring(s_);
    const Matrix y = ring(y_);
    Vector d = vec(d_);
    d.noalias() = -vec(g_);
    int slot = head_;
    for (int k = 0; k < pairs_; ++k) {
      alpha_[slot] = rho_[slot] * s.col(slot).dot(d);
      d.noalias() -= alpha_[slot] * y.col(slot);
      slot = slot == 0 ? memory_ - 1 : slot - 1;
    }
    if (pairs_ > 0) d *= gamma_;
    for (int k = 0; k < pairs_; ++k) {
      slot = slot == memory_ - 1 ? 0 : slot + 1;
      const double beta = rho_[slot] * y.col(slot).dot(d);
      d.noalias() += (alpha_[slot] - beta) * s.col(slot);
    }
  }

  Matrix ring(double* data) const { return Matrix(data, n_, memory_); }

  // (f_{k-past} - f_k) / max(1, |f_k|) <= relative_cost_tolerance, LBFGS-Lite's `past` test.
  bool relative_decrease_test_passes(int iteration) {
    const int past = options_.past;
    const int slot = iteration % past;
    bool passes = false;
    if (iteration >= past) {
      const double decrease = past_costs_[slot] - f_;
      passes = decrease <= options_.relative_cost_tolerance * std::max(1.0, std::abs(f_));
    }
    past_costs_[slot] = f_;
    return passes;
  }

  // A line search from a point this close to a minimizer fails because f can no longer resolve
  // the decrease, not because the direction is bad: the linear model along the first trial
  // promises less than the relative cost test would ever ask for. This is that test applied to
  // the decrease still available instead of the decrease just achieved; it reads the cost at
  // the line search's start, which is where the slope was measured.
  bool stalled_at_roundoff(double first_step, double slope) const {
    const double predicted_decrease = -slope * first_step;
    return predicted_decrease <=
           options_.relative_cost_tolerance * std::max(1.0, std::abs(start_cost_));
  }

  // Called once the convergence tests have had their say at the returned point.
  void finish_line_search(Summary& summary, const SearchResult& search, double first_step,
                          double slope) {
    if (search.outcome == SearchOutcome::budget) {
      summary.termination = Termination::max_iterations;
      summary.message = "evaluation limit reached";
      return;
    }
    char buffer[160];
    const int written = std::snprintf(buffer, sizeof(buffer), "line search failed after %d trial%s",
                                      search.trials, search.trials == 1 ? "" : "s");
    if (stalled_at_roundoff(first_step, slope)) {
      summary.termination = Termination::converged;
      std::snprintf(buffer + written, sizeof(buffer) - static_cast<std::size_t>(written),
                    " at the roundoff limit: predicted decrease below relative_cost_tolerance");
    } else {
      summary.termination = Termination::failed;
    }
    summary.message = buffer;
  }

  void finish_with_exception(Summary& summary, const char* what) {
    if (!started_) {
      summary.initial_cost = summary.final_cost = summary.gradient_norm =
          std::numeric_limits<double>::quiet_NaN();
    }
    summary.termination = Termination::failed;
    summary.message = std::string("exception from the problem: ") + what;
  }

  void set_result(Summary& summary, double g_norm) const {
    summary.final_cost = f_;
    summary.gradient_norm = g_norm;
  }

  SmoothProblem& problem_;
  const Options& options_;
  CurvatureMemory* carried_ = nullptr;  // read at the start, written at the end; may be null
  const int n_;
  const int memory_;
  std::unique_ptr<double[]> storage_;

  // Views into storage_, n_ entries each unless noted.
  double* x_ = nullptr;
  double* g_ = nullptr;
  double f_ = 0.0;
  double* x_trial_ = nullptr;
  double* g_trial_ = nullptr;
  double f_trial_ = 0.0;
  double* x_low_ = nullptr;
  double* g_low_ = nullptr;
  double f_low_ = 0.0;
  double* d_ = nullptr;
  double start_cost_ = 0.0;  // f at the start of the current line search

  // Ring buffer (n_ x memory_, column-major) of the last accepted pairs; head_ is the newest.
  double* s_ = nullptr;
  double* y_ = nullptr;
  double* rho_ = nullptr;    // memory_
  double* alpha_ = nullptr;  // memory_
  int head_ = -1;
  int pairs_ = 0;
  double gamma_ = 1.0;

  double* past_costs_ = nullptr;  // Options::past
  int evaluations_ = 0;
  bool started_ = false;
};

class LbfgsBackend final : public Backend {
 public:
  std::string_view name() const override { return "lbfgs"; }
  std::string_view description() const override {
    return "in-tree L-BFGS: two-loop recursion, Lewis-Overton weak-Wolfe line search, cautious "
           "memory update; unconstrained (ignores bounds and constraints)";
  }
  Summary solve(SmoothProblem& problem, const Options& options, Eigen::VectorXd& x) const override {
    return solve_with_memory(problem, options, x, nullptr);
  }
  bool calls_iteration_callback() const override { return true; }
  bool uses_curvature_memory() const override { return true; }
  Summary solve_with_memory(SmoothProblem& problem, const Options& options, Eigen::VectorXd& x,
                            CurvatureMemory* memory) const override {
    Summary summary;
    LbfgsSolve(problem, options, memory).run(x, summary);
    return summary;
  }
};

}  // namespace

namespace detail {
const Backend& lbfgs_backend() {
  static const LbfgsBackend backend;
  return backend;
}
}  // namespace detail

}  // namespace stoft::solvers
