#include "stoft/control/so3.h"

#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace stoft::control {
namespace {

Eigen::Vector3d random_axis(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}

TEST(So3, ExpAgreesWithEigenAngleAxis) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(0.0, 3.1);
  for (int k = 0; k < 100; ++k) {
    const Eigen::Vector3d axis = random_axis(rng);
    const double a = angle(rng);
    const Eigen::Matrix3d expected = Eigen::AngleAxisd(a, axis).toRotationMatrix();
    EXPECT_LT((so3_exp(a * axis) - expected).norm(), 1e-12);
  }
  EXPECT_LT((so3_exp(Eigen::Vector3d(1e-9, 0, 0)) - Eigen::Matrix3d::Identity()).norm(), 1e-8);
}

TEST(So3, LogInvertsExpIncludingNearZeroAndPi) {
  std::mt19937_64 rng(8);
  for (double a : {1e-10, 1e-6, 1e-3, 0.5, 2.0, 3.0, 3.14, 3.1415926}) {
    for (int k = 0; k < 20; ++k) {
      const Eigen::Vector3d w = a * random_axis(rng);
      const Eigen::Vector3d back = so3_log(so3_exp(w));
      EXPECT_LT((so3_exp(back) - so3_exp(w)).norm(), 1e-9) << a;
      if (a < 3.1) {
        EXPECT_LT((back - w).norm(), 1e-9) << a;
      }
    }
  }
}

TEST(So3, InterpolationIsTheGeodesicAtConstantRate) {
  std::mt19937_64 rng(9);
  const Eigen::Matrix3d R0 = so3_exp(1.2 * random_axis(rng));
  const Eigen::Matrix3d R1 = so3_exp(0.9 * random_axis(rng));
  EXPECT_LT((so3_interpolate(R0, R1, 0.0) - R0).norm(), 1e-12);
  EXPECT_LT((so3_interpolate(R0, R1, 1.0) - R1).norm(), 1e-12);
  // Equal steps in s give equal angles, and the halves add up to the whole.
  const double total = so3_log(R0.transpose() * R1).norm();
  const Eigen::Matrix3d Rh = so3_interpolate(R0, R1, 0.5);
  EXPECT_NEAR(so3_log(R0.transpose() * Rh).norm(), 0.5 * total, 1e-12);
  EXPECT_NEAR(so3_log(Rh.transpose() * R1).norm(), 0.5 * total, 1e-12);
}

TEST(So3, RpyMatchesZyxComposition) {
  const double roll = 0.1, pitch = -0.2, yaw = 2.5;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const Eigen::Vector3d rpy = rpy_from_rotation(R);
  EXPECT_NEAR(rpy.x(), roll, 1e-12);
  EXPECT_NEAR(rpy.y(), pitch, 1e-12);
  EXPECT_NEAR(rpy.z(), yaw, 1e-12);
}

}  // namespace
}  // namespace stoft::control
