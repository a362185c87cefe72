// Leg kinematics of the biped built from the URDF: the planners' LegGeometry defaults equal
// the description's, the fixed-size FK agrees with leg.h's independent leg_points, the foot
// Jacobian matches central finite differences, inverse kinematics round-trips and refuses
// what the leg cannot reach, and the real-time calls allocate nothing.

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <random>

#include <Eigen/Geometry>

#include "stoft/model/biped.h"
#include "stoft/model/description.h"
#include "stoft/model/leg.h"
#include "stoft/solvers/gradient_checker.h"

// Last: its malloc and friends are defined after every header has declared them.
#include "common/allocation_hook.h"

// Counts heap allocations so a test can show a call makes none.
namespace {
std::atomic<long> g_allocations{0};
}
// Every allocation the binary makes passes here (common/allocation_hook.h).
void stoft_test_on_allocation() { g_allocations.fetch_add(1, std::memory_order_relaxed); }

namespace stoft::model {
namespace {

struct Kinematics : ::testing::Test {
  void SetUp() override {
    std::string why;
    auto d = RobotDescription::load_file(default_urdf_path(), &why);
    ASSERT_TRUE(d) << why;
    robot = std::move(*d);
    auto k = BipedKinematics::create(robot, &why);
    ASSERT_TRUE(k) << why;
    kin = *k;
  }

  LegVector random_leg(std::mt19937& rng, Side side, double margin = 0.0) const {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const JointRanges& r = kin.ranges(side);
    LegVector q;
    for (int i = 0; i < kLegDofs; ++i) {
      q(i) = r.lower(i) + margin + u(rng) * (r.upper(i) - r.lower(i) - 2.0 * margin);
    }
    return q;
  }

  RobotDescription robot;
  BipedKinematics kin;
};

TEST_F(Kinematics, PlannerLegGeometryDefaultsEqualTheUrdf) {
  const LegGeometry defaults;
  const LegGeometry& urdf = kin.geometry();
  EXPECT_DOUBLE_EQ(urdf.hip_width, defaults.hip_width);
  EXPECT_DOUBLE_EQ(urdf.thigh_length, defaults.thigh_length);
  EXPECT_DOUBLE_EQ(urdf.shank_length, defaults.shank_length);
  EXPECT_DOUBLE_EQ(urdf.ankle_height, defaults.ankle_height);
  EXPECT_DOUBLE_EQ(urdf.toe_length, defaults.toe_length);
  EXPECT_DOUBLE_EQ(urdf.heel_length, defaults.heel_length);
  EXPECT_DOUBLE_EQ(urdf.thigh_radius, defaults.thigh_radius);
  EXPECT_DOUBLE_EQ(urdf.shank_radius, defaults.shank_radius);
  EXPECT_DOUBLE_EQ(urdf.foot_radius, defaults.foot_radius);
  EXPECT_DOUBLE_EQ(urdf.nominal_hip_height, defaults.nominal_hip_height);
  EXPECT_NEAR(kin.hip_position(Side::left).y(), 0.5 * defaults.hip_width, 1e-15);
  EXPECT_NEAR(kin.hip_position(Side::right).y(), -0.5 * defaults.hip_width, 1e-15);
  // The nominal stance is inside every joint range.
  const JointVector stand = standing_pose(urdf, urdf.nominal_hip_height);
  for (const Side side : {Side::left, Side::right}) {
    const LegVector q = leg_of(stand, side);
    EXPECT_TRUE((q.array() >= kin.ranges(side).lower.array()).all());
    EXPECT_TRUE((q.array() <= kin.ranges(side).upper.array()).all());
  }
}

TEST_F(Kinematics, ForwardKinematicsAgreesWithPlannerLegPoints) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    for (const Side side : {Side::left, Side::right}) {
      const LegVector q = random_leg(rng, side);
      const FootPose foot = kin.foot_pose(side, q);
      const LegPoints p = leg_points(kin.geometry(), to_leg_joints(q), kin.hip_position(side));
      const LegGeometry& g = kin.geometry();
      EXPECT_LT((foot.position + foot.rotation * Eigen::Vector3d(0, 0, g.ankle_height) - p.ankle)
                    .norm(),
                1e-12);
      EXPECT_LT((foot.position + foot.rotation * Eigen::Vector3d(g.toe_length, 0, 0) - p.toe).norm(),
                1e-12);
      EXPECT_LT(
          (foot.position + foot.rotation * Eigen::Vector3d(-g.heel_length, 0, 0) - p.heel).norm(),
          1e-12);
    }
  }
}

TEST_F(Kinematics, StandingPoseHasFlatFeetUnderTheHips) {
  const LegGeometry& g = kin.geometry();
  const JointVector q = standing_pose(g, 0.70);
  for (const Side side : {Side::left, Side::right}) {
    const FootPose foot = kin.foot_pose(side, leg_of(q, side));
    const Eigen::Vector3d hip = kin.hip_position(side);
    EXPECT_LT((foot.position - (hip - Eigen::Vector3d(0, 0, 0.70))).norm(), 1e-12);
    EXPECT_LT((foot.rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST_F(Kinematics, FootJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(5);
  solvers::GradientCheckOptions fd;
  fd.relative_step = 1e-6;
  fd.tolerance = 1e-8;  // the Jacobian's entries are below 1 m: an absolute error
  for (int trial = 0; trial < 100; ++trial) {
    for (const Side side : {Side::left, Side::right}) {
      const LegVector q = random_leg(rng, side);
      FootPose pose;
      FootJacobian j;
      kin.foot_pose_and_jacobian(side, q, &pose, &j);
      EXPECT_LT((pose.position - kin.foot_pose(side, q).position).norm(), 1e-15);
      EXPECT_EQ(j, kin.foot_jacobian(side, q));
      // The foot's position and its rotation away from the pose at q (as an angle-axis vector in
      // the base frame): their derivatives at q are the linear and angular Jacobian rows.
      const solvers::VectorFunction foot = [&](const Eigen::VectorXd& x, Eigen::VectorXd* y) {
        const FootPose a = kin.foot_pose(side, LegVector(x));
        const Eigen::AngleAxisd d(a.rotation * pose.rotation.transpose());
        y->resize(6);
        y->head<3>() = a.position;
        y->tail<3>() = d.angle() * d.axis();
        return true;
      };
      const solvers::DerivativeCheck check =
          solvers::check_jacobian(foot, Eigen::MatrixXd(j), Eigen::VectorXd(q), fd);
      EXPECT_TRUE(check.passed) << check.message;
    }
  }
}

TEST_F(Kinematics, InverseKinematicsRoundTripsReachableTargets) {
  std::mt19937 rng(9);
  int solved = 0;
  for (int trial = 0; trial < 500; ++trial) {
    for (const Side side : {Side::left, Side::right}) {
      // Keep clear of the straight knee (the lower limit), where the two IK branches meet.
      LegVector q = random_leg(rng, side, 1e-3);
      const FootTarget target = kin.target_of(side, q);
      LegVector solution;
      const IkStatus status = kin.inverse(side, target, &solution);
      ASSERT_EQ(status, IkStatus::solved) << to_string(status) << " at " << q.transpose();
      EXPECT_LT((solution - q).cwiseAbs().maxCoeff(), 1e-9) << q.transpose();
      const FootPose a = kin.foot_pose(side, solution);
      const FootPose b = kin.foot_pose(side, q);
      EXPECT_LT((a.position - b.position).norm(), 1e-12);
      EXPECT_LT((a.rotation - b.rotation).cwiseAbs().maxCoeff(), 1e-12);
      ++solved;
    }
  }
  EXPECT_EQ(solved, 1000);
}

TEST_F(Kinematics, InverseKinematicsRefusesWhatTheLegCannotDo) {
  const LegGeometry& g = kin.geometry();
  const Eigen::Vector3d hip = kin.hip_position(Side::left);
  LegVector q;
  // Beyond the leg's length straight below the hip.
  FootTarget far;
  far.position = hip - Eigen::Vector3d(0, 0, g.thigh_length + g.shank_length + g.ankle_height + 0.05);
  EXPECT_EQ(kin.inverse(Side::left, far, &q), IkStatus::out_of_reach);
  EXPECT_NEAR(q(3), 0.0, 1e-12);  // the straightest leg, pointing at the target
  EXPECT_TRUE(q.allFinite());
  // The ankle at the hip centre.
  FootTarget at_hip;
  at_hip.position = hip - Eigen::Vector3d(0, 0, g.ankle_height);
  EXPECT_EQ(kin.inverse(Side::left, at_hip, &q), IkStatus::out_of_reach);
  EXPECT_TRUE(q.allFinite());
  // Reachable in length, but the left foot crossing far under the right hip needs more inward
  // hip roll than the joint allows.
  FootTarget crossed;
  crossed.position = hip + Eigen::Vector3d(0, -0.5, -0.55);
  EXPECT_EQ(kin.inverse(Side::left, crossed, &q), IkStatus::outside_joint_limits);
  EXPECT_LT(q(1), kin.ranges(Side::left).lower(1));
  // A foot yaw past the hip yaw range.
  FootTarget twisted;
  twisted.position = hip - Eigen::Vector3d(0, 0, 0.7);
  twisted.yaw = 1.5;
  EXPECT_EQ(kin.inverse(Side::left, twisted, &q), IkStatus::outside_joint_limits);
  // NaN in, a status out and no exception.
  FootTarget nan;
  nan.position = Eigen::Vector3d(std::nan(""), 0, -0.7);
  EXPECT_NE(kin.inverse(Side::left, nan, &q), IkStatus::solved);
}

TEST_F(Kinematics, RealTimeCallsAllocateNothing) {
  std::mt19937 rng(13);
  LegVector q = random_leg(rng, Side::right, 1e-3);
  FootPose pose;
  FootJacobian j;
  LegVector out;
  const long before = g_allocations.load();
  double sink = 0.0;
  for (int i = 0; i < 1000; ++i) {
    kin.foot_pose_and_jacobian(Side::right, q, &pose, &j);
    const FootTarget t = kin.target_of(Side::right, q);
    sink += static_cast<int>(kin.inverse(Side::right, t, &out)) + j(0, 0) + pose.position.x();
    q(2) += 1e-6;
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST_F(Kinematics, SrbParametersAtTheNominalStance) {
  std::string why;
  const JointVector stand = standing_pose(kin.geometry(), kin.geometry().nominal_hip_height);
  const auto srb = srb_parameters(robot, stand, &why);
  ASSERT_TRUE(srb) << why;
  EXPECT_NEAR(srb->mass, 40.0, 1e-12);
  // Symmetric robot: the CoM on the x-z plane; above the hips (trunk-heavy).
  EXPECT_NEAR(srb->com.y(), 0.0, 1e-12);
  EXPECT_GT(srb->com.z(), 0.1);
  EXPECT_LT((srb->inertia - srb->inertia.transpose()).norm(), 1e-12);
  // Independent check of the composite inertia about the CoM: the same sum about the base
  // origin, moved to the CoM by the parallel-axis theorem.
  const auto positions = description_positions(robot, stand, &why);
  ASSERT_TRUE(positions);
  const auto poses = robot.link_poses(*positions);
  Eigen::Matrix3d about_origin = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Inertial& in = robot.links()[i].inertial;
    const Eigen::Matrix3d r = poses[i].linear();
    const Eigen::Vector3d c = poses[i] * in.com;
    about_origin += r * in.inertia * r.transpose() +
                    in.mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  }
  const Eigen::Vector3d c = srb->com;
  const Eigen::Matrix3d shifted =
      about_origin - srb->mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  EXPECT_LT((shifted - srb->inertia).cwiseAbs().maxCoeff(), 1e-12);
  // Missing joints are an error naming the joint.
  RobotDescription trunk_only = *RobotDescription::load_string(
      "<robot name=\"t\"><link name=\"trunk\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" "
      "iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link></robot>",
      "t.urdf", &why);
  EXPECT_FALSE(srb_parameters(trunk_only, stand, &why));
  EXPECT_NE(why.find("left_hip_yaw"), std::string::npos) << why;
}

}  // namespace
}  // namespace stoft::model
