#include "stoft/perception/goal_detector.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <utility>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace stoft::perception {
namespace {

bool fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

// A candidate region of the label image: its label and bounding box.
struct Region {
  int label, x0, y0, w, h;
};

// Candidates: thin regions (a frame of posts and a bar fills little of its box; a ball
// fills pi / 4 of it), largest first, at most six.
std::vector<std::pair<int, int>> goal_candidates(const cv::Mat& stats, int n, const GoalDetectorOptions& o) {
  std::vector<std::pair<int, int>> candidates;  // (area, label)
  for (int i = 1; i < n; ++i) {
    const int w = stats.at<int>(i, cv::CC_STAT_WIDTH), h = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (h < o.min_height_px || w < 4 || area < 20) continue;
    if (static_cast<double>(area) > 0.45 * w * h) continue;
    candidates.emplace_back(area, i);
  }
  std::sort(candidates.begin(), candidates.end(), std::greater<>());
  if (candidates.size() > 6) candidates.resize(6);
  return candidates;
}

// The lowest pixel of the region in columns c0..c1; the foot is the mean column of the
// columns within a pixel of it. False when the region is cut by the image's bottom edge.
bool foot(const cv::Mat& labels, const Region& r, int H, int c0, int c1, Eigen::Vector2d* px) {
  int lowest = -1;
  std::vector<int> bottom(static_cast<std::size_t>(c1 - c0 + 1), -1);
  for (int x = c0; x <= c1; ++x) {
    for (int y = r.y0 + r.h - 1; y >= r.y0; --y) {
      if (labels.at<int>(y, x) == r.label) {
        bottom[static_cast<std::size_t>(x - c0)] = y;
        lowest = std::max(lowest, y);
        break;
      }
    }
  }
  if (lowest < 0 || lowest >= H - 1) return false;  // cut by the image's bottom edge
  double sx = 0.0;
  int count = 0;
  for (int x = c0; x <= c1; ++x) {
    if (bottom[static_cast<std::size_t>(x - c0)] >= lowest - 1) {
      sx += x;
      ++count;
    }
  }
  *px = Eigen::Vector2d(sx / count, lowest + 0.5);  // the bottom edge of the lowest row
  return true;
}

// A post's axis on the ground: its foot's edge seen from `eye`, a post radius further on.
Eigen::Vector3d post_axis(const Eigen::Vector3d& eye, const Eigen::Vector3d& edge, double post_radius) {
  Eigen::Vector3d d = edge - eye;
  d.z() = 0.0;
  return (edge + post_radius * d.normalized()).eval();
}

// Posts stand: the region reaches up to (near) each post's top (lines on the grass and
// other flat white things do not). A top above the image cannot be checked: the foot's
// evidence stands.
bool posts_stand(const cv::Mat& labels, int label, const PinholeCamera& camera, const Eigen::Vector3d& left,
                 const Eigen::Vector3d& right) {
  const int W = camera.width(), H = camera.height();
  const double post_height = 0.6;  // the mouth's height, planners::Goal's default
  int tops = 0;
  for (const Eigen::Vector3d& post : {left, right}) {
    const auto top = camera.project(post + Eigen::Vector3d(0.0, 0.0, 0.8 * post_height));
    if (!top || !camera.in_image(*top)) {
      ++tops;  // above the image: cannot check, the foot's evidence stands
      continue;
    }
    bool found = false;
    const int tx = static_cast<int>(std::lround(top->x())), ty = static_cast<int>(std::lround(top->y()));
    for (int y = std::max(0, ty - 3); y <= std::min(H - 1, ty + 3) && !found; ++y) {
      for (int x = std::max(0, tx - 4); x <= std::min(W - 1, tx + 4) && !found; ++x) {
        found = labels.at<int>(y, x) == label;
      }
    }
    tops += found;
  }
  return tops >= 2;
}

// The goal from its two posts' axes and feet, facing `eye`.
void fill_goal(const Eigen::Vector3d& eye, const Eigen::Vector3d& left, const Eigen::Vector3d& right,
               const Eigen::Vector2d& left_px, const Eigen::Vector2d& right_px, double width,
               double confidence, GoalDetection* out) {
  out->found = true;
  out->left_post = left;
  out->right_post = right;
  out->left_foot_px = left_px;
  out->right_foot_px = right_px;
  out->centre = 0.5 * (left + right);
  const Eigen::Vector3d along = (left - right).normalized();
  Eigen::Vector3d normal(-along.y(), along.x(), 0.0);
  if (normal.dot(eye - out->centre) < 0.0) normal = -normal;
  out->normal = normal;
  out->width = width;
  out->confidence = confidence;
}

}  // namespace

bool GoalDetectorOptions::validate(std::string* why) const {
  if (!(post_radius > 0.0) || !std::isfinite(post_radius)) return fail(why, "post_radius: must be > 0");
  if (!(expected_width > 0.0) || !std::isfinite(expected_width)) {
    return fail(why, "expected_width: must be > 0");
  }
  if (!(width_tolerance > 0.0 && width_tolerance < 1.0)) return fail(why, "width_tolerance: must be in (0, 1)");
  if (min_height_px < 2) return fail(why, "min_height_px: must be >= 2");
  if (!(end_fraction > 0.0 && end_fraction <= 0.5)) return fail(why, "end_fraction: must be in (0, 0.5]");
  return true;
}

bool detect_goal(const std::vector<std::uint8_t>& mask, const PinholeCamera& camera,
                 const BallDetection& ball, const GoalDetectorOptions& o, GoalDetection* out,
                 std::string* why) {
  (void)ball;  // not used by the detector
  *out = GoalDetection{};
  const int W = camera.width(), H = camera.height();
  if (mask.size() != static_cast<std::size_t>(W) * static_cast<std::size_t>(H)) {
    return fail(why, "mask: size does not match the camera's image");
  }
  cv::Mat m(H, W, CV_8U, const_cast<std::uint8_t*>(mask.data()));
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(m, labels, stats, centroids, 8, CV_32S);
  const Eigen::Vector3d eye(camera.position().x(), camera.position().y(), 0.0);
  // The first candidate that passes the checks is the goal.
  for (const auto& candidate : goal_candidates(stats, n, o)) {
    const int label = candidate.second;
    const Region r{label, stats.at<int>(label, cv::CC_STAT_LEFT), stats.at<int>(label, cv::CC_STAT_TOP),
                   stats.at<int>(label, cv::CC_STAT_WIDTH), stats.at<int>(label, cv::CC_STAT_HEIGHT)};
    const int span = std::max(2, static_cast<int>(std::ceil(o.end_fraction * r.w)));
    Eigen::Vector2d left_px, right_px;
    if (!foot(labels, r, H, r.x0, r.x0 + span - 1, &left_px) ||
        !foot(labels, r, H, r.x0 + r.w - span, r.x0 + r.w - 1, &right_px)) {
      continue;
    }
    const auto left_edge = camera.ground_point(left_px, 0.0);
    const auto right_edge = camera.ground_point(right_px, 0.0);
    if (!left_edge || !right_edge) continue;
    const Eigen::Vector3d left = post_axis(eye, *left_edge, o.post_radius);
    const Eigen::Vector3d right = post_axis(eye, *right_edge, o.post_radius);
    const double width = (left - right).norm() - 2.0 * o.post_radius;
    const double error = std::abs(width / o.expected_width - 1.0);
    if (error > o.width_tolerance) continue;
    if (!posts_stand(labels, label, camera, left, right)) continue;
    fill_goal(eye, left, right, left_px, right_px, width,
              std::clamp(1.0 - error / o.width_tolerance, 0.0, 1.0), out);
    return true;
  }
  return true;
}

}  // namespace stoft::perception
