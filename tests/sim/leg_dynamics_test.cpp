// model::LegDynamics (recursive Newton-Euler over the URDF's inertias) against MuJoCo's own
// inverse dynamics (mj_rne) on the compiled biped: with the floating base at rest and not
// accelerating, the torques MuJoCo needs at the leg joints are those of the leg as a chain fixed
// at the trunk, under gravity seen in the trunk's frame.

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "stoft/model/leg_dynamics.h"
#include "stoft/sim/biped.h"

namespace stoft::sim {
namespace {

TEST(LegDynamics, MatchesMujocoInverseDynamics) {
  std::string why;
  const auto robot = model::RobotDescription::load_file(model::default_urdf_path(), &why);
  ASSERT_TRUE(robot) << why;
  const auto dynamics = model::LegDynamics::create(*robot, &why);
  ASSERT_TRUE(dynamics) << why;
  BipedSceneSpec spec;
  spec.joint_armature = 0.0;  // mj_rne leaves armature out; LegDynamics too
  auto sim = BipedSim::create(*robot, spec, &why);
  ASSERT_TRUE(sim) << why;
  const mjModel& m = sim->model();
  mjData& d = sim->data();

  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<mjtNum> rne(static_cast<size_t>(m.nv));
  double worst = 0.0, scale = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    BaseState base;
    base.position = Eigen::Vector3d(0.0, 0.0, 1.0);
    base.orientation =
        Eigen::Quaterniond(1.0, 0.3 * (u(rng) - 0.5), 0.3 * (u(rng) - 0.5), u(rng) - 0.5).normalized();
    model::JointVector q, qd, qdd;
    for (const model::Side side : {model::Side::left, model::Side::right}) {
      const model::JointRanges& r = sim->kinematics().ranges(side);
      for (int i = 0; i < model::kLegDofs; ++i) {
        const int s = model::joint_slot(side, static_cast<model::LegJointId>(i));
        q(s) = r.lower(i) + u(rng) * (r.upper(i) - r.lower(i));
        qd(s) = 8.0 * (u(rng) - 0.5);
        qdd(s) = 80.0 * (u(rng) - 0.5);
      }
    }
    sim->set_state(base, q, qd);
    for (int i = 0; i < m.nv; ++i) d.qacc[i] = i < 6 ? 0.0 : qdd(i - 6);
    mj_rne(&m, &d, 1, rne.data());
    const Eigen::Matrix3d R = base.orientation.toRotationMatrix();
    const Eigen::Vector3d gravity = R.transpose() * Eigen::Vector3d(0.0, 0.0, -9.81);
    for (const model::Side side : {model::Side::left, model::Side::right}) {
      const model::LegVector tau =
          dynamics->inverse_dynamics(side, model::leg_of(q, side), model::leg_of(qd, side),
                                     model::leg_of(qdd, side), gravity);
      for (int i = 0; i < model::kLegDofs; ++i) {
        const double expected = rne[static_cast<size_t>(6 + model::joint_slot(side, static_cast<model::LegJointId>(i)))];
        worst = std::max(worst, std::abs(tau(i) - expected));
        scale = std::max(scale, std::abs(expected));
      }
    }
  }
  EXPECT_GT(scale, 1.0) << "the cases must load the joints";
  EXPECT_LT(worst, 1e-9) << "largest difference (N m); largest torque " << scale;
}

}  // namespace
}  // namespace stoft::sim
