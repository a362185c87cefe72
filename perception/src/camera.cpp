#include "stoft/perception/camera.h"

#include <cmath>

namespace stoft::perception {

Eigen::Matrix3d body_from_optical() {
  Eigen::Matrix3d m;
  // Columns: the optical axes expressed in the body frame.
  m << 0, 0, 1,
      -1, 0, 0,
      0, -1, 0;
  return m;
}

PinholeCamera::PinholeCamera(const model::CameraIntrinsics& in, const Eigen::Isometry3d& pose)
    : width_(in.width),
      height_(in.height),
      f_(in.focal_px()),
      cx_(0.5 * in.width - 0.5),
      cy_(0.5 * in.height - 0.5),
      world_from_camera_(pose) {}

Eigen::Matrix3d PinholeCamera::world_from_optical() const {
  return world_from_camera_.linear() * body_from_optical();
}

std::optional<Eigen::Vector2d> PinholeCamera::project(const Eigen::Vector3d& world) const {
  const Eigen::Vector3d c = world_from_optical().transpose() * (world - world_from_camera_.translation());
  if (!(c.z() > 1e-3)) return std::nullopt;
  return Eigen::Vector2d(cx_ + f_ * c.x() / c.z(), cy_ + f_ * c.y() / c.z());
}

bool PinholeCamera::in_image(const Eigen::Vector2d& p, double margin) const {
  return p.x() >= -0.5 + margin && p.y() >= -0.5 + margin && p.x() <= width_ - 0.5 - margin &&
         p.y() <= height_ - 0.5 - margin;
}

Eigen::Vector3d PinholeCamera::ray(const Eigen::Vector2d& pixel) const {
  return (world_from_optical() * optical_ray(pixel.x(), pixel.y())).normalized();
}

std::optional<Eigen::Vector3d> PinholeCamera::ground_point(const Eigen::Vector2d& pixel,
                                                           double height) const {
  const Eigen::Vector3d d = ray(pixel);
  const Eigen::Vector3d o = position();
  if (std::abs(d.z()) < 1e-9) return std::nullopt;
  const double s = (height - o.z()) / d.z();
  if (!(s > 0.0)) return std::nullopt;
  return o + s * d;
}

Eigen::Isometry3d look_pose(const Eigen::Vector3d& eye, double yaw, double pitch_down) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(pitch_down, Eigen::Vector3d::UnitY()))
                      .toRotationMatrix();
  pose.translation() = eye;
  return pose;
}

}  // namespace stoft::perception
