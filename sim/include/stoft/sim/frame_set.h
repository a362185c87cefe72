#pragma once
// Rendered frames of the lab's head camera with their truth, for measuring the ball detector
// and localization (`stoft frames generate`). Frame i is a pure function of (options, i):
// its scene is drawn from derive_seed(seed, {i}): the head's pan, the ball at a horizontal
// distance from the camera in [min_distance, max_distance] somewhere in view (or, for some
// frames, no ball in view at all), a goal in view for most, the kicking foot, a dark leg or
// the goal in front of the ball for some (occlusion), white field lines on the grass for some
// (false-positive bait), the sun's and the headlight's strength and direction, and the
// camera's blur, motion blur and noise (ImageEffects, applied by whoever reads the frame, so
// the stored PNG stays compressible).
//
// The ball's visible fraction is measured by casting rays from the camera through its
// apparent disc (mj_ray): the share that reaches the ball first (the translucent net does not
// count as a blocker) and lands inside the image.

#include <cstdint>
#include <string>

#include <Eigen/Geometry>

#include "stoft/perception/image.h"
#include "stoft/planners/ball.h"

namespace stoft::sim {

struct FrameSetOptions {
  std::uint64_t seed = 1;
  double min_distance = 0.3;  // ball, horizontal from the camera (m)
  double max_distance = 4.0;
  double no_ball_fraction = 0.12;
  double occluder_fraction = 0.3;
  double line_fraction = 0.4;
  double goal_fraction = 0.7;
  bool validate(std::string* why) const;
};

struct FrameTruth {
  int index = 0;
  bool ball_in_view = false;      // placed in front of the camera
  double visible_fraction = 0.0;  // of its disc (0 without a ball)
  Eigen::Vector3d ball = Eigen::Vector3d::Zero();  // centre, world (m)
  double distance = 0.0;           // horizontal, camera to ball (m)
  Eigen::Isometry3d camera = Eigen::Isometry3d::Identity();  // camera body pose, world
  bool goal_in_scene = false;
  planners::Goal goal;
  std::string occluder;            // none, foot, leg, goal
  bool lines = false;
  perception::ImageEffects effects;
  std::uint64_t effects_seed = 0;
};

// Renders frame `index` (clean: no effects) and its truth. False with *why when rendering
// is not available.
bool render_frame(const FrameSetOptions& options, int index, perception::RgbImage* image,
                  FrameTruth* truth, std::string* why);

}  // namespace stoft::sim
