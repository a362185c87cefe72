#pragma once
// An immutable robot description read from a URDF with urdfdom: links (mass, centre of mass,
// inertia, collision shapes) and joints (parent, child, origin, axis, limits, effort), ordered
// depth-first from the root link. It is the one source of truth the kinematics (biped.h),
// the SRB parameters and the MuJoCo scene (sim/biped.h) are all built from.
//
// Loading is set-up work (it allocates and may take milliseconds); nothing here is meant for
// the 1 kHz loop. Malformed input is a returned error naming the file and the element.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace stoft::model {

struct Inertial {
  double mass = 0.0;                                 // kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();     // centre of mass in the link frame (m)
  // Inertia tensor about the centre of mass, in link-frame axes (the URDF's inertial rpy is
  // applied here), kg m^2.
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
};

enum class ShapeType { box, cylinder, sphere };

struct CollisionShape {
  ShapeType type = ShapeType::sphere;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // shape frame in the link frame
  // box: full extents (x, y, z); cylinder (axis z): (radius, length, 0); sphere: (radius, 0, 0).
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
};

struct Link {
  std::string name;
  int parent_joint = -1;          // index into RobotDescription::joints(), -1 for the root
  std::vector<int> child_joints;  // indices into joints(), sorted by joint name
  Inertial inertial;              // mass 0 for a massless frame (no <inertial> element)
  std::vector<CollisionShape> collisions;
};

enum class JointType { revolute, fixed };

struct JointLimits {
  double lower = 0.0;     // rad
  double upper = 0.0;     // rad
  double effort = 0.0;    // N m, the actuator's peak torque
  double velocity = 0.0;  // rad/s
};

struct Joint {
  std::string name;
  JointType type = JointType::fixed;
  int parent_link = -1;  // indices into RobotDescription::links()
  int child_link = -1;
  // Pose of the joint frame (= the child link frame at zero angle) in the parent link frame.
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit, in the joint frame (revolute)
  JointLimits limits;                               // revolute only
  double damping = 0.0;                             // N m s / rad (URDF <dynamics>)
  double friction = 0.0;                            // N m, Coulomb (URDF <dynamics>)
};

class RobotDescription {
 public:
  // Reads and checks the URDF at `path`. On failure returns nothing and, in *why, a message
  // that starts with the path and names the element (link or joint) at fault.
  static std::optional<RobotDescription> load_file(const std::string& path, std::string* why);
  // The same from a document in memory; `source` names it in error messages.
  static std::optional<RobotDescription> load_string(const std::string& xml,
                                                     const std::string& source, std::string* why);

  const std::string& name() const { return name_; }      // the <robot name>
  const std::string& source() const { return source_; }  // the file it came from
  // links()[0] is the root; every link comes after its parent (depth-first).
  const std::vector<Link>& links() const { return links_; }
  // Every joint comes after the joint of its parent link (depth-first).
  const std::vector<Joint>& joints() const { return joints_; }
  int link_index(std::string_view name) const;   // -1 when there is no such link
  int joint_index(std::string_view name) const;  // -1 when there is no such joint
  double total_mass() const;

  // Pose of every link in the root link's frame (indexed like links()) for joint angles
  // indexed like joints() (fixed joints' entries are ignored).
  std::vector<Eigen::Isometry3d> link_poses(const Eigen::VectorXd& joint_positions) const;

 private:
  std::string name_;
  std::string source_;
  std::vector<Link> links_;
  std::vector<Joint> joints_;
};

// The PEARL-like biped's URDF, model/assets/pearl.urdf under the asset root (assets.h), so an
// installed or built binary finds it from any working directory.
std::string default_urdf_path();

}  // namespace stoft::model
