#pragma once
// The controller's kick (the paper's kicking task in the framework of Fig. 2): what the
// controller does with a KickRequest, and what it reports.
//
// Phases, in order:
//   approach  step towards the stance the strategy needs relative to the ball (small steps at
//             a walking speed proportional to the distance, the heading held), then stop
//   shift     double support: the centre of mass moves over the standing foot (the line foot
//             has no roll moment, so a long single support starts with the CoM above the
//             foot line and at rest), then waits until it has settled
//   swing     the kicking leg lifts (Algorithm 1's STANCE_HOLD -> SWING) on a swing planned
//             from its measured state through the kick point at the ball to the foothold; its
//             swing threshold is the plan's duration, and "kick finished" is the impact time
//             passed; the swing is re-planned from the measured state when the foot drifts
//   recover   the kicking foot has landed; the CoM returns between the feet
// then the controller stands (or walks on, when the command walks) and the kick is `done`.
// A request the strategy or the planner refuses is `refused` before the leg lifts, with the
// reason, and the robot keeps standing.
//
// The kicking leg's swing is tracked on the ball-striking point (KickControlOptions::striker)
// with the paper's Cartesian PD plus the leg's inverse dynamics as feedforward for the planned
// acceleration (LegKinematics::inverse_dynamics).

#include <array>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "stoft/planners/kick.h"

namespace stoft::control {

enum class KickPhase { idle, approach, shift, swing, recover, done, refused };
std::string_view to_string(KickPhase phase);

// The kick chain of the whole robot over the lab's (the floating foot's): the same planners,
// with a swing fast enough for a line foot's single support and the robot's kick points, foot
// mass and baseline. The simulated robot kick and the runtime both plan with it.
struct RobotKickChain {
  // The swing's time weight (larger: a faster swing and a shorter single support) and its
  // duration bound per segment. A line foot cannot hold a long single support (the CoM's
  // lateral error grows as cosh(t sqrt(g / h))), so the robot's swing is made about three
  // times faster than the lab's: a 1.6 m/s kick swings in about 0.65 s (the paper's hardware
  // kick: 0.59 s).
  double rho = 5e4;
  double t_max = 1.2;
  // The swing's acceleration limit (m/s^2; 0: the lab's, the paper's 15). At 15 a 3.5 m/s toe
  // kick needs a swing of about 1.5 s, longer than a line foot's single support holds well.
  double a_max = 0.0;
  // The kick points B ahead of the hip (m), over the lab's placement: the robot's foot rests
  // with its toe striker 0.13 m ahead of the hip, so the ball sits further out than the lab's,
  // clear of both toes by more than the placement spread.
  double toe_kick_point_x = 0.22;
  // Toe kicks, when > 0: the ball's centre this far ahead of the kicking hip instead (m); the
  // kick point is then one contact distance (ball radius + foot radius) behind it.
  double ball_ahead = 0.0;
  double inside_kick_point_x = 0.32;
  // Effective mass of the striking foot (KickChainOptions::foot_mass): the leg's 2.5 kg under
  // its swing control strikes like 1.3-1.5 kg (ball speed after / ((1 + alpha) foot speed)
  // over a sweep of the angles).
  double foot_mass = 1.4;
  // The baseline's fixed straight kick on the robot (m/s at impact), over the lab's 3 m/s: its
  // follow-through (v^2 / (2 a_max) past the kick point) must stay within the leg's reach from
  // the robot's kick point; 2.5 m/s still sends the ball well past a 3 m goal.
  double baseline_kick_speed = 2.5;
  // The robot's baseline lands where its stance wants the foot, a set-down long enough to come
  // back from the follow-through within a_max; its short wind-up keeps the single support near
  // STOFT's (s).
  double baseline_set_down = 0.4;
  double baseline_windup = 0.3;

  // False naming the field.
  bool validate(std::string* why) const;
  // `lab` with these settings.
  planners::KickChainOptions apply(planners::KickChainOptions lab) const;
};

struct KickControlOptions {
  planners::KickPlannerKind planner = planners::KickPlannerKind::stoft;
  planners::KickChainOptions chain;

  // Ball-striking points on the foot, in the sole frame (x toe, y left, z up; m): the centre of
  // the planner's foot sphere (chain.swing.foot_radius) for the toe kick, and for the inside
  // kick on the foot's medial side (y towards the other leg; given for the right foot, mirrored
  // for the left). The spheres rest on the ground when the sole does.
  Eigen::Vector3d toe_striker = Eigen::Vector3d(0.13, 0.0, 0.05);
  Eigen::Vector3d inside_striker = Eigen::Vector3d(0.03, 0.035, 0.05);
  // Where the kicking foot lands: its sole frame's origin landing_x ahead of the kicking hip
  // (heading frame, m) and the hips' width beside the standing foot, at the heading's yaw.
  double landing_x = 0.02;

  // Approach: the base is steered to the stance while farther than approach_tolerance (m) from
  // it, at gain approach_gain (1/s) up to approach_speed (m/s).
  double approach_tolerance = 0.04;
  double approach_gain = 1.5;
  double approach_speed = 0.3;
  int max_approach_attempts = 4;
  // Steps in place after the approach, before stopping (s): a step of zero velocity lands under
  // its hip, so one gait cycle squares the stance the approach's last steps left (sideways steps
  // can leave the feet half the hips' width apart, too narrow to shift the weight onto one).
  double square_time = 0.65;

  // Weight shift, in double support: the CoM reference moves in shift_duration (s) or longer,
  // so that it never moves faster than shift_peak_speed (m/s), a minimum-jerk blend, to
  // shift_inside (m) inside the standing foot's line (towards the
  // kicking leg: the kicking foot still carries a little weight, so both feet can still make a
  // roll moment), and waits until the CoM is within shift_tolerance (m) of it and slower than
  // shift_speed (m/s), or shift_timeout (s) more. Then the lift is scheduled push_time (s)
  // ahead (the MPC sees the single support coming) while the reference moves onto the foot
  // line: the MPC pushes off with the kicking foot so that the CoM arrives over the line.
  double shift_duration = 0.6;
  double shift_peak_speed = 0.15;
  double shift_inside = 0.02;
  double shift_tolerance = 0.01;
  double shift_speed = 0.03;
  double shift_timeout = 1.0;
  double push_time = 0.3;
  // The CoM target over the standing foot in single support: support_x ahead of the sole
  // frame's origin (m, the middle of the contact line) and support_inside towards the kicking
  // leg (m): an error then tends to tip the robot towards the landing foot, which catches it.
  double support_x = 0.03;
  double support_inside = 0.003;
  // Recovery: the CoM returns between the feet in recover_duration (s).
  double recover_duration = 0.6;

  // Swing tracking: feedforward from the leg's inverse dynamics (false: the PD alone), and the
  // reflected rotor inertia of each joint it adds (kg m^2, armature * qdd).
  bool feedforward = true;
  double joint_armature = 0.01;
  // Re-plan from the measured state when the striking point is farther than replan_error (m)
  // from the reference, at most every replan_period (s), and not within replan_cutoff (s) of
  // the impact (a late re-plan would move the impact itself). replan_error <= 0 disables it.
  double replan_error = 0.01;
  double replan_period = 0.01;
  double replan_cutoff = 0.08;
  // A re-plan is kept only if it moves the planned impact by at most replan_max_shift (s).
  double replan_max_shift = 0.03;
  // Hip yaw kept this far inside the joint's range when turning the foot to the strike (rad).
  double yaw_margin = 0.1;
  // Each leg's hip yaw range [lower, upper] (rad; 0 left, 1 right); the model provides them.
  std::array<Eigen::Vector2d, 2> hip_yaw_range{Eigen::Vector2d(-0.4, 0.8), Eigen::Vector2d(-0.8, 0.4)};

  bool validate(std::string* why) const;
};

// What the controller reports of the kick (ControllerReport::kick).
struct KickReport {
  KickPhase phase = KickPhase::idle;
  std::uint32_t id = 0;        // request being served (0: none)
  int leg = -1;                // kicking leg (0 left, 1 right), -1 before the decision
  std::string reason;          // refusal or strategy reason (set when the phase changes)
  planners::KickDecision decision;
  planners::PlanStatus plan_status = planners::PlanStatus::failed;
  double planned_impact_time = 0.0;  // s after lift-off, of the latest plan
  double planned_swing_time = 0.0;
  double planned_impact_speed = 0.0;
  Eigen::Vector3d planned_impact_point = Eigen::Vector3d::Zero();  // striker centre, world
  double swing_elapsed = 0.0;   // s since lift-off (swing phase)
  double lift_off_time = 0.0;   // controller time of lift-off (s)
  double single_support_time = 0.0;  // of the kick (s)
  int plans = 0;                // plans made for this kick (first + re-plans)
  int rejected_replans = 0;     // re-plans not kept (failed, or moved the impact too far)
  double last_plan_us = 0.0;    // wall time of the latest plan
  double max_plan_us = 0.0;
  // Striking point, world frame: measured and reference (swing phase; else the measured point).
  Eigen::Vector3d striker = Eigen::Vector3d::Zero();
  Eigen::Vector3d striker_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d striker_reference = Eigen::Vector3d::Zero();
  Eigen::Vector3d striker_reference_velocity = Eigen::Vector3d::Zero();
  // The kick frame: origin at the kicking hip at lift-off, heading axes (yaw, rad).
  Eigen::Vector3d frame_origin = Eigen::Vector3d::Zero();
  double frame_yaw = 0.0;
};

}  // namespace stoft::control
