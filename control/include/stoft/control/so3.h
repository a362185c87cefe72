#pragma once
// Rotations as matrices with the exponential and logarithm maps of SO(3), for the paper's foot
// orientation interpolation R_des = R_init exp(s log(R_init^T R_end)) (section II-D) and the
// orientation error Log(R_des R^T) of the swing PD (section II-F).

#include <Eigen/Core>

namespace stoft::control {

Eigen::Matrix3d hat(const Eigen::Vector3d& w);
// exp([w]x) by Rodrigues' formula (a Taylor series near zero).
Eigen::Matrix3d so3_exp(const Eigen::Vector3d& w);
// The rotation vector w with exp([w]x) = R, |w| <= pi; exact near zero and near pi.
Eigen::Vector3d so3_log(const Eigen::Matrix3d& R);
// R0 exp(s log(R0^T R1)): the geodesic from R0 (s = 0) to R1 (s = 1).
Eigen::Matrix3d so3_interpolate(const Eigen::Matrix3d& R0, const Eigen::Matrix3d& R1, double s);
// Rotation about z by yaw.
Eigen::Matrix3d rot_z(double yaw);
// The Z-Y-X (yaw, pitch, roll) Euler angles of R as [roll, pitch, yaw], the paper's Theta.
Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& R);

}  // namespace stoft::control
