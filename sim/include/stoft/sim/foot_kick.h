#pragma once
// The floating-foot kick lab's episode (scenario `foot-kick`): a ball on the ground, a goal at
// `distance` and `angle` from the ball along the robot's heading, and the kicking foot driven
// along a planned swing in the fixed hip frame. One episode: plan the shot, drive the foot,
// simulate until the ball crosses the goal line, stops, or a timeout, and score.
//
// World frame: x along the robot's heading, z up, origin on the ground under the ball's
// nominal centre, so the goal of planners::goal_at(distance, angle) is `distance` from the
// ball. The robot stands where the kick strategy wants the ball (see KickPlacement); its hip
// stays fixed (a floating foot, no body).
//
// Noise, drawn from the episode's seed (std::mt19937_64, own variates, sim/random.h): the
// ball's true position differs from the one the planner is given (placement/perception
// error), and the ball's restitution, rolling resistance and the grass's sliding friction
// differ from the planner's nominal BallParams.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "stoft/model/leg.h"
#include "stoft/planners/ball.h"
#include "stoft/planners/bezier.h"
#include "stoft/planners/kick.h"
#include "stoft/planners/stoft.h"
#include "stoft/sim/mujoco.h"
#include "stoft/sim/scene.h"
#include "stoft/sim/scoring.h"

namespace stoft::sim {

using planners::KickPlannerKind;
using planners::KickPlacement;

struct NoiseParams {
  bool enabled = true;
  // Ball position error per horizontal axis, normal, truncated at 3 sigma (m). A robot's ball
  // estimate at 0.3 m is good to millimetres; 5 mm tilts the impact normal by up to 5 deg.
  double ball_position_sigma = 0.005;
  // Restitution uniform in nominal +- this (the ball's pressure and the shoe vary).
  double restitution_spread = 0.05;
  // Rolling deceleration uniform in nominal * (1 +- this) (grass length, moisture).
  double rolling_spread = 0.2;
  // Sliding friction of the ball on grass, uniform in [lo, hi].
  double sliding_friction_lo = 0.6;
  double sliding_friction_hi = 1.0;
  bool validate(std::string* why) const;
};

// planners::BallParams' defaults with skid_friction = ContactParams' nominal grass friction.
planners::BallParams nominal_ball();

struct FootKickConfig {
  double angle = 0.0;     // goal direction from the heading (rad, positive left), |angle| <= pi/2
  double distance = 3.0;  // ball to goal centre (m)
  KickPlannerKind planner = KickPlannerKind::stoft;
  std::uint64_t seed = 1;
  NoiseParams noise;

  // Nominal: what the planner knows, and the sim without noise. The planner's model includes
  // the skid of a ball struck through its centre, with the grass's nominal friction.
  planners::BallParams ball = nominal_ball();
  planners::StrategyParams strategy;
  KickPlacement placement;
  ContactParams contact;
  solvers::Options solver;  // for plan_swing
  // The swing's limits, time weight, penalty weights and shape (its A, B, C and other leg are
  // filled per kick): default_kick_spec()'s, so the lab plans as the paper's toe kick does.
  planners::SwingSpec swing = planners::default_kick_spec();
  // Ball speed the shot asks for at the goal line (shot_velocity's arrival_speed): enough to
  // roll into the net with the rolling resistance 20 % high (the noise) at 8 m (0.5 m/s
  // left there), slow enough that a 3 m kick needs only ~2.6 m/s of launch.
  double arrival_speed = 1.0;
  // The baseline's fixed kick, straight ahead: the paper's hardware kick speed. (Its 3.5 m/s
  // simulated toe kick cannot stop within the leg's reach at a_max on a straight line: the
  // follow-through needs v^2 / (2 a_max) = 0.41 m beyond the kick point.)
  double baseline_kick_speed = 3.0;
  planners::BezierKickOptions baseline;

  // The kick chain's options these fields make (the lab plans with default_kick_spec()'s leg).
  planners::KickChainOptions chain_options() const;

  bool textured = false;     // SceneSpec::textured: for rendering
  double timestep = 0.0005;  // s: 2 kHz keeps the drop-test restitution within 0.02
  double settle_time = 0.2;  // s the ball rests on the grass before the swing starts
  double timeout = 30.0;     // s after the swing starts (a ball that rolls on is still out)
  // Ball at rest: below this speed (m/s) after the kick the episode ends.
  double rest_speed = 0.01;
  bool validate(std::string* why) const;
};

// How an episode ended.
enum class Outcome {
  scored,        // crossed the goal line in the mouth
  wide,          // crossed the goal line outside the posts
  over,          // crossed the goal line above the bar
  stopped,       // came to rest before the goal line
  timeout,       // still rolling at the timeout
  missed_ball,   // the foot never touched the ball
  not_kicked,    // the plan was refused (infeasible, failed, invalid) and not executed
  error,         // the simulation could not be built (the reason says why)
};
std::string_view to_string(Outcome outcome);

struct FootKickResult {
  double angle = 0.0;  // rad
  double distance = 0.0;
  KickPlannerKind planner = KickPlannerKind::stoft;
  std::uint64_t seed = 0;
  planners::Foot foot = planners::Foot::right;
  planners::KickStyle style = planners::KickStyle::toe;
  std::string strategy_reason;
  planners::PlanStatus plan_status = planners::PlanStatus::failed;
  std::string plan_reason;
  double planned_impact_speed = 0.0;  // |v_B| of the plan (m/s)
  double planned_impact_time = 0.0;   // s after the swing starts
  double swing_time = 0.0;
  // Measured in the sim (NaN when it did not happen).
  double measured_impact_speed = 0.0;  // foot speed at the first foot-ball contact
  double measured_impact_time = 0.0;
  double ball_speed_after = 0.0;       // ball speed when the foot contact ends
  double predicted_ball_speed = 0.0;   // |ball_velocity_after(nominal ball, 0, planned v_B)|
  double ball_direction_error = 0.0;   // launch direction vs the shot direction (rad, signed)
  std::optional<double> crossing_y;    // where the centre crossed the goal plane (m)
  std::optional<double> crossing_z;
  bool scored = false;
  Outcome outcome = Outcome::error;
  std::string error;  // for Outcome::error
  // The noise the episode drew.
  Eigen::Vector3d ball_offset = Eigen::Vector3d::Zero();
  double restitution = 0.0;
  double rolling_deceleration = 0.0;
  double sliding_friction = 0.0;
  double sim_time = 0.0;  // simulated seconds after the swing started
  int warnings = 0;       // MuJoCo warnings raised (should be 0)
};

// The shot's fields from the ball's crossing of the goal's plane: where it crossed, whether it
// scored, and the outcome (scored, wide of the posts, or over the bar).
void record_crossing(const GoalCrossing& crossing, const planners::Goal& goal, FootKickResult* result);

// One simulated step, for logs and rendering (world frame).
struct EpisodeSample {
  double t = 0.0;  // s since the swing started (negative while the ball settles)
  Eigen::Vector3d foot = Eigen::Vector3d::Zero();  // planned point (foot sphere centre)
  Eigen::Vector3d foot_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d ball = Eigen::Vector3d::Zero();
  Eigen::Vector3d ball_velocity = Eigen::Vector3d::Zero();
  bool foot_contact = false;
};
// Watches an episode (logs, rendering). Called from the episode's thread.
class EpisodeObserver {
 public:
  virtual ~EpisodeObserver() = default;
  // After every step.
  virtual void step(const mjModel& model, const mjData& data, const EpisodeSample& sample) = 0;
  // Once, after the last step, with the final state.
  virtual void finish(const mjModel& model, const mjData& data) = 0;
};

// The scene an episode will simulate and the plan it will execute, without simulating. The
// leg is model::LegGeometry's default, the one planners::default_kick_spec() plans for.
// False with *why when the config is refused (a refused kick spec or a failed plan is not a
// refusal: it is recorded in `plan` and *result, and the episode does not kick). Fills the
// config, strategy, plan and noise fields of *result.
struct FootKickSetup {
  SceneSpec scene;
  planners::SwingSpec spec;  // in the planning frame (the left foot's is mirrored)
  planners::SwingPlan plan;
  planners::KickChoice choice;
  bool mirrored = false;  // left foot: planned in the mirror image (y -> -y)
  Eigen::Vector3d shot_direction = Eigen::Vector3d::UnitX();  // world, horizontal
  Eigen::Vector3d planned_ball_velocity = Eigen::Vector3d::Zero();  // world
};
bool prepare_foot_kick(const FootKickConfig& config, FootKickSetup* setup, FootKickResult* result,
                       std::string* why);

// Runs one episode. Never throws; a refused config gives Outcome::error with the reason.
// `compiler` serializes MJCF compilation across the threads that share it.
FootKickResult run_foot_kick(const FootKickConfig& config, MjcfCompiler& compiler,
                             EpisodeObserver* observer = nullptr);

}  // namespace stoft::sim
