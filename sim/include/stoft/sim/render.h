#pragma once
// Headless rendering of the lab (NOTES.md): an EGL context with no surface (Mesa's
// surfaceless platform, llvmpipe on the CPU), MuJoCo's offscreen buffer, frames read back as
// RGB. PNG files are written by a small encoder of our own (stored deflate blocks: no zlib);
// videos go through an ffmpeg child process fed raw frames on a pipe.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "stoft/sim/foot_kick.h"
#include "stoft/sim/mujoco.h"

namespace stoft::sim {

// 8-bit RGB, rows top to bottom.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;
};

// The PNG file of `image` (colour type 2, bit depth 8, no filtering, stored deflate).
std::vector<std::uint8_t> encode_png(const Image& image);
bool write_png(const std::string& path, const Image& image, std::string* why);

// A free camera: looks at `lookat` from `distance`, azimuth and elevation in degrees (MuJoCo's
// mjvCamera convention: the azimuth is the viewing direction about z, elevation < 0 looks
// down).
struct CameraView {
  Eigen::Vector3d lookat = Eigen::Vector3d(1.5, 0.0, 0.2);
  double distance = 4.0;
  double azimuth = 90.0;
  double elevation = -25.0;
};
// Frames the kicking foot, the ball and the goal of a foot_kick_mjcf scene from the side of
// the shot, from their positions in `data`.
CameraView overview_camera(const mjModel& model, const mjData& data);

class OffscreenRenderer {
 public:
  // The EGL display and context, and MuJoCo's scene and render context for `model`, whose
  // offscreen buffer size (visual/global offwidth, offheight) sets the image size. Null with
  // *why when EGL or OpenGL is unavailable.
  static std::unique_ptr<OffscreenRenderer> create(const mjModel& model, std::string* why);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  bool render(const mjModel& model, const mjData& data, const CameraView& view, Image* image,
              std::string* why);
  // From the model's camera `camera_id` (a <camera> of the scene: its pose and fovy).
  bool render_camera(const mjModel& model, const mjData& data, int camera_id, Image* image,
                     std::string* why);

 private:
  bool render_with(const mjModel& model, const mjData& data, mjvCamera& camera, Image* image,
                   std::string* why);
  struct State;
  explicit OffscreenRenderer(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

// Whether an `ffmpeg` executable is on PATH.
bool ffmpeg_available();

// An ffmpeg child process encoding raw RGB frames (H.264, yuv420p) into `path`.
class VideoEncoder {
 public:
  static std::unique_ptr<VideoEncoder> open(const std::string& path, int width, int height,
                                            int fps, std::string* why);
  ~VideoEncoder();  // closes the pipe and waits for ffmpeg
  VideoEncoder(const VideoEncoder&) = delete;
  VideoEncoder& operator=(const VideoEncoder&) = delete;

  bool add_frame(const Image& image, std::string* why);
  // Closes the pipe, waits for ffmpeg, and reports its failure.
  bool close(std::string* why);

 private:
  VideoEncoder(int fd, int pid, int width, int height);
  int fd_ = -1;
  int pid_ = -1;
  int width_ = 0;
  int height_ = 0;
};

// Renders an episode as it runs: either one PNG of the first foot-ball contact (the final
// state if the foot never touches the ball) or an MP4 at 30 frames per simulated second.
class EpisodeRecorder : public EpisodeObserver {
 public:
  enum class Mode { first_contact, video };
  // The camera is overview_camera of the first step.
  EpisodeRecorder(Mode mode, std::string path);
  void step(const mjModel& model, const mjData& data, const EpisodeSample& sample) override;
  void finish(const mjModel& model, const mjData& data) override;
  // Whether every frame rendered and the file was written; *why otherwise.
  bool ok(std::string* why) const;

 private:
  bool ensure_renderer(const mjModel& model);
  void capture(const mjModel& model, const mjData& data);
  Mode mode_;
  std::string path_;
  CameraView view_;
  std::unique_ptr<OffscreenRenderer> renderer_;
  std::unique_ptr<VideoEncoder> video_;
  Image frame_;
  bool captured_ = false;
  double next_frame_time_ = 0.0;
  bool started_ = false;
  std::string error_;
};

}  // namespace stoft::sim
