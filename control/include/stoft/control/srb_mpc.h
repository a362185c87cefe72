#pragma once
// The single-rigid-body convex MPC of the paper's section II-B (equations srbd, constrain, mpc):
// stance-foot wrenches for the next control period from a 10-knot prediction of the trunk.
//
// Model. State x = [Theta, p, omega, v, g_state] (13): Z-Y-X Euler angles [roll, pitch, yaw], CoM
// position (world), angular velocity (world), CoM velocity (world), and the constant -g as a
// 13th state so that gravity enters the dynamics linearly (x_{k+1} = A x_k + B u_k with no
// affine term). The paper writes omega in the body frame; with roll and pitch small (the
// premise of the linearization) the yaw frame stands in for the body frame, and carrying
// omega in the world frame with the yaw-rotated inertia I_w = R_z I_b R_z' is the same model to
// first order (the convex-MPC form of Di Carlo et al., the paper's reference):
//   Theta' = R_z(psi)' omega,  p' = v,  d/dt (I_w omega) = sum r_i x f_i + tau_i,  m v' = sum f_i + m g.
// Each knot is linearized about the yaw it is predicted to have (current yaw + commanded yaw
// rate x time), so a turning robot's inertia and Euler-rate map rotate along the horizon.
//
// Inputs per stance foot (5): the ground reaction force f (world, 3) and the moment about the
// foot's own y and z axes (tau_y, tau_z). A line foot cannot push a moment about its long axis,
// so tau_x = 0 in the foot frame holds by construction: the world moment is
// tau_y R_f e_y + tau_z R_f e_z. Swing feet have no variables at all (the paper's "swing legs'
// inputs removed"), so the QP has 5 variables per stance foot per knot (<= 100).
//
// Constraints per stance foot and knot (eq. constrain): friction pyramid |f_x|, |f_y| <= mu f_z
// (world axes, flat ground), 0 <= f_z <= f_max, the line-foot moment -toe f_z <= tau_y <=
// heel f_z (the centre of pressure stays between heel and toe) and |tau_y| <= tau_max, and
// |tau_z| <= mu_rot f_z. Eight rows plus the bounds on f_z and tau_y (as variable bounds); each
// row has two non-zeros, and the QP says so (QpProblem::row_pattern).
//
// Discretization: exact zero-order hold. The continuous A is nilpotent (A^3 = 0: orientation
// integrates omega, position integrates velocity, velocity integrates gravity; nothing feeds
// back), so exp(A dt) = I + A dt + A^2 dt^2 / 2 and the ZOH input matrix is B dt + A B dt^2/2,
// exactly, at the price of forward Euler. Forward Euler (Hector's choice) drops the dt^2/2
// terms: a force then reaches the position only one knot later and gravity's dt^2/2 drop is
// missing, errors of ~g dt^2/2 = 8 mm per knot at dt = 0.04 s that the position weights would
// fight.
//
// Horizon and dt: 10 knots of 0.04 s = 0.4 s, one gait cycle of the reference controllers
// (Hector: gait period 0.4 s, 10 x 0.04 s), so every prediction sees one touchdown and one
// lift-off of each leg; shorter knots would shorten the lookahead at the same QP size.
//
// Formulation: condensed (states eliminated, inputs only). The dense QP then has <= 100
// variables with a positive definite H (R > 0), which the in-tree dual active-set solver
// handles in one Cholesky; the sparse form would add 130 states and 130 equality rows. H is
// built in O(N^2) blocks (H_ij = B_i' W_{i+1} S_{i+1,j}, W the backward sum of the state
// weights), not by multiplying out the 130 x 100 prediction matrix.
//
// Cost: sum_k 1/2 (||x_{k+1} - x_ref,k+1||_Q^2 + ||u_k - u_w,k||_R^2): the paper's eq. mpc halved
// (same minimizer), Q and R diagonal, with R about the weight-carrying input u_w (see
// SrbMpcOptions::regularize_about_weight; false gives the paper's ||u_k||_R exactly).
//
// Reference: the CoM starts at reference.position (the caller passes the current position to
// track a velocity, a held setpoint to stand) and moves with reference.velocity, rotated with
// the reference yaw rate; height stays at reference.position.z; roll and pitch zero; yaw from
// reference.yaw at the commanded rate. Foot positions relative to the CoM at knot k use the CoM
// shifted by the reference's displacement (r = p_foot - (p_now + p_ref,k - p_ref,0)), which
// keeps the moment arms right while walking without making r x f bilinear.
//
// After construction, update() allocates nothing with the "inhouse" QP backend (Ipopt, the
// reference backend, allocates inside its solve) and never throws.

#include <array>
#include <chrono>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "stoft/solvers/qp.h"

namespace stoft::control {

inline constexpr int kSrbStates = 13;
inline constexpr int kMpcFeet = 2;
inline constexpr int kFootInputs = 5;  // f_x, f_y, f_z (world), tau_y, tau_z (foot frame)
inline constexpr int kFootRows = 8;    // friction pyramid 4, line-foot moment 2, yaw moment 2

using SrbVector = Eigen::Matrix<double, kSrbStates, 1>;

struct SrbMpcOptions {
  // Rigid body: total mass (kg) and inertia about the CoM in the trunk frame (kg m^2). The
  // controller fills these from the model; the defaults are a 40 kg, 1.5 m biped's guess.
  double mass = 40.0;
  Eigen::Matrix3d inertia = Eigen::Vector3d(1.6, 1.4, 0.35).asDiagonal();
  double gravity = 9.81;  // m/s^2

  int horizon = 10;   // knots
  double dt = 0.04;   // s per knot (see the header comment)

  // Contact limits (eq. constrain).
  double mu = 0.5;          // translational friction, pyramid half-width
  double mu_rot = 0.03;     // |tau_z| <= mu_rot f_z (m): torsional friction of a ~0.15 m foot
  double f_min = 0.0;       // N, lower bound on each stance f_z
  double f_max = 500.0;     // N
  double tau_max = 30.0;    // N m, |tau_y| (ankle pitch torque bound)
  double toe_length = 0.09;   // m ahead of the foot point: tau_y >= -toe_length f_z
  double heel_length = 0.06;  // m behind it: tau_y <= heel_length f_z

  // Weights (diagonal Q per state group, R per input). Q is Hector's (NOTES.md). R is not:
  // Hector's 1e-4 per N^2 on a 40 kg robot makes shifting weight between the feet (the only
  // roll moment a line-footed biped has: 150 N of redistribution for a 5 cm lateral CoM error)
  // cost ten times the position error it fixes, and the measured standing MPC then held a
  // lateral offset by leaning on f_y and drifted away. 2e-6 puts R (m g)^2 where the MIT
  // Cheetah's 4e-5 puts its 9 kg robot's weight.
  Eigen::Vector3d weight_orientation = Eigen::Vector3d(100.0, 100.0, 250.0);
  Eigen::Vector3d weight_position = Eigen::Vector3d(200.0, 200.0, 300.0);
  Eigen::Vector3d weight_angular_velocity = Eigen::Vector3d(1.0, 1.0, 1.0);
  Eigen::Vector3d weight_velocity = Eigen::Vector3d(1.0, 1.0, 1.0);
  double weight_force = 2e-6;   // per N^2, each force component
  double weight_moment = 1e-4;  // per (N m)^2, tau_y and tau_z
  // R penalizes u - u_w, where u_w carries the weight (f_z = m g / stance feet at that knot)
  // instead of u itself (the paper's ||u||_R). With ||u||_R a 40 kg robot's weight alone costs
  // R (m g)^2 per knot, and the optimum trades it for a sag of decimetres and forces that fall
  // off towards the horizon's end (measured: 0.1 m and -1.3 m/s at the last knot with Hector's
  // weights); about u_w the standing optimum is the exact equilibrium for any R.
  bool regularize_about_weight = true;

  // QP backend ("inhouse" for the loop, "ipopt" as the reference) and its settings.
  solvers::QpOptions qp;

  bool validate(std::string* why) const;
};

// The rigid body's state as the MPC sees it.
struct SrbState {
  Eigen::Vector3d orientation = Eigen::Vector3d::Zero();  // Z-Y-X Euler [roll, pitch, yaw]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();     // CoM, world
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // world
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();          // CoM, world
};

// Z-Y-X Euler angles [roll, pitch, yaw] of a rotation (body to world), yaw in (-pi, pi].
Eigen::Vector3d euler_zyx(const Eigen::Matrix3d& rotation);
// The state from a rotation matrix (body to world) and world-frame rates.
SrbState make_srb_state(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& position,
                        const Eigen::Vector3d& angular_velocity, const Eigen::Vector3d& velocity);

struct SrbReference {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // CoM now; z is the commanded height
  double yaw = 0.0;                                    // rad, now
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // world, now (z ignored)
  double yaw_rate = 0.0;                               // rad/s
};

// One foot at one knot.
struct MpcFoot {
  bool stance = false;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // contact point, world
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // foot to world (x along the foot)
};
// Both feet at one knot (knot 0 = now); 0 = left, 1 = right.
struct MpcKnot {
  std::array<MpcFoot, kMpcFeet> foot{};
};

struct SrbMpcResult {
  bool ok = false;  // the QP converged and the wrenches below are this update's
  // First knot's wrench per foot, ground on robot, world frame, about the foot's contact point;
  // zero for a foot in swing.
  std::array<Eigen::Vector3d, kMpcFeet> force{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<Eigen::Vector3d, kMpcFeet> moment{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  // Predicted states x_0..x_N (columns), rows as SrbVector; x_0 is the given state.
  Eigen::Matrix<double, kSrbStates, Eigen::Dynamic> predicted;
  solvers::Summary summary;  // of the QP (or invalid_input naming the field)
  int variables = 0;         // QP size of this update
  int rows = 0;
  double qp_solve_us = 0.0;  // QP wall time
  double update_us = 0.0;    // whole update: build + solve + prediction

  SrbState predicted_state(int k) const;
};

class SrbMpc {
 public:
  // Validate options first (SrbMpcOptions::validate); an invalid set is refused by every update.
  explicit SrbMpc(const SrbMpcOptions& options);

  const SrbMpcOptions& options() const { return options_; }

  // One MPC solve: `knots` must hold options().horizon entries. Returns result().ok. On failure
  // (bad input names the field in result().summary.message; QP failure) the wrenches keep the
  // previous update's values, so a caller may hold them for one period.
  bool update(const SrbState& state, const SrbReference& reference,
              std::span<const MpcKnot> knots);

  const SrbMpcResult& result() const { return result_; }

  // The QP of the last update (valid until the next one): for recording, and for solving it
  // again with another backend.
  solvers::QpProblem last_qp() const;

  // Predicted reference state at knot k (1..N) of the last update.
  SrbVector reference_state(int k) const { return x_ref_.col(k); }

 private:
  bool refuse(std::string message);
  void build_dynamics(const SrbState& state, const SrbReference& reference,
                      std::span<const MpcKnot> knots);
  void condense();
  void build_constraints();

  SrbMpcOptions options_;
  std::string invalid_;  // non-empty: the options were refused
  int N_ = 0;
  int n_max_ = 0;
  int m_max_ = 0;
  int n_ = 0;
  int m_ = 0;

  using InputBlock = Eigen::Matrix<double, kSrbStates, Eigen::Dynamic, 0, kSrbStates,
                                   kMpcFeet * kFootInputs>;
  using InputRowBlock = Eigen::Matrix<double, Eigen::Dynamic, kSrbStates, 0,
                                      kMpcFeet * kFootInputs, kSrbStates>;
  std::vector<Eigen::Matrix<double, kSrbStates, kSrbStates>> A_;  // per knot
  std::vector<InputBlock> B_;                                     // per knot
  std::vector<InputBlock> S_;     // S_[k * N + j]: x_k's response to u_j, j < k <= N
  std::vector<Eigen::Matrix<double, kSrbStates, kSrbStates>> W_;  // W_[k], k = 1..N
  std::vector<int> offset_;       // first variable of knot k
  std::vector<int> count_;        // variables of knot k
  std::array<std::vector<int>, kMpcFeet> foot_offset_;  // first variable of foot i at knot k, -1
  Eigen::Matrix<double, kSrbStates, Eigen::Dynamic> x_free_;  // free response x_0..x_N
  Eigen::Matrix<double, kSrbStates, Eigen::Dynamic> x_ref_;   // references x_0..x_N
  Eigen::Matrix<double, kSrbStates, Eigen::Dynamic> lambda_;  // gradient recursion
  SrbVector q_;  // diagonal of Q

  Eigen::MatrixXd H_;
  Eigen::VectorXd g_;
  Eigen::MatrixXd A_qp_;
  Eigen::VectorXd lower_, upper_, x_lower_, x_upper_;
  std::vector<int> pattern_start_, pattern_columns_;  // A_qp_'s rows: two non-zeros each
  Eigen::VectorXd u_;
  std::unique_ptr<solvers::QpSolver> solver_;
  SrbMpcResult result_;
};

}  // namespace stoft::control
