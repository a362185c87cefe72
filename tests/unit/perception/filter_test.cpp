#include "stoft/perception/ball_filter.h"

#include <cmath>
#include <random>

#include <Eigen/LU>
#include <gtest/gtest.h>

namespace stoft::perception {
namespace {

// A rolling ball from planners::predict (the truth), measured at 30 Hz with Gaussian noise of
// a known covariance.
struct FilterRun {
  double mean_nees = 0.0;  // normalized estimation error squared of the position (2 dof)
  double final_position_error = 0.0;
  double final_speed_error = 0.0;
  double final_speed_sigma = 0.0;  // the filter's own: sqrt(trace P_vv)
  double measurement_rms = 0.0;
  double estimate_rms = 0.0;
};

FilterRun run_filter(std::uint64_t seed, double sigma) {
  BallFilterOptions options;
  BallFilter filter(options);
  planners::BallParams ball = options.ball;
  ball.skid_friction = 0.0;
  const planners::BallState start{Eigen::Vector3d(0.5, -0.2, ball.radius), Eigen::Vector3d(2.5, 0.8, 0.0)};
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, sigma);
  const Eigen::Matrix3d R = sigma * sigma * Eigen::Matrix3d::Identity();
  FilterRun r;
  int counted = 0;
  double meas2 = 0.0, est2 = 0.0;
  for (int k = 0; k <= 60; ++k) {
    const double t = k / 30.0;
    const planners::BallState truth = planners::predict(ball, start, t);
    const Eigen::Vector3d z = truth.p + Eigen::Vector3d(n(rng), n(rng), 0.0);
    filter.update(t, z, R);
    if (k >= 10) {
      const Eigen::Vector2d e = filter.state().head<2>() - truth.p.head<2>();
      r.mean_nees += e.dot(filter.covariance().topLeftCorner<2, 2>().inverse() * e);
      meas2 += (z - truth.p).head<2>().squaredNorm();
      est2 += e.squaredNorm();
      ++counted;
    }
    r.final_position_error = (filter.state().head<2>() - truth.p.head<2>()).norm();
    r.final_speed_error = (filter.state().tail<2>() - truth.v.head<2>()).norm();
    r.final_speed_sigma = std::sqrt(filter.covariance().bottomRightCorner<2, 2>().trace());
  }
  r.mean_nees /= counted;
  r.measurement_rms = std::sqrt(meas2 / counted);
  r.estimate_rms = std::sqrt(est2 / counted);
  return r;
}

TEST(BallFilter, TracksARollingBallBetterThanItsMeasurements) {
  double nees = 0.0, speed2 = 0.0, speed_sigma2 = 0.0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const FilterRun r = run_filter(seed, 0.02);
    EXPECT_LT(r.estimate_rms, r.measurement_rms) << "seed " << seed;
    // The filter starts at rest and must learn the 2.6 m/s within its own uncertainty.
    EXPECT_LT(r.final_speed_error, 3.0 * r.final_speed_sigma) << "seed " << seed;
    nees += r.mean_nees / 20.0;
    speed2 += r.final_speed_error * r.final_speed_error / 20.0;
    speed_sigma2 += r.final_speed_sigma * r.final_speed_sigma / 20.0;
  }
  // The speed error over the seeds is no larger than the filter claims, and well below the
  // ball's speed (a filter that never learns the velocity errs by 2.6 m/s).
  EXPECT_LT(std::sqrt(speed2), std::sqrt(speed_sigma2));
  EXPECT_LT(std::sqrt(speed2), 0.5);
  // Consistent covariance: the position NEES averages near its 2 degrees of freedom (the
  // process noise covers model error the truth does not have, so it may sit below).
  EXPECT_GT(nees, 0.3);
  EXPECT_LT(nees, 3.0);
}

TEST(BallFilter, PredictionFollowsTheRollingModel) {
  BallFilterOptions options;
  BallFilter filter(options);
  const Eigen::Matrix3d R = 1e-8 * Eigen::Matrix3d::Identity();
  planners::BallParams ball = options.ball;
  ball.skid_friction = 0.0;
  const planners::BallState start{Eigen::Vector3d(0.0, 0.0, ball.radius), Eigen::Vector3d(1.0, 0.0, 0.0)};
  // Near-exact fixes make the velocity exact; the prediction is then the model's.
  for (int k = 0; k <= 30; ++k) filter.update(k / 30.0, planners::predict(ball, start, k / 30.0).p, R);
  const auto path = filter.predicted_path(2.0, 0.5);
  ASSERT_EQ(path.size(), 5U);
  const planners::BallState later = planners::predict(ball, start, 1.0 + 2.0);
  EXPECT_NEAR(path.back().x(), later.p.x(), 2e-3);
  // The ball stops at v^2 / (2 a) from the start: 1 / 0.5 = 2 m.
  EXPECT_NEAR(filter.predicted_path(10.0, 1.0).back().x(), 2.0, 2e-3);
}

// The rolling model's Jacobian against central differences of the propagation itself, for
// a ball that rolls through the step (where the model is smooth).
TEST(BallFilter, TransitionJacobianMatchesFiniteDifferencesWhileRolling) {
  BallFilterOptions options;
  BallFilter filter(options);
  planners::BallParams ball = options.ball;
  ball.skid_friction = 0.0;
  const double dt = 0.1;
  for (const Eigen::Vector2d& v : {Eigen::Vector2d(2.0, 0.5), Eigen::Vector2d(-0.3, 0.2)}) {
    BallFilter::State x;
    x << 0.4, -0.1, v.x(), v.y();
    const Eigen::Matrix4d F = filter.transition_jacobian(x, dt);
    auto step = [&](const BallFilter::State& s) {
      const planners::BallState n = planners::predict(
          ball, planners::BallState{Eigen::Vector3d(s(0), s(1), ball.radius), Eigen::Vector3d(s(2), s(3), 0.0)}, dt);
      BallFilter::State out;
      out << n.p.x(), n.p.y(), n.v.x(), n.v.y();
      return out;
    };
    for (int j = 0; j < 4; ++j) {
      BallFilter::State a = x, b = x;
      a(j) += 1e-6;
      b(j) -= 1e-6;
      const BallFilter::State column = (step(a) - step(b)) / 2e-6;
      for (int i = 0; i < 4; ++i) EXPECT_NEAR(F(i, j), column(i), 1e-6) << "F(" << i << ", " << j << ")";
    }
  }
}

// A ball first seen at rest: the position must stay coupled to the velocity (dp'/dv = dt),
// or position fixes could never teach the filter that the ball started rolling.
TEST(BallFilter, AtRestPositionFixesStillInformTheVelocity) {
  BallFilterOptions options;
  BallFilter filter(options);
  const Eigen::Matrix4d F = filter.transition_jacobian(BallFilter::State::Zero(), 1.0 / 30.0);
  EXPECT_NEAR(F(0, 2), 1.0 / 30.0, 1e-12);
  EXPECT_NEAR(F(1, 3), 1.0 / 30.0, 1e-12);
  const Eigen::Matrix3d R = 1e-4 * Eigen::Matrix3d::Identity();
  filter.update(0.0, Eigen::Vector3d(1.0, 0.0, 0.11), R);
  filter.predict_to(1.0 / 30.0);
  // P_pv = dt sigma_v^2 + q dt^2 / 2 after one step from the initial covariance.
  const double sv2 = options.initial_speed_sigma * options.initial_speed_sigma;
  const double q = options.acceleration_sigma * options.acceleration_sigma;
  EXPECT_NEAR(filter.covariance()(0, 2), sv2 / 30.0 + q / (2.0 * 900.0), 1e-9);
  // Fixes of a ball that starts rolling at 1 m/s along x: the velocity estimate follows.
  for (int k = 1; k <= 30; ++k) filter.update(k / 30.0, Eigen::Vector3d(1.0 + k / 30.0, 0.0, 0.11), R);
  EXPECT_NEAR(filter.state()(2), 1.0, 0.15);
}

TEST(BallFilter, OutliersAreGatedAndNonFiniteFixesIgnored) {
  BallFilter filter;
  const Eigen::Matrix3d R = 1e-4 * Eigen::Matrix3d::Identity();
  for (int k = 0; k < 10; ++k) filter.update(k / 30.0, Eigen::Vector3d(1.0, 0.0, 0.11), R);
  EXPECT_FALSE(filter.update(10 / 30.0, Eigen::Vector3d(3.0, 0.0, 0.11), R));
  EXPECT_NEAR(filter.state()(0), 1.0, 0.01);
  EXPECT_FALSE(filter.update(11 / 30.0, Eigen::Vector3d(std::nan(""), 0.0, 0.11), R));
  EXPECT_TRUE(filter.state().allFinite());
  // A ball that really moved: after max_rejected fixes the filter starts again there.
  for (int k = 12; k < 17; ++k) filter.update(k / 30.0, Eigen::Vector3d(3.0, 0.0, 0.11), R);
  EXPECT_NEAR(filter.state()(0), 3.0, 0.05);
  BallFilterOptions bad;
  bad.acceleration_sigma = -1.0;
  std::string why;
  EXPECT_FALSE(bad.validate(&why));
  EXPECT_NE(why.find("acceleration_sigma"), std::string::npos);
}

}  // namespace
}  // namespace stoft::perception
