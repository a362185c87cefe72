// The goal detector's geometry: how much of a goal a camera sees (against projections worked
// by hand) and its refusals. The detector on rendered frames is tested in tests/sim/.

#include <gtest/gtest.h>

#include <cmath>

#include "stoft/perception/goal_detector.h"

using namespace stoft::perception;

namespace {

// A level camera at (0, 0, 0.33) looking along +x: a point (x, y, z) projects to
// u = cx - f y / x, v = cy - f (z - 0.33) / x, so every piece of a goal facing it at depth x
// projects f / x pixels per metre.
PinholeCamera level_camera() {
  return PinholeCamera(stoft::model::CameraIntrinsics{}, look_pose(Eigen::Vector3d(0.0, 0.0, 0.33), 0.0, 0.0));
}

}  // namespace

TEST(GoalFrameInView, AWholeGoalAheadIsInView) {
  const PinholeCamera camera = level_camera();
  // Posts at y = +-0.48 project 46 px either side of the centre at 3 m: well inside.
  EXPECT_NEAR(goal_frame_in_view(camera, Eigen::Vector3d(3.0, 0.0, 0.0), -Eigen::Vector3d::UnitX(), GoalDetectorOptions{}),
              1.0, 1e-12);
}

TEST(GoalFrameInView, TheImageEdgeThroughTheMouthsCentreLeavesHalf) {
  const PinholeCamera camera = level_camera();
  // The image's left edge (u = -0.5) meets depth 3 m at y = (cx + 0.5) 3 / f: a goal centred
  // there has its left post (0.66 m) and the left half of its bar (0.48 m) outside, its right
  // post and right half inside; at one depth, lengths in pixels are in proportion to metres:
  // (0.66 + 0.48) / (2 * 0.66 + 0.96) = 0.5.
  const double y = (camera.principal_point().x() + 0.5) * 3.0 / camera.focal();
  const double seen = goal_frame_in_view(camera, Eigen::Vector3d(3.0, y, 0.0), -Eigen::Vector3d::UnitX(),
                                         GoalDetectorOptions{});
  EXPECT_NEAR(seen, 0.5, 0.011);  // one sample in 100 per piece
  // The goal 0.24 m further right: the left post and 0.24 m of the bar outside, the right
  // post and 0.72 m of the bar inside.
  const double y2 = y - 0.24;
  EXPECT_NEAR(goal_frame_in_view(camera, Eigen::Vector3d(3.0, y2, 0.0), -Eigen::Vector3d::UnitX(), GoalDetectorOptions{}),
              (0.66 + 0.72) / 2.28, 0.011);
}

TEST(GoalFrameInView, AGoalBehindTheCameraIsNotInView) {
  const PinholeCamera camera = level_camera();
  EXPECT_EQ(goal_frame_in_view(camera, Eigen::Vector3d(-3.0, 0.0, 0.0), Eigen::Vector3d::UnitX(), GoalDetectorOptions{}),
            0.0);
  // Level with the camera along its view, the near post ahead (0.48 m, spanning +-34.5 deg of
  // the 40 deg half-field) and the far one behind it: the near post and the bar's front half
  // are in view; the part behind counts at the front part's pixels per metre, so under half.
  const double seen =
      goal_frame_in_view(camera, Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d::UnitY(), GoalDetectorOptions{});
  EXPECT_GT(seen, 0.0);
  EXPECT_LT(seen, 0.5);
}

TEST(GoalDetector, BadInputIsRefusedNamingTheField) {
  const PinholeCamera camera = level_camera();
  GoalDetection g;
  std::string why;
  EXPECT_FALSE(detect_goal(ImageView{}, camera, GoalDetectorOptions{}, &g, &why));
  EXPECT_NE(why.find("image"), std::string::npos);
  RgbImage small;
  small.width = 320;
  small.height = 240;
  small.rgb.assign(320 * 240 * 3, 0);
  EXPECT_FALSE(detect_goal(small.view(), camera, GoalDetectorOptions{}, &g, &why));
  EXPECT_NE(why.find("does not match"), std::string::npos);
  GoalDetectorOptions o;
  o.min_post_coverage = 0.0;
  RgbImage black;
  black.width = 640;
  black.height = 480;
  black.rgb.assign(640 * 480 * 3, 0);
  EXPECT_FALSE(detect_goal(black.view(), camera, o, &g, &why));
  EXPECT_NE(why.find("min_post_coverage"), std::string::npos);
  // A black frame has no goal.
  ASSERT_TRUE(detect_goal(black.view(), camera, GoalDetectorOptions{}, &g, &why)) << why;
  EXPECT_FALSE(g.found);
}
