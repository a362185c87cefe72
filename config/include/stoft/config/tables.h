#pragma once
// The schema tables of each layer's Options structs (config/schema.h), one function per struct,
// grouped by the layer that owns the struct. Each returns the same table every call. Names are
// relative to the struct; run_config.h mounts them into the tree.

#include "stoft/config/control_tables.h"
#include "stoft/config/schema.h"
#include "stoft/planners/ball.h"
#include "stoft/planners/bezier.h"
#include "stoft/planners/kick.h"
#include "stoft/planners/stoft.h"
#include "stoft/sim/foot_kick.h"
#include "stoft/sim/locomotion.h"
#include "stoft/sim/robot_kick.h"
#include "stoft/solvers/options.h"

namespace stoft::config {

// planners/
const Table<planners::Limits>& limits_table();
const Table<planners::PenaltyWeights>& penalty_weights_table();
const Table<planners::RefinementPolicy>& refinement_table();
// The swing's shape and weights (SwingSpec without its per-kick points and limits).
const Table<planners::SwingSpec>& swing_table();
const Table<planners::BallParams>& ball_table();
const Table<planners::StrategyParams>& strategy_table();
const Table<planners::KickPlacement>& placement_table();
const Table<planners::BezierKickOptions>& baseline_table();
// `stoft plan`'s problem: the keys of a problem file (mode, start.*, kick_pos, kick_vel,
// foothold.*, limits.*, rho, weights.*, ...), which its --problem, --set and --grid read.
// other_leg (a list of capsules) and the datasets' name/id are not settings of this table.
const Table<planners::SwingSpec>& problem_table();

// solvers/
const Table<solvers::Options>& solver_table();

// control/: config/control_tables.h

// perception/ (through sim::PerceptionConfig, config/src/perception_tables.cpp)
const Table<perception::ImageEffects>& image_effects_table();
const Table<perception::BallDetectorOptions>& ball_detector_table();
const Table<perception::GoalDetectorOptions>& goal_detector_table();
// The kick scenarios' perception: mode, camera, effects.*, ball_detector.*, goal_detector.*.
const Table<sim::PerceptionConfig>& perception_table();

// sim/
const Table<sim::NoiseParams>& noise_table();
const Table<sim::ContactParams>& contact_table();
// The lab's episode: the shot (angle, distance), the scenario's settings and every table above
// that it holds (planner, limits, solver, ball, noise, strategy, placement, baseline, contact).
const Table<sim::FootKickConfig>& foot_kick_table();
// The whole robot: the lab's tree plus robot.*, controller.* and mpc.*.
const Table<sim::RobotKickConfig>& robot_kick_table();
// The standing and walking robot (stoft sim --scenario stand|walk): scenario.*, command.*,
// push.*, sensor_noise.*, scene.*, controller.*, mpc.*.
const Table<sim::LocomotionConfig>& locomotion_table();

}  // namespace stoft::config
