// The ball detector on committed frames of datasets/frames-400 that its earlier thresholds
// missed: dim balls whose shaded side fell under the old value bound (the fitted circle shrank and
// the size cue disagreed), far balls seen through the goal's net or beside a post (parts whose
// ring is partly white), a ball whose middle a leg hides (a thin crescent). And frames without a
// ball where a goal corner comes closest to passing.

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "stoft/model/camera.h"
#include "stoft/perception/ball_detector.h"
#include "stoft/perception/camera.h"
#include "stoft/perception/image.h"
#include "stoft/reports/frame_io.h"

namespace stoft::sim {
namespace {

const std::string kDir = std::string(STOFT_SOURCE_DIR) + "/datasets/frames-400";

// The committed frames named `files`, with their effects applied as the camera delivered them.
std::vector<std::pair<reports::FrameRow, perception::RgbImage>> frames(const std::vector<std::string>& files) {
  std::vector<reports::FrameRow> rows;
  std::string why;
  EXPECT_TRUE(reports::read_frame_csv(kDir + "/frames.csv", &rows, &why)) << why;
  std::vector<std::pair<reports::FrameRow, perception::RgbImage>> out;
  for (const reports::FrameRow& row : rows) {
    if (std::find(files.begin(), files.end(), row.file) == files.end()) continue;
    perception::RgbImage image;
    EXPECT_TRUE(perception::read_png(kDir + "/" + row.file, &image, &why)) << why;
    perception::apply_effects(row.truth.effects, row.truth.effects_seed, &image);
    out.emplace_back(row, std::move(image));
  }
  EXPECT_EQ(out.size(), files.size());
  return out;
}

perception::BallDetection detect(const perception::BallDetectorOptions& options, const reports::FrameRow& row,
                                 const perception::RgbImage& image) {
  perception::BallDetector detector(options);
  const perception::PinholeCamera camera(model::find_camera("head")->intrinsics, row.truth.camera);
  perception::BallDetection ball;
  std::string why;
  EXPECT_TRUE(detector.detect(image.view(), camera, &ball, &why)) << why;
  return ball;
}

// 157 and 314: whole balls, dim (in the goal's shadow, or grey under noise and motion blur).
// 286 and 327: far balls (3.7-3.9 m) behind the goal's bar and net, 327 half hidden by a leg.
// 338: a leg across the ball's middle leaves a crescent 0.45 of the radius deep.
// Each is found where it is; with the earlier bounds (candidate value 55, parts always at
// 0.85, whole regions 0.5 thick) each was missed, which is what this test guards.
TEST(BallRecall, FindsTheBallsTheEarlierBoundsMissed) {
  perception::BallDetectorOptions earlier;
  earlier.min_value = 55;
  earlier.min_outlined_part_confidence = earlier.min_part_confidence;
  earlier.min_thickness = 0.5;
  for (const auto& [row, image] : frames({"frame-0157.png", "frame-0286.png", "frame-0314.png", "frame-0327.png", "frame-0338.png"})) {
    ASSERT_TRUE(row.truth.ball_in_view && row.truth.visible_fraction >= 0.5) << row.file;
    const perception::BallDetection ball = detect(perception::BallDetectorOptions{}, row, image);
    ASSERT_TRUE(ball.found) << row.file;
    // One frame each, so HeadCamera.DetectorOnCommittedFrames' per-frame bound (the acceptance
    // is on medians), which grows with the distance squared.
    const double d = row.truth.distance;
    EXPECT_LT((ball.position - row.truth.ball).head<2>().norm(), 0.02 + 0.01 * d * d) << row.file;
    EXPECT_FALSE(detect(earlier, row, image).found) << row.file;
  }
}

// 53 and 64: no ball, a goal corner cut out of the frame by the opening. Its outline covers
// 0.61-0.72 of its circle, under outlined_part_coverage, so it needs min_part_confidence; with
// the coverage bound lowered to 0.7, frame 53's corner is reported as a ball.
TEST(BallRecall, GoalCornersWithAPartOutlineStayRejected) {
  perception::BallDetectorOptions loose;
  loose.outlined_part_coverage = 0.7;
  bool loose_found_one = false;
  for (const auto& [row, image] : frames({"frame-0053.png", "frame-0064.png"})) {
    ASSERT_FALSE(row.truth.ball_in_view) << row.file;
    EXPECT_FALSE(detect(perception::BallDetectorOptions{}, row, image).found) << row.file;
    loose_found_one = loose_found_one || detect(loose, row, image).found;
  }
  EXPECT_TRUE(loose_found_one);
}

}  // namespace
}  // namespace stoft::sim
