#pragma once
// Drawing over a camera frame: the detected ball's circle, the goal's posts, and world-frame
// paths (the predicted ball path, the planned foot path) projected through the camera.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "stoft/perception/ball_detector.h"
#include "stoft/perception/camera.h"
#include "stoft/perception/goal_detector.h"
#include "stoft/perception/image.h"

namespace stoft::perception {

struct Colour {
  std::uint8_t r = 255, g = 255, b = 255;
};

void draw_ball(const BallDetection& ball, RgbImage* image);
void draw_goal(const GoalDetection& goal, const PinholeCamera& camera, RgbImage* image);
// A world polyline through the camera (segments behind the camera are skipped).
void draw_path(const std::vector<Eigen::Vector3d>& path, const PinholeCamera& camera, Colour colour,
               int thickness, RgbImage* image);
void draw_marker(const Eigen::Vector3d& point, const PinholeCamera& camera, Colour colour, RgbImage* image);
void draw_text(const std::string& text, int x, int y, Colour colour, RgbImage* image);

}  // namespace stoft::perception
