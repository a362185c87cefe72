// The ball of the lab's MJCF against planners' ball model (ball.h): the restitution of a drop
// and of a kick, and rolling (rolling predicted against MuJoCo).

#include <gtest/gtest.h>

#include <cmath>

#include "stoft/planners/ball.h"
#include "stoft/sim/mujoco.h"
#include "stoft/sim/scene.h"

namespace stoft::sim {
namespace {

// The lab's scene with the foot parked out of the way (1 m above the hip) and the ball where
// the test puts it.
struct Lab {
  ModelPtr model;
  DataPtr data;
  int ball_qpos = 0, ball_dof = 0;
  int foot_qpos[3] = {0, 0, 0}, foot_dof[3] = {0, 0, 0};

  explicit Lab(const SceneSpec& spec) {
    std::string why;
    model = compile_mjcf(foot_kick_mjcf(spec), &why);
    EXPECT_TRUE(model) << why;
    if (!model) return;
    data = make_data(*model);
    const int ball = mj_name2id(model.get(), mjOBJ_JOINT, kBallBody);
    ball_qpos = model->jnt_qposadr[ball];
    ball_dof = model->jnt_dofadr[ball];
    for (int i = 0; i < 3; ++i) {
      const int j = mj_name2id(model.get(), mjOBJ_JOINT, kFootJoints[i]);
      foot_qpos[i] = model->jnt_qposadr[j];
      foot_dof[i] = model->jnt_dofadr[j];
    }
    park_foot();
  }
  void park_foot() {
    for (int i = 0; i < 3; ++i) {
      data->qpos[foot_qpos[i]] = i == 2 ? 1.0 : 0.0;
      data->qvel[foot_dof[i]] = 0.0;
    }
  }
  void step() {
    park_foot();
    mj_step(model.get(), data.get());
  }
  Eigen::Vector3d ball_p() const {
    return {data->qpos[ball_qpos], data->qpos[ball_qpos + 1], data->qpos[ball_qpos + 2]};
  }
  Eigen::Vector3d ball_v() const {
    return {data->qvel[ball_dof], data->qvel[ball_dof + 1], data->qvel[ball_dof + 2]};
  }
  int warnings() const {
    int n = 0;
    for (int i = 0; i < mjNWARNING; ++i) n += data->warning[i].number;
    return n;
  }
};

SceneSpec lab_spec(double restitution) {
  SceneSpec s;
  s.ball.restitution = restitution;
  s.timestep = 0.0005;  // FootKickConfig's default
  s.hip = Eigen::Vector3d(-2.0, 0.0, 0.74);
  return s;
}

// Drops the ball from `height` (its bottom above the grass) and returns v_out / v_in of the
// first bounce.
double drop_restitution(double restitution, double height) {
  SceneSpec s = lab_spec(restitution);
  s.ball_centre = Eigen::Vector3d(0.0, 0.0, s.ball.radius + height);
  Lab lab(s);
  double v_in = 0.0;
  bool in_contact = false;
  for (int k = 0; k < 20000; ++k) {
    const double vz = lab.ball_v().z();
    lab.step();
    const bool contact = lab.ball_p().z() < s.ball.radius;
    if (contact && !in_contact) v_in = vz;
    if (!contact && in_contact) return -lab.ball_v().z() / v_in;
    in_contact = contact;
  }
  ADD_FAILURE() << "no bounce";
  return 0.0;
}

TEST(BallPhysics, DropRestitutionMatchesConfigured) {
  for (const double e : {0.55, 0.65, 0.75}) {
    for (const double height : {0.3, 1.0}) {
      EXPECT_NEAR(drop_restitution(e, height), e, 0.015) << "e " << e << " drop " << height << " m";
    }
  }
}

TEST(BallPhysics, RollingDecelerationMatchesBallModel) {
  const SceneSpec s = lab_spec(0.65);
  Lab lab(s);
  const double r = s.ball.radius;
  lab.data->qpos[lab.ball_qpos + 2] = r;
  for (int k = 0; k < 400; ++k) lab.step();  // settle on the grass
  // Rolling without slipping along x at 3 m/s: spin about +y.
  const double v0 = 3.0;
  lab.data->qvel[lab.ball_dof] = v0;
  lab.data->qvel[lab.ball_dof + 4] = v0 / r;
  const Eigen::Vector3d p0 = lab.ball_p();
  const double t = 4.0;
  const int steps = static_cast<int>(std::lround(t / s.timestep));
  for (int k = 0; k < steps; ++k) lab.step();
  const double measured = (v0 - lab.ball_v().x()) / t;
  EXPECT_NEAR(measured, s.ball.rolling_deceleration, 0.15 * s.ball.rolling_deceleration);

  planners::BallState start;
  start.p = p0;
  start.v = Eigen::Vector3d(v0, 0.0, 0.0);
  const planners::BallState predicted = planners::predict(s.ball, start, t);
  const double rolled = lab.ball_p().x() - p0.x();
  EXPECT_NEAR(rolled, predicted.p.x() - p0.x(), 0.15 * (predicted.p.x() - p0.x()));
  EXPECT_NEAR(lab.ball_v().x(), predicted.v.x(), 0.15 * v0);
  EXPECT_LT(std::abs(lab.ball_p().y() - p0.y()), 1e-6) << "a straight roll stays straight";
  EXPECT_EQ(lab.warnings(), 0);
}

// A ball launched along the grass without spin (as a kick through its centre leaves it) skids,
// then rolls: planners' prediction with the skid (BallParams::skid_friction) against MuJoCo.
TEST(BallPhysics, SkidThenRollMatchesBallModel) {
  SceneSpec s = lab_spec(0.65);
  Lab lab(s);
  const double r = s.ball.radius;
  lab.data->qpos[lab.ball_qpos + 2] = r;
  for (int k = 0; k < 400; ++k) lab.step();  // settle on the grass
  const double v0 = 3.0;
  lab.data->qvel[lab.ball_dof] = v0;  // no spin
  const Eigen::Vector3d p0 = lab.ball_p();
  planners::BallParams model = s.ball;
  model.skid_friction = s.contact.ground_sliding_friction;
  planners::BallState start;
  start.p = p0;
  start.v = Eigen::Vector3d(v0, 0.0, 0.0);
  double t = 0.0;
  for (const double until : {0.1, 0.5, 2.0, 4.0}) {
    while (t < until - 1e-9) {
      lab.step();
      t += s.timestep;
    }
    const planners::BallState predicted = planners::predict(model, start, t);
    EXPECT_NEAR(lab.ball_v().x(), predicted.v.x(), 0.02 * v0) << "t " << t;
    // 1 % of the way: MuJoCo's rolling is 0.2 % slower than configured and the soft contact
    // finishes the spin-up with a few ms of creep.
    EXPECT_NEAR(lab.ball_p().x(), predicted.p.x(), 0.005 + 0.01 * (predicted.p.x() - p0.x()))
        << "t " << t;
  }
  // The rolling model alone (no skid) would be off by the skid's speed loss.
  const planners::BallState no_skid = planners::predict(s.ball, start, t);
  EXPECT_GT(no_skid.v.x() - lab.ball_v().x(), 0.3 * v0);
  EXPECT_EQ(lab.warnings(), 0);
}

// The foot moving at constant velocity into a ball at rest: the ball leaves at the impact
// law's (1 + alpha) v_foot (a heavy foot, eq. contact_vel's forward form).
TEST(BallPhysics, KickFollowsTheImpactLaw) {
  for (const double speed : {1.0, 2.5, 4.0}) {
    SceneSpec s = lab_spec(0.65);
    s.hip = Eigen::Vector3d(0.0, 0.0, 0.74);
    s.ball_centre = Eigen::Vector3d(0.0, 0.0, s.ball.radius);
    Lab lab(s);
    const double contact = s.ball.radius + s.foot_radius;
    const double z = s.ball.radius - s.hip.z();
    double x = -contact - 0.02;
    bool touched = false, released = false;
    double after = 0.0;
    for (int k = 0; k < 4000 && !released; ++k) {
      lab.data->qpos[lab.foot_qpos[0]] = x;
      lab.data->qpos[lab.foot_qpos[1]] = 0.0;
      lab.data->qpos[lab.foot_qpos[2]] = z;
      lab.data->qvel[lab.foot_dof[0]] = speed;
      lab.data->qvel[lab.foot_dof[1]] = 0.0;
      lab.data->qvel[lab.foot_dof[2]] = 0.0;
      mj_step(lab.model.get(), lab.data.get());
      x += speed * s.timestep;
      const double gap = (lab.ball_p() - Eigen::Vector3d(x, 0.0, s.ball.radius)).norm() - contact;
      if (gap < 0.0) touched = true;
      if (touched && gap > 1e-4) {
        released = true;
        after = lab.ball_v().norm();
      }
    }
    ASSERT_TRUE(released) << speed;
    const double predicted =
        planners::ball_velocity_after(s.ball, Eigen::Vector3d::Zero(), Eigen::Vector3d(speed, 0, 0)).norm();
    EXPECT_NEAR(after, predicted, 0.05 * predicted) << "foot at " << speed << " m/s";
  }
}

// Against an RK4 integration of the contact that cannot pull: x'' = -(k x + b x') while that
// force pushes, free flight once it would pull.
TEST(BallPhysics, ContactDampingGivesTheUnilateralContactsRestitution) {
  const double k = 3e4;
  for (const double e : {0.3, 0.55, 0.65, 0.9}) {
    const double b = contact_damping(k, e);
    auto accel = [&](double x, double v) { return -std::max(0.0, k * x + b * v); };
    double x = 0.0, v = 1.0;
    const double h = 1e-7;
    while (k * x + b * v > 0.0) {
      const double k1x = v, k1v = accel(x, v);
      const double k2x = v + 0.5 * h * k1v, k2v = accel(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
      const double k3x = v + 0.5 * h * k2v, k3v = accel(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
      const double k4x = v + h * k3v, k4v = accel(x + h * k3x, v + h * k3v);
      x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
      v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    }
    EXPECT_NEAR(-v, e, 1e-4) << "configured e " << e;
    // The linear oscillator's law, which ignores that the contact lets go early, would give
    // less damping than needed.
    const double z_linear = -std::log(e) / std::sqrt(M_PI * M_PI + std::log(e) * std::log(e));
    EXPECT_GT(b, 2.0 * z_linear * std::sqrt(k));
  }
}

}  // namespace
}  // namespace stoft::sim
