#pragma once
// The paper's kick experiments on the whole robot (section IV and Figs. 3 and 6), as robot kick
// episodes (sim/robot_kick.h): the settings each names, and what we read into it where the
// paper is vague.

#include <string>
#include <vector>

#include "stoft/sim/robot_kick.h"

namespace stoft::sim {

struct RobotKickExperiment {
  std::string name;     // file stem: toe, inside, hardware
  std::string title;    // one line
  std::string paper;    // what the paper reports for it
  std::string reading;  // the choices made where the paper does not say
  double angle_deg = 0.0;
  RobotKickConfig config;
};

// The toe kick (ball 0.3 m ahead, 3.5 m/s at impact), the inside-foot kick (ball to the
// front-left, 2.4 m/s) and the hardware-like kick (3 m/s at a ball 0.2 m ahead, a swing of
// about 0.6 s), each from standing with the truth estimator and seed 1.
std::vector<RobotKickExperiment> robot_kick_experiments();

}  // namespace stoft::sim
