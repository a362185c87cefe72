#include "stoft/planners/calibration.h"

#include <ceres/ceres.h>
#include <ceres/covariance.h>

#include <cmath>
#include <sstream>
#include <utility>

#include "field_checks.h"
#include "rolling.h"
#include "stoft/model/fail.h"

namespace stoft::planners {
namespace {

// The lowest deceleration the fit may reach: the model divides by it (stop time speed / d).
constexpr double kMinDeceleration = 1e-6;

Calibration failed(std::string message) {
  Calibration c;
  c.message = std::move(message);
  return c;
}

// v_out - ((1 + alpha) v_foot - alpha v_in), the restitution law of ball_velocity_after.
struct ImpactResidual {
  Eigen::Vector3d foot, in, out;
  template <typename T>
  bool operator()(const T* alpha, T* residual) const {
    for (int i = 0; i < 3; ++i) {
      residual[i] = T(out[i]) - ((T(1.0) + alpha[0]) * foot[i] - alpha[0] * in[i]);
    }
    return true;
  }
};

// A tracked position against the rolling model from the kick's launch (p0, w).
struct RollingResidual {
  double t;
  Eigen::Vector2d measured;
  template <typename T>
  bool operator()(const T* deceleration, const T* p0, const T* w, T* residual) const {
    using std::sqrt;
    const T speed = sqrt(w[0] * w[0] + w[1] * w[1]);
    // A launch with no speed has no direction; Ceres then shortens the step.
    if (!(speed > T(0.0))) return false;
    const T s = detail::rolled_distance(speed, deceleration[0], t);
    for (int i = 0; i < 2; ++i) residual[i] = T(measured[i]) - (p0[i] + w[i] / speed * s);
    return true;
  }
};

struct Launch {
  double p0[2];
  double w[2];
};

// Sum of squares of the given residual blocks at the current parameters.
double sum_of_squares(ceres::Problem& problem, const std::vector<ceres::ResidualBlockId>& blocks) {
  ceres::Problem::EvaluateOptions options;
  options.residual_blocks = blocks;
  options.num_threads = 1;
  std::vector<double> residuals;
  problem.Evaluate(options, nullptr, &residuals, nullptr, nullptr);
  double sum = 0.0;
  for (double r : residuals) sum += r * r;
  return sum;
}

// The fit's solver: silent, one thread, tight tolerances. Each kick's launch couples only to
// the shared deceleration: a sparse normal matrix where a sparse library is there.
ceres::Solver::Options fit_options(int max_iterations) {
  ceres::Solver::Options solver;
  solver.logging_type = ceres::SILENT;
  solver.minimizer_progress_to_stdout = false;
  solver.num_threads = 1;
  solver.max_num_iterations = max_iterations;
  solver.function_tolerance = 1e-12;
  solver.gradient_tolerance = 1e-12;
  solver.parameter_tolerance = 1e-12;
  solver.linear_solver_type = solver.sparse_linear_algebra_library_type == ceres::NO_SPARSE
                                  ? ceres::DENSE_QR
                                  : ceres::SPARSE_NORMAL_CHOLESKY;
  return solver;
}

// The (unscaled) covariances of the restitution and of the deceleration at the fit; false
// when the Jacobian there is rank deficient.
bool parameter_covariances(ceres::Problem& problem, double* alpha, double* deceleration,
                           double* alpha_cov, double* deceleration_cov) {
  ceres::Covariance::Options covariance_options;
  covariance_options.num_threads = 1;
  ceres::Covariance covariance(covariance_options);
  const std::vector<std::pair<const double*, const double*>> blocks = {
      {alpha, alpha}, {deceleration, deceleration}};
  return covariance.Compute(blocks, &problem) &&
         covariance.GetCovarianceBlock(alpha, alpha, alpha_cov) &&
         covariance.GetCovarianceBlock(deceleration, deceleration, deceleration_cov);
}

}  // namespace

bool CalibrationOptions::validate(std::string* why) const {
  if (!std::isfinite(initial_restitution)) return fail(why, "initial_restitution: must be finite");
  if (!detail::check_signs({{"initial_rolling_deceleration", initial_rolling_deceleration, false},
                            {"min_launch_speed", min_launch_speed, false}},
                           why)) {
    return false;
  }
  if (initial_rolling_deceleration < kMinDeceleration) {
    return fail(why, "initial_rolling_deceleration: must be >= 1e-6 (the fit's lower bound)");
  }
  if (!std::isfinite(max_launch_vz)) return fail(why, "max_launch_vz: must be finite");
  if (max_iterations < 1) return fail(why, "max_iterations: must be >= 1");
  if (min_track_samples < 3) return fail(why, "min_track_samples: must be >= 3");
  return true;
}

Calibration calibrate_ball(const std::vector<KickLog>& logs, const CalibrationOptions& options) {
  std::string why;
  if (!options.validate(&why)) return failed("invalid options: " + why);
  if (logs.empty()) return failed("no kicks to fit");

  double alpha = options.initial_restitution;
  double deceleration = options.initial_rolling_deceleration;
  // Residual blocks keep pointers into this; reserved once, so it never reallocates.
  std::vector<Launch> launches;
  launches.reserve(logs.size());

  ceres::Problem problem;
  std::vector<ceres::ResidualBlockId> impact_blocks, rolling_blocks;
  Calibration result;
  for (const KickLog& k : logs) {
    const std::string kick = "kick " + std::to_string(k.kick_id);
    if (!k.foot_velocity.allFinite() || !k.ball_velocity_in.allFinite() ||
        !k.ball_velocity_out.allFinite()) {
      return failed(kick + ": velocities must be finite");
    }
    for (const TrackSample& s : k.track) {
      if (!std::isfinite(s.t) || !s.p.allFinite()) return failed(kick + ": track must be finite");
    }
    impact_blocks.push_back(problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<ImpactResidual, 3, 1>(
            new ImpactResidual{k.foot_velocity, k.ball_velocity_in, k.ball_velocity_out}),
        nullptr, &alpha));
    ++result.kicks;

    const Eigen::Vector2d w = k.ball_velocity_out.head<2>();
    if (static_cast<int>(k.track.size()) < options.min_track_samples ||
        w.norm() < options.min_launch_speed || k.ball_velocity_out.z() > options.max_launch_vz) {
      continue;
    }
    const TrackSample& first = k.track.front();
    const Eigen::Vector2d p0 = first.p - w * first.t;
    Launch& launch = launches.emplace_back(Launch{{p0.x(), p0.y()}, {w.x(), w.y()}});
    for (const TrackSample& s : k.track) {
      rolling_blocks.push_back(
          problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RollingResidual, 2, 1, 2, 2>(
                                       new RollingResidual{s.t, s.p}),
                                   nullptr, &deceleration, launch.p0, launch.w));
      ++result.samples;
    }
    if (!options.fit_launch) {
      problem.SetParameterBlockConstant(launch.p0);
      problem.SetParameterBlockConstant(launch.w);
    }
    ++result.rolling_kicks;
  }
  if (result.rolling_kicks == 0) {
    std::ostringstream m;
    m << "no kick has a rolling track: each needs >= " << options.min_track_samples
      << " samples, a horizontal launch speed >= " << options.min_launch_speed
      << " m/s and a vertical one <= " << options.max_launch_vz << " m/s";
    return failed(m.str());
  }
  problem.SetParameterLowerBound(&deceleration, 0, kMinDeceleration);

  const int impact_dof = 3 * result.kicks - 1;
  const int rolling_dof =
      2 * result.samples - 1 - (options.fit_launch ? 4 * result.rolling_kicks : 0);
  if (impact_dof < 1 || rolling_dof < 1) {
    return failed("too few measurements to estimate an uncertainty (" + std::to_string(impact_dof) +
                  " impact and " + std::to_string(rolling_dof) + " rolling degrees of freedom)");
  }

  const ceres::Solver::Options solver = fit_options(options.max_iterations);
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  if (!summary.IsSolutionUsable() || !std::isfinite(alpha) || !std::isfinite(deceleration)) {
    return failed("ceres: " + summary.message);
  }

  const double impact_ss = sum_of_squares(problem, impact_blocks);
  const double rolling_ss = sum_of_squares(problem, rolling_blocks);
  const double impact_variance = impact_ss / impact_dof;
  const double rolling_variance = rolling_ss / rolling_dof;

  double alpha_cov = 0.0, deceleration_cov = 0.0;
  if (!parameter_covariances(problem, &alpha, &deceleration, &alpha_cov, &deceleration_cov)) {
    return failed("covariance: the Jacobian at the fit is rank deficient (degenerate kicks)");
  }

  result.ok = true;
  result.message = summary.BriefReport();
  result.restitution = alpha;
  result.restitution_std = std::sqrt(alpha_cov * impact_variance);
  result.rolling_deceleration = deceleration;
  result.rolling_std = std::sqrt(deceleration_cov * rolling_variance);
  const double impact_count = 3.0 * result.kicks;
  const double rolling_count = 2.0 * result.samples;
  result.impact_rms = std::sqrt(impact_ss / impact_count);
  result.rolling_rms = std::sqrt(rolling_ss / rolling_count);
  result.residual_rms = std::sqrt((impact_ss + rolling_ss) / (impact_count + rolling_count));
  result.final_cost = summary.final_cost;
  result.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  return result;
}

}  // namespace stoft::planners
