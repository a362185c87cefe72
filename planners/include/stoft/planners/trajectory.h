#pragma once
// A piecewise-quintic 3-D trajectory: what MINCO produces and what controllers sample.

#include <vector>

#include <Eigen/Core>

namespace stoft::planners {

// Position, velocity, acceleration and jerk at one instant.
struct TrajectoryPoint {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d j = Eigen::Vector3d::Zero();
};

class Trajectory {
 public:
  // Coefficient block of one piece: column k multiplies t^k (t local to the piece, 0..T).
  using Coefficients = Eigen::Matrix<double, 3, 6>;

  Trajectory() = default;
  Trajectory(std::vector<double> durations, std::vector<Coefficients> pieces);

  int piece_count() const { return static_cast<int>(durations_.size()); }
  const std::vector<double>& durations() const { return durations_; }
  const std::vector<Coefficients>& pieces() const { return pieces_; }
  double total_duration() const;
  // Start time of piece i (sum of the durations before it).
  double piece_start(int i) const;

  // State at time t, clamped to [0, total_duration()].
  TrajectoryPoint at(double t) const;
  // State at local time t of piece i (not clamped).
  TrajectoryPoint at_piece(int i, double t) const;

 private:
  std::vector<double> durations_;
  std::vector<Coefficients> pieces_;
};

}  // namespace stoft::planners
