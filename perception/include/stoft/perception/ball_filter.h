#pragma once
// A filter over frames on the ball's ground position and velocity (state x = [p_x, p_y,
// v_x, v_y], world frame), with its covariance. The mean is propagated by the project's
// rolling model (planners::predict with the skid left out: a ball seen rolling already
// rolls), the covariance by that model's Jacobian (analytic; constant velocity near rest)
// plus white acceleration noise; measurements are the localized ball positions with their covariances,
// gated by their Mahalanobis distance (a gated-out run of frames re-initializes the filter).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "stoft/planners/ball.h"

namespace stoft::perception {

struct BallFilterOptions {
  planners::BallParams ball;         // radius and rolling deceleration of the prediction
  double acceleration_sigma = 2.0;   // process noise, m/s^2 per axis (kicks, bounces, model)
  double initial_speed_sigma = 2.0;  // m/s, velocity uncertainty at the first fix
  double gate_chi2 = 16.0;           // 2-dof chi-square gate (about 4 sigma)
  int max_rejected = 3;              // rejected fixes in a row before re-initializing
  bool validate(std::string* why) const;
};

class BallFilter {
 public:
  using State = Eigen::Matrix<double, 4, 1>;
  using Covariance = Eigen::Matrix<double, 4, 4>;
  explicit BallFilter(BallFilterOptions options = {});

  bool initialized() const { return initialized_; }
  double time() const { return time_; }
  const State& state() const { return x_; }
  const Covariance& covariance() const { return P_; }
  Eigen::Vector3d position() const { return Eigen::Vector3d(x_(0), x_(1), options_.ball.radius); }
  Eigen::Vector3d velocity() const { return Eigen::Vector3d(x_(2), x_(3), 0.0); }

  // Propagates to time t (s; t earlier than the filter's time is ignored).
  void predict_to(double t);
  // A position fix at time t with its 3x3 covariance (only the horizontal block is used).
  // Returns false when the fix was gated out (or is not finite: then nothing changes).
  bool update(double t, const Eigen::Vector3d& position, const Eigen::Matrix3d& covariance);
  // The predicted ball path from the current estimate: positions every dt for `horizon` s.
  std::vector<Eigen::Vector3d> predicted_path(double horizon, double dt) const;
  void reset() { initialized_ = false; rejected_ = 0; }
  // d(propagated state)/d(state) over dt at x, as predict_to uses it: the rolling model's
  // Jacobian while the ball rolls through dt, constant velocity's when it would stop within
  // dt (at rest the model's own Jacobian has no velocity column).
  Eigen::Matrix4d transition_jacobian(const State& x, double dt) const;

 private:
  State propagate(const State& x, double dt) const;
  BallFilterOptions options_;
  bool initialized_ = false;
  int rejected_ = 0;
  double time_ = 0.0;
  State x_ = State::Zero();
  Covariance P_ = Covariance::Identity();
};

}  // namespace stoft::perception
