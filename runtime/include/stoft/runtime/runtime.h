#pragma once
// The deployable runtime: the library's controller (control::BipedController, the Kalman
// estimator on IMU + encoders) driving the motors over a Transport at the configured rate.
//
// start(): opens the transport, the IMU and the operator port; takes mlockall and SCHED_FIFO
// when permitted (a warning otherwise); enables every motor and waits for its first reply and
// for an IMU sample; refuses to go on if a joint is outside its soft limits or the base is
// tilted past the limit. run(): the loop on absolute deadlines (clock_nanosleep), each tick:
// drain the replies (bad frames counted and dropped), the IMU and the operator, run the
// safety checks (safety.h), then
//   standing_up: joint PD from the read pose to the stand pose (smoothstep over stand_time,
//                shorter in proportion for a move under kStandRampScale)
//                plus the torques that carry half the weight on each foot, ramped in alike,
//   running:     the controller's torques as feed-forward (kp = kd = 0), blended in from the PD
//                over blend_time,
//   damping:     kp = 0, kd = damping_kd, t_ff = 0,
// every command clamped into the motor's ranges, torque limit and the joint's soft limits. The
// run ends at --duration, on `stop` or on SIGINT/SIGTERM (the flag given to run()): damping for
// kEndDamping seconds, then exit motor mode. tick() allocates nothing (tested).

#include <atomic>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "stoft/control/biped_controller.h"
#include "stoft/runtime/config.h"
#include "stoft/runtime/imu.h"
#include "stoft/runtime/loop_stats.h"
#include "stoft/runtime/mpc_worker.h"
#include "stoft/runtime/operator.h"
#include "stoft/runtime/safety.h"
#include "stoft/runtime/transport.h"

namespace stoft::runtime {

inline constexpr double kEndDamping = 0.3;  // s of damping before exit motor mode
// A stand-up move this large (rad, the largest joint's) takes the whole stand_time.
inline constexpr double kStandRampScale = 0.3;

struct RuntimeOptions {
  std::string transport = "udp";  // udp | socketcan
  double duration = 0.0;          // s from start(); 0: until stop or a signal
  bool realtime = true;           // try mlockall + SCHED_FIFO
  bool operator_port = true;      // listen for UDP JSON commands
  std::vector<OperatorCommand> script;
  bool keep_log = false;          // per-tick records for write_log()
  // The MPC solves on its own thread (mpc_worker.h); false solves it inside the tick, as the
  // simulator does (for comparison).
  bool mpc_thread = true;
  void (*mpc_thread_init)() = nullptr;  // runs first on the MPC thread (tests count allocations)
  bool validate(std::string* why) const;
};

struct FrameCounts {
  long ok = 0, wrong_length = 0, unknown_id = 0, out_of_range = 0, other = 0;
  long rejected() const { return wrong_length + unknown_id + out_of_range + other; }
};

struct RuntimeReport {
  double duration = 0.0;  // s of loop
  long ticks = 0;
  Mode mode = Mode::enabling;  // at the end of the loop
  Fault fault = Fault::none;   // the first fault, if any
  std::string fault_joint;
  double fault_time = 0.0;  // when damping began: at the first fault, or at the end of the run
  double stand_up_done = -1.0;  // s, when running began (-1: never)
  TimingSummary period_us, compute_us;
  long overruns = 0, missed_deadlines = 0;
  long commands_sent = 0, commands_clamped = 0, send_failures = 0;
  long commands_repeated = 0;  // sent twice: the motor's last reply was overdue
  FrameCounts replies;
  long error_frames = 0, bus_off = 0, malformed_datagrams = 0;
  long imu_samples = 0, imu_refused = 0;
  long operator_commands = 0, operator_refused = 0, script_commands = 0;
  double mean_vx_estimate = 0.0;  // while walking, from the estimator
  bool mpc_thread = false;
  MpcWorkerStats mpc;             // mpc_thread only
  TimingSummary mpc_age_us;       // request to the tick that applies its wrenches
  std::string kick_phase, kick_reason;  // the controller's kick at the end
  int kick_plans = 0;
  std::vector<std::string> warnings;
};

class Runtime {
 public:
  static std::unique_ptr<Runtime> create(const RuntimeConfig& config, const RuntimeOptions& options,
                                         std::string* why);
  ~Runtime();
  bool start(std::string* why);
  // The loop until the run ends; then damping and exit motor mode.
  void run(const std::atomic<bool>* stop_flag);
  // One tick at t seconds after start() (public for the allocation test).
  void tick(double t);
  // Exit motor mode on every motor (also done at the end of run()).
  void shutdown();
  RuntimeReport report() const;
  void write_log(std::ostream& out) const;
  const SafetyMonitor& safety() const { return safety_; }
  const RuntimeConfig& config() const { return config_; }

 private:
  Runtime(const RuntimeConfig& config, const RuntimeOptions& options);
  // The steps of start(), in order.
  bool open_io(std::string* why);
  void enter_realtime();
  bool enable_motors(std::string* why);
  bool check_start_pose(std::string* why) const;
  void plan_stand_up();
  bool start_mpc(std::string* why);
  void receive(double t);
  control::Measurements measurements(double t) const;
  void apply(const OperatorCommand& c, double t);
  void begin_end(double t);
  void shape_command(double dt);
  void send_commands(double t);
  void send_special(SpecialFrame kind);

  struct LogRecord {
    float t, period_us, compute_us, vx_command, est_x, est_y, est_z, est_vx, imu_ax, imu_az, imu_pitch_rate;
    std::uint8_t mode, kick_phase;
    std::uint8_t nonfinite_torques;  // joints whose controller torque was not finite (sent as 0)
    std::array<float, model::kBipedDofs> q, tau, tau_measured;
  };

  RuntimeConfig config_;
  RuntimeOptions options_;
  std::unique_ptr<Transport> transport_;
  ImuSocket imu_socket_;
  OperatorServer operator_server_;
  std::optional<model::BipedKinematics> kinematics_;
  std::optional<model::LegDynamics> dynamics_;
  std::unique_ptr<control::BipedController> biped_;
  std::unique_ptr<MpcWorker> mpc_;  // options.mpc_thread
  Histogram mpc_age_us_;
  SafetyMonitor safety_;
  LoopStats stats_;
  std::vector<std::vector<int>> motor_slot_;  // [bus][motor id] -> joint slot or -1
  std::vector<CanFrame> rx_;

  model::JointVector q_ = model::JointVector::Zero(), qd_ = model::JointVector::Zero(),
                     tau_measured_ = model::JointVector::Zero();
  model::JointVector q_start_ = model::JointVector::Zero(), q_stand_ = model::JointVector::Zero();
  model::JointVector tau_ = model::JointVector::Zero();
  model::JointVector gravity_tau_ = model::JointVector::Zero();  // half the weight on each foot
  double mass_ = 0.0;
  std::array<bool, model::kBipedDofs> replied_{};
  std::array<double, model::kBipedDofs> reply_time_{};  // tick time of each motor's last reply
  ImuSample imu_;
  bool imu_seen_ = false;
  double t0_wall_ = 0.0;  // CLOCK_MONOTONIC at start()
  double stand_start_ = 0.0, stand_duration_ = 0.0, run_start_ = -1.0;
  double end_at_ = -1.0;  // set when the run is ending
  size_t next_script_ = 0;
  control::Command target_, command_;
  std::uint32_t kick_id_ = 0;
  double period_ = 0.001;
  double last_t_ = 0.0;
  bool started_ = false, shut_down_ = false;
  RuntimeReport report_;
  double vx_sum_ = 0.0;
  long vx_n_ = 0;
  std::vector<LogRecord> log_;
  size_t log_size_ = 0;
  LogRecord* pending_record_ = nullptr;
};

// CLOCK_MONOTONIC in seconds.
double monotonic_seconds();

}  // namespace stoft::runtime
