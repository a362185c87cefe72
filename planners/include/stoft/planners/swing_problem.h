#pragma once
// The STOFT formulation as a solvers::SmoothProblem: eq. (obj_func) over the unconstrained time
// variables tau (T = time_from_tau(tau)) and the free waypoints.
//
// Decision vector x = [tau_0 .. tau_{M-1}, q_free_0 (3), q_free_1 (3), ...]. The swing has two
// segments A -> B -> C; each is split into extra_waypoints + 1 MINCO pieces by free waypoints,
// so M = 2 (extra_waypoints + 1) and B is the interior waypoint after the first segment.
//
// Setup allocates; evaluate() does not.

#include <array>
#include <cstdint>

#include <Eigen/Core>

#include "stoft/planners/minco.h"
#include "stoft/planners/penalty.h"
#include "stoft/planners/stoft.h"
#include "stoft/solvers/problem.h"

namespace stoft::planners {

// The terms of eq. (obj_func), individually selectable (gradient checks, reports).
enum class CostTerm : std::uint8_t {
  energy,        // int |jerk|^2
  time,          // rho * sum T
  time_bound,    // segment durations <= t_max
  velocity,      // |v| <= v_max
  acceleration,  // |a| <= a_max
  collision,     // foot sphere outside the other leg's capsules
  workspace,     // |p - hip| <= eps_h
  floor,         // z >= floor_height
};
inline constexpr int kCostTermCount = 8;
std::string_view to_string(CostTerm term);

class SwingProblem final : public solvers::SmoothProblem {
 public:
  // `spec` must be valid (SwingSpec::validate). The spec is copied.
  explicit SwingProblem(const SwingSpec& spec);

  int dimension() const override { return dimension_; }
  Eigen::VectorXd initial_point() const override;
  bool evaluate(const double* x, double* value, double* gradient) override;

  // Restricts the cost to the given terms (all by default).
  void set_terms(const std::array<bool, kCostTermCount>& enabled) { enabled_ = enabled; }
  // Per-term values at the last evaluate() call.
  const std::array<double, kCostTermCount>& term_values() const { return term_values_; }

  int piece_count() const { return pieces_; }
  int impact_piece() const { return impact_piece_; }  // B is the end of this piece
  // Durations and trajectory for a decision vector.
  Eigen::VectorXd durations(const Eigen::VectorXd& x) const;
  Trajectory trajectory(const Eigen::VectorXd& x);

  const SwingSpec& spec() const { return spec_; }

 private:
  void decode(const double* x);
  // Adds the penalty integrals over the samples (and their partials) for the enabled terms.
  void add_sampled_penalties(bool want_gradient);
  double sample_penalties(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                          const Eigen::Vector3d& a, Eigen::Vector3d* dp, Eigen::Vector3d* dv,
                          Eigen::Vector3d* da);
  bool on(CostTerm t) const { return enabled_[static_cast<size_t>(t)]; }

  SwingSpec spec_;
  Penalty penalty_;
  int pieces_ = 0;
  int per_segment_ = 0;
  int impact_piece_ = 0;
  int free_count_ = 0;
  int dimension_ = 0;
  std::array<bool, kCostTermCount> enabled_{};
  std::array<double, kCostTermCount> term_values_{};
  std::array<double, kCostTermCount> sample_terms_{};

  Minco minco_;
  Eigen::Matrix3Xd q_, w_, dq_, dw_;
  Eigen::VectorXd tau_, T_, dT_dtau_, gT_explicit_, gT_;
  Eigen::MatrixX3d gc_;
};

}  // namespace stoft::planners
