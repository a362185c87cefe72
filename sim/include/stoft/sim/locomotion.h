#pragma once
// The biped's locomotion scenarios in MuJoCo (`stoft sim --scenario stand|walk`): the
// controller of control/ runs at 1 kHz on the biped scene of sim/biped.h, fed either the
// simulator's ground truth or what the robot's sensors read (IMU, encoders), optionally pushed
// on the torso from rotating directions, and the run is summed up for the report.
//
// Determinism: one thread, MuJoCo's Euler step, and every random draw (sensor noise, the
// pushes' starting direction) from the run's seed.

#include <cstdint>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "stoft/control/biped_controller.h"
#include "stoft/sim/biped.h"

namespace stoft::sim {

enum class LocomotionScenario { stand, walk };
std::string_view to_string(LocomotionScenario scenario);
std::optional<LocomotionScenario> locomotion_scenario_from_string(std::string_view name);

// Torso pushes: `force` newtons for `duration` seconds every `period` seconds (the first one
// after one period), horizontal, the direction turning by 45 degrees from one push to the next
// so that a run meets every horizontal direction (from a start angle drawn from the seed).
struct PushSpec {
  double force = 0.0;     // N (0: no pushes)
  double duration = 0.0;  // s
  double period = 0.0;    // s
  bool validate(std::string* why) const;
};

// Sensor noise of the `kf` estimator's inputs (standard deviations per sample, drawn from the
// seed); the `truth` estimator sees none.
struct SensorNoise {
  double gyro = 0.002;          // rad/s
  double accelerometer = 0.02;  // m/s^2
  double encoder = 1e-4;        // rad
  double encoder_rate = 0.01;   // rad/s
  bool validate(std::string* why) const;
};

struct LocomotionConfig {
  LocomotionScenario scenario = LocomotionScenario::stand;
  double vx = 0.0, vy = 0.0, yaw_rate = 0.0;  // command, heading frame
  double duration = 10.0;                     // simulated seconds
  std::uint64_t seed = 1;
  PushSpec push;
  SensorNoise noise;
  BipedSceneSpec scene;
  control::BipedControllerOptions options;  // robot-derived fields are filled from the scene
  // Seconds at the start the mean velocities leave out (the robot accelerates to the command).
  double settle_time = 2.0;
  // Fell: base lower than this fraction of its starting height, or tilted past max_tilt.
  double fall_height_fraction = 0.6;
  double max_tilt = 0.7853981633974483;  // 45 degrees
  // A push is recovered once the trunk's tilt stays below this until the next push (rad; the
  // walking gait's own sway tilts it by up to ~0.45 degrees, its horizontal velocity by up to
  // ~0.24 m/s, so the velocity would not tell a push from a step).
  double recovery_tilt = 0.01;
  bool validate(std::string* why) const;
};

struct Percentiles {
  double median = 0.0, p99 = 0.0, max = 0.0;
  int count = 0;
};
// Median, p99 and max of `samples` (nearest rank below; zeros when empty).
Percentiles percentiles(std::vector<double> samples);
// The simulator's base state in the controller's terms (angular velocity in the world frame).
control::BaseState truth_state(const BipedSim& sim);

struct LocomotionResult {
  LocomotionScenario scenario = LocomotionScenario::stand;
  double duration = 0.0;    // simulated (to the fall if it fell)
  bool fell = false;
  double fall_time = 0.0;   // s, when fell
  double mean_vx = 0.0, mean_vy = 0.0, mean_yaw_rate = 0.0;  // heading frame, after settle_time
  double commanded_vx = 0.0, commanded_vy = 0.0, commanded_yaw_rate = 0.0;  // after clipping
  Percentiles mpc_solve_us;
  double realtime_factor = 0.0;
  // Gait, measured from the contact flags: mean swing and stance (contact) time per step, mean
  // double-support time per double-support phase.
  double swing_time = 0.0, stance_time = 0.0, double_support_time = 0.0;
  int steps = 0;
  int pushes = 0;
  // The trunk's largest tilt (angle between its z axis and the world's, rad) over the run, and
  // over the windows from each push's onset to the next one's; the largest horizontal velocity
  // error in those windows (m/s); the time from a push's onset until the tilt stays below
  // recovery_tilt (s; mean and max over the pushes; a push not recovered within its window
  // counts as the whole window and adds a warning).
  double max_tilt = 0.0;
  double push_peak_tilt = 0.0;
  double push_peak_velocity_error = 0.0;
  double push_recovery_mean = 0.0, push_recovery_max = 0.0;
  long torque_clipped_ticks = 0;  // ticks with a joint torque at its limit
  long mpc_failures = 0;
  double max_estimate_error = 0.0;  // kf: largest |p_est - p| (m)
  std::vector<std::string> warnings;
};

// Called after every control tick in which the MPC was solved, with the planner that solved it
// (its mpc().last_qp() is that tick's QP) and the simulated time: how `stoft bench mpc` records
// closed-loop QP sequences.
using MpcSolveObserver = std::function<void(const control::SrbMpcPlanner& planner, double time)>;

// Writes one CSV row per control tick when `log` is given. Nothing (and why) for a bad config
// or scene.
std::optional<LocomotionResult> run_locomotion(const LocomotionConfig& config, std::ostream* log,
                                               std::string* why,
                                               const MpcSolveObserver& on_mpc_solve = {});

}  // namespace stoft::sim
