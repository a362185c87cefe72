#pragma once
// The paper's control framework (Fig. 2) as one controller, fed by the simulator or by the
// hardware runtime alike: state estimator -> adaptive gait schedule (Algorithm 1) -> stance
// wrenches from the SRB MPC at its own rate, swing references from the foot planner -> joint
// torques: stance tau = -J^T u (section II-F; u is the wrench the ground applies to the robot,
// so the leg applies -u to the ground), swing tau = J^T u_swing of the Cartesian PD, all clipped
// to the actuators' limits.
//
// update() runs at 1 kHz and never throws. It allocates nothing, except on the ticks that take
// a new kick request or plan a kick's swing (the planner builds its problem); set-up (the
// constructor and reset()) may allocate.

#include <array>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "stoft/control/estimator.h"
#include "stoft/control/gait.h"
#include "stoft/control/kick_control.h"
#include "stoft/control/swing.h"
#include "stoft/control/types.h"
#include "stoft/control/wrench_planner.h"

namespace stoft::control {

// Gains of the swing Cartesian PD of section II-F (per axis, world frame).
struct SwingGains {
  Eigen::Vector3d kp = Eigen::Vector3d(2000.0, 2000.0, 2000.0);  // N/m
  Eigen::Vector3d kd = Eigen::Vector3d(60.0, 60.0, 60.0);     // N s/m
  Eigen::Vector3d kr = Eigen::Vector3d(30.0, 30.0, 30.0);     // N m/rad
  Eigen::Vector3d kw = Eigen::Vector3d(1.0, 1.0, 1.0);        // N m s/rad
};

struct ControllerOptions {
  double control_dt = 0.001;  // s, the update() period
  // The MPC is solved every mpc_every ticks (10: 100 Hz at 1 kHz), and at once whenever a leg
  // changes contact, so a foot that lands gets its force without waiting up to 10 ms.
  int mpc_every = 10;
  // false: update() solves the MPC itself (the simulator). true: update() only prepares the
  // request on the ticks that need a solve (mpc_requested(), mpc_request()) and applies the
  // wrenches handed over by set_wrenches(), so that a caller can solve on another thread and
  // keep the tick short (the runtime).
  bool external_mpc = false;
  int mpc_horizon = 10;      // knots of the contact schedule handed to the MPC
  double mpc_knot_dt = 0.04; // s between knots
  GaitOptions gait;
  SwingPlanner swing_planner = SwingPlanner::stoft;
  double swing_height = 0.08;  // apex above the higher end (m)
  FootholdOptions foothold;
  SwingGains swing_gains;
  EstimatorOptions estimator;
  // Hip (Raibert neutral point) of each leg in the base frame (m); the model provides them.
  std::array<Eigen::Vector3d, kLegCount> hip_offset{Eigen::Vector3d(0.0, 0.1, 0.0),
                                                    Eigen::Vector3d(0.0, -0.1, 0.0)};
  // Actuator torque limit of each leg joint (N m; the same for both legs).
  LegVector torque_limit = (LegVector() << 60.0, 60.0, 120.0, 120.0, 60.0).finished();
  // Joint damping added to every joint of a swinging leg (N m s/rad): a task-space PD leaves
  // the leg's null space (here none for 5 joints and 5 controllable directions, but near
  // singular poses the mapping is weak) undamped.
  double swing_joint_damping = 0.5;
  // Base height to hold (m above the ground); <= 0 takes the height at reset().
  double base_height = 0.0;
  // Largest position error the reference may run ahead of the estimate (m): the reference is
  // integrated from the commanded velocity and must not wind up when the robot lags.
  double max_position_error = 0.08;
  // A standing robot (no walk command, no kick under way) whose base runs off faster than this
  // (m/s, horizontal) steps in place until it slows below half of it: the footholds catch what
  // the feet's wrenches in double support cannot. 0: never.
  double balance_step_speed = 0.25;
  // Command limits; a larger command is clipped and reported.
  double max_vx = 1.2, max_vy = 0.4, max_yaw_rate = 1.0;
  // The robot's centre of mass in the base frame (m); the model provides it (the kick's weight
  // shift puts it over the standing foot).
  Eigen::Vector3d com_offset = Eigen::Vector3d::Zero();
  // The leg geometry the kick planner sees the other leg with; the model provides it.
  model::LegGeometry leg_geometry;
  KickControlOptions kick;
  bool validate(std::string* why) const;
};

// What the controller did in its last update, for logs and the sim's report.
struct ControllerReport {
  std::array<LegPhase, kLegCount> phase{};
  std::array<Eigen::Vector3d, kLegCount> foot_position{};   // world, measured
  std::array<Eigen::Vector3d, kLegCount> foot_reference{};  // world (swing: reference; stance: itself)
  std::array<Wrench, kLegCount> wrench{};                   // world, ground on robot (stance)
  JointVector torque = JointVector::Zero();                 // after clipping
  JointVector torque_unclipped = JointVector::Zero();
  bool clipped = false;        // any joint at its limit this tick
  bool mpc_solved = false;     // the MPC ran this tick
  bool mpc_ok = true;          // the last MPC solve returned a wrench
  double mpc_solve_us = 0.0;   // of the last solve
  BaseState estimate;
  Eigen::Vector3d position_reference = Eigen::Vector3d::Zero();
  double yaw_reference = 0.0;
  Command command;             // after clipping to the limits (and as the kick overrides it)
  bool command_clipped = false;
  KickReport kick;
};

class Controller {
 public:
  // `kinematics` and `planner` must outlive the controller.
  Controller(const ControllerOptions& options, const LegKinematics& kinematics,
             WrenchPlanner& planner);

  const ControllerOptions& options() const { return options_; }
  // Starts in double support from the robot's present state (the estimator is initialised from
  // `initial`, e.g. the known starting pose, and the measured joint angles).
  void reset(const Measurements& m, const BaseState& initial);

  // One 1 kHz tick. `truth` is used by the `truth` estimator (null otherwise). Writes the joint
  // torques (leg 0 joints, then leg 1) into *torque.
  void update(const Measurements& m, const BaseState* truth, const Command& command,
              JointVector* torque);

  // With options().external_mpc: whether the last update() prepared a new MPC request, and
  // that request (valid until the next update()).
  bool mpc_requested() const { return mpc_requested_; }
  const WrenchRequest& mpc_request() const { return request_; }
  // Wrenches solved elsewhere from an mpc_request(), used from the next update() on; a result
  // that is not ok keeps the last wrenches, as a failed solve inside update() does. No
  // allocation.
  void set_wrenches(const WrenchResult& result);

  const ControllerReport& report() const { return report_; }
  const Gait& gait() const { return gait_; }
  const StateEstimator& estimator() const { return estimator_; }

 private:
  void plan_wrenches();
  void start_swing(int leg);
  // The steps of update(): the command clipped to the gait's limits; the feet and the state
  // estimate at the measured joints; the base references; the torques of each leg (a swing
  // leg's from its reference); the actuator limits; the report's last fields.
  Command clip_command(const Command& command);
  void update_feet(const Measurements& m, const BaseState* truth);
  void advance_references(const Command& c, const BaseState& s);
  void leg_torques(const Measurements& m, const BaseState& s, bool mpc_tick, JointVector* tau);
  void swing_leg_torque(int leg, const Measurements& m, const Eigen::Matrix3d& Rt, bool mpc_tick,
                        JointVector* tau);
  void limit_torques(JointVector* tau);
  void finish_report(const Measurements& m, const BaseState& s);
  // The kick (kick_control.cpp).
  struct Striker {
    Eigen::Vector3d p, v;                          // world
    Eigen::Matrix<double, 3, kLegJoints> jacobian;  // base frame
    Eigen::Vector3d offset_base;                   // sole origin to striker, base frame
  };
  Striker striker(int leg, const LegVector& qd) const;
  Eigen::Vector3d striker_offset(int leg) const;  // sole frame
  void begin_kick(const KickRequest& request);
  void refuse_kick(const std::string& reason);
  void step_kick(Command* c);
  // Walks in place while a standing robot runs off (ControllerOptions::balance_step_speed).
  void balance_step(Command* c);
  // The steps of step_kick: what every phase reads this tick (the time, the time in the
  // phase, the base's yaw and its error, the legs, the kick frame's rotation, the base's
  // distance from its stance target), then one step per phase.
  struct KickStep {
    double now = 0.0, in_phase = 0.0, yaw = 0.0, yaw_error = 0.0;
    int leg = 0, other = 1;
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector2d error = Eigen::Vector2d::Zero();
  };
  void enter_kick_phase(double now, KickPhase p);
  void step_approach(const KickStep& st, Command* c);
  void step_shift(const KickStep& st);
  void step_swing(const KickStep& st);
  void step_recover(const KickStep& st);
  void kick_references();
  Eigen::Vector2d support_target(double inside) const;  // base reference over the standing foot
  bool plan_kick(double swing_time, bool replan);
  void kick_frame_input(planners::KickSwingInput* input) const;
  void kick_swing_torque(int leg, const Measurements& m, LegVector* tau);
  Eigen::Vector3d foothold(int leg, double time_to_touchdown) const;
  Eigen::Matrix3d foot_target_rotation(int leg, double time_ahead) const;

  ControllerOptions options_;
  const LegKinematics& kinematics_;
  WrenchPlanner& planner_;
  Gait gait_;
  StateEstimator estimator_;
  std::array<SwingTrajectory, kLegCount> swing_;
  std::array<FootKinematics, kLegCount> feet_{};
  std::array<Eigen::Vector3d, kLegCount> foot_world_{};
  std::array<Eigen::Matrix3d, kLegCount> foot_rotation_world_{};
  std::array<Eigen::Vector3d, kLegCount> foot_velocity_world_{};
  std::array<Eigen::Vector3d, kLegCount> foot_omega_world_{};
  std::array<double, kLegCount> ground_z_{};  // the foot contact point's height when standing
  std::array<Eigen::Matrix3d, kLegCount> nominal_foot_rotation_{};  // in the heading frame
  WrenchRequest request_;
  WrenchResult result_;
  ControllerReport report_;
  Command command_;
  Eigen::Vector3d p_ref_ = Eigen::Vector3d::Zero();
  double yaw_ref_ = 0.0;
  double height_ = 0.0;
  long tick_ = 0;
  bool mpc_requested_ = false;
  bool wrenches_handed_over_ = false;  // set_wrenches() since the last update()
  const Measurements* measurements_ = nullptr;  // this tick's, while update() runs

  std::unique_ptr<planners::KickPlanner> kick_planner_;
  planners::KickSwing kick_swing_;
  KickReport kick_;
  std::uint32_t last_kick_id_ = 0;
  double kick_phase_since_ = 0.0;      // controller time the phase began
  double kick_plan_t0_ = 0.0;          // swing time at the latest plan's t = 0
  double kick_last_plan_ = -1.0;       // swing time of the latest plan
  double kick_yaw_ = 0.0;              // heading of the kick (held through it)
  Eigen::Vector3d kick_ball_ = Eigen::Vector3d::Zero();      // world
  Eigen::Vector3d kick_landing_ = Eigen::Vector3d::Zero();   // landing sole origin, world
  Eigen::Vector2d shift_from_ = Eigen::Vector2d::Zero();     // base reference, world xy
  Eigen::Vector2d shift_to_ = Eigen::Vector2d::Zero();
  double start_yaw_ = 0.0, strike_yaw_ = 0.0;  // kicking foot's yaw, world
  int approach_attempts_ = 0;
  double shift_time_ = 0.0;  // of the weight shift's blend (s)
  int shift_stage_ = 0;  // 0 blending in, 1 settling, 2 lift scheduled (pushing off)
  bool approach_stopping_ = false;
  bool kick_refused_late_ = false;
  bool balance_stepping_ = false;  // stepping in place to catch the base (balance_step_speed)
  bool kick_lifted_ = false;  // the kicking leg lifted this tick: solve the MPC at once  // refused at lift-off: recover, then report refused
  std::string kick_late_reason_;
};

}  // namespace stoft::control
