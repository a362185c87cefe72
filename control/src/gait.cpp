#include "stoft/control/gait.h"

#include <algorithm>
#include <cmath>

namespace stoft::control {

std::string_view to_string(LegPhase phase) {
  switch (phase) {
    case LegPhase::swing: return "swing";
    case LegPhase::stance: return "stance";
    case LegPhase::stance_hold: return "stance_hold";
  }
  return "unknown";
}

bool GaitOptions::validate(std::string* why) const {
  auto fail = [why](const char* message) {
    if (why) *why = message;
    return false;
  };
  if (!std::isfinite(swing_duration) || swing_duration <= 0.0 || swing_duration > 5.0) {
    return fail("gait.swing_duration: must be in (0, 5] s");
  }
  if (!std::isfinite(stance_duration) || stance_duration <= 0.0 || stance_duration > 5.0) {
    return fail("gait.stance_duration: must be in (0, 5] s");
  }
  if (!std::isfinite(stance_hold_duration) || stance_hold_duration < 0.0 ||
      stance_hold_duration > 5.0) {
    return fail("gait.stance_hold_duration: must be in [0, 5] s");
  }
  return true;
}

bool LegStateMachine::step(double dt, const GaitOptions& options, bool kick_finished,
                           bool other_leg_swinging) {
  elapsed_ += dt;
  // A tiny slack so that thresholds that are whole multiples of dt fire on the tick they are
  // reached instead of one tick late through rounding of the accumulated time.
  constexpr double kSlack = 1e-9;
  switch (phase_) {
    case LegPhase::swing:
      if (elapsed_ + kSlack >= swing_threshold_ && kick_finished) {
        phase_ = LegPhase::stance;
        elapsed_ = 0.0;
        // A kick's extended threshold applies to one swing only.
        swing_threshold_ = options.swing_duration;
        return true;
      }
      return false;
    case LegPhase::stance:
      if (elapsed_ + kSlack >= options.stance_duration) {
        phase_ = LegPhase::stance_hold;
        elapsed_ = 0.0;
        return true;
      }
      return false;
    case LegPhase::stance_hold:
      if (elapsed_ + kSlack >= options.stance_hold_duration && !other_leg_swinging) {
        phase_ = LegPhase::swing;
        elapsed_ = 0.0;
        return true;
      }
      return false;
  }
  return false;
}

Gait::Gait(const GaitOptions& options) : options_(options) { reset(0); }

void Gait::reset(int first_leg) {
  for (int i = 0; i < kLegCount; ++i) {
    const double half_support = 0.5 * std::max(0.0, options_.stance_duration +
                                                          options_.stance_hold_duration -
                                                          options_.swing_duration);
    legs_[i] = i == first_leg
                   ? LegStateMachine(LegPhase::stance_hold, options_.stance_hold_duration)
                   : LegStateMachine(LegPhase::stance,
                                     std::min(half_support, 0.999 * options_.stance_duration));
    legs_[i].set_swing_threshold(options_.swing_duration);
    kick_finished_[i] = true;
    kick_finish_time_[i] = 0.0;
  }
  pending_leg_ = -1;
}

void Gait::set_walking(bool walking) {
  bool supported = true;
  for (const LegStateMachine& leg : legs_) supported = supported && in_contact(leg.phase());
  if (walking && !walking_ && supported) reset(0);
  walking_ = walking;
}

void Gait::schedule_lift(int leg, double delay, double swing_seconds) {
  pending_leg_ = leg;
  pending_delay_ = delay;
  pending_swing_ = swing_seconds;
}

unsigned Gait::step(double dt) {
  unsigned changed = 0;
  if (pending_leg_ >= 0) {
    pending_delay_ -= dt;
    if (pending_delay_ <= 1e-9) {
      const int leg = pending_leg_;
      pending_leg_ = -1;
      if (lift(leg, pending_swing_)) {
        changed |= 1u << leg;
        return changed;
      }
    }
  }
  for (int i = 0; i < kLegCount; ++i) {
    bool other_swinging = false;
    for (int j = 0; j < kLegCount; ++j) {
      if (j != i && legs_[j].phase() == LegPhase::swing) other_swinging = true;
    }
    // Not walking: a hold never ends, so the robot settles into double support.
    const bool blocked = !walking_ && legs_[i].phase() == LegPhase::stance_hold;
    const bool finished = kick_finished_[i] && legs_[i].elapsed() + dt >= kick_finish_time_[i] - 1e-9;
    if (legs_[i].step(dt, options_, finished, other_swinging || blocked)) {
      changed |= 1u << i;
      if (legs_[i].phase() == LegPhase::stance) kick_finish_time_[i] = 0.0;
    }
  }
  return changed;
}

bool Gait::lift(int leg, double swing_seconds) {
  for (const LegStateMachine& l : legs_) {
    if (!in_contact(l.phase())) return false;
  }
  LegStateMachine& l = legs_[leg];
  l = LegStateMachine(LegPhase::swing, 0.0);
  pending_leg_ = -1;
  l.set_swing_threshold(swing_seconds);
  return true;
}

double Gait::swing_progress(int i) const {
  const LegStateMachine& leg = legs_[i];
  if (leg.phase() != LegPhase::swing) return 0.0;
  return std::clamp(leg.elapsed() / leg.swing_threshold(), 0.0, 1.0);
}

double Gait::swing_remaining(int i) const {
  const LegStateMachine& leg = legs_[i];
  if (leg.phase() != LegPhase::swing) return 0.0;
  return std::max(0.0, leg.swing_threshold() - leg.elapsed());
}

void Gait::predict(int knots, double knot_dt, double step_dt, HorizonSchedule* schedule) const {
  knots = std::clamp(knots, 0, kMaxHorizon);
  schedule->knots = knots;
  Gait copy = *this;
  const int steps_per_knot = std::max(1, static_cast<int>(std::lround(knot_dt / step_dt)));
  for (int k = 0; k < knots; ++k) {
    for (int i = 0; i < kLegCount; ++i) schedule->contact[k][i] = copy.contact(i);
    for (int s = 0; s < steps_per_knot; ++s) copy.step(step_dt);
  }
}

}  // namespace stoft::control
