#pragma once
// A pinhole camera (MuJoCo's camera model: square pixels, principal point at the image
// centre, no distortion) at a pose in the world, with projection and back-projection.
//
// Pixel coordinates: u to the right, v down, (0, 0) the centre of the top-left pixel, so a
// pixel (i, j) covers [i - 0.5, i + 0.5] x [j - 0.5, j + 0.5]. The camera body frame is
// model/camera.h's: x along the optical axis, y left, z up in the image.

#include <optional>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "stoft/model/camera.h"

namespace stoft::perception {

class PinholeCamera {
 public:
  PinholeCamera() = default;
  // From the model's intrinsics and the pose of the camera body frame in the world.
  PinholeCamera(const model::CameraIntrinsics& intrinsics, const Eigen::Isometry3d& world_from_camera);

  int width() const { return width_; }
  int height() const { return height_; }
  double focal() const { return f_; }
  Eigen::Vector2d principal_point() const { return Eigen::Vector2d(cx_, cy_); }
  const Eigen::Isometry3d& pose() const { return world_from_camera_; }
  Eigen::Vector3d position() const { return world_from_camera_.translation(); }
  void set_pose(const Eigen::Isometry3d& world_from_camera) { world_from_camera_ = world_from_camera; }

  // The pixel of a world point; nothing when it lies behind the camera (depth <= 1 mm). The
  // pixel may fall outside the image (in_image says).
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& world) const;
  bool in_image(const Eigen::Vector2d& pixel, double margin = 0.0) const;
  // The unit ray through `pixel`, in the world frame.
  Eigen::Vector3d ray(const Eigen::Vector2d& pixel) const;
  // The ray in the camera's optical frame (x right, y down, z forward), not normalized
  // (z = 1): cheap, for many pixels.
  Eigen::Vector3d optical_ray(double u, double v) const {
    return Eigen::Vector3d((u - cx_) / f_, (v - cy_) / f_, 1.0);
  }
  // World rotation of the optical frame.
  Eigen::Matrix3d world_from_optical() const;
  // Where the ray through `pixel` meets the horizontal plane z = height; nothing when it does
  // not (parallel or behind).
  std::optional<Eigen::Vector3d> ground_point(const Eigen::Vector2d& pixel, double height) const;

 private:
  int width_ = 640, height_ = 480;
  double f_ = 286.0, cx_ = 319.5, cy_ = 239.5;
  Eigen::Isometry3d world_from_camera_ = Eigen::Isometry3d::Identity();
};

// Camera body frame -> optical frame axes: optical x = -body y, optical y = -body z,
// optical z = body x.
Eigen::Matrix3d body_from_optical();

// A camera body pose looking from `eye` along yaw (about z) and pitch (positive down), no
// roll. For scenes and tests.
Eigen::Isometry3d look_pose(const Eigen::Vector3d& eye, double yaw, double pitch_down);

}  // namespace stoft::perception
