#include "stoft/perception/annotate.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace stoft::perception {
namespace {

cv::Mat wrap(RgbImage* image) { return cv::Mat(image->height, image->width, CV_8UC3, image->rgb.data()); }
cv::Scalar scalar(Colour c) { return cv::Scalar(c.r, c.g, c.b); }  // the buffer is RGB
cv::Point point(const Eigen::Vector2d& p) {
  return cv::Point(static_cast<int>(std::lround(p.x() * 4.0)), static_cast<int>(std::lround(p.y() * 4.0)));
}
constexpr int kShift = 2;  // sub-pixel drawing: coordinates in quarter pixels

}  // namespace

void draw_ball(const BallDetection& ball, RgbImage* image) {
  if (!ball.found) return;
  cv::Mat m = wrap(image);
  cv::circle(m, point(ball.centre), static_cast<int>(std::lround(ball.radius_px * 4.0)),
             cv::Scalar(255, 0, 255), 1, cv::LINE_AA, kShift);
  cv::drawMarker(m, cv::Point(static_cast<int>(ball.centre.x()), static_cast<int>(ball.centre.y())),
                 cv::Scalar(255, 0, 255), cv::MARKER_CROSS, 6, 1);
}

void draw_goal(const GoalDetection& goal, const PinholeCamera& camera, RgbImage* image) {
  if (!goal.found) return;
  // The frame as detected: both posts to the bar's height and the bar (the lab's goal's 0.63 m).
  const Eigen::Vector3d bar(0, 0, 0.63);
  draw_path({goal.left_post, goal.left_post + bar, goal.right_post + bar, goal.right_post}, camera,
            Colour{255, 200, 0}, 2, image);
  draw_path({goal.centre, goal.centre + 0.5 * goal.normal}, camera, Colour{255, 200, 0}, 1, image);
}

void draw_path(const std::vector<Eigen::Vector3d>& path, const PinholeCamera& camera, Colour colour,
               int thickness, RgbImage* image) {
  cv::Mat m = wrap(image);
  for (std::size_t i = 1; i < path.size(); ++i) {
    const auto a = camera.project(path[i - 1]);
    const auto b = camera.project(path[i]);
    if (!a || !b) continue;
    cv::line(m, point(*a), point(*b), scalar(colour), thickness, cv::LINE_AA, kShift);
  }
}

void draw_marker(const Eigen::Vector3d& p, const PinholeCamera& camera, Colour colour, RgbImage* image) {
  const auto px = camera.project(p);
  if (!px) return;
  cv::Mat m = wrap(image);
  cv::drawMarker(m, cv::Point(static_cast<int>(px->x()), static_cast<int>(px->y())), scalar(colour),
                 cv::MARKER_TILTED_CROSS, 10, 2);
}

void draw_text(const std::string& text, int x, int y, Colour colour, RgbImage* image) {
  cv::Mat m = wrap(image);
  cv::putText(m, text, cv::Point(x, y), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(m, text, cv::Point(x, y), cv::FONT_HERSHEY_SIMPLEX, 0.45, scalar(colour), 1, cv::LINE_AA);
}

}  // namespace stoft::perception
