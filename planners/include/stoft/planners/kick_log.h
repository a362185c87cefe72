#pragma once
// Kick logs: what a kick lab measures for calibrating the ball model (ball.h) offline, their CSV
// form, and a seeded generator of synthetic logs from known parameters.
//
// One kick: the foot velocity at impact, the ball's velocity just before and just after it, and
// the ball's ground position over time after it (a ground shot rolling away). The CSV has one
// row per tracked position; the impact columns repeat on every row of a kick (so that the file
// is one flat table) and must be identical there. Columns, in any order, all required:
//
//   kick_id                      integer; a kick's rows are contiguous, ids unique
//   t                            s since the impact, >= 0, increasing within a kick
//   foot_vx, foot_vy, foot_vz    foot velocity at impact (m/s)
//   ball_vx_in, _vy_in, _vz_in   ball velocity just before the impact (m/s)
//   ball_vx_out, _vy_out, _vz_out  ball velocity just after the impact (m/s)
//   ball_x, ball_y               ball centre position on the ground at t (m)
//
// Frame: any ground frame with z up (the lab's world frame). datasets/README.md has the same
// description for users.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace stoft::planners {

struct TrackSample {
  double t = 0.0;                               // s since the impact
  Eigen::Vector2d p = Eigen::Vector2d::Zero();  // ball centre on the ground (m)
};

struct KickLog {
  long long kick_id = 0;
  Eigen::Vector3d foot_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d ball_velocity_in = Eigen::Vector3d::Zero();
  Eigen::Vector3d ball_velocity_out = Eigen::Vector3d::Zero();
  std::vector<TrackSample> track;
};

// The header of kick_logs_csv, in its order.
inline constexpr std::array<std::string_view, 13> kKickLogColumns = {
    "kick_id",     "t",          "foot_vx",    "foot_vy",     "foot_vz",
    "ball_vx_in",  "ball_vy_in", "ball_vz_in", "ball_vx_out", "ball_vy_out",
    "ball_vz_out", "ball_x",     "ball_y"};

// Parses a kick-log CSV (LF or CRLF line ends; empty lines skipped). False on the first
// problem, *why naming the 1-based line and the field: "line 17: foot_vx: expected a finite
// number, got 'abc'", "line 1: missing column 'ball_y'", "line 9: ball_y: missing (12 of 13
// fields)". A file with a header and no rows parses to no kicks.
bool parse_kick_logs(std::string_view csv, std::vector<KickLog>* logs, std::string* why);

// The CSV text of `logs`: the header above, then one row per track sample, numbers in fixed
// notation with 6 decimals (t with 3), so the text is the same on every platform.
std::string kick_logs_csv(const std::vector<KickLog>& logs);

// Synthetic ground-shot logs from known parameters. Every kick: a horizontal foot velocity of
// uniform speed and direction, a ball rolling in at a uniform speed and direction, the ball's
// velocity after from the restitution law (ball.h), a start position near the foot, then the
// rolling model sampled every sample_period up to track_duration. Measurements get Gaussian
// noise of `noise` (m/s on every velocity component, m on every position component), drawn
// per kick, so the impact columns of a kick stay identical. Values are rounded to what the CSV
// holds (1e-6, t 1e-3), so parse_kick_logs(kick_logs_csv(logs)) == logs.
//
// Random numbers: std::mt19937_64 seeded with `seed`; uniform draws from its raw 64-bit output
// (top 53 bits) and normal draws by Box-Muller on two of them, never std::*_distribution,
// whose output differs between standard libraries.
struct SyntheticKickOptions {
  std::uint64_t seed = 1;
  int kicks = 40;
  double restitution = 0.65;           // alpha (ball.h)
  double rolling_deceleration = 0.25;  // m/s^2
  double noise = 0.02;                 // standard deviation (m/s and m)
  double foot_speed_min = 0.5;         // m/s; within the planner's reach (v_max 5)
  double foot_speed_max = 3.5;
  double foot_yaw_max = 1.5707963267948966;  // rad either side of +x (the accuracy test's range)
  double ball_speed_in_max = 1.0;            // m/s, any direction
  double sample_period = 0.1;                // s (a 10 Hz ball tracker)
  double track_duration = 3.0;               // s tracked after the impact
  // False naming the field (e.g. "noise: must be >= 0").
  bool validate(std::string* why) const;
};
bool synthetic_kick_logs(const SyntheticKickOptions& options, std::vector<KickLog>* logs,
                         std::string* why);

}  // namespace stoft::planners
