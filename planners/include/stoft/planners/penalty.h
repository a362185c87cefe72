#pragma once
// Penalty shapes, the time map and the signed distance to a capsule: the small smooth pieces the
// STOFT cost is made of, each with its derivative.

#include <Eigen/Core>

#include "stoft/planners/stoft.h"

namespace stoft::planners {

struct Penalty {
  PenaltyShape shape = PenaltyShape::smoothed_l1;
  double mu = 1e-2;  // width of the smoothing, in units of the normalized violation
  // phi(g) and phi'(g); zero for g <= 0.
  double value(double g, double* derivative) const;
};

// T = tau^2/2 + tau + 1 for tau > 0 and 1/(tau^2/2 - tau + 1) otherwise (GCOPTER): C2, strictly
// increasing, T > 0 for every real tau, T(0) = 1 s.
double time_from_tau(double tau, double* dT_dtau);
double tau_from_time(double T);

// Signed distance from p to the capsule surface (negative inside), with its gradient.
double capsule_distance(const Capsule& capsule, const Eigen::Vector3d& p, Eigen::Vector3d* gradient);

}  // namespace stoft::planners
