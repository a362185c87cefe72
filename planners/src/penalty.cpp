#include "stoft/planners/penalty.h"

#include <algorithm>
#include <cmath>

namespace stoft::planners {

double Penalty::value(double g, double* derivative) const {
  if (g <= 0.0) {
    *derivative = 0.0;
    return 0.0;
  }
  if (shape == PenaltyShape::cubic) {
    *derivative = 3.0 * g * g;
    return g * g * g;
  }
  if (g < mu) {
    // (mu - g/2) g^3 / mu^3: zero value, slope and curvature at 0; value mu/2, slope 1 and
    // curvature 0 at mu, where the linear branch takes over.
    const double mu2 = mu * mu, mu3 = mu2 * mu;
    *derivative = g * g * (3.0 * mu - 2.0 * g) / mu3;
    return (mu - 0.5 * g) * g * g * g / mu3;
  }
  *derivative = 1.0;
  return g - 0.5 * mu;
}

double time_from_tau(double tau, double* dT_dtau) {
  if (tau > 0.0) {
    if (dT_dtau) *dT_dtau = tau + 1.0;
    return (0.5 * tau + 1.0) * tau + 1.0;
  }
  const double den = (0.5 * tau - 1.0) * tau + 1.0;
  if (dT_dtau) *dT_dtau = (1.0 - tau) / (den * den);
  return 1.0 / den;
}

double tau_from_time(double T) {
  // Inverse of each branch: T > 1 from the quadratic, T <= 1 from the reciprocal one.
  if (T > 1.0) return std::sqrt(2.0 * T - 1.0) - 1.0;
  return 1.0 - std::sqrt(2.0 / T - 1.0);
}

double capsule_distance(const Capsule& capsule, const Eigen::Vector3d& p, Eigen::Vector3d* gradient) {
  const Eigen::Vector3d ab = capsule.b - capsule.a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0.0 ? std::clamp((p - capsule.a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  const Eigen::Vector3d d = p - (capsule.a + s * ab);
  const double n = d.norm();
  // The distance is smooth away from the core segment; on it any unit vector is a subgradient.
  if (gradient) *gradient = n > 1e-12 ? Eigen::Vector3d(d / n) : Eigen::Vector3d::UnitX();
  return n - capsule.radius;
}

}  // namespace stoft::planners
