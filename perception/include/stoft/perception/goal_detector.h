#pragma once
// Goal detection for aiming: the white frame of two posts and a bar standing on the ground.
// The frame is the largest thin region of the candidate mask (BallDetector::last_mask: low
// saturation, bright) that is not the ball; each post's foot is the lowest point of the
// region near its left and right ends. A foot's pixel back-projected onto the ground plane
// is the post's front edge (the side facing the camera); the post's axis lies one post radius
// further along the viewing direction. The goal's centre is the middle of the two axes, its
// normal the horizontal perpendicular pointing to the camera's side, its width the axes'
// distance less one post diameter.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "stoft/perception/ball_detector.h"
#include "stoft/perception/camera.h"

namespace stoft::perception {

struct GoalDetectorOptions {
  double post_radius = 0.03;     // m (the lab's goal)
  double expected_width = 0.9;   // mouth width (m)
  double width_tolerance = 0.25;  // accepted relative error of the measured width
  int min_height_px = 8;          // the frame's bounding box at least this tall
  double end_fraction = 0.15;     // columns at each end searched for a post's foot
  bool validate(std::string* why) const;
};

struct GoalDetection {
  bool found = false;
  Eigen::Vector3d left_post = Eigen::Vector3d::Zero();   // post axes on the ground (world)
  Eigen::Vector3d right_post = Eigen::Vector3d::Zero();  // left/right as seen from the camera
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();      // mouth centre, ground level
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();     // horizontal, towards the field
  double width = 0.0;
  double confidence = 0.0;
  Eigen::Vector2d left_foot_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d right_foot_px = Eigen::Vector2d::Zero();
};

// `mask` is width * height bytes (0 or 255) of the candidate pixels; `ball` (if found) is
// left out. False with *why on bad input; true otherwise (found says whether a goal was seen).
bool detect_goal(const std::vector<std::uint8_t>& mask, const PinholeCamera& camera,
                 const BallDetection& ball, const GoalDetectorOptions& options, GoalDetection* out,
                 std::string* why = nullptr);

}  // namespace stoft::perception
