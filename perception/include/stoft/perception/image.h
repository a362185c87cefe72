#pragma once
// Images as perception takes them: 8-bit RGB, rows top to bottom, tightly packed. A view
// borrows the pixels; an RgbImage owns them.

#include <cstdint>
#include <string>
#include <vector>

namespace stoft::perception {

struct ImageView {
  int width = 0;
  int height = 0;
  const std::uint8_t* rgb = nullptr;  // width * height * 3 bytes
};

struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;
  ImageView view() const { return ImageView{width, height, rgb.data()}; }
};

// False with the reason when the view has no pixels or a size out of [16, 8192].
bool check_image(const ImageView& image, std::string* why);

// Camera imperfections applied to a rendered frame: lens blur (a Gaussian of this standard
// deviation in pixels, 0 = none) then sensor noise (Gaussian per channel, in 8-bit levels),
// drawn from `seed`.
struct ImageEffects {
  double blur_sigma = 0.0;
  double noise_sigma = 0.0;
  // Motion blur: a box of this many pixels along the direction below (0 = none).
  double motion_blur_px = 0.0;
  double motion_blur_angle = 0.0;  // rad, in the image (0 = along u)
  bool validate(std::string* why) const;
  bool any() const { return blur_sigma > 0.0 || noise_sigma > 0.0 || motion_blur_px > 0.0; }
};
void apply_effects(const ImageEffects& effects, std::uint64_t seed, RgbImage* image);

// OpenCV's RGB -> HSV of the whole frame into *hsv (3 bytes per pixel): the benchmarks'
// reference pass.
void rgb_to_hsv(const ImageView& image, std::vector<std::uint8_t>* hsv);

// PNG through OpenCV (compressed); false with the reason.
bool write_png(const std::string& path, const ImageView& image, std::string* why);
bool read_png(const std::string& path, RgbImage* image, std::string* why);

}  // namespace stoft::perception
