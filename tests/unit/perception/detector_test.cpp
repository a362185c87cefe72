#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "stoft/perception/ball_detector.h"
#include "stoft/perception/goal_detector.h"

namespace stoft::perception {
namespace {

constexpr double kR = 0.1125;

// An exactly ray-traced frame: grass (two greens in stripes), the white ball sphere (a dark
// seam along one great circle, Lambertian shading from the camera), optional white goal
// posts, an optional dark box in front, and optional noise.
struct Scene {
  Eigen::Vector3d ball = Eigen::Vector3d(1.0, 0.0, kR);
  bool has_ball = true;
  bool goal = false;
  Eigen::Vector3d goal_centre = Eigen::Vector3d(3.0, 0.0, 0.0);
  double occluder_y = -1e9;  // a dark vertical slab at x = ball.x - 0.15 for y < occluder_y (none by default)
  double noise = 0.0;
  // A white field line on the grass through the ball's foot, across the view (along y), of
  // this half width (m; 0 = none).
  double line_half_width = 0.0;
};

bool hit_sphere(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& c, double r, double* t) {
  const Eigen::Vector3d oc = o - c;
  const double b = oc.dot(d), disc = b * b - (oc.squaredNorm() - r * r);
  if (disc < 0) return false;
  *t = -b - std::sqrt(disc);
  return *t > 0;
}

bool hit_post(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector2d& c, double r, double h, double* t) {
  const Eigen::Vector2d oc = o.head<2>() - c, dd = d.head<2>();
  const double a = dd.squaredNorm(), b = oc.dot(dd), disc = b * b - a * (oc.squaredNorm() - r * r);
  if (disc < 0 || a < 1e-12) return false;
  *t = (-b - std::sqrt(disc)) / a;
  const double z = o.z() + *t * d.z();
  return *t > 0 && z >= 0 && z <= h;
}

RgbImage render(const PinholeCamera& camera, const Scene& s) {
  RgbImage img;
  img.width = camera.width();
  img.height = camera.height();
  img.rgb.resize(static_cast<std::size_t>(img.width) * img.height * 3);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, s.noise);
  const Eigen::Vector3d o = camera.position();
  for (int v = 0; v < img.height; ++v) {
    for (int u = 0; u < img.width; ++u) {
      // 2x2 supersampling for anti-aliased edges.
      Eigen::Vector3d colour = Eigen::Vector3d::Zero();
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector2d px(u - 0.25 + 0.5 * (k % 2), v - 0.25 + 0.5 * (k / 2));
        const Eigen::Vector3d d = camera.ray(px);
        double best = 1e9, t = 0;
        Eigen::Vector3d c(0.55, 0.7, 0.9);  // sky
        if (d.z() < 0) {
          best = -o.z() / d.z();
          const Eigen::Vector3d g = o + best * d;
          c = std::fmod(std::abs(g.x()), 1.0) < 0.5 ? Eigen::Vector3d(0.2, 0.45, 0.2) : Eigen::Vector3d(0.17, 0.4, 0.17);
          if (std::abs(g.x() - s.ball.x()) < s.line_half_width) c = Eigen::Vector3d::Constant(0.92);
        }
        if (s.has_ball && hit_sphere(o, d, s.ball, kR, &t) && t < best) {
          best = t;
          const Eigen::Vector3d n = (o + t * d - s.ball) / kR;
          const double shade = 0.35 + 0.6 * std::max(0.0, -n.dot(d));
          c = std::abs(n.z()) < 0.05 ? Eigen::Vector3d(0.1, 0.1, 0.1) : Eigen::Vector3d::Constant(0.95 * shade);
        }
        if (s.goal) {
          for (const double y : {-0.48, 0.48}) {
            const Eigen::Vector2d pc = s.goal_centre.head<2>() + Eigen::Vector2d(0.0, y);
            if (hit_post(o, d, pc, 0.03, 0.66, &t) && t < best) {
              best = t;
              c = Eigen::Vector3d::Constant(0.9);
            }
          }
          // The bar: a thin box along y at the posts' top.
          const double tb = (s.goal_centre.x() - o.x()) / d.x();
          const Eigen::Vector3d q = o + tb * d;
          if (tb > 0 && tb < best && std::abs(q.y() - s.goal_centre.y()) < 0.51 && std::abs(q.z() - 0.63) < 0.03) {
            best = tb;
            c = Eigen::Vector3d::Constant(0.9);
          }
        }
        const double tx = (s.ball.x() - 0.15 - o.x()) / d.x();
        const Eigen::Vector3d q = o + tx * d;
        if (tx > 0 && tx < best && q.y() < s.occluder_y && q.z() < 0.5 && q.z() > 0) c = Eigen::Vector3d(0.25, 0.27, 0.32);
        colour += 0.25 * c;
      }
      for (int ch = 0; ch < 3; ++ch) {
        const double x = 255.0 * colour[ch] + (s.noise > 0 ? noise(rng) : 0.0);
        img.rgb[(static_cast<std::size_t>(v) * img.width + u) * 3 + ch] =
            static_cast<std::uint8_t>(std::clamp(std::lround(x), 0L, 255L));
      }
    }
  }
  return img;
}

PinholeCamera head_camera() {
  return PinholeCamera(model::CameraIntrinsics{}, look_pose(Eigen::Vector3d(0.09, 0.0, 1.40), 0.0, 0.785398));
}

TEST(BallDetector, FindsAndLocalizesARayTracedBall) {
  const PinholeCamera camera = head_camera();
  BallDetector detector;
  for (const Eigen::Vector3d& ball : {Eigen::Vector3d(0.45, 0.1, kR), Eigen::Vector3d(1.0, -0.3, kR),
                                     Eigen::Vector3d(2.0, 0.6, kR), Eigen::Vector3d(3.0, -0.4, kR)}) {
    Scene s;
    s.ball = ball;
    s.noise = 2.0;
    const RgbImage img = render(camera, s);
    BallDetection d;
    std::string why;
    ASSERT_TRUE(detector.detect(img.view(), camera, &d, &why)) << why;
    ASSERT_TRUE(d.found) << ball.transpose();
    const double distance = (ball - camera.position()).head<2>().norm();
    // The acceptance figures: 1 cm at 1 m, 3 cm at 3 m (here one frame, so with margin).
    EXPECT_LT((d.position - ball).head<2>().norm(), 0.01 * std::max(1.0, distance * distance / 3.0))
        << ball.transpose() << " -> " << d.position.transpose();
    EXPECT_FALSE(d.airborne);
    // The apparent radius matches the cone's: f tan(asin(R / D)).
    const double D = (ball - camera.position()).norm();
    EXPECT_NEAR(d.radius_px, camera.focal() * std::tan(std::asin(kR / D)), 0.6);
    EXPECT_GT(d.confidence, 0.8);
  }
}

// Beyond max_range a ball is not reported (a few pixels of white that far cannot be told
// from clutter); within it, the same frame gives the ball.
TEST(BallDetector, BallsBeyondMaxRangeAreIgnored) {
  const PinholeCamera camera(model::CameraIntrinsics{}, look_pose(Eigen::Vector3d(0.09, 0.0, 1.40), 0.0, 0.2));
  Scene s;
  s.ball = Eigen::Vector3d(7.0, 0.3, kR);
  const RgbImage img = render(camera, s);
  BallDetection d;
  BallDetector near_only;
  ASSERT_TRUE(near_only.detect(img.view(), camera, &d));
  EXPECT_FALSE(d.found);
  BallDetectorOptions far;
  far.max_range = 10.0;
  BallDetector detector(far);
  ASSERT_TRUE(detector.detect(img.view(), camera, &d));
  ASSERT_TRUE(d.found);
  EXPECT_LT((d.position - s.ball).head<2>().norm(), 0.3);
}

TEST(BallDetector, HalfHiddenBallIsStillFoundWhereItIs) {
  const PinholeCamera camera = head_camera();
  Scene s;
  s.ball = Eigen::Vector3d(1.2, 0.0, kR);
  s.occluder_y = 0.0;  // the slab hides the ball's right half (y < 0)
  const RgbImage img = render(camera, s);
  BallDetector detector;
  BallDetection d;
  ASSERT_TRUE(detector.detect(img.view(), camera, &d));
  ASSERT_TRUE(d.found);
  EXPECT_LT((d.position - s.ball).head<2>().norm(), 0.03);
  EXPECT_LT(d.coverage, 0.8);
}

// A ball standing on a field line (datasets/frames-small frame-0008): the line's white joins
// the ball's region, and a circle fitted to that region's outline takes the line's edges in;
// the ball is found from its own outline, as far off as without the line.
TEST(BallDetector, BallOnAFieldLineIsLocalizedFromItsOwnOutline) {
  const PinholeCamera camera = head_camera();
  BallDetector detector;
  for (const Eigen::Vector3d& ball : {Eigen::Vector3d(1.5, -0.1, kR), Eigen::Vector3d(0.8, 0.2, kR)}) {
    for (const double half_width : {0.02, 0.04}) {
      Scene s;
      s.ball = ball;
      s.noise = 2.0;
      s.line_half_width = half_width;
      const RgbImage img = render(camera, s);
      BallDetection d;
      ASSERT_TRUE(detector.detect(img.view(), camera, &d));
      ASSERT_TRUE(d.found) << ball.transpose() << " line " << half_width;
      EXPECT_LT((d.position - ball).head<2>().norm(), 0.01) << ball.transpose() << " line " << half_width
                                                             << " -> " << d.position.transpose();
      const double D = (ball - camera.position()).norm();
      EXPECT_NEAR(d.radius_px, camera.focal() * std::tan(std::asin(kR / D)), 0.6);
    }
  }
}

TEST(BallDetector, NoBallNoDetectionEvenWithGoalPosts) {
  const PinholeCamera camera = head_camera();
  Scene s;
  s.has_ball = false;
  s.goal = true;
  s.goal_centre = Eigen::Vector3d(2.5, 0.1, 0.0);
  s.noise = 3.0;
  const RgbImage img = render(camera, s);
  BallDetector detector;
  BallDetection d;
  ASSERT_TRUE(detector.detect(img.view(), camera, &d));
  EXPECT_FALSE(d.found) << d.centre.transpose() << " r " << d.radius_px << " c " << d.confidence;
  // The goal is found where it stands, facing the camera.
  GoalDetection g;
  ASSERT_TRUE(detect_goal(img.view(), camera, GoalDetectorOptions{}, &g));
  ASSERT_TRUE(g.found);
  EXPECT_LT((g.centre - s.goal_centre).head<2>().norm(), 0.06) << g.centre.transpose();
  EXPECT_LT(g.normal.x(), -0.95);
  EXPECT_NEAR(g.width, 0.9, 0.1);
}

TEST(BallDetector, BadInputIsRefusedNamingTheField) {
  const PinholeCamera camera = head_camera();
  BallDetector detector;
  BallDetection d;
  std::string why;
  EXPECT_FALSE(detector.detect(ImageView{}, camera, &d, &why));
  EXPECT_NE(why.find("image"), std::string::npos);
  RgbImage small;
  small.width = 320;
  small.height = 240;
  small.rgb.assign(320 * 240 * 3, 0);
  EXPECT_FALSE(detector.detect(small.view(), camera, &d, &why));
  EXPECT_NE(why.find("does not match"), std::string::npos);
  // An all-white frame is not a ball (no disc), an all-black one has no candidates.
  RgbImage white;
  white.width = 640;
  white.height = 480;
  white.rgb.assign(640 * 480 * 3, 255);
  ASSERT_TRUE(detector.detect(white.view(), camera, &d, &why));
  EXPECT_FALSE(d.found);
  BallDetectorOptions options;
  options.max_saturation = 1.5;
  EXPECT_FALSE(options.validate(&why));
  EXPECT_NE(why.find("max_saturation"), std::string::npos);
  GoalDetection g;
  EXPECT_FALSE(detect_goal(small.view(), camera, GoalDetectorOptions{}, &g, &why));
  EXPECT_NE(why.find("image"), std::string::npos);
}

TEST(Localization, TwoCuesAgreeOnAGroundBallAndTheSizeCueTakesAnAirborneOne) {
  const PinholeCamera camera = head_camera();
  BallDetectorOptions o;
  // An exact cone: the axis to the centre and alpha = asin(R / D).
  const Eigen::Vector3d ground(1.5, 0.2, kR), air(1.5, 0.2, 1.0);
  BallDetection d;
  for (const Eigen::Vector3d& c : {ground, air}) {
    const Eigen::Vector3d v = c - camera.position();
    localize_ball(camera, o, v.normalized(), std::asin(kR / v.norm()), &d);
    EXPECT_LT((d.position - c).norm(), 1e-9) << c.transpose();
    EXPECT_EQ(d.airborne, c.z() > 0.2);
    // The covariance is symmetric positive definite.
    EXPECT_LT((d.covariance - d.covariance.transpose()).norm(), 1e-15);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(d.covariance).eigenvalues().minCoeff(), 0.0);
  }
}

}  // namespace
}  // namespace stoft::perception
