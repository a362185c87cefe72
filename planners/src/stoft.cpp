#include "stoft/planners/stoft.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "stoft/planners/penalty.h"
#include "sample_kernels.h"
#include "stoft/planners/swing_problem.h"
#include "stoft/solvers/registry.h"
#include "stoft/model/fail.h"

namespace stoft::planners {
namespace {

// Dense check resolution: the penalties see kappa samples per piece; the check looks between
// them, so a limit that only holds at the samples is caught. What can happen between two check
// samples is bounded, not guessed (check_trajectory), so the figures are upper bounds on the
// maxima and lower bounds on the minima of the whole trajectory; the finer the samples, the
// closer those bounds sit to the true extremes.
constexpr int kCheckSamplesPerPiece = 100;

std::string vec_str(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

double min_capsule_distance(const std::vector<Capsule>& capsules, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const Capsule& c : capsules) best = std::min(best, capsule_distance(c, p, nullptr));
  return best;
}

// Shared checks for a point the foot must occupy (start, kick point, apex, foothold).
bool check_point(const SwingSpec& s, const std::string& field, const Eigen::Vector3d& p,
                 std::string* why) {
  const double hip = (p - s.hip_center).norm();
  if (hip > s.workspace_radius + 1e-9) {
    std::ostringstream m;
    m << field << ": " << vec_str(p) << " is outside the leg workspace (" << hip
      << " m from the hip, workspace_radius " << s.workspace_radius << ")";
    return fail(why, m.str());
  }
  const double clearance = min_capsule_distance(s.other_leg, p) - s.foot_radius;
  if (clearance < 0.0) {
    std::ostringstream m;
    m << field << ": " << vec_str(p) << " is inside the other leg (clearance " << clearance
      << " m with foot_radius " << s.foot_radius << ")";
    return fail(why, m.str());
  }
  if (p.z() < s.floor_height - 1e-9) {
    std::ostringstream m;
    m << field << ": " << vec_str(p) << " is below the floor (floor_height " << s.floor_height
      << ")";
    return fail(why, m.str());
  }
  return true;
}

}  // namespace

std::string_view to_string(SwingMode mode) {
  return mode == SwingMode::kick ? "kick" : "walk";
}

std::string_view to_string(PenaltyShape shape) {
  return shape == PenaltyShape::smoothed_l1 ? "smoothed_l1" : "cubic";
}

std::string_view to_string(Formulation formulation) {
  return formulation == Formulation::penalty ? "penalty" : "constrained";
}

std::string_view to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::converged: return "converged";
    case PlanStatus::feasible: return "feasible";
    case PlanStatus::infeasible: return "infeasible";
    case PlanStatus::failed: return "failed";
    case PlanStatus::invalid_input: return "invalid_input";
  }
  return "unknown";
}

namespace {

// A vector field of the spec, named as the error messages name it.
struct NamedVector {
  const char* name;
  const Eigen::Vector3d* value;
};
constexpr int kNamedVectors = 7;

std::array<NamedVector, kNamedVectors> named_vectors(const SwingSpec& s) {
  return {{
      {"start.p", &s.start.p},     {"start.v", &s.start.v},   {"start.a", &s.start.a},
      {"foothold.p", &s.end.p},    {"foothold.v", &s.end.v},  {"foothold.a", &s.end.a},
      {"hip_center", &s.hip_center},
  }};
}

// Every vector finite, the via point and (for a kick) the kick velocity too.
bool check_finite_vectors(const SwingSpec& s, const std::array<NamedVector, kNamedVectors>& vectors,
                          const std::string& via_name, std::string* why) {
  for (const auto& v : vectors) {
    if (!finite(*v.value)) return fail(why, std::string(v.name) + ": must be finite");
  }
  if (!finite(s.via)) return fail(why, via_name + ": must be finite");
  if (s.mode == SwingMode::kick && !finite(s.via_velocity)) {
    return fail(why, "kick_vel: must be finite");
  }
  return true;
}

// The limits, weights and shape scalars within their ranges. The upper bounds keep every
// product the planner forms finite (stoft.h, SwingSpec).
bool check_scalars(const SwingSpec& spec, std::string* why) {
  struct NamedScalar {
    const char* name;
    double value;
    bool strictly_positive;
    double lowest;  // when positive: the smallest value accepted
    double highest;
  };
  const NamedScalar scalars[] = {
      {"limits.v_max", spec.limits.v_max, true, kMinSpeedLimit, kMaxSpeedLimit},
      {"limits.a_max", spec.limits.a_max, true, kMinAccelerationLimit, kMaxAccelerationLimit},
      {"limits.t_max", spec.limits.t_max, true, kMinDurationLimit, kMaxDurationLimit},
      {"rho", spec.rho, false, 0.0, kMaxWeight},
      {"weights.time_bound", spec.weights.time_bound, false, 0.0, kMaxWeight},
      {"weights.velocity", spec.weights.velocity, false, 0.0, kMaxWeight},
      {"weights.acceleration", spec.weights.acceleration, false, 0.0, kMaxWeight},
      {"weights.collision", spec.weights.collision, false, 0.0, kMaxWeight},
      {"weights.workspace", spec.weights.workspace, false, 0.0, kMaxWeight},
      {"weights.floor", spec.weights.floor, false, 0.0, kMaxWeight},
      {"foot_radius", spec.foot_radius, false, 0.0, kMaxLength},
      {"penalty_smoothing", spec.penalty_smoothing, true, 0.0, 1.0},
      {"penalty_growth", spec.penalty_growth, true, 0.0, 1e3},
      {"workspace_radius", spec.workspace_radius, true, 0.0, kMaxLength},
  };
  for (const auto& s : scalars) {
    if (!std::isfinite(s.value)) return fail(why, std::string(s.name) + ": must be finite");
    if (s.strictly_positive ? s.value <= 0.0 : s.value < 0.0) {
      std::ostringstream m;
      m << s.name << ": must be " << (s.strictly_positive ? "> 0" : ">= 0") << " (got "
        << s.value << ")";
      return fail(why, m.str());
    }
    if (s.value < s.lowest || s.value > s.highest) {
      std::ostringstream m;
      m << s.name << ": must be in " << (s.strictly_positive && s.lowest == 0.0 ? "(" : "[")
        << s.lowest << ", " << s.highest << "] (got " << s.value << ")";
      return fail(why, m.str());
    }
  }
  return true;
}

// Positions within +-1e5 and the floor finite (or -inf, no floor) within +-kMaxLength.
bool check_magnitudes(const SwingSpec& s, const std::array<NamedVector, kNamedVectors>& vectors,
                      const std::string& via_name, std::string* why) {
  for (const auto& v : vectors) {
    if (v.value->lpNorm<Eigen::Infinity>() > kMaxLength * 1e3) {
      return fail(why, std::string(v.name) + ": entries must be within +-1e5");
    }
  }
  if (s.via.lpNorm<Eigen::Infinity>() > kMaxLength * 1e3) {
    return fail(why, via_name + ": entries must be within +-1e5");
  }
  if (std::isnan(s.floor_height) || s.floor_height == std::numeric_limits<double>::infinity()) {
    return fail(why, "floor_height: must be finite or -inf (no floor)");
  }
  if (std::isfinite(s.floor_height) && std::abs(s.floor_height) > kMaxLength) {
    return fail(why, "floor_height: must be within +-" + std::to_string(int(kMaxLength)) +
                         " m or -inf (no floor)");
  }
  return true;
}

// The sample, round and waypoint counts within their ranges.
bool check_counts(const SwingSpec& s, std::string* why) {
  if (s.samples_per_piece < 2 || s.samples_per_piece > 1000) {
    return fail(why, "samples_per_piece: must be in [2, 1000] (got " +
                         std::to_string(s.samples_per_piece) + ")");
  }
  if (s.penalty_rounds < 1 || s.penalty_rounds > 20) {
    return fail(why, "penalty_rounds: must be in [1, 20] (got " +
                         std::to_string(s.penalty_rounds) + ")");
  }
  if (s.penalty_growth < 1.0) return fail(why, "penalty_growth: must be >= 1");
  const std::string waypoint_range = "[0, " + std::to_string(kMaxExtraWaypoints) + "]";
  if (s.max_extra_waypoints < 0 || s.max_extra_waypoints > kMaxExtraWaypoints) {
    return fail(why, "max_extra_waypoints: must be in " + waypoint_range + " (got " +
                         std::to_string(s.max_extra_waypoints) + ")");
  }
  if (s.extra_waypoints < 0 || s.extra_waypoints > kMaxExtraWaypoints) {
    return fail(why, "extra_waypoints: must be in " + waypoint_range + " (got " +
                         std::to_string(s.extra_waypoints) + ")");
  }
  return true;
}

// At most kMaxOtherLegCapsules capsules, each finite, non-negative radius, within bounds.
bool check_other_leg(const SwingSpec& s, std::string* why) {
  if (s.other_leg.size() > static_cast<size_t>(kMaxOtherLegCapsules)) {
    return fail(why, "other_leg: at most " + std::to_string(kMaxOtherLegCapsules) +
                         " capsules (got " + std::to_string(s.other_leg.size()) + ")");
  }
  for (size_t k = 0; k < s.other_leg.size(); ++k) {
    const Capsule& c = s.other_leg[k];
    const std::string name = "other_leg[" + std::to_string(k) + "]";
    if (!finite(c.a) || !finite(c.b) || !std::isfinite(c.radius)) {
      return fail(why, name + ": must be finite");
    }
    if (c.radius < 0.0) return fail(why, name + ".radius: must be >= 0");
    if (c.a.lpNorm<Eigen::Infinity>() > kMaxLength * 1e3 ||
        c.b.lpNorm<Eigen::Infinity>() > kMaxLength * 1e3 || c.radius > kMaxLength) {
      return fail(why, name + ": entries must be within +-1e5 and radius <= 100");
    }
  }
  return true;
}

// The boundary velocities and accelerations (and a kick's velocity) within the limits.
bool check_boundary_rates(const SwingSpec& s, std::string* why) {
  auto speed_check = [&](const char* name, const Eigen::Vector3d& v) {
    if (v.norm() > s.limits.v_max) {
      std::ostringstream m;
      m << name << ": speed " << v.norm() << " m/s exceeds limits.v_max " << s.limits.v_max;
      return fail(why, m.str());
    }
    return true;
  };
  auto accel_check = [&](const char* name, const Eigen::Vector3d& a) {
    if (a.norm() > s.limits.a_max) {
      std::ostringstream m;
      m << name << ": acceleration " << a.norm() << " m/s^2 exceeds limits.a_max "
        << s.limits.a_max;
      return fail(why, m.str());
    }
    return true;
  };
  if (!speed_check("start.v", s.start.v) || !speed_check("foothold.v", s.end.v)) return false;
  if (!accel_check("start.a", s.start.a) || !accel_check("foothold.a", s.end.a)) return false;
  if (s.mode == SwingMode::kick) {
    if (s.via_velocity.norm() == 0.0) return fail(why, "kick_vel: must be nonzero for a kick");
    if (!speed_check("kick_vel", s.via_velocity)) return false;
  }
  return true;
}

}  // namespace

bool SwingSpec::validate(std::string* why) const {
  const std::string via_name = mode == SwingMode::kick ? "kick_pos" : "apex";
  const std::array<NamedVector, kNamedVectors> vectors = named_vectors(*this);
  if (!check_finite_vectors(*this, vectors, via_name, why) || !check_scalars(*this, why) ||
      !check_magnitudes(*this, vectors, via_name, why) || !check_counts(*this, why) ||
      !check_other_leg(*this, why) || !check_boundary_rates(*this, why)) {
    return false;
  }
  if (!refinement.validate(why)) return false;
  if (!vector_unit_available(vector_unit)) {
    return fail(why, "vector_unit: this CPU has no " + std::string(to_string(vector_unit)) +
                         " (valid here: automatic, baseline)");
  }
  return check_point(*this, "start.p", start.p, why) && check_point(*this, via_name, via, why) &&
         check_point(*this, "foothold.p", end.p, why);
}

std::vector<Capsule> other_leg_capsules(const model::LegGeometry& g, const model::LegJoints& q) {
  // The other (left) hip sits hip_width to the left of the kicking (right) hip.
  const model::LegPoints p = model::leg_points(g, q, Eigen::Vector3d(0.0, g.hip_width, 0.0));
  return {
      Capsule{p.hip, p.knee, g.thigh_radius},
      Capsule{p.knee, p.ankle, g.shank_radius},
      Capsule{p.heel, p.toe, g.foot_radius},
  };
}

SwingSpec default_kick_spec() {
  const model::LegGeometry g;
  SwingSpec s;
  s.mode = SwingMode::kick;
  // The planned point is the centre of the foot sphere (radius eps_r) resting on the ground.
  s.floor_height = -g.nominal_hip_height + s.foot_radius;
  s.start.p = Eigen::Vector3d(0.0, 0.0, s.floor_height);
  // The paper's toe kick: a size-5 ball (r = 0.1125 m) with its centre 0.3 m ahead of the hip.
  // The foot sphere touches it from behind, level with the ball's centre.
  const double ball_radius = 0.1125;
  s.via = Eigen::Vector3d(0.30 - ball_radius - s.foot_radius, 0.0,
                          -g.nominal_hip_height + ball_radius);
  s.via_velocity = Eigen::Vector3d(3.5, 0.0, 0.0);
  s.end.p = Eigen::Vector3d(0.15, 0.0, s.floor_height);
  s.other_leg = other_leg_capsules(g, model::standing_joints(g, g.nominal_hip_height));
  s.workspace_radius = model::foot_reach(g) - s.foot_radius;
  return s;
}

SwingSpec default_walk_spec(const Eigen::Vector3d& step, double apex) {
  SwingSpec s = default_kick_spec();
  s.mode = SwingMode::walk;
  s.via_velocity.setZero();
  s.end.p = s.start.p + step;
  s.via = 0.5 * (s.start.p + s.end.p) + Eigen::Vector3d(0.0, 0.0, apex);
  return s;
}

namespace {

// The largest |q(t)| on [0, T] of q(t) = q0 + q1 t + q2 t^2 (exact: the ends and the vertex).
double quadratic_sup(double q0, double q1, double q2, double T) {
  double sup = std::max(std::abs(q0), std::abs(q0 + T * (q1 + T * q2)));
  if (q2 != 0.0) {
    const double vertex = -q1 / (2.0 * q2);
    if (vertex > 0.0 && vertex < T) sup = std::max(sup, std::abs(q0 + vertex * (q1 + vertex * q2)));
  }
  return sup;
}

// The distance between the segments p0-p1 and a-(a + axis): exact, by minimizing over the
// first segment's parameter with the second's clamped, then the clamped boundary cases.
double segment_distance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                        const Eigen::Vector3d& a, const Eigen::Vector3d& axis) {
  const Eigen::Vector3d d = p1 - p0, r = p0 - a;
  const double dd = d.squaredNorm(), ee = axis.squaredNorm(), f = axis.dot(r);
  double s = 0.0, u = 0.0;
  if (dd <= 0.0) {
    u = ee > 0.0 ? std::clamp(f / ee, 0.0, 1.0) : 0.0;
  } else {
    const double c = d.dot(r);
    if (ee <= 0.0) {
      s = std::clamp(-c / dd, 0.0, 1.0);
    } else {
      const double b = d.dot(axis), denom = dd * ee - b * b;
      s = denom > 0.0 ? std::clamp((b * f - c * ee) / denom, 0.0, 1.0) : 0.0;
      u = (b * s + f) / ee;
      if (u < 0.0) {
        u = 0.0;
        s = std::clamp(-c / dd, 0.0, 1.0);
      } else if (u > 1.0) {
        u = 1.0;
        s = std::clamp((b - c) / dd, 0.0, 1.0);
      }
    }
  }
  return (r + s * d - u * axis).norm();
}

// Every duration finite and positive and every coefficient finite (and at least one piece).
bool finite_trajectory(const Trajectory& trajectory) {
  bool finite = trajectory.piece_count() > 0;
  for (int i = 0; i < trajectory.piece_count(); ++i) {
    const double T = trajectory.durations()[static_cast<size_t>(i)];
    finite = finite && std::isfinite(T) && T > 0.0 &&
             trajectory.pieces()[static_cast<size_t>(i)].allFinite();
  }
  return finite;
}

// The smallest distance from the capsule's core segment to the piece's path sampled in
// `arrays` (count samples, the chords between them at most `chord` long; the path's bend off
// the chords is the caller's to subtract). A chord can pass closer than the nearest sample only
// if an end is within chord / 2 of it. Along a chord the distance to the core is convex, so the
// tangents at its ends bound it from below; only a chord whose tangent bound falls under the
// nearest sample gets the exact chord-to-core distance. `along` holds each sample's clamped
// parameter on the core, so o_j = p_j - a - along_j ab is the offset from its nearest core point.
double path_core_distance(const Capsule& capsule, const detail::SampleArrays& arrays,
                          const detail::SampleKernels& kernels, int count, double chord) {
  const double* P = arrays.p;
  detail::CapsuleScreenInput core;
  const Eigen::Vector3d ab = capsule.b - capsule.a;
  const double len2 = ab.squaredNorm();
  core.a = {capsule.a.x(), capsule.a.y(), capsule.a.z()};
  core.axis = {ab.x(), ab.y(), ab.z()};
  core.inv_length2 = len2 > 0.0 ? 1.0 / len2 : 0.0;
  core.count = count;
  double nearest = std::sqrt(kernels.nearest_capsule2(core, arrays));
  const double within2 = (nearest + 0.5 * chord) * (nearest + 0.5 * chord);
  const double* along = arrays.along;
  auto offset = [&](int j) {
    return Eigen::Vector3d(P[j] - capsule.a.x() - along[j] * ab.x(),
                           P[count + j] - capsule.a.y() - along[j] * ab.y(),
                           P[2 * count + j] - capsule.a.z() - along[j] * ab.z());
  };
  Eigen::Vector3d o0 = offset(0);
  double off0 = o0.squaredNorm();
  for (int j = 0; j + 1 < count; ++j) {
    const Eigen::Vector3d o1 = offset(j + 1);
    const double off1 = o1.squaredNorm();
    if (off0 <= within2 || off1 <= within2) {
      const Eigen::Vector3d p0(P[j], P[count + j], P[2 * count + j]);
      const Eigen::Vector3d p1(P[j + 1], P[count + j + 1], P[2 * count + j + 1]);
      const double d0 = std::sqrt(off0), d1 = std::sqrt(off1);
      double bound = 0.0;  // on the core: no tangent, measure
      if (d0 > 0.0 && d1 > 0.0) {
        const Eigen::Vector3d step = p1 - p0;
        const double slope0 = o0.dot(step) / d0, slope1 = o1.dot(step) / d1;
        if (slope0 >= 0.0) {
          bound = d0;  // rising from the start: no lower than it
        } else if (slope1 <= 0.0) {
          bound = d1;  // falling to the end
        } else {
          const double s = std::clamp((d1 - slope1 - d0) / (slope0 - slope1), 0.0, 1.0);
          bound = d0 + s * slope0;
        }
      }
      if (bound < nearest) nearest = std::min(nearest, segment_distance(p0, p1, capsule.a, ab));
    }
    o0 = o1;
    off0 = off1;
  }
  return nearest;
}

// The exact suprema over a piece of duration T of the jerk's and the snap's norms (per
// coordinate the jerk is a quadratic and the snap linear in t).
struct JerkSnap {
  double jerk, snap;
};
JerkSnap jerk_snap_sup(const Trajectory::Coefficients& c, double T) {
  double J2 = 0.0, S2 = 0.0;
  for (int d = 0; d < 3; ++d) {
    const double J = quadratic_sup(6.0 * c(d, 3), 24.0 * c(d, 4), 60.0 * c(d, 5), T);
    const double S = std::max(std::abs(24.0 * c(d, 4)), std::abs(24.0 * c(d, 4) + 120.0 * c(d, 5) * T));
    J2 += J * J;
    S2 += S * S;
  }
  return {std::sqrt(J2), std::sqrt(S2)};
}

// The largest backswing so far and over the piece's samples: how far behind the start the
// foot goes along `direction`.
double piece_backswing(const detail::SampleArrays& arrays, int count, const Eigen::Vector3d& start,
                       const Eigen::Vector3d& direction, double backswing) {
  const double* P = arrays.p;
  for (int j = 0; j < count; ++j) {
    const double along = (P[j] - start.x()) * direction.x() +
                         (P[count + j] - start.y()) * direction.y() +
                         (P[2 * count + j] - start.z()) * direction.z();
    backswing = std::max(backswing, -along);
  }
  return backswing;
}

// The largest squared speed, acceleration and hip distance among a piece's samples.
struct SampleMaxima {
  double v2 = 0.0, a2 = 0.0, w2 = 0.0;
};
SampleMaxima sample_maxima(const detail::SampleArrays& arrays, int count) {
  SampleMaxima m;
  for (int j = 0; j < count; ++j) {
    m.v2 = arrays.v2[j] > m.v2 ? arrays.v2[j] : m.v2;
    m.a2 = arrays.a2[j] > m.a2 ? arrays.a2[j] : m.a2;
    m.w2 = arrays.w2[j] > m.w2 ? arrays.w2[j] : m.w2;
  }
  return m;
}

// The unit direction the backswing is measured against: a kick's velocity, or a step's
// horizontal start-to-foothold direction (zero when there is none).
Eigen::Vector3d swing_direction(const SwingSpec& spec) {
  Eigen::Vector3d direction = spec.mode == SwingMode::kick ? spec.via_velocity
                                                           : Eigen::Vector3d(spec.end.p - spec.start.p);
  if (spec.mode == SwingMode::walk) direction.z() = 0.0;
  if (direction.norm() > 0.0) direction.normalize();
  return direction;
}

// The longer of the two segments' durations (the time bound is per segment, not per MINCO
// piece; the first half of the pieces make the first segment).
double longest_segment(const Trajectory& trajectory) {
  const int per_segment = trajectory.piece_count() / 2;
  double seg0 = 0.0, seg1 = 0.0;
  for (int i = 0; i < trajectory.piece_count(); ++i) {
    (i < per_segment ? seg0 : seg1) += trajectory.durations()[static_cast<size_t>(i)];
  }
  return std::max(seg0, seg1);
}

}  // namespace

PlanCheck check_trajectory(const SwingSpec& spec, const Trajectory& trajectory, int impact_piece) {
  PlanCheck check;
  const Eigen::Vector3d direction = swing_direction(spec);

  // A trajectory with a non-finite number in it has no meaningful extremes: every figure is NaN,
  // which violations() counts as a broken limit.
  if (!finite_trajectory(trajectory)) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    check.max_speed = check.max_accel = check.min_clearance = check.max_hip_distance = nan;
    check.min_floor_margin = check.max_duration = check.backswing = nan;
    return check;
  }

  // Per piece: p, v, a, |v|^2, |a|^2, |p - hip|^2 and the samples' box by the sampled
  // penalties' vector kernels (sample_kernels.h: the same arithmetic on any CPU), then running
  // extremes, kept squared where that saves a square root per sample.
  //
  // The figures bound the whole trajectory, not only the samples h = T / kCheckSamplesPerPiece
  // apart. A function f with f'' >= -M on an interval of length h exceeds the larger of its end
  // values by at most M h^2 / 8 (and dips below the smaller by at most M h^2 / 8 when f'' <= M).
  // The jerk (a quadratic per coordinate) and the snap (linear) have exact suprema J, S on the
  // piece; the largest sampled |a|, |v|, |p - hip| plus S h^2/8, J h^2/8 and A h^2/8 bound the
  // suprema A, V, W (a vector strays from the chord between two samples by at most the bound
  // on its second derivative times h^2 / 8). Then
  //   (|v|^2)'' = 2 (|a|^2 + v.j) >= -2 V J,   (|a|^2)'' >= -2 A S,
  //   (|p - hip|^2)'' >= -2 W A,                z'' <= A.
  // The distance to a capsule also bends with |v|^2 / R (its Hessian has eigenvalues up to 1/R
  // at distance R from the core), too much to bound that way near the leg; instead the path
  // between two samples stays within A h^2 / 8 of their chord, and the chord's distance to the
  // core segment is computed exactly wherever the chord could come closer than the nearest
  // sample.
  constexpr int kCount = kCheckSamplesPerPiece + 1;
  std::array<double, detail::kSampleBufferRows * kCount> buffer;
  const detail::SampleArrays arrays = detail::sample_arrays(buffer.data(), kCount);
  const detail::SampleKernels& kernels = detail::sample_kernels(spec.vector_unit);
  detail::PieceScreenInput in;
  in.count = kCount;
  in.hip = {spec.hip_center.x(), spec.hip_center.y(), spec.hip_center.z()};
  // No screens: only the samples and the box are wanted.
  in.v_limit = in.a_limit = in.w_limit = std::numeric_limits<double>::infinity();
  in.z_limit = -std::numeric_limits<double>::infinity();
  double speed2 = 0.0, accel2 = 0.0, hip2 = 0.0;
  double clearance = std::numeric_limits<double>::infinity();
  double floor_margin = std::numeric_limits<double>::infinity();
  for (int i = 0; i < trajectory.piece_count(); ++i) {
    const double T = trajectory.durations()[static_cast<size_t>(i)];
    const Trajectory::Coefficients& c = trajectory.pieces()[static_cast<size_t>(i)];
    const double h = T / kCheckSamplesPerPiece;
    const double sag = h * h / 8.0;
    in.step = h;
    for (int d = 0; d < 3; ++d) {
      for (int k = 0; k < 6; ++k) in.c[static_cast<size_t>(6 * d + k)] = c(d, k);
    }
    const detail::SampleBox box = kernels.sample(in, arrays);
    const SampleMaxima most = sample_maxima(arrays, kCount);
    const double piece_v2 = most.v2, piece_a2 = most.a2, piece_w2 = most.w2;
    // Suprema over the piece (see above): the jerk's and the snap's exactly, per coordinate;
    // |a|, |v| and |p - hip| from the largest sample plus what the next derivative allows
    // between samples.
    const JerkSnap sup = jerk_snap_sup(c, T);
    const double J = sup.jerk, S = sup.snap;
    const double A = std::sqrt(piece_a2) + S * sag;
    const double V = std::sqrt(piece_v2) + J * sag;
    const double W = std::sqrt(piece_w2) + A * sag;
    speed2 = std::max(speed2, piece_v2 + 2.0 * V * J * sag);
    accel2 = std::max(accel2, piece_a2 + 2.0 * A * S * sag);
    hip2 = std::max(hip2, piece_w2 + 2.0 * W * A * sag);
    // (Rounding is monotonic, so the lowest sample has the smallest margin.)
    floor_margin = std::min(floor_margin, box.lo[2] - A * sag - spec.floor_height);
    if (i <= impact_piece) {
      check.backswing = piece_backswing(arrays, kCount, spec.start.p, direction, check.backswing);
    }
    // The path between samples stays within `bend` of the chord; no chord is longer than
    // `chord` (the speed bound times h).
    const double bend = A * sag;
    const double chord = V * h;
    // The piece's samples lie in this box, and the path within chord / 2 + bend of them; a
    // capsule whose box is further from it than the running minimum clearance cannot lower it.
    const Eigen::Vector3d lo(box.lo[0], box.lo[1], box.lo[2]), hi(box.hi[0], box.hi[1], box.hi[2]);
    for (const Capsule& capsule : spec.other_leg) {
      const Eigen::Vector3d gap = (capsule.a.cwiseMin(capsule.b) - hi)
                                      .cwiseMax(lo - capsule.a.cwiseMax(capsule.b))
                                      .cwiseMax(0.0);
      const double reach = capsule.radius + spec.foot_radius + 0.5 * chord + bend;
      if (gap.norm() - reach >= clearance) continue;
      const double nearest = path_core_distance(capsule, arrays, kernels, kCount, chord);
      clearance = std::min(clearance, nearest - bend - capsule.radius - spec.foot_radius);
    }
  }
  check.max_speed = std::sqrt(speed2);
  check.max_accel = std::sqrt(accel2);
  check.max_hip_distance = std::sqrt(hip2);
  check.min_clearance = clearance;
  check.min_floor_margin = floor_margin;
  check.max_duration = longest_segment(trajectory);
  return check;
}

namespace {

// Which limits a trajectory breaks, beyond the tolerances.
struct Violations {
  bool speed = false, accel = false, duration = false, clearance = false, workspace = false,
       floor = false;
  bool any() const { return speed || accel || duration || clearance || workspace || floor; }
  // A speed, acceleration or duration limit broken.
  bool rate() const { return speed || accel || duration; }
};

// Written as "not within" so that a NaN figure counts as a broken limit.
Violations violations(const SwingSpec& s, const PlanCheck& c, const FeasibilityTolerance& tol) {
  Violations v;
  v.speed = !(c.max_speed <= s.limits.v_max * (1.0 + tol.speed));
  v.accel = !(c.max_accel <= s.limits.a_max * (1.0 + tol.accel));
  v.duration = !(c.max_duration <= s.limits.t_max * (1.0 + tol.duration));
  v.clearance = !(c.min_clearance >= -tol.clearance);
  v.workspace = !(c.max_hip_distance <= s.workspace_radius + tol.workspace);
  v.floor = !(c.min_floor_margin >= -tol.floor);
  return v;
}

// The first violated limit, in words.
std::string describe(const SwingSpec& s, const PlanCheck& c, const Violations& v) {
  std::ostringstream m;
  if (v.speed) {
    m << "max_speed " << c.max_speed << " m/s exceeds v_max " << s.limits.v_max;
  } else if (v.accel) {
    m << "max_accel " << c.max_accel << " m/s^2 exceeds a_max " << s.limits.a_max;
  } else if (v.duration) {
    m << "segment duration " << c.max_duration << " s exceeds t_max " << s.limits.t_max;
  } else if (v.clearance) {
    m << "min_clearance " << c.min_clearance << " m: the foot hits the other leg";
  } else if (v.workspace) {
    m << "max_hip_distance " << c.max_hip_distance << " m exceeds workspace_radius "
      << s.workspace_radius;
  } else if (v.floor) {
    m << "min_floor_margin " << c.min_floor_margin << " m: the foot goes below the floor";
  }
  return m.str();
}

void grow_weights(PenaltyWeights& w, const Violations& v, double growth) {
  if (v.speed) w.velocity *= growth;
  if (v.accel) w.acceleration *= growth;
  if (v.duration) w.time_bound *= growth;
  if (v.clearance) w.collision *= growth;
  if (v.workspace) w.workspace *= growth;
  if (v.floor) w.floor *= growth;
}

// How far a plan is past each limit (<= 0 where it holds): relative for the rates and the
// duration, metres for the lengths.
struct LimitExcess {
  double speed = 0.0, accel = 0.0, duration = 0.0, clearance = 0.0, workspace = 0.0, floor = 0.0;
};

LimitExcess limit_excess(const SwingSpec& s, const PlanCheck& c) {
  LimitExcess e;
  e.speed = c.max_speed / s.limits.v_max - 1.0;
  e.accel = c.max_accel / s.limits.a_max - 1.0;
  e.duration = c.max_duration / s.limits.t_max - 1.0;
  e.clearance = -c.min_clearance;
  e.workspace = c.max_hip_distance - s.workspace_radius;
  e.floor = -c.min_floor_margin;
  return e;
}

// The foot deeper than RefinementPolicy::refine_clearance_depth in the other leg, or a rate
// limit broken by more than one weight round clears: the first round's plan goes to the finer
// family.
bool refines_after_first_round(const SwingSpec& spec, const PlanCheck& check,
                               const FeasibilityTolerance& tolerance) {
  const RefinementPolicy& policy = spec.refinement;
  const LimitExcess excess = limit_excess(spec, check);
  if (excess.clearance > policy.refine_clearance_depth) return true;
  const double rate_excess = std::max({excess.speed / tolerance.speed, excess.accel / tolerance.accel,
                                       excess.duration / tolerance.duration});
  return violations(spec, check, tolerance).rate() && rate_excess > policy.one_round_rate_excess;
}

// Whether the last weight round helped a broken length limit: one broken before now holds, or
// its excess fell to at most `ratio` of the round before.
bool length_progress(const Violations& was_broken, const LimitExcess& was, const Violations& broken,
                     const LimitExcess& now, double ratio) {
  auto helped = [ratio](bool before, double e_before, bool after, double e_after) {
    return before && (!after || e_after <= ratio * e_before);
  };
  return helped(was_broken.clearance, was.clearance, broken.clearance, now.clearance) ||
         helped(was_broken.workspace, was.workspace, broken.workspace, now.workspace) ||
         helped(was_broken.floor, was.floor, broken.floor, now.floor);
}

// The relative cost tolerance of a level with `extra` free waypoints (RefinementPolicy): never
// looser than the cap unless the caller's own tolerance is.
double level_cost_tolerance(const RefinementPolicy& policy, double tolerance, int extra) {
  if (extra == 0) return tolerance;
  return std::min(tolerance * policy.refined_tolerance_factor,
                  std::max(tolerance, policy.refined_tolerance_cap));
}

// Every figure a user reads must be a number: a NaN or inf anywhere is a failed plan (but the
// clearance without capsules and the floor margin without a floor, which are +inf).
bool finite_figures(const SwingPlan& plan) {
  const PlanCheck& c = plan.check;
  return std::isfinite(plan.cost) && std::isfinite(plan.objective) && std::isfinite(c.max_speed) &&
         std::isfinite(c.max_accel) && !std::isnan(c.min_clearance) &&
         c.min_clearance != -std::numeric_limits<double>::infinity() &&
         std::isfinite(c.max_hip_distance) && std::isfinite(c.max_duration) &&
         std::isfinite(c.backswing) && !std::isnan(c.min_floor_margin) &&
         std::isfinite(plan.impact_time) && std::isfinite(plan.swing_time);
}

// One run of plan_swing: the levels (waypoint counts) from spec.extra_waypoints up, each with
// its weight rounds, under one time budget.
class SwingPlanner {
 public:
  SwingPlanner(const SwingSpec& spec, const solvers::Options& options,
               const FeasibilityTolerance& tolerance)
      : spec_(spec), options_(options), tolerance_(tolerance), refined_(spec) {
    // A backend that enforces constraints gets the hard-constrained formulation (one solve, no
    // weights to grow); every other backend the penalty method of the paper.
    backend_ = solvers::find_backend(options.backend);
    formulation_ = backend_ != nullptr && backend_->handles_constraints() ? Formulation::constrained
                                                                          : Formulation::penalty;
    rounds_ = formulation_ == Formulation::constrained ? 1 : spec.penalty_rounds;
    last_extra_ = std::max(spec.extra_waypoints, spec.max_extra_waypoints);
    plan_.formulation = formulation_;
    // Options::time_limit_s is the budget of the whole plan, measured from here (the planner's
    // own work between solves counts): each solve gets what is left of it.
    if (options.time_limit_s > 0.0) start_ = std::chrono::steady_clock::now();
  }

  SwingPlan run() {
    Trajectory previous;
    int previous_impact_piece = -1;
    for (int extra = spec_.extra_waypoints; extra <= last_extra_; ++extra) {
      if (!solve_level(extra, previous, previous_impact_piece)) return plan_;
      if (!violated_.any() || out_of_time_) break;
      previous = plan_.trajectory;
      previous_impact_piece = extra;  // B ends piece extra_waypoints (SwingProblem's layout)
    }
    if (out_of_time_ && plan_.penalty_rounds == 0) {
      // The budget ended before any solve (setting the problem up took it all): there is no
      // trajectory to report, and the reason says so rather than blame the solver.
      end_unplanned(solvers::Termination::stopped, "the time budget ran out before the first solve");
      plan_.summary.wall_time_s = elapsed();
      return plan_;
    }
    if (budget() > 0.0 && elapsed() >= budget()) out_of_time_ = true;
    plan_.summary.iterations = iterations_;
    plan_.summary.evaluations = evaluations_;
    plan_.summary.wall_time_s = wall_time_;
    plan_.durations = plan_.trajectory.durations();
    plan_.swing_time = plan_.trajectory.total_duration();
    judge();
    return plan_;
  }

 private:
  double budget() const { return options_.time_limit_s; }
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  // A failed plan whose last solve (if any) is not what failed.
  void end_unplanned(solvers::Termination termination, const std::string& reason) {
    plan_.status = PlanStatus::failed;
    plan_.reason = reason;
    plan_.summary.termination = termination;
    plan_.summary.message = reason;
    plan_.summary.backend = options_.backend;
  }

  // The weight rounds of one waypoint count. False when the plan ends here (plan_ says why).
  bool solve_level(int extra, const Trajectory& previous, int previous_impact_piece) {
    // The weights carry over from the coarser level: a limit whose weight had to grow there has
    // a multiplier that large in the finer family too (same limit, nearby plan).
    refined_.extra_waypoints = extra;
    // One problem per waypoint count: a round only changes the weights, which leave the cost
    // scale (set by the smooth part) alone.
    SwingProblem problem(refined_, formulation_);
    Eigen::VectorXd x = previous_impact_piece < 0
                            ? problem.initial_point()
                            : problem.initial_point_from(previous, previous_impact_piece);
    if (!x.allFinite()) {
      // Limits so extreme that the starting durations over- or underflow: there is nothing
      // to solve from (the spec itself was valid, so this is the planner's failure).
      end_unplanned(solvers::Termination::failed,
                    "the starting point is not finite (limits or weights too extreme to plan with)");
      return false;
    }
    solvers::Options level_options = options_;
    level_options.relative_cost_tolerance =
        level_cost_tolerance(spec_.refinement, options_.relative_cost_tolerance, extra);
    // A round's solve starts from the curvature the round before learned on the same variables
    // (see solvers/curvature_memory.h): only the weights of the broken limits changed.
    solvers::CurvatureMemory memory;
    for (int round = 0; round < rounds_; ++round) {
      if (round > 0) {
        if (extra < last_extra_ && !another_round(round)) break;
        grow_weights(refined_.weights, violated_, spec_.penalty_growth);
        problem.set_weights(refined_.weights);
      }
      solvers::Options round_options = level_options;
      if (budget() > 0.0) {
        const double left = budget() - elapsed();
        if (left <= 0.0) {
          out_of_time_ = true;
          break;
        }
        round_options.time_limit_s = left;
      }
      if (round == 0 && extra < last_extra_) add_early_look(problem, round_options);
      if (!solve_round(problem, round_options, extra, x, memory)) return false;
      if (!violated_.any()) break;
      if (budget() > 0.0 && elapsed() >= budget()) {
        out_of_time_ = true;
        break;
      }
    }
    return true;
  }

  // At a level that can still be refined, whether round `round` (>= 1) grows the weights at
  // the same waypoint count (true) or the plan moves on to the finer family (RefinementPolicy).
  bool another_round(int round) {
    const LimitExcess excess = limit_excess(spec_, plan_.check);
    const Violations broken = violated_;
    bool grow = true;
    if (round == 1) {
      if (refines_after_first_round(spec_, plan_.check, tolerance_)) {
        // From deep inside the other leg the finer family starts with the next round's weights.
        if (excess.clearance > spec_.refinement.refine_clearance_depth) {
          grow_weights(refined_.weights, violated_, spec_.penalty_growth);
        }
        grow = false;
      }
    } else {
      grow = !broken.rate() && length_progress(last_broken_, last_excess_, broken, excess,
                                               spec_.refinement.stalled_excess_ratio);
    }
    if (grow) {
      last_excess_ = excess;
      last_broken_ = broken;
    }
    return grow;
  }

  // The early look at the first round (RefinementPolicy::early_refine_iteration), after the
  // caller's own callback, if any; only for backends that call Options::on_iteration.
  void add_early_look(SwingProblem& problem, solvers::Options& round_options) const {
    const int at_iteration = spec_.refinement.early_refine_iteration;
    if (at_iteration <= 0 || backend_ == nullptr || !backend_->calls_iteration_callback()) return;
    round_options.on_iteration = [this, &problem, at_iteration](int iteration, const double* at,
                                                                double cost) {
      if (options_.on_iteration && !options_.on_iteration(iteration, at, cost)) return false;
      if (iteration != at_iteration) return true;
      const Trajectory so_far =
          problem.trajectory(Eigen::Map<const Eigen::VectorXd>(at, problem.dimension()));
      return !refines_after_first_round(
          spec_, check_trajectory(spec_, so_far, problem.impact_piece()), tolerance_);
    };
  }

  // One solve and what it gives: the trajectory, its check and which limits it breaks. False
  // when the plan ends here (the solver refused the problem or returned a non-finite point).
  bool solve_round(SwingProblem& problem, const solvers::Options& round_options, int extra,
                   Eigen::VectorXd& x, solvers::CurvatureMemory& memory) {
    plan_.summary = solvers::minimize(problem, round_options, x, &memory);
    ++plan_.penalty_rounds;
    iterations_ += plan_.summary.iterations;
    evaluations_ += plan_.summary.evaluations;
    wall_time_ += plan_.summary.wall_time_s;
    if (plan_.summary.termination == solvers::Termination::invalid_input) {
      plan_.status = PlanStatus::invalid_input;
      plan_.reason = plan_.summary.message;
      return false;
    }
    if (!x.allFinite()) {
      plan_.status = PlanStatus::failed;
      plan_.reason = "solver returned a non-finite point: " + plan_.summary.message;
      return false;
    }
    plan_.trajectory = problem.trajectory(x);
    plan_.extra_waypoints = extra;
    plan_.check = check_trajectory(spec_, plan_.trajectory, problem.impact_piece());
    plan_.impact_time = plan_.trajectory.piece_start(problem.impact_piece() + 1);
    double cost = 0.0;
    const bool evaluated = problem.evaluate(x.data(), &cost, nullptr);
    plan_.cost = (evaluated ? cost : plan_.summary.final_cost) / problem.cost_scale();
    const auto& terms = problem.term_values();
    plan_.objective = evaluated ? terms[static_cast<size_t>(CostTerm::energy)] +
                                      terms[static_cast<size_t>(CostTerm::time)]
                                : plan_.cost;
    violated_ = violations(spec_, plan_.check, tolerance_);
    return true;
  }

  // The status is honest: converged or feasible only when every limit holds on the dense check.
  void judge() {
    const std::string termination(solvers::to_string(plan_.summary.termination));
    if (!finite_figures(plan_)) {
      plan_.status = PlanStatus::failed;
      plan_.reason = "the plan has a non-finite cost, time or limit figure (solver: " +
                     termination + ": " + plan_.summary.message + ")";
    } else if (plan_.summary.termination == solvers::Termination::failed && iterations_ == 0) {
      // The solver could not take a single step: the trajectory is the unoptimized start.
      plan_.status = PlanStatus::failed;
      plan_.reason = "the solver failed at its starting point: " + plan_.summary.message;
    } else if (violated_.any()) {
      plan_.status = PlanStatus::infeasible;
      plan_.reason = describe(spec_, plan_.check, violated_) + " after " +
                     std::to_string(plan_.penalty_rounds) + " solves, up to " +
                     std::to_string(plan_.extra_waypoints) + " extra waypoints (solver: " +
                     termination + ")" + (out_of_time_ ? "; the time budget ran out" : "");
    } else if (plan_.summary.termination == solvers::Termination::converged) {
      plan_.status = PlanStatus::converged;
      plan_.reason = "solver converged and every limit holds";
    } else {
      plan_.status = PlanStatus::feasible;
      plan_.reason =
          "every limit holds; solver ended with " + termination + ": " + plan_.summary.message;
      if (out_of_time_) plan_.reason += " (the time budget ran out)";
    }
  }

  const SwingSpec& spec_;
  const solvers::Options& options_;
  const FeasibilityTolerance& tolerance_;
  const solvers::Backend* backend_ = nullptr;
  Formulation formulation_ = Formulation::penalty;
  int rounds_ = 1;
  int last_extra_ = 0;
  std::chrono::steady_clock::time_point start_{};
  SwingSpec refined_;  // the spec with the level's waypoint count and the grown weights
  SwingPlan plan_;
  Violations violated_;  // by the last round's plan
  // The round before the last, for the stall test at a refinable level.
  LimitExcess last_excess_;
  Violations last_broken_;
  bool out_of_time_ = false;
  int iterations_ = 0, evaluations_ = 0;
  double wall_time_ = 0.0;
};

}  // namespace

bool RefinementPolicy::validate(std::string* why) const {
  struct Positive {
    const char* name;
    double value;
  };
  for (const Positive& p : {Positive{"refinement.one_round_rate_excess", one_round_rate_excess},
                            Positive{"refinement.refine_clearance_depth", refine_clearance_depth},
                            Positive{"refinement.refined_tolerance_cap", refined_tolerance_cap}}) {
    if (!(std::isfinite(p.value) && p.value > 0.0)) {
      return fail(why, std::string(p.name) + ": must be finite and > 0");
    }
  }
  if (!(stalled_excess_ratio > 0.0 && stalled_excess_ratio <= 1.0)) {
    return fail(why, "refinement.stalled_excess_ratio: must be in (0, 1]");
  }
  if (!(std::isfinite(refined_tolerance_factor) && refined_tolerance_factor >= 1.0)) {
    return fail(why, "refinement.refined_tolerance_factor: must be finite and >= 1");
  }
  if (early_refine_iteration < 0 || early_refine_iteration > 10000) {
    return fail(why, "refinement.early_refine_iteration: must be in [0, 10000] (got " +
                         std::to_string(early_refine_iteration) + ")");
  }
  return true;
}

SwingPlan plan_swing(const SwingSpec& spec, const solvers::Options& options,
                     const FeasibilityTolerance& tolerance) {
  std::string why;
  if (!spec.validate(&why)) {
    SwingPlan plan;
    plan.status = PlanStatus::invalid_input;
    plan.reason = why;
    plan.summary.termination = solvers::Termination::invalid_input;
    plan.summary.message = why;
    plan.summary.backend = options.backend;
    return plan;
  }
  return SwingPlanner(spec, options, tolerance).run();
}

}  // namespace stoft::planners
