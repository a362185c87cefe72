#pragma once
// Offline calibration of the ball model (ball.h) from kick logs (kick_log.h): the restitution
// alpha of eq. (contact_vel) and the rolling deceleration, by nonlinear least squares in Ceres
// with automatic differentiation (the paper: "alpha determined through offline calibration").
//
// Residuals (one ceres::Problem):
//   impact, 3 per kick:   v_out - ((1 + alpha) v_foot - alpha v_in)        (m/s)
//   rolling, 2 per sample: p(t) - [p0 + u s(t)]                              (m)
// with s(t) the rolling model of ball.h (constant deceleration until rest) and u the launch
// direction. Each kick's launch (p0 and the horizontal launch velocity) is a nuisance parameter
// started at its measurement (the first tracked position extrapolated to t = 0, the measured
// v_out): a 1 % error in the launch speed is a 2 % error in the stop distance, which a fixed
// launch would charge to the deceleration and hide from its uncertainty. fit_launch = false
// holds the launch at its measurement instead.
//
// Uncertainty: ceres::Covariance of the two parameters, scaled by the residual variance of each
// residual kind (sum of squares over degrees of freedom), since the measurement noise is not
// known in advance and Ceres assumes unit-variance residuals. No parameter is shared between
// the kinds, so the covariance is block diagonal and this scaling is exact.

#include <string>
#include <vector>

#include "stoft/planners/kick_log.h"

namespace stoft::planners {

struct CalibrationOptions {
  double initial_restitution = 0.5;           // alpha's starting value (the fit is linear in it)
  double initial_rolling_deceleration = 0.3;  // m/s^2, the middle of grass values
  bool fit_launch = true;                     // see above
  int max_iterations = 200;                   // Levenberg-Marquardt iterations
  // Kicks left out of the rolling fit (they still count for alpha): slower than this (no
  // direction to roll in), or rising faster than max_launch_vz (a lofted ball flies first).
  double min_launch_speed = 0.05;  // m/s
  double max_launch_vz = 0.3;      // m/s
  // Fewer samples cannot pin a kick's 4 launch parameters and the shared deceleration.
  int min_track_samples = 3;
  // False naming the field.
  bool validate(std::string* why) const;
};

struct Calibration {
  bool ok = false;
  std::string message;                // why it failed; when ok, Ceres' brief report
  double restitution = 0.0;           // alpha
  double restitution_std = 0.0;       // one standard deviation
  double rolling_deceleration = 0.0;  // m/s^2
  double rolling_std = 0.0;
  double impact_rms = 0.0;    // m/s, the impact residuals at the fit
  double rolling_rms = 0.0;   // m, the rolling residuals at the fit
  double residual_rms = 0.0;  // over every residual (m/s and m alike)
  double final_cost = 0.0;    // Ceres' cost 1/2 sum r^2 at the fit
  int iterations = 0;
  int kicks = 0;          // kicks in the impact fit
  int rolling_kicks = 0;  // kicks in the rolling fit
  int samples = 0;        // track samples in the rolling fit
};

// Never throws and never prints. Fails (ok = false, message naming what) on invalid options,
// no kicks, no kick fit for rolling, too few residuals for an uncertainty, a Ceres failure, or
// a singular covariance.
Calibration calibrate_ball(const std::vector<KickLog>& logs,
                           const CalibrationOptions& options = {});

}  // namespace stoft::planners
