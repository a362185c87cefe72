#include "stoft/control/estimator.h"

#include <cmath>

#include <Eigen/Cholesky>

namespace stoft::control {

std::string_view to_string(EstimatorKind kind) { return kind == EstimatorKind::kf ? "kf" : "truth"; }

std::optional<EstimatorKind> estimator_from_string(std::string_view name) {
  if (name == "truth") return EstimatorKind::truth;
  if (name == "kf") return EstimatorKind::kf;
  return std::nullopt;
}

bool EstimatorOptions::validate(std::string* why) const {
  auto finite = [why](double value, const char* message) {
    if (std::isfinite(value)) return true;
    if (why) *why = message;
    return false;
  };
  auto positive = [why](double value, const char* message) {
    if (std::isfinite(value) && value > 0.0) return true;
    if (why) *why = message;
    return false;
  };
  return positive(position_noise, "estimator.position_noise: must be finite and > 0") &&
         positive(acceleration_noise, "estimator.acceleration_noise: must be finite and > 0") &&
         positive(stance_foot_noise, "estimator.stance_foot_noise: must be finite and > 0") &&
         positive(swing_foot_noise, "estimator.swing_foot_noise: must be finite and > 0") &&
         positive(kinematics_noise, "estimator.kinematics_noise: must be finite and > 0") &&
         positive(velocity_noise, "estimator.velocity_noise: must be finite and > 0") &&
         positive(height_noise, "estimator.height_noise: must be finite and > 0") &&
         finite(ground_height, "estimator.ground_height: must be finite");
}

void StateEstimator::reset(const BaseState& initial,
                           const std::array<FootKinematics, kLegCount>& feet) {
  state_ = initial;
  x_.segment<3>(0) = initial.position;
  x_.segment<3>(3) = initial.velocity;
  for (int i = 0; i < kLegCount; ++i) {
    x_.segment<3>(6 + 3 * i) = initial.position + initial.rotation * feet[i].position;
  }
  P_ = Covariance::Identity() * 1e-4;
}

void StateEstimator::update(const Measurements& m,
                            const std::array<FootKinematics, kLegCount>& feet,
                            const std::array<bool, kLegCount>& contact, double dt,
                            const BaseState* truth) {
  if (options_.kind == EstimatorKind::truth) {
    if (truth) state_ = *truth;
    return;
  }
  const Eigen::Matrix3d R = m.imu_orientation.normalized().toRotationMatrix();
  const Eigen::Vector3d omega = R * m.imu_angular_rate;
  const Eigen::Vector3d accel = R * m.imu_acceleration + Eigen::Vector3d(0.0, 0.0, -9.81);

  // Prediction: constant acceleration over the tick, feet fixed.
  const Eigen::Matrix3d I3 = Eigen::Matrix3d::Identity();
  Covariance A = Covariance::Identity();
  A.block<3, 3>(0, 3) = dt * I3;
  x_.segment<3>(0) += dt * x_.segment<3>(3) + 0.5 * dt * dt * accel;
  x_.segment<3>(3) += dt * accel;
  Covariance Q = Covariance::Zero();
  Q.block<3, 3>(0, 0) = I3 * options_.position_noise * options_.position_noise * dt;
  Q.block<3, 3>(3, 3) = I3 * options_.acceleration_noise * options_.acceleration_noise * dt;
  for (int i = 0; i < kLegCount; ++i) {
    const double s = contact[i] ? options_.stance_foot_noise : options_.swing_foot_noise;
    Q.block<3, 3>(6 + 3 * i, 6 + 3 * i) = I3 * s * s * dt;
  }
  P_ = A * P_ * A.transpose() + Q;

  // Correction with the leg kinematics.
  constexpr int kM = 7 * kLegCount;
  Eigen::Matrix<double, kM, 12> H = Eigen::Matrix<double, kM, 12>::Zero();
  Eigen::Matrix<double, kM, 1> y, noise;
  for (int i = 0; i < kLegCount; ++i) {
    const Eigen::Vector3d r = R * feet[i].position;
    const Eigen::Vector3d foot_velocity = R * (feet[i].jacobian.topRows<3>() *
                                               m.qd.segment<kLegJoints>(kLegJoints * i)) +
                                          omega.cross(r);
    const int row = 3 * i;
    H.block<3, 3>(row, 0) = -I3;
    H.block<3, 3>(row, 6 + 3 * i) = I3;
    y.segment<3>(row) = r;
    noise.segment<3>(row).setConstant(options_.kinematics_noise);
    const int vrow = 3 * kLegCount + 3 * i;
    H.block<3, 3>(vrow, 3) = I3;
    y.segment<3>(vrow) = -foot_velocity;
    // Rows of a foot in the air carry no information: a huge noise switches them off while the
    // sizes stay fixed.
    noise.segment<3>(vrow).setConstant(contact[i] ? options_.velocity_noise : 1e3);
    const int zrow = 6 * kLegCount + i;
    H(zrow, 6 + 3 * i + 2) = 1.0;
    y(zrow) = options_.ground_height;
    noise(zrow) = contact[i] ? options_.height_noise : 1e3;
  }
  const Eigen::Matrix<double, kM, 1> innovation = y - H * x_;
  Eigen::Matrix<double, kM, kM> S = H * P_ * H.transpose();
  S.diagonal() += noise.cwiseProduct(noise);
  const Eigen::Matrix<double, 12, kM> PHt = P_ * H.transpose();
  const Eigen::LDLT<Eigen::Matrix<double, kM, kM>> ldlt(S);
  const Eigen::Matrix<double, kM, 12> SinvHP = ldlt.solve(PHt.transpose());
  x_ += SinvHP.transpose() * innovation;
  // Joseph-free update kept symmetric; P stays positive definite for these noise levels.
  P_ -= PHt * SinvHP;
  P_ = 0.5 * (P_ + P_.transpose()).eval();

  state_.rotation = R;
  state_.angular_velocity = omega;
  state_.position = x_.segment<3>(0);
  state_.velocity = x_.segment<3>(3);
}

}  // namespace stoft::control
