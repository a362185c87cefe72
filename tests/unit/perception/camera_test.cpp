#include "stoft/perception/camera.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace stoft::perception {
namespace {

TEST(PinholeCamera, FocalFromTheVerticalFieldOfView) {
  model::CameraIntrinsics in;
  in.fovy_deg = 90.0;
  // tan(45 deg) = 1: half the image height is one focal length.
  EXPECT_NEAR(in.focal_px(), 240.0, 1e-9);
  const PinholeCamera camera(in, Eigen::Isometry3d::Identity());
  // A point on the optical axis lands on the image centre, between the two middle pixels.
  const auto p = camera.project(Eigen::Vector3d(2.0, 0.0, 0.0));
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x(), 319.5, 1e-12);
  EXPECT_NEAR(p->y(), 239.5, 1e-12);
  // Left in the world is left in the image; up is up (smaller v).
  EXPECT_LT(camera.project(Eigen::Vector3d(2.0, 0.5, 0.0))->x(), 319.5);
  EXPECT_LT(camera.project(Eigen::Vector3d(2.0, 0.0, 0.5))->y(), 239.5);
  // The top edge of the image is fovy / 2 above the axis.
  EXPECT_NEAR(camera.project(Eigen::Vector3d(1.0, 0.0, 1.0))->y(), -0.5, 1e-9);
  EXPECT_FALSE(camera.project(Eigen::Vector3d(-1.0, 0.0, 0.0)));
}

TEST(PinholeCamera, RayAndProjectionAreInverse) {
  const PinholeCamera camera(model::CameraIntrinsics{},
                             look_pose(Eigen::Vector3d(0.1, -0.2, 1.4), 0.6, 0.8));
  for (const Eigen::Vector2d& px : {Eigen::Vector2d(0, 0), Eigen::Vector2d(639, 479), Eigen::Vector2d(100.25, 300.75)}) {
    const Eigen::Vector3d p = camera.position() + 2.7 * camera.ray(px);
    const auto back = camera.project(p);
    ASSERT_TRUE(back);
    EXPECT_NEAR((*back - px).norm(), 0.0, 1e-9);
  }
  // The ground point is on the plane and projects back to its pixel.
  const auto g = camera.ground_point(Eigen::Vector2d(320, 400), 0.1125);
  ASSERT_TRUE(g);
  EXPECT_NEAR(g->z(), 0.1125, 1e-12);
  EXPECT_NEAR((*camera.project(*g) - Eigen::Vector2d(320, 400)).norm(), 0.0, 1e-9);
  // A ray above the horizon never meets the ground.
  EXPECT_FALSE(camera.ground_point(Eigen::Vector2d(320, -2000), 0.0));
}

TEST(CameraConfig, HeadCameraIsKnownAndValid) {
  const auto head = model::find_camera("head");
  ASSERT_TRUE(head);
  std::string why;
  EXPECT_TRUE(head->intrinsics.validate(&why)) << why;
  EXPECT_FALSE(model::find_camera("tail"));
  model::CameraIntrinsics bad;
  bad.fovy_deg = 180.0;
  EXPECT_FALSE(bad.validate(&why));
  EXPECT_NE(why.find("fovy_deg"), std::string::npos);
  bad = model::CameraIntrinsics{};
  bad.width = 8;
  EXPECT_FALSE(bad.validate(&why));
  EXPECT_NE(why.find("width"), std::string::npos);
}

TEST(CameraConfig, MountComesFromTheUrdf) {
  std::string why;
  const auto robot = model::RobotDescription::load_file(model::default_urdf_path(), &why);
  ASSERT_TRUE(robot) << why;
  const auto mount = model::camera_mount(*robot, *model::find_camera("head"), &why);
  ASSERT_TRUE(mount) << why;
  // In front of the head, looking 45 deg down.
  EXPECT_NEAR(mount->translation().z(), 0.66, 1e-9);
  const Eigen::Vector3d axis = mount->linear().col(0);
  EXPECT_NEAR(std::asin(-axis.z()), std::numbers::pi / 4.0, 1e-9);
  model::CameraConfig missing;
  missing.link = "no_such_link";
  EXPECT_FALSE(model::camera_mount(*robot, missing, &why));
  EXPECT_NE(why.find("no_such_link"), std::string::npos);
}

}  // namespace
}  // namespace stoft::perception
