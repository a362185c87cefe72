// ControllerOptions::external_mpc: update() prepares the MPC request on the ticks the inline
// controller solves it, never calls the planner itself, and once handed the wrenches solved
// from its request (set_wrenches) its torques are those of the inline controller, bit for bit,
// on every tick where the inline one did not solve (the handed-over result arrives one tick
// later: on the solve ticks themselves the two differ by design).

#include <gtest/gtest.h>

#include "stoft/control/biped_controller.h"
#include "stoft/model/description.h"

namespace stoft::control {
namespace {

// Records what it was asked and what the MPC answered.
class RecordingPlanner final : public WrenchPlanner {
 public:
  explicit RecordingPlanner(const SrbMpcPlannerOptions& options) : mpc_(options) {}
  bool plan(const WrenchRequest& request, WrenchResult* result) override {
    ++calls;
    last_request = request;
    const bool ok = mpc_.plan(request, result);
    last_result = *result;
    return ok;
  }
  int calls = 0;
  WrenchRequest last_request;
  WrenchResult last_result;

 private:
  SrbMpcPlanner mpc_;
};

TEST(ExternalMpc, HandedOverWrenchesGiveTheInlineTorques) {
  std::string why;
  const auto robot = model::RobotDescription::load_file(model::default_urdf_path(), &why);
  ASSERT_TRUE(robot) << why;
  const auto kinematics = model::BipedKinematics::create(*robot, &why);
  ASSERT_TRUE(kinematics) << why;
  const model::JointVector q = model::standing_pose(kinematics->geometry(), 0.74);
  BipedControllerOptions options;
  Eigen::Vector3d com;
  ASSERT_TRUE(configure_for_biped(*robot, *kinematics, q, &options, &com, &why)) << why;
  SrbMpcPlannerOptions planner_options;
  planner_options.mpc = options.mpc;
  planner_options.com_offset = com;
  BipedLegKinematics legs(*kinematics);
  RecordingPlanner inline_planner(planner_options), unused_planner(planner_options);
  ControllerOptions external_options = options.controller;
  external_options.external_mpc = true;
  Controller inline_controller(options.controller, legs, inline_planner);
  Controller external(external_options, legs, unused_planner);

  Measurements m;
  m.q = q;
  BaseState base;
  base.position = Eigen::Vector3d(0.0, 0.0, 0.74);
  inline_controller.reset(m, base);
  external.reset(m, base);
  Command command;
  command.walk = true;
  command.vx = 0.3;
  JointVector tau_inline, tau_external;
  bool pending = false;
  WrenchResult handed;
  int solves = 0, compared = 0;
  for (int k = 0; k < 1500; ++k) {
    m.time = 0.001 * k;
    if (pending) {
      external.set_wrenches(handed);
      pending = false;
    }
    inline_controller.update(m, &base, command, &tau_inline);
    external.update(m, &base, command, &tau_external);
    const bool solved = inline_controller.report().mpc_solved;
    ASSERT_EQ(solved, external.mpc_requested()) << "tick " << k;
    if (solved) {
      ++solves;
      const WrenchRequest& a = inline_planner.last_request;
      const WrenchRequest& b = external.mpc_request();
      EXPECT_EQ(a.position, b.position);
      EXPECT_EQ(a.velocity, b.velocity);
      EXPECT_EQ(a.state.position, b.state.position);
      for (int leg = 0; leg < kLegCount; ++leg) {
        EXPECT_EQ(a.foot_position[leg], b.foot_position[leg]);
        EXPECT_EQ(a.next_foothold[leg], b.next_foothold[leg]);
      }
      handed = inline_planner.last_result;
      pending = true;
    } else if (k > 0) {
      ++compared;
      ASSERT_EQ(tau_inline, tau_external) << "tick " << k;
    }
  }
  EXPECT_EQ(unused_planner.calls, 0);
  EXPECT_GT(compared, 1000);
  EXPECT_TRUE(tau_external.allFinite());
  // 100 Hz plus the contact changes of a real walk, and loaded legs.
  EXPECT_GT(solves, 150);
  EXPECT_GT(tau_external.norm(), 1.0);
}

}  // namespace
}  // namespace stoft::control
