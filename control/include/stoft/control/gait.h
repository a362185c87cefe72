#pragma once
// The adaptive gait schedule of the paper (section II-E, Algorithm 1): one finite state machine
// per leg with the states SWING, STANCE and STANCE_HOLD.
//
//   SWING       -> STANCE       when the swing has lasted its threshold and any kick is finished
//   STANCE      -> STANCE_HOLD  when the stance has lasted its threshold
//   STANCE_HOLD -> SWING        when the hold has lasted its threshold and no other leg swings
//
// The hold is what makes double support: a leg whose hold has expired waits (the paper's dashed
// box) until the other leg has landed, so a swing extended by the kick planner simply delays the
// other leg. With swing T_sw, stance T_st and hold T_h the regular gait has double-support phases
// of about T_st + T_h - T_sw each (a positive number when T_st + T_h > T_sw).
//
// Legs are updated one after the other in index order within a tick, each seeing the states the
// legs before it already took in that tick. This is the tie-break the algorithm needs when both
// holds expire together (only leg 0 lifts) and it keeps the update deterministic. Nothing here
// allocates.

#include <array>
#include <string>
#include <string_view>

namespace stoft::control {

inline constexpr int kLegCount = 2;  // 0 = left, 1 = right

enum class LegPhase { swing, stance, stance_hold };
std::string_view to_string(LegPhase phase);

// Contact as the controller assumes it: stance and stance-hold support the robot.
constexpr bool in_contact(LegPhase phase) { return phase != LegPhase::swing; }

struct GaitOptions {
  // Regular swing duration threshold (s). A swing may last longer (a kick extends it).
  double swing_duration = 0.30;
  // Stance duration threshold (s), counted from touchdown.
  double stance_duration = 0.30;
  // Stance-hold threshold (s). With the defaults each double support lasts about 0.05 s.
  double stance_hold_duration = 0.05;
  bool validate(std::string* why) const;
};

class LegStateMachine {
 public:
  LegStateMachine() = default;
  LegStateMachine(LegPhase phase, double elapsed) : phase_(phase), elapsed_(elapsed) {}

  LegPhase phase() const { return phase_; }
  // Time spent in the current phase (s).
  double elapsed() const { return elapsed_; }
  // Swing threshold of the current (or next) swing; a kick sets a longer one.
  double swing_threshold() const { return swing_threshold_; }
  void set_swing_threshold(double seconds) { swing_threshold_ = seconds; }

  // Advances time by dt and applies Algorithm 1 once. `kick_finished` is the algorithm's second
  // swing condition (always true while walking); `other_leg_swinging` its hold condition.
  // Returns true when the phase changed in this call.
  bool step(double dt, const GaitOptions& options, bool kick_finished, bool other_leg_swinging);

 private:
  LegPhase phase_ = LegPhase::stance;
  double elapsed_ = 0.0;
  double swing_threshold_ = GaitOptions{}.swing_duration;
};

// Contact flags of both legs at the knots of a prediction horizon.
template <int MaxKnots>
struct ContactSchedule {
  int knots = 0;
  std::array<std::array<bool, kLegCount>, MaxKnots> contact{};
};
inline constexpr int kMaxHorizon = 32;
using HorizonSchedule = ContactSchedule<kMaxHorizon>;

class Gait {
 public:
  // Standing: both legs in STANCE; the state machines only run while `walking` is set.
  explicit Gait(const GaitOptions& options = {});

  const GaitOptions& options() const { return options_; }
  // Resets to double support. `first_leg` starts in an expired STANCE_HOLD so it lifts at the
  // first walking tick. The other starts in STANCE as if it had landed half a double support
  // earlier: Algorithm 1 keeps whatever phase offset the legs start with (nothing in it pulls
  // the two double supports towards equal length), and this offset makes them equal, each
  // (T_st + T_h - T_sw) / 2.
  void reset(int first_leg = 0);

  // Starts or stops the state machines. Stopping lets a swinging leg finish its swing, then
  // both legs stay in support (a STANCE_HOLD that never expires while not walking). Starting
  // from double support resets the phases as reset() does.
  void set_walking(bool walking);
  bool walking() const { return walking_; }

  // A longer swing for `leg`'s next (or current) swing, e.g. the kick planner's duration.
  void set_swing_threshold(int leg, double seconds) { legs_[leg].set_swing_threshold(seconds); }
  // Algorithm 1's "kick football is finished" condition, per leg (true while walking).
  void set_kick_finished(int leg, bool finished) { kick_finished_[leg] = finished; }
  // The kick's lift-off: `leg` takes its STANCE_HOLD -> SWING transition now, with a swing
  // threshold of `swing_seconds`, provided both legs are in contact (false otherwise, and
  // nothing changes). Its hold condition (no other leg swinging) holds by that proviso; its
  // duration is the kick's weight shift, which the caller has waited for.
  bool lift(int leg, double swing_seconds);
  // The same lift `delay` seconds from now (counted by step(), so predict() sees it coming:
  // the MPC's horizon then holds the single support before it starts). Replaces any pending one.
  void schedule_lift(int leg, double delay, double swing_seconds);
  bool lift_pending() const { return pending_leg_ >= 0; }
  // The kick of `leg`'s current (or next) swing finishes `swing_time` after its lift-off:
  // Algorithm 1's "kick finished" condition, known ahead so that predict() sees the landing.
  void set_kick_finish_time(int leg, double swing_time) { kick_finish_time_[leg] = swing_time; }

  // Advances both legs by dt. Returns a bit mask of the legs whose phase changed.
  unsigned step(double dt);

  const LegStateMachine& leg(int i) const { return legs_[i]; }
  LegPhase phase(int i) const { return legs_[i].phase(); }
  bool contact(int i) const { return in_contact(legs_[i].phase()); }
  // Swing progress in [0, 1] of a swinging leg (0 otherwise).
  double swing_progress(int i) const;
  // Time left in a swinging leg's current swing (0 if not swinging or overdue).
  double swing_remaining(int i) const;

  // The contact flags the schedule will give at t0 + k * knot_dt, k = 0..knots-1 (knot 0 is
  // the current state), predicted by running copies of the state machines forward in steps of
  // `step_dt` with the present kick conditions. Deterministic and allocation-free.
  void predict(int knots, double knot_dt, double step_dt, HorizonSchedule* schedule) const;

 private:
  GaitOptions options_;
  std::array<LegStateMachine, kLegCount> legs_{};
  std::array<bool, kLegCount> kick_finished_{true, true};
  std::array<double, kLegCount> kick_finish_time_{0.0, 0.0};
  bool walking_ = false;
  int pending_leg_ = -1;
  double pending_delay_ = 0.0, pending_swing_ = 0.0;
};

}  // namespace stoft::control
