#include "stoft/perception/image.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace stoft::perception {
namespace {

bool fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

}  // namespace

bool check_image(const ImageView& image, std::string* why) {
  if (image.rgb == nullptr) return fail(why, "image: no pixels");
  if (image.width < 16 || image.height < 16 || image.width > 8192 || image.height > 8192) {
    return fail(why, "image: size " + std::to_string(image.width) + "x" +
                         std::to_string(image.height) + " is outside [16, 8192]");
  }
  return true;
}

bool ImageEffects::validate(std::string* why) const {
  if (!std::isfinite(blur_sigma) || blur_sigma < 0.0 || blur_sigma > 20.0) {
    return fail(why, "blur_sigma: must be in [0, 20] pixels");
  }
  if (!std::isfinite(noise_sigma) || noise_sigma < 0.0 || noise_sigma > 64.0) {
    return fail(why, "noise_sigma: must be in [0, 64] levels");
  }
  if (!std::isfinite(motion_blur_px) || motion_blur_px < 0.0 || motion_blur_px > 50.0) {
    return fail(why, "motion_blur_px: must be in [0, 50] pixels");
  }
  if (!std::isfinite(motion_blur_angle)) return fail(why, "motion_blur_angle: must be finite");
  return true;
}

void apply_effects(const ImageEffects& e, std::uint64_t seed, RgbImage* image) {
  cv::Mat m(image->height, image->width, CV_8UC3, image->rgb.data());
  if (e.motion_blur_px >= 1.0) {
    const int n = static_cast<int>(std::ceil(e.motion_blur_px)) | 1;
    cv::Mat kernel = cv::Mat::zeros(n, n, CV_32F);
    const double c = std::cos(e.motion_blur_angle), s = std::sin(e.motion_blur_angle);
    const int samples = 4 * n;
    for (int i = 0; i < samples; ++i) {
      const double t = (static_cast<double>(i) / (samples - 1) - 0.5) * e.motion_blur_px;
      const int x = static_cast<int>(std::lround(0.5 * (n - 1) + t * c));
      const int y = static_cast<int>(std::lround(0.5 * (n - 1) + t * s));
      kernel.at<float>(std::clamp(y, 0, n - 1), std::clamp(x, 0, n - 1)) += 1.0F;
    }
    kernel /= cv::sum(kernel)[0];
    cv::filter2D(m, m, -1, kernel, cv::Point(-1, -1), 0.0, cv::BORDER_REPLICATE);
  }
  if (e.blur_sigma > 0.0) cv::GaussianBlur(m, m, cv::Size(0, 0), e.blur_sigma);
  if (e.noise_sigma > 0.0) {
    cv::RNG rng(seed == 0 ? 0x9e3779b97f4a7c15ULL : seed);
    cv::Mat noise(m.size(), CV_16SC3);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, e.noise_sigma);
    cv::Mat wide;
    m.convertTo(wide, CV_16SC3);
    wide += noise;
    wide.convertTo(m, CV_8UC3);  // saturates to [0, 255]
  }
}

void rgb_to_hsv(const ImageView& image, std::vector<std::uint8_t>* hsv) {
  hsv->resize(static_cast<std::size_t>(image.width) * image.height * 3);
  const cv::Mat in(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.rgb));
  cv::Mat out(image.height, image.width, CV_8UC3, hsv->data());
  cv::cvtColor(in, out, cv::COLOR_RGB2HSV);
}

bool write_png(const std::string& path, const ImageView& image, std::string* why) {
  if (!check_image(image, why)) return false;
  const cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.rgb));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  bool ok = false;
  try {
    ok = cv::imwrite(path, bgr, {cv::IMWRITE_PNG_COMPRESSION, 9});
  } catch (const cv::Exception&) {
    ok = false;
  }
  return ok || fail(why, "cannot write '" + path + "'");
}

bool read_png(const std::string& path, RgbImage* image, std::string* why) {
  if (!std::filesystem::is_regular_file(path)) return fail(why, "'" + path + "': no such file");
  cv::Mat bgr;
  try {
    bgr = cv::imread(path, cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    bgr.release();
  }
  if (bgr.empty()) return fail(why, "'" + path + "': not an image OpenCV can read");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  image->width = rgb.cols;
  image->height = rgb.rows;
  image->rgb.assign(rgb.data, rgb.data + rgb.total() * 3);
  return check_image(image->view(), why);
}

}  // namespace stoft::perception
