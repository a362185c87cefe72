// Kick logs recorded in the lab (sim/kick_log_recorder.h) and the calibration on them: the
// committed datasets/kick-logs-lab.csv is what `stoft dataset lab-kick-logs` writes, the
// recorder leaves out the skid a ball struck through its centre goes through (checked against
// the sliding-to-rolling law), and calibrate_ball recovers the lab's configured restitution and
// the rolling deceleration MuJoCo actually produces, measured here on its own.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <numbers>
#include <string>

#include <nlohmann/json.hpp>

#include "run_stoft.h"
#include "stoft/planners/calibration.h"
#include "stoft/planners/kick_log.h"
#include "stoft/sim/kick_log_recorder.h"
#include "stoft/sim/scene.h"

#include <Eigen/Geometry>

namespace stoft::sim {
namespace {

const std::string kCommitted = std::string(STOFT_SOURCE_DIR) + "/datasets/kick-logs-lab.csv";

std::vector<planners::KickLog> committed_logs() {
  std::vector<planners::KickLog> logs;
  std::string why;
  EXPECT_TRUE(planners::parse_kick_logs(testing::read_file(kCommitted), &logs, &why)) << why;
  return logs;
}

// The rolling deceleration of the lab's ball in MuJoCo, measured without the recorder or the
// fit: the ball set rolling without slip at `speed` along +x on the lab's grass (no foot, no
// goal in the way), its speed loss over `duration`.
double mujoco_rolling_deceleration(const planners::BallParams& ball, const ContactParams& contact,
                                   double speed, double duration) {
  SceneSpec s;
  s.ball = ball;
  s.contact = contact;
  s.ball_centre = Eigen::Vector3d(0.0, 0.0, ball.radius);
  s.hip = Eigen::Vector3d(-2.0, 0.0, 0.74);  // foot parked far behind
  s.goal = planners::goal_at(30.0, 0.0);
  std::string why;
  ModelPtr model = compile_mjcf(foot_kick_mjcf(s), &why);
  EXPECT_TRUE(model) << why;
  if (!model) return 0.0;
  DataPtr data = make_data(*model);
  const int joint = mj_name2id(model.get(), mjOBJ_JOINT, kBallBody);
  const int qpos = model->jnt_qposadr[joint], dof = model->jnt_dofadr[joint];
  for (int k = 0; k < 400; ++k) mj_step(model.get(), data.get());  // settle
  data->qvel[dof] = speed;
  data->qvel[dof + 4] = speed / ball.radius;  // identity orientation: body y = world y
  const int steps = static_cast<int>(std::lround(duration / model->opt.timestep));
  for (int k = 0; k < steps; ++k) mj_step(model.get(), data.get());
  EXPECT_GT(data->qvel[dof], 0.0) << "still rolling";
  EXPECT_NEAR(data->qpos[qpos + 1], 0.0, 1e-6);
  return (speed - data->qvel[dof]) / duration;
}

// The committed file is what the command writes, within tolerances rather than byte for byte: a
// planner change that moves the executed foot a little (the kick velocity is pinned by the
// plan, the path to it is not) must not force regenerating the file, while a change to what a
// log holds, its kicks or the ball's physics must fail here. Tolerances: 0.03 m/s + 2 % on the
// foot's and the ball's velocities, 2 cm on the tracked positions, and a track may end one
// sample earlier or later (its end is where the ball's speed crosses the recorder's cut-off).
TEST(LabKickLogs, CommittedFileIsWhatTheCommandWrites) {
  const std::string out = testing::test_dir() + "/lab.csv";
  const auto r = testing::run_stoft(
      {"dataset", "lab-kick-logs", "--count", "40", "--seed", "1", "--jobs", "2", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"skidded_samples_left_out\""), std::string::npos) << r.out;
  std::vector<planners::KickLog> fresh;
  std::string why;
  ASSERT_TRUE(planners::parse_kick_logs(testing::read_file(out), &fresh, &why)) << why;
  const std::vector<planners::KickLog> committed = committed_logs();
  const std::string regenerate = "; regenerate " + kCommitted +
                                 " with `stoft dataset lab-kick-logs --count 40 --seed 1` and say "
                                 "why in the commit";
  ASSERT_EQ(fresh.size(), committed.size()) << regenerate;
  auto near = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return (a - b).norm() <= 0.03 + 0.02 * b.norm();
  };
  for (std::size_t k = 0; k < committed.size(); ++k) {
    const planners::KickLog& c = committed[k];
    const planners::KickLog& f = fresh[k];
    ASSERT_EQ(f.kick_id, c.kick_id) << regenerate;
    EXPECT_TRUE(near(f.foot_velocity, c.foot_velocity))
        << "kick " << c.kick_id << " foot " << f.foot_velocity.transpose() << " vs "
        << c.foot_velocity.transpose() << regenerate;
    EXPECT_TRUE(near(f.ball_velocity_in, c.ball_velocity_in)) << "kick " << c.kick_id << regenerate;
    EXPECT_TRUE(near(f.ball_velocity_out, c.ball_velocity_out))
        << "kick " << c.kick_id << " ball " << f.ball_velocity_out.transpose() << " vs "
        << c.ball_velocity_out.transpose() << regenerate;
    const long long samples_f = static_cast<long long>(f.track.size());
    const long long samples_c = static_cast<long long>(c.track.size());
    EXPECT_LE(std::llabs(samples_f - samples_c), 1) << "kick " << c.kick_id << regenerate;
    for (std::size_t j = 0; j < std::min(f.track.size(), c.track.size()); ++j) {
      EXPECT_NEAR(f.track[j].t, c.track[j].t, 1e-9) << "kick " << c.kick_id << " sample " << j;
      EXPECT_LE((f.track[j].p - c.track[j].p).norm(), 0.02)
          << "kick " << c.kick_id << " sample " << j << regenerate;
    }
  }
}

TEST(LabKickLogs, CalibrationRecoversTheLabsParameters) {
  const std::vector<planners::KickLog> logs = committed_logs();
  ASSERT_EQ(logs.size(), 40u);
  const planners::Calibration fit = planners::calibrate_ball(logs);
  ASSERT_TRUE(fit.ok) << fit.message;
  const LabKickLogOptions lab;
  // MuJoCo's soft foot-ball contact realizes the configured restitution only to about +0.03 at
  // the lab's impact speeds (a foot at constant speed into a resting ball: v_out / v_foot 1.634,
  // 1.676 and 1.646 at 1, 2.5 and 4 m/s; datasets/README.md), so the fit, an average over
  // kicks whose speeds follow the planner's trajectories, may sit anywhere in that band.
  EXPECT_NEAR(fit.restitution, lab.base.ball.restitution, 0.03);
  EXPECT_TRUE(std::isfinite(fit.restitution_std) && fit.restitution_std > 0.0);
  EXPECT_TRUE(std::isfinite(fit.rolling_std) && fit.rolling_std > 0.0);
  EXPECT_EQ(fit.rolling_kicks, 40) << "every kick rolls";

  // The fit's deceleration is MuJoCo's, which is not exactly the configured one (the scene maps
  // it to a rolling-friction coefficient through the rigid-contact torque balance, scene.h),
  // so the reference is measured here on a ball set rolling: 0.2496 m/s^2 from 3 m/s and from
  // 1.5 m/s alike (the tracks end at 0.4 m/s, above where MuJoCo's rolling turns viscous, see
  // KickLogRecorderOptions::min_track_speed). Tolerance 1 % of it: the fit lands 0.2 % away;
  // its standard deviation (1e-6) only reflects the file's rounding, not that the skid's last
  // mm/s of creep and the contact's chatter make the track a near, not an exact, parabola.
  const double fast = mujoco_rolling_deceleration(lab.base.ball, lab.base.contact, 3.0, 4.0);
  const double slow = mujoco_rolling_deceleration(lab.base.ball, lab.base.contact, 1.5, 2.0);
  EXPECT_NEAR(fast, slow, 0.01 * fast) << "constant deceleration above the tracks' end speed";
  EXPECT_NEAR(fit.rolling_deceleration, fast, 0.01 * fast);
  // And MuJoCo's is the configured one to the tolerance of
  // BallPhysics.RollingDecelerationMatchesBallModel.
  EXPECT_NEAR(fast, lab.base.ball.rolling_deceleration, 0.15 * lab.base.ball.rolling_deceleration);
  std::printf("MuJoCo rolling deceleration %.5f (3 -> 2 m/s), %.5f (1.5 -> 1 m/s); "
              "fit %.5f +- %.2g m/s^2, alpha %.4f +- %.4f\n",
              fast, slow, fit.rolling_deceleration, fit.rolling_std, fit.restitution,
              fit.restitution_std);
}

// Why the tracks end at min_track_speed: near rest MuJoCo's soft rolling constraint is viscous
// (deceleration proportional to speed), not the constant deceleration of planners' model. If
// this fails, the sim's rolling became Coulomb down to rest and the cut-off can go.
TEST(LabKickLogs, MujocoRollingIsViscousNearRest) {
  const LabKickLogOptions lab;
  const double coulomb = mujoco_rolling_deceleration(lab.base.ball, lab.base.contact, 1.0, 2.0);
  const double near_rest = mujoco_rolling_deceleration(lab.base.ball, lab.base.contact, 0.2, 0.5);
  EXPECT_LT(near_rest, 0.85 * coulomb);
  EXPECT_GT(lab.recorder.min_track_speed, 0.3) << "above the viscous regime";
}

// Watches the same episode as the recorder and keeps, for every step, the ball's state and the
// slip of its lowest point computed here (Eigen's quaternion, not MuJoCo's rotation).
class Witness final : public EpisodeObserver {
 public:
  struct Step {
    double t = 0.0;
    bool foot_contact = false;
    Eigen::Vector3d p, v, omega;  // world
    Eigen::Vector3d foot_v;       // world
  };
  explicit Witness(EpisodeObserver& inner) : inner_(inner) {}
  void step(const mjModel& m, const mjData& d, const EpisodeSample& s) override {
    inner_.step(m, d, s);
    const int joint = mj_name2id(&m, mjOBJ_JOINT, kBallBody);
    const mjtNum* q = d.qpos + m.jnt_qposadr[joint] + 3;
    const mjtNum* w = d.qvel + m.jnt_dofadr[joint] + 3;
    const Eigen::Quaterniond orientation(q[0], q[1], q[2], q[3]);
    steps.push_back({s.t, s.foot_contact, s.ball, s.ball_velocity,
                     orientation * Eigen::Vector3d(w[0], w[1], w[2]), s.foot_velocity});
  }
  void finish(const mjModel& m, const mjData& d) override { inner_.finish(m, d); }
  std::vector<Step> steps;

 private:
  EpisodeObserver& inner_;
};

// A ball struck through its centre leaves with little spin and skids until friction spins it
// up. Ground friction has no moment about the contact point, so the angular momentum about it,
// m r v + I w, is kept through the skid, and the ball rolls on at v = (m r v + I w) / (m r + I / r)
// (3/5 of v_out for a ball leaving without spin). The recorder must keep exactly the sample
// instants at which the ball rolls (slip under the tolerance, on the ground), at the ball's
// position then, and the first kept sample's speed must follow the law above.
TEST(LabKickLogs, RecorderKeepsOnlyRollingSamples) {
  const KickLogRecorderOptions options;
  const double period = options.sample_period;
  MjcfCompiler compiler;
  for (const double angle_deg : {0.0, 50.0, -75.0}) {  // right toe, right inside, left inside
    SCOPED_TRACE("angle " + std::to_string(angle_deg));
    FootKickConfig c = lab_kick_config();
    c.angle = angle_deg * std::numbers::pi / 180.0;
    c.arrival_speed = 2.0;
    const planners::BallParams& ball = c.ball;
    KickLogRecorder recorder(7, ball, planners::goal_at(c.distance, c.angle), options);
    Witness witness(recorder);
    const FootKickResult result = run_foot_kick(c, compiler, &witness);
    ASSERT_EQ(result.outcome, Outcome::scored) << result.error;
    ASSERT_TRUE(recorder.complete());
    const planners::KickLog& log = recorder.log();
    EXPECT_EQ(log.kick_id, 7);
    EXPECT_NEAR(log.ball_velocity_out.norm(), result.ball_speed_after, 1e-12);
    EXPECT_LT(log.ball_velocity_in.norm(), 0.01) << "the ball rested before the kick";

    std::size_t release = 0;
    while (release < witness.steps.size() && !witness.steps[release].foot_contact) ++release;
    const double t_impact = witness.steps[release].t;
    while (release < witness.steps.size() && witness.steps[release].foot_contact) ++release;
    ASSERT_LT(release, witness.steps.size());
    const Witness::Step& r = witness.steps[release];
    EXPECT_EQ(r.v, log.ball_velocity_out);
    // The logged foot velocity is a (force-weighted) mean of the foot's over the push: inside
    // the range each component took while the foot touched the ball, and near the speed the
    // episode measured at the first touch.
    for (int axis = 0; axis < 3; ++axis) {
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (const Witness::Step& s : witness.steps) {
        if (s.t < t_impact || s.t >= r.t || !s.foot_contact) continue;
        lo = std::min(lo, s.foot_v[axis]);
        hi = std::max(hi, s.foot_v[axis]);
      }
      EXPECT_GE(log.foot_velocity[axis], lo - 1e-12) << "axis " << axis;
      EXPECT_LE(log.foot_velocity[axis], hi + 1e-12) << "axis " << axis;
    }
    EXPECT_NEAR(log.foot_velocity.norm(), result.measured_impact_speed,
                0.05 * result.measured_impact_speed);

    // Every sample instant from the release to the track's end, nearest step.
    const double dt = c.timestep;
    std::size_t kept = 0;
    int skidded = 0;
    const double last = log.track.empty() ? 0.0 : log.track.back().t;
    for (std::size_t i = release; i < witness.steps.size(); ++i) {
      const Witness::Step& s = witness.steps[i];
      const double since = s.t - t_impact;
      const double k = std::round(since / period);
      if (k < 1.0 || std::abs(since - k * period) > 0.5 * dt || k * period > last + 1e-9) continue;
      const Eigen::Vector3d lowest = s.v + s.omega.cross(Eigen::Vector3d(0.0, 0.0, -ball.radius));
      const bool rolling = std::hypot(lowest.x(), lowest.y()) < options.slip_tolerance &&
                           std::abs(s.p.z() - ball.radius) <= options.ground_tolerance;
      if (!rolling) {
        ++skidded;
        continue;
      }
      ASSERT_LT(kept, log.track.size());
      EXPECT_NEAR(log.track[kept].t, k * period, 1e-9);
      EXPECT_EQ(log.track[kept].p, s.p.head<2>());
      ++kept;
    }
    EXPECT_EQ(kept, log.track.size());
    EXPECT_EQ(skidded, recorder.skidded_samples());
    EXPECT_GE(skidded, 1) << "a ball struck through its centre skids first";
    ASSERT_GE(log.track.size(), 2u);

    // The roll-on speed from the angular momentum at the release, about the shot's roll axis.
    // The rolling resistance takes between nothing (its soft constraint is viscous while the
    // spin is still small) and its full deceleration from the release to the first kept sample.
    const Eigen::Vector3d u = Eigen::Vector3d(r.v.x(), r.v.y(), 0.0).normalized();
    const Eigen::Vector3d axis = Eigen::Vector3d::UnitZ().cross(u);
    const double mr = ball.mass * ball.radius;
    const double v_roll = (mr * r.v.dot(u) + ball.inertia() * r.omega.dot(axis)) /
                          (mr + ball.inertia() / ball.radius);
    const double mid = log.track[0].t + 0.5 * period - (r.t - t_impact);
    const double measured = (log.track[1].p - log.track[0].p).norm() / period;
    EXPECT_LT(measured, v_roll) << "v_out " << r.v.norm();
    EXPECT_GT(measured, v_roll - ball.rolling_deceleration * mid - 0.005) << "v_out " << r.v.norm();
    EXPECT_LT(measured, 0.8 * r.v.norm()) << "not the skidding ball's speed";
    EXPECT_EQ(recorder.track_end(), TrackEnd::goal_line);
  }
}

TEST(LabKickLogs, RefusalsNameTheFlag) {
  const auto zero = testing::run_stoft({"dataset", "lab-kick-logs", "--count", "0", "--out",
                                        testing::test_dir() + "/x.csv"});
  EXPECT_EQ(zero.exit_code, 2);
  EXPECT_NE(zero.err.find("--count"), std::string::npos) << zero.err;
  EXPECT_EQ(zero.err_lines(), 1);
  const auto seed = testing::run_stoft({"dataset", "lab-kick-logs", "--seed", "-1", "--out",
                                        testing::test_dir() + "/x.csv"});
  EXPECT_EQ(seed.exit_code, 2);
  EXPECT_NE(seed.err.find("--seed"), std::string::npos) << seed.err;
}

// --set reaches the set's draws and the lab's episode, FILE.config.json records the settings,
// and --config with that record writes the same CSV; a bad value is refused by its dotted key
// and nothing is written.
TEST(LabKickLogs, RecordsItsSettingsAndRerunsFromThem) {
  const std::string dir = testing::test_dir();
  const auto first = testing::run_stoft({"dataset", "lab-kick-logs", "--count", "2", "--seed", "3", "--set",
                                         "lab_logs.distance_max=2.5", "--out", dir + "/a.csv"});
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const nlohmann::json record = nlohmann::json::parse(testing::read_file(dir + "/a.csv.config.json"), nullptr, false);
  ASSERT_TRUE(record.is_object());
  EXPECT_EQ(record.at("lab_logs").at("count").get<int>(), 2);
  EXPECT_DOUBLE_EQ(record.at("lab_logs").at("distance_max").get<double>(), 2.5);
  EXPECT_DOUBLE_EQ(record.at("lab_logs").at("base").at("ball").at("restitution").get<double>(),
                   lab_kick_config().ball.restitution);
  const nlohmann::json summary = nlohmann::json::parse(first.out, nullptr, false);
  ASSERT_TRUE(summary.is_object()) << first.out;
  for (const auto& kick : summary.at("kicks")) EXPECT_LE(kick.at("distance").get<double>(), 2.5);
  EXPECT_EQ(summary.at("config"), record);

  const auto again = testing::run_stoft(
      {"dataset", "lab-kick-logs", "--config", dir + "/a.csv.config.json", "--out", dir + "/b.csv"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(testing::read_file(dir + "/a.csv"), testing::read_file(dir + "/b.csv"));

  const auto bad = testing::run_stoft(
      {"dataset", "lab-kick-logs", "--set", "lab_logs.base.ball.restitution=2", "--out", dir + "/c.csv"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.err_lines(), 1) << bad.err;
  EXPECT_NE(bad.err.find("lab_logs.base.ball.restitution"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/c.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/c.csv.config.json"));
}

}  // namespace
}  // namespace stoft::sim
