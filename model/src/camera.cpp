#include "stoft/model/camera.h"

#include <cmath>
#include <numbers>

namespace stoft::model {
namespace {

bool fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

}  // namespace

bool CameraIntrinsics::validate(std::string* why) const {
  if (width < 16 || width > 4096) return fail(why, "width: must be in [16, 4096] pixels");
  if (height < 16 || height > 4096) return fail(why, "height: must be in [16, 4096] pixels");
  if (!std::isfinite(fovy_deg) || fovy_deg <= 1.0 || fovy_deg >= 160.0) {
    return fail(why, "fovy_deg: must be in (1, 160) deg");
  }
  if (!std::isfinite(rate_hz) || rate_hz <= 0.0 || rate_hz > 1000.0) {
    return fail(why, "rate_hz: must be in (0, 1000] Hz");
  }
  return true;
}

double CameraIntrinsics::focal_px() const {
  return 0.5 * height / std::tan(0.5 * fovy_deg * std::numbers::pi / 180.0);
}

const std::vector<CameraConfig>& robot_cameras() {
  static const std::vector<CameraConfig> cameras = {CameraConfig{}};
  return cameras;
}

std::optional<CameraConfig> find_camera(std::string_view name) {
  for (const CameraConfig& c : robot_cameras()) {
    if (c.name == name) return c;
  }
  return std::nullopt;
}

std::string camera_names() {
  std::string names;
  for (const CameraConfig& c : robot_cameras()) names += (names.empty() ? "" : ", ") + c.name;
  return names;
}

std::optional<Eigen::Isometry3d> camera_mount(const RobotDescription& robot,
                                              const CameraConfig& camera, std::string* why) {
  const int link = robot.link_index(camera.link);
  if (link < 0) {
    if (why) *why = robot.source() + ": no link '" + camera.link + "' for camera '" + camera.name + "'";
    return std::nullopt;
  }
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(robot.joints().size()));
  return robot.link_poses(zero)[static_cast<std::size_t>(link)];
}

}  // namespace stoft::model
