#include "stoft/planners/trajectory.h"

#include <algorithm>
#include <cassert>
#include <numeric>
#include <utility>

namespace stoft::planners {

Trajectory::Trajectory(std::vector<double> durations, std::vector<Coefficients> pieces)
    : durations_(std::move(durations)), pieces_(std::move(pieces)) {
  assert(durations_.size() == pieces_.size());
}

double Trajectory::total_duration() const {
  return std::accumulate(durations_.begin(), durations_.end(), 0.0);
}

double Trajectory::piece_start(int i) const {
  return std::accumulate(durations_.begin(), durations_.begin() + i, 0.0);
}

TrajectoryPoint Trajectory::at_piece(int i, double t) const {
  const Coefficients& c = pieces_[static_cast<size_t>(i)];
  // Horner on the polynomial and its first three derivatives.
  TrajectoryPoint s;
  s.p = c.col(5);
  s.v = 5.0 * c.col(5);
  s.a = 20.0 * c.col(5);
  s.j = 60.0 * c.col(5);
  for (int k = 4; k >= 0; --k) {
    s.p = s.p * t + c.col(k);
    if (k >= 1) s.v = s.v * t + static_cast<double>(k) * c.col(k);
    if (k >= 2) s.a = s.a * t + static_cast<double>(k * (k - 1)) * c.col(k);
    if (k >= 3) s.j = s.j * t + static_cast<double>(k * (k - 1) * (k - 2)) * c.col(k);
  }
  return s;
}

TrajectoryPoint Trajectory::at(double t) const {
  if (pieces_.empty()) return {};
  t = std::max(t, 0.0);
  const int last = piece_count() - 1;
  for (int i = 0; i < last; ++i) {
    if (t <= durations_[static_cast<size_t>(i)]) return at_piece(i, t);
    t -= durations_[static_cast<size_t>(i)];
  }
  return at_piece(last, std::min(t, durations_.back()));
}

}  // namespace stoft::planners
