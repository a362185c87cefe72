#include "stoft/control/so3.h"

#include <algorithm>
#include <cmath>

namespace stoft::control {

Eigen::Matrix3d hat(const Eigen::Vector3d& w) {
  Eigen::Matrix3d m;
  m << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return m;
}

Eigen::Matrix3d so3_exp(const Eigen::Vector3d& w) {
  const double theta2 = w.squaredNorm();
  const Eigen::Matrix3d W = hat(w);
  double a, b;  // sin(t)/t and (1 - cos(t))/t^2
  if (theta2 < 1e-8) {
    a = 1.0 - theta2 / 6.0;
    b = 0.5 - theta2 / 24.0;
  } else {
    const double theta = std::sqrt(theta2);
    a = std::sin(theta) / theta;
    b = (1.0 - std::cos(theta)) / theta2;
  }
  return Eigen::Matrix3d::Identity() + a * W + b * W * W;
}

Eigen::Vector3d so3_log(const Eigen::Matrix3d& R) {
  const double c = std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0);
  const Eigen::Vector3d v(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  if (c > 0.99999) {
    // theta small: R - R^T = 2 sin(theta) [n]x and theta / sin(theta) ~ 1 + theta^2 / 6.
    const double s2 = 0.25 * v.squaredNorm();  // sin^2(theta)
    return 0.5 * (1.0 + s2 / 6.0) * v;
  }
  // atan2 rather than acos: acos loses half the digits near theta = 0 and pi.
  const double theta = std::atan2(0.5 * v.norm(), c);
  if (c > -0.99) return 0.5 * theta / std::sin(theta) * v;
  // Near pi the antisymmetric part vanishes; the axis comes from the symmetric part
  // R + R^T = 2 cos(theta) I + 2 (1 - cos(theta)) n n^T, its largest diagonal for accuracy.
  const Eigen::Matrix3d B = 0.5 * (R + R.transpose()) - c * Eigen::Matrix3d::Identity();
  int k = 0;
  B.diagonal().maxCoeff(&k);
  Eigen::Vector3d n = B.col(k) / std::sqrt(std::max(B(k, k), 1e-300));
  n.normalize();
  // The sign of n follows the (small) antisymmetric part so that exp(log(R)) = R.
  if (n.dot(v) < 0.0) n = -n;
  return theta * n;
}

Eigen::Matrix3d so3_interpolate(const Eigen::Matrix3d& R0, const Eigen::Matrix3d& R1, double s) {
  return R0 * so3_exp(s * so3_log(R0.transpose() * R1));
}

Eigen::Matrix3d rot_z(double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  Eigen::Matrix3d R;
  R << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  return R;
}

Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& R) {
  // R = Rz(yaw) Ry(pitch) Rx(roll).
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return {roll, pitch, yaw};
}

}  // namespace stoft::control
