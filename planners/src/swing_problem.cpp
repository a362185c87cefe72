#include "stoft/planners/swing_problem.h"

#include <algorithm>
#include <cmath>

namespace stoft::planners {
namespace {

// Lengths (clearance, workspace, floor) are normalized by 1 cm, so that the penalty's
// smoothing width mu = 0.01 is 0.1 mm and one weight fits all length terms.
constexpr double kLengthScale = 0.01;

size_t idx(CostTerm t) { return static_cast<size_t>(t); }

// Rows of the natural basis and its derivatives at local time t.
struct Basis {
  Eigen::Matrix<double, 1, 6> p, v, a, j;
  explicit Basis(double t) {
    const double t2 = t * t, t3 = t2 * t, t4 = t3 * t, t5 = t4 * t;
    p << 1.0, t, t2, t3, t4, t5;
    v << 0.0, 1.0, 2.0 * t, 3.0 * t2, 4.0 * t3, 5.0 * t4;
    a << 0.0, 0.0, 2.0, 6.0 * t, 12.0 * t2, 20.0 * t3;
    j << 0.0, 0.0, 0.0, 6.0, 24.0 * t, 60.0 * t2;
  }
};

// A duration guess for one segment: long enough for a rest-to-rest minimum-jerk move over the
// distance (peak acceleration 5.77 d / T^2) and for the speed change at about 40 % of a_max.
double segment_time_guess(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                          const Eigen::Vector3d& v_from, const Eigen::Vector3d& v_to,
                          const Limits& limits) {
  const double distance = (to - from).norm();
  const double by_distance = std::sqrt(6.0 * distance / limits.a_max);
  const double by_speed = 2.5 * (v_to - v_from).norm() / limits.a_max;
  return std::clamp(std::max({by_distance, by_speed, 0.1}), 0.05, limits.t_max);
}

}  // namespace

std::string_view to_string(CostTerm term) {
  switch (term) {
    case CostTerm::energy: return "energy";
    case CostTerm::time: return "time";
    case CostTerm::time_bound: return "time_bound";
    case CostTerm::velocity: return "velocity";
    case CostTerm::acceleration: return "acceleration";
    case CostTerm::collision: return "collision";
    case CostTerm::workspace: return "workspace";
    case CostTerm::floor: return "floor";
  }
  return "unknown";
}

SwingProblem::SwingProblem(const SwingSpec& spec)
    : spec_(spec), penalty_{spec.penalty_shape, spec.penalty_smoothing} {
  enabled_.fill(true);
  per_segment_ = spec_.extra_waypoints + 1;
  pieces_ = 2 * per_segment_;
  impact_piece_ = per_segment_ - 1;
  free_count_ = 2 * spec_.extra_waypoints;
  dimension_ = pieces_ + 3 * free_count_;

  BoundaryState head, tail;
  head << spec_.start.p, spec_.start.v, spec_.start.a;
  tail << spec_.end.p, spec_.end.v, spec_.end.a;
  std::vector<bool> pinned(static_cast<size_t>(pieces_ - 1), false);
  pinned[static_cast<size_t>(impact_piece_)] = spec_.mode == SwingMode::kick;
  minco_.setup(head, tail, pinned);

  q_.setZero(3, pieces_ - 1);
  w_.setZero(3, pieces_ - 1);
  dq_.setZero(3, pieces_ - 1);
  dw_.setZero(3, pieces_ - 1);
  q_.col(impact_piece_) = spec_.via;
  if (spec_.mode == SwingMode::kick) w_.col(impact_piece_) = spec_.via_velocity;
  tau_.setZero(pieces_);
  T_.setZero(pieces_);
  dT_dtau_.setZero(pieces_);
  gT_explicit_.setZero(pieces_);
  gT_.setZero(pieces_);
  gc_.setZero(6 * pieces_, 3);
}

Eigen::VectorXd SwingProblem::initial_point() const {
  Eigen::VectorXd x(dimension_);
  const Eigen::Vector3d via_v =
      spec_.mode == SwingMode::kick ? spec_.via_velocity : Eigen::Vector3d::Zero();
  const double t0 = segment_time_guess(spec_.start.p, spec_.via, spec_.start.v, via_v, spec_.limits);
  const double t1 = segment_time_guess(spec_.via, spec_.end.p, via_v, spec_.end.v, spec_.limits);
  for (int i = 0; i < pieces_; ++i) {
    x(i) = tau_from_time((i < per_segment_ ? t0 : t1) / per_segment_);
  }
  // Free waypoints start evenly spaced on the straight lines A-B and B-C.
  for (int k = 0; k < spec_.extra_waypoints; ++k) {
    const double s = static_cast<double>(k + 1) / per_segment_;
    x.segment<3>(pieces_ + 3 * k) = spec_.start.p + s * (spec_.via - spec_.start.p);
    x.segment<3>(pieces_ + 3 * (spec_.extra_waypoints + k)) =
        spec_.via + s * (spec_.end.p - spec_.via);
  }
  return x;
}

void SwingProblem::decode(const double* x) {
  for (int i = 0; i < pieces_; ++i) {
    tau_(i) = x[i];
    T_(i) = time_from_tau(x[i], &dT_dtau_(i));
  }
  // Interior waypoints: the segment-0 free ones, then B, then the segment-1 free ones.
  for (int k = 0; k < spec_.extra_waypoints; ++k) {
    q_.col(k) = Eigen::Map<const Eigen::Vector3d>(x + pieces_ + 3 * k);
    q_.col(impact_piece_ + 1 + k) =
        Eigen::Map<const Eigen::Vector3d>(x + pieces_ + 3 * (spec_.extra_waypoints + k));
  }
  minco_.generate(q_, w_, T_);
}

Eigen::VectorXd SwingProblem::durations(const Eigen::VectorXd& x) const {
  Eigen::VectorXd T(pieces_);
  for (int i = 0; i < pieces_; ++i) T(i) = time_from_tau(x(i), nullptr);
  return T;
}

Trajectory SwingProblem::trajectory(const Eigen::VectorXd& x) {
  decode(x.data());
  return minco_.trajectory();
}

double SwingProblem::sample_penalties(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                                      const Eigen::Vector3d& a, Eigen::Vector3d* dp,
                                      Eigen::Vector3d* dv, Eigen::Vector3d* da) {
  const PenaltyWeights& w = spec_.weights;
  const Limits& lim = spec_.limits;
  double total = 0.0, d = 0.0;
  dp->setZero();
  dv->setZero();
  da->setZero();
  sample_terms_.fill(0.0);

  if (on(CostTerm::velocity) && w.velocity > 0.0) {
    const double inv = 1.0 / (lim.v_max * lim.v_max);
    const double f = w.velocity * penalty_.value(v.squaredNorm() * inv - 1.0, &d);
    sample_terms_[idx(CostTerm::velocity)] = f;
    total += f;
    *dv += (w.velocity * d * 2.0 * inv) * v;
  }
  if (on(CostTerm::acceleration) && w.acceleration > 0.0) {
    const double inv = 1.0 / (lim.a_max * lim.a_max);
    const double f = w.acceleration * penalty_.value(a.squaredNorm() * inv - 1.0, &d);
    sample_terms_[idx(CostTerm::acceleration)] = f;
    total += f;
    *da += (w.acceleration * d * 2.0 * inv) * a;
  }
  if (on(CostTerm::collision) && w.collision > 0.0) {
    // One penalty per capsule keeps the term smooth where two capsules are equally close.
    for (const Capsule& capsule : spec_.other_leg) {
      Eigen::Vector3d grad;
      const double dist = capsule_distance(capsule, p, &grad);
      const double f =
          w.collision * penalty_.value((spec_.foot_radius - dist) / kLengthScale, &d);
      if (f == 0.0 && d == 0.0) continue;
      sample_terms_[idx(CostTerm::collision)] += f;
      total += f;
      *dp -= (w.collision * d / kLengthScale) * grad;
    }
  }
  if (on(CostTerm::workspace) && w.workspace > 0.0) {
    const Eigen::Vector3d r = p - spec_.hip_center;
    const double n = r.norm();
    const double f =
        w.workspace * penalty_.value((n - spec_.workspace_radius) / kLengthScale, &d);
    sample_terms_[idx(CostTerm::workspace)] = f;
    total += f;
    if (d != 0.0) *dp += (w.workspace * d / (kLengthScale * n)) * r;
  }
  if (on(CostTerm::floor) && w.floor > 0.0) {
    const double f = w.floor * penalty_.value((spec_.floor_height - p.z()) / kLengthScale, &d);
    sample_terms_[idx(CostTerm::floor)] = f;
    total += f;
    dp->z() -= w.floor * d / kLengthScale;
  }
  return total;
}

void SwingProblem::add_sampled_penalties(bool want_gradient) {
  const int kappa = spec_.samples_per_piece;
  const Eigen::MatrixX3d& c = minco_.coefficients();
  Eigen::Vector3d dp, dv, da;
  for (int i = 0; i < pieces_; ++i) {
    const double T = T_(i);
    const double step = T / kappa;
    const auto ci = c.middleRows<6>(6 * i);
    for (int j = 0; j <= kappa; ++j) {
      // Trapezoid weights (1/2, 1, ..., 1, 1/2).
      const double omega = (j == 0 || j == kappa) ? 0.5 : 1.0;
      const double s = static_cast<double>(j) / kappa;
      const Basis basis(s * T);
      const Eigen::Vector3d p = (basis.p * ci).transpose();
      const Eigen::Vector3d v = (basis.v * ci).transpose();
      const Eigen::Vector3d a = (basis.a * ci).transpose();
      const double f = sample_penalties(p, v, a, &dp, &dv, &da);
      for (int t = 0; t < kCostTermCount; ++t) term_values_[t] += step * omega * sample_terms_[t];
      if (!want_gradient || (f == 0.0 && dp.isZero() && dv.isZero() && da.isZero())) continue;
      const double wgt = step * omega;
      gc_.middleRows<6>(6 * i) += wgt * (basis.p.transpose() * dp.transpose() +
                                         basis.v.transpose() * dv.transpose() +
                                         basis.a.transpose() * da.transpose());
      // The sample sits at s T: moving T moves it along the trajectory, and the step grows.
      const Eigen::Vector3d jerk = (basis.j * ci).transpose();
      gT_explicit_(i) += omega * f / kappa + wgt * s * (dp.dot(v) + dv.dot(a) + da.dot(jerk));
    }
  }
}

bool SwingProblem::evaluate(const double* x, double* value, double* gradient) {
  for (int i = 0; i < dimension_; ++i) {
    if (!std::isfinite(x[i])) return false;
  }
  decode(x);
  const bool want_gradient = gradient != nullptr;
  term_values_.fill(0.0);
  if (want_gradient) {
    gc_.setZero();
    gT_explicit_.setZero();
  }

  if (on(CostTerm::energy)) {
    term_values_[idx(CostTerm::energy)] = minco_.energy();
    if (want_gradient) minco_.add_energy_gradient(gc_, gT_explicit_);
  }
  if (on(CostTerm::time)) {
    term_values_[idx(CostTerm::time)] = spec_.rho * T_.sum();
    if (want_gradient) gT_explicit_.array() += spec_.rho;
  }
  if (on(CostTerm::time_bound) && spec_.weights.time_bound > 0.0) {
    for (int segment = 0; segment < 2; ++segment) {
      const double duration = T_.segment(segment * per_segment_, per_segment_).sum();
      double d = 0.0;
      term_values_[idx(CostTerm::time_bound)] +=
          spec_.weights.time_bound * penalty_.value(duration / spec_.limits.t_max - 1.0, &d);
      if (want_gradient) {
        gT_explicit_.segment(segment * per_segment_, per_segment_).array() +=
            spec_.weights.time_bound * d / spec_.limits.t_max;
      }
    }
  }
  add_sampled_penalties(want_gradient);

  double total = 0.0;
  for (double v : term_values_) total += v;
  if (!std::isfinite(total)) return false;
  *value = total;
  if (!want_gradient) return true;

  minco_.propagate_gradient(gc_, gT_explicit_, dq_, dw_, gT_);
  for (int i = 0; i < pieces_; ++i) gradient[i] = gT_(i) * dT_dtau_(i);
  for (int k = 0; k < spec_.extra_waypoints; ++k) {
    Eigen::Map<Eigen::Vector3d>(gradient + pieces_ + 3 * k) = dq_.col(k);
    Eigen::Map<Eigen::Vector3d>(gradient + pieces_ + 3 * (spec_.extra_waypoints + k)) =
        dq_.col(impact_piece_ + 1 + k);
  }
  for (int i = 0; i < dimension_; ++i) {
    if (!std::isfinite(gradient[i])) return false;
  }
  return true;
}

}  // namespace stoft::planners
