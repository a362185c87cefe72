// The control loop's promise: after construction, SrbMpc::update and the in-tree QP solve
// allocate nothing. This binary interposes the C allocator (glibc lets an executable define
// malloc and friends; every C++ and Eigen allocation goes through them) and counts calls while
// armed.

#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <string>

#include "stoft/control/biped_controller.h"
#include "stoft/control/mpc_scenarios.h"
#include "stoft/control/srb_mpc.h"
// Last: its malloc and friends are defined after every header has declared them.
#include "common/allocation_hook.h"

namespace {
std::atomic<bool> armed{false};
std::atomic<long> allocations{0};
void count() {
  if (armed.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

// Every allocation the binary makes passes here (common/allocation_hook.h).
void stoft_test_on_allocation() { count(); }

namespace stoft::control {
namespace {

TEST(NoAllocation, InterpositionCounts) {
  armed = true;
  void* p = std::malloc(32);
  std::string* s = new std::string(100, 'x');
  armed = false;
  delete s;
  std::free(p);
  EXPECT_GE(allocations.load(), 2);
  allocations = 0;
}

TEST(NoAllocation, MpcUpdatesAndInhouseSolves) {
  const SrbMpcOptions options;
  const auto cases = make_mpc_cases(options, 3, 5);
  SrbMpc mpc(options);
  ASSERT_TRUE(mpc.update(cases[0].state, cases[0].reference, cases[0].knots));
  int solved = 0;
  allocations = 0;
  armed = true;
  // Every scenario, so the QP size changes from update to update.
  for (const MpcCase& c : cases) solved += mpc.update(c.state, c.reference, c.knots) ? 1 : 0;
  armed = false;
  EXPECT_EQ(solved, static_cast<int>(cases.size()));
  EXPECT_EQ(allocations.load(), 0);
}

// Both in-tree QP solvers on recorded QPs of every size, warm and cold, with the MPC's row
// pattern and without one (the solver then extracts it into its own workspace).
TEST(NoAllocation, InTreeQpSolves) {
  const SrbMpcOptions options;
  const auto recorded = record_mpc_qps(options, make_mpc_cases(options, 2, 9));
  const int n_max = options.horizon * kMpcFeet * kFootInputs;
  const int m_max = options.horizon * kMpcFeet * kFootRows;
  for (const char* backend : {"inhouse", "inhouse_dense"}) {
    solvers::QpOptions o;
    o.backend = backend;
    std::string why;
    auto solver = solvers::make_qp_solver(o, n_max, m_max, &why);
    ASSERT_NE(solver, nullptr) << why;
    Eigen::VectorXd x(n_max);
    std::vector<solvers::QpProblem> problems;
    for (const RecordedQp& r : recorded) {
      problems.push_back(r.qp.view());
      problems.push_back(r.qp.view());
      problems.back().row_pattern = {};
    }
    int converged = 0;
    allocations = 0;
    armed = true;
    for (int pass = 0; pass < 2; ++pass) {
      if (pass == 1) solver->reset();
      for (const solvers::QpProblem& p : problems) {
        auto head = x.head(p.variables());
        converged += solver->solve(p, head).termination == solvers::Termination::converged;
      }
    }
    armed = false;
    EXPECT_EQ(converged, 2 * static_cast<int>(problems.size())) << backend;
    EXPECT_EQ(allocations.load(), 0) << backend;
  }
}

// The whole 1 kHz tick: estimator (Kalman filter), gait, swing re-planning, MPC, torques, on
// the biped's real kinematics, walking (the robot does not move: the loop's code paths are what
// is counted). Armed after one full gait cycle, when every buffer has had its first use.
// mpc_every 10 (the default, 100 Hz) and 1 (the MPC every tick, `stoft sim --mpc-rate 1000`),
// walking and standing (double support: the MPC's largest QP, 100 variables), counting the
// ticks the MPC solved on.
struct TickCase {
  int mpc_every;
  bool walk;
};
class NoAllocationAtMpcRate : public ::testing::TestWithParam<TickCase> {};

TEST_P(NoAllocationAtMpcRate, ControllerUpdate) {
  std::string why;
  const auto robot = model::RobotDescription::load_file(model::default_urdf_path(), &why);
  ASSERT_TRUE(robot) << why;
  const auto kinematics = model::BipedKinematics::create(*robot, &why);
  ASSERT_TRUE(kinematics) << why;
  const model::JointVector q = model::standing_pose(kinematics->geometry(), 0.74);
  BipedControllerOptions options;
  options.controller.estimator.kind = EstimatorKind::kf;
  options.controller.mpc_every = GetParam().mpc_every;
  Eigen::Vector3d com;
  ASSERT_TRUE(configure_for_biped(*robot, *kinematics, q, &options, &com, &why)) << why;
  auto biped = BipedController::create(*kinematics, options, com, &why);
  ASSERT_TRUE(biped) << why;
  Measurements m;
  m.q = q;
  BaseState base;
  base.position = Eigen::Vector3d(0.0, 0.0, 0.74);
  Controller& controller = biped->controller();
  controller.reset(m, base);
  Command command;
  command.walk = GetParam().walk;
  command.vx = GetParam().walk ? 0.3 : 0.0;
  JointVector tau;
  for (int k = 0; k < 1500; ++k) controller.update(m, &base, command, &tau);
  constexpr int kTicks = 2000;
  int solves = 0;
  allocations = 0;
  armed = true;
  for (int k = 0; k < kTicks; ++k) {
    controller.update(m, &base, command, &tau);
    solves += controller.report().mpc_solved ? 1 : 0;
  }
  armed = false;
  EXPECT_EQ(allocations.load(), 0);
  EXPECT_TRUE(tau.allFinite());
  // At least the scheduled solves (contact changes add some while walking).
  EXPECT_GE(solves, kTicks / GetParam().mpc_every);
  if (GetParam().mpc_every == 1) {
    EXPECT_EQ(solves, kTicks);
  }
}

INSTANTIATE_TEST_SUITE_P(MpcEvery, NoAllocationAtMpcRate,
                         ::testing::Values(TickCase{10, true}, TickCase{1, true},
                                           TickCase{10, false}, TickCase{1, false}),
                         [](const ::testing::TestParamInfo<TickCase>& info) {
                           return std::string(info.param.walk ? "Walking" : "Standing") + "Every" +
                                  std::to_string(info.param.mpc_every);
                         });

}  // namespace
}  // namespace stoft::control
