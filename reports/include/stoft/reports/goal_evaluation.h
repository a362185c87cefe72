#pragma once
// The goal's figures of `stoft frames evaluate`: each frame's goal detection against the frame
// set's truth. A goal counts as in view when at least half its frame's projected length is in
// the image (perception::goal_frame_in_view); a detection matches when its mouth centre lies
// within kGoalMatchRadius of the truth (horizontally). Over the matches: the centre's error,
// the goal line's heading error (modulo 180 deg: the detector puts the normal on the camera's
// side) and the aim-point error, the ground point a kick would be aimed at (the mouth's
// centre, and the points kGoalCornerInset inside each post, left and right as the camera
// sees them) from the detection against the same point of the true goal.

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "stoft/perception/camera.h"
#include "stoft/perception/goal_detector.h"
#include "stoft/sim/frame_set.h"

namespace stoft::reports {

inline constexpr double kGoalMatchRadius = 0.3;   // m
inline constexpr double kGoalCornerInset = 0.15;  // m, from a post's inner face
inline constexpr double kGoalHalfInView = 0.5;

class GoalTally {
 public:
  // Counts one frame; `file` names it in the misses.
  void count(const std::string& file, const sim::FrameTruth& truth, const perception::PinholeCamera& camera,
             const perception::GoalDetection& goal, const perception::GoalDetectorOptions& options);
  nlohmann::ordered_json json() const;
  // The figures, one per line, and the misses indented.
  std::string text() const;

  int in_view = 0, found = 0, wrong_place = 0;          // at least half in view
  int partly = 0, partly_found = 0, partly_wrong = 0;   // in the scene, less than half in view
  int without = 0, false_goals = 0;                     // no goal in the scene
  int seen_from_behind = 0;                             // in view, the camera behind the goal line
  std::vector<std::string> one_post;                    // matches from one post and the bar
  std::vector<double> centre_errors, heading_errors_deg, aim_centre_errors, aim_corner_errors;
  std::vector<double> near_aim_errors, far_aim_errors;  // the centre's, goal within / beyond 3 m
  std::vector<std::string> misses;
};

}  // namespace stoft::reports
