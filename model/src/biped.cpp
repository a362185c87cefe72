#include "stoft/model/biped.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "stoft/model/fail.h"

namespace stoft::model {
namespace {

constexpr const char* kJointNames[kBipedDofs] = {
    "left_hip_yaw",  "left_hip_roll",  "left_hip_pitch",  "left_knee",  "left_ankle_pitch",
    "right_hip_yaw", "right_hip_roll", "right_hip_pitch", "right_knee", "right_ankle_pitch"};

// Tolerance of the structural checks: the URDF's numbers are written with a few digits, so
// anything a parser's rounding leaves is far below it.
constexpr double kStructureTolerance = 1e-9;

bool is_identity_rotation(const Eigen::Isometry3d& t) {
  return (t.linear() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < kStructureTolerance;
}

bool near(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return (a - b).cwiseAbs().maxCoeff() < kStructureTolerance;
}

double wrap_angle(double a) {
  const double two_pi = 2.0 * std::numbers::pi;
  a = std::remainder(a, two_pi);  // [-pi, pi]
  return a <= -std::numbers::pi ? a + two_pi : a;
}

}  // namespace

const char* joint_name(Side side, LegJointId joint) { return kJointNames[joint_slot(side, joint)]; }
const char* joint_name(int slot) { return kJointNames[slot]; }
const char* sole_link_name(Side side) { return side == Side::left ? "left_sole" : "right_sole"; }
const char* foot_link_name(Side side) { return side == Side::left ? "left_foot" : "right_foot"; }

const char* to_string(IkStatus status) {
  switch (status) {
    case IkStatus::solved:
      return "solved";
    case IkStatus::out_of_reach:
      return "out_of_reach";
    case IkStatus::outside_joint_limits:
      return "outside_joint_limits";
  }
  return "unknown";
}

LegVector to_leg_vector(const LegJoints& j) {
  LegVector q;
  q << j.hip_yaw, j.hip_roll, j.hip_pitch, j.knee, j.ankle_pitch;
  return q;
}

LegJoints to_leg_joints(const LegVector& q) {
  LegJoints j;
  j.hip_yaw = q(0);
  j.hip_roll = q(1);
  j.hip_pitch = q(2);
  j.knee = q(3);
  j.ankle_pitch = q(4);
  return j;
}

LegVector leg_of(const JointVector& q, Side side) {
  return q.segment<kLegDofs>(kLegDofs * static_cast<int>(side));
}

void set_leg(Side side, const LegVector& leg, JointVector* q) {
  q->segment<kLegDofs>(kLegDofs * static_cast<int>(side)) = leg;
}

bool BipedKinematics::read_leg_chain(const RobotDescription& d, Side side,
                                     const std::string& file, Leg* leg_out, std::string* why) {
  Leg& leg = *leg_out;
  const int sole = d.link_index(sole_link_name(side));
  if (sole < 0) return fail(why, file + "no link '" + sole_link_name(side) + "' (the foot frame)");
  // Walk from the sole up to the base, folding fixed joints into the next revolute
  // joint's origin (and those below the ankle into the sole offset).
  Eigen::Isometry3d below = Eigen::Isometry3d::Identity();
  int found = kLegDofs;
  for (int link = sole; d.links()[link].parent_joint >= 0;) {
    const Joint& j = d.joints()[d.links()[link].parent_joint];
    if (j.type == JointType::fixed) {
      below = j.origin * below;
    } else {
      if (found == 0) {
        return fail(why, file + "joint '" + j.name + "': more than 5 revolute joints above '" +
                             sole_link_name(side) + "'");
      }
      --found;
      const char* expected = joint_name(side, static_cast<LegJointId>(found));
      if (j.name != expected) {
        return fail(why,
                    file + "joint '" + j.name + "': expected '" + expected + "' here in the leg");
      }
      if (found == kLegDofs - 1) {
        leg.sole = below;
      } else {
        leg.origin[found + 1] = below * leg.origin[found + 1];
      }
      leg.origin[found] = j.origin;
      leg.axis[found] = j.axis;
      leg.ranges.lower(found) = j.limits.lower;
      leg.ranges.upper(found) = j.limits.upper;
      leg.ranges.effort(found) = j.limits.effort;
      leg.ranges.velocity(found) = j.limits.velocity;
      below = Eigen::Isometry3d::Identity();
    }
    link = j.parent_link;
  }
  if (found != 0) {
    return fail(why, file + "fewer than 5 revolute joints between '" + std::string(kBaseLink) +
                         "' and '" + sole_link_name(side) + "'");
  }
  leg.origin[0] = below * leg.origin[0];
  return true;
}

bool BipedKinematics::check_leg_structure(Side side, const Leg& leg, const std::string& file,
                                          std::string* why) {
  const Eigen::Vector3d axes[kLegDofs] = {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(),
                                          Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitY(),
                                          Eigen::Vector3d::UnitY()};
  for (int i = 0; i < kLegDofs; ++i) {
    const char* name = joint_name(side, static_cast<LegJointId>(i));
    if (!near(leg.axis[i], axes[i])) {
      return fail(why, file + "joint '" + name + "': axis must be " +
                           (i == 0 ? "z" : (i == 1 ? "x" : "y")) + " (leg.h convention)");
    }
    if (!is_identity_rotation(leg.origin[i])) {
      return fail(why, file + "joint '" + name + "': origin must not rotate (rpy 0 0 0)");
    }
  }
  if (!near(leg.origin[1].translation(), Eigen::Vector3d::Zero()) ||
      !near(leg.origin[2].translation(), Eigen::Vector3d::Zero())) {
    return fail(why, file + "the hip yaw, roll and pitch axes of the " +
                         (side == Side::left ? "left" : "right") + " leg must meet in one point");
  }
  const Eigen::Vector3d thigh = leg.origin[3].translation();
  const Eigen::Vector3d shank = leg.origin[4].translation();
  const Eigen::Vector3d sole_offset = leg.sole.translation();
  if (!near(Eigen::Vector3d(thigh.x(), thigh.y(), 0.0), Eigen::Vector3d::Zero()) ||
      thigh.z() >= 0.0 ||
      !near(Eigen::Vector3d(shank.x(), shank.y(), 0.0), Eigen::Vector3d::Zero()) ||
      shank.z() >= 0.0) {
    return fail(why, file + "joints '" + joint_name(side, LegJointId::knee) + "' and '" +
                         joint_name(side, LegJointId::ankle_pitch) +
                         "': origins must lie straight below the previous joint");
  }
  if (!is_identity_rotation(leg.sole) ||
      !near(Eigen::Vector3d(sole_offset.x(), sole_offset.y(), 0.0), Eigen::Vector3d::Zero()) ||
      sole_offset.z() >= 0.0) {
    return fail(why, file + "link '" + sole_link_name(side) +
                         "': must sit straight below the ankle axis, axes of the foot");
  }
  return true;
}

namespace {

// The radius of the link's first cylinder collision shape.
bool first_cylinder(const RobotDescription& d, const std::string& file, const char* link_name,
                    double* radius, std::string* why) {
  const int link = d.link_index(link_name);
  if (link < 0) return fail(why, file + "no link '" + link_name + "'");
  for (const CollisionShape& s : d.links()[link].collisions) {
    if (s.type == ShapeType::cylinder) {
      *radius = s.size(0);
      return true;
    }
  }
  return fail(why, file + "link '" + link_name + "': needs a cylinder <collision>");
}

// The line foot: the foot link's spheres, the foremost the toe and the hindmost the heel;
// their lowest points must lie on the sole (`sole` below the ankle: the contact line is the
// kinematic sole line). Sets the toe and heel lengths and the foot radius.
bool read_line_foot(const RobotDescription& d, const std::string& file, double sole,
                    LegGeometry* g, std::string* why) {
  const int foot = d.link_index(foot_link_name(Side::left));
  const CollisionShape* toe = nullptr;
  const CollisionShape* heel = nullptr;
  if (foot >= 0) {
    for (const CollisionShape& s : d.links()[foot].collisions) {
      if (s.type != ShapeType::sphere) continue;
      if (!toe || s.origin.translation().x() > toe->origin.translation().x()) toe = &s;
      if (!heel || s.origin.translation().x() < heel->origin.translation().x()) heel = &s;
    }
  }
  if (!toe || toe == heel) {
    return fail(why, file + "link '" + foot_link_name(Side::left) +
                         "': needs two sphere <collision>s, toe and heel (the line foot)");
  }
  for (const CollisionShape* s : {toe, heel}) {
    const Eigen::Vector3d c = s->origin.translation();
    if (std::abs(c.y()) > kStructureTolerance ||
        std::abs(c.z() - s->size(0) + sole) > kStructureTolerance ||
        std::abs(s->size(0) - toe->size(0)) > kStructureTolerance) {
      return fail(why, file + "link '" + foot_link_name(Side::left) +
                           "': toe and heel spheres (equal radii) must touch the sole line below "
                           "the ankle");
    }
  }
  g->toe_length = toe->origin.translation().x();
  g->heel_length = -heel->origin.translation().x();
  g->foot_radius = toe->size(0);
  return true;
}

}  // namespace

std::optional<BipedKinematics> BipedKinematics::create(const RobotDescription& d,
                                                       std::string* why) {
  const std::string file = d.source() + ": ";
  if (d.links().empty() || d.links()[0].name != kBaseLink) {
    fail(why, file + "the root link must be '" + std::string(kBaseLink) + "'");
    return std::nullopt;
  }
  BipedKinematics k;
  double lengths[2][3] = {};
  for (const Side side : {Side::left, Side::right}) {
    Leg& leg = k.legs_[index(side)];
    // The chain, then the structure the closed-form inverse kinematics needs.
    if (!read_leg_chain(d, side, file, &leg, why) || !check_leg_structure(side, leg, file, why)) {
      return std::nullopt;
    }
    leg.hip = leg.origin[0].translation();
    lengths[index(side)][0] = -leg.origin[3].translation().z();
    lengths[index(side)][1] = -leg.origin[4].translation().z();
    lengths[index(side)][2] = -leg.sole.translation().z();
  }
  for (int i = 0; i < 3; ++i) {
    if (std::abs(lengths[0][i] - lengths[1][i]) > kStructureTolerance) {
      fail(why, file + "the two legs must have the same thigh, shank and ankle-to-sole lengths");
      return std::nullopt;
    }
  }
  const Eigen::Vector3d hl = k.legs_[0].hip;
  const Eigen::Vector3d hr = k.legs_[1].hip;
  if (!near(hl, Eigen::Vector3d(hr.x(), -hr.y(), hr.z())) || hl.y() <= 0.0) {
    fail(why, file + "the hips must sit symmetric about the trunk's x-z plane, left at +y");
    return std::nullopt;
  }
  k.thigh_ = lengths[0][0];
  k.shank_ = lengths[0][1];
  k.sole_ = lengths[0][2];

  // LegGeometry: lengths from the joints, radii and the toe/heel from the collision shapes.
  LegGeometry& g = k.geometry_;
  g.hip_width = hl.y() - hr.y();
  g.thigh_length = k.thigh_;
  g.shank_length = k.shank_;
  g.ankle_height = k.sole_;
  if (!first_cylinder(d, file, "left_thigh", &g.thigh_radius, why) ||
      !first_cylinder(d, file, "left_shank", &g.shank_radius, why) ||
      !read_line_foot(d, file, k.sole_, &g, why)) {
    return std::nullopt;
  }
  return k;
}

void BipedKinematics::foot_pose_and_jacobian(Side side, const LegVector& q, FootPose* pose,
                                             FootJacobian* jacobian) const {
  const Leg& leg = legs_[index(side)];
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 3, kLegDofs> points;
  Eigen::Matrix<double, 3, kLegDofs> axes;
  for (int i = 0; i < kLegDofs; ++i) {
    t = t * leg.origin[i];
    points.col(i) = t.translation();
    t.linear() = t.linear() * Eigen::AngleAxisd(q(i), leg.axis[i]).toRotationMatrix();
    axes.col(i) = t.linear() * leg.axis[i];
  }
  t = t * leg.sole;
  if (pose) {
    pose->position = t.translation();
    pose->rotation = t.linear();
  }
  if (jacobian) {
    for (int i = 0; i < kLegDofs; ++i) {
      jacobian->block<3, 1>(0, i) = axes.col(i).cross(t.translation() - points.col(i));
      jacobian->block<3, 1>(3, i) = axes.col(i);
    }
  }
}

FootPose BipedKinematics::foot_pose(Side side, const LegVector& q) const {
  FootPose pose;
  foot_pose_and_jacobian(side, q, &pose, nullptr);
  return pose;
}

FootJacobian BipedKinematics::foot_jacobian(Side side, const LegVector& q) const {
  FootJacobian j;
  foot_pose_and_jacobian(side, q, nullptr, &j);
  return j;
}

FootTarget BipedKinematics::target_of(Side side, const LegVector& q) const {
  const FootPose pose = foot_pose(side, q);
  const Eigen::Matrix3d& r = pose.rotation;
  // R = Rz(yaw) Rx(roll) Ry(pitch): R01 = -sin(yaw) cos(roll), R11 = cos(yaw) cos(roll),
  // R20 = -cos(roll) sin(pitch), R22 = cos(roll) cos(pitch); cos(roll) > 0 in the hip range.
  FootTarget target;
  target.position = pose.position;
  target.yaw = std::atan2(-r(0, 1), r(1, 1));
  target.pitch = std::atan2(-r(2, 0), r(2, 2));
  return target;
}

IkStatus BipedKinematics::inverse(Side side, const FootTarget& target, LegVector* q) const {
  const Leg& leg = legs_[index(side)];
  IkStatus status = IkStatus::solved;
  // With the hip axes through one point, the yaw joint alone sets the foot's yaw; the roll
  // joint then turns the leg's sagittal plane (which holds the thigh, shank and the sole
  // offset) onto the target.
  const double yaw = target.yaw;
  const Eigen::Vector3d d =
      Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()) * (target.position - leg.hip);
  // Two roll angles, pi apart, turn that plane onto the target; the hip roll range (well
  // inside +-pi/2) holds only the one with the leg below the hip's roll axis, so take it
  // even when the ankle is folded above the hip centre.
  double roll = std::atan2(d.y(), -d.z());
  if (roll > 0.5 * std::numbers::pi) roll -= std::numbers::pi;
  if (roll < -0.5 * std::numbers::pi) roll += std::numbers::pi;
  const Eigen::Vector3d w = Eigen::AngleAxisd(-roll, Eigen::Vector3d::UnitX()) * d;
  // The ankle axis in the sagittal plane: back up from the sole along the foot's pitched z.
  const double ax = w.x() + sole_ * std::sin(target.pitch);
  const double az = w.z() + sole_ * std::cos(target.pitch);
  const double r2 = ax * ax + az * az;
  double c_knee = (r2 - thigh_ * thigh_ - shank_ * shank_) / (2.0 * thigh_ * shank_);
  // r = 0 (the ankle on the hip centre) leaves the thigh's direction undefined.
  if (!(c_knee <= 1.0) || !(c_knee >= -1.0) || !(r2 > 1e-18)) {
    status = IkStatus::out_of_reach;
    c_knee = std::clamp(std::isfinite(c_knee) ? c_knee : 1.0, -1.0, 1.0);
  }
  const double knee = std::acos(c_knee);  // >= 0: the knee bends backwards
  const double hip_pitch =
      std::atan2(-ax, -az) - std::atan2(shank_ * std::sin(knee), thigh_ + shank_ * std::cos(knee));
  // Angles come back in (-pi, pi], which holds every joint range of the robot: a target
  // pitch or yaw given a turn away (or a pitch sum past pi) means the same foot pose.
  (*q) << wrap_angle(yaw), roll, wrap_angle(hip_pitch), knee,
      wrap_angle(target.pitch - hip_pitch - knee);
  if (status == IkStatus::solved &&
      ((q->array() < leg.ranges.lower.array()).any() ||
       (q->array() > leg.ranges.upper.array()).any())) {
    status = IkStatus::outside_joint_limits;
  }
  return status;
}

JointVector standing_pose(const LegGeometry& geometry, double hip_height) {
  const LegVector leg = to_leg_vector(standing_joints(geometry, hip_height));
  JointVector q;
  set_leg(Side::left, leg, &q);
  set_leg(Side::right, leg, &q);
  return q;
}

std::vector<int> joint_slots(const RobotDescription& description) {
  std::vector<int> slots(description.joints().size(), -1);
  for (int s = 0; s < kBipedDofs; ++s) {
    const int j = description.joint_index(kJointNames[s]);
    if (j >= 0) slots[j] = s;
  }
  return slots;
}

std::optional<Eigen::VectorXd> description_positions(const RobotDescription& description,
                                                     const JointVector& q, std::string* why) {
  Eigen::VectorXd positions = Eigen::VectorXd::Zero(description.joints().size());
  for (int s = 0; s < kBipedDofs; ++s) {
    const int j = description.joint_index(kJointNames[s]);
    if (j < 0 || description.joints()[j].type != JointType::revolute) {
      fail(why, description.source() + ": no revolute joint '" + kJointNames[s] + "'");
      return std::nullopt;
    }
    positions(j) = q(s);
  }
  return positions;
}

std::optional<SrbParameters> srb_parameters(const RobotDescription& description,
                                            const JointVector& q, std::string* why) {
  const std::optional<Eigen::VectorXd> positions = description_positions(description, q, why);
  if (!positions) return std::nullopt;
  const std::vector<Eigen::Isometry3d> poses = description.link_poses(*positions);
  SrbParameters p;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Inertial& in = description.links()[i].inertial;
    p.mass += in.mass;
    p.com += in.mass * (poses[i] * in.com);
  }
  p.com /= p.mass;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Inertial& in = description.links()[i].inertial;
    const Eigen::Matrix3d& r = poses[i].linear();
    const Eigen::Vector3d c = poses[i] * in.com - p.com;
    // Each link's own inertia turned into base axes, plus its parallel-axis term.
    p.inertia += r * in.inertia * r.transpose() +
                 in.mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  }
  return p;
}

}  // namespace stoft::model
