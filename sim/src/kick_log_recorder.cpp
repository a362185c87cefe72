#include "stoft/sim/kick_log_recorder.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numbers>
#include <thread>

#include <Eigen/Geometry>

#include "stoft/sim/random.h"
#include "stoft/model/fail.h"

namespace stoft::sim {
namespace {

bool positive(double x) { return std::isfinite(x) && x > 0.0; }

// What kick_logs_csv writes: 6 decimals (t 3), so the file parses back to the same logs.
double round_to(double x, double step) { return std::round(x / step) * step; }

Eigen::Vector3d rounded(const Eigen::Vector3d& v) {
  return v.unaryExpr([](double x) { return round_to(x, 1e-6); });
}

}  // namespace

std::string_view to_string(TrackEnd end) {
  switch (end) {
    case TrackEnd::none: return "none";
    case TrackEnd::rest: return "rest";
    case TrackEnd::goal_line: return "goal_line";
    case TrackEnd::left_field: return "left_field";
    case TrackEnd::slow: return "slow";
    case TrackEnd::other_contact: return "other_contact";
    case TrackEnd::episode_end: return "episode_end";
  }
  return "unknown";
}

bool KickLogRecorderOptions::validate(std::string* why) const {
  if (!positive(sample_period)) return fail(why, "recorder.sample_period: must be > 0");
  if (!positive(slip_tolerance)) return fail(why, "recorder.slip_tolerance: must be > 0");
  if (!positive(ground_tolerance)) return fail(why, "recorder.ground_tolerance: must be > 0");
  if (!positive(field_half_extent)) return fail(why, "recorder.field_half_extent: must be > 0");
  if (!std::isfinite(min_track_speed) || min_track_speed < 0.0) {
    return fail(why, "recorder.min_track_speed: must be >= 0");
  }
  return true;
}

KickLogRecorder::KickLogRecorder(long long kick_id, const planners::BallParams& ball,
                                 const planners::Goal& goal, const KickLogRecorderOptions& options)
    : ball_(ball), goal_(goal), options_(options) {
  log_.kick_id = kick_id;
}

bool KickLogRecorder::find_ids(const mjModel& m) {
  const int joint = mj_name2id(&m, mjOBJ_JOINT, kBallBody);
  ball_geom_ = mj_name2id(&m, mjOBJ_GEOM, kBallGeom);
  ground_geom_ = mj_name2id(&m, mjOBJ_GEOM, kGroundGeom);
  if (joint < 0 || ball_geom_ < 0 || ground_geom_ < 0) return false;
  ball_qpos_ = m.jnt_qposadr[joint];
  ball_dof_ = m.jnt_dofadr[joint];
  ids_ok_ = true;
  return true;
}

bool KickLogRecorder::ball_touches_other(const mjData& d) const {
  for (int i = 0; i < d.ncon; ++i) {
    const mjContact& c = d.contact[i];
    const int other = c.geom1 == ball_geom_ ? c.geom2 : c.geom2 == ball_geom_ ? c.geom1 : -1;
    if (other >= 0 && other != ground_geom_ && c.dist < 0.0) return true;
  }
  return false;
}

double KickLogRecorder::foot_normal_force(const mjModel& m, const mjData& d) const {
  double total = 0.0;
  for (int i = 0; i < d.ncon; ++i) {
    const mjContact& c = d.contact[i];
    const int other = c.geom1 == ball_geom_ ? c.geom2 : c.geom2 == ball_geom_ ? c.geom1 : -1;
    if (other < 0 || other == ground_geom_) continue;
    mjtNum force[6];
    mj_contactForce(&m, &d, i, force);
    total += std::max(0.0, static_cast<double>(force[0]));
  }
  return total;
}

double KickLogRecorder::slip_speed(const mjData& d) const {
  // A free joint's angular velocity is in the body's frame: rotate it into the world's.
  const mjtNum* q = d.qpos + ball_qpos_ + 3;
  const mjtNum* w_body = d.qvel + ball_dof_ + 3;
  mjtNum w[3];
  mju_rotVecQuat(w, w_body, q);
  const Eigen::Vector3d omega(w[0], w[1], w[2]);
  const Eigen::Vector3d v(d.qvel[ball_dof_], d.qvel[ball_dof_ + 1], d.qvel[ball_dof_ + 2]);
  const Eigen::Vector3d lowest = v + omega.cross(Eigen::Vector3d(0.0, 0.0, -ball_.radius));
  return std::hypot(lowest.x(), lowest.y());
}

void KickLogRecorder::step(const mjModel& m, const mjData& d, const EpisodeSample& sample) {
  if (!ids_ok_ && !find_ids(m)) return;
  if (!touched_) {
    if (!sample.foot_contact) {
      last_ball_velocity_ = sample.ball_velocity;
      return;
    }
    touched_ = true;
    impact_time_ = sample.t;
    log_.foot_velocity = sample.foot_velocity;
    log_.ball_velocity_in = last_ball_velocity_;
  }
  const double dt = m.opt.timestep;
  const double since = sample.t - impact_time_;
  if (!released_) {
    if (sample.foot_contact) {
      // The impact law's v_foot is the velocity the foot pushes with. The lab's contact lasts
      // ~18 ms, over which a swing still accelerating or already braking at a_max changes the
      // foot's speed by up to 0.27 m/s: the velocity at the first touch alone biased the
      // fitted alpha by +0.024 on these kicks. The push's own average, weighted by the
      // contact's normal force (the impulse), is what the ball receives.
      const double push = foot_normal_force(m, d);
      pushed_velocity_ += push * sample.foot_velocity;
      push_weight_ += push;
      return;
    }
    if (push_weight_ > 0.0) log_.foot_velocity = pushed_velocity_ / push_weight_;
    released_ = true;
    release_time_ = sample.t;
    tracking_ = true;
    log_.ball_velocity_out = sample.ball_velocity;
    // Sample instants while the foot still pushed are not rolling either.
    while (static_cast<double>(next_sample_) * options_.sample_period < since - 0.5 * dt) {
      ++next_sample_;
      ++skidded_;
    }
  }
  if (!tracking_) return;

  const Eigen::Vector3d& p = sample.ball;
  auto stop = [this](TrackEnd why) {
    tracking_ = false;
    end_ = why;
  };
  if (ball_touches_other(d)) return stop(TrackEnd::other_contact);
  if ((p - goal_.centre).dot(goal_.normal) <= 0.0) return stop(TrackEnd::goal_line);
  if (std::abs(p.x()) > options_.field_half_extent || std::abs(p.y()) > options_.field_half_extent) {
    return stop(TrackEnd::left_field);
  }
  // The step nearest the next sample instant (the period need not be a multiple of dt).
  const double instant = static_cast<double>(next_sample_) * options_.sample_period;
  if (since < instant - 0.5 * dt) return;
  ++next_sample_;
  if (sample.ball_velocity.head<2>().norm() < options_.min_track_speed) return stop(TrackEnd::slow);
  const bool on_ground = std::abs(p.z() - ball_.radius) <= options_.ground_tolerance;
  if (on_ground && slip_speed(d) < options_.slip_tolerance) {
    log_.track.push_back({instant, p.head<2>()});
  } else {
    ++skidded_;
  }
}

void KickLogRecorder::finish(const mjModel& m, const mjData& d) {
  if (!tracking_ || (!ids_ok_ && !find_ids(m))) return;
  tracking_ = false;
  const Eigen::Vector3d v(d.qvel[ball_dof_], d.qvel[ball_dof_ + 1], d.qvel[ball_dof_ + 2]);
  // run_foot_kick stops at FootKickConfig::rest_speed (0.01 m/s by default); anything this
  // slow is at rest for a 10 Hz tracker.
  end_ = v.norm() < 0.05 ? TrackEnd::rest : TrackEnd::episode_end;
}

FootKickConfig lab_kick_config() {
  FootKickConfig c;
  c.planner = KickPlannerKind::stoft;
  c.noise.enabled = true;
  c.noise.restitution_spread = 0.0;
  c.noise.rolling_spread = 0.0;
  c.noise.sliding_friction_lo = c.contact.ground_sliding_friction;
  c.noise.sliding_friction_hi = c.contact.ground_sliding_friction;
  return c;
}

bool LabKickLogOptions::validate(std::string* why) const {
  if (count < 1 || count > 100'000) return fail(why, "count: must be in [1, 100000]");
  if (!std::isfinite(angle_max) || angle_max < 0.0 || angle_max > 0.5 * std::numbers::pi + 1e-12) {
    return fail(why, "angle_max: must be in [0, pi/2] rad");
  }
  if (!positive(distance_min) || !std::isfinite(distance_max) || distance_max < distance_min) {
    return fail(why, "distance_min/max: must satisfy 0 < min <= max");
  }
  if (!positive(arrival_speed_min) || !std::isfinite(arrival_speed_max) ||
      arrival_speed_max < arrival_speed_min) {
    return fail(why, "arrival_speed_min/max: must satisfy 0 < min <= max");
  }
  if (max_attempts < 1) return fail(why, "max_attempts: must be >= 1");
  if (min_track_samples < 1) return fail(why, "min_track_samples: must be >= 1");
  if (!recorder.validate(why)) return false;
  FootKickConfig probe = base;
  probe.angle = 0.0;
  probe.distance = distance_min;
  std::string sub;
  if (!probe.validate(&sub)) return fail(why, "base." + sub);
  return true;
}

bool lab_kick_logs(const LabKickLogOptions& options, int jobs, LabKickLogs* out, std::string* why) {
  if (!options.validate(why)) return false;
  const auto count = static_cast<std::size_t>(options.count);
  std::vector<planners::KickLog> logs(count);
  std::vector<LabKick> kicks(count);
  std::vector<std::string> errors(count);
  MjcfCompiler compiler;
  std::atomic<std::size_t> next{0};

  auto run_kick = [&](std::size_t i) {
    LabKick& kick = kicks[i];
    kick.kick_id = static_cast<long long>(i) + 1;
    for (int attempt = 0; attempt < options.max_attempts; ++attempt) {
      // Each (kick, attempt) its own stream: a retry never shifts another kick's draws.
      Rng rng(derive_seed(options.seed, {static_cast<std::uint64_t>(i),
                                         static_cast<std::uint64_t>(attempt)}));
      FootKickConfig config = options.base;
      config.angle = uniform(rng, -options.angle_max, options.angle_max);
      config.distance = uniform(rng, options.distance_min, options.distance_max);
      config.arrival_speed = uniform(rng, options.arrival_speed_min, options.arrival_speed_max);
      config.seed = rng();
      KickLogRecorder recorder(kick.kick_id, config.ball,
                               planners::goal_at(config.distance, config.angle), options.recorder);
      const FootKickResult result = run_foot_kick(config, compiler, &recorder);
      kick.attempt = attempt;
      kick.angle = config.angle;
      kick.distance = config.distance;
      kick.arrival_speed = config.arrival_speed;
      kick.episode_seed = config.seed;
      kick.foot = result.foot;
      kick.style = result.style;
      kick.outcome = result.outcome;
      kick.track_samples = static_cast<int>(recorder.log().track.size());
      kick.skidded_samples = recorder.skidded_samples();
      kick.track_end = recorder.track_end();
      kick.contact_duration = recorder.release_time() - recorder.impact_time();
      if (result.outcome == Outcome::error) {
        errors[i] = "kick " + std::to_string(kick.kick_id) + ": " + result.error;
        return;
      }
      if (recorder.complete() && kick.track_samples >= options.min_track_samples) {
        planners::KickLog log = recorder.log();
        log.foot_velocity = rounded(log.foot_velocity);
        log.ball_velocity_in = rounded(log.ball_velocity_in);
        log.ball_velocity_out = rounded(log.ball_velocity_out);
        for (planners::TrackSample& s : log.track) {
          s.t = round_to(s.t, 1e-3);
          s.p = s.p.unaryExpr([](double x) { return round_to(x, 1e-6); });
        }
        logs[i] = std::move(log);
        return;
      }
    }
    errors[i] = "kick " + std::to_string(kick.kick_id) + ": no usable episode in " +
                std::to_string(options.max_attempts) + " attempts (last: " +
                std::string(to_string(kick.outcome)) + ", " + std::to_string(kick.track_samples) +
                " rolling samples)";
  };
  auto worker = [&]() {
    for (std::size_t i = next.fetch_add(1); i < count; i = next.fetch_add(1)) run_kick(i);
  };
  const int threads = std::clamp(jobs, 1, options.count);
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& thread : pool) thread.join();

  for (const std::string& e : errors) {
    if (!e.empty()) return fail(why, e);
  }
  out->logs = std::move(logs);
  out->kicks = std::move(kicks);
  return true;
}

}  // namespace stoft::sim
