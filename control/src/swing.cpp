#include "stoft/control/swing.h"

#include <algorithm>
#include <cmath>

#include "stoft/control/so3.h"

namespace stoft::control {
namespace {

// p, v, a of piece `i` of a MINCO trajectory at local time t (row 6i+k holds the t^k
// coefficient).
void eval_piece(const Eigen::MatrixX3d& c, int i, double t, SwingReference* out) {
  out->p.setZero();
  out->v.setZero();
  out->a.setZero();
  double tk = 1.0;  // t^k
  for (int k = 0; k < 6; ++k) {
    const Eigen::Vector3d ck = c.row(6 * i + k).transpose();
    out->p += ck * tk;
    if (k + 1 < 6) out->v += (k + 1) * Eigen::Vector3d(c.row(6 * i + k + 1).transpose()) * tk;
    if (k + 2 < 6) {
      out->a += (k + 2) * (k + 1) * Eigen::Vector3d(c.row(6 * i + k + 2).transpose()) * tk;
    }
    tk *= t;
  }
}

// The cubic Bezier blend with control values 0, 0, 1, 1 and its derivatives in s.
void bezier_blend(double s, double* b, double* db, double* ddb) {
  *b = s * s * (3.0 - 2.0 * s);
  *db = 6.0 * s * (1.0 - s);
  *ddb = 6.0 - 12.0 * s;
}

}  // namespace

std::string_view to_string(SwingPlanner planner) {
  return planner == SwingPlanner::stoft ? "stoft" : "bezier";
}

std::optional<SwingPlanner> swing_planner_from_string(std::string_view name) {
  if (name == "stoft") return SwingPlanner::stoft;
  if (name == "bezier") return SwingPlanner::bezier;
  return std::nullopt;
}

SwingTrajectory::SwingTrajectory(SwingPlanner planner) : planner_(planner) {
  // Size every buffer once; start() and retarget() only refill them.
  const planners::BoundaryState zero = planners::BoundaryState::Zero();
  through_apex_.setup(zero, zero, pins_apex_);
  to_foothold_.setup(zero, zero, pins_none_);
  q_.setZero(3, 1);
  w_.setZero(3, 1);
  alpha_.setZero(3, 1);
  q0_.setZero(3, 0);
  w0_.setZero(3, 0);
  alpha0_.setZero(3, 0);
  T2_.setOnes(2);
  T1_.setOnes(1);
}

void SwingTrajectory::start(const Eigen::Vector3d& p0, const Eigen::Matrix3d& R0,
                            const Eigen::Vector3d& foothold, const Eigen::Matrix3d& R_end,
                            double duration, double height) {
  p0_ = p0;
  p1_ = foothold;
  R0_ = R0;
  R1_ = R_end;
  rotation_ = so3_log(R0_.transpose() * R1_);
  duration_ = std::max(duration, 1e-3);
  apex_z_ = std::max(p0.z(), foothold.z()) + height;
  two_pieces_ = true;
  plan_t0_ = 0.0;
  if (planner_ == SwingPlanner::stoft) {
    planners::BoundaryState head = planners::BoundaryState::Zero();
    head.col(0) = p0;
    planners::BoundaryState tail = planners::BoundaryState::Zero();
    tail.col(0) = foothold;
    through_apex_.setup(head, tail, pins_apex_);
    q_.col(0) = Eigen::Vector3d(0.5 * (p0.x() + foothold.x()), 0.5 * (p0.y() + foothold.y()), apex_z_);
    T2_ << 0.5 * duration_, 0.5 * duration_;
    through_apex_.generate(q_, w_, alpha_, T2_);
  }
}

void SwingTrajectory::plan_stoft(double t) {
  SwingReference now = sample(t);
  planners::BoundaryState head;
  head.col(0) = now.p;
  head.col(1) = now.v;
  head.col(2) = now.a;
  planners::BoundaryState tail = planners::BoundaryState::Zero();
  tail.col(0) = p1_;
  const double to_apex = 0.5 * duration_ - t;
  // Within 20 ms of the apex the first piece would be too short to bend usefully (and its
  // conditioning degrades as T^-5): from there on, one piece straight to the foothold.
  if (two_pieces_ && to_apex > 0.02) {
    through_apex_.setup(head, tail, pins_apex_);
    q_.col(0) = Eigen::Vector3d(0.5 * (p0_.x() + p1_.x()), 0.5 * (p0_.y() + p1_.y()), apex_z_);
    T2_ << to_apex, 0.5 * duration_;
    through_apex_.generate(q_, w_, alpha_, T2_);
  } else {
    two_pieces_ = false;
    to_foothold_.setup(head, tail, pins_none_);
    T1_(0) = std::max(duration_ - t, 1e-3);
    to_foothold_.generate(q0_, w0_, alpha0_, T1_);
  }
  plan_t0_ = t;
}

void SwingTrajectory::retarget(const Eigen::Vector3d& foothold, const Eigen::Matrix3d& R_end,
                               double t) {
  R1_ = R_end;
  rotation_ = so3_log(R0_.transpose() * R1_);
  if (t > duration_ - kFreeze) return;
  p1_ = foothold;
  if (planner_ == SwingPlanner::stoft) plan_stoft(t);
}

SwingReference SwingTrajectory::sample(double t) const {
  SwingReference out;
  const double tc = std::clamp(t, 0.0, duration_);
  const double s = tc / duration_;
  if (planner_ == SwingPlanner::stoft) {
    double local = tc - plan_t0_;
    if (two_pieces_) {
      const double T0 = T2_(0);
      if (local <= T0) {
        eval_piece(through_apex_.coefficients(), 0, std::max(local, 0.0), &out);
      } else {
        eval_piece(through_apex_.coefficients(), 1, std::min(local - T0, T2_(1)), &out);
      }
    } else {
      eval_piece(to_foothold_.coefficients(), 0, std::clamp(local, 0.0, T1_(0)), &out);
    }
    if (t >= duration_) {
      out.v.setZero();
      out.a.setZero();
    }
  } else {
    double b, db, ddb;
    bezier_blend(s, &b, &db, &ddb);
    const double inv_T = 1.0 / duration_;
    out.p.head<2>() = p0_.head<2>() + (p1_.head<2>() - p0_.head<2>()) * b;
    out.v.head<2>() = (p1_.head<2>() - p0_.head<2>()) * db * inv_T;
    out.a.head<2>() = (p1_.head<2>() - p0_.head<2>()) * ddb * inv_T * inv_T;
    // z: up to the apex in the first half, down in the second (each half on its own time).
    const bool rising = s < 0.5;
    const double z_from = rising ? p0_.z() : apex_z_;
    const double z_to = rising ? apex_z_ : p1_.z();
    bezier_blend(rising ? 2.0 * s : 2.0 * s - 1.0, &b, &db, &ddb);
    out.p.z() = z_from + (z_to - z_from) * b;
    out.v.z() = (z_to - z_from) * db * 2.0 * inv_T;
    out.a.z() = (z_to - z_from) * ddb * 4.0 * inv_T * inv_T;
  }
  out.R = R0_ * so3_exp(s * rotation_);
  // d/dt R0 exp(s w) = R(s) [w / T]x: the body rate is constant, the world rate R(s) w / T.
  out.omega = t < duration_ ? Eigen::Vector3d(out.R * rotation_ / duration_) : Eigen::Vector3d::Zero();
  return out;
}

bool FootholdOptions::validate(std::string* why) const {
  auto fail = [why](const char* message) {
    if (why) *why = message;
    return false;
  };
  if (!std::isfinite(raibert_gain) || raibert_gain < 0.0 || raibert_gain > 1.0) {
    return fail("foothold.raibert_gain: must be in [0, 1] s");
  }
  if (!std::isfinite(max_step) || max_step <= 0.0 || max_step > 1.0) {
    return fail("foothold.max_step: must be in (0, 1] m");
  }
  if (!std::isfinite(min_lateral) || min_lateral < 0.0 || min_lateral > 0.5) {
    return fail("foothold.min_lateral: must be in [0, 0.5] m");
  }
  return true;
}

Eigen::Vector3d raibert_foothold(const FootholdOptions& options, const Eigen::Vector3d& p_hip,
                                 const Eigen::Vector3d& base, double yaw, double side,
                                 const Eigen::Vector3d& v, const Eigen::Vector3d& v_des,
                                 double contact_time) {
  Eigen::Vector2d step = v.head<2>() * contact_time / 2.0 +
                         options.raibert_gain * (v.head<2>() - v_des.head<2>());
  const double n = step.norm();
  if (n > options.max_step) step *= options.max_step / n;
  Eigen::Vector3d out = p_hip;
  out.head<2>() += step;
  // Keep the foot on its own side of the heading line through the base.
  const Eigen::Vector2d lateral_axis(-std::sin(yaw), std::cos(yaw));
  const double lateral = (out.head<2>() - base.head<2>()).dot(lateral_axis) * side;
  if (lateral < options.min_lateral) {
    out.head<2>() += (options.min_lateral - lateral) * side * lateral_axis;
  }
  return out;
}

}  // namespace stoft::control
