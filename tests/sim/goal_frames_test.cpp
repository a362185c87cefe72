// The goal detector on committed frames of datasets/frames-400 (MuJoCo renders with the
// blur and noise each frame's row applies): the goal's mouth centre and heading against the
// frame's truth, and no goal where there is none.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "stoft/model/camera.h"
#include "stoft/perception/goal_detector.h"
#include "stoft/reports/frame_io.h"
#include "stoft/reports/goal_evaluation.h"

using namespace stoft;

namespace {

struct Loaded {
  reports::FrameRow row;
  perception::RgbImage image;
  perception::PinholeCamera camera;
};

std::vector<Loaded> load(const std::vector<std::string>& files) {
  const std::string dir = std::string(STOFT_SOURCE_DIR) + "/datasets/frames-400";
  std::vector<reports::FrameRow> rows;
  std::string why;
  EXPECT_TRUE(reports::read_frame_csv(dir + "/frames.csv", &rows, &why)) << why;
  std::vector<Loaded> out;
  for (const reports::FrameRow& row : rows) {
    if (std::find(files.begin(), files.end(), row.file) == files.end()) continue;
    Loaded l;
    l.row = row;
    EXPECT_TRUE(perception::read_png(dir + "/" + row.file, &l.image, &why)) << why;
    perception::apply_effects(row.truth.effects, row.truth.effects_seed, &l.image);
    l.camera = perception::PinholeCamera(model::find_camera("head")->intrinsics, row.truth.camera);
    out.push_back(std::move(l));
  }
  EXPECT_EQ(out.size(), files.size());
  return out;
}

}  // namespace

TEST(GoalFrames, GoalsInViewAreFoundWhereTheyStand) {
  // Near and far (1.9 to 5 m), facing the camera or turned, both posts in view or one.
  for (const Loaded& f : load({"frame-0001.png", "frame-0003.png", "frame-0026.png", "frame-0214.png", "frame-0011.png", "frame-0155.png",
                              "frame-0324.png"})) {
    const sim::FrameTruth& t = f.row.truth;
    ASSERT_TRUE(t.goal_in_scene) << f.row.file;
    ASSERT_GE(perception::goal_frame_in_view(f.camera, t.goal.centre, t.goal.normal, {}), 0.5) << f.row.file;
    perception::GoalDetection g;
    std::string why;
    ASSERT_TRUE(perception::detect_goal(f.image.view(), f.camera, {}, &g, &why)) << why;
    ASSERT_TRUE(g.found) << f.row.file;
    const double distance = (t.goal.centre - f.camera.position()).head<2>().norm();
    // A pixel of a foot at distance D moves it D^2 / (f h) along the view (h = 1.4 m): 2 cm at
    // 3 m; a few pixels' worth.
    EXPECT_LT((g.centre - t.goal.centre).head<2>().norm(), 0.02 + 0.01 * distance * distance) << f.row.file;
    // The goal line's direction (the detector's normal faces the camera).
    const double heading = std::acos(std::min(1.0, std::abs(g.normal.head<2>().dot(t.goal.normal.head<2>()))));
    EXPECT_LT(heading, 4.0 * M_PI / 180.0) << f.row.file;
    EXPECT_NEAR(g.width, 0.9, 0.9 * 0.15) << f.row.file;
    // 0324's far post is out of the image: the bar leaving the near post's top places it.
    if (f.row.file == "frame-0324.png") {
      EXPECT_EQ(g.posts, 1);
    }
  }
}

TEST(GoalFrames, NoGoalIsFoundWhereThereIsNone) {
  // 0118 and 0137 hold long white lines and a ball near the feet (what posts and a bar are
  // made of); 0000 a leg.
  for (const Loaded& f : load({"frame-0000.png", "frame-0118.png", "frame-0137.png"})) {
    ASSERT_FALSE(f.row.truth.goal_in_scene) << f.row.file;
    perception::GoalDetection g;
    ASSERT_TRUE(perception::detect_goal(f.image.view(), f.camera, {}, &g));
    EXPECT_FALSE(g.found) << f.row.file << " at " << g.centre.transpose();
  }
}

// The evaluation's goal figures from made-up detections with known errors: a goal 3 m ahead of
// a level camera (wholly in view), one detected 0.1 m too far, one turned 10 deg about its
// centre; a goal behind the camera (not in view); a false goal on a frame without one.
TEST(GoalFrames, TheTallyMeasuresWhatTheDetectionsGotWrong) {
  const perception::PinholeCamera camera(model::CameraIntrinsics{},
                                         perception::look_pose(Eigen::Vector3d(0.0, 0.0, 0.33), 0.0, 0.0));
  sim::FrameTruth t;
  t.goal_in_scene = true;
  t.goal.centre = Eigen::Vector3d(3.0, 0.0, 0.0);
  t.goal.normal = -Eigen::Vector3d::UnitX();
  t.occluder = "none";
  const perception::GoalDetectorOptions o;
  perception::GoalDetection far;
  far.found = true;
  far.posts = 2;
  far.centre = Eigen::Vector3d(3.1, 0.0, 0.0);
  far.normal = -Eigen::Vector3d::UnitX();
  perception::GoalDetection turned = far;
  turned.centre = t.goal.centre;
  const double a = 10.0 * M_PI / 180.0;
  turned.normal = Eigen::Vector3d(-std::cos(a), std::sin(a), 0.0);
  reports::GoalTally tally;
  tally.count("far", t, camera, far, o);
  tally.count("turned", t, camera, turned, o);
  sim::FrameTruth behind = t;
  behind.goal.centre = Eigen::Vector3d(-3.0, 0.0, 0.0);
  tally.count("behind", behind, camera, perception::GoalDetection{}, o);
  sim::FrameTruth none;
  tally.count("none", none, camera, far, o);
  EXPECT_EQ(tally.in_view, 2);
  EXPECT_EQ(tally.found, 2);
  EXPECT_EQ(tally.partly, 1);
  EXPECT_EQ(tally.without, 1);
  EXPECT_EQ(tally.false_goals, 1);
  ASSERT_EQ(tally.centre_errors.size(), 2U);
  EXPECT_NEAR(tally.centre_errors[0], 0.1, 1e-12);
  EXPECT_NEAR(tally.centre_errors[1], 0.0, 1e-12);
  EXPECT_NEAR(tally.heading_errors_deg[0], 0.0, 1e-9);
  EXPECT_NEAR(tally.heading_errors_deg[1], 10.0, 1e-9);
  // The points 0.3 m either side of the centre: 0.1 m off with the shift; on the turned goal a
  // chord of the 10 deg turn, 2 * 0.3 * sin(5 deg).
  ASSERT_EQ(tally.aim_corner_errors.size(), 4U);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(tally.aim_corner_errors[i], 0.1, 1e-12);
  for (int i = 2; i < 4; ++i) EXPECT_NEAR(tally.aim_corner_errors[i], 0.6 * std::sin(a / 2.0), 1e-12);
  EXPECT_EQ(tally.json()["false_goals_without_goal"], 1);
}
