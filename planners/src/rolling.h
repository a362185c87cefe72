#pragma once
// The rolling model (ball.h) in one place for both its users: the prediction in doubles and the
// calibration's residuals in Ceres jets. A ball rolling at `speed` on the ground slows at a
// constant `deceleration` until it rests, so after time t it has rolled
//   s(t) = speed t - deceleration t^2 / 2   for t < speed / deceleration,
//   s(t) = speed^2 / (2 deceleration)       afterwards (at rest).
// A deceleration <= 0 never stops the ball.

namespace stoft::planners::detail {

template <typename T>
T rolled_distance(const T& speed, const T& deceleration, double t) {
  if (!(deceleration > T(0.0))) return speed * t;
  if (T(t) * deceleration < speed) return speed * t - 0.5 * deceleration * t * t;
  return speed * speed / (2.0 * deceleration);
}

template <typename T>
T rolling_speed(const T& speed, const T& deceleration, double t) {
  if (!(deceleration > T(0.0))) return speed;
  const T left = speed - deceleration * t;
  return left > T(0.0) ? left : T(0.0);
}

}  // namespace stoft::planners::detail
