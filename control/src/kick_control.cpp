// The controller's kick: the phases of kick_control.h on top of Controller::update().

#include <algorithm>
#include <chrono>
#include <cmath>

#include <Eigen/LU>

#include "stoft/control/controller.h"
#include "stoft/control/so3.h"
#include "stoft/model/biped.h"
#include "stoft/model/fail.h"

namespace stoft::control {
namespace {

bool positive(double x) { return std::isfinite(x) && x > 0.0; }

// Minimum-jerk blend s(u) = 10 u^3 - 15 u^4 + 6 u^5 on u in [0, 1], and its first two
// derivatives with respect to u.
struct Blend {
  double s, ds, dds;
};
Blend blend(double u) {
  u = std::clamp(u, 0.0, 1.0);
  const double u2 = u * u, u3 = u2 * u;
  return {u3 * (10.0 - 15.0 * u + 6.0 * u2), 30.0 * u2 * (1.0 - 2.0 * u + u2),
          60.0 * u * (1.0 - 3.0 * u + 2.0 * u2)};
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

double yaw_of(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

double wrap(double a) { return std::remainder(a, 2.0 * M_PI); }

}  // namespace

std::string_view to_string(KickPhase phase) {
  switch (phase) {
    case KickPhase::idle: return "idle";
    case KickPhase::approach: return "approach";
    case KickPhase::shift: return "shift";
    case KickPhase::swing: return "swing";
    case KickPhase::recover: return "recover";
    case KickPhase::done: return "done";
    case KickPhase::refused: return "refused";
  }
  return "unknown";
}

bool RobotKickChain::validate(std::string* why) const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(rho)) return fail(why, "rho: must be > 0");
  if (!positive(t_max)) return fail(why, "t_max: must be > 0");
  if (!std::isfinite(a_max) || a_max < 0.0) return fail(why, "a_max: must be finite and >= 0");
  if (!std::isfinite(ball_ahead) || ball_ahead < 0.0 || ball_ahead > 1.0) {
    return fail(why, "ball_ahead: must be in [0, 1] m");
  }
  if (!std::isfinite(inside_kick_point_x) || !std::isfinite(toe_kick_point_x)) {
    return fail(why, "toe_kick_point_x, inside_kick_point_x: must be finite");
  }
  if (!std::isfinite(foot_mass) || foot_mass < 0.0) return fail(why, "foot_mass: must be >= 0");
  if (!positive(baseline_kick_speed)) return fail(why, "baseline_kick_speed: must be > 0");
  if (!positive(baseline_set_down) || !positive(baseline_windup)) {
    return fail(why, "baseline_set_down, baseline_windup: must be > 0");
  }
  return true;
}

planners::KickChainOptions RobotKickChain::apply(planners::KickChainOptions lab) const {
  lab.swing.rho = rho;
  lab.swing.limits.t_max = t_max;
  if (a_max > 0.0) lab.swing.limits.a_max = a_max;
  lab.placement.toe_kick_point_x =
      ball_ahead > 0.0 ? ball_ahead - lab.ball.radius - lab.swing.foot_radius : toe_kick_point_x;
  lab.placement.inside_kick_point_x = inside_kick_point_x;
  lab.foot_mass = foot_mass;
  lab.baseline_kick_speed = baseline_kick_speed;
  lab.baseline.set_down_at_foothold = true;
  lab.baseline.set_down_duration = baseline_set_down;
  lab.baseline.windup_duration = baseline_windup;
  return lab;
}

bool KickControlOptions::validate(std::string* why) const {
  std::string sub;
  if (!chain.validate(&sub)) {
    if (why) *why = "chain." + sub;
    return false;
  }
  if (!toe_striker.allFinite() || !inside_striker.allFinite() || !std::isfinite(landing_x)) {
    return fail(why, "toe_striker, inside_striker, landing_x: must be finite");
  }
  if (!positive(approach_tolerance) || !positive(approach_gain) || !positive(approach_speed)) {
    return fail(why, "approach_tolerance, approach_gain, approach_speed: must be > 0");
  }
  if (max_approach_attempts < 1) return fail(why, "max_approach_attempts: must be >= 1");
  if (!positive(shift_duration) || !positive(shift_peak_speed) || !positive(shift_tolerance) || !positive(shift_speed) ||
      !std::isfinite(shift_timeout) || shift_timeout < 0.0) {
    return fail(why, "shift_duration, shift_peak_speed, shift_tolerance, shift_speed: must be > 0, shift_timeout >= 0");
  }
  if (!std::isfinite(support_x) || !positive(recover_duration)) {
    return fail(why, "support_x: must be finite, recover_duration > 0");
  }
  if (!std::isfinite(joint_armature) || joint_armature < 0.0) {
    return fail(why, "joint_armature: must be finite and >= 0");
  }
  if (!std::isfinite(replan_error) || !positive(replan_period) || !std::isfinite(replan_cutoff) ||
      replan_cutoff < 0.0 || !positive(replan_max_shift)) {
    return fail(why, "replan_error: finite; replan_period, replan_max_shift > 0; replan_cutoff >= 0");
  }
  if (!std::isfinite(yaw_margin) || yaw_margin < 0.0) return fail(why, "yaw_margin: must be >= 0");
  for (const Eigen::Vector2d& r : hip_yaw_range) {
    if (!r.allFinite() || r(0) >= r(1)) return fail(why, "hip_yaw_range: must be finite, lower < upper");
  }
  return true;
}

Eigen::Vector3d Controller::striker_offset(int leg) const {
  const KickControlOptions& k = options_.kick;
  const bool inside = kick_.decision.choice.style == planners::KickStyle::inside;
  Eigen::Vector3d o = inside ? k.inside_striker : k.toe_striker;
  if (leg == 0) o.y() = -o.y();  // the left foot's medial side is its right
  return o;
}

Controller::Striker Controller::striker(int leg, const LegVector& qd) const {
  const BaseState& s = estimator_.state();
  const FootKinematics& f = feet_[leg];
  Striker out;
  out.offset_base = f.rotation * striker_offset(leg);
  const Eigen::Vector3d p_base = f.position + out.offset_base;
  out.jacobian = f.jacobian.topRows<3>() - skew(out.offset_base) * f.jacobian.bottomRows<3>();
  out.p = s.position + s.rotation * p_base;
  out.v = s.velocity + s.angular_velocity.cross(s.rotation * p_base) +
          s.rotation * (out.jacobian * qd);
  return out;
}

void Controller::refuse_kick(const std::string& reason) {
  kick_.phase = KickPhase::refused;
  kick_.reason = reason;
  kick_phase_since_ = tick_ * options_.control_dt;
}

// The swing's input in the kick frame (origin at the kicking hip, heading axes): the striker's
// state, the foothold, the ball and the other leg from its measured joints.
void Controller::kick_frame_input(planners::KickSwingInput* in) const {
  const int leg = kick_.leg;
  const int other = 1 - leg;
  const BaseState& s = estimator_.state();
  const Eigen::Matrix3d Rk = rot_z(kick_.frame_yaw);
  const Eigen::Matrix3d Rkt = Rk.transpose();
  const Eigen::Vector3d& o = kick_.frame_origin;
  in->ball = Rkt * (kick_ball_ - o);
  in->hip_height = o.z() - ground_z_[leg];
  // Foothold: the striker's centre with the sole flat at the landing spot, at the heading's yaw.
  in->end = planners::FootState{};
  in->end.p = Rkt * (kick_landing_ - o) + striker_offset(leg);
  in->end.p.z() = ground_z_[leg] - o.z() + striker_offset(leg).z();
  // The other leg's capsules: planners::other_leg_capsules gives the left leg's in the right
  // hip's frame; for a left kick, the mirror image of the right leg's.
  const bool mirrored = leg == 0;
  LegVector q = leg_joints(measurements_ ? measurements_->q : JointVector::Zero().eval(), other);
  model::LegJoints j = model::to_leg_joints(q);
  if (mirrored) {
    j.hip_yaw = -j.hip_yaw;
    j.hip_roll = -j.hip_roll;
  }
  in->other_leg = planners::other_leg_capsules(options_.leg_geometry, j);
  const Eigen::Vector3d hip_now = s.position + s.rotation * options_.hip_offset[leg];
  for (planners::Capsule& c : in->other_leg) {
    for (Eigen::Vector3d* p : {&c.a, &c.b}) {
      const Eigen::Vector3d pelvis = planners::mirror(*p, mirrored);
      *p = Rkt * (hip_now + s.rotation * pelvis - o);
    }
  }
}

bool Controller::plan_kick(double swing_time, bool replan) {
  planners::KickSwingInput in;
  kick_frame_input(&in);
  const int leg = kick_.leg;
  const LegVector qd = measurements_ ? leg_joints(measurements_->qd, leg) : LegVector::Zero().eval();
  const Striker st = striker(leg, qd);
  const Eigen::Matrix3d Rkt = rot_z(kick_.frame_yaw).transpose();
  in.start.p = Rkt * (st.p - kick_.frame_origin);
  in.start.v = replan ? Eigen::Vector3d(Rkt * st.v) : Eigen::Vector3d::Zero();
  // A foot at rest on the ground: its striker on the floor, whatever the estimate's millimetres.
  const double floor = options_.kick.chain.swing.foot_radius - in.hip_height;
  if (!replan) in.start.p.z() = std::max(in.start.p.z(), floor);
  if (replan) in.start.a = kick_swing_.at(swing_time - kick_plan_t0_).a;
  const auto t0 = std::chrono::steady_clock::now();
  planners::KickSwing swing = kick_planner_->plan(kick_.decision, in);
  const double us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  ++kick_.plans;
  kick_.last_plan_us = us;
  kick_.max_plan_us = std::max(kick_.max_plan_us, us);
  kick_last_plan_ = swing_time;
  // A re-plan that moves the impact by more than replan_max_shift found another way to the
  // ball (another backswing, typically, when the foot lags mid-strike): keep the plan it has.
  const bool shifted = replan && std::abs(swing_time + swing.plan.impact_time - kick_.planned_impact_time) >
                                     options_.kick.replan_max_shift;
  if (shifted) ++kick_.rejected_replans;
  if (!swing.plan.ok() || shifted) {
    if (!replan) {
      kick_.plan_status = swing.plan.status;
      kick_.reason = "plan: " + std::string(planners::to_string(swing.plan.status)) +
                     (swing.plan.reason.empty() ? "" : ": " + swing.plan.reason);
    }
    return false;
  }
  kick_swing_ = std::move(swing);
  kick_plan_t0_ = swing_time;
  kick_.plan_status = kick_swing_.plan.status;
  kick_.planned_impact_time = kick_plan_t0_ + kick_swing_.plan.impact_time;
  kick_.planned_swing_time = kick_plan_t0_ + kick_swing_.plan.swing_time;
  kick_.planned_impact_speed = kick_swing_.spec.via_velocity.norm();
  kick_.planned_impact_point =
      kick_.frame_origin + rot_z(kick_.frame_yaw) * planners::mirror(kick_swing_.spec.via, kick_swing_.mirrored);
  return true;
}

void Controller::begin_kick(const KickRequest& request) {
  kick_ = KickReport{};
  kick_.id = request.id;
  kick_refused_late_ = false;
  approach_attempts_ = 0;
  approach_stopping_ = false;
  if (!kick_planner_) {
    refuse_kick("kick: the kick planner's options were refused");
    return;
  }
  if (!request.ball.allFinite() || !request.target.allFinite()) {
    refuse_kick("kick.ball, kick.target: must be finite");
    return;
  }
  const BaseState& s = estimator_.state();
  kick_yaw_ = rpy_from_rotation(s.rotation).z();
  kick_ball_ = request.ball;
  // The task in the heading frame at the ball's ground point.
  const Eigen::Matrix3d Rt = rot_z(kick_yaw_).transpose();
  planners::KickTask task;
  task.ball = Rt * request.ball;
  task.target = Rt * request.target;
  task.foot = request.foot;
  task.style = request.style;
  task.impact_speed = request.impact_speed;
  std::string why;
  if (!kick_planner_->decide(task, &kick_.decision, &why)) {
    refuse_kick(why);
    return;
  }
  kick_.leg = kick_.decision.choice.foot == planners::Foot::left ? 0 : 1;
  kick_.reason = kick_.decision.choice.reason;
  // A provisional plan from the stance the placement asks for, to refuse an impossible kick
  // before any step: the hip where the placement puts it, the foot at rest under it.
  const int leg = kick_.leg;
  planners::KickSwingInput in;
  in.ball = kick_.decision.ball_in_hip;
  in.hip_height = height_ + options_.hip_offset[leg].z() - ground_z_[leg];
  const Eigen::Vector3d offset = striker_offset(leg);
  const double floor = options_.kick.chain.swing.foot_radius - in.hip_height;
  in.start.p = Eigen::Vector3d(offset.x(), offset.y(), floor);
  in.end.p = Eigen::Vector3d(options_.kick.landing_x + offset.x(), offset.y(), floor);
  model::LegJoints standing = model::standing_joints(options_.leg_geometry, in.hip_height);
  in.other_leg = planners::other_leg_capsules(options_.leg_geometry, standing);
  for (planners::Capsule& c : in.other_leg) {
    c.a = planners::mirror(c.a, leg == 0);
    c.b = planners::mirror(c.b, leg == 0);
  }
  const planners::KickSwing provisional = kick_planner_->plan(kick_.decision, in);
  kick_.plan_status = provisional.plan.status;
  if (!provisional.plan.ok()) {
    refuse_kick("plan: " + std::string(planners::to_string(provisional.plan.status)) +
                (provisional.plan.reason.empty() ? "" : ": " + provisional.plan.reason));
    return;
  }
  kick_.phase = KickPhase::approach;
  kick_phase_since_ = tick_ * options_.control_dt;
}

void Controller::enter_kick_phase(double now, KickPhase p) {
  kick_.phase = p;
  kick_phase_since_ = now;
}

void Controller::step_approach(const KickStep& st, Command* c) {
  const Eigen::Matrix3d& R = st.R;
  const bool supported = gait_.contact(0) && gait_.contact(1);
  if (!approach_stopping_ && st.error.norm() > options_.kick.approach_tolerance) {
    const Eigen::Vector2d v_world = options_.kick.approach_gain * st.error;
    Eigen::Vector2d v = (R.transpose().topLeftCorner<2, 2>() * v_world);
    if (v.norm() > options_.kick.approach_speed) v *= options_.kick.approach_speed / v.norm();
    c->walk = true;
    c->vx = v.x();
    c->vy = v.y();
    c->yaw_rate = std::clamp(2.0 * st.yaw_error, -0.3, 0.3);
    if (!gait_.walking()) ++approach_attempts_;
    if (approach_attempts_ > options_.kick.max_approach_attempts) {
      refuse_kick("approach: the stance was not reached within the attempts allowed");
    }
    return;
  }
  // Close enough: step in place for square_time (the footholds of a zero velocity are
  // under the hips, which squares the stance the last steps left), then stop and wait for
  // the feet to settle in double support.
  if (gait_.walking()) {
    if (!approach_stopping_) {
      approach_stopping_ = true;
      kick_phase_since_ = st.now;
    }
    if (st.now - kick_phase_since_ < options_.kick.square_time) {
      c->walk = true;
      c->yaw_rate = std::clamp(2.0 * st.yaw_error, -0.3, 0.3);
    } else {
      kick_phase_since_ = st.now;
    }
    return;
  }
  if (!supported || st.in_phase < 0.3) return;
  approach_stopping_ = false;
  if (st.error.norm() > 1.5 * options_.kick.approach_tolerance) {
    kick_phase_since_ = st.now;  // walk again
    return;
  }
  shift_from_ = p_ref_.head<2>();
  shift_to_ = support_target(options_.kick.shift_inside);
  // A minimum-jerk blend over d peaks at 1.875 d / T: slow enough that the CoM arrives near
  // the foot line at rest (a line foot cannot brake a CoM that overshoots it).
  shift_time_ = std::max(options_.kick.shift_duration,
                         1.875 * (shift_to_ - shift_from_).norm() / options_.kick.shift_peak_speed);
  shift_stage_ = 0;
  enter_kick_phase(st.now, KickPhase::shift);
}

void Controller::step_shift(const KickStep& st) {
  const BaseState& s = estimator_.state();
  const int leg = st.leg;
  const int other = st.other;
  const Eigen::Matrix3d& R = st.R;
  const double yaw = st.yaw;
  const KickControlOptions& k = options_.kick;
  if (shift_stage_ == 0) {
    if (st.in_phase < shift_time_) return;
    shift_stage_ = 1;
  }
  if (shift_stage_ == 1) {
    const Eigen::Vector3d com = s.position + s.rotation * options_.com_offset;
    const Eigen::Vector2d com_target = shift_to_ + (rot_z(yaw) * options_.com_offset).head<2>();
    const double offset = (com.head<2>() - com_target).norm();
    const double speed = s.velocity.head<2>().norm();
    const bool settled = offset < k.shift_tolerance && speed < k.shift_speed;
    if (!settled && st.in_phase < shift_time_ + k.shift_timeout) return;
    // The swing from the foot at rest, in the kick frame fixed now; the lift push_time on.
    kick_.frame_origin = s.position + s.rotation * options_.hip_offset[leg];
    kick_.frame_yaw = kick_yaw_;
    // The foot lands the hips' width beside the standing foot (whatever the approach's last
    // steps left), landing_x ahead of where it stands under its hip.
    {
      const double width = options_.hip_offset[leg].y() - options_.hip_offset[other].y();
      const Eigen::Vector3d beside = foot_world_[other] + R * Eigen::Vector3d(0.0, width, 0.0);
      const Eigen::Vector3d under = kick_.frame_origin + R * Eigen::Vector3d(k.landing_x, 0.0, 0.0);
      kick_landing_ = beside + R * Eigen::Vector3d((R.transpose() * (under - beside)).x(), 0.0, 0.0);
      kick_landing_.z() = ground_z_[leg];
    }
    kick_plan_t0_ = 0.0;
    if (!plan_kick(0.0, false)) {
      kick_refused_late_ = true;
      kick_late_reason_ = kick_.reason;
      shift_from_ = p_ref_.head<2>();
      shift_to_ = (0.5 * (foot_world_[0] + foot_world_[1]) - rot_z(yaw) * options_.com_offset).head<2>();
      enter_kick_phase(st.now, KickPhase::recover);
      return;
    }
    gait_.set_kick_finish_time(leg, kick_.planned_impact_time);
    gait_.schedule_lift(leg, k.push_time, kick_.planned_swing_time);
    shift_from_ = shift_to_;
    shift_to_ = support_target(k.support_inside);
    shift_stage_ = 2;
    kick_phase_since_ = st.now;
    return;
  }
  // Pushing off: the lift happens in the gait (Algorithm 1's hold ends).
  if (gait_.contact(leg)) return;
  start_yaw_ = yaw_of(foot_rotation_world_[leg]);
  // The strike yaw, kept inside the hip yaw joint's range (the foot turns with hip yaw).
  const double strike = wrap(kick_yaw_ + kick_.decision.strike_yaw);
  const Eigen::Vector2d& range = k.hip_yaw_range[static_cast<size_t>(leg)];
  strike_yaw_ = kick_yaw_ + std::clamp(wrap(strike - kick_yaw_), range(0) + k.yaw_margin,
                                       range(1) - k.yaw_margin);
  kick_.lift_off_time = st.now;
  kick_.swing_elapsed = 0.0;
  enter_kick_phase(st.now, KickPhase::swing);
}

void Controller::step_swing(const KickStep& st) {
  const int leg = st.leg;
  const int other = st.other;
  const double yaw = st.yaw;
  const double t = gait_.phase(leg) == LegPhase::swing ? gait_.leg(leg).elapsed() : 0.0;
  kick_.swing_elapsed = t;
  if (gait_.contact(leg)) {
    // Landed (Algorithm 1's SWING -> STANCE): the CoM goes back between the feet.
    kick_.single_support_time = st.now - kick_.lift_off_time;
    shift_from_ = p_ref_.head<2>();
    shift_to_ = (0.5 * (kick_landing_ + foot_world_[other]) - rot_z(yaw) * options_.com_offset)
                    .head<2>();
    enter_kick_phase(st.now, KickPhase::recover);
    return;
  }
  // Re-plan from the measured state when the foot has drifted from its reference.
  const KickControlOptions& k = options_.kick;
  if (k.replan_error > 0.0 && t - kick_last_plan_ >= k.replan_period &&
      t < kick_.planned_impact_time - k.replan_cutoff &&
      (kick_.striker - kick_.striker_reference).norm() > k.replan_error) {
    if (plan_kick(t, true)) {
      gait_.set_swing_threshold(leg, kick_.planned_swing_time);
      gait_.set_kick_finish_time(leg, kick_.planned_impact_time);
    }
  }
}

void Controller::step_recover(const KickStep& st) {
  if (st.in_phase >= options_.kick.recover_duration + 0.2) {
    if (kick_refused_late_) {
      refuse_kick(kick_late_reason_);
    } else {
      enter_kick_phase(st.now, KickPhase::done);
    }
  }
}

void Controller::step_kick(Command* c) {
  const KickPhase phase = kick_.phase;
  if (phase == KickPhase::idle || phase == KickPhase::done || phase == KickPhase::refused) return;
  KickStep st;
  st.now = tick_ * options_.control_dt;
  st.in_phase = st.now - kick_phase_since_;
  const BaseState& s = estimator_.state();
  st.leg = kick_.leg;
  st.other = 1 - st.leg;
  st.R = rot_z(kick_yaw_);
  // The base's stance target: the kicking hip where the placement puts it.
  const Eigen::Vector3d hip_target = kick_ball_ - st.R * kick_.decision.ball_in_hip;
  Eigen::Vector3d hip_offset = options_.hip_offset[st.leg];
  const Eigen::Vector3d base_target = hip_target - st.R * hip_offset;
  st.error = base_target.head<2>() - s.position.head<2>();
  st.yaw = rpy_from_rotation(s.rotation).z();
  st.yaw_error = wrap(kick_yaw_ - st.yaw);

  c->walk = false;
  c->vx = c->vy = c->yaw_rate = 0.0;
  switch (phase) {
    case KickPhase::approach: step_approach(st, c); break;
    case KickPhase::shift: step_shift(st); break;
    case KickPhase::swing: step_swing(st); break;
    case KickPhase::recover: step_recover(st); break;
    default: break;
  }
}

Eigen::Vector2d Controller::support_target(double inside) const {
  const int leg = kick_.leg;
  const int other = 1 - leg;
  const KickControlOptions& k = options_.kick;
  const Eigen::Matrix3d& Rf = foot_rotation_world_[other];
  // Inside: towards the kicking leg, across the standing foot.
  const double towards = leg == 0 ? 1.0 : -1.0;  // the left leg is at +y of the right foot
  const Eigen::Vector3d target = foot_world_[other] + Rf * Eigen::Vector3d(k.support_x, towards * inside, 0.0);
  const double yaw = rpy_from_rotation(estimator_.state().rotation).z();
  return (target - rot_z(yaw) * options_.com_offset).head<2>();
}

void Controller::kick_references() {
  const KickPhase phase = kick_.phase;
  if (phase != KickPhase::shift && phase != KickPhase::swing && phase != KickPhase::recover) return;
  const double now = tick_ * options_.control_dt;
  const double duration = phase == KickPhase::recover ? options_.kick.recover_duration
                          : shift_stage_ == 2        ? options_.kick.push_time
                                                     : shift_time_;
  const double u = phase == KickPhase::swing ? 1.0 : (now - kick_phase_since_) / duration;
  const Blend b = blend(u);
  p_ref_.head<2>() = shift_from_ + b.s * (shift_to_ - shift_from_);
  yaw_ref_ = kick_yaw_;
}

void Controller::kick_swing_torque(int leg, const Measurements& m, LegVector* tau) {
  const BaseState& s = estimator_.state();
  const LegVector q = leg_joints(m.q, leg);
  const LegVector qd = leg_joints(m.qd, leg);
  const Striker st = striker(leg, qd);
  const double t = gait_.leg(leg).elapsed();
  const double tp = t - kick_plan_t0_;
  const planners::TrajectoryPoint ref = kick_swing_.at(tp);
  const Eigen::Matrix3d Rk = rot_z(kick_.frame_yaw);
  const Eigen::Vector3d p_ref = kick_.frame_origin + Rk * ref.p;
  const Eigen::Vector3d v_ref = Rk * ref.v;
  const Eigen::Vector3d a_ref = Rk * ref.a;

  // Foot yaw: a minimum-jerk turn to the strike yaw by the impact, back to the heading by
  // touchdown; the foot stays level (pitch 0); roll is the line foot's free direction.
  const double t_impact = std::max(kick_.planned_impact_time, 1e-3);
  const double t_end = std::max(kick_.planned_swing_time, t_impact + 1e-3);
  double yaw_ref, yaw_rate, yaw_acc;
  if (t < t_impact) {
    const Blend b = blend(t / t_impact);
    const double d = wrap(strike_yaw_ - start_yaw_);
    yaw_ref = start_yaw_ + b.s * d;
    yaw_rate = b.ds * d / t_impact;
    yaw_acc = b.dds * d / (t_impact * t_impact);
  } else {
    const double span = t_end - t_impact;
    const Blend b = blend((t - t_impact) / span);
    const double d = wrap(kick_yaw_ - strike_yaw_);
    yaw_ref = strike_yaw_ + b.s * d;
    yaw_rate = b.ds * d / span;
    yaw_acc = b.dds * d / (span * span);
  }
  const Eigen::Matrix3d R_ref = rot_z(yaw_ref);
  const Eigen::Matrix3d& R_foot = foot_rotation_world_[leg];
  const Eigen::Vector3d omega_ref(0.0, 0.0, yaw_rate);

  const SwingGains& g = options_.swing_gains;
  const Eigen::Vector3d f = g.kp.cwiseProduct(p_ref - st.p) + g.kd.cwiseProduct(v_ref - st.v);
  Eigen::Vector3d rot_error = so3_log(R_ref * R_foot.transpose());
  Eigen::Vector3d omega_error = omega_ref - foot_omega_world_[leg];
  // The line foot's roll (about its own x axis) is not controlled: hip roll places the foot.
  const Eigen::Vector3d roll_axis = R_foot.col(0);
  rot_error -= roll_axis * roll_axis.dot(rot_error);
  omega_error -= roll_axis * roll_axis.dot(omega_error);
  const Eigen::Vector3d torque_w = g.kr.cwiseProduct(rot_error) + g.kw.cwiseProduct(omega_error);
  const Eigen::Matrix3d Rt = s.rotation.transpose();
  const FootKinematics& fk = feet_[leg];
  LegVector out = st.jacobian.transpose() * (Rt * f) + fk.jacobian.bottomRows<3>().transpose() * (Rt * torque_w) -
                  options_.swing_joint_damping * qd;

  if (options_.kick.feedforward) {
    // The planned acceleration as joint accelerations: the striker's 3 rows, the yaw rate about
    // world z and the pitch rate about the foot's y axis (5 rows for 5 joints), less the
    // velocity-product term J' qd (by a finite difference along qd).
    Eigen::Matrix<double, 5, kLegJoints> task;
    const Eigen::Vector3d z_base = Rt.col(2);
    const Eigen::Vector3d y_foot = fk.rotation.col(1);
    task.topRows<3>() = st.jacobian;
    task.row(3) = z_base.transpose() * fk.jacobian.bottomRows<3>();
    task.row(4) = y_foot.transpose() * fk.jacobian.bottomRows<3>();
    const double h = 1e-4;
    FootKinematics ahead;
    kinematics_.foot(leg, q + h * qd, &ahead);
    const Eigen::Vector3d offset_ahead = ahead.rotation * striker_offset(leg);
    Eigen::Matrix<double, 5, kLegJoints> task_ahead;
    task_ahead.topRows<3>() =
        ahead.jacobian.topRows<3>() - skew(offset_ahead) * ahead.jacobian.bottomRows<3>();
    task_ahead.row(3) = z_base.transpose() * ahead.jacobian.bottomRows<3>();
    task_ahead.row(4) = ahead.rotation.col(1).transpose() * ahead.jacobian.bottomRows<3>();
    const Eigen::Matrix<double, 5, 1> bias = (task_ahead - task) * qd / h;
    Eigen::Matrix<double, 5, 1> acc;
    acc.head<3>() = Rt * a_ref;
    acc(3) = yaw_acc;
    acc(4) = 0.0;
    const Eigen::PartialPivLU<Eigen::Matrix<double, 5, 5>> lu(task);
    const LegVector qdd = lu.solve(acc - bias);
    LegVector ff;
    const Eigen::Vector3d gravity = Rt * Eigen::Vector3d(0.0, 0.0, -9.81);
    if (qdd.allFinite() && std::abs(lu.determinant()) > 1e-9 &&
        kinematics_.inverse_dynamics(leg, q, qd, qdd, gravity, &ff)) {
      out += ff + options_.kick.joint_armature * qdd;
    }
  }
  *tau = out;
  kick_.striker = st.p;
  kick_.striker_velocity = st.v;
  kick_.striker_reference = p_ref;
  kick_.striker_reference_velocity = v_ref;
}

}  // namespace stoft::control
