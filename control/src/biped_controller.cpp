#include "stoft/control/biped_controller.h"

#include <algorithm>

namespace stoft::control {

void BipedLegKinematics::foot(int leg, const LegVector& q, FootKinematics* out) const {
  model::FootPose pose;
  k_.foot_pose_and_jacobian(static_cast<model::Side>(leg), q, &pose, &out->jacobian);
  out->position = pose.position;
  out->rotation = pose.rotation;
}

bool BipedLegKinematics::inverse_dynamics(int leg, const LegVector& q, const LegVector& qd,
                                          const LegVector& qdd, const Eigen::Vector3d& gravity,
                                          LegVector* tau) const {
  if (!dynamics_) return false;
  *tau = dynamics_->inverse_dynamics(static_cast<model::Side>(leg), q, qd, qdd, gravity);
  return true;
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
  for (int i = 0; i < kLegCount; ++i) {
    const model::JointRanges& r = kinematics.ranges(static_cast<model::Side>(i));
    c.kick.hip_yaw_range[static_cast<size_t>(i)] =
        Eigen::Vector2d(r.lower(static_cast<int>(model::LegJointId::hip_yaw)),
                        r.upper(static_cast<int>(model::LegJointId::hip_yaw)));
  }
  c.leg_geometry = kinematics.geometry();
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
  c.com_offset = srb->com;
  return true;
}

std::unique_ptr<BipedController> BipedController::create(const model::BipedKinematics& kinematics,
                                                         const BipedControllerOptions& options,
                                                         const Eigen::Vector3d& com_offset,
                                                         std::string* why,
                                                         const model::LegDynamics* dynamics) {
  if (!options.validate(why)) return nullptr;
  std::unique_ptr<BipedController> out(new BipedController());
  out->kinematics_ = std::make_unique<BipedLegKinematics>(kinematics, dynamics);
  SrbMpcPlannerOptions planner;
  planner.mpc = options.mpc;
  planner.com_offset = com_offset;
  out->planner_ = std::make_unique<SrbMpcPlanner>(planner);
  out->controller_ = std::make_unique<Controller>(options.controller, *out->kinematics_,
                                                  *out->planner_);
  return out;
}

}  // namespace stoft::control
