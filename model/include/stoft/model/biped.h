#pragma once
// The PEARL-like biped built from its RobotDescription (model/assets/pearl.urdf): joint
// naming and ordering, leg kinematics (foot pose, 6x5 foot Jacobian, analytic inverse
// kinematics), the LegGeometry the planners use, and the single-rigid-body parameters the MPC
// needs.
//
// Frames. The base frame is the trunk link's frame: origin at the pelvis centre (midway
// between the hip joint centres), x forward, y left, z up. The foot frame of a leg is its
// "<side>_sole" link: origin on the sole directly under the ankle axis, axes those of the foot
// (x from heel to toe, z out of the sole). Its contact line runs from heel_length behind to
// toe_length ahead of the origin along x.
//
// Joint order. A leg's joints are [hip_yaw, hip_roll, hip_pitch, knee, ankle_pitch]
// (LegJointId); the robot's 10 are the left leg's then the right leg's (joint_slot). The
// MuJoCo scene (sim/biped.h) uses the same order for its qpos, qvel and ctrl.
//
// Real-time use: BipedKinematics is immutable after create(); foot_pose, foot_jacobian and
// inverse use fixed-size Eigen types only, allocate nothing and never throw, so a controller
// may call them at 1 kHz from any number of threads.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "stoft/model/description.h"
#include "stoft/model/leg.h"

namespace stoft::model {

enum class Side : int { left = 0, right = 1 };
enum class LegJointId : int { hip_yaw = 0, hip_roll, hip_pitch, knee, ankle_pitch };

inline constexpr int kLegDofs = 5;
inline constexpr int kBipedDofs = 10;

using LegVector = Eigen::Matrix<double, kLegDofs, 1>;
using JointVector = Eigen::Matrix<double, kBipedDofs, 1>;
// Rows 0-2: linear velocity of the foot frame origin; rows 3-5: angular velocity of the foot;
// both in the base frame, for the base held still. Columns: LegJointId order.
using FootJacobian = Eigen::Matrix<double, 6, kLegDofs>;

inline constexpr const char* kBaseLink = "trunk";
inline constexpr const char* kImuLink = "imu";

// Index of a leg joint in a JointVector.
constexpr int joint_slot(Side side, LegJointId joint) {
  return kLegDofs * static_cast<int>(side) + static_cast<int>(joint);
}
// URDF (and MuJoCo) names: "left_hip_yaw", ..., "right_ankle_pitch".
const char* joint_name(Side side, LegJointId joint);
const char* joint_name(int slot);  // slot in [0, kBipedDofs)
// The foot frame's link ("left_sole" / "right_sole") and the foot body ("left_foot" / ...).
const char* sole_link_name(Side side);
const char* foot_link_name(Side side);

LegVector to_leg_vector(const LegJoints& joints);
LegJoints to_leg_joints(const LegVector& q);
LegVector leg_of(const JointVector& q, Side side);
void set_leg(Side side, const LegVector& leg, JointVector* q);

struct FootPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();     // foot frame origin, base frame
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // foot axes in the base frame
};

// A foot target for inverse kinematics: 5 constraints for 5 joints. The foot's orientation is
// R = Rz(yaw) Rx(roll) Ry(pitch) in the base frame; a line foot without ankle roll cannot
// choose its roll, which the leg's hip roll sets from the position.
struct FootTarget {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // foot frame origin, base frame (m)
  double yaw = 0.0;    // rad
  double pitch = 0.0;  // rad; positive tips the toe down
};

enum class IkStatus {
  solved,                // q reaches the target within the joint limits
  out_of_reach,          // the ankle target is beyond the leg's length (or at the hip):
                         // q is the straightest leg pointing at it
  outside_joint_limits,  // exact solution found, but it breaks a joint range: q is that
                         // solution, unclamped
};
const char* to_string(IkStatus status);

struct JointRanges {
  LegVector lower = LegVector::Zero();     // rad
  LegVector upper = LegVector::Zero();     // rad
  LegVector effort = LegVector::Zero();    // N m (peak torque)
  LegVector velocity = LegVector::Zero();  // rad/s
};

class BipedKinematics {
 public:
  // Finds both legs' chains (trunk -> 5 revolute joints -> foot -> sole) in `description` and
  // checks the structure the analytic inverse kinematics relies on (hip axes z, x, y through
  // one point, knee and ankle pitch axes parallel to the hip pitch axis, thigh, shank and sole
  // offsets straight down the leg). Returns nothing and a reason naming the link or joint when
  // the description does not have it.
  static std::optional<BipedKinematics> create(const RobotDescription& description,
                                               std::string* why);

  FootPose foot_pose(Side side, const LegVector& q) const;
  FootJacobian foot_jacobian(Side side, const LegVector& q) const;
  // Both in one pass (what a stance controller computes every tick).
  void foot_pose_and_jacobian(Side side, const LegVector& q, FootPose* pose,
                              FootJacobian* jacobian) const;

  // Closed-form inverse kinematics (hip yaw from the target yaw, hip roll from the ankle's
  // direction, hip pitch and knee from the thigh-shank triangle with the knee bent backwards,
  // ankle pitch from the target pitch). Writes q in every case; see IkStatus.
  IkStatus inverse(Side side, const FootTarget& target, LegVector* q) const;

  // The foot frame's yaw and pitch (R = Rz(yaw) Rx(roll) Ry(pitch)) and position for q: the
  // FootTarget that inverse() maps back to q.
  FootTarget target_of(Side side, const LegVector& q) const;

  const JointRanges& ranges(Side side) const { return legs_[index(side)].ranges; }
  // Hip joint centre in the base frame.
  Eigen::Vector3d hip_position(Side side) const { return legs_[index(side)].hip; }
  // Leg dimensions and collision radii read from the description; nominal_hip_height is a
  // stance choice, not a property of the URDF, and keeps LegGeometry's default.
  const LegGeometry& geometry() const { return geometry_; }

 private:
  struct Leg {
    // Joint frame i in the frame of joint i-1 (the base for i = 0) at zero angle, and its axis.
    std::array<Eigen::Isometry3d, kLegDofs> origin;
    std::array<Eigen::Vector3d, kLegDofs> axis;
    Eigen::Isometry3d sole = Eigen::Isometry3d::Identity();  // sole frame in the last joint's
    Eigen::Vector3d hip = Eigen::Vector3d::Zero();
    JointRanges ranges;
  };
  static constexpr int index(Side side) { return static_cast<int>(side); }
  // The steps of create(): a leg's revolute chain from the sole up to the base (fixed joints
  // folded in); the structure the closed-form inverse kinematics needs.
  static bool read_leg_chain(const RobotDescription& d, Side side, const std::string& file,
                             Leg* leg, std::string* why);
  static bool check_leg_structure(Side side, const Leg& leg, const std::string& file,
                                  std::string* why);

  std::array<Leg, 2> legs_;
  LegGeometry geometry_;
  double thigh_ = 0.0;   // hip pitch axis to knee axis (m)
  double shank_ = 0.0;   // knee axis to ankle axis (m)
  double sole_ = 0.0;    // ankle axis to the sole (m)
};

// All ten joints at a symmetric stance: hips at `hip_height` above flat soles (leg.h's
// standing_joints for each leg), feet under the hips.
JointVector standing_pose(const LegGeometry& geometry, double hip_height);

// What the single-rigid-body MPC needs, from every link of the description at joint angles q.
struct SrbParameters {
  double mass = 0.0;                                   // total mass (kg)
  Eigen::Vector3d com = Eigen::Vector3d::Zero();       // centre of mass in the base frame (m)
  // Composite inertia about that centre of mass, base-frame axes (kg m^2).
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
};
// Returns nothing (and why) if a joint of the biped is missing from the description.
std::optional<SrbParameters> srb_parameters(const RobotDescription& description,
                                            const JointVector& q, std::string* why);

// For each joint of `description` (indexed like description.joints()), its slot in a
// JointVector, or -1 when it is not one of the ten leg joints (fixed joints).
std::vector<int> joint_slots(const RobotDescription& description);
// Description joint angles (indexed like description.joints()) for the ten of q; nothing
// (and why) when a leg joint is missing from the description.
std::optional<Eigen::VectorXd> description_positions(const RobotDescription& description,
                                                     const JointVector& q, std::string* why);

}  // namespace stoft::model
