#pragma once
// Swing-foot references (paper section II-D) and the Raibert foothold.
//
// Two planners for a walking step from A (the foot at lift-off) through B to C (the foothold):
//  - stoft: the STOFT walking mode, a two-piece minimum-jerk MINCO trajectory whose interior
//    waypoint pins only the apex position B (no velocity pin), with A and C at rest. For regular
//    walking the paper fixes the swing duration by time normalization, so the durations are not
//    optimized here (each piece lasts half the swing); what remains of MINCO is one banded solve,
//    cheap enough to re-plan from the current reference state whenever the foothold moves.
//  - bezier: the baseline (as in the Hector biped): a cubic Bezier blend in x-y from A to C and
//    two cubic Bezier halves in z up to the apex and down, on normalized time.
// The foot orientation follows the geodesic R_init exp(s log(R_init^T R_end)), s = t / T.
//
// Everything is in the world frame. Nothing allocates after construction.

#include <string>
#include <string_view>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "stoft/planners/minco.h"

namespace stoft::control {

enum class SwingPlanner { stoft, bezier };
std::string_view to_string(SwingPlanner planner);
std::optional<SwingPlanner> swing_planner_from_string(std::string_view name);

struct SwingReference {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();  // world frame
};

class SwingTrajectory {
 public:
  explicit SwingTrajectory(SwingPlanner planner = SwingPlanner::stoft);

  SwingPlanner planner() const { return planner_; }
  // Starts a swing of `duration` from the foot's pose at lift-off to `foothold`, with the apex
  // `height` above the higher of the two ends.
  void start(const Eigen::Vector3d& p0, const Eigen::Matrix3d& R0, const Eigen::Vector3d& foothold,
             const Eigen::Matrix3d& R_end, double duration, double height);
  // Moves the target while swinging (time t since lift-off). The stoft planner re-plans from its
  // own reference state at t, so the reference stays smooth (C2); it stops moving the foothold in
  // the last `freeze` seconds.
  void retarget(const Eigen::Vector3d& foothold, const Eigen::Matrix3d& R_end, double t);
  SwingReference sample(double t) const;

  double duration() const { return duration_; }
  const Eigen::Vector3d& foothold() const { return p1_; }

  static constexpr double kFreeze = 0.05;  // s before touchdown

 private:
  void plan_stoft(double t);
  SwingPlanner planner_;
  Eigen::Vector3d p0_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d p1_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R0_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R1_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d rotation_ = Eigen::Vector3d::Zero();  // log(R0^T R1)
  double duration_ = 0.3;
  double apex_z_ = 0.0;
  // STOFT walking swing: through the apex (two pieces) until shortly before the apex time, then
  // one piece to the foothold.
  // Minco::setup copies its pin list: kept here so that re-planning allocates nothing.
  std::vector<planners::Pin> pins_apex_{planners::Pin::position};
  std::vector<planners::Pin> pins_none_;
  planners::Minco through_apex_;
  planners::Minco to_foothold_;
  Eigen::Matrix3Xd q_, w_, alpha_, q0_, w0_, alpha0_;
  Eigen::VectorXd T2_, T1_;
  bool two_pieces_ = true;
  double plan_t0_ = 0.0;  // time of the current plan's head
};

struct FootholdOptions {
  // k_f of the paper's rule p_hold = p + v dt / 2 + k_f (v - v_des) (s). The feedback term is
  // the capture-point-style correction; sqrt(h / g) ~ 0.27 s is its capture-point value, less
  // gives softer steps.
  double raibert_gain = 0.12;
  // Largest horizontal distance of a foothold from its hip's neutral point (m).
  double max_step = 0.30;
  // Smallest lateral distance of a foothold from the base centre line on its own side (m),
  // so that sideways steps never cross the feet.
  double min_lateral = 0.06;
  bool validate(std::string* why) const;
};

// The paper's Raibert rule (section II-D) in the world frame for one leg:
//   p_hold = p_hip + v T_c / 2 + k_f (v - v_des)
// with p_hip the hip's ground projection at touchdown, v the measured base velocity, v_des the
// desired one (both horizontal, world) and T_c the time the leg will be in contact. The paper
// names dt "the gait cycle period"; the neutral point of Raibert's rule is half the contact
// time, which is what is used. The result is clipped to max_step about p_hip and kept on the
// leg's side (`side` = +1 left, -1 right) of the base centre line through `base` with heading
// `yaw`. z is left to the caller (flat ground: the foot's standing height).
Eigen::Vector3d raibert_foothold(const FootholdOptions& options, const Eigen::Vector3d& p_hip,
                                 const Eigen::Vector3d& base, double yaw, double side,
                                 const Eigen::Vector3d& v, const Eigen::Vector3d& v_des,
                                 double contact_time);

}  // namespace stoft::control
