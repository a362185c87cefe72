#include "stoft/planners/swing_problem.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sample_kernels.h"

namespace stoft::planners {
namespace {

// Lengths (clearance, workspace, floor) are normalized by 1 cm, so that the penalty's
// smoothing width mu = 0.01 is 0.1 mm and one weight fits all length terms.
constexpr double kLengthScale = 0.01;

size_t idx(CostTerm t) { return static_cast<size_t>(t); }

// The time bound's violation is measured in tenths of t_max, so that the smoothing width
// mu = 0.03 is 0.3 % of t_max: with it in whole t_max the plans that end on the bound sat up
// to 1 % past it, and the continuation spent rounds (of up to 200 iterations) pushing them
// back under FeasibilityTolerance::duration (0.1 %).
constexpr double kTimeScale = 0.1;

// Rows of the natural basis and its derivatives at local time t.
struct Basis {
  Eigen::Matrix<double, 1, 6> p, v, a, j, s;
  explicit Basis(double t) {
    const double t2 = t * t, t3 = t2 * t, t4 = t3 * t, t5 = t4 * t;
    p << 1.0, t, t2, t3, t4, t5;
    v << 0.0, 1.0, 2.0 * t, 3.0 * t2, 4.0 * t3, 5.0 * t4;
    a << 0.0, 0.0, 2.0, 6.0 * t, 12.0 * t2, 20.0 * t3;
    j << 0.0, 0.0, 0.0, 6.0, 24.0 * t, 60.0 * t2;
    s << 0.0, 0.0, 0.0, 0.0, 24.0, 120.0 * t;
  }
};

// |x| + m with m = |y| h^2 / 8: the bound on |x(t)| near a sample that a peak of |x| between
// samples h apart can reach, y being x's second derivative there. Returns the bound and its
// partials (d/dx, d/dy, d/dh^2).
struct PeakBound {
  double value = 0.0;
  Eigen::Vector3d dx = Eigen::Vector3d::Zero();
  Eigen::Vector3d dy = Eigen::Vector3d::Zero();
  double dstep2 = 0.0;
};
PeakBound peak_bound(const Eigen::Vector3d& x, const Eigen::Vector3d& y, double step2) {
  PeakBound b;
  const double nx = x.norm(), ny = y.norm();
  b.value = nx + ny * step2 / 8.0;
  if (nx > 0.0) b.dx = x / nx;
  if (ny > 0.0) b.dy = (step2 / (8.0 * ny)) * y;
  b.dstep2 = ny / 8.0;
  return b;
}

}  // namespace

FloorDip floor_dip(double z, double vz, double az, double lo, double hi, double dlo_dh,
                   double dhi_dh) {
  // q(t) = vz t + az t^2 / 2 is smallest at an end of [lo, hi] or, when convex, at its vertex.
  const double q_lo = (vz + 0.5 * az * lo) * lo;
  const double q_hi = (vz + 0.5 * az * hi) * hi;
  FloorDip dip;
  if (q_lo <= q_hi) {
    dip.t = lo;
    dip.dz_dh = (vz + az * lo) * dlo_dh;
  } else {
    dip.t = hi;
    dip.dz_dh = (vz + az * hi) * dhi_dh;
  }
  if (az > 0.0 && -vz > az * lo && -vz < az * hi) {
    dip.t = -vz / az;
    dip.dz_dh = 0.0;  // the vertex does not move with the window
  }
  dip.z = z + (vz + 0.5 * az * dip.t) * dip.t;
  return dip;
}

namespace {

// A duration guess for one segment: part of a rest-to-rest minimum-jerk move over the distance
// (peak acceleration 5.77 d / T^2 at a_max) plus the speed change at a third of a_max. Fitted by
// eye to the optimal durations of varied kicks at the default weights; it only has to start the
// solver in the right basin.
double segment_time_guess(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                          const Eigen::Vector3d& v_from, const Eigen::Vector3d& v_to,
                          const Limits& limits) {
  const double distance = (to - from).norm();
  const double by_distance = 0.6 * std::sqrt(6.0 * distance / limits.a_max);
  const double by_speed = 3.0 * (v_to - v_from).norm() / limits.a_max;
  return std::clamp(by_distance + by_speed, 0.1, limits.t_max);
}

// The squared speed, acceleration and workspace bounds under which a sample's limit holds
// over its whole window (-1 where none does): over a piece of duration T
// |jerk| <= 6|c3| + 24|c4| T + 60|c5| T^2 and |snap| <= 24|c4| + 120|c5| T, so
// |v| <= v_max - jerk_bound h^2/8 implies that the speed's peak bound holds (likewise for the
// acceleration).
struct FreeBounds {
  double v2, a2, w2;
};
FreeBounds free_bounds(const Eigen::RowVector3d& c3, const Eigen::RowVector3d& c4,
                       const Eigen::RowVector3d& c5, double T, double sag, const Limits& lim,
                       double work_bound) {
  const double n3 = c3.norm(), n4 = c4.norm(), n5 = c5.norm();
  const double v_free = lim.v_max - sag * (6.0 * n3 + 24.0 * n4 * T + 60.0 * n5 * T * T);
  const double a_free = lim.a_max - sag * (24.0 * n4 + 120.0 * n5 * T);
  FreeBounds b;
  b.v2 = v_free > 0.0 ? v_free * v_free : -1.0;
  b.a2 = a_free > 0.0 ? a_free * a_free : -1.0;
  b.w2 = work_bound > 0.0 ? work_bound * work_bound : -1.0;
  return b;
}

// The sample kernels' input for a piece with coefficients ci (rows: powers of t), `count`
// samples `step` apart; the screens' limits are the caller's to set.
detail::PieceScreenInput piece_screen_input(const Eigen::Matrix<double, 6, 3>& ci, int count,
                                            double step, double sag, const Eigen::Vector3d& hip) {
  detail::PieceScreenInput in;
  for (int d = 0; d < 3; ++d) {
    for (int k = 0; k < 6; ++k) in.c[static_cast<size_t>(6 * d + k)] = ci(k, d);
  }
  in.count = count;
  in.step = step;
  in.half_step = 0.5 * step;
  in.sag = sag;
  in.hip = {hip.x(), hip.y(), hip.z()};
  return in;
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

SwingProblem::SwingProblem(const SwingSpec& spec, Formulation formulation)
    : spec_(spec), penalty_{spec.penalty_shape, spec.penalty_smoothing}, formulation_(formulation) {
  enabled_.fill(formulation == Formulation::penalty);
  enabled_[idx(CostTerm::energy)] = enabled_[idx(CostTerm::time)] = true;
  per_segment_ = spec_.extra_waypoints + 1;
  pieces_ = 2 * per_segment_;
  impact_piece_ = per_segment_ - 1;
  free_count_ = 2 * spec_.extra_waypoints;
  const bool kick = spec_.mode == SwingMode::kick;
  accel_offset_ = kick ? pieces_ : -1;
  free_offset_ = pieces_ + (kick ? 3 : 0);
  dimension_ = free_offset_ + kFreeWaypointSize * free_count_;

  BoundaryState head, tail;
  head << spec_.start.p, spec_.start.v, spec_.start.a;
  tail << spec_.end.p, spec_.end.v, spec_.end.a;
  // A free waypoint pins its whole state (p, v, a are decision variables); B pins its position,
  // and in kick mode its velocity and (the decision variable a_B) its acceleration.
  std::vector<Pin> pins(static_cast<size_t>(pieces_ - 1), Pin::acceleration);
  pins[static_cast<size_t>(impact_piece_)] = kick ? Pin::acceleration : Pin::position;
  minco_.setup(head, tail, pins);

  for (const Capsule& capsule : spec_.other_leg) {
    const double reach = capsule.radius + spec_.foot_radius;
    const Eigen::Vector3d axis = capsule.b - capsule.a;
    const double length2 = axis.squaredNorm();
    capsules_.push_back({capsule, reach > 0.0 ? 1.0 / (8.0 * reach) : 0.0, axis,
                         length2 > 0.0 ? 1.0 / length2 : 0.0});
  }

  q_.setZero(3, pieces_ - 1);
  w_.setZero(3, pieces_ - 1);
  alpha_.setZero(3, pieces_ - 1);
  q_.col(impact_piece_) = spec_.via;
  if (kick) w_.col(impact_piece_) = spec_.via_velocity;
  grad_.q.setZero(3, pieces_ - 1);
  grad_.w.setZero(3, pieces_ - 1);
  grad_.alpha.setZero(3, pieces_ - 1);
  grad_.T.setZero(pieces_);
  tau_.setZero(pieces_);
  T_.setZero(pieces_);
  dT_dtau_.setZero(pieces_);
  gT_explicit_.setZero(pieces_);
  gc_.setZero(6 * pieces_, 3);
  samples_.assign(static_cast<size_t>(detail::kSampleBufferRows * (spec_.samples_per_piece + 1)), 0.0);

  // Scale the cost so that its smooth part (jerk energy and time) is O(1) at the initial point:
  // the minimizer is unchanged, and solvers whose first step is the raw gradient (NLopt) start
  // with a sensible step instead of one of 1e6.
  std::array<bool, kCostTermCount> smooth{};
  smooth[idx(CostTerm::energy)] = smooth[idx(CostTerm::time)] = true;
  const std::array<bool, kCostTermCount> all = enabled_;
  enabled_ = smooth;
  const Eigen::VectorXd x0 = initial_point();
  double smooth_value = 1.0;
  evaluate(x0.data(), &smooth_value, nullptr);
  enabled_ = all;
  scale_ = 1.0 / std::max(1.0, smooth_value);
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
  // The strike starts straight (a_B = 0); free waypoints start evenly spaced on the straight
  // lines A-B and B-C, passed at the chord's mean speed.
  if (accel_offset_ >= 0) x.segment<3>(accel_offset_).setZero();
  for (int f = 0; f < free_count_; ++f) {
    const int segment = f < spec_.extra_waypoints ? 0 : 1;
    const int k = segment == 0 ? f : f - spec_.extra_waypoints;
    const double s = static_cast<double>(k + 1) / per_segment_;
    const Eigen::Vector3d& from = segment == 0 ? spec_.start.p : spec_.via;
    const Eigen::Vector3d& to = segment == 0 ? spec_.via : spec_.end.p;
    TrajectoryPoint state;
    state.p = from + s * (to - from);
    state.v = (to - from) / (segment == 0 ? t0 : t1);
    set_free_waypoint(f, state, &x);
  }
  return x;
}

void SwingProblem::set_free_waypoint(int f, const TrajectoryPoint& state, Eigen::VectorXd* x) const {
  const int at = free_offset_ + kFreeWaypointSize * f;
  x->segment<3>(at) = state.p / kWaypointLength;
  x->segment<3>(at + 3) = state.v;
  x->segment<3>(at + 6) = state.a / spec_.limits.a_max;
}

Eigen::VectorXd SwingProblem::initial_point_from(const Trajectory& previous, int impact_piece) const {
  // The free waypoints take the previous plan's states at their times, so the finer problem
  // starts where the coarser one ended (exactly, from a plan with one piece per segment: each
  // new piece is then a stretch of one old quintic).
  Eigen::VectorXd x(dimension_);  // every entry is set below
  const double t_impact = previous.piece_start(impact_piece + 1);
  const double t_end = previous.total_duration();
  if (accel_offset_ >= 0) x.segment<3>(accel_offset_) = previous.at(t_impact).a / spec_.limits.a_max;
  // In kick mode the free waypoint next to B on either side goes where the previous path turns:
  // the end of the backswing (the point farthest behind B along the kick direction) before
  // impact, the end of the follow-through (farthest ahead) after it. The plans the coarse family
  // cannot make are fast strikes, whose optimum spends most of each segment's time reaching
  // those points slowly and the rest on a short, hard strike or stop between them and B.
  // Evenly split times start the solver far along that valley. The other free waypoints split
  // the rest of their segment evenly.
  const int E = spec_.extra_waypoints;
  // Times of segment 0's last free waypoint and of segment 1's first (evenly split by default).
  double first = t_impact * E / per_segment_;
  double second = t_impact + (t_end - t_impact) / per_segment_;
  if (spec_.mode == SwingMode::kick && spec_.via_velocity.norm() > 0.0) {
    const Eigen::Vector3d u = spec_.via_velocity.normalized();
    constexpr int kScan = 64;
    double behind = std::numeric_limits<double>::infinity();
    double ahead = -std::numeric_limits<double>::infinity();
    for (int i = 1; i < kScan; ++i) {
      const double s = static_cast<double>(i) / kScan;
      const double ta = s * t_impact, tb = t_impact + s * (t_end - t_impact);
      const double a = (previous.at(ta).p - spec_.via).dot(u);
      const double b = (previous.at(tb).p - spec_.via).dot(u);
      if (a < behind) {
        behind = a;
        first = ta;
      }
      if (b > ahead) {
        ahead = b;
        second = tb;
      }
    }
    // Never a sliver of a piece.
    constexpr double kMinShare = 0.1;
    first = std::clamp(first, kMinShare * t_impact, (1.0 - kMinShare) * t_impact);
    second = std::clamp(second, t_impact + kMinShare * (t_end - t_impact),
                        t_end - kMinShare * (t_end - t_impact));
  }
  std::vector<double> times(static_cast<size_t>(pieces_ + 1));
  times[0] = 0.0;
  for (int k = 1; k <= E; ++k) times[static_cast<size_t>(k)] = first * k / E;
  times[static_cast<size_t>(E + 1)] = t_impact;
  for (int k = 1; k <= E; ++k) {
    times[static_cast<size_t>(E + 1 + k)] = second + (t_end - second) * (k - 1) / E;
  }
  times[static_cast<size_t>(pieces_)] = t_end;
  for (int i = 0; i < pieces_; ++i) {
    x(i) = tau_from_time(times[static_cast<size_t>(i + 1)] - times[static_cast<size_t>(i)]);
  }
  for (int f = 0; f < free_count_; ++f) {
    set_free_waypoint(f, previous.at(times[static_cast<size_t>(free_column(f) + 1)]), &x);
  }
  return x;
}

void SwingProblem::decode(const double* x) {
  for (int i = 0; i < pieces_; ++i) {
    tau_(i) = x[i];
    T_(i) = time_from_tau(x[i], &dT_dtau_(i));
  }
  if (accel_offset_ >= 0) {
    alpha_.col(impact_piece_) = spec_.limits.a_max * Eigen::Map<const Eigen::Vector3d>(x + accel_offset_);
  }
  for (int f = 0; f < free_count_; ++f) {
    const int col = free_column(f);
    const double* state = x + free_offset_ + kFreeWaypointSize * f;
    q_.col(col) = kWaypointLength * Eigen::Map<const Eigen::Vector3d>(state);
    w_.col(col) = Eigen::Map<const Eigen::Vector3d>(state + 3);
    alpha_.col(col) = spec_.limits.a_max * Eigen::Map<const Eigen::Vector3d>(state + 6);
  }
  minco_.generate(q_, w_, alpha_, T_);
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

bool SwingProblem::sample_penalties(const Sample& x, const PieceSampling& piece,
                                    const Screen& screen, SampleGradient* g) {
  const PenaltyWeights& w = spec_.weights;
  const Limits& lim = spec_.limits;
  double d = 0.0;
  bool active = false;
  g->dp.setZero();
  g->dv.setZero();
  g->da.setZero();
  g->dj.setZero();
  g->ds.setZero();
  g->value = 0.0;
  g->dT_margin = 0.0;
  auto add = [&](CostTerm term, double f) {
    term_values_[idx(term)] += piece.weight * f;
    g->value += f;
    active = true;
  };

  // Speed and acceleration peaks can fall between samples: the limits apply to the peak bound
  // |v| + |jerk| h^2/8 and |a| + |snap| h^2/8 (see peak_bound), so they hold between samples.
  if (screen.velocity) {
    const PeakBound b = peak_bound(x.v, x.j, piece.step2);
    if (b.value > lim.v_max) {
      const double inv = 1.0 / (lim.v_max * lim.v_max);
      add(CostTerm::velocity, w.velocity * penalty_.value(b.value * b.value * inv - 1.0, &d));
      const double slope = w.velocity * d * 2.0 * inv * b.value;
      g->dv += slope * b.dx;
      g->dj += slope * b.dy;
      g->dT_margin += slope * b.dstep2 * 2.0 * piece.step2 / piece.T;
    }
  }
  if (screen.acceleration) {
    const PeakBound b = peak_bound(x.a, x.s, piece.step2);
    if (b.value > lim.a_max) {
      const double inv = 1.0 / (lim.a_max * lim.a_max);
      add(CostTerm::acceleration,
          w.acceleration * penalty_.value(b.value * b.value * inv - 1.0, &d));
      const double slope = w.acceleration * d * 2.0 * inv * b.value;
      g->da += slope * b.dx;
      g->ds += slope * b.dy;
      g->dT_margin += slope * b.dstep2 * 2.0 * piece.step2 / piece.T;
    }
  }
  // One penalty per capsule keeps the term smooth where two capsules are equally close. The
  // screen has measured the distance to every capsule the foot sphere may touch (see
  // add_sampled_penalties for the margins).
  for (int k = 0; k < screen.capsule_count; ++k) {
    const Screen::CapsuleHit& hit = screen.capsules[k];
    const double g_c = (spec_.foot_radius + hit.margin - hit.distance) / kLengthScale;
    add(CostTerm::collision, w.collision * penalty_.value(g_c, &d));
    const double slope = w.collision * d / kLengthScale;
    g->dp -= slope * hit.gradient;
    const double inv_8_reach = capsules_[static_cast<size_t>(hit.capsule)].inv_8_reach;
    g->dv += (slope * 2.0 * piece.step2 * inv_8_reach) * x.v;
    g->dT_margin += slope * (piece.dmargin_dT + 2.0 * hit.chord / piece.T);
  }
  if (screen.workspace) {
    const Eigen::Vector3d r = x.p - spec_.hip_center;
    const double n = r.norm();
    const double bound = piece.work_bound;
    if (n > bound) {
      add(CostTerm::workspace, w.workspace * penalty_.value((n - bound) / kLengthScale, &d));
      g->dp += (w.workspace * d / (kLengthScale * n)) * r;
      g->dT_margin += w.workspace * d / kLengthScale * piece.dmargin_dT;
    }
  }
  // The floor holds the lowest point of the sample's window (see floor_dip) above it, not a
  // margin: the start and the foothold sit on the floor, so the samples next to them could
  // never clear one, and paying for it biased every plan towards short durations (slow kicks
  // most). By the envelope theorem the dip's partials
  // are those of z + vz t + az t^2 / 2 at the lowest time t, plus the window's own growth with h.
  if (screen.floor) {
    const FloorDip& dip = screen.floor_dip;
    const double g_f = (spec_.floor_height - dip.z) / kLengthScale;
    add(CostTerm::floor, w.floor * penalty_.value(g_f, &d));
    const double slope = w.floor * d / kLengthScale;
    g->dp.z() -= slope;
    g->dv.z() -= slope * dip.t;
    g->da.z() -= slope * 0.5 * dip.t * dip.t;
    g->dT_margin -= slope * dip.dz_dh * piece.step / piece.T;
  }
  return active;
}

SwingProblem::PieceSampling SwingProblem::piece_sampling(double T) const {
  const int kappa = spec_.samples_per_piece;
  const Limits& lim = spec_.limits;
  PieceSampling piece;
  piece.T = T;
  const double step = piece.T / kappa;
  piece.step = step;
  piece.step2 = step * step;
  // Between two samples h apart a path with |a| <= a_max strays at most a_max h^2 / 8 from
  // their chord. The workspace ball therefore holds everywhere when it holds at the samples
  // with that margin (the floor sees between the samples through its windows instead: see
  // sample_penalties).
  piece.margin = lim.a_max * piece.step2 / 8.0;
  piece.dmargin_dT = lim.a_max * step / (4.0 * kappa);
  piece.work_bound = spec_.workspace_radius - piece.margin - kWorkspaceAim;
  return piece;
}

unsigned SwingProblem::reachable_capsules(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                                          double v2_max, const PieceSampling& piece) const {
  unsigned near_capsules = 0;
  // (The largest sample |v|^2 sets the largest chord.)
  for (size_t k = 0; k < capsules_.size(); ++k) {
    const BoundedCapsule& bc = capsules_[k];
    const double reach = bc.capsule.radius + spec_.foot_radius + piece.margin +
                         v2_max * piece.step2 * bc.inv_8_reach;
    const Eigen::Vector3d box_lo = bc.capsule.a.cwiseMin(bc.capsule.b).array() - reach;
    const Eigen::Vector3d box_hi = bc.capsule.a.cwiseMax(bc.capsule.b).array() + reach;
    if ((lo.array() <= box_hi.array()).all() && (hi.array() >= box_lo.array()).all()) {
      near_capsules |= 1u << k;
    }
  }
  return near_capsules;
}

void SwingProblem::screen_capsules(const Eigen::Vector3d& p, double v2, unsigned near_capsules,
                                   const PieceSampling& piece, Screen* screen) const {
  for (size_t k = 0; k < capsules_.size(); ++k) {
    if ((near_capsules & (1u << k)) == 0) continue;
    const BoundedCapsule& bc = capsules_[k];
    // The capsule is not convex from outside: a chord of length |v| h between two clear
    // samples can still dip (|v| h)^2 / (8 R) into a cylinder of radius R, on top of the
    // path's own a_max h^2 / 8.
    const double chord = v2 * piece.step2 * bc.inv_8_reach;
    const double margin = piece.margin + chord;
    // capsule_distance, with the square root only for a point the margin reaches.
    const Eigen::Vector3d ap = p - bc.capsule.a;
    const double along = std::clamp(ap.dot(bc.axis) * bc.inv_length2, 0.0, 1.0);
    const Eigen::Vector3d off = ap - along * bc.axis;
    const double reach = bc.capsule.radius + spec_.foot_radius + margin;
    const double off2 = off.squaredNorm();
    if (off2 >= reach * reach) continue;
    Screen::CapsuleHit& hit = screen->capsules[screen->capsule_count];
    const double off_norm = std::sqrt(off2);
    hit.distance = off_norm - bc.capsule.radius;
    hit.gradient = off_norm > 1e-12 ? Eigen::Vector3d(off / off_norm) : Eigen::Vector3d::UnitX();
    hit.margin = margin;
    hit.chord = chord;
    hit.capsule = static_cast<int>(k);
    ++screen->capsule_count;
  }
}

void SwingProblem::add_coefficient_gradient(const SampleGradient& g, double t, double weight,
                                            Eigen::Matrix<double, 6, 3>* gci) {
  // d(sample)/d(coefficient m) for p, v, a, jerk, snap: t^m and its derivatives.
  double tp[6];
  tp[0] = 1.0;
  for (int m = 1; m < 6; ++m) tp[m] = tp[m - 1] * t;
  for (int m = 0; m < 6; ++m) {
    Eigen::Vector3d row = tp[m] * g.dp;
    if (m >= 1) row += (m * tp[m - 1]) * g.dv;
    if (m >= 2) row += (m * (m - 1) * tp[m - 2]) * g.da;
    if (m >= 3) row += (m * (m - 1) * (m - 2) * tp[m - 3]) * g.dj;
    if (m >= 4) row += (m * (m - 1) * (m - 2) * (m - 3) * tp[m - 4]) * g.ds;
    gci->row(m) += weight * row.transpose();
  }
}

void SwingProblem::flag_capsules(unsigned near_capsules, const PieceSampling& piece,
                                 const detail::SampleKernels& kernels,
                                 const detail::SampleArrays& arrays, int count) const {
  for (size_t k = 0; k < capsules_.size(); ++k) {
    if ((near_capsules & (1u << k)) == 0) continue;
    const BoundedCapsule& bc = capsules_[k];
    detail::CapsuleScreenInput cap;
    cap.a = {bc.capsule.a.x(), bc.capsule.a.y(), bc.capsule.a.z()};
    cap.axis = {bc.axis.x(), bc.axis.y(), bc.axis.z()};
    cap.inv_length2 = bc.inv_length2;
    cap.base = bc.capsule.radius + spec_.foot_radius + piece.margin;
    cap.chord_per_v2 = piece.step2 * bc.inv_8_reach;
    cap.count = count;
    kernels.flag_capsule(cap, arrays);
  }
}

double SwingProblem::sample_time_gradient(const SampleGradient& g, const Sample& x, int j,
                                          int kappa, double omega, double weight,
                                          const Eigen::RowVector3d& c5) {
  // The sample sits at s T: moving T moves it along the trajectory (each derivative by the
  // next one; crackle is 120 c5), and the step grows.
  const double s = static_cast<double>(j) / kappa;
  const Eigen::Vector3d crackle = 120.0 * c5.transpose();
  return omega * g.value / kappa +
         weight * (s * (g.dp.dot(x.v) + g.dv.dot(x.a) + g.da.dot(x.j) + g.dj.dot(x.s) +
                        g.ds.dot(crackle)) +
                   g.dT_margin);
}

void SwingProblem::add_sampled_penalties(bool want_gradient) {
  const int kappa = spec_.samples_per_piece;
  const Eigen::MatrixX3d& c = minco_.coefficients();
  const Limits& lim = spec_.limits;
  const PenaltyWeights& w = spec_.weights;
  const bool velocity = on(CostTerm::velocity) && w.velocity > 0.0;
  const bool acceleration = on(CostTerm::acceleration) && w.acceleration > 0.0;
  const bool collision = on(CostTerm::collision) && w.collision > 0.0;
  const bool workspace = on(CostTerm::workspace) && w.workspace > 0.0;
  const bool floor = on(CostTerm::floor) && w.floor > 0.0;
  const detail::SampleKernels& kernels = detail::sample_kernels(spec_.vector_unit);
  SampleGradient g;
  Screen screen;
  for (int i = 0; i < pieces_; ++i) {
    PieceSampling piece = piece_sampling(T_(i));
    const double step = piece.step;
    const double half_step = 0.5 * step;  // a sample's floor window reaches this far each way
    // Coefficients of p and of its derivatives up to snap, for Horner evaluation.
    const Eigen::Matrix<double, 6, 3> ci = c.middleRows<6>(6 * i);
    const Eigen::RowVector3d c3 = ci.row(3), c4 = ci.row(4), c5 = ci.row(5);
    // Most samples of a good plan hold every limit, and a screen that is never wrong about a
    // limit holding skips its penalty (free_bounds); a capsule is measured only for pieces
    // whose samples' box it can reach, and gets its square root only at samples within the
    // margin.
    const double sag = piece.step2 / 8.0;
    const FreeBounds free = free_bounds(c3, c4, c5, piece.T, sag, lim, piece.work_bound);
    const double v_free2 = free.v2, a_free2 = free.a2, work_bound2 = free.w2;

    Eigen::Matrix<double, 6, 3> gci = Eigen::Matrix<double, 6, 3>::Zero();
    double gTi = 0.0;
    // p, v and a at every sample of the piece, and the rate, position and capsule screens for
    // every sample at once, without branches (see sample_kernels.h); only the samples they flag
    // are looked at one by one. (The capsule screen used to run there, on every sample of a
    // piece near the other leg: three quarters of the samples looked at then had nothing to add.)
    const int count = kappa + 1;
    const detail::SampleArrays arrays = detail::sample_arrays(samples_.data(), count);
    const double* P = arrays.p;
    const double* V = arrays.v;
    const double* A = arrays.a;
    const double* V2 = arrays.v2;
    const double* A2 = arrays.a2;
    const double* W2 = arrays.w2;
    const double* flagged = arrays.flagged;
    detail::PieceScreenInput in = piece_screen_input(ci, count, step, sag, spec_.hip_center);
    in.v_limit = velocity ? v_free2 : std::numeric_limits<double>::infinity();
    in.a_limit = acceleration ? a_free2 : std::numeric_limits<double>::infinity();
    in.w_limit = workspace ? work_bound2 : std::numeric_limits<double>::infinity();
    in.z_limit = floor ? spec_.floor_height : -std::numeric_limits<double>::infinity();
    const detail::SampleBox box = kernels.sample(in, arrays);
    unsigned near_capsules = 0;  // bit k: capsule k may be within reach of a sample
    // Capsules the piece's samples cannot reach (their bounding box, grown by the largest
    // margin, misses the capsule's) are left out of the capsule screen.
    if (collision) {
      const Eigen::Vector3d lo(box.lo[0], box.lo[1], box.lo[2]), hi(box.hi[0], box.hi[1], box.hi[2]);
      near_capsules = reachable_capsules(lo, hi, box.v2_max, piece);
    }
    // The capsules the piece can reach: the per-sample test (squared distance to the core
    // segment against the reach with the margins), for every sample at once.
    flag_capsules(near_capsules, piece, kernels, arrays, count);
    for (int j = 0; j <= kappa; ++j) {
      if (flagged[j] == 0.0) continue;
      const double t = j * step;
      Sample x;
      x.p = Eigen::Vector3d(P[j], P[count + j], P[2 * count + j]);
      x.v = Eigen::Vector3d(V[j], V[count + j], V[2 * count + j]);
      x.a = Eigen::Vector3d(A[j], A[count + j], A[2 * count + j]);
      const double v2 = V2[j];
      screen.velocity = velocity && v2 > v_free2;
      screen.acceleration = acceleration && A2[j] > a_free2;
      screen.floor = false;
      if (floor) {
        // The sample's window: its share of the piece, half a step to either side inside it.
        screen.floor_dip = floor_dip(x.p.z(), x.v.z(), x.a.z(), j == 0 ? 0.0 : -half_step,
                                     j == kappa ? 0.0 : half_step, j == 0 ? 0.0 : -0.5,
                                     j == kappa ? 0.0 : 0.5);
        screen.floor = screen.floor_dip.z < spec_.floor_height;
      }
      screen.workspace = workspace && W2[j] > work_bound2;
      screen.capsule_count = 0;
      if (near_capsules != 0) screen_capsules(x.p, v2, near_capsules, piece, &screen);
      if (!screen.any()) continue;
      x.j = (6.0 * c3 + t * (24.0 * c4 + t * (60.0 * c5))).transpose();
      x.s = (24.0 * c4 + t * (120.0 * c5)).transpose();
      // Trapezoid weights (1/2, 1, ..., 1, 1/2).
      const double omega = (j == 0 || j == kappa) ? 0.5 : 1.0;
      piece.weight = step * omega;
      if (!sample_penalties(x, piece, screen, &g) || !want_gradient) continue;
      add_coefficient_gradient(g, t, piece.weight, &gci);
      gTi += sample_time_gradient(g, x, j, kappa, omega, piece.weight, c5);
    }
    if (want_gradient) {
      gc_.middleRows<6>(6 * i) += gci;
      gT_explicit_(i) += gTi;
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
          spec_.weights.time_bound *
          penalty_.value((duration / spec_.limits.t_max - 1.0) / kTimeScale, &d);
      if (want_gradient) {
        gT_explicit_.segment(segment * per_segment_, per_segment_).array() +=
            spec_.weights.time_bound * d / (spec_.limits.t_max * kTimeScale);
      }
    }
  }
  add_sampled_penalties(want_gradient);

  double total = 0.0;
  for (double v : term_values_) total += v;
  if (!std::isfinite(total)) return false;
  *value = scale_ * total;
  if (!want_gradient) return true;

  gc_ *= scale_;
  gT_explicit_ *= scale_;
  return chain_to_x(gradient);
}

bool SwingProblem::chain_to_x(double* gradient) {
  minco_.propagate_gradient(gc_, gT_explicit_, grad_);
  for (int i = 0; i < pieces_; ++i) gradient[i] = grad_.T(i) * dT_dtau_(i);
  if (accel_offset_ >= 0) {
    Eigen::Map<Eigen::Vector3d>(gradient + accel_offset_) =
        spec_.limits.a_max * grad_.alpha.col(impact_piece_);
  }
  for (int f = 0; f < free_count_; ++f) {
    const int col = free_column(f);
    double* g = gradient + free_offset_ + kFreeWaypointSize * f;
    Eigen::Map<Eigen::Vector3d>(g + 0) = kWaypointLength * grad_.q.col(col);
    Eigen::Map<Eigen::Vector3d>(g + 3) = grad_.w.col(col);
    Eigen::Map<Eigen::Vector3d>(g + 6) = spec_.limits.a_max * grad_.alpha.col(col);
  }
  for (int i = 0; i < dimension_; ++i) {
    if (!std::isfinite(gradient[i])) return false;
  }
  return true;
}

SwingProblem::SampleFreedom SwingProblem::sample_freedom(int piece, int j) const {
  // Constraints on what a sample cannot change are constant rows (the spec's validation
  // already checked them), and a piece's first sample repeats the previous piece's last.
  SampleFreedom f;
  const int kappa = spec_.samples_per_piece;
  if (j == 0 && piece > 0) return f;                       // duplicate of the junction sample
  if (j == 0 || (piece == pieces_ - 1 && j == kappa)) return f;  // A or C: fully pinned
  const bool at_b = piece == impact_piece_ && j == kappa;
  f.position = !at_b;
  f.velocity = !(at_b && spec_.mode == SwingMode::kick);
  f.acceleration = true;
  return f;
}

int SwingProblem::constraint_count() const {
  if (formulation_ != Formulation::constrained) return 0;
  const int position_rows = 1 + static_cast<int>(spec_.other_leg.size());  // capsules, workspace
  int count = 2;
  for (int i = 0; i < pieces_; ++i) {
    for (int j = 0; j <= spec_.samples_per_piece; ++j) {
      const SampleFreedom f = sample_freedom(i, j);
      count += (f.velocity ? 1 : 0) + (f.acceleration ? 1 : 0) + (f.position ? position_rows : 0) +
               (f.any() ? 1 : 0);  // the floor
    }
  }
  return count;
}

bool SwingProblem::emit_row(ConstraintRows* rows, double value, int piece,
                            const Eigen::Matrix<double, 6, 3>* dC, const Eigen::VectorXd* dT) {
  rows->c[rows->row] = value;
  if (rows->jacobian) {
    gc_.setZero();
    gT_explicit_.setZero();
    if (dC) gc_.middleRows<6>(6 * piece) = *dC;
    if (dT) gT_explicit_ = *dT;
    if (!chain_to_x(rows->jacobian + static_cast<size_t>(rows->row) * dimension_)) return false;
  }
  ++rows->row;
  return true;
}

bool SwingProblem::emit_sample_constraints(ConstraintRows* rows, int i, int j,
                                           const Eigen::Matrix<double, 6, 3>& ci,
                                           Eigen::VectorXd* dT) {
  const int kappa = spec_.samples_per_piece;
  const double inv_v2 = 1.0 / (spec_.limits.v_max * spec_.limits.v_max);
  const double inv_a2 = 1.0 / (spec_.limits.a_max * spec_.limits.a_max);
  // The clearance and workspace limits carry the penalty form's between-sample margins (see
  // add_sampled_penalties), so that a constrained optimum holds them everywhere, not only
  // at the samples: a_max h^2 / 8 for the path's sag, plus the chord's dip into a capsule.
  // Without them, 13 of the 200 dataset references cut the standing leg or the workspace
  // sphere between samples by up to 16 mm.
  const double step = T_(i) / kappa;
  const double step2 = step * step;
  const double margin = spec_.limits.a_max * step2 / 8.0;
  const double dmargin_dT = spec_.limits.a_max * step / (4.0 * kappa);
  const SampleFreedom freedom = sample_freedom(i, j);
  if (!freedom.any()) return true;
  const double s = static_cast<double>(j) / kappa;
  const Basis basis(s * T_(i));
  const Eigen::Vector3d p = (basis.p * ci).transpose();
  const Eigen::Vector3d v = (basis.v * ci).transpose();
  const Eigen::Vector3d a = (basis.a * ci).transpose();
  const Eigen::Vector3d jerk = (basis.j * ci).transpose();
  // A constraint g(p, v, a; T_i) at t = s T_i: dg/dC through the basis, dg/dT_i along the
  // path plus `explicit_dT` (the margins' own dependence on T_i).
  auto sample = [&](double value, const Eigen::Vector3d& gp, const Eigen::Vector3d& gv,
                    const Eigen::Vector3d& ga, double explicit_dT = 0.0) {
    Eigen::Matrix<double, 6, 3> dC = basis.p.transpose() * gp.transpose() +
                                     basis.v.transpose() * gv.transpose() +
                                     basis.a.transpose() * ga.transpose();
    dT->setZero();
    (*dT)(i) = s * (gp.dot(v) + gv.dot(a) + ga.dot(jerk)) + explicit_dT;
    return emit_row(rows, value, i, &dC, dT);
  };
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  if (freedom.velocity && !sample(v.squaredNorm() * inv_v2 - 1.0, zero, 2.0 * inv_v2 * v, zero)) {
    return false;
  }
  if (freedom.acceleration &&
      !sample(a.squaredNorm() * inv_a2 - 1.0, zero, zero, 2.0 * inv_a2 * a)) {
    return false;
  }
  {
    // The floor under the sample's window (floor_dip): half a step either side, reaching
    // into the next piece at a junction (p, v and a are continuous there; the duplicate
    // sample that starts the next piece is left out). Wherever the lowest point lies at an
    // end of the window, that end's piece's step moves it.
    const bool junction = j == kappa && i + 1 < pieces_;
    const double next_step = junction ? T_(i + 1) / kappa : 0.0;
    const double lo = j == 0 ? 0.0 : -0.5 * step;
    const double hi = j < kappa ? 0.5 * step : 0.5 * next_step;
    const FloorDip dip = floor_dip(p.z(), v.z(), a.z(), lo, hi, j == 0 ? 0.0 : -0.5,
                                   j < kappa || junction ? 0.5 : 0.0);
    const double floor_value = (spec_.floor_height - dip.z) / kLengthScale;
    const Eigen::Vector3d unit_z = Eigen::Vector3d::UnitZ() / kLengthScale;
    const Eigen::Matrix<double, 6, 3> dC =
        -(basis.p.transpose() + dip.t * basis.v.transpose() +
          (0.5 * dip.t * dip.t) * basis.a.transpose()) *
        unit_z.transpose();
    dT->setZero();
    (*dT)(i) = -s * (v.z() + dip.t * a.z() + 0.5 * dip.t * dip.t * jerk.z()) / kLengthScale;
    const int moved = junction && dip.t > 0.0 ? i + 1 : i;  // whose step moves the end
    (*dT)(moved) -= dip.dz_dh / (kappa * kLengthScale);
    if (!emit_row(rows, std::isfinite(floor_value) ? floor_value : -1.0, i, &dC, dT)) {
      return false;
    }
  }
  if (!freedom.position) return true;
  const double v2 = v.squaredNorm();
  for (const BoundedCapsule& bc : capsules_) {
    Eigen::Vector3d grad;
    const double dist = capsule_distance(bc.capsule, p, &grad);
    const double chord = v2 * step2 * bc.inv_8_reach;
    if (!sample((spec_.foot_radius + margin + chord - dist) / kLengthScale, -grad / kLengthScale,
                (2.0 * step2 * bc.inv_8_reach / kLengthScale) * v, zero,
                (dmargin_dT + 2.0 * chord / T_(i)) / kLengthScale)) {
      return false;
    }
  }
  const Eigen::Vector3d r = p - spec_.hip_center;
  const double rn = std::max(r.norm(), 1e-12);
  if (!sample((rn + margin - spec_.workspace_radius) / kLengthScale, r / (rn * kLengthScale),
              zero, zero, dmargin_dT / kLengthScale)) {
    return false;
  }
  return true;
}

bool SwingProblem::evaluate_constraints(const double* x, double* c, double* jacobian) {
  if (formulation_ != Formulation::constrained) return true;
  for (int i = 0; i < dimension_; ++i) {
    if (!std::isfinite(x[i])) return false;
  }
  decode(x);
  // One constraint a row, with its partials: dc/dC on one piece (6 x 3, may be empty) and the
  // explicit dc/dT (size M); its row of the Jacobian comes from the same adjoint as the cost.
  ConstraintRows rows{c, jacobian, 0};
  Eigen::VectorXd dT(pieces_);
  for (int segment = 0; segment < 2; ++segment) {
    dT.setZero();
    dT.segment(segment * per_segment_, per_segment_).setConstant(1.0 / spec_.limits.t_max);
    const double duration = T_.segment(segment * per_segment_, per_segment_).sum();
    if (!emit_row(&rows, duration / spec_.limits.t_max - 1.0, 0, nullptr, &dT)) return false;
  }
  const int kappa = spec_.samples_per_piece;
  const Eigen::MatrixX3d& coefficients = minco_.coefficients();
  for (int i = 0; i < pieces_; ++i) {
    const Eigen::Matrix<double, 6, 3> ci = coefficients.middleRows<6>(6 * i);
    for (int j = 0; j <= kappa; ++j) {
      if (!emit_sample_constraints(&rows, i, j, ci, &dT)) return false;
    }
  }
  return rows.row == constraint_count();
}

}  // namespace stoft::planners
