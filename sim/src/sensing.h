#pragma once
// The controller's measurements from the simulated biped, shared by the episodes of sim/
// (locomotion.cpp, robot_kick.cpp). Internal header.

#include <cstdint>

#include "stoft/control/controller.h"
#include "stoft/sim/biped.h"
#include "stoft/sim/locomotion.h"
#include "stoft/sim/random.h"

namespace stoft::sim {

// IMU and encoders read from the simulator; under the Kalman filter (`kf`) each reading gets its
// sensor's Gaussian noise from the stream derive_seed(seed, {4}), under the truth estimator none.
// `rng` is that stream, for the episode's later draws in the same order as before.
struct Sensors {
  Sensors(const BipedSim& sim, const SensorNoise& noise, bool kf, std::uint64_t seed)
      : sim(sim), noise(noise), kf(kf), rng(derive_seed(seed, {4})) {}

  double noisy(double sigma) { return kf && sigma > 0.0 ? sigma * standard_normal(rng) : 0.0; }

  void sense() {
    const ImuReading imu = sim.imu();
    meas.time = sim.time();
    meas.imu_orientation = imu.orientation;
    meas.imu_angular_rate = imu.angular_velocity;
    meas.imu_acceleration = imu.acceleration;
    meas.q = sim.joint_positions();
    meas.qd = sim.joint_velocities();
    for (int i = 0; i < 3; ++i) {
      meas.imu_angular_rate(i) += noisy(noise.gyro);
      meas.imu_acceleration(i) += noisy(noise.accelerometer);
    }
    for (int j = 0; j < control::kJoints; ++j) {
      meas.q(j) += noisy(noise.encoder);
      meas.qd(j) += noisy(noise.encoder_rate);
    }
  }

  // The first reading, taken before any step: at rest the accelerometer reads gravity.
  void sense_at_rest() {
    sense();
    meas.imu_acceleration =
        meas.imu_orientation.toRotationMatrix().transpose() * Eigen::Vector3d(0, 0, 9.81);
  }

  const BipedSim& sim;
  const SensorNoise& noise;
  const bool kf;
  Rng rng;
  control::Measurements meas;
};

}  // namespace stoft::sim
