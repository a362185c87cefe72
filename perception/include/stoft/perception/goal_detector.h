#pragma once
// Goal detection for aiming: the opaque white frame of two posts and a bar standing on the
// ground, found in the image and placed on the ground through the camera's pose.
//
// Posts are world-vertical, so each projects onto an image line through the vertical
// vanishing point, and every point of a post shares one azimuth (the horizontal bearing of
// its ray from the camera). The detector scans the opaque-white mask (low saturation,
// bright: posts, bar, lines, the ball; the translucent net over the grass stays out) along
// such lines, one per small step of azimuth. A run of white on a scan line is a post's when
// its lower end (the foot, where the post meets the grass) back-projected onto the ground
// puts a post of the known height exactly as tall as the run. Neighbouring scan lines with
// such runs at one distance, as wide together as a post at that distance, are a post. Two
// posts the known spacing apart with white along the projected bar between their tops are the
// goal; one post with white along a bar leaving its top is the goal too, the bar's image
// line fixing the goal line's direction. Posts' axes lie a post radius behind the feet seen.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "stoft/perception/camera.h"
#include "stoft/perception/image.h"

namespace stoft::perception {

struct GoalDetectorOptions {
  double post_radius = 0.03;     // m (the lab's goal: posts and bar)
  double expected_width = 0.9;   // mouth width between the posts' inner faces (m)
  double goal_height = 0.6;      // mouth height under the bar (m); posts stand this + 2 radii
  double width_tolerance = 0.15;  // accepted relative error of the measured width
  // Opaque white: value (max channel) at least min_value and saturation (max - min) / max at
  // most max_saturation, on the image smoothed over 3x3 pixels. The net over the grass has
  // saturation ~0.2, the grass ~0.55; posts ~0, and as dark as value 40 in the shade.
  int min_value = 35;
  double max_saturation = 0.09;
  int min_height_px = 8;  // a post's run on its scan line at least this long (px)
  // At least this share of a post's projected length, from its foot to its top, on white.
  double min_post_coverage = 0.8;
  double scan_step_px = 0.7;  // azimuth step between scan lines, in pixels at the focal length
  int max_gap_px = 2;  // a post cut by the image's bottom: its white run from the edge bridges gaps this long (px)
  // The bar: at least this fraction of its projected samples in the image on white, and at
  // least min_bar_px pixels of it in the image.
  double min_bar_coverage = 0.7;
  double min_bar_px = 12.0;
  double max_range = 8.0;     // farthest post accepted (m, horizontal from the camera)
  bool single_post = true;    // accept one post with its bar (the other out of the image)
  bool validate(std::string* why) const;
};

struct GoalDetection {
  bool found = false;
  int posts = 0;  // posts seen: 2, or 1 (the other placed by the bar's direction)
  Eigen::Vector3d left_post = Eigen::Vector3d::Zero();   // post axes on the ground (world)
  Eigen::Vector3d right_post = Eigen::Vector3d::Zero();  // left/right as seen from the camera
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();      // mouth centre, ground level
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();     // horizontal, towards the camera's side
  double width = 0.0;       // between the inner faces (m); the expected width for one post
  double confidence = 0.0;  // the bar's coverage times the posts' agreement, in [0, 1]
  Eigen::Vector2d left_foot_px = Eigen::Vector2d::Zero();   // feet seen (pixels); a post
  Eigen::Vector2d right_foot_px = Eigen::Vector2d::Zero();  // not seen keeps its projection
};

// The goal in `image` seen by `camera`. False with *why on bad input (the image, the
// options); true otherwise (found says whether a goal was seen).
bool detect_goal(const ImageView& image, const PinholeCamera& camera, const GoalDetectorOptions& options,
                 GoalDetection* out, std::string* why = nullptr);

// How much of a goal the camera sees: the fraction of its frame's projected length (both
// posts' axes from the ground to their tops, and the bar between them) that falls inside
// the image. A part behind the camera counts as outside, at the in-front part's mean pixels
// per metre; 0 when none is in front. `normal` is horizontal, unit; the frame's size comes
// from the options.
double goal_frame_in_view(const PinholeCamera& camera, const Eigen::Vector3d& centre, const Eigen::Vector3d& normal,
                          const GoalDetectorOptions& options);

}  // namespace stoft::perception
