#pragma once
// Kick logs (planners/kick_log.h) recorded in the floating-foot kick lab, the way a real lab's
// instruments would: the foot velocity over the foot-ball contact (weighted by the contact
// force, see the recorder's step), the ball velocity just before it and when that contact ends, and the ball's ground position every sample_period
// (t since the impact) while the ball rolls without skidding, until it slows below
// min_track_speed (MuJoCo's rolling contact turns viscous near rest, see there) or rests,
// crosses the goal line, leaves the field, or touches anything but the grass (a post, the foot
// again).
//
// Skidding: a ball struck through its centre leaves without spin and first slides on the grass
// until friction has spun it up to rolling (v = omega r; for a shell at 3/5 of the launch
// speed). planners' rolling model (constant deceleration from a rolling start) does not
// describe that phase, so its samples are left out of the track and counted in
// skidded_samples(). The calibration's per-kick launch (calibration.h) then extrapolates the
// rolling phase back to the impact, so the skid costs samples, not bias.
//
// And `lab_kick_logs`: a seeded set of such logs from lab episodes with known parameters (the
// generator of datasets/kick-logs-lab.csv, `stoft dataset lab-kick-logs`).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "stoft/planners/ball.h"
#include "stoft/planners/kick_log.h"
#include "stoft/sim/foot_kick.h"

namespace stoft::sim {

struct KickLogRecorderOptions {
  double sample_period = 0.1;  // s between tracked positions (a 10 Hz ball tracker)
  // Rolling without skidding: the horizontal speed of the ball's lowest point (v + w x -r z)
  // below this (m/s). MuJoCo's soft contact leaves a creep of a few mm/s while rolling; a
  // skidding ball slips at up to 2/5 of its launch speed.
  double slip_tolerance = 0.02;
  // On the grass: the centre within this of the radius (m); above it the ball flies.
  double ground_tolerance = 0.003;
  // The field: |x| and |y| of the ball centre within this (m, world frame).
  double field_half_extent = 20.0;
  // The track ends when the ball is slower than this (m/s). MuJoCo's soft rolling constraint
  // is Coulomb only down to ~0.3 m/s: measured on the lab's ball (rolling_deceleration 0.25),
  // 0.250 m/s^2 from 1 m/s down to 0.31 m/s, then viscous, a = 0.82 v (0.20 at 0.25 m/s, 0.013
  // at 0.016 m/s), so the ball creeps on instead of stopping. planners' rolling model (and a
  // ball on real grass) stops at constant deceleration; samples of the creep would pull the
  // fitted deceleration down (to 0.217 m/s^2 on datasets/kick-logs-lab.csv's kicks).
  double min_track_speed = 0.4;
  // False naming the field.
  bool validate(std::string* why) const;
};

// Why a kick's track ended.
enum class TrackEnd {
  none,           // no impact yet, or the foot still touches the ball
  rest,           // the episode ended with the ball (nearly) at rest
  goal_line,      // the ball reached the goal line
  left_field,     // beyond field_half_extent
  slow,           // slower than min_track_speed
  other_contact,  // the ball touched something but the grass after the kick
  episode_end,    // the episode stopped for another reason (timeout)
};
std::string_view to_string(TrackEnd end);

// One kick's log from one episode. Pass it to run_foot_kick as the observer.
class KickLogRecorder final : public EpisodeObserver {
 public:
  KickLogRecorder(long long kick_id, const planners::BallParams& ball, const planners::Goal& goal,
                  const KickLogRecorderOptions& options = {});

  void step(const mjModel& model, const mjData& data, const EpisodeSample& sample) override;
  void finish(const mjModel& model, const mjData& data) override;

  // The foot touched the ball and that contact ended: the impact columns are measured.
  bool complete() const { return released_; }
  const planners::KickLog& log() const { return log_; }
  // Sample instants (after the foot let go, before the track ended) left out because the
  // ball was skidding or off the ground.
  int skidded_samples() const { return skidded_; }
  TrackEnd track_end() const { return end_; }
  double impact_time() const { return impact_time_; }    // episode time of the first contact
  double release_time() const { return release_time_; }  // episode time that contact ended

 private:
  bool find_ids(const mjModel& model);
  bool ball_touches_other(const mjData& data) const;
  double slip_speed(const mjData& data) const;
  // Normal force of the ball's contacts with anything but the grass (the foot, while it
  // pushes).
  double foot_normal_force(const mjModel& model, const mjData& data) const;

  planners::BallParams ball_;
  planners::Goal goal_;
  KickLogRecorderOptions options_;
  planners::KickLog log_;
  int ball_geom_ = -1, ground_geom_ = -1, ball_qpos_ = -1, ball_dof_ = -1;
  bool ids_ok_ = false;
  bool touched_ = false, released_ = false, tracking_ = false;
  double impact_time_ = 0.0, release_time_ = 0.0;
  long long next_sample_ = 1;  // index k of the next sample instant k * sample_period
  Eigen::Vector3d last_ball_velocity_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d pushed_velocity_ = Eigen::Vector3d::Zero();  // sum of force * foot velocity
  double push_weight_ = 0.0;                                   // sum of force
  int skidded_ = 0;
  TrackEnd end_ = TrackEnd::none;
};

// The episodes' defaults for lab_kick_logs: FootKickConfig's, STOFT planner, noise on for the
// ball's placement only (restitution_spread = rolling_spread = 0, sliding friction fixed at
// contact.ground_sliding_friction), so the physics are the configured ones in every episode.
FootKickConfig lab_kick_config();

// The lab episodes behind a set of logs: every kick draws its goal angle, distance and
// arrival speed (so the foot speeds and directions differ) and an episode seed (the ball's
// placement error), from `seed`. The ball's physics are the known parameters: `base.ball`
// (restitution, rolling deceleration) and base.contact, with their per-episode noise off.
struct LabKickLogOptions {
  int count = 40;          // kicks in the set
  std::uint64_t seed = 1;  // of every draw
  double angle_max = 1.5707963267948966;  // rad: angles uniform in [-angle_max, angle_max]
  double distance_min = 2.0;              // m, uniform
  double distance_max = 4.0;
  double arrival_speed_min = 0.3;  // m/s at the goal line (FootKickConfig::arrival_speed)
  double arrival_speed_max = 2.0;
  // A drawn kick that the planner refuses, that misses the ball or whose track is shorter than
  // min_track_samples is drawn again, up to this many times (then the set fails).
  int max_attempts = 10;
  int min_track_samples = 3;  // CalibrationOptions::min_track_samples
  FootKickConfig base = lab_kick_config();  // everything else about the episodes
  KickLogRecorderOptions recorder;
  // False naming the field.
  bool validate(std::string* why) const;
};

// What each kick of the set was.
struct LabKick {
  long long kick_id = 0;
  double contact_duration = 0.0;  // s the foot touched the ball
  int attempt = 0;  // 0 = the first draw was used
  double angle = 0.0;     // rad
  double distance = 0.0;  // m
  double arrival_speed = 0.0;
  std::uint64_t episode_seed = 0;
  planners::Foot foot = planners::Foot::right;
  planners::KickStyle style = planners::KickStyle::toe;
  Outcome outcome = Outcome::error;
  int track_samples = 0;
  int skidded_samples = 0;
  TrackEnd track_end = TrackEnd::none;
};

struct LabKickLogs {
  std::vector<planners::KickLog> logs;  // kick_id 1..count, in order
  std::vector<LabKick> kicks;           // the same order
};

// Runs the kicks on `jobs` threads (>= 1); the set does not depend on `jobs`. False with *why
// on refused options or when a kick exhausted max_attempts. Values are rounded to what the
// CSV holds (kick_logs_csv), so parsing the written file gives `logs` back.
bool lab_kick_logs(const LabKickLogOptions& options, int jobs, LabKickLogs* out, std::string* why);

}  // namespace stoft::sim
