// The SRB MPC against physics and independent computations: static equilibrium in closed form,
// recovery from a disturbance, the contact constraints, the zero-order-hold discretization
// against a fine integration of the continuous model, refusals naming the field, and the two QP
// backends on the recorded MPC QPs.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <string>
#include <vector>

#include "stoft/control/mpc_scenarios.h"
#include "stoft/control/srb_mpc.h"

namespace stoft::control {
namespace {

constexpr double kG = 9.81;

Eigen::Matrix3d rot_z(double psi) {
  return Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// Standing: CoM at (0, 0, 0.9), feet at y = +-0.1 (yawed by foot_yaw), both in stance.
std::vector<MpcKnot> standing_knots(int horizon, double foot_yaw = 0.0) {
  std::vector<MpcKnot> knots(static_cast<std::size_t>(horizon));
  for (MpcKnot& knot : knots) {
    for (int i = 0; i < kMpcFeet; ++i) {
      knot.foot[static_cast<std::size_t>(i)] =
          MpcFoot{true, Eigen::Vector3d(0.0, i == 0 ? 0.1 : -0.1, 0.0), rot_z(foot_yaw)};
    }
  }
  return knots;
}

SrbReference standing_reference() {
  SrbReference ref;
  ref.position = Eigen::Vector3d(0.0, 0.0, 0.9);
  return ref;
}

SrbState at(const SrbReference& ref) {
  SrbState s;
  s.position = ref.position;
  s.orientation.z() = ref.yaw;
  return s;
}

// Net force and moment about the CoM of the first knot's wrenches.
void net_wrench(const SrbMpcResult& r, const std::vector<MpcKnot>& knots, const Eigen::Vector3d& com,
                Eigen::Vector3d* force, Eigen::Vector3d* moment) {
  force->setZero();
  moment->setZero();
  for (int i = 0; i < kMpcFeet; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    *force += r.force[ii];
    *moment += (knots[0].foot[ii].position - com).cross(r.force[ii]) + r.moment[ii];
  }
}

TEST(SrbMpc, StaticDoubleSupportHoldsTheWeight) {
  SrbMpcOptions options;
  // With a negligible input weight the optimum is the exact equilibrium.
  options.weight_force = 1e-9;
  options.weight_moment = 1e-9;
  SrbMpc mpc(options);
  const SrbReference ref = standing_reference();
  const auto knots = standing_knots(options.horizon);
  ASSERT_TRUE(mpc.update(at(ref), ref, knots)) << mpc.result().summary.message;
  Eigen::Vector3d force, moment;
  net_wrench(mpc.result(), knots, ref.position, &force, &moment);
  EXPECT_NEAR(force.z(), options.mass * kG, 1e-3 * options.mass * kG);
  EXPECT_NEAR(force.x(), 0.0, 1e-2);
  EXPECT_NEAR(force.y(), 0.0, 1e-2);
  EXPECT_LT(moment.norm(), 1e-2);
  // Symmetric feet about the CoM: each carries half.
  EXPECT_NEAR(mpc.result().force[0].z(), 0.5 * options.mass * kG, 1e-2 * options.mass * kG);
  // The prediction stays put.
  for (int k = 0; k <= options.horizon; ++k) {
    EXPECT_LT((mpc.result().predicted.col(k).segment<3>(3) - ref.position).norm(), 1e-4) << k;
  }
}

TEST(SrbMpc, DefaultWeightsHoldTheWeightExactly) {
  // R regularizes about the weight-carrying input: with default weights the standing optimum is
  // the equilibrium itself. The paper's plain ||u||_R (regularize_about_weight = false) pays for
  // the weight and plans to sag: less than m g at the first knot.
  SrbMpcOptions options;
  SrbMpc mpc(options);
  const SrbReference ref = standing_reference();
  const auto knots = standing_knots(options.horizon);
  ASSERT_TRUE(mpc.update(at(ref), ref, knots)) << mpc.result().summary.message;
  Eigen::Vector3d force, moment;
  net_wrench(mpc.result(), knots, ref.position, &force, &moment);
  EXPECT_NEAR(force.z(), options.mass * kG, 1e-6 * options.mass * kG);
  EXPECT_LT(moment.norm(), 1e-6);

  options.regularize_about_weight = false;
  options.weight_force = 1e-4;
  SrbMpc plain(options);
  ASSERT_TRUE(plain.update(at(ref), ref, knots)) << plain.result().summary.message;
  EXPECT_LT(plain.result().predicted(5, options.horizon), ref.position.z() - 0.01);
}

TEST(SrbMpc, DisturbanceIsRejectedOverTheHorizon) {
  SrbMpcOptions options;
  SrbMpc mpc(options);
  const SrbReference ref = standing_reference();
  SrbState s = at(ref);
  s.velocity = Eigen::Vector3d(0.15, -0.2, 0.1);
  s.angular_velocity = Eigen::Vector3d(0.4, -0.3, 0.2);
  s.orientation.head<2>() = Eigen::Vector2d(0.05, -0.04);
  const auto knots = standing_knots(options.horizon);
  ASSERT_TRUE(mpc.update(s, ref, knots)) << mpc.result().summary.message;
  const auto& x = mpc.result().predicted;
  const int N = options.horizon;
  EXPECT_LT(x.col(N).segment<3>(9).norm(), 0.5 * s.velocity.norm());
  EXPECT_LT(x.col(N).segment<3>(6).norm(), 0.25 * s.angular_velocity.norm());
  EXPECT_LT(x.col(N).segment<2>(0).norm(), 0.25 * s.orientation.head<2>().norm());

  // A pure velocity error: the first wrench pushes against it.
  s = at(ref);
  s.velocity = Eigen::Vector3d(0.15, -0.2, 0.0);
  ASSERT_TRUE(mpc.update(s, ref, knots)) << mpc.result().summary.message;
  Eigen::Vector3d force, moment;
  net_wrench(mpc.result(), knots, s.position, &force, &moment);
  EXPECT_LT(force.x(), -5.0);
  EXPECT_GT(force.y(), 5.0);
}

TEST(SrbMpc, ClosedLoopOnTheLinearModelConverges) {
  // At 100 Hz: apply the first knot's wrenches to a rigid body integrated independently
  // (semi-implicit Euler, 10 ms, moments about the true CoM), re-plan, repeat for 1.5 s.
  SrbMpcOptions options;
  SrbMpc mpc(options);
  const SrbReference ref = standing_reference();
  SrbState s = at(ref);
  // Within what standing can recover: the capture point v / sqrt(g / h) (0.05 m, 0.06 m) stays
  // inside the support (toe 0.09 m ahead, feet 0.1 m either side). A larger push needs a step.
  s.velocity = Eigen::Vector3d(0.15, 0.2, 0.0);
  const auto knots = standing_knots(options.horizon);
  for (int tick = 0; tick < 150; ++tick) {
    ASSERT_TRUE(mpc.update(s, ref, knots)) << tick;
    const double h = 0.01;
    Eigen::Vector3d f = Eigen::Vector3d::Zero(), m = Eigen::Vector3d::Zero();
    for (int i = 0; i < kMpcFeet; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      f += mpc.result().force[ii];
      m += (knots[0].foot[ii].position - s.position).cross(mpc.result().force[ii]) +
           mpc.result().moment[ii];
    }
    s.velocity += h * (f / options.mass - Eigen::Vector3d(0, 0, kG));
    s.position += h * s.velocity;
    s.angular_velocity += h * options.inertia.inverse() * m;
    s.orientation += h * s.angular_velocity;
  }
  EXPECT_LT(s.velocity.norm(), 0.02);
  EXPECT_LT((s.position - ref.position).z(), 0.01);
  EXPECT_LT(s.orientation.head<2>().norm(), 0.01);
}

TEST(SrbMpc, ZeroOrderHoldMatchesFineIntegration) {
  // One knot's prediction against RK4 with 400 substeps of the continuous linearized model
  // (constant input over the knot), for a yawed, moving state and yawed feet.
  SrbMpcOptions options;
  options.horizon = 1;
  SrbMpc mpc(options);
  SrbReference ref = standing_reference();
  ref.yaw = 0.7;
  SrbState s = at(ref);
  s.velocity = Eigen::Vector3d(0.5, -0.3, 0.2);
  s.angular_velocity = Eigen::Vector3d(0.3, -0.2, 0.5);
  s.orientation = Eigen::Vector3d(0.02, -0.03, 0.7);
  auto knots = standing_knots(1, 0.4);
  knots[0].foot[0].position = Eigen::Vector3d(0.05, 0.12, 0.0);
  ASSERT_TRUE(mpc.update(s, ref, knots)) << mpc.result().summary.message;
  const SrbMpcResult& r = mpc.result();
  const Eigen::Matrix3d rz = rot_z(s.orientation.z());
  const Eigen::Matrix3d iw_inv = (rz * options.inertia * rz.transpose()).inverse();
  Eigen::Vector3d f = Eigen::Vector3d::Zero(), m = Eigen::Vector3d::Zero();
  for (int i = 0; i < kMpcFeet; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    f += r.force[ii];
    m += (knots[0].foot[ii].position - s.position).cross(r.force[ii]) + r.moment[ii];
  }
  using V12 = Eigen::Matrix<double, 12, 1>;
  const auto rhs = [&](const V12& x) {
    V12 d;
    d.segment<3>(0) = rz.transpose() * x.segment<3>(6);
    d.segment<3>(3) = x.segment<3>(9);
    d.segment<3>(6) = iw_inv * m;
    d.segment<3>(9) = f / options.mass - Eigen::Vector3d(0, 0, kG);
    return d;
  };
  V12 x;
  x << s.orientation, s.position, s.angular_velocity, s.velocity;
  const int steps = 400;
  const double h = options.dt / steps;
  for (int i = 0; i < steps; ++i) {
    const V12 k1 = rhs(x), k2 = rhs(x + 0.5 * h * k1), k3 = rhs(x + 0.5 * h * k2),
              k4 = rhs(x + h * k3);
    x += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  EXPECT_LT((r.predicted.col(1).head<12>() - x).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_DOUBLE_EQ(r.predicted(12, 1), -kG);
}

TEST(SrbMpc, ContactConstraintsHold) {
  SrbMpcOptions options;
  SrbMpc mpc(options);
  const SrbReference ref = standing_reference();
  SrbState s = at(ref);
  // A hard lateral shove and spin: friction, the line-foot moment and the yaw moment bind.
  s.velocity = Eigen::Vector3d(0.2, 1.5, 0.0);
  s.angular_velocity = Eigen::Vector3d(1.0, 1.5, 2.0);
  const double foot_yaw = 0.3;
  const auto knots = standing_knots(options.horizon, foot_yaw);
  ASSERT_TRUE(mpc.update(s, ref, knots)) << mpc.result().summary.message;
  const SrbMpcResult& r = mpc.result();
  const double tol = 1e-7;
  bool friction_binds = false;
  bool cop_binds = false;
  for (int i = 0; i < kMpcFeet; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    const Eigen::Vector3d& f = r.force[ii];
    // The moment in the foot frame has no component about the foot's long axis.
    const Eigen::Vector3d tau = knots[0].foot[ii].rotation.transpose() * r.moment[ii];
    EXPECT_NEAR(tau.x(), 0.0, 1e-12);
    EXPECT_GE(f.z(), -tol);
    EXPECT_LE(f.z(), options.f_max + tol);
    EXPECT_LE(std::abs(f.x()), options.mu * f.z() + tol);
    EXPECT_LE(std::abs(f.y()), options.mu * f.z() + tol);
    EXPECT_LE(tau.y(), options.heel_length * f.z() + tol);
    EXPECT_GE(tau.y(), -options.toe_length * f.z() - tol);
    EXPECT_LE(std::abs(tau.y()), options.tau_max + tol);
    EXPECT_LE(std::abs(tau.z()), options.mu_rot * f.z() + tol);
    friction_binds |= std::abs(f.y()) > options.mu * f.z() - 1e-6;
    cop_binds |= std::abs(tau.y()) > std::min(options.heel_length, options.toe_length) * f.z() - 1e-6;
  }
  EXPECT_TRUE(friction_binds);
  EXPECT_TRUE(cop_binds);
  // Every knot's inputs satisfy the QP's rows (the solver's own claim, checked here).
  const solvers::QpProblem qp = mpc.last_qp();
  EXPECT_LT(r.summary.max_constraint_violation, tol);
  EXPECT_EQ(qp.variables(), options.horizon * kMpcFeet * kFootInputs);
}

TEST(SrbMpc, SwingFeetHaveNoInputs) {
  SrbMpcOptions options;
  SrbMpc mpc(options);
  SrbReference ref = standing_reference();
  ref.position.y() = 0.1;  // CoM above the left foot
  auto knots = standing_knots(options.horizon);
  for (int k = 0; k < options.horizon; ++k) knots[static_cast<std::size_t>(k)].foot[1].stance = k >= 6;
  ASSERT_TRUE(mpc.update(at(ref), ref, knots)) << mpc.result().summary.message;
  EXPECT_EQ(mpc.result().variables, (options.horizon + 4) * kFootInputs);
  EXPECT_EQ(mpc.result().rows, (options.horizon + 4) * kFootRows);
  EXPECT_EQ(mpc.result().force[1].norm(), 0.0);
  EXPECT_NEAR(mpc.result().force[0].z(), options.mass * kG, 0.05 * options.mass * kG);
}

TEST(SrbMpc, RefusesBadOptionsAndInputNamingTheField) {
  std::string why;
  SrbMpcOptions options;
  EXPECT_TRUE(options.validate(&why)) << why;
  options.mass = 0.0;
  EXPECT_FALSE(options.validate(&why));
  EXPECT_EQ(why.rfind("mass:", 0), 0u) << why;
  options = SrbMpcOptions{};
  options.inertia(0, 0) = -1.0;
  EXPECT_FALSE(options.validate(&why));
  EXPECT_EQ(why.rfind("inertia:", 0), 0u) << why;
  options = SrbMpcOptions{};
  options.weight_force = 0.0;
  EXPECT_FALSE(options.validate(&why));
  EXPECT_EQ(why.rfind("weight_force:", 0), 0u) << why;
  options = SrbMpcOptions{};
  options.qp.backend = "osqp";
  EXPECT_FALSE(options.validate(&why));
  EXPECT_EQ(why.rfind("qp.backend:", 0), 0u) << why;
  options = SrbMpcOptions{};
  options.f_min = 600.0;
  EXPECT_FALSE(options.validate(&why));
  EXPECT_EQ(why.rfind("f_min:", 0), 0u) << why;

  SrbMpc refused(options);
  const SrbReference ref = standing_reference();
  EXPECT_FALSE(refused.update(at(ref), ref, standing_knots(10)));
  EXPECT_EQ(refused.result().summary.termination, solvers::Termination::invalid_input);
  EXPECT_NE(refused.result().summary.message.find("f_min:"), std::string::npos);

  SrbMpc mpc{SrbMpcOptions{}};
  EXPECT_FALSE(mpc.update(at(ref), ref, standing_knots(9)));
  EXPECT_EQ(mpc.result().summary.message.rfind("knots:", 0), 0u);
  SrbState bad = at(ref);
  bad.velocity.x() = std::nan("");
  EXPECT_FALSE(mpc.update(bad, ref, standing_knots(10)));
  EXPECT_EQ(mpc.result().summary.message.rfind("state:", 0), 0u);
  auto flight = standing_knots(10);
  for (auto& knot : flight) knot.foot[0].stance = knot.foot[1].stance = false;
  EXPECT_FALSE(mpc.update(at(ref), ref, flight));
  EXPECT_EQ(mpc.result().summary.message.rfind("knots:", 0), 0u);
}

TEST(SrbMpc, EulerAnglesOfARotation) {
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(2.5, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const Eigen::Vector3d e = euler_zyx(r);
  EXPECT_NEAR(e.x(), 0.2, 1e-12);
  EXPECT_NEAR(e.y(), -0.3, 1e-12);
  EXPECT_NEAR(e.z(), 2.5, 1e-12);
}

TEST(RecordedMpcQps, GeneratorIsDeterministic) {
  const SrbMpcOptions options;
  const auto a = record_mpc_qps(options, make_mpc_cases(options, 2, 7));
  const auto b = record_mpc_qps(options, make_mpc_cases(options, 2, 7));
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), all_mpc_scenarios().size() * 2);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].qp.hessian, b[i].qp.hessian);
    EXPECT_EQ(a[i].qp.gradient, b[i].qp.gradient);
  }
}

// Both in-tree solvers against Ipopt on the recorded QPs of every scenario, within the 1e-6
// relative the MPC's acceptance asks for, with the MPC's row pattern and without it (the solver
// then finds the non-zeros itself): the same answer either way.
TEST(RecordedMpcQps, InTreeSolversAgreeWithIpopt) {
  const SrbMpcOptions options;
  const auto cases = make_mpc_cases(options, 5, 1);
  const auto recorded = record_mpc_qps(options, cases);
  ASSERT_EQ(recorded.size(), cases.size());
  const int n_max = options.horizon * kMpcFeet * kFootInputs;
  const int m_max = options.horizon * kMpcFeet * kFootRows;
  std::string why;
  solvers::QpOptions ipopt_options;
  ipopt_options.backend = "ipopt";
  auto ipopt = solvers::make_qp_solver(ipopt_options, n_max, m_max, &why);
  ASSERT_NE(ipopt, nullptr) << why;
  std::vector<Eigen::VectorXd> reference;
  for (const RecordedQp& r : recorded) {
    ASSERT_FALSE(r.qp.row_start.empty()) << r.name << ": the MPC hands its row pattern over";
    Eigen::VectorXd b(r.qp.gradient.size());
    const auto sb = ipopt->solve(r.qp.view(), b);
    ASSERT_EQ(sb.termination, solvers::Termination::converged) << r.name << ": " << sb.message;
    reference.push_back(b);
  }
  for (const std::string backend : {"inhouse", "inhouse_dense"}) {
    solvers::QpOptions o;
    o.backend = backend;
    auto solver = solvers::make_qp_solver(o, n_max, m_max, &why);
    ASSERT_NE(solver, nullptr) << why;
    int active_rows = 0;
    for (std::size_t p = 0; p < recorded.size(); ++p) {
      const RecordedQp& r = recorded[p];
      const int n = r.qp.view().variables();
      Eigen::VectorXd a(n), dense(n);
      const auto sa = solver->solve(r.qp.view(), a);
      ASSERT_EQ(sa.termination, solvers::Termination::converged)
          << backend << ' ' << r.name << ": " << sa.message;
      const double scale = std::max(1.0, reference[p].lpNorm<Eigen::Infinity>());
      EXPECT_LT((a - reference[p]).lpNorm<Eigen::Infinity>(), 1e-6 * scale)
          << backend << ' ' << r.name;
      active_rows +=
          static_cast<int>((Eigen::VectorXd(solver->row_multipliers()).array() != 0.0).count());
      solvers::QpProblem no_pattern = r.qp.view();
      no_pattern.row_pattern = {};
      ASSERT_EQ(solver->solve(no_pattern, dense).termination, solvers::Termination::converged);
      EXPECT_LT((dense - a).lpNorm<Eigen::Infinity>(), 1e-9 * scale) << backend << ' ' << r.name;
    }
    // The set exercises the constraints, not only unconstrained minima.
    EXPECT_GT(active_rows, static_cast<int>(recorded.size())) << backend;
  }
}

}  // namespace
}  // namespace stoft::control

#include "stoft/control/srb_mpc_planner.h"

namespace stoft::control {
namespace {

TEST(SrbMpcPlanner, StandingRequestCarriesTheWeight) {
  SrbMpcPlannerOptions options;
  std::string why;
  ASSERT_TRUE(options.validate(&why)) << why;
  SrbMpcPlanner planner(options);
  WrenchRequest request;
  request.state.position = Eigen::Vector3d(0.0, 0.0, 0.9);
  request.position = request.state.position;
  request.foot_position = {Eigen::Vector3d(0.0, 0.1, 0.0), Eigen::Vector3d(0.0, -0.1, 0.0)};
  request.schedule.knots = options.mpc.horizon;
  for (int k = 0; k < options.mpc.horizon; ++k) request.schedule.contact[k] = {true, true};
  request.knot_dt = options.mpc.dt;
  WrenchResult result;
  ASSERT_TRUE(planner.plan(request, &result)) << planner.mpc().result().summary.message;
  EXPECT_TRUE(result.ok);
  EXPECT_NEAR(result.wrench[0](2) + result.wrench[1](2), options.mpc.mass * kG, 1e-6 * options.mpc.mass * kG);

  // A swing foot landing at knot 5 gets inputs from then on, and none now.
  for (int k = 0; k < 5; ++k) request.schedule.contact[k][1] = false;
  request.foot_position[1].z() = 0.05;
  request.state.position.y() = request.position.y() = 0.1;
  ASSERT_TRUE(planner.plan(request, &result));
  EXPECT_EQ(result.wrench[1].norm(), 0.0);
  EXPECT_EQ(planner.mpc().result().variables, (options.mpc.horizon + 5) * kFootInputs);

  request.knot_dt = 0.03;  // not the MPC's dt
  EXPECT_FALSE(planner.plan(request, &result));
  EXPECT_FALSE(result.ok);
}

}  // namespace
}  // namespace stoft::control
