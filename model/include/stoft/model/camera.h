#pragma once
// The robot's cameras: where each is mounted (a massless link of the URDF, the one source of
// truth for the pose) and its intrinsics (here, the model-side configuration: MuJoCo's camera
// model, a pinhole with square pixels, the principal point at the image centre and a
// vertical field of view). sim/ renders with these and perception/ projects with them.
//
// The camera link's axes follow the body convention: x along the optical axis (forward),
// y to the image's left, z up in the image.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "stoft/model/description.h"

namespace stoft::model {

struct CameraIntrinsics {
  int width = 640;        // pixels
  int height = 480;
  double fovy_deg = 80.0;  // vertical field of view (deg), MuJoCo's <camera fovy>
  double rate_hz = 30.0;   // frames per second
  // False with the field named: width and height in [16, 4096], fovy in (1, 160) deg,
  // rate in (0, 1000] Hz.
  bool validate(std::string* why) const;
  // Focal length in pixels (square pixels): (height / 2) / tan(fovy / 2).
  double focal_px() const;
};

struct CameraConfig {
  std::string name = "head";        // the camera's name in the MuJoCo scenes and the CLI
  std::string link = "head_camera";  // the URDF link it sits on
  CameraIntrinsics intrinsics;
};

// Every camera of the robot (the head camera).
const std::vector<CameraConfig>& robot_cameras();
// The camera called `name`, or nothing.
std::optional<CameraConfig> find_camera(std::string_view name);
// A comma-separated list of the cameras' names, for error messages.
std::string camera_names();

// Pose of the camera's link in the root (trunk) link's frame; nothing with *why when the
// description has no such link.
std::optional<Eigen::Isometry3d> camera_mount(const RobotDescription& robot,
                                              const CameraConfig& camera, std::string* why);

}  // namespace stoft::model
