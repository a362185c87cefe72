#include "stoft/sim/render.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string_view>
#include <numbers>

#include "stoft/sim/scene.h"

extern char** environ;

namespace stoft::sim {
namespace {

constexpr double kDegree = 180.0 / std::numbers::pi;

// --- PNG ------------------------------------------------------------------------------------

constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1U) ? 0xedb88320U ^ (c >> 1) : c >> 1;
    table[n] = c;
  }
  return table;
}
constexpr std::array<std::uint32_t, 256> kCrcTable = make_crc_table();

std::uint32_t crc32(const std::uint8_t* data, std::size_t size) {
  std::uint32_t c = 0xffffffffU;
  for (std::size_t i = 0; i < size; ++i) c = kCrcTable[(c ^ data[i]) & 0xffU] ^ (c >> 8);
  return c ^ 0xffffffffU;
}

void put_u32(std::vector<std::uint8_t>& out, std::uint32_t x) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<std::uint8_t>(x >> shift));
}

void put_chunk(std::vector<std::uint8_t>& out, const char* type, const std::vector<std::uint8_t>& data) {
  put_u32(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data.begin(), data.end());
  put_u32(out, crc32(out.data() + start, out.size() - start));
}

// A zlib stream of stored (uncompressed) deflate blocks.
std::vector<std::uint8_t> zlib_stored(const std::vector<std::uint8_t>& raw) {
  std::vector<std::uint8_t> z = {0x78, 0x01};
  constexpr std::size_t kBlock = 65535;
  std::size_t pos = 0;
  do {
    const std::size_t n = std::min(kBlock, raw.size() - pos);
    const bool last = pos + n == raw.size();
    z.push_back(last ? 1 : 0);
    const auto len = static_cast<std::uint16_t>(n);
    const auto nlen = static_cast<std::uint16_t>(~len);
    z.push_back(static_cast<std::uint8_t>(len & 0xff));
    z.push_back(static_cast<std::uint8_t>(len >> 8));
    z.push_back(static_cast<std::uint8_t>(nlen & 0xff));
    z.push_back(static_cast<std::uint8_t>(nlen >> 8));
    z.insert(z.end(), raw.begin() + static_cast<std::ptrdiff_t>(pos),
             raw.begin() + static_cast<std::ptrdiff_t>(pos + n));
    pos += n;
  } while (pos < raw.size());
  std::uint32_t a = 1, b = 0;
  for (const std::uint8_t byte : raw) {
    a = (a + byte) % 65521U;
    b = (b + a) % 65521U;
  }
  put_u32(z, (b << 16) | a);
  return z;
}

// --- EGL ------------------------------------------------------------------------------------

std::string egl_error(const char* what) {
  char code[16];
  std::snprintf(code, sizeof code, "0x%04x", static_cast<unsigned>(eglGetError()));
  return std::string(what) + " failed (EGL error " + code + ")";
}

bool write_all(int fd, const std::uint8_t* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

std::vector<std::uint8_t> encode_png(const Image& image) {
  std::vector<std::uint8_t> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<std::uint8_t> header;
  put_u32(header, static_cast<std::uint32_t>(image.width));
  put_u32(header, static_cast<std::uint32_t>(image.height));
  header.insert(header.end(), {8, 2, 0, 0, 0});  // depth 8, RGB, deflate, no filter, no interlace
  put_chunk(out, "IHDR", header);
  const std::size_t stride = static_cast<std::size_t>(image.width) * 3;
  std::vector<std::uint8_t> raw;
  raw.reserve((stride + 1) * static_cast<std::size_t>(image.height));
  for (int y = 0; y < image.height; ++y) {
    raw.push_back(0);  // filter type None
    const auto row = image.rgb.begin() + static_cast<std::ptrdiff_t>(stride * static_cast<std::size_t>(y));
    raw.insert(raw.end(), row, row + static_cast<std::ptrdiff_t>(stride));
  }
  put_chunk(out, "IDAT", zlib_stored(raw));
  put_chunk(out, "IEND", {});
  return out;
}

bool write_png(const std::string& path, const Image& image, std::string* why) {
  const std::vector<std::uint8_t> png = encode_png(image);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  out.close();
  if (!out) {
    if (why) *why = "cannot write '" + path + "'";
    return false;
  }
  return true;
}

CameraView overview_camera(const mjModel& model, const mjData& data) {
  auto body = [&](const char* name) {
    const int id = mj_name2id(&model, mjOBJ_BODY, name);
    return id < 0 ? Eigen::Vector3d::Zero().eval()
                  : Eigen::Vector3d(data.xpos[3 * id], data.xpos[3 * id + 1], data.xpos[3 * id + 2]);
  };
  const Eigen::Vector3d ball = body(kBallBody);
  const Eigen::Vector3d goal = body("goal");
  Eigen::Vector3d hip = ball;
  const int foot = mj_name2id(&model, mjOBJ_BODY, kFootBody);
  // A whole robot instead of the lab's foot: the free body that is not the ball (its base).
  int robot = -1;
  const int ball_id = mj_name2id(&model, mjOBJ_BODY, kBallBody);
  for (int b = 1; foot < 0 && robot < 0 && b < model.nbody; ++b) {
    if (b != ball_id && model.body_jntnum[b] > 0 && model.jnt_type[model.body_jntadr[b]] == mjJNT_FREE) robot = b;
  }
  if (foot >= 0) hip = Eigen::Vector3d(model.body_pos[3 * foot], model.body_pos[3 * foot + 1], 0.0);
  if (robot >= 0) hip = Eigen::Vector3d(data.xpos[3 * robot], data.xpos[3 * robot + 1], 0.0);
  Eigen::Vector3d shot = goal - ball;
  shot.z() = 0.0;
  const double length = std::max(shot.norm(), 1.0);
  CameraView view;
  view.lookat = ball + 0.4 * (goal - ball);
  view.lookat.z() = 0.2;
  if (robot >= 0) {
    // The robot, the ball and the goal: centred between the robot and the goal, higher up.
    view.lookat = hip + 0.4 * (goal - hip);
    view.lookat.z() = 0.4;
    view.azimuth = std::atan2(shot.y(), shot.x()) * kDegree + 55.0;
    view.elevation = -18.0;
    view.distance = 0.75 * length + 1.6;
    return view;
  }
  // From the right of the shot line and behind the robot, looking along the shot.
  view.azimuth = std::atan2(shot.y(), shot.x()) * kDegree + 35.0;
  view.elevation = -22.0;
  view.distance = 0.7 * length + 0.4 * (ball - hip).norm() + 0.6;
  return view;
}

struct OffscreenRenderer::State {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  bool scene_made = false, context_made = false;
  mjvScene scene;
  mjrContext render_context;
  mjvOption option;
  ~State() {
    if (context != EGL_NO_CONTEXT) eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context);
    if (context_made) mjr_freeContext(&render_context);
    if (scene_made) mjv_freeScene(&scene);
    if (context != EGL_NO_CONTEXT) {
      eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(display, context);
    }
    if (display != EGL_NO_DISPLAY) eglTerminate(display);
  }
};

OffscreenRenderer::OffscreenRenderer(std::unique_ptr<State> state) : state_(std::move(state)) {}
OffscreenRenderer::~OffscreenRenderer() = default;

std::unique_ptr<OffscreenRenderer> OffscreenRenderer::create(const mjModel& model, std::string* why) {
  auto fail = [why](const std::string& message) {
    if (why) *why = message;
    return std::unique_ptr<OffscreenRenderer>();
  };
  auto state = std::make_unique<State>();
  // The surfaceless platform needs no display server; fall back to the default display.
  const auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (get_platform_display != nullptr) {
    state->display = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  }
  if (state->display == EGL_NO_DISPLAY) state->display = eglGetDisplay(EGL_DEFAULT_DISPLAY);
  if (state->display == EGL_NO_DISPLAY) return fail("no EGL display (install libegl-mesa0)");
  EGLint major = 0, minor = 0;
  if (eglInitialize(state->display, &major, &minor) != EGL_TRUE) {
    state->display = EGL_NO_DISPLAY;
    return fail(egl_error("eglInitialize"));
  }
  // MuJoCo draws into its own framebuffer object, so the config needs no surface at all; the
  // surfaceless platform offers pbuffer configs (eglChooseConfig's default asks for windows).
  const EGLint attributes[] = {EGL_RED_SIZE,        8, EGL_GREEN_SIZE,   8, EGL_BLUE_SIZE, 8,
                               EGL_ALPHA_SIZE,      8, EGL_DEPTH_SIZE,   24,
                               EGL_SURFACE_TYPE,    EGL_PBUFFER_BIT,
                               EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,   EGL_NONE};
  EGLConfig config = nullptr;
  EGLint count = 0;
  if (eglChooseConfig(state->display, attributes, &config, 1, &count) != EGL_TRUE || count < 1) {
    return fail(egl_error("eglChooseConfig (8-bit RGBA, 24-bit depth, pbuffer, desktop OpenGL)"));
  }
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) return fail(egl_error("eglBindAPI(OpenGL)"));
  state->context = eglCreateContext(state->display, config, EGL_NO_CONTEXT, nullptr);
  if (state->context == EGL_NO_CONTEXT) return fail(egl_error("eglCreateContext"));
  if (eglMakeCurrent(state->display, EGL_NO_SURFACE, EGL_NO_SURFACE, state->context) != EGL_TRUE) {
    return fail(egl_error("eglMakeCurrent without a surface"));
  }
  mjv_defaultOption(&state->option);
  mjv_defaultScene(&state->scene);
  mjv_makeScene(&model, &state->scene, 1000);
  state->scene_made = true;
  mjr_defaultContext(&state->render_context);
  mjr_makeContext(&model, &state->render_context, mjFONTSCALE_100);
  state->context_made = true;
  mjr_setBuffer(mjFB_OFFSCREEN, &state->render_context);
  if (state->render_context.currentBuffer != mjFB_OFFSCREEN) {
    return fail("MuJoCo could not select its offscreen buffer");
  }
  return std::unique_ptr<OffscreenRenderer>(new OffscreenRenderer(std::move(state)));
}

bool OffscreenRenderer::render(const mjModel& model, const mjData& data, const CameraView& view,
                               Image* image, std::string* why) {
  mjvCamera camera;
  mjv_defaultCamera(&camera);
  camera.type = mjCAMERA_FREE;
  for (int i = 0; i < 3; ++i) camera.lookat[i] = view.lookat[i];
  camera.distance = view.distance;
  camera.azimuth = view.azimuth;
  camera.elevation = view.elevation;
  return render_with(model, data, camera, image, why);
}

bool OffscreenRenderer::render_camera(const mjModel& model, const mjData& data, int camera_id,
                                      Image* image, std::string* why) {
  if (camera_id < 0 || camera_id >= model.ncam) {
    if (why) *why = "camera: no camera " + std::to_string(camera_id) + " in the model";
    return false;
  }
  mjvCamera camera;
  mjv_defaultCamera(&camera);
  camera.type = mjCAMERA_FIXED;
  camera.fixedcamid = camera_id;
  return render_with(model, data, camera, image, why);
}

bool OffscreenRenderer::render_with(const mjModel& model, const mjData& data, mjvCamera& camera,
                                    Image* image, std::string* why) {
  State& s = *state_;
  if (eglMakeCurrent(s.display, EGL_NO_SURFACE, EGL_NO_SURFACE, s.context) != EGL_TRUE) {
    if (why) *why = egl_error("eglMakeCurrent");
    return false;
  }
  // mjv_updateScene takes mjData* in MuJoCo 2.2 but only reads it.
  mjv_updateScene(&model, const_cast<mjData*>(&data), &s.option, nullptr, &camera, mjCAT_ALL, &s.scene);
  const mjrRect viewport = {0, 0, s.render_context.offWidth, s.render_context.offHeight};
  mjr_render(viewport, &s.scene, &s.render_context);
  image->width = viewport.width;
  image->height = viewport.height;
  const std::size_t stride = static_cast<std::size_t>(viewport.width) * 3;
  std::vector<std::uint8_t> bottom_up(stride * static_cast<std::size_t>(viewport.height));
  mjr_readPixels(bottom_up.data(), nullptr, viewport, &s.render_context);
  image->rgb.resize(bottom_up.size());
  for (int y = 0; y < viewport.height; ++y) {
    std::memcpy(image->rgb.data() + stride * static_cast<std::size_t>(y),
                bottom_up.data() + stride * static_cast<std::size_t>(viewport.height - 1 - y), stride);
  }
  return true;
}

bool ffmpeg_available() {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  const std::string_view dirs(path);
  std::size_t begin = 0;
  for (;;) {
    const std::size_t colon = dirs.find(':', begin);
    const std::string_view dir = dirs.substr(begin, colon == std::string_view::npos ? dirs.npos : colon - begin);
    const std::filesystem::path candidate = std::filesystem::path(dir.empty() ? "." : dir) / "ffmpeg";
    if (::access(candidate.c_str(), X_OK) == 0) return true;
    if (colon == std::string_view::npos) return false;
    begin = colon + 1;
  }
}

VideoEncoder::VideoEncoder(int fd, int pid, int width, int height)
    : fd_(fd), pid_(pid), width_(width), height_(height) {}

VideoEncoder::~VideoEncoder() { close(nullptr); }

std::unique_ptr<VideoEncoder> VideoEncoder::open(const std::string& path, int width, int height,
                                                 int fps, std::string* why) {
  auto fail = [why](const std::string& message) {
    if (why) *why = message;
    return std::unique_ptr<VideoEncoder>();
  };
  if (!ffmpeg_available()) return fail("ffmpeg is not on PATH (Debian: apt-get install ffmpeg)");
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return fail(std::string("pipe: ") + std::strerror(errno));
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  const std::string rate = std::to_string(fps);
  std::vector<std::string> args = {"ffmpeg", "-y", "-loglevel", "error", "-f", "rawvideo",
                                   "-pixel_format", "rgb24", "-video_size", size, "-framerate",
                                   rate, "-i", "-", "-c:v", "libx264", "-pix_fmt", "yuv420p",
                                   path};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  const int spawned = posix_spawnp(&pid, "ffmpeg", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[0]);
  if (spawned != 0) {
    ::close(fds[1]);
    return fail(std::string("cannot start ffmpeg: ") + std::strerror(spawned));
  }
  return std::unique_ptr<VideoEncoder>(new VideoEncoder(fds[1], pid, width, height));
}

bool VideoEncoder::add_frame(const Image& image, std::string* why) {
  if (fd_ < 0 || image.width != width_ || image.height != height_) {
    if (why) *why = "video frame of the wrong size or encoder closed";
    return false;
  }
  // A dead ffmpeg must not kill us with SIGPIPE: block it for this thread while writing and
  // discard one that arrived.
  sigset_t pipe_set, old_set;
  sigemptyset(&pipe_set);
  sigaddset(&pipe_set, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_set, &old_set);
  const bool written = write_all(fd_, image.rgb.data(), image.rgb.size());
  const int saved = errno;
  if (!written && saved == EPIPE) {
    const timespec zero = {0, 0};
    sigtimedwait(&pipe_set, nullptr, &zero);
  }
  pthread_sigmask(SIG_SETMASK, &old_set, nullptr);
  if (!written) {
    if (why) *why = std::string("ffmpeg stopped reading frames: ") + std::strerror(saved);
    return false;
  }
  return true;
}

bool VideoEncoder::close(std::string* why) {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  if (pid_ < 0) return true;
  int status = 0;
  pid_t waited = -1;
  do {
    waited = ::waitpid(pid_, &status, 0);
  } while (waited < 0 && errno == EINTR);
  pid_ = -1;
  if (waited < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    if (why) {
      *why = "ffmpeg failed (exit status " +
             std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")";
    }
    return false;
  }
  return true;
}

EpisodeRecorder::EpisodeRecorder(Mode mode, std::string path) : mode_(mode), path_(std::move(path)) {}

bool EpisodeRecorder::ensure_renderer(const mjModel& model) {
  if (renderer_) return true;
  if (!error_.empty()) return false;
  renderer_ = OffscreenRenderer::create(model, &error_);
  return renderer_ != nullptr;
}

void EpisodeRecorder::capture(const mjModel& model, const mjData& data) {
  if (!ensure_renderer(model)) return;
  if (!renderer_->render(model, data, view_, &frame_, &error_)) {
    renderer_.reset();
    return;
  }
  captured_ = true;
  if (mode_ == Mode::video) {
    if (!video_) video_ = VideoEncoder::open(path_, frame_.width, frame_.height, 30, &error_);
    if (video_ && !video_->add_frame(frame_, &error_)) video_.reset();
  }
}

void EpisodeRecorder::step(const mjModel& model, const mjData& data, const EpisodeSample& sample) {
  if (!error_.empty()) return;
  if (!started_) {
    started_ = true;
    view_ = overview_camera(model, data);
    next_frame_time_ = sample.t;
  }
  if (mode_ == Mode::first_contact) {
    if (sample.foot_contact && !captured_) capture(model, data);
    return;
  }
  if (sample.t + 1e-9 >= next_frame_time_) {
    capture(model, data);
    next_frame_time_ += 1.0 / 30.0;
  }
}

void EpisodeRecorder::finish(const mjModel& model, const mjData& data) {
  if (!error_.empty()) return;
  if (!started_) view_ = overview_camera(model, data);
  if (mode_ == Mode::first_contact) {
    if (!captured_) capture(model, data);
    if (error_.empty()) write_png(path_, frame_, &error_);
    return;
  }
  capture(model, data);
  if (video_) {
    video_->close(&error_);
    video_.reset();
  }
}

bool EpisodeRecorder::ok(std::string* why) const {
  if (!error_.empty()) {
    if (why) *why = error_;
    return false;
  }
  if (!captured_) {
    if (why) *why = "no frame was rendered";
    return false;
  }
  return true;
}

}  // namespace stoft::sim
