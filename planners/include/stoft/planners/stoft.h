#pragma once
// The STOFT planner (paper section III): a two-piece minimum-jerk (MINCO, s = 3) foot
// trajectory A -> B -> C whose durations (and optional free waypoints) are optimized under
// penalty integrals, eq. (obj_func):
//
//   J = sum_l int |phi_l'''|^2 dt + rho sum_l T_l + sum_* lambda_* I_*
//
// with I_* the trapezoid-quadrature time integrals of the penalty terms: time bound, speed,
// acceleration, self-collision with the other leg (capsules), leg workspace (sphere about the
// hip) and, added here, the floor (the paper does not list it; a swing foot must not dig into
// the ground, and the kick lab executes these trajectories against a real floor).
//
// Kick mode pins B's position and velocity (eqs. phi_con, phi_con_v); walk mode pins only the
// apex position, so walking and kicking share one planner. Everything is expressed in the
// swinging leg's hip frame (DESIGN.md "Frames and units").

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "stoft/model/leg.h"
#include "stoft/planners/trajectory.h"
#include "stoft/planners/vector_unit.h"
#include "stoft/solvers/options.h"

namespace stoft::planners {

// The ranges SwingSpec::validate accepts beyond sign and finiteness: wide enough for any robot
// foot, narrow enough that every product the planner forms (durations from t_max, penalties
// normalized by the limits, weights grown by the continuation) stays finite.
// The lower bounds keep the starting durations (about |v| / a_max) and the normalized
// penalties finite: a_max = 1e-300 made the starting cost NaN.
inline constexpr double kMinSpeedLimit = 1e-3;           // limits.v_max (m/s)
inline constexpr double kMaxSpeedLimit = 100.0;          // limits.v_max (m/s)
inline constexpr double kMinAccelerationLimit = 1e-3;    // limits.a_max (m/s^2)
inline constexpr double kMaxAccelerationLimit = 1e4;     // limits.a_max (m/s^2)
inline constexpr double kMinDurationLimit = 1e-3;        // limits.t_max (s)
inline constexpr double kMaxDurationLimit = 100.0;       // limits.t_max (s)
inline constexpr double kMaxWeight = 1e12;               // rho and every weights.* entry
inline constexpr double kMaxLength = 100.0;              // foot_radius, workspace_radius,
                                                         // |floor_height|, capsule radii (m);
                                                         // points within +-1e5 m

struct Limits {
  double v_max = 5.0;   // foot speed limit (m/s)
  double a_max = 15.0;  // foot acceleration limit (m/s^2)
  double t_max = 1.2;   // bound on each segment duration (s)
};

// Penalty weights lambda_* of eq. (obj_func). The penalties act on normalized violations (see
// planners/penalty.h) so one set of weights serves slow and fast kicks. These are the weights
// a plan starts from; where one proves too small for a kick, SwingSpec::penalty_rounds raises
// it. Weak starting weights keep the cost well conditioned, so most kicks converge in a few
// dozen iterations and only the kicks that need it pay for stiffer weights, on the limit that is
// actually violated (stiff weights from the start end solves early in narrow valleys).
struct PenaltyWeights {
  double time_bound = 3e3;
  double velocity = 3e3;
  double acceleration = 3e3;
  double collision = 3e3;
  double workspace = 3e3;
  double floor = 3e3;
};

// The most free waypoints per segment a spec may ask for (SwingSpec::extra_waypoints and
// max_extra_waypoints): each one adds nine variables and two pieces, and the hard-constrained
// backends' time grows steeply with them.
inline constexpr int kMaxExtraWaypoints = 4;

// The most capsules SwingSpec::other_leg may hold (the planner screens them in fixed storage).
inline constexpr int kMaxOtherLegCapsules = 8;

// How plan_swing moves between weight rounds and finer families (more free waypoints) when a
// round ends with a limit broken, and how it solves the finer families. The defaults were
// chosen on a seeded problem set (bench/plan_tuning.cpp measures a change); each field says
// what it trades. The finer family holds every plan of the coarser one (swing_problem.h), so
// refining never loses a plan, only time.
struct RefinementPolicy {
  // After the first round, a speed, acceleration or duration limit broken by at most this many
  // of its tolerances gets one more weight round at the same waypoint count, which usually
  // clears it; broken by more, the plan goes to the finer family at once. Larger: more kicks
  // stay with fewer pieces at the price of more rounds.
  double one_round_rate_excess = 2.0;
  // A first round that leaves the foot deeper than this inside the other leg (m) refines at
  // once, with the collision weight already grown: clearing the leg by that much bends the
  // two-piece path so far that its acceleration breaks a_max anyway.
  double refine_clearance_depth = 0.03;
  // With only a length limit broken (clearance, workspace, floor), weight rounds go on while
  // each cuts the excess to at most this share of the round before; a round that does not
  // refines. Closer to 1: more rounds before refining.
  double stalled_excess_ratio = 0.9;
  // The first round of a level that can still be refined is also looked at after this many
  // iterations (backends that call solvers::Options::on_iteration, the in-tree L-BFGS): a plan
  // that already calls for refining stops there and the finer family starts from it. 0: no
  // early look. Too early a look refines kicks that would have planned with fewer pieces.
  int early_refine_iteration = 20;
  // Levels with free waypoints solve to relative_cost_tolerance times this factor, at most
  // refined_tolerance_cap unless the caller's own tolerance is looser: their cost is nearly
  // flat along a valley (a split time sliding with its waypoint), where the last iterations
  // buy decreases that do not change the plan. 1 keeps the caller's tolerance on every level.
  double refined_tolerance_factor = 300.0;
  double refined_tolerance_cap = 3e-5;

  // False with a reason naming the field: the ratios and depth finite and > 0 (the stall ratio
  // in (0, 1]), the factor >= 1, the iteration in [0, 10000].
  bool validate(std::string* why) const;
};

// A capsule: the segment a-b swept by a sphere of `radius`.
struct Capsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

struct FootState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
};

enum class SwingMode { kick, walk };

// Shape of the penalty on a normalized violation g (planners/penalty.h). A C2 penalty is
// required. The paper's max(g, 0)^3 is C2 but vanishes so fast near zero that holding a limit to
// 1 % needs weights near 1e9 (NOTES.md: with weak weights the optimum cheats). The default is
// the C2 "smoothed L1" of GCOPTER: cubic-quartic on (0, mu), linear beyond, an exact penalty
// (a finite weight holds the limit to within mu) with bounded curvature.
enum class PenaltyShape { smoothed_l1, cubic };
std::string_view to_string(PenaltyShape shape);
std::string_view to_string(SwingMode mode);

struct SwingSpec {
  SwingMode mode = SwingMode::kick;
  FootState start;                                      // A: the current foot state
  Eigen::Vector3d via = Eigen::Vector3d::Zero();        // B: kick point, or walking apex
  Eigen::Vector3d via_velocity = Eigen::Vector3d::Zero();  // B's pinned velocity (kick only)
  FootState end;                                        // C: the foothold state
  Limits limits;
  // Time weight rho (cost per second of swing). Larger = faster, harsher swings.
  double rho = 2000.0;
  PenaltyWeights weights;
  PenaltyShape penalty_shape = PenaltyShape::smoothed_l1;
  // mu of the smoothed L1, in normalized-violation units (1 cm for lengths, so 0.3 mm; 3 % of
  // v_max^2 for speeds). Wider is faster to solve; the optimum may sit up to mu past a limit.
  double penalty_smoothing = 3e-2;
  int samples_per_piece = 16;  // kappa: quadrature intervals per piece
  double foot_radius = 0.05;   // eps_r: the foot as a sphere about the planned point (m)
  std::vector<Capsule> other_leg;  // obstacles for self-collision, at most kMaxOtherLegCapsules
  Eigen::Vector3d hip_center = Eigen::Vector3d::Zero();
  double workspace_radius = 0.85;  // eps_h (m); default_kick_spec() derives it from the leg
  // Lowest allowed z of the planned point (the foot sphere resting on the ground).
  double floor_height = -0.69;
  // Free waypoints inserted inside each of the two segments (0 = the paper's M = 2).
  int extra_waypoints = 0;
  // Continuation on the penalty weights: when a solve ends with a limit violated, the weights of
  // the violated terms grow by penalty_growth and the solve resumes from where it stopped, up to
  // penalty_rounds solves per waypoint count. An exact penalty holds a limit only once its weight
  // exceeds the limit's multiplier, which varies with the kick; this finds it per problem.
  // While max_extra_waypoints allows a finer family, `refinement` decides when a plan moves on
  // to it instead of growing weights.
  int penalty_rounds = 5;
  double penalty_growth = 10.0;
  // When the plan still breaks a limit, add one free waypoint per segment and solve again from
  // the coarser plan, up to this many in all. Fast lofted kicks near the edge of the workspace
  // need the extra shape the paper's M = 2 family lacks.
  int max_extra_waypoints = 1;
  RefinementPolicy refinement;
  // Which vector unit runs the sample passes; the plan is the same with any.
  VectorUnit vector_unit = VectorUnit::automatic;

  // False with a reason naming the field (e.g. "via_velocity: speed 6 exceeds v_max 5"). Besides
  // signs and finiteness it holds the ranges above (kMaxSpeedLimit ...), samples_per_piece to
  // [2, 1000], penalty_rounds to [1, 20], penalty_growth to [1, 1e3], penalty_smoothing to
  // (0, 1], extra_waypoints, max_extra_waypoints to [0, kMaxExtraWaypoints], `refinement`
  // (its reasons prefixed "refinement.") and a vector_unit this CPU has.
  bool validate(std::string* why) const;
};

// The paper's toe kick (ball 0.3 m ahead, 3.5 m/s) with the right foot, other leg standing.
SwingSpec default_kick_spec();
// A walking swing of the right foot: `step` is the foothold displacement, `apex` the height of
// B above the start-end midpoint.
SwingSpec default_walk_spec(const Eigen::Vector3d& step, double apex);
// The other (left) leg's capsules (thigh, shank, foot) in the right hip frame for the given
// joint angles of that leg.
std::vector<Capsule> other_leg_capsules(const model::LegGeometry& geometry,
                                        const model::LegJoints& joints);

// How the limits enter the problem.
enum class Formulation {
  // Eq. (obj_func): the limits are penalty integrals in the cost (the paper's method).
  penalty,
  // The reference: minimize the jerk integral + rho sum T subject to the same limits as
  // sampled hard constraints c(x) <= 0 (normalized like the penalties, no sampling margins),
  // with exact Jacobians, for constrained backends (Ipopt, NLopt SLSQP). plan_swing picks it
  // when the chosen backend handles constraints.
  constrained,
};
std::string_view to_string(Formulation formulation);

enum class PlanStatus {
  converged,      // solver converged and every limit holds
  feasible,       // solver stopped early but every limit holds
  infeasible,     // a limit is violated (the reason says which)
  failed,         // the solver failed (the reason says why)
  invalid_input,  // the spec was refused (the reason names the field)
};
std::string_view to_string(PlanStatus status);

// What a user checks on a plan, measured densely on the returned trajectory (not only at the
// quadrature samples).
struct PlanCheck {
  double max_speed = 0.0;          // m/s
  double max_accel = 0.0;          // m/s^2
  double min_clearance = 0.0;      // foot sphere surface to the nearest capsule surface (m)
  double max_hip_distance = 0.0;   // planned point to hip centre (m)
  double min_floor_margin = 0.0;   // planned point height above floor_height (m)
  double max_duration = 0.0;       // longest segment (s)
  double backswing = 0.0;  // furthest travel against the kick direction before B (m, >= 0)
};

struct SwingPlan {
  PlanStatus status = PlanStatus::failed;
  std::string reason;
  int penalty_rounds = 0;         // solves run (continuation rounds, over all refinements)
  int extra_waypoints = 0;        // free waypoints per segment of the returned plan
  Trajectory trajectory;
  std::vector<double> durations;  // every MINCO piece
  double impact_time = 0.0;       // time at B
  double swing_time = 0.0;        // total duration
  double cost = 0.0;              // J at the optimum (penalties included)
  // int |jerk|^2 + rho sum T: the objective without penalties, comparable across formulations.
  double objective = 0.0;
  Formulation formulation = Formulation::penalty;
  PlanCheck check;
  solvers::Summary summary;  // of the last round; iterations, evaluations and time summed
  bool ok() const { return status == PlanStatus::converged || status == PlanStatus::feasible; }
};

// Tolerances `plan_swing` uses to call a trajectory feasible.
struct FeasibilityTolerance {
  double speed = 0.01;      // relative over v_max
  double accel = 0.02;      // relative over a_max
  double clearance = 1e-3;  // m below zero
  double workspace = 1e-3;  // m beyond eps_h
  double floor = 1e-3;      // m below the floor
  double duration = 1e-3;   // relative over t_max
};

// Upper bounds on the trajectory's maxima and lower bounds on its minima over the whole of every
// piece (not only at samples: see stoft.cpp for the between-sample bounds), so that a plan that
// passes them holds its limits everywhere. A trajectory with a non-finite number has NaN
// figures.
PlanCheck check_trajectory(const SwingSpec& spec, const Trajectory& trajectory, int impact_piece);

// Plans one swing. Never throws; a refused spec gives PlanStatus::invalid_input. A caller's
// Options::on_iteration sees the iterations of every solve of the plan (each counts from 1);
// returning false ends that solve. Options::time_limit_s (0: none) is the budget of the whole
// plan, all solves and the planner's work between them: each solve gets what is left, and a
// plan that runs out returns what it has, checked like any other (its reason says so); the
// solvers look at the clock once per iteration, so a plan can overrun by about one.
// The status is honest: converged or feasible only when check_trajectory, whose figures bound
// the trajectory between its samples, finds every limit within `tolerance`; failed when any
// figure is NaN or inf, the start is not finite, or the solver could not take a step from it.
SwingPlan plan_swing(const SwingSpec& spec, const solvers::Options& options = {},
                     const FeasibilityTolerance& tolerance = {});

}  // namespace stoft::planners
