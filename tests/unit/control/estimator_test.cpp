// The Kalman filter against a synthetic motion with a known answer: the base moves on a smooth
// path, the feet stand on the ground (or one swings), and the sensors are synthesized from it
// exactly (the fake "kinematics" is the inverse of the motion).
#include "stoft/control/estimator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "stoft/control/so3.h"
#include "stoft/solvers/gradient_checker.h"

namespace stoft::control {
namespace {

struct Motion {
  // p(t), v(t), a(t) and a yaw-roll-pitch wobble.
  Eigen::Vector3d p(double t) const {
    return {0.3 * t, 0.05 * std::sin(2.0 * t), 0.9 + 0.01 * std::sin(3.0 * t)};
  }
  Eigen::Vector3d v(double t) const {
    return {0.3, 0.1 * std::cos(2.0 * t), 0.03 * std::cos(3.0 * t)};
  }
  Eigen::Vector3d a(double t) const {
    return {0.0, -0.2 * std::sin(2.0 * t), -0.09 * std::sin(3.0 * t)};
  }
  Eigen::Vector3d angles(double t) const {  // body rotation vector
    return {0.03 * std::sin(1.7 * t), 0.02 * std::sin(2.3 * t), 0.2 * t};
  }
  Eigen::Matrix3d R(double t) const { return so3_exp(angles(t)); }
  Eigen::Vector3d omega(double t) const {  // world, by differentiation of R: [omega]x = R' R^T
    const solvers::VectorFunction rotation = [this](const Eigen::VectorXd& x, Eigen::VectorXd* y) {
      const Eigen::Matrix3d r = R(x(0));
      *y = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(r.data());
      return true;
    };
    solvers::GradientCheckOptions fd;
    fd.relative_step = 1e-6 / std::max(1.0, std::abs(t));  // a step of 1e-6 s at any t
    Eigen::MatrixXd d;
    if (!solvers::numeric_jacobian(rotation, Eigen::VectorXd::Constant(1, t), fd, &d)) {
      return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    }
    const Eigen::Matrix3d W = Eigen::Map<const Eigen::Matrix3d>(d.data()) * R(t).transpose();
    return {W(2, 1), W(0, 2), W(1, 0)};
  }
};

// A foot at world point f (moving with velocity fv) seen from the base: position and the joint
// velocity that reproduces the relative velocity through a Jacobian [I 0].
void synthesize(const Motion& mo, double t, const Eigen::Vector3d& f, const Eigen::Vector3d& fv,
                FootKinematics* k, LegVector* qd) {
  const Eigen::Matrix3d R = mo.R(t);
  const Eigen::Vector3d r = f - mo.p(t);
  k->position = R.transpose() * r;
  k->jacobian.setZero();
  k->jacobian.topLeftCorner<3, 3>().setIdentity();
  // d/dt (R r_b) = fv - v  and  d/dt (R r_b) = omega x r + R r_b'.
  qd->setZero();
  qd->head<3>() = R.transpose() * (fv - mo.v(t) - mo.omega(t).cross(r));
}

TEST(StateEstimator, KalmanFilterTracksAKnownMotion) {
  const Motion mo;
  EstimatorOptions options;
  options.kind = EstimatorKind::kf;
  StateEstimator est(options);
  const double dt = 0.001;
  // Feet fixed on the ground until one starts to swing, see below.
  Eigen::Vector3d feet[2] = {{0.0, 0.1, 0.0}, {0.0, -0.1, 0.0}};
  std::array<FootKinematics, 2> k;
  Measurements m;
  for (int i = 0; i < 2; ++i) {
    LegVector qd;
    synthesize(mo, 0.0, feet[i], Eigen::Vector3d::Zero(), &k[i], &qd);
  }
  BaseState start;
  start.position = mo.p(0.0) + Eigen::Vector3d(0.0, 0.0, 0.02);  // a wrong height
  start.velocity = mo.v(0.0) + Eigen::Vector3d(0.2, -0.1, 0.0);  // and a wrong velocity
  start.rotation = mo.R(0.0);
  est.reset(start, k);

  double worst_p = 0.0, worst_v = 0.0;
  for (int n = 1; n <= 3000; ++n) {
    const double t = n * dt;
    // From 1 s to 1.3 s foot 1 swings forward along a known path, then lands again.
    std::array<bool, 2> contact{true, true};
    Eigen::Vector3d fv1 = Eigen::Vector3d::Zero();
    if (t > 1.0 && t <= 1.3) {
      contact[1] = false;
      const double s = (t - 1.0) / 0.3;
      feet[1] = Eigen::Vector3d(0.3 * s, -0.1, 0.05 * std::sin(M_PI * s));
      fv1 = Eigen::Vector3d(1.0, 0.0, 0.05 * M_PI / 0.3 * std::cos(M_PI * s));
    }
    LegVector qd0, qd1;
    synthesize(mo, t, feet[0], Eigen::Vector3d::Zero(), &k[0], &qd0);
    synthesize(mo, t, feet[1], fv1, &k[1], &qd1);
    m.time = t;
    m.imu_orientation = Eigen::Quaterniond(mo.R(t));
    m.imu_angular_rate = mo.R(t).transpose() * mo.omega(t);
    m.imu_acceleration = mo.R(t).transpose() * (mo.a(t) + Eigen::Vector3d(0.0, 0.0, 9.81));
    m.qd.head<5>() = qd0;
    m.qd.tail<5>() = qd1;
    est.update(m, k, contact, dt, nullptr);
    if (t > 0.5) {
      worst_p = std::max(worst_p, (est.state().position - mo.p(t)).norm());
      worst_v = std::max(worst_v, (est.state().velocity - mo.v(t)).norm());
    }
  }
  // The initial errors are corrected within half a second and stay corrected through a swing.
  EXPECT_LT(worst_p, 0.005);
  EXPECT_LT(worst_v, 0.01);
  EXPECT_LT((est.state().rotation - mo.R(3.0)).norm(), 1e-9);
  EXPECT_LT((est.state().angular_velocity - mo.omega(3.0)).norm(), 1e-6);
  // The swung foot's estimate followed it to its new place.
  EXPECT_LT((est.filter_state().segment<3>(9) - Eigen::Vector3d(0.3, -0.1, 0.0)).norm(), 0.005);
}

TEST(StateEstimator, TruthModeForwardsTheGivenState) {
  StateEstimator est;  // truth by default
  BaseState truth;
  truth.position = Eigen::Vector3d(1, 2, 3);
  truth.velocity = Eigen::Vector3d(0.1, 0, 0);
  est.update(Measurements{}, {}, {true, true}, 0.001, &truth);
  EXPECT_EQ(est.state().position, truth.position);
  EXPECT_EQ(est.state().velocity, truth.velocity);
}

TEST(EstimatorOptions, ValidateNamesTheField) {
  EstimatorOptions o;
  std::string why;
  EXPECT_TRUE(o.validate(&why));
  o.velocity_noise = 0.0;
  EXPECT_FALSE(o.validate(&why));
  EXPECT_NE(why.find("velocity_noise"), std::string::npos);
}

}  // namespace
}  // namespace stoft::control
