#pragma once
// A classical ball detector and the ball's localization from one frame.
//
// Detection: the ball is white (thin dark seams) on green grass. Pixels of low saturation
// and enough brightness form candidate regions (closed over the seams); each region's outer
// boundary is back-projected into rays and a cone tangent to a sphere is fitted to them by
// RANSAC: every boundary ray r_i of a sphere seen from the camera makes the same angle alpha
// with the ray a to its centre, i.e. r_i . w = 1 with w = a / cos(alpha), linear in w. Points
// of the boundary that belong to an occluder (the foot, a post, the image border) are the
// outliers. Fitting rays, not pixels, keeps the perspective ellipse of an off-axis ball exact.
//
// Localization has two cues: the ground-plane ray (the centre ray a meets the plane
// z = radius) and the circle's size (the centre lies radius / sin(alpha) along a). They are
// fused along the viewing direction by their variances; the size cue alone is used when the
// two disagree (a ball in the air).
//
// detect() allocates only on its first calls (the scratch images are reused); it is meant to
// run at frame rate, not in the 1 kHz loop.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "stoft/perception/camera.h"
#include "stoft/perception/image.h"

namespace stoft::perception {

struct BallDetectorOptions {
  double ball_radius = 0.1125;  // m (planners::BallParams' default)
  // Candidate pixels: saturation (max - min) / max at most this and value (max channel,
  // 0-255) at least min_value. Grass has saturation ~0.55 (lit or shaded), the goal's
  // translucent net over grass ~0.21, the white ball ~0 plus the sensor noise. The value bound
  // only drops pixels so dark that a few levels of noise decide their saturation: the shaded
  // side of a ball in a shadow (the goal's, a leg's) is 40-60, and cutting it shrinks the
  // fitted circle (the size cue then disagrees with the ground cue).
  double max_saturation = 0.12;
  int min_value = 35;
  // The opaque-white mask (posts, lines, the ball's lit side; the goal detector's input and the
  // thickness check's): three quarters of max_saturation and value at least this.
  int white_min_value = 55;
  // A region with no ball is searched again at this saturation of the image smoothed over
  // 3x3 pixels: a ball behind the goal's net stays (~0.01), the net over grass goes (>= 0.06).
  double strict_saturation = 0.04;
  int close_px = 3;           // morphological closing (square, pixels) over the seams
  // Morphological opening after the closing (square, pixels; 0 = none): cuts thin white
  // lines off a ball they touch.
  int open_px = 3;
  double min_radius_px = 3.0;  // apparent radius range accepted
  double max_radius_px = 260.0;
  // Farthest ball accepted (m, horizontal from the camera): a ball the robot can act on. A few
  // pixels of white beyond it (a far post's corner, a line's end) cannot be told from a ball.
  double max_range = 6.0;
  int ransac_iterations = 64;
  double inlier_px = 1.25;     // boundary point to fitted cone (pixels)
  // A candidate is accepted at confidence >= min_confidence. Confidence multiplies: the
  // fraction of the fitted circle's boundary seen (inlier arc coverage, full at >= 60 %),
  // the inliers' share of the region's boundary, the region's fill of its disc, and the
  // agreement of the two range cues for a ball on the ground.
  double min_confidence = 0.5;
  // The same for a part of a region left by opening its thin parts away and for a region of
  // the strict pass (pieces of larger white things: a goal's corner, a line's end).
  double min_part_confidence = 0.85;
  // A part whose two range cues agree and whose inliers cover at least outlined_part_coverage
  // of its circle needs only min_outlined_part_confidence: a ball seen through the goal's net
  // or beside a post keeps its whole outline and its size, only the ring around it is not all
  // background; the pieces of the goal's frame that the opening cuts out lose the part of their
  // outline that joined the post or the bar (about two thirds is left) or disagree in size.
  double outlined_part_coverage = 0.75;
  double min_outlined_part_confidence = 0.7;
  // The candidate's opaque-white pixels must hold a disc of at least this fraction of its
  // radius within the radius of the centre (a piece of the goal's frame holds only the post's
  // width). A ball half hidden by a leg across its middle keeps a crescent about 0.45 deep, so
  // whole regions need less than that; the frame's pieces come from parts (next).
  double min_thickness = 0.3;
  // The same for parts opened out of a region and regions of the strict pass (pieces of the
  // goal's frame come from there).
  double min_part_thickness = 0.7;
  // The size cue's range may differ from the ground cue's by this fraction and still be
  // fused with it; up to twice this the ground cue is used alone; beyond, the ball is taken
  // as airborne (the size cue alone).
  double range_agreement = 0.3;
  // 1-sigma angular noise of the fitted centre ray and of the half angle (pixels), for the
  // covariance of the localization.
  double centre_sigma_px = 0.3;
  double size_sigma_px = 0.35;
  bool validate(std::string* why) const;
};

struct BallDetection {
  bool found = false;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // pixel of the ball centre's ray
  double radius_px = 0.0;         // apparent radius (f tan(alpha))
  double confidence = 0.0;        // in [0, 1]
  double coverage = 0.0;          // fraction of the boundary circle seen (inliers)
  int inliers = 0;
  // Localization (world frame).
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  Eigen::Vector3d ground_cue = Eigen::Vector3d::Zero();  // NaN when the ray misses the plane
  Eigen::Vector3d size_cue = Eigen::Vector3d::Zero();
  bool airborne = false;          // the cues disagreed by more than twice range_agreement:
                                  // position is the size cue
  bool size_mismatch = false;     // they disagreed by more than range_agreement: the ground
                                  // cue alone (when not airborne)
  int candidates = 0;             // regions examined
};

// One region the last detect() examined, for diagnostics: its fitted circle (if any), the
// factors of its confidence, and why it was not taken (empty when accepted).
struct BallCandidate {
  Eigen::Vector2d box_min = Eigen::Vector2d::Zero(), box_max = Eigen::Vector2d::Zero();  // pixels
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius_px = 0.0;
  double coverage = 0.0, share = 0.0, fill = 0.0, agree = 0.0, confidence = 0.0;
  double thickness = 0.0;  // the deepest mask pixel near the centre over the radius
  // 0 a region of the candidate mask, 1 a part of one left by the opening of its thin parts,
  // 2 and 3 the same in the strict pass (a region searched again at strict_saturation).
  int source = 0;
  std::string rejected;
};

class BallDetector {
 public:
  explicit BallDetector(BallDetectorOptions options = {});
  ~BallDetector();
  BallDetector(BallDetector&&) noexcept;
  BallDetector& operator=(BallDetector&&) noexcept;
  const BallDetectorOptions& options() const { return options_; }

  // The best ball in `image` seen by `camera` (its size must match the image's). False with
  // *why for bad input (no pixels, sizes that disagree); true otherwise, with found = false
  // when there is no ball.
  bool detect(const ImageView& image, const PinholeCamera& camera, BallDetection* out,
              std::string* why = nullptr);

  // The candidate mask of the last detect() (0/255, one byte per pixel), for the goal
  // detector and for debugging.
  const std::vector<std::uint8_t>& last_mask() const;
  // The stricter white mask of the last detect() (opaque white: posts, lines, the ball's
  // lit side), for the goal detector.
  const std::vector<std::uint8_t>& last_white_mask() const;
  // The regions of the last detect() (kept only while keep_candidates is set: it allocates).
  const std::vector<BallCandidate>& last_candidates() const;
  void keep_candidates(bool keep);

 private:
  struct Scratch;
  BallDetectorOptions options_;
  std::unique_ptr<Scratch> scratch_;
};

// Localization of a fitted cone: the centre ray `axis` (unit, world) and half angle alpha.
void localize_ball(const PinholeCamera& camera, const BallDetectorOptions& options,
                   const Eigen::Vector3d& axis, double alpha, BallDetection* out);

}  // namespace stoft::perception
