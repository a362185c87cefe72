#pragma once
// The kick chain: what turns a ball and a target into a swing of the kicking foot, shared by the
// floating-foot lab, the robot's controller and the hardware runtime.
//
//   decide:  strategy (foot, toe or inside) -> shot velocity -> foot velocity at impact from the
//            restitution law (eq. contact_vel) -> where the ball must sit in the kicking hip's
//            frame (KickPlacement) and the foot's yaw at impact
//   plan:    the swing A -> B -> C for the leg's present state A and foothold C: the STOFT plan
//            (plan_swing) or the baseline's fixed Bezier kick (plan_bezier_kick)
//
// Two planners behind one interface, chosen by name from a registry (`stoft`, `baseline`).
//
// Frames. The task is given in a heading frame: a ground frame (z up, the ground at z = 0) whose
// x axis is the robot's heading. The plan is made in the kicking leg's hip frame (axes of the
// heading frame, origin at the hip joint centre). A left-foot kick is planned as the right
// foot's mirror image (y -> -y): the spec, the other leg's capsules and the plan are in the
// mirrored frame, and `mirror()` maps points and velocities between the two.
//
// Nothing here allocates per control tick except the planner itself (plan_swing allocates its
// problem); the controller calls plan() at its replanning rate, not every tick.

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "stoft/planners/ball.h"
#include "stoft/planners/bezier.h"
#include "stoft/planners/stoft.h"

namespace stoft::planners {

enum class KickPlannerKind {
  stoft,     // the strategy, the shot and the STOFT plan
  baseline,  // the straight forward Bezier kick of planners/bezier.h (no redirection)
};
std::string_view to_string(KickPlannerKind kind);
std::optional<KickPlannerKind> kick_planner_from_string(std::string_view name);
// Every planner, in the order sweeps run them.
inline constexpr KickPlannerKind kKickPlanners[] = {KickPlannerKind::stoft,
                                                    KickPlannerKind::baseline};

// Where the kicking hip stands relative to the ball, per kick style (the right foot's frame;
// mirrored for the left foot): the kick point B sits at a fixed spot ahead of the hip at the
// ball centre's height, and the ball one contact distance (ball radius + foot radius) beyond B
// along the shot direction.
struct KickPlacement {
  // Toe kick: the paper's ball 0.3 m ahead for a straight kick gives B at
  // 0.3 - 0.1125 - 0.05 = 0.1375 m ahead.
  double toe_kick_point_x = 0.1375;
  // Inside kick: further ahead, so the sideways follow-through passes in front of the standing
  // foot (its toe 0.13 m ahead of the hip).
  double inside_kick_point_x = 0.25;
  // Sideways offset of B from the hip (m, towards the other leg for positive values), both styles.
  double kick_point_y = 0.0;
  bool validate(std::string* why) const;
};

struct KickChainOptions {
  BallParams ball;  // the planner's nominal ball
  StrategyParams strategy;
  KickPlacement placement;
  // Ball speed the shot asks for at the target (shot_velocity's arrival_speed).
  double arrival_speed = 1.0;
  // Effective mass of the striking foot along the impact (kg). Eq. (contact_vel) is the law of
  // a foot much heavier than the ball (0 here); a foot of mass M launches a ball of mass m at
  // rest at (1 + alpha) M / (M + m) times its speed, so the chain asks for (1 + m / M) times
  // the heavy-foot speed. A leg swung by its controller strikes with about the mass its sweep
  // measures (sim/robot_kick.h).
  double foot_mass = 0.0;
  // The baseline's fixed kick, straight ahead with the right toe (m/s at impact).
  double baseline_kick_speed = 3.0;
  BezierKickOptions baseline;
  // Limits, weights, foot radius, workspace and floor of the swing (B and its velocity, A, C
  // and the other leg are filled per kick).
  SwingSpec swing = default_kick_spec();
  solvers::Options solver;  // for plan_swing
  bool validate(std::string* why) const;
};

// The kick asked for, in the heading frame.
struct KickTask {
  Eigen::Vector3d ball = Eigen::Vector3d(0.0, 0.0, 0.1125);  // ball centre, at rest
  Eigen::Vector3d target = Eigen::Vector3d(3.0, 0.0, 0.0);   // point the ball should pass
  std::optional<Foot> foot;        // overrides the strategy's foot
  std::optional<KickStyle> style;  // overrides the strategy's style
  double impact_speed = 0.0;       // foot speed at impact instead of the shot's (0: the shot's)
};

// What the strategy decided, before any leg state is known.
struct KickDecision {
  KickChoice choice;
  bool mirrored = false;  // left foot: planned as the right foot's mirror image
  Eigen::Vector3d shot_direction = Eigen::Vector3d::UnitX();   // horizontal unit, heading frame
  Eigen::Vector3d foot_velocity = Eigen::Vector3d::Zero();     // v_B, heading frame
  Eigen::Vector3d ball_velocity = Eigen::Vector3d::Zero();     // predicted after impact
  // The ball centre in the kicking hip's frame (heading axes) at the planned stance: the hip
  // should stand at ball - ball_in_hip.
  Eigen::Vector3d ball_in_hip = Eigen::Vector3d::Zero();
  // Heading of the foot (toe direction) at impact in the heading frame (rad): the shot's for a
  // toe kick, a quarter turn off it for an inside kick (the inside faces the shot).
  double strike_yaw = 0.0;
};

// One swing to plan: the leg's state and the world around it, in the kicking hip's frame of the
// heading axes (not mirrored: plan() mirrors what a left-foot kick needs).
struct KickSwingInput {
  FootState start;  // A: the planned point's present state
  FootState end;    // C: the foothold (at rest)
  Eigen::Vector3d ball = Eigen::Vector3d::Zero();  // ball centre now
  std::vector<Capsule> other_leg;  // the standing leg, in this frame
  // Hip height above the ground (m): sets the floor of the planned point.
  double hip_height = model::LegGeometry{}.nominal_hip_height;
};

struct KickSwing {
  SwingSpec spec;  // as planned (mirrored for a left-foot kick)
  SwingPlan plan;  // in the spec's frame
  bool mirrored = false;
  // The plan's state at time t, back in the input's (unmirrored) frame.
  TrajectoryPoint at(double t) const;
};

// Mirror image y -> -y.
inline Eigen::Vector3d mirror(const Eigen::Vector3d& v, bool mirrored) {
  return mirrored ? Eigen::Vector3d(v.x(), -v.y(), v.z()) : v;
}

class KickPlanner {
 public:
  virtual ~KickPlanner() = default;
  virtual KickPlannerKind kind() const = 0;
  const KickChainOptions& options() const { return options_; }

  // The strategy's decision for `task`. False with *why (the field or the reason named) when the
  // task cannot be served: a target behind the robot, a shot slower or faster than the limits
  // allow, an invalid override.
  virtual bool decide(const KickTask& task, KickDecision* decision, std::string* why) const = 0;

  // The swing for `decision` from the leg's present state. Never throws: a kick spec the planner
  // refuses (B out of reach, inside the other leg, a kick too fast) gives
  // PlanStatus::invalid_input with the reason; a plan that breaks a limit is returned with its
  // status (check plan.ok()).
  virtual KickSwing plan(const KickDecision& decision, const KickSwingInput& input) const = 0;

 protected:
  explicit KickPlanner(const KickChainOptions& options) : options_(options) {}
  // The swing spec of `decision` for `input` (mirrored as the decision says); false and *why
  // when kick_spec_for_shot or the spec refuses it.
  bool swing_spec(const KickDecision& decision, const KickSwingInput& input, SwingSpec* spec,
                  std::string* why) const;
  KickChainOptions options_;
};

// The planner of `kind` (the options are validated: nullptr with *why otherwise).
std::unique_ptr<KickPlanner> make_kick_planner(KickPlannerKind kind,
                                               const KickChainOptions& options,
                                               std::string* why);

}  // namespace stoft::planners
