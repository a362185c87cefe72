#include "stoft/sim/biped.h"

#include <cmath>
#include <sstream>

#include "mjcf_text.h"
#include "stoft/model/camera.h"

namespace stoft::sim {
namespace {

using model::CollisionShape;
using model::Joint;
using model::JointType;
using model::Link;
using model::RobotDescription;
using model::ShapeType;

using mjcf::fail;
using mjcf::num;
using mjcf::vec;

std::string quat(const Eigen::Matrix3d& r) {
  const Eigen::Quaterniond q(r);
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}

std::string pose_attributes(const Eigen::Isometry3d& t) {
  return "pos=\"" + vec(t.translation()) + "\" quat=\"" + quat(t.linear()) + "\"";
}

// Robot geoms collide with the world (ground, later a ball and a goal) but not with each other:
// the legs' simple shapes overlap at the joints, and the real robot's limits keep its links
// apart. MuJoCo pairs two geoms when (contype1 & conaffinity2) | (contype2 & conaffinity1).
constexpr const char* kRobotContact = "contype=\"1\" conaffinity=\"0\" condim=\"3\"";
constexpr const char* kWorldContact = "contype=\"1\" conaffinity=\"1\" condim=\"3\"";

void write_geoms(const Link& link, const BipedSceneSpec& spec, std::ostringstream& x,
                 const std::string& indent) {
  for (std::size_t i = 0; i < link.collisions.size(); ++i) {
    const CollisionShape& s = link.collisions[i];
    x << indent << "<geom name=\"" << link.name << "_" << i << "\" ";
    switch (s.type) {
      case ShapeType::box:
        x << "type=\"box\" size=\"" << vec(0.5 * s.size) << "\" ";
        break;
      case ShapeType::cylinder:
        x << "type=\"cylinder\" size=\"" << num(s.size(0)) << " " << num(0.5 * s.size(1))
          << "\" ";
        break;
      case ShapeType::sphere:
        x << "type=\"sphere\" size=\"" << num(s.size(0)) << "\" ";
        break;
    }
    // Collision geoms carry no mass: the URDF's <inertial> is the body's inertia.
    x << pose_attributes(s.origin) << " mass=\"0\" " << kRobotContact << " friction=\""
      << num(spec.ground_friction) << " 0.005 0.0001\" solref=\"" << num(spec.contact_timeconst)
      << " 1\" rgba=\"0.6 0.6 0.65 1\"/>\n";
  }
}

// Touch sensor volume of a foot: a box around its sole line, toe to heel, reaching a sphere
// radius beyond it (MuJoCo counts the contacts whose point lies inside the site).
void write_touch_site(const model::LegGeometry& g, const char* side, std::ostringstream& x,
                      const std::string& indent) {
  const double r = g.foot_radius;
  x << indent << "<site name=\"" << side << "_touch\" type=\"box\" pos=\""
    << num(0.5 * (g.toe_length - g.heel_length)) << " 0 " << num(-g.ankle_height)
    << "\" size=\"" << num(0.5 * (g.toe_length + g.heel_length) + r) << " " << num(2.0 * r)
    << " " << num(r) << "\" rgba=\"0.9 0.4 0.2 0.2\"/>\n";
}

void write_body(const RobotDescription& robot, const model::LegGeometry& g, int link_index,
                const BipedSceneSpec& spec, std::ostringstream& x, const std::string& indent) {
  const Link& link = robot.links()[link_index];
  const model::Inertial& in = link.inertial;
  const Eigen::Matrix3d& i = in.inertia;
  x << indent << "<inertial pos=\"" << vec(in.com) << "\" mass=\"" << num(in.mass)
    << "\" fullinertia=\"" << num(i(0, 0)) << " " << num(i(1, 1)) << " " << num(i(2, 2)) << " "
    << num(i(0, 1)) << " " << num(i(0, 2)) << " " << num(i(1, 2)) << "\"/>\n";
  write_geoms(link, spec, x, indent);
  for (const model::Side side : {model::Side::left, model::Side::right}) {
    if (link.name != model::foot_link_name(side)) continue;
    const char* name = side == model::Side::left ? "left" : "right";
    write_touch_site(g, name, x, indent);
    if (spec.striker_radius <= 0.0) continue;
    Eigen::Isometry3d sole = Eigen::Isometry3d::Identity();
    for (const int j : link.child_joints) {
      const Joint& joint = robot.joints()[j];
      if (robot.links()[joint.child_link].name == model::sole_link_name(side)) sole = joint.origin;
    }
    const double mirror = side == model::Side::left ? -1.0 : 1.0;
    const struct {
      const char* kind;
      Eigen::Vector3d centre;
    } strikers[] = {{"toe", spec.toe_striker}, {"inside", spec.inside_striker}};
    for (const auto& st : strikers) {
      const Eigen::Vector3d c(st.centre.x(), mirror * st.centre.y(), st.centre.z());
      x << indent << "<geom name=\"" << name << "_" << st.kind << "_striker\" type=\"sphere\" size=\""
        << num(spec.striker_radius) << "\" pos=\"" << vec(sole * c)
        << "\" mass=\"0\" contype=\"0\" conaffinity=\"0\" rgba=\"0.85 0.3 0.2 0.5\"/>\n";
    }
  }
  for (const int j : link.child_joints) {
    const Joint& joint = robot.joints()[j];
    const Link& child = robot.links()[joint.child_link];
    if (joint.type == JointType::fixed && child.inertial.mass <= 0.0 && child.collisions.empty() &&
        child.child_joints.empty()) {
      // A massless frame (IMU, sole): a site, which is all MuJoCo needs to read its pose.
      x << indent << "<site name=\"" << child.name << "\" " << pose_attributes(joint.origin)
        << " size=\"0.01\"/>\n";
      for (const model::CameraConfig& camera : model::robot_cameras()) {
        if (camera.link != child.name) continue;
        // MuJoCo's camera looks along its -z with y up: x = -link y, y = link z.
        const Eigen::Matrix3d r = joint.origin.linear();
        x << indent << "<camera name=\"" << camera.name << "\" pos=\""
          << vec(joint.origin.translation()) << "\" xyaxes=\"" << vec(-r.col(1)) << " "
          << vec(r.col(2)) << "\" fovy=\"" << num(camera.intrinsics.fovy_deg) << "\"/>\n";
      }
      continue;
    }
    x << indent << "<body name=\"" << child.name << "\" " << pose_attributes(joint.origin)
      << ">\n";
    const std::string inner = indent + "  ";
    if (joint.type == JointType::revolute) {
      x << inner << "<joint name=\"" << joint.name << "\" type=\"hinge\" axis=\""
        << vec(joint.axis) << "\" limited=\"true\" range=\"" << num(joint.limits.lower) << " "
        << num(joint.limits.upper) << "\" damping=\"" << num(joint.damping)
        << "\" frictionloss=\"" << num(joint.friction) << "\" armature=\""
        << num(spec.joint_armature) << "\"/>\n";
    }
    write_body(robot, g, joint.child_link, spec, x, inner);
    x << indent << "</body>\n";
  }
}

}  // namespace

bool BipedSceneSpec::validate(std::string* why) const {
  if (urdf_path.empty()) return fail(why, "urdf_path must not be empty");
  if (!(timestep > 0.0) || timestep > 0.002) {
    return fail(why, "timestep must be in (0, 0.002] s (physics at 500 Hz or finer)");
  }
  if (!(ground_friction > 0.0) || !std::isfinite(ground_friction)) {
    return fail(why, "ground_friction must be > 0");
  }
  if (!(contact_timeconst >= 2.0 * timestep) || !std::isfinite(contact_timeconst)) {
    return fail(why, "contact_timeconst must be >= 2 timesteps (MuJoCo's stability bound)");
  }
  if (!(joint_armature >= 0.0) || !std::isfinite(joint_armature)) {
    return fail(why, "joint_armature must be >= 0");
  }
  if (!(stand_hip_height > 0.0) || !std::isfinite(stand_hip_height)) {
    return fail(why, "stand_hip_height must be > 0");
  }
  if (!(striker_radius >= 0.0) || !std::isfinite(striker_radius) || !toe_striker.allFinite() ||
      !inside_striker.allFinite()) {
    return fail(why, "striker_radius must be >= 0 and the striker centres finite");
  }
  return true;
}

std::optional<std::string> biped_mjcf(const RobotDescription& robot, const BipedSceneSpec& spec,
                                      std::string* why) {
  const std::optional<model::BipedKinematics> k = model::BipedKinematics::create(robot, why);
  if (!k) return std::nullopt;
  const model::LegGeometry& g = k->geometry();

  std::ostringstream x;
  x << "<mujoco model=\"" << robot.name() << "\">\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
    // Euler: MuJoCo integrates joint damping implicitly in it, and its split step
    // (mj_step1/mj_step2) is what BipedSim runs.
    << "  <option timestep=\"" << num(spec.timestep) << "\" integrator=\"Euler\" gravity=\"0 0 "
    << "-9.81\"/>\n"
    << "  <visual><global offwidth=\"640\" offheight=\"480\"/></visual>\n"
    << "  <worldbody>\n"
    << "    <light name=\"sun\" directional=\"true\" pos=\"0 0 5\" dir=\"0 0 -1\"/>\n"
    << "    <geom name=\"" << kBipedGround << "\" type=\"plane\" size=\"0 0 1\" " << kWorldContact
    << " friction=\"" << num(spec.ground_friction) << " 0.005 0.0001\" solref=\""
    << num(spec.contact_timeconst) << " 1\" rgba=\"0.3 0.5 0.3 1\"/>\n";
  // The trunk starts with straight legs just touching the ground (mj_resetData's state).
  const double straight = g.thigh_length + g.shank_length + g.ankle_height;
  x << "    <body name=\"" << robot.links()[0].name << "\" pos=\"0 0 " << num(straight) << "\">\n"
    << "      <freejoint name=\"" << kBipedFreeJoint << "\"/>\n";
  write_body(robot, g, 0, spec, x, "      ");
  x << "    </body>\n" << spec.world_extras << "\n  </worldbody>\n";
  if (!spec.contact_extras.empty()) x << "  <contact>\n" << spec.contact_extras << "  </contact>\n";

  x << "  <actuator>\n";
  for (int s = 0; s < model::kBipedDofs; ++s) {
    const Joint& j = robot.joints()[robot.joint_index(model::joint_name(s))];
    x << "    <motor name=\"" << j.name << "\" joint=\"" << j.name
      << "\" gear=\"1\" ctrllimited=\"true\" ctrlrange=\"" << num(-j.limits.effort) << " "
      << num(j.limits.effort) << "\"/>\n";
  }
  x << "  </actuator>\n  <sensor>\n"
    << "    <framequat name=\"" << kImuQuatSensor << "\" objtype=\"site\" objname=\""
    << model::kImuLink << "\"/>\n"
    << "    <gyro name=\"" << kImuGyroSensor << "\" site=\"" << model::kImuLink << "\"/>\n"
    << "    <accelerometer name=\"" << kImuAccelSensor << "\" site=\"" << model::kImuLink
    << "\"/>\n";
  for (int s = 0; s < model::kBipedDofs; ++s) {
    x << "    <jointpos name=\"" << model::joint_name(s) << "_pos\" joint=\""
      << model::joint_name(s) << "\"/>\n";
  }
  for (int s = 0; s < model::kBipedDofs; ++s) {
    x << "    <jointvel name=\"" << model::joint_name(s) << "_vel\" joint=\""
      << model::joint_name(s) << "\"/>\n";
  }
  for (const model::Side side : {model::Side::left, model::Side::right}) {
    const char* name = side == model::Side::left ? "left" : "right";
    x << "    <touch name=\"" << name << "_touch\" site=\"" << name << "_touch\"/>\n";
  }
  x << "  </sensor>\n";

  // The "stand" keyframe: set_standing_pose(stand_hip_height) as a qpos.
  const model::JointVector q = model::standing_pose(g, spec.stand_hip_height);
  x << "  <keyframe>\n    <key name=\"" << kBipedStandKey << "\" qpos=\"0 0 "
    << num(spec.stand_hip_height) << " 1 0 0 0";
  for (int s = 0; s < model::kBipedDofs; ++s) x << " " << num(q(s));
  if (!spec.keyframe_extras.empty()) x << " " << spec.keyframe_extras;
  x << "\"/>\n  </keyframe>\n</mujoco>\n";
  return x.str();
}

}  // namespace stoft::sim

namespace stoft::sim {

std::optional<BipedSim> BipedSim::create(const BipedSceneSpec& spec, std::string* why) {
  if (!spec.validate(why)) return std::nullopt;
  const std::optional<model::RobotDescription> robot =
      model::RobotDescription::load_file(spec.urdf_path, why);
  if (!robot) return std::nullopt;
  return create(*robot, spec, why);
}

std::optional<BipedSim> BipedSim::create(const model::RobotDescription& robot,
                                         const BipedSceneSpec& spec, std::string* why,
                                         MjcfCompiler* compiler) {
  if (!spec.validate(why)) return std::nullopt;
  std::optional<model::BipedKinematics> kinematics = model::BipedKinematics::create(robot, why);
  if (!kinematics) return std::nullopt;
  std::optional<std::string> xml = biped_mjcf(robot, spec, why);
  if (!xml) return std::nullopt;

  BipedSim sim;
  sim.kinematics_ = *kinematics;
  sim.mjcf_ = std::move(*xml);
  sim.model_ = compiler ? compiler->compile(sim.mjcf_, why) : compile_mjcf(sim.mjcf_, why);
  if (!sim.model_) {
    if (why) *why = robot.source() + ": " + *why;
    return std::nullopt;
  }
  sim.data_ = make_data(*sim.model_);
  if (!sim.data_) {
    fail(why, "MuJoCo could not allocate the biped's data");
    return std::nullopt;
  }
  const mjModel* m = sim.model_.get();
  auto id = [m](mjtObj type, const std::string& name) { return mj_name2id(m, type, name.c_str()); };
  for (int s = 0; s < model::kBipedDofs; ++s) {
    const int j = id(mjOBJ_JOINT, model::joint_name(s));
    sim.qpos_adr_[s] = m->jnt_qposadr[j];
    sim.qvel_adr_[s] = m->jnt_dofadr[j];
    sim.actuator_[s] = id(mjOBJ_ACTUATOR, model::joint_name(s));
    // The "stand" keyframe writes qpos in joint_slot order after the free joint.
    if (sim.qpos_adr_[s] != 7 + s || sim.qvel_adr_[s] != 6 + s || sim.actuator_[s] != s) {
      fail(why, robot.source() + ": joint '" + model::joint_name(s) +
                    "' is out of the left-then-right order in the MuJoCo model");
      return std::nullopt;
    }
  }
  const int free = id(mjOBJ_JOINT, kBipedFreeJoint);
  sim.free_qpos_ = m->jnt_qposadr[free];
  sim.free_qvel_ = m->jnt_dofadr[free];
  sim.trunk_body_ = id(mjOBJ_BODY, model::kBaseLink);
  sim.ground_geom_ = id(mjOBJ_GEOM, kBipedGround);
  for (const model::Side side : {model::Side::left, model::Side::right}) {
    const int i = static_cast<int>(side);
    sim.foot_body_[i] = id(mjOBJ_BODY, model::foot_link_name(side));
    sim.sole_site_[i] = id(mjOBJ_SITE, model::sole_link_name(side));
    const std::string touch = side == model::Side::left ? "left_touch" : "right_touch";
    sim.touch_adr_[i] = m->sensor_adr[id(mjOBJ_SENSOR, touch)];
  }
  sim.quat_adr_ = m->sensor_adr[id(mjOBJ_SENSOR, kImuQuatSensor)];
  sim.gyro_adr_ = m->sensor_adr[id(mjOBJ_SENSOR, kImuGyroSensor)];
  sim.accel_adr_ = m->sensor_adr[id(mjOBJ_SENSOR, kImuAccelSensor)];
  mj_forward(m, sim.data_.get());
  return sim;
}

void BipedSim::set_standing_pose(double hip_height, double x, double y, double yaw) {
  const model::JointVector q = model::standing_pose(kinematics_.geometry(), hip_height);
  BaseState base;
  // The base frame sits at the hip centres' height, so the flat soles touch z = 0.
  base.position = Eigen::Vector3d(x, y, hip_height - kinematics_.hip_position(model::Side::left).z());
  base.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  mj_resetData(model_.get(), data_.get());
  set_state(base, q, model::JointVector::Zero());
}

void BipedSim::set_state(const BaseState& base, const model::JointVector& q,
                         const model::JointVector& qd) {
  mjData* d = data_.get();
  mju_zero(d->xfrc_applied, 6 * model_->nbody);
  const Eigen::Quaterniond o = base.orientation.normalized();
  for (int i = 0; i < 3; ++i) {
    d->qpos[free_qpos_ + i] = base.position(i);
    d->qvel[free_qvel_ + i] = base.linear_velocity(i);
    d->qvel[free_qvel_ + 3 + i] = base.angular_velocity(i);
  }
  d->qpos[free_qpos_ + 3] = o.w();
  d->qpos[free_qpos_ + 4] = o.x();
  d->qpos[free_qpos_ + 5] = o.y();
  d->qpos[free_qpos_ + 6] = o.z();
  for (int s = 0; s < model::kBipedDofs; ++s) {
    d->qpos[qpos_adr_[s]] = q(s);
    d->qvel[qvel_adr_[s]] = qd(s);
    d->ctrl[actuator_[s]] = 0.0;
  }
  mj_forward(model_.get(), d);
  record_contact_forces();
}

model::JointVector BipedSim::joint_positions() const {
  model::JointVector q;
  for (int s = 0; s < model::kBipedDofs; ++s) q(s) = data_->qpos[qpos_adr_[s]];
  return q;
}

model::JointVector BipedSim::joint_velocities() const {
  model::JointVector qd;
  for (int s = 0; s < model::kBipedDofs; ++s) qd(s) = data_->qvel[qvel_adr_[s]];
  return qd;
}

BaseState BipedSim::base_state() const {
  const mjtNum* qp = data_->qpos + free_qpos_;
  const mjtNum* qv = data_->qvel + free_qvel_;
  BaseState b;
  b.position = Eigen::Vector3d(qp[0], qp[1], qp[2]);
  b.orientation = Eigen::Quaterniond(qp[3], qp[4], qp[5], qp[6]);
  b.linear_velocity = Eigen::Vector3d(qv[0], qv[1], qv[2]);
  b.angular_velocity = Eigen::Vector3d(qv[3], qv[4], qv[5]);
  return b;
}

ImuReading BipedSim::imu() const {
  const mjtNum* s = data_->sensordata;
  ImuReading r;
  r.orientation = Eigen::Quaterniond(s[quat_adr_], s[quat_adr_ + 1], s[quat_adr_ + 2],
                                     s[quat_adr_ + 3]);
  r.angular_velocity = Eigen::Vector3d(s[gyro_adr_], s[gyro_adr_ + 1], s[gyro_adr_ + 2]);
  r.acceleration = Eigen::Vector3d(s[accel_adr_], s[accel_adr_ + 1], s[accel_adr_ + 2]);
  return r;
}

void BipedSim::set_joint_torques(const model::JointVector& tau) {
  for (int s = 0; s < model::kBipedDofs; ++s) data_->ctrl[actuator_[s]] = tau(s);
}

model::JointVector BipedSim::effort_limits() const {
  model::JointVector e;
  for (int s = 0; s < model::kBipedDofs; ++s) e(s) = model_->actuator_ctrlrange[2 * actuator_[s] + 1];
  return e;
}

void BipedSim::set_base_wrench(const Eigen::Vector3d& force, const Eigen::Vector3d& torque) {
  mjtNum* w = data_->xfrc_applied + 6 * trunk_body_;
  for (int i = 0; i < 3; ++i) {
    w[i] = force(i);
    w[3 + i] = torque(i);
  }
}

void BipedSim::step() {
  mj_step2(model_.get(), data_.get());
  record_contact_forces();
  mj_step1(model_.get(), data_.get());
}

model::FootPose BipedSim::foot_pose_world(model::Side side) const {
  const int site = sole_site_[static_cast<int>(side)];
  model::FootPose p;
  p.position = Eigen::Vector3d(data_->site_xpos[3 * site], data_->site_xpos[3 * site + 1],
                               data_->site_xpos[3 * site + 2]);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) p.rotation(r, c) = data_->site_xmat[9 * site + 3 * r + c];
  }
  return p;
}

std::array<double, 2> BipedSim::foot_touch() const {
  return {data_->sensordata[touch_adr_[0]], data_->sensordata[touch_adr_[1]]};
}

void BipedSim::record_contact_forces() {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  foot_force_ = {0.0, 0.0};
  total_force_ = 0.0;
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& contact = d->contact[c];
    if (contact.geom1 != ground_geom_ && contact.geom2 != ground_geom_) continue;
    const int other = contact.geom1 == ground_geom_ ? contact.geom2 : contact.geom1;
    const int body = m->geom_bodyid[other];
    if (m->body_rootid[body] != trunk_body_) continue;  // a ball on the ground, say
    mjtNum force[6];
    mj_contactForce(m, d, c, force);
    // force[0] is the normal component in the contact frame; pyramidal cones spread it over
    // the friction edges, which mj_contactForce folds back into this frame.
    total_force_ += force[0];
    for (int i = 0; i < 2; ++i) {
      if (body == foot_body_[i]) foot_force_[i] += force[0];
    }
  }
}

}  // namespace stoft::sim
