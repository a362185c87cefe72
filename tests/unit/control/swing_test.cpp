#include "stoft/control/swing.h"

#include <gtest/gtest.h>

#include "stoft/control/so3.h"
#include "stoft/solvers/gradient_checker.h"

namespace stoft::control {
namespace {

class SwingTest : public ::testing::TestWithParam<SwingPlanner> {};

const Eigen::Vector3d kA(0.1, 0.12, 0.02);
const Eigen::Vector3d kC(0.35, 0.08, 0.02);
constexpr double kT = 0.3;
constexpr double kHeight = 0.08;

TEST_P(SwingTest, LeavesAtRestPassesTheApexAndLandsAtRest) {
  SwingTrajectory swing(GetParam());
  const Eigen::Matrix3d R0 = rot_z(0.1), R1 = rot_z(0.4);
  swing.start(kA, R0, kC, R1, kT, kHeight);
  const SwingReference a = swing.sample(0.0), b = swing.sample(kT / 2), c = swing.sample(kT);
  EXPECT_LT((a.p - kA).norm(), 1e-12);
  EXPECT_LT(a.v.norm(), 1e-9);
  EXPECT_LT((c.p - kC).norm(), 1e-9);
  EXPECT_LT(c.v.norm(), 1e-9);
  // B: the symmetric midpoint, swing height above the ends (STOFT's walking mode pins it).
  EXPECT_NEAR(b.p.z(), 0.02 + kHeight, 1e-9);
  EXPECT_NEAR(b.p.x(), 0.5 * (kA.x() + kC.x()), 1e-9);
  // Never below the ends' height.
  for (double t = 0.0; t <= kT; t += 0.005) EXPECT_GE(swing.sample(t).p.z(), 0.02 - 1e-9);
  EXPECT_LT((a.R - R0).norm(), 1e-12);
  EXPECT_LT((c.R - R1).norm(), 1e-12);
}

TEST_P(SwingTest, VelocityAndAngularVelocityAreTheDerivatives) {
  SwingTrajectory swing(GetParam());
  swing.start(kA, rot_z(0.0), kC, rot_z(0.5) * so3_exp(Eigen::Vector3d(0.0, 0.2, 0.0)), kT,
              kHeight);
  // The reference's position, velocity and rotation (column-major) as functions of time.
  const solvers::VectorFunction reference = [&](const Eigen::VectorXd& t, Eigen::VectorXd* y) {
    const SwingReference r = swing.sample(t(0));
    y->resize(15);
    *y << r.p, r.v, Eigen::Map<const Eigen::Matrix<double, 9, 1>>(r.R.data());
    return true;
  };
  solvers::GradientCheckOptions fd;
  fd.relative_step = 1e-6;  // t < 1: a step of 1e-6 s
  for (double t : {0.03, 0.11, 0.17, 0.26}) {
    const SwingReference s = swing.sample(t);
    Eigen::MatrixXd d;
    ASSERT_TRUE(solvers::numeric_jacobian(reference, Eigen::VectorXd::Constant(1, t), fd, &d));
    EXPECT_LT((d.block<3, 1>(0, 0) - s.v).norm(), 1e-5) << t;
    EXPECT_LT((d.block<3, 1>(3, 0) - s.a).norm(), 1e-3) << t;
    // dR/dt R^T = [omega]x in the world frame.
    const Eigen::Matrix3d dR = Eigen::Map<const Eigen::Matrix3d>(d.col(0).data() + 6);
    const Eigen::Matrix3d W = dR * s.R.transpose();
    EXPECT_LT((Eigen::Vector3d(W(2, 1), W(0, 2), W(1, 0)) - s.omega).norm(), 1e-6) << t;
  }
}

INSTANTIATE_TEST_SUITE_P(Planners, SwingTest,
                         ::testing::Values(SwingPlanner::stoft, SwingPlanner::bezier),
                         [](const auto& info) { return std::string(to_string(info.param)); });

TEST(StoftSwing, RetargetKeepsTheReferenceSmoothAndLandsOnTheNewFoothold) {
  SwingTrajectory swing(SwingPlanner::stoft);
  swing.start(kA, Eigen::Matrix3d::Identity(), kC, Eigen::Matrix3d::Identity(), kT, kHeight);
  const Eigen::Vector3d moved = kC + Eigen::Vector3d(0.05, -0.03, 0.0);
  for (double t : {0.07, 0.2}) {  // once before the apex, once after
    const SwingReference before = swing.sample(t);
    swing.retarget(moved, Eigen::Matrix3d::Identity(), t);
    const SwingReference after = swing.sample(t);
    EXPECT_LT((before.p - after.p).norm(), 1e-9) << t;
    EXPECT_LT((before.v - after.v).norm(), 1e-9) << t;
    EXPECT_LT((before.a - after.a).norm(), 1e-6) << t;
  }
  EXPECT_LT((swing.sample(kT).p - moved).norm(), 1e-9);
  EXPECT_LT(swing.sample(kT).v.norm(), 1e-9);
  // Inside the freeze window the foothold no longer moves.
  swing.retarget(kC, Eigen::Matrix3d::Identity(), kT - 0.01);
  EXPECT_LT((swing.sample(kT).p - moved).norm(), 1e-9);
}

TEST(Foothold, RaibertRule) {
  FootholdOptions o;
  o.raibert_gain = 0.1;
  const Eigen::Vector3d hip(1.0, 2.1, 0.0), base(1.0, 2.0, 0.9);
  // At rest on command the foot goes under the hip.
  Eigen::Vector3d p = raibert_foothold(o, hip, base, 0.0, 1.0, Eigen::Vector3d::Zero(),
                                       Eigen::Vector3d::Zero(), 0.4);
  EXPECT_LT((p - hip).norm(), 1e-12);
  // p_hip + v T/2 + k (v - v_des).
  const Eigen::Vector3d v(0.5, 0.0, 0.0), v_des(0.3, 0.0, 0.0);
  p = raibert_foothold(o, hip, base, 0.0, 1.0, v, v_des, 0.4);
  EXPECT_NEAR(p.x(), 1.0 + 0.5 * 0.2 + 0.1 * 0.2, 1e-12);
  EXPECT_NEAR(p.y(), 2.1, 1e-12);
  // Clipped to max_step.
  p = raibert_foothold(o, hip, base, 0.0, 1.0, Eigen::Vector3d(5.0, 0, 0), v_des, 0.4);
  EXPECT_NEAR((p - hip).norm(), o.max_step, 1e-12);
  // A left foot pushed right of the centre line stops min_lateral left of it.
  p = raibert_foothold(o, hip, base, 0.0, 1.0, Eigen::Vector3d(0, -1.0, 0),
                       Eigen::Vector3d::Zero(), 0.4);
  EXPECT_NEAR(p.y() - base.y(), o.min_lateral, 1e-12);
}

}  // namespace
}  // namespace stoft::control
