#pragma once
// State estimation from what the robot senses (paper Fig. 2, "state estimator").
//
// Orientation and angular rate come straight from the IMU (its own attitude filter), as on the
// paper's hardware. Position and velocity come from a linear Kalman filter in the style of the
// MIT Cheetah's: state [p, v, p_foot_0, p_foot_1] (world), the accelerometer (rotated to the
// world, gravity added back) drives the prediction, and leg kinematics correct it:
//   p_foot_i - p = R r_i(q)                      (every foot)
//   v = -(R (J_i qd)_lin + omega x R r_i)        (feet in contact do not slip)
//   p_foot_i,z = ground height of the contact point  (feet in contact stand on flat ground)
// Feet out of contact get a huge process noise (they move freely) and their velocity and height
// rows are ignored, so the filter stays linear with fixed sizes and allocates nothing.
//
// Mode `truth` simply forwards a state the simulator provides.

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "stoft/control/types.h"

namespace stoft::control {

enum class EstimatorKind { truth, kf };
std::string_view to_string(EstimatorKind kind);
std::optional<EstimatorKind> estimator_from_string(std::string_view name);

struct EstimatorOptions {
  EstimatorKind kind = EstimatorKind::truth;
  // Process noise densities (continuous time): white acceleration on the base position's
  // integrator and on its velocity (m/s^2 / sqrt(Hz)), and the random walk of a foot in contact
  // (m / sqrt(s)). A foot in the air gets swing_foot_noise.
  double position_noise = 0.02;
  double acceleration_noise = 0.5;
  double stance_foot_noise = 0.002;
  double swing_foot_noise = 100.0;
  // Measurement noise standard deviations: foot position from kinematics (m), base velocity from
  // a standing foot (m/s), a standing foot's height (m).
  double kinematics_noise = 0.003;
  double velocity_noise = 0.05;
  double height_noise = 0.002;
  // Height of a foot's contact point above the ground when it stands (m).
  double ground_height = 0.0;
  bool validate(std::string* why) const;
};

class StateEstimator {
 public:
  using State = Eigen::Matrix<double, 12, 1>;
  using Covariance = Eigen::Matrix<double, 12, 12>;

  explicit StateEstimator(const EstimatorOptions& options = {}) : options_(options) {}
  const EstimatorOptions& options() const { return options_; }

  // Starts from a known base state (orientation from the IMU at start; position and velocity
  // from the robot's initial pose) and the feet's kinematics.
  void reset(const BaseState& initial, const std::array<FootKinematics, kLegCount>& feet);

  // One tick: `feet` are the kinematics at the measured joint angles (base frame), `contact`
  // the gait's contact flags. In truth mode `truth` must be given and is copied.
  void update(const Measurements& m, const std::array<FootKinematics, kLegCount>& feet,
              const std::array<bool, kLegCount>& contact, double dt, const BaseState* truth);

  const BaseState& state() const { return state_; }
  const State& filter_state() const { return x_; }
  const Covariance& covariance() const { return P_; }

 private:
  EstimatorOptions options_;
  BaseState state_;
  State x_ = State::Zero();
  Covariance P_ = Covariance::Identity();
};

}  // namespace stoft::control
