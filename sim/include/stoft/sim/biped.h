#pragma once
// The PEARL-like biped in MuJoCo 2.2: an MJCF scene generated from the same urdfdom
// description model/ reads (model/assets/pearl.urdf), so the kinematics, inertias and limits
// of the controller and of the simulated robot cannot drift apart, and a small handle to run
// it from a controller (set a pose, read joints/base/IMU/contacts, write torques, step).
//
// The scene: a flat ground with friction at z = 0; the robot on a free joint (the trunk
// link); one torque motor per leg joint with ctrlrange = the URDF effort limit; sensors on the
// trunk IMU site (framequat, gyro, accelerometer), joint positions and velocities, a touch
// sensor per foot. World frame (DESIGN.md): x forward, y left, z up. Leaves room for a ball
// and a goal (world_extras).
//
// Ordering: qpos = [base position (3), base quaternion w x y z (4), 10 joints]; qvel = [base
// linear velocity in the world frame (3), base angular velocity in the trunk frame (3), 10
// joints]; ctrl = 10 joint torques; the joints in model::joint_slot order (left leg first).
//
// Determinism: MuJoCo 2.2 with the Euler integrator is deterministic on one thread; the same
// calls give the same trajectory bit for bit.

#include <array>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "stoft/model/biped.h"
#include "stoft/model/description.h"
#include "stoft/sim/mujoco.h"

namespace stoft::sim {

struct BipedSceneSpec {
  // The robot description; default_urdf_path() is the committed PEARL-like biped.
  std::string urdf_path = model::default_urdf_path();
  // Physics step (s). 1 ms is the controller's rate; finer steps only cost time.
  double timestep = 0.001;
  // Sliding friction of the ground (MuJoCo takes the larger of two geoms' coefficients; the
  // robot's geoms use the same). Rubber soles on a hard floor or artificial turf: about 1.
  double ground_friction = 1.0;
  // Time constant of the robot-ground contact (MuJoCo solref, s; damping ratio 1), on the
  // robot's geoms and the ground. MuJoCo's 0.02 lets the standing robot's soles sink 3 mm;
  // 0.01 keeps it near 1 mm, so leg odometry sees the foot where the kinematics put it. Must
  // stay >= 2 timesteps. A ball added through world_extras should pair with the ground and the
  // feet through explicit <pair> elements (its restitution uses MuJoCo's negative solref form,
  // which must not be averaged with this one).
  double contact_timeconst = 0.01;
  // Reflected rotor inertia added to every leg joint (kg m^2). A geared actuator's rotor
  // (~5e-5 kg m^2 at ratios 6-10) weighs in at 0.002-0.005 after the gear; it also keeps the
  // light feet's joint-space inertia well conditioned at 1 ms steps.
  double joint_armature = 0.01;
  // Hip height of the "stand" keyframe and of set_standing_pose's default (m).
  double stand_hip_height = model::LegGeometry{}.nominal_hip_height;
  // Raw MJCF appended inside <worldbody> (a ball, a goal). Empty by default.
  std::string world_extras;
  // Raw MJCF inside a <contact> element (the ball's <pair>s). Empty by default.
  std::string contact_extras;
  // The "stand" keyframe's qpos of the joints world_extras adds, in their order (a free ball:
  // "x y z 1 0 0 0"). Empty by default.
  std::string keyframe_extras;
  // Ball-striking spheres on each foot (kick scenes; radius 0: none), named
  // "<side>_toe_striker" and "<side>_inside_striker", centred in the sole frame at toe_striker
  // and inside_striker (the right foot's medial side; mirrored for the left foot). Massless, and
  // they collide with nothing but what contact_extras pairs them with.
  double striker_radius = 0.0;
  Eigen::Vector3d toe_striker = Eigen::Vector3d(0.13, 0.0, 0.05);
  Eigen::Vector3d inside_striker = Eigen::Vector3d(0.03, 0.035, 0.05);

  bool validate(std::string* why) const;
};

// MuJoCo names in the scene. Bodies carry their URDF link names ("trunk", "left_foot", ...),
// hinge joints and their motors the URDF joint names (model::joint_name), fixed massless
// links become sites with their link name ("imu", "left_sole", "right_sole").
inline constexpr const char* kBipedGround = "ground";
inline constexpr const char* kBipedFreeJoint = "base";
inline constexpr const char* kBipedStandKey = "stand";
inline constexpr const char* kImuQuatSensor = "imu_quat";
inline constexpr const char* kImuGyroSensor = "imu_gyro";
inline constexpr const char* kImuAccelSensor = "imu_accel";
// Per joint: "<joint>_pos" (jointpos) and "<joint>_vel" (jointvel); per foot: "<side>_touch".

// The scene's MJCF document for `robot`. Call spec.validate first. Fails (nothing, and why)
// only if the description lacks the biped's joints or links (model::BipedKinematics::create).
std::optional<std::string> biped_mjcf(const model::RobotDescription& robot,
                                      const BipedSceneSpec& spec, std::string* why);

// Ground truth of the floating base (the trunk link frame).
struct BaseState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world (m)
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // trunk in world
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();        // world frame (m/s)
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();       // trunk frame (rad/s)
};

// What the trunk's IMU reads (sensor frame = trunk axes).
struct ImuReading {
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // trunk in world
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();       // rad/s, trunk frame
  // Specific force (acceleration minus gravity), m/s^2, trunk frame: +9.81 z at rest.
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
};

// One MuJoCo model and data of the biped scene. Movable, not copyable; one per thread.
//
// State and sensors: step() runs MuJoCo's step in the split order mj_step2 (actuation,
// contact forces, acceleration-stage sensors, integration) then mj_step1 (positions,
// velocities and their sensors of the new state). So after step(), qpos/qvel, the joint
// sensors, the IMU orientation and rate describe the current state, while the accelerometer,
// the touch sensors and foot_normal_forces() report the step just taken (a 1-step lag, as a
// real IMU's acceleration filter and a contact estimate have). The integration is MuJoCo's
// Euler step, identical to mj_step.
class BipedSim {
 public:
  // Loads spec.urdf_path, generates the scene and compiles it. Compiles through compile_mjcf:
  // do not create two at once from different threads (MuJoCo 2.2's loader keeps global
  // state); stepping separate instances in parallel is fine.
  static std::optional<BipedSim> create(const BipedSceneSpec& spec, std::string* why);
  // The same for a description already loaded (spec.urdf_path is not read).
  // `compiler` (optional) serializes the compilation with other threads that share it.
  static std::optional<BipedSim> create(const model::RobotDescription& robot,
                                        const BipedSceneSpec& spec, std::string* why,
                                        MjcfCompiler* compiler = nullptr);

  const mjModel& model() const { return *model_; }
  mjModel& mutable_model() { return *model_; }
  const mjData& data() const { return *data_; }
  mjData& data() { return *data_; }
  const model::BipedKinematics& kinematics() const { return kinematics_; }
  const std::string& mjcf() const { return mjcf_; }

  // Feet flat on the ground under the hips, knees bent for `hip_height`, trunk upright at
  // (x, y) with heading yaw, all velocities zero, time 0, controls zero. Runs mj_forward.
  void set_standing_pose(double hip_height, double x = 0.0, double y = 0.0, double yaw = 0.0);
  // Any state (the quaternion is normalized); runs mj_forward.
  void set_state(const BaseState& base, const model::JointVector& q,
                 const model::JointVector& qd);

  model::JointVector joint_positions() const;   // rad, joint_slot order
  model::JointVector joint_velocities() const;  // rad/s
  BaseState base_state() const;
  ImuReading imu() const;
  // Writes ctrl; MuJoCo clamps each to its ctrlrange (the URDF effort limit).
  void set_joint_torques(const model::JointVector& tau);
  model::JointVector effort_limits() const;  // the ctrlrange bound per joint (N m)

  // An external wrench on the trunk (world frame, acting at the trunk's centre of mass), held
  // until changed or until set_standing_pose/set_state: a push. MuJoCo's xfrc_applied.
  void set_base_wrench(const Eigen::Vector3d& force,
                       const Eigen::Vector3d& torque = Eigen::Vector3d::Zero());

  void step();
  double time() const { return data_->time; }

  // Sum of the ground's normal contact forces on each foot's geoms during the last step (N),
  // indexed by model::Side; total_normal_force includes every robot geom.
  std::array<double, 2> foot_normal_forces() const { return foot_force_; }
  double total_normal_force() const { return total_force_; }
  // Touch sensor readings (the same forces as MuJoCo's sensor computes them).
  std::array<double, 2> foot_touch() const;
  // Ground truth of a foot frame (the sole site) in the world.
  model::FootPose foot_pose_world(model::Side side) const;

  // MuJoCo ids (for callers that read more of the model).
  int foot_body(model::Side side) const { return foot_body_[static_cast<int>(side)]; }
  int sole_site(model::Side side) const { return sole_site_[static_cast<int>(side)]; }
  int trunk_body() const { return trunk_body_; }

 private:
  BipedSim() = default;
  void record_contact_forces();

  ModelPtr model_;
  DataPtr data_;
  model::BipedKinematics kinematics_;
  std::string mjcf_;
  std::array<int, model::kBipedDofs> qpos_adr_{};
  std::array<int, model::kBipedDofs> qvel_adr_{};
  std::array<int, model::kBipedDofs> actuator_{};
  std::array<int, 2> foot_body_{};
  std::array<int, 2> sole_site_{};
  std::array<int, 2> touch_adr_{};
  int trunk_body_ = -1;
  int ground_geom_ = -1;
  int free_qpos_ = 0;
  int free_qvel_ = 0;
  int quat_adr_ = 0;
  int gyro_adr_ = 0;
  int accel_adr_ = 0;
  std::array<double, 2> foot_force_{};
  double total_force_ = 0.0;
};

}  // namespace stoft::sim
