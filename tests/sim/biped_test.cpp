// The biped scene against its URDF: MuJoCo (an independent implementation of the kinematics
// and of the inertia bookkeeping) must agree with model/'s urdfdom-based description, FK and
// Jacobians; and the compiled robot must stand under gravity with a joint PD hold.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <random>
#include <vector>

#include "stoft/model/biped.h"
#include "stoft/model/description.h"
#include "stoft/sim/biped.h"

namespace stoft::sim {
namespace {

using model::BipedKinematics;
using model::JointVector;
using model::LegVector;
using model::RobotDescription;
using model::Side;

struct BipedSimulation : ::testing::Test {
  void SetUp() override {
    std::string why;
    auto d = RobotDescription::load_file(model::default_urdf_path(), &why);
    ASSERT_TRUE(d) << why;
    robot = std::move(*d);
    auto s = BipedSim::create(robot, BipedSceneSpec{}, &why);
    ASSERT_TRUE(s) << why;
    sim.emplace(std::move(*s));
  }

  // Random joint angles inside each joint's range and a random base pose, seeded.
  void random_state(std::mt19937& rng, BaseState* base, JointVector* q) const {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (const Side side : {Side::left, Side::right}) {
      const model::JointRanges& r = sim->kinematics().ranges(side);
      LegVector leg;
      for (int i = 0; i < model::kLegDofs; ++i) leg(i) = r.lower(i) + u(rng) * (r.upper(i) - r.lower(i));
      model::set_leg(side, leg, q);
    }
    base->position = Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, 0.5 + u(rng));
    base->orientation = Eigen::Quaterniond(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5)
                            .normalized();
  }

  Eigen::Isometry3d body_pose(int body) const {
    const mjData& d = sim->data();
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.translation() = Eigen::Vector3d(d.xpos[3 * body], d.xpos[3 * body + 1], d.xpos[3 * body + 2]);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) t.linear()(r, c) = d.xmat[9 * body + 3 * r + c];
    return t;
  }
  Eigen::Isometry3d site_pose(int site) const {
    const mjData& d = sim->data();
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.translation() =
        Eigen::Vector3d(d.site_xpos[3 * site], d.site_xpos[3 * site + 1], d.site_xpos[3 * site + 2]);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) t.linear()(r, c) = d.site_xmat[9 * site + 3 * r + c];
    return t;
  }
  Eigen::Isometry3d base_pose() const {
    const BaseState b = sim->base_state();
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = b.orientation.normalized().toRotationMatrix();
    t.translation() = b.position;
    return t;
  }

  RobotDescription robot;
  std::optional<BipedSim> sim;
};

TEST_F(BipedSimulation, UrdfForwardKinematicsAgreesWithMujoco) {
  std::mt19937 rng(7);
  std::string why;
  double worst_body = 0.0, worst_sole = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    BaseState base;
    JointVector q;
    random_state(rng, &base, &q);
    sim->set_state(base, q, JointVector::Zero());
    const Eigen::Isometry3d world_base = base_pose();
    // Every link through the generic description FK.
    const auto positions = model::description_positions(robot, q, &why);
    ASSERT_TRUE(positions) << why;
    const std::vector<Eigen::Isometry3d> poses = robot.link_poses(*positions);
    for (std::size_t l = 0; l < robot.links().size(); ++l) {
      const std::string& name = robot.links()[l].name;
      const int body = mj_name2id(&sim->model(), mjOBJ_BODY, name.c_str());
      const Eigen::Isometry3d mj =
          body >= 0 ? body_pose(body)
                    : site_pose(mj_name2id(&sim->model(), mjOBJ_SITE, name.c_str()));
      ASSERT_TRUE(body >= 0 || mj_name2id(&sim->model(), mjOBJ_SITE, name.c_str()) >= 0) << name;
      worst_body = std::max(worst_body, ((world_base * poses[l]).matrix() - mj.matrix())
                                            .cwiseAbs()
                                            .maxCoeff());
    }
    // The fixed-size leg kinematics against the sole sites.
    for (const Side side : {Side::left, Side::right}) {
      const model::FootPose foot = sim->kinematics().foot_pose(side, model::leg_of(q, side));
      const Eigen::Isometry3d mj = world_base.inverse() * site_pose(sim->sole_site(side));
      worst_sole = std::max(worst_sole, (foot.position - mj.translation()).cwiseAbs().maxCoeff());
      worst_sole = std::max(worst_sole, (foot.rotation - mj.linear()).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LT(worst_body, 1e-9);
  EXPECT_LT(worst_sole, 1e-9);
}

TEST_F(BipedSimulation, MassesAndInertiasMatchTheCompiledModel) {
  const mjModel& m = sim->model();
  double total = 0.0;
  for (int b = 1; b < m.nbody; ++b) total += m.body_mass[b];
  EXPECT_NEAR(total, robot.total_mass(), 1e-12);
  EXPECT_NEAR(total, 40.0, 1e-12);  // the paper's robot
  for (const model::Link& link : robot.links()) {
    const int b = mj_name2id(&m, mjOBJ_BODY, link.name.c_str());
    if (b < 0) {
      EXPECT_EQ(link.inertial.mass, 0.0) << link.name << " became a site but has mass";
      continue;
    }
    EXPECT_NEAR(m.body_mass[b], link.inertial.mass, 1e-12) << link.name;
    const Eigen::Vector3d ipos(m.body_ipos[3 * b], m.body_ipos[3 * b + 1], m.body_ipos[3 * b + 2]);
    EXPECT_LT((ipos - link.inertial.com).norm(), 1e-12) << link.name;
    const Eigen::Quaterniond iq(m.body_iquat[4 * b], m.body_iquat[4 * b + 1],
                                m.body_iquat[4 * b + 2], m.body_iquat[4 * b + 3]);
    const Eigen::Vector3d principal(m.body_inertia[3 * b], m.body_inertia[3 * b + 1],
                                    m.body_inertia[3 * b + 2]);
    const Eigen::Matrix3d r = iq.normalized().toRotationMatrix();
    const Eigen::Matrix3d mj = r * principal.asDiagonal() * r.transpose();
    EXPECT_LT((mj - link.inertial.inertia).cwiseAbs().maxCoeff(),
              1e-9 * link.inertial.inertia.norm())
        << link.name;
  }
}

TEST_F(BipedSimulation, FootJacobianMatchesMujocoSiteJacobian) {
  std::mt19937 rng(11);
  const mjModel& m = sim->model();
  std::vector<mjtNum> jacp(3 * m.nv), jacr(3 * m.nv);
  double worst = 0.0;
  for (int trial = 0; trial < 30; ++trial) {
    BaseState base;
    JointVector q;
    random_state(rng, &base, &q);
    sim->set_state(base, q, JointVector::Zero());
    const Eigen::Matrix3d r_world_base = base.orientation.toRotationMatrix();
    for (const Side side : {Side::left, Side::right}) {
      mj_jacSite(&m, &sim->data(), jacp.data(), jacr.data(), sim->sole_site(side));
      const model::FootJacobian j = sim->kinematics().foot_jacobian(side, model::leg_of(q, side));
      for (int i = 0; i < model::kLegDofs; ++i) {
        const int dof = 6 + model::joint_slot(side, static_cast<model::LegJointId>(i));
        Eigen::Vector3d lin(jacp[dof], jacp[m.nv + dof], jacp[2 * m.nv + dof]);
        Eigen::Vector3d ang(jacr[dof], jacr[m.nv + dof], jacr[2 * m.nv + dof]);
        // MuJoCo's Jacobians are in the world frame; ours in the base frame.
        lin = r_world_base.transpose() * lin;
        ang = r_world_base.transpose() * ang;
        worst = std::max(worst, (lin - j.block<3, 1>(0, i)).cwiseAbs().maxCoeff());
        worst = std::max(worst, (ang - j.block<3, 1>(3, i)).cwiseAbs().maxCoeff());
      }
    }
  }
  EXPECT_LT(worst, 1e-9);
}

// The IMU site sits at the base origin with the trunk's axes: its orientation and rate are
// the free joint's (the rate in the trunk frame, as MuJoCo's free-joint qvel holds it).
TEST_F(BipedSimulation, ImuReadsTheBaseState) {
  std::mt19937 rng(17);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    BaseState base;
    JointVector q, qd;
    random_state(rng, &base, &q);
    base.angular_velocity = Eigen::Vector3d(n(rng), n(rng), n(rng));
    base.linear_velocity = Eigen::Vector3d(n(rng), n(rng), n(rng));
    for (int i = 0; i < model::kBipedDofs; ++i) qd(i) = n(rng);
    sim->set_state(base, q, qd);
    const ImuReading imu = sim->imu();
    EXPECT_LT(imu.orientation.angularDistance(base.orientation), 1e-12);
    EXPECT_LT((imu.angular_velocity - base.angular_velocity).norm(), 1e-12);
    const BaseState read = sim->base_state();
    EXPECT_LT((read.linear_velocity - base.linear_velocity).norm(), 1e-15);
    EXPECT_EQ(sim->joint_velocities(), qd);
    EXPECT_EQ(sim->joint_positions(), q);
  }
}

// The accelerometer after step() reads the step just taken: the base origin's acceleration
// (from its velocity change over the step) minus gravity, in the trunk frame. Checked in
// flight, legs driven by torques so that the trunk turns and is shaken. Joint damping is set
// to zero here: MuJoCo's Euler step integrates it implicitly, so the velocity change would
// then differ from the accelerometer's qacc by that correction (measured 1.4e-3 relative).
TEST_F(BipedSimulation, AccelerometerReadsTheStepJustTaken) {
  std::ifstream in(model::default_urdf_path());
  std::ostringstream text;
  text << in.rdbuf();
  std::string xml = text.str();
  for (std::size_t at; (at = xml.find("damping=\"0.05\"")) != std::string::npos;) {
    xml.replace(at, 15, "damping=\"0\"");
  }
  std::string why;
  const auto undamped = RobotDescription::load_string(xml, "undamped.urdf", &why);
  ASSERT_TRUE(undamped) << why;
  sim = BipedSim::create(*undamped, BipedSceneSpec{}, &why);
  ASSERT_TRUE(sim) << why;
  BaseState base;
  base.position = Eigen::Vector3d(0.0, 0.0, 5.0);
  base.angular_velocity = Eigen::Vector3d(0.5, -1.0, 2.0);
  sim->set_state(base, model::standing_pose(sim->kinematics().geometry(), 0.74),
                 JointVector::Zero());
  const double h = sim->model().opt.timestep;
  const Eigen::Vector3d g(0.0, 0.0, -9.81);
  double worst = 0.0, largest = 0.0;
  for (int k = 0; k < 200; ++k) {
    JointVector tau;
    for (int i = 0; i < model::kBipedDofs; ++i) tau(i) = 10.0 * std::sin(0.05 * k + i);
    sim->set_joint_torques(tau);
    const BaseState before = sim->base_state();
    sim->step();
    const Eigen::Vector3d a = (sim->base_state().linear_velocity - before.linear_velocity) / h;
    const Eigen::Vector3d expected = before.orientation.toRotationMatrix().transpose() * (a - g);
    worst = std::max(worst, (sim->imu().acceleration - expected).norm());
    largest = std::max(largest, expected.norm());
  }
  EXPECT_GT(largest, 1.0);  // the legs really shake the trunk
  EXPECT_LT(worst, 1e-9 * largest);
}

// model::srb_parameters against MuJoCo's composite-body quantities at the nominal stance:
// subtree_com of the trunk and the sum of every body's cinert (each body's inertia about the
// robot's CoM, world axes).
TEST_F(BipedSimulation, SrbParametersMatchMujocoCompositeInertia) {
  const double hip_height = model::LegGeometry{}.nominal_hip_height;
  sim->set_standing_pose(hip_height);
  std::string why;
  const auto srb = model::srb_parameters(
      robot, model::standing_pose(sim->kinematics().geometry(), hip_height), &why);
  ASSERT_TRUE(srb) << why;
  const mjModel& m = sim->model();
  const mjData& d = sim->data();
  const int trunk = sim->trunk_body();
  const Eigen::Vector3d com(d.subtree_com[3 * trunk], d.subtree_com[3 * trunk + 1],
                            d.subtree_com[3 * trunk + 2]);
  const Eigen::Isometry3d base = base_pose();
  EXPECT_LT((base * srb->com - com).norm(), 1e-12);
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  double mass = 0.0;
  for (int b = 1; b < m.nbody; ++b) {
    const mjtNum* c = d.cinert + 10 * b;  // (xx yy zz xy xz yz, m c, m)
    inertia += (Eigen::Matrix3d() << c[0], c[3], c[4], c[3], c[1], c[5], c[4], c[5], c[2]).finished();
    mass += c[9];
  }
  EXPECT_NEAR(mass, srb->mass, 1e-12);
  // Upright at yaw 0: base and world axes coincide.
  EXPECT_LT((inertia - srb->inertia).cwiseAbs().maxCoeff(), 1e-9);
}

// A push on the trunk in flight (no contacts, joints free): the robot's linear momentum
// changes by exactly the impulse (plus gravity's), the physics an estimator's push test needs.
TEST_F(BipedSimulation, BaseWrenchChangesMomentumByTheImpulse) {
  BaseState base;
  base.position = Eigen::Vector3d(0.0, 0.0, 3.0);  // far above the ground
  sim->set_state(base, model::standing_pose(sim->kinematics().geometry(), 0.74),
                 JointVector::Zero());
  const mjModel& m = sim->model();
  auto momentum = [&]() -> Eigen::Vector3d {
    mj_forward(&m, &sim->data());
    mj_subtreeVel(&m, &sim->data());
    const int t = sim->trunk_body();
    return robot.total_mass() * Eigen::Vector3d(sim->data().subtree_linvel[3 * t],
                                                sim->data().subtree_linvel[3 * t + 1],
                                                sim->data().subtree_linvel[3 * t + 2]);
  };
  const Eigen::Vector3d before = momentum();
  const Eigen::Vector3d force(60.0, -30.0, 0.0);
  sim->set_base_wrench(force);
  const int steps = 100;
  for (int k = 0; k < steps; ++k) sim->step();
  sim->set_base_wrench(Eigen::Vector3d::Zero());
  const double t = steps * m.opt.timestep;
  const Eigen::Vector3d expected =
      before + (force + Eigen::Vector3d(0, 0, -9.81 * robot.total_mass())) * t;
  // Not to round-off: MuJoCo's Euler step treats joint damping implicitly ((M + h D) in place
  // of M), which leaks a little of the internal damping into the base (measured 1.3e-6).
  EXPECT_LT((momentum() - expected).norm(), 1e-5 * expected.norm());
  EXPECT_EQ(sim->total_normal_force(), 0.0);
}

TEST_F(BipedSimulation, StepsAreDeterministic) {
  auto run = [this]() {
    std::string why;
    auto s = BipedSim::create(robot, BipedSceneSpec{}, &why);
    EXPECT_TRUE(s) << why;
    s->set_standing_pose(0.72);
    std::mt19937 rng(21);
    std::uniform_real_distribution<double> u(-20.0, 20.0);
    for (int k = 0; k < 300; ++k) {
      JointVector tau;
      for (int i = 0; i < model::kBipedDofs; ++i) tau(i) = u(rng);
      s->set_joint_torques(tau);
      s->step();
    }
    return std::vector<double>(s->data().qpos, s->data().qpos + s->model().nq);
  };
  EXPECT_EQ(run(), run());
}

// Physics sanity: the standing pose held by a stiff joint PD (test-only) stays up for one
// simulated second, and the ground carries the robot's weight.
TEST_F(BipedSimulation, StandsUnderGravityWithJointPdHold) {
  const double hip_height = model::LegGeometry{}.nominal_hip_height;
  sim->set_standing_pose(hip_height);
  const JointVector q_ref = sim->joint_positions();
  // Stiff enough that the legs' series stiffness beats gravity's toppling torque (m g h is
  // about 370 N m/rad); the damping stays below the explicit-PD bound 2 I / dt of the lightest
  // joint (hip yaw: leg inertia about z plus armature, ~0.02 kg m^2), so the slow trunk-pitch
  // mode of the hold rings lightly rather than being damped out.
  const double kp = 2000.0, kd = 30.0;
  const double weight = robot.total_mass() * 9.81;
  double force_sum = 0.0;
  int force_samples = 0;
  const int steps = static_cast<int>(std::lround(1.0 / sim->model().opt.timestep));
  for (int k = 0; k < steps; ++k) {
    const JointVector tau = kp * (q_ref - sim->joint_positions()) - kd * sim->joint_velocities();
    sim->set_joint_torques(tau);
    sim->step();
    if (sim->time() > 0.5) {
      force_sum += sim->total_normal_force();
      ++force_samples;
    }
  }
  const BaseState b = sim->base_state();
  const Eigen::Vector3d up = b.orientation.toRotationMatrix().col(2);
  EXPECT_GT(b.position.z(), hip_height - 0.03);
  EXPECT_GT(up.z(), std::cos(5.0 * M_PI / 180.0));  // trunk within 5 degrees of upright
  EXPECT_LT(b.linear_velocity.norm(), 0.1);
  EXPECT_LT(std::hypot(b.position.x(), b.position.y()), 0.05);
  EXPECT_NEAR(force_sum / force_samples, weight, 0.01 * weight);
  const std::array<double, 2> feet = sim->foot_normal_forces();
  EXPECT_NEAR(feet[0] + feet[1], sim->total_normal_force(), 1e-9);  // only the feet touch
  EXPECT_NEAR(feet[0], feet[1], 0.1 * weight);                      // symmetric stance
  const std::array<double, 2> touch = sim->foot_touch();
  EXPECT_NEAR(touch[0] + touch[1], weight, 0.05 * weight);
  // The soles rest on the ground, flat, sunk no more than the contact's softness allows.
  for (const Side side : {Side::left, Side::right}) {
    const model::FootPose foot = sim->foot_pose_world(side);
    EXPECT_NEAR(foot.position.z(), 0.0, 0.002);
    EXPECT_GT(foot.rotation(2, 2), std::cos(2.0 * M_PI / 180.0));
  }
  // The IMU at rest reads +g along the trunk's z.
  EXPECT_NEAR(sim->imu().acceleration.z(), 9.81, 0.1);
}

}  // namespace
}  // namespace stoft::sim

namespace stoft::sim {
namespace {

TEST(BipedScene, MissingOrBadDescriptionIsAnErrorNamingIt) {
  std::string why;
  BipedSceneSpec spec;
  spec.urdf_path = "/nonexistent/pearl.urdf";
  EXPECT_FALSE(BipedSim::create(spec, &why));
  EXPECT_NE(why.find("/nonexistent/pearl.urdf"), std::string::npos) << why;
  spec = BipedSceneSpec{};
  spec.timestep = 0.0;
  EXPECT_FALSE(BipedSim::create(spec, &why));
  EXPECT_NE(why.find("timestep"), std::string::npos) << why;
  spec = BipedSceneSpec{};
  spec.world_extras = "<geom type=\"sphere\"/>";  // MuJoCo refuses a sphere without a size
  EXPECT_FALSE(BipedSim::create(spec, &why));
  EXPECT_NE(why.find("pearl.urdf"), std::string::npos) << why;
}

}  // namespace
}  // namespace stoft::sim
