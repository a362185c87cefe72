#include "stoft/model/leg_dynamics.h"

namespace stoft::model {
namespace {

// Adds a rigid body of `mass` with centre `com` and inertia `inertia` (about com, axes of the
// frame) to the body accumulated so far in the same frame (parallel-axis theorem).
void fold(double mass, const Eigen::Vector3d& com, const Eigen::Matrix3d& inertia,
          double* total_mass, Eigen::Vector3d* total_com, Eigen::Matrix3d* total_inertia) {
  if (mass <= 0.0) return;
  const double m0 = *total_mass;
  const double m = m0 + mass;
  const Eigen::Vector3d c = (m0 * *total_com + mass * com) / m;
  auto shift = [](double mm, const Eigen::Vector3d& d) {
    return Eigen::Matrix3d(mm * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
  };
  *total_inertia = *total_inertia + shift(m0, *total_com - c) + inertia + shift(mass, com - c);
  *total_mass = m;
  *total_com = c;
}

}  // namespace

std::optional<LegDynamics> LegDynamics::create(const RobotDescription& d, std::string* why) {
  LegDynamics dyn;
  const auto& joints = d.joints();
  const auto& links = d.links();
  for (const Side side : {Side::left, Side::right}) {
    for (int k = 0; k < kLegDofs; ++k) {
      const char* name = joint_name(side, static_cast<LegJointId>(k));
      int index = -1;
      for (size_t j = 0; j < joints.size(); ++j) {
        if (joints[j].name == name) index = static_cast<int>(j);
      }
      if (index < 0) {
        if (why) *why = std::string("joint ") + name + ": missing from the description";
        return std::nullopt;
      }
      const Joint& joint = joints[static_cast<size_t>(index)];
      Body& b = dyn.legs_[static_cast<size_t>(side)][static_cast<size_t>(k)];
      b.origin = joint.origin;
      b.axis = joint.axis;
      // The child link and every link hanging from it by fixed joints, in the child's frame.
      double mass = 0.0;
      Eigen::Vector3d com = Eigen::Vector3d::Zero();
      Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
      struct Pending {
        int link;
        Eigen::Isometry3d pose;
      };
      std::array<Pending, 16> stack{};
      int top = 0;
      stack[top++] = {joint.child_link, Eigen::Isometry3d::Identity()};
      while (top > 0) {
        const Pending p = stack[--top];
        const Link& link = links[static_cast<size_t>(p.link)];
        const Eigen::Matrix3d R = p.pose.linear();
        fold(link.inertial.mass, p.pose * link.inertial.com, R * link.inertial.inertia * R.transpose(),
             &mass, &com, &inertia);
        for (const int c : link.child_joints) {
          const Joint& child = joints[static_cast<size_t>(c)];
          if (child.type == JointType::fixed && top < static_cast<int>(stack.size())) {
            stack[top++] = {child.child_link, p.pose * child.origin};
          }
        }
      }
      b.mass = mass;
      b.com = com;
      b.inertia = inertia;
    }
  }
  return dyn;
}

LegVector LegDynamics::inverse_dynamics(Side side, const LegVector& q, const LegVector& qd,
                                        const LegVector& qdd, const Eigen::Vector3d& gravity) const {
  const auto& leg = legs_[static_cast<size_t>(side)];
  std::array<Eigen::Matrix3d, kLegDofs> R;  // body i's axes in its parent's
  std::array<Eigen::Vector3d, kLegDofs> force, moment;
  // Forward: velocities and accelerations of each body frame, in that frame. The trunk is still
  // and accelerates at -g, which puts gravity on every body.
  Eigen::Vector3d w = Eigen::Vector3d::Zero(), dw = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = -gravity;
  for (int i = 0; i < kLegDofs; ++i) {
    const Body& b = leg[static_cast<size_t>(i)];
    R[static_cast<size_t>(i)] =
        b.origin.linear() * Eigen::AngleAxisd(q(i), b.axis).toRotationMatrix();
    const Eigen::Matrix3d Rt = R[static_cast<size_t>(i)].transpose();
    const Eigen::Vector3d p = b.origin.translation();
    const Eigen::Vector3d a_origin = Rt * (a + dw.cross(p) + w.cross(w.cross(p)));
    const Eigen::Vector3d w_in = Rt * w;
    w = w_in + b.axis * qd(i);
    dw = Rt * dw + w_in.cross(b.axis * qd(i)) + b.axis * qdd(i);
    a = a_origin;
    const Eigen::Vector3d a_com = a + dw.cross(b.com) + w.cross(w.cross(b.com));
    force[static_cast<size_t>(i)] = b.mass * a_com;
    moment[static_cast<size_t>(i)] = b.inertia * dw + w.cross(b.inertia * w);
  }
  // Backward: the wrench each joint transmits, about the joint's origin, in the body's frame.
  LegVector tau;
  Eigen::Vector3d f = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero();
  for (int i = kLegDofs - 1; i >= 0; --i) {
    const Body& b = leg[static_cast<size_t>(i)];
    Eigen::Vector3d f_child = Eigen::Vector3d::Zero(), n_child = Eigen::Vector3d::Zero();
    if (i + 1 < kLegDofs) {
      const Body& c = leg[static_cast<size_t>(i + 1)];
      const Eigen::Matrix3d& Rc = R[static_cast<size_t>(i + 1)];
      f_child = Rc * f;
      n_child = Rc * n + c.origin.translation().cross(f_child);
    }
    const Eigen::Vector3d& F = force[static_cast<size_t>(i)];
    f = F + f_child;
    n = moment[static_cast<size_t>(i)] + b.com.cross(F) + n_child;
    tau(i) = n.dot(b.axis);
  }
  return tau;
}

}  // namespace stoft::model
