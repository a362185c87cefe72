#include "stoft/sim/robot_kick_experiments.h"

#include <cmath>

namespace stoft::sim {

std::vector<RobotKickExperiment> robot_kick_experiments() {
  constexpr double kDegree = M_PI / 180.0;
  // The paper's planner limits (a_max = 15 m/s^2) give a 3.5 m/s toe kick a swing of about
  // 1.5 s, which the robot's line foot holds only barely; its hardware kick (3 m/s in 0.59 s)
  // cannot be planned under them at any time weight. The fast kicks therefore plan with
  // a_max = 30 m/s^2 and a stiffer time weight, which the leg's swing tracking follows.
  constexpr double kFastAMax = 30.0;
  constexpr double kFastRho = 1e6;
  std::vector<RobotKickExperiment> out;

  RobotKickExperiment toe;
  toe.name = "toe";
  toe.title = "Toe kick: ball 0.3 m ahead, 3.5 m/s at impact";
  toe.paper = "Fig. 3, first rows: the ball 0.3 m ahead struck at 3.5 m/s; the foot decelerates "
              "after the hit and the body's velocity is disturbed briefly, then restored.";
  toe.reading = "0.3 m ahead: the ball's centre ahead of the kicking hip (as the floating-foot lab "
                "places it); a_max 30 m/s^2, rho 1e6 (see the hardware-like kick).";
  toe.angle_deg = 0.0;
  toe.config.impact_speed = 3.5;
  toe.config.chain.ball_ahead = 0.3;
  toe.config.chain.a_max = kFastAMax;
  toe.config.chain.rho = kFastRho;
  toe.config.style = planners::KickStyle::toe;
  out.push_back(toe);

  RobotKickExperiment inside;
  inside.name = "inside";
  inside.title = "Inside-foot kick: ball to the front-left, 2.4 m/s at impact";
  inside.paper = "Fig. 3, last rows: the inside-foot kick towards the front-left at 2.4 m/s; the "
                 "foot's roll is free, its yaw is controlled, the hit deflects the yaw and the "
                 "foot catches up with its reference.";
  inside.reading = "Front-left: a goal 3 m away, 60 degrees left of the heading, the right foot's "
                   "inside; the robot's default limits (a_max 15 m/s^2, rho 5e4).";
  inside.angle_deg = 60.0;
  inside.config.impact_speed = 2.4;
  inside.config.style = planners::KickStyle::inside;
  out.push_back(inside);

  RobotKickExperiment hardware;
  hardware.name = "hardware";
  hardware.title = "Hardware-like kick: 3 m/s at a ball 0.2 m ahead, a swing of about 0.6 s";
  hardware.paper = "Fig. 6: a 3 m/s kick at a ball 0.2 m ahead of the robot; the kick lasts 0.59 s "
                   "while the stance leg's phase is extended to wait for it.";
  hardware.reading = "0.2 m ahead: the ball's centre 0.2 m ahead of the resting toe (0.33 m ahead "
                     "of the hip; 0.2 m from the hip would put the ball inside the resting foot); "
                     "a_max 30 m/s^2 and rho 1e6, which plan a swing of about 0.6 s.";
  hardware.angle_deg = 0.0;
  hardware.config.impact_speed = 3.0;
  hardware.config.chain.ball_ahead = 0.33;
  hardware.config.chain.a_max = kFastAMax;
  hardware.config.chain.rho = kFastRho;
  hardware.config.style = planners::KickStyle::toe;
  out.push_back(hardware);

  for (RobotKickExperiment& e : out) e.config.kick.angle = e.angle_deg * kDegree;
  return out;
}

}  // namespace stoft::sim
