#include "stoft/control/controller.h"

#include <algorithm>
#include <cmath>

#include "stoft/control/so3.h"
#include "stoft/model/fail.h"

namespace stoft::control {
namespace {

bool finite_positive(const Eigen::Vector3d& v) { return v.allFinite() && (v.array() > 0.0).all(); }

}  // namespace

bool ControllerOptions::validate(std::string* why) const {
  if (!std::isfinite(control_dt) || control_dt <= 0.0 || control_dt > 0.01) {
    return fail(why, "control_dt: must be in (0, 0.01] s");
  }
  if (mpc_every < 1 || mpc_every > 100) return fail(why, "mpc_every: must be in [1, 100]");
  if (mpc_horizon < 1 || mpc_horizon > kMaxHorizon) {
    return fail(why, "mpc_horizon: must be in [1, 32]");
  }
  if (!std::isfinite(mpc_knot_dt) || mpc_knot_dt < control_dt || mpc_knot_dt > 0.2) {
    return fail(why, "mpc_knot_dt: must be in [control_dt, 0.2] s");
  }
  if (!gait.validate(why) || !foothold.validate(why) || !estimator.validate(why)) return false;
  if (!std::isfinite(balance_step_speed) || balance_step_speed < 0.0) {
    return fail(why, "balance_step_speed: must be finite and >= 0 m/s");
  }
  if (!std::isfinite(swing_height) || swing_height < 0.0 || swing_height > 0.4) {
    return fail(why, "swing_height: must be in [0, 0.4] m");
  }
  if (!finite_positive(swing_gains.kp) || !finite_positive(swing_gains.kd) ||
      !swing_gains.kr.allFinite() || (swing_gains.kr.array() < 0.0).any() ||
      !swing_gains.kw.allFinite() || (swing_gains.kw.array() < 0.0).any()) {
    return fail(why, "swing_gains: kp, kd must be finite and > 0, kr, kw finite and >= 0");
  }
  for (const auto& h : hip_offset) {
    if (!h.allFinite()) return fail(why, "hip_offset: must be finite");
  }
  if (!torque_limit.allFinite() || (torque_limit.array() <= 0.0).any()) {
    return fail(why, "torque_limit: must be finite and > 0");
  }
  if (!std::isfinite(swing_joint_damping) || swing_joint_damping < 0.0) {
    return fail(why, "swing_joint_damping: must be finite and >= 0");
  }
  if (!std::isfinite(base_height) || base_height > 2.0) {
    return fail(why, "base_height: must be finite and <= 2 m (<= 0: take it at reset)");
  }
  if (!std::isfinite(max_position_error) || max_position_error <= 0.0) {
    return fail(why, "max_position_error: must be finite and > 0");
  }
  if (!std::isfinite(max_vx) || max_vx < 0.0 || !std::isfinite(max_vy) || max_vy < 0.0 ||
      !std::isfinite(max_yaw_rate) || max_yaw_rate < 0.0) {
    return fail(why, "max_vx, max_vy, max_yaw_rate: must be finite and >= 0");
  }
  if (!com_offset.allFinite()) return fail(why, "com_offset: must be finite");
  std::string sub;
  if (!kick.validate(&sub)) {
    if (why) *why = "kick." + sub;
    return false;
  }
  return true;
}

Controller::Controller(const ControllerOptions& options, const LegKinematics& kinematics,
                       WrenchPlanner& planner)
    : options_(options),
      kinematics_(kinematics),
      planner_(planner),
      gait_(options.gait),
      estimator_(options.estimator),
      swing_{SwingTrajectory(options.swing_planner), SwingTrajectory(options.swing_planner)},
      kick_planner_(planners::make_kick_planner(options.kick.planner, options.kick.chain, nullptr)) {}

void Controller::reset(const Measurements& m, const BaseState& initial) {
  for (int i = 0; i < kLegCount; ++i) kinematics_.foot(i, leg_joints(m.q, i), &feet_[i]);
  estimator_.reset(initial, feet_);
  gait_ = Gait(options_.gait);
  gait_.reset(0);
  const double yaw = rpy_from_rotation(initial.rotation).z();
  for (int i = 0; i < kLegCount; ++i) {
    foot_world_[i] = initial.position + initial.rotation * feet_[i].position;
    foot_rotation_world_[i] = initial.rotation * feet_[i].rotation;
    ground_z_[i] = foot_world_[i].z();
    // The foot's standing orientation in the heading frame, for the touchdown targets.
    nominal_foot_rotation_[i] = rot_z(yaw).transpose() * foot_rotation_world_[i];
    report_.wrench[i].setZero();
  }
  result_ = WrenchResult{};
  mpc_requested_ = wrenches_handed_over_ = false;
  p_ref_ = initial.position;
  height_ = options_.base_height > 0.0 ? options_.base_height : initial.position.z();
  p_ref_.z() = height_;
  yaw_ref_ = yaw;
  tick_ = 0;
  command_ = Command{};
  kick_ = KickReport{};
  last_kick_id_ = 0;
  kick_refused_late_ = false;
}

Eigen::Matrix3d Controller::foot_target_rotation(int leg, double time_ahead) const {
  const double yaw = rpy_from_rotation(estimator_.state().rotation).z();
  return rot_z(yaw + command_.yaw_rate * time_ahead) * nominal_foot_rotation_[leg];
}

Eigen::Vector3d Controller::foothold(int leg, double time_to_touchdown) const {
  const BaseState& s = estimator_.state();
  const double yaw = rpy_from_rotation(s.rotation).z();
  const double yaw_td = yaw + command_.yaw_rate * time_to_touchdown;
  Eigen::Vector3d v = s.velocity;
  v.z() = 0.0;
  const Eigen::Vector3d base_td = s.position + v * time_to_touchdown;
  Eigen::Vector3d hip_offset = options_.hip_offset[leg];
  hip_offset.z() = 0.0;
  const Eigen::Vector3d hip_td = base_td + rot_z(yaw_td) * hip_offset;
  const Eigen::Vector3d v_des =
      rot_z(yaw) * Eigen::Vector3d(command_.vx, command_.vy, 0.0);
  const double contact_time = options_.gait.stance_duration + options_.gait.stance_hold_duration;
  const double side = leg == 0 ? 1.0 : -1.0;
  Eigen::Vector3d p = raibert_foothold(options_.foothold, hip_td, base_td, yaw_td, side, v, v_des,
                                       contact_time);
  p.z() = ground_z_[leg];
  return p;
}

void Controller::start_swing(int leg) {
  const double duration = gait_.leg(leg).swing_threshold();
  swing_[leg].start(foot_world_[leg], foot_rotation_world_[leg], foothold(leg, duration),
                    foot_target_rotation(leg, duration), duration, options_.swing_height);
}

void Controller::plan_wrenches() {
  request_.state = estimator_.state();
  request_.position = p_ref_;
  request_.yaw = yaw_ref_;
  const double yaw = rpy_from_rotation(request_.state.rotation).z();
  request_.velocity = rot_z(yaw) * Eigen::Vector3d(command_.vx, command_.vy, 0.0);
  request_.yaw_rate = command_.yaw_rate;
  const double cycle = options_.gait.swing_duration + options_.gait.stance_duration +
                       options_.gait.stance_hold_duration;
  for (int i = 0; i < kLegCount; ++i) {
    request_.foot_position[i] = foot_world_[i];
    request_.foot_rotation[i] = foot_rotation_world_[i];
    if (gait_.contact(i)) {
      // A standing leg that lifts within the horizon lands about one leg cycle of the commanded
      // motion further on.
      request_.next_foothold[i] = foot_world_[i] + request_.velocity * cycle;
    } else if (kick_.phase == KickPhase::swing && i == kick_.leg) {
      request_.next_foothold[i] = kick_landing_;
    } else {
      request_.next_foothold[i] = swing_[i].foothold();
    }
    request_.next_foothold_known[i] = true;
  }
  request_.knot_dt = options_.mpc_knot_dt;
  gait_.predict(options_.mpc_horizon, options_.mpc_knot_dt, options_.control_dt,
                &request_.schedule);
  if (options_.external_mpc) {
    mpc_requested_ = true;
    return;
  }
  WrenchResult result;
  const bool ok = planner_.plan(request_, &result);
  report_.mpc_solved = true;
  report_.mpc_ok = ok;
  report_.mpc_solve_us = result.solve_us;
  // A failed solve keeps the last wrenches: better than dropping the robot for 10 ms.
  if (ok) result_ = result;
}

void Controller::set_wrenches(const WrenchResult& result) {
  wrenches_handed_over_ = true;
  report_.mpc_ok = result.ok;
  report_.mpc_solve_us = result.solve_us;
  if (result.ok) result_ = result;
}

Command Controller::clip_command(const Command& command) {
  Command c = command;
  c.vx = std::clamp(command.vx, -options_.max_vx, options_.max_vx);
  c.vy = std::clamp(command.vy, -options_.max_vy, options_.max_vy);
  c.yaw_rate = std::clamp(command.yaw_rate, -options_.max_yaw_rate, options_.max_yaw_rate);
  report_.command_clipped = c.vx != command.vx || c.vy != command.vy ||
                            c.yaw_rate != command.yaw_rate;
  return c;
}

void Controller::update_feet(const Measurements& m, const BaseState* truth) {
  std::array<bool, kLegCount> contact{};
  for (int i = 0; i < kLegCount; ++i) {
    kinematics_.foot(i, leg_joints(m.q, i), &feet_[i]);
    contact[i] = gait_.contact(i);
  }
  estimator_.update(m, feet_, contact, options_.control_dt, truth);
  const BaseState& s = estimator_.state();
  for (int i = 0; i < kLegCount; ++i) {
    const Eigen::Vector3d r = s.rotation * feet_[i].position;
    foot_world_[i] = s.position + r;
    foot_rotation_world_[i] = s.rotation * feet_[i].rotation;
    const auto qd = m.qd.segment<kLegJoints>(kLegJoints * i);
    foot_velocity_world_[i] =
        s.velocity + s.angular_velocity.cross(r) + s.rotation * (feet_[i].jacobian.topRows<3>() * qd);
    foot_omega_world_[i] = s.angular_velocity + s.rotation * (feet_[i].jacobian.bottomRows<3>() * qd);
  }
}

void Controller::advance_references(const Command& c, const BaseState& s) {
  const double dt = options_.control_dt;
  const double yaw = rpy_from_rotation(s.rotation).z();
  p_ref_ += rot_z(yaw) * Eigen::Vector3d(c.vx, c.vy, 0.0) * dt;
  yaw_ref_ += c.yaw_rate * dt;
  Eigen::Vector2d e = p_ref_.head<2>() - s.position.head<2>();
  if (e.norm() > options_.max_position_error) e *= options_.max_position_error / e.norm();
  p_ref_.head<2>() = s.position.head<2>() + e;
  p_ref_.z() = height_;
  const double yaw_error = std::remainder(yaw_ref_ - yaw, 2.0 * M_PI);
  yaw_ref_ = yaw + std::clamp(yaw_error, -0.3, 0.3);
  kick_references();
}

void Controller::swing_leg_torque(int i, const Measurements& m, const Eigen::Matrix3d& Rt,
                                  bool mpc_tick, JointVector* tau) {
  const double t = gait_.leg(i).elapsed();
  if (mpc_tick) {
    const double remaining = std::max(0.0, swing_[i].duration() - t);
    swing_[i].retarget(foothold(i, remaining), foot_target_rotation(i, remaining), t);
  }
  const SwingReference ref = swing_[i].sample(t);
  const SwingGains& g = options_.swing_gains;
  const Eigen::Vector3d f = g.kp.cwiseProduct(ref.p - foot_world_[i]) +
                            g.kd.cwiseProduct(ref.v - foot_velocity_world_[i]);
  const Eigen::Vector3d rot_error =
      so3_log(ref.R * foot_rotation_world_[i].transpose());
  const Eigen::Vector3d torque_w = g.kr.cwiseProduct(rot_error) +
                                   g.kw.cwiseProduct(ref.omega - foot_omega_world_[i]);
  Wrench u_base;
  u_base.head<3>() = Rt * f;
  u_base.tail<3>() = Rt * torque_w;
  tau->segment<kLegJoints>(kLegJoints * i) =
      feet_[i].jacobian.transpose() * u_base -
      options_.swing_joint_damping * m.qd.segment<kLegJoints>(kLegJoints * i);
  report_.wrench[i].setZero();
  report_.foot_reference[i] = ref.p;
}

void Controller::leg_torques(const Measurements& m, const BaseState& s, bool mpc_tick,
                             JointVector* tau) {
  for (int i = 0; i < kLegCount; ++i) {
    const Eigen::Matrix3d Rt = s.rotation.transpose();
    if (gait_.contact(i)) {
      const Wrench& u = result_.wrench[i];
      Wrench u_base;
      u_base.head<3>() = Rt * u.head<3>();
      u_base.tail<3>() = Rt * u.tail<3>();
      tau->segment<kLegJoints>(kLegJoints * i) = -feet_[i].jacobian.transpose() * u_base;
      report_.wrench[i] = u;
      report_.foot_reference[i] = foot_world_[i];
    } else if (kick_.phase == KickPhase::swing && i == kick_.leg) {
      LegVector leg_tau;
      kick_swing_torque(i, m, &leg_tau);
      tau->segment<kLegJoints>(kLegJoints * i) = leg_tau;
      report_.wrench[i].setZero();
      report_.foot_reference[i] = kick_.striker_reference;
    } else {
      swing_leg_torque(i, m, Rt, mpc_tick, tau);
    }
  }
}

void Controller::limit_torques(JointVector* tau) {
  report_.torque_unclipped = *tau;
  report_.clipped = false;
  for (int j = 0; j < kJoints; ++j) {
    const double limit = options_.torque_limit(j % kLegJoints);
    if (std::abs((*tau)(j)) > limit) {
      (*tau)(j) = std::clamp((*tau)(j), -limit, limit);
      report_.clipped = true;
    }
    // Nothing non-finite reaches a motor.
    if (!std::isfinite((*tau)(j))) (*tau)(j) = 0.0;
  }
}

void Controller::finish_report(const Measurements& m, const BaseState& s) {
  for (int i = 0; i < kLegCount; ++i) {
    report_.phase[i] = gait_.phase(i);
    report_.foot_position[i] = foot_world_[i];
  }
  report_.estimate = s;
  if (kick_.leg >= 0 && kick_.phase != KickPhase::swing) {
    const Striker st = striker(kick_.leg, m.qd.segment<kLegJoints>(kLegJoints * kick_.leg));
    kick_.striker = kick_.striker_reference = st.p;
    kick_.striker_velocity = st.v;
    kick_.striker_reference_velocity.setZero();
  }
  report_.kick = kick_;
  report_.position_reference = p_ref_;
  report_.yaw_reference = yaw_ref_;
}

void Controller::balance_step(Command* c) {
  // Standing: no walk command and no kick under way (its recovery stands on both feet by design).
  const bool standing = !c->walk && (kick_.phase == KickPhase::idle || kick_.phase == KickPhase::done ||
                                     kick_.phase == KickPhase::refused);
  if (!standing || options_.balance_step_speed <= 0.0) {
    balance_stepping_ = false;
    return;
  }
  const double speed = estimator_.state().velocity.head<2>().norm();
  if (speed > options_.balance_step_speed) balance_stepping_ = true;
  // Back to standing once slow, with both feet down (the gait finishes a swing under way).
  if (balance_stepping_ && speed < 0.5 * options_.balance_step_speed) balance_stepping_ = false;
  if (balance_stepping_) c->walk = true;
}

void Controller::update(const Measurements& m, const BaseState* truth, const Command& command,
                        JointVector* torque) {
  report_.mpc_solved = wrenches_handed_over_;
  wrenches_handed_over_ = false;
  mpc_requested_ = false;

  // Command, clipped to what the gait can do.
  Command c = clip_command(command);
  measurements_ = &m;
  if (command.kick.requested() && command.kick.id != last_kick_id_) {
    last_kick_id_ = command.kick.id;
    begin_kick(command.kick);
  }
  step_kick(&c);
  balance_step(&c);
  if (!c.walk) c.vx = c.vy = c.yaw_rate = 0.0;
  command_ = c;
  report_.command = c;

  // Kinematics and the state estimate at the measured joints.
  update_feet(m, truth);
  const BaseState& s = estimator_.state();

  // Gait (Algorithm 1) and new swings.
  gait_.set_walking(c.walk);
  const unsigned changed = gait_.step(options_.control_dt);
  for (int i = 0; i < kLegCount; ++i) {
    const bool kick_leg = kick_.phase == KickPhase::swing && i == kick_.leg;
    if ((changed >> i & 1u) && gait_.phase(i) == LegPhase::swing && !kick_leg) start_swing(i);
  }

  // References: integrated from the command, never more than max_position_error ahead.
  advance_references(c, s);

  const bool mpc_tick = tick_ % options_.mpc_every == 0;
  if (mpc_tick || changed != 0 || kick_lifted_) plan_wrenches();
  kick_lifted_ = false;

  // Torques per leg, within the actuator limits.
  JointVector tau = JointVector::Zero();
  leg_torques(m, s, mpc_tick, &tau);
  limit_torques(&tau);
  *torque = tau;

  finish_report(m, s);
  ++tick_;
  measurements_ = nullptr;
}

}  // namespace stoft::control
