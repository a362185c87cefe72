#include "stoft/perception/ball_filter.h"

#include <cmath>

#include <Eigen/Dense>

namespace stoft::perception {
namespace {

bool fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

}  // namespace

bool BallFilterOptions::validate(std::string* why) const {
  std::string sub;
  if (!ball.validate(&sub)) return fail(why, "ball." + sub);
  if (!(acceleration_sigma > 0.0) || !std::isfinite(acceleration_sigma)) {
    return fail(why, "acceleration_sigma: must be > 0");
  }
  if (!(initial_speed_sigma > 0.0) || !std::isfinite(initial_speed_sigma)) {
    return fail(why, "initial_speed_sigma: must be > 0");
  }
  if (!(gate_chi2 > 0.0) || !std::isfinite(gate_chi2)) return fail(why, "gate_chi2: must be > 0");
  if (max_rejected < 0) return fail(why, "max_rejected: must be >= 0");
  return true;
}

BallFilter::BallFilter(BallFilterOptions options) : options_(options) {
  options_.ball.skid_friction = 0.0;
}

BallFilter::State BallFilter::propagate(const State& x, double dt) const {
  planners::BallState s;
  s.p = Eigen::Vector3d(x(0), x(1), options_.ball.radius);
  s.v = Eigen::Vector3d(x(2), x(3), 0.0);
  const planners::BallState n = planners::predict(options_.ball, s, dt);
  State out;
  out << n.p.x(), n.p.y(), n.v.x(), n.v.y();
  return out;
}

Eigen::Matrix4d BallFilter::transition_jacobian(const State& x, double dt) const {
  // Constant velocity, F = [I dt I; 0 I], corrected for the deceleration along u = v / s
  // while the ball rolls through dt: p' = p + u (s dt - d dt^2 / 2), v' = u (s - d dt), and
  // du/dv = (I - u u^T) / s. Near rest (the ball stops within dt) the rolling model's own
  // Jacobian vanishes (a ball at rest stays at rest, whatever small velocity it is given),
  // so a filter linearized there would never learn a velocity from position fixes; the
  // constant-velocity Jacobian is used instead.
  Eigen::Matrix4d F = Eigen::Matrix4d::Identity();
  F.topRightCorner<2, 2>() = dt * Eigen::Matrix2d::Identity();
  const Eigen::Vector2d v = x.tail<2>();
  const double speed = v.norm();
  const double d = options_.ball.rolling_deceleration;
  if (d > 0.0 && speed > d * dt) {
    const Eigen::Vector2d u = v / speed;
    const Eigen::Matrix2d turn = (Eigen::Matrix2d::Identity() - u * u.transpose()) / speed;
    F.topRightCorner<2, 2>() -= 0.5 * d * dt * dt * turn;
    F.bottomRightCorner<2, 2>() -= d * dt * turn;
  }
  return F;
}

void BallFilter::predict_to(double t) {
  if (!initialized_ || !(t > time_)) return;
  const double dt = t - time_;
  const Eigen::Matrix4d F = transition_jacobian(x_, dt);
  // White acceleration noise per axis: [dt^3/3, dt^2/2; dt^2/2, dt] q.
  const double q = options_.acceleration_sigma * options_.acceleration_sigma;
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  for (int i = 0; i < 2; ++i) {
    Q(i, i) = q * dt * dt * dt / 3.0;
    Q(i, i + 2) = Q(i + 2, i) = q * dt * dt / 2.0;
    Q(i + 2, i + 2) = q * dt;
  }
  x_ = propagate(x_, dt);
  P_ = F * P_ * F.transpose() + Q;
  time_ = t;
}

bool BallFilter::update(double t, const Eigen::Vector3d& position, const Eigen::Matrix3d& covariance) {
  if (!position.allFinite() || !covariance.allFinite() || !std::isfinite(t)) return false;
  const Eigen::Matrix2d R = covariance.topLeftCorner<2, 2>() + 1e-10 * Eigen::Matrix2d::Identity();
  auto initialize = [&] {
    x_ << position.x(), position.y(), 0.0, 0.0;
    P_.setZero();
    P_.topLeftCorner<2, 2>() = R;
    P_(2, 2) = P_(3, 3) = options_.initial_speed_sigma * options_.initial_speed_sigma;
    time_ = t;
    initialized_ = true;
    rejected_ = 0;
  };
  if (!initialized_) {
    initialize();
    return true;
  }
  predict_to(t);
  const Eigen::Vector2d innovation = position.head<2>() - x_.head<2>();
  const Eigen::Matrix2d S = P_.topLeftCorner<2, 2>() + R;
  const Eigen::LDLT<Eigen::Matrix2d> ldlt(S);
  const double d2 = innovation.dot(ldlt.solve(innovation));
  if (!(d2 <= options_.gate_chi2)) {
    if (++rejected_ > options_.max_rejected) initialize();
    return false;
  }
  rejected_ = 0;
  // K = P H^T S^-1 with H = [I 0].
  const Eigen::Matrix<double, 4, 2> PHt = P_.leftCols<2>();
  const Eigen::Matrix<double, 4, 2> K = ldlt.solve(PHt.transpose()).transpose();
  x_ += K * innovation;
  Eigen::Matrix4d I_KH = Eigen::Matrix4d::Identity();
  I_KH.leftCols<2>() -= K;
  // Joseph form keeps P symmetric and positive.
  P_ = I_KH * P_ * I_KH.transpose();
  Eigen::Matrix4d KRKt = K * R * K.transpose();
  P_ += KRKt;
  return true;
}

std::vector<Eigen::Vector3d> BallFilter::predicted_path(double horizon, double dt) const {
  std::vector<Eigen::Vector3d> path;
  if (!initialized_ || !(dt > 0.0)) return path;
  for (double t = 0.0; t <= horizon + 1e-9; t += dt) {
    const State s = propagate(x_, t);
    path.emplace_back(s(0), s(1), options_.ball.radius);
  }
  return path;
}

}  // namespace stoft::perception
