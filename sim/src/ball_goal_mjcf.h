#pragma once
// The MJCF of the ball, the goal and the ball's contacts, shared by the floating-foot lab's
// scene (scene.cpp) and the whole robot's (robot_kick.cpp). Internal header.

#include <string>
#include <vector>

#include "stoft/sim/scene.h"

namespace stoft::sim::mjcf {

// The ball's free body at s.ball_centre; `look` is its geom's appearance attribute
// (material="..." or rgba="...").
std::string ball_body(const SceneSpec& s, const std::string& look);

// The goal's body (posts and bar in its own frame: x into the goal, y along the goal line);
// `net` adds the net's boxes, drawn and never touched.
std::string goal_body(const SceneSpec& s, bool net);

// The ball's contact pairs: with `ground` (sliding, torsional and rolling friction, condim 6;
// NOTES.md: condim 3 never slows a rolling ball), with each of `strikers` and with the goal's
// posts and bar, each with its restitution.
std::string ball_contacts(const SceneSpec& s, const std::string& ground,
                          const std::vector<std::string>& strikers);

}  // namespace stoft::sim::mjcf
