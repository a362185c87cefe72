#include "stoft/control/biped_controller.h"

#include <algorithm>

namespace stoft::control {

void BipedLegKinematics::foot(int leg, const LegVector& q, FootKinematics* out) const {
  model::FootPose pose;
  k_.foot_pose_and_jacobian(static_cast<model::Side>(leg), q, &pose, &out->jacobian);
  out->position = pose.position;
  out->rotation = pose.rotation;
}

SrbMpcPlanner::SrbMpcPlanner(const SrbMpcOptions& options, const Eigen::Vector3d& com_offset)
    : mpc_(options), com_offset_(com_offset) {}

bool SrbMpcPlanner::plan(const WrenchRequest& request, WrenchResult* result) {
  const BaseState& s = request.state;
  const Eigen::Vector3d c = s.rotation * com_offset_;
  const SrbState state = make_srb_state(s.rotation, s.position + c, s.angular_velocity,
                                        s.velocity + s.angular_velocity.cross(c));
  SrbReference reference;
  // The CoM offset at the reference attitude (upright, reference yaw).
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(request.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  reference.position = request.position + Rz * com_offset_;
  reference.position.z() = request.position.z() + com_offset_.z();
  reference.yaw = request.yaw;
  reference.velocity = request.velocity;
  reference.yaw_rate = request.yaw_rate;

  const int n = mpc_.options().horizon;
  std::array<bool, kLegCount> lifted{false, false};
  for (int k = 0; k < n; ++k) {
    const int kk = std::min(k, request.schedule.knots - 1);
    for (int i = 0; i < kLegCount; ++i) {
      const bool stance = kk >= 0 && request.schedule.contact[kk][i];
      if (!stance) lifted[i] = true;
      MpcFoot& foot = knots_[k].foot[i];
      foot.stance = stance;
      // A foot standing since knot 0 stays where it is; one that lands later stands at its
      // next foothold.
      const bool here = stance && !lifted[i];
      foot.position = here ? request.foot_position[i] : request.next_foothold[i];
      foot.rotation = request.foot_rotation[i];
    }
  }
  const bool ok = mpc_.update(state, reference, std::span<const MpcKnot>(knots_.data(), n));
  const SrbMpcResult& r = mpc_.result();
  for (int i = 0; i < kLegCount; ++i) {
    result->wrench[i].head<3>() = r.force[i];
    result->wrench[i].tail<3>() = r.moment[i];
  }
  result->ok = ok;
  result->solve_us = r.qp_solve_us;
  return ok;
}

bool BipedControllerOptions::validate(std::string* why) const {
  if (!controller.validate(why)) return false;
  if (!mpc.validate(why)) {
    if (why) *why = "mpc." + *why;
    return false;
  }
  return true;
}

bool configure_for_biped(const model::RobotDescription& description,
                         const model::BipedKinematics& kinematics, const model::JointVector& stance,
                         BipedControllerOptions* options, Eigen::Vector3d* com_offset,
                         std::string* why) {
  const auto srb = model::srb_parameters(description, stance, why);
  if (!srb) return false;
  ControllerOptions& c = options->controller;
  for (int i = 0; i < kLegCount; ++i) {
    c.hip_offset[i] = kinematics.hip_position(static_cast<model::Side>(i));
  }
  const model::JointRanges& ranges = kinematics.ranges(model::Side::left);
  c.torque_limit = ranges.effort;
  SrbMpcOptions& m = options->mpc;
  m.mass = srb->mass;
  m.inertia = srb->inertia;
  m.horizon = c.mpc_horizon;
  m.dt = c.mpc_knot_dt;
  // The centre of pressure is kept off the very edges (80 % of the sole): at the edge the foot
  // starts to tip, which the flat-contact model does not see.
  m.toe_length = 0.8 * kinematics.geometry().toe_length;
  m.heel_length = 0.8 * kinematics.geometry().heel_length;
  *com_offset = srb->com;
  return true;
}

std::unique_ptr<BipedController> BipedController::create(const model::BipedKinematics& kinematics,
                                                         const BipedControllerOptions& options,
                                                         const Eigen::Vector3d& com_offset,
                                                         std::string* why) {
  if (!options.validate(why)) return nullptr;
  std::unique_ptr<BipedController> out(new BipedController());
  out->kinematics_ = std::make_unique<BipedLegKinematics>(kinematics);
  out->planner_ = std::make_unique<SrbMpcPlanner>(options.mpc, com_offset);
  out->controller_ = std::make_unique<Controller>(options.controller, *out->kinematics_,
                                                  *out->planner_);
  return out;
}

}  // namespace stoft::control
