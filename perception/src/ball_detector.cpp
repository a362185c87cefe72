#include "stoft/perception/ball_detector.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Dense>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace stoft::perception {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

// A cone fitted to boundary rays: unit axis a and cos(alpha) with r . a = cos(alpha).
struct Cone {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double cos_alpha = 1.0;
  bool ok = false;
};

Cone cone_from_w(const Eigen::Vector3d& w) {
  Cone c;
  const double n = w.norm();
  if (!(n > 1.0) || !std::isfinite(n)) return c;
  c.axis = w / n;
  c.cos_alpha = 1.0 / n;
  c.ok = c.axis.z() > 0.0;  // in front of the camera (optical frame)
  return c;
}

// Least squares r_i . w = 1 over the selected rays.
Cone fit_cone(const std::vector<Eigen::Vector3d>& rays, const std::vector<char>& use) {
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  int n = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    if (!use[i]) continue;
    ata.noalias() += rays[i] * rays[i].transpose();
    atb += rays[i];
    ++n;
  }
  if (n < 3) return Cone{};
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(ata);
  if (ldlt.info() != Eigen::Success) return Cone{};
  return cone_from_w(ldlt.solve(atb));
}

// Boundary point residual (radians) to a cone.
double residual(const Eigen::Vector3d& r, const Cone& c) {
  return std::acos(std::clamp(r.dot(c.axis), -1.0, 1.0)) - std::acos(c.cos_alpha);
}

// |residual| < tol to first order: |r . a - cos(alpha)| < tol sin(alpha) (no acos).
struct Band {
  double lo, hi;
  Band(const Cone& c, double tol) {
    const double s = std::sqrt(std::max(0.0, 1.0 - c.cos_alpha * c.cos_alpha));
    lo = c.cos_alpha - tol * s;
    hi = c.cos_alpha + tol * s;
  }
  bool inside(const Eigen::Vector3d& r, const Eigen::Vector3d& axis) const {
    const double d = r.dot(axis);
    return d > lo && d < hi;
  }
};

// Candidate pixels within alpha of a cone's axis (the ball's image) and between alpha_in and
// alpha_out (the ring around it), over the image box bounding the outer cone.
struct RegionCounts {
  int inside = 0, inside_filled = 0, ring = 0, ring_filled = 0;
};

RegionCounts count_region(const cv::Mat& mask, const PinholeCamera& camera, const Eigen::Vector3d& axis,
                          double alpha, double alpha_in, double alpha_out) {
  RegionCounts c;
  const double f = camera.focal();
  const Eigen::Vector2d pp = camera.principal_point();
  const Eigen::Vector2d centre(pp.x() + f * axis.x() / axis.z(), pp.y() + f * axis.y() / axis.z());
  // The outer cone's image lies within f tan(alpha_out) / cos^2(theta) of the centre ray's
  // pixel, theta the axis' angle off the optical axis (cos theta = axis.z).
  const double reach = f * std::tan(alpha_out) / (axis.z() * axis.z()) + 1.0;
  const int W = mask.cols, H = mask.rows;
  const int x0 = std::max(0, static_cast<int>(std::floor(centre.x() - reach)));
  const int x1 = std::min(W - 1, static_cast<int>(std::ceil(centre.x() + reach)));
  const int y0 = std::max(0, static_cast<int>(std::floor(centre.y() - reach)));
  const int y1 = std::min(H - 1, static_cast<int>(std::ceil(centre.y() + reach)));
  // r . a >= cos(angle) |r| for a ray r = ((u - cx) / f, (v - cy) / f, 1), compared squared.
  const double c_ball = std::cos(alpha), c_in = std::cos(alpha_in), c_out = std::cos(alpha_out);
  const double cb2 = c_ball * c_ball, ci2 = c_in * c_in, co2 = c_out * c_out;
  // Big regions are sampled every other pixel in both directions (ratios are what count).
  const int step = reach > 24.0 ? 2 : 1;
  for (int y = y0; y <= y1; y += step) {
    const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    const double ry = (y - pp.y()) / f;
    const double base = axis.y() * ry + axis.z();
    const double ryy = ry * ry + 1.0;
    for (int x = x0; x <= x1; x += step) {
      const double rx = (x - pp.x()) / f;
      const double dot = axis.x() * rx + base;
      if (dot <= 0.0) continue;
      const double d2 = dot * dot, n2 = rx * rx + ryy;
      if (d2 >= cb2 * n2) {
        ++c.inside;
        c.inside_filled += m[x] != 0;
      } else if (d2 <= ci2 * n2 && d2 >= co2 * n2) {
        ++c.ring;
        c.ring_filled += m[x] != 0;
      }
    }
  }
  return c;
}

}  // namespace

bool BallDetectorOptions::validate(std::string* why) const {
  if (!std::isfinite(ball_radius) || ball_radius <= 0.0) return fail(why, "ball_radius: must be > 0");
  if (!(max_saturation > 0.0 && max_saturation < 1.0)) return fail(why, "max_saturation: must be in (0, 1)");
  if (min_value < 0 || min_value > 255) return fail(why, "min_value: must be in [0, 255]");
  if (white_min_value < 0 || white_min_value > 255) return fail(why, "white_min_value: must be in [0, 255]");
  if (!(strict_saturation > 0.0 && strict_saturation <= max_saturation)) {
    return fail(why, "strict_saturation: must be in (0, max_saturation]");
  }
  if (close_px < 1 || close_px > 31) return fail(why, "close_px: must be in [1, 31]");
  if (open_px < 0 || open_px > 31) return fail(why, "open_px: must be in [0, 31]");
  if (!(min_radius_px >= 1.0) || !(max_radius_px > min_radius_px) || !std::isfinite(max_radius_px)) {
    return fail(why, "min_radius_px, max_radius_px: need 1 <= min < max");
  }
  if (!(max_range > 0.0) || !std::isfinite(max_range)) return fail(why, "max_range: must be > 0");
  if (ransac_iterations < 1 || ransac_iterations > 10000) {
    return fail(why, "ransac_iterations: must be in [1, 10000]");
  }
  if (!(inlier_px > 0.0) || !std::isfinite(inlier_px)) return fail(why, "inlier_px: must be > 0");
  if (!(min_confidence >= 0.0 && min_confidence <= 1.0)) return fail(why, "min_confidence: must be in [0, 1]");
  if (!(min_part_confidence >= 0.0 && min_part_confidence <= 1.0)) {
    return fail(why, "min_part_confidence: must be in [0, 1]");
  }
  if (!(outlined_part_coverage >= 0.0 && outlined_part_coverage <= 1.0)) {
    return fail(why, "outlined_part_coverage: must be in [0, 1]");
  }
  if (!(min_outlined_part_confidence >= 0.0 && min_outlined_part_confidence <= 1.0)) {
    return fail(why, "min_outlined_part_confidence: must be in [0, 1]");
  }
  if (!(min_thickness >= 0.0 && min_thickness <= 1.0)) return fail(why, "min_thickness: must be in [0, 1]");
  if (!(min_part_thickness >= 0.0 && min_part_thickness <= 1.0)) {
    return fail(why, "min_part_thickness: must be in [0, 1]");
  }
  if (!(range_agreement > 0.0) || !std::isfinite(range_agreement)) {
    return fail(why, "range_agreement: must be > 0");
  }
  if (!(centre_sigma_px > 0.0) || !(size_sigma_px > 0.0) || !std::isfinite(centre_sigma_px) ||
      !std::isfinite(size_sigma_px)) {
    return fail(why, "centre_sigma_px, size_sigma_px: must be > 0");
  }
  return true;
}

namespace {

// The buffers detect() reuses from frame to frame (they keep their allocations).
struct DetectBuffers {
  cv::Mat mask, closed, opened, white;
  cv::Mat kernel, open_kernel;
  std::vector<std::vector<cv::Point>> contours;
  std::vector<Eigen::Vector3d> rays;
  std::vector<Eigen::Vector2d> pixels;
  std::vector<char> use;
  std::vector<std::uint8_t> mask_bytes, white_bytes;
  bool keep = false;
  std::vector<BallCandidate> kept;
  // Region opening (examine_region) and the strict pass through the net.
  cv::Mat region, dist, dist2, core, strict, strict_closed, smooth;
  std::vector<std::vector<cv::Point>> sub, strict_contours;
  std::vector<cv::Rect> failed;
  cv::Mat thick, thick_dist;  // the thickness check
};

}  // namespace

struct BallDetector::Scratch : DetectBuffers {};

BallDetector::BallDetector(BallDetectorOptions options)
    : options_(options), scratch_(std::make_unique<Scratch>()) {}
BallDetector::~BallDetector() = default;
BallDetector::BallDetector(BallDetector&&) noexcept = default;
BallDetector& BallDetector::operator=(BallDetector&&) noexcept = default;

const std::vector<std::uint8_t>& BallDetector::last_mask() const { return scratch_->mask_bytes; }
const std::vector<std::uint8_t>& BallDetector::last_white_mask() const { return scratch_->white_bytes; }
const std::vector<BallCandidate>& BallDetector::last_candidates() const { return scratch_->kept; }
void BallDetector::keep_candidates(bool keep) { scratch_->keep = keep; }

void localize_ball(const PinholeCamera& camera, const BallDetectorOptions& o,
                   const Eigen::Vector3d& axis, double alpha, BallDetection* out) {
  const Eigen::Vector3d origin = camera.position();
  const double R = o.ball_radius;
  const double f = camera.focal();
  const double sigma_theta = o.centre_sigma_px / f;
  const double sigma_alpha = o.size_sigma_px / f;
  // Size cue: the centre at R / sin(alpha) along the axis; dD/dalpha = -D / tan(alpha).
  const double D = R / std::sin(alpha);
  const double sigma_D = D * sigma_alpha / std::tan(alpha);
  out->size_cue = origin + D * axis;
  out->ground_cue = Eigen::Vector3d::Constant(kNaN);
  out->airborne = true;
  const double h = origin.z() - R;  // camera above the centre plane
  const Eigen::Vector3d horizontal(axis.x(), axis.y(), 0.0);
  const double cos_delta = horizontal.norm();
  const double sin_delta = -axis.z();  // depression of the ray
  if (h > 0.0 && sin_delta > 1e-3 && cos_delta > 1e-6) {
    const Eigen::Vector3d u = horizontal / cos_delta;
    const double rho_g = h * cos_delta / sin_delta;       // ground cue, horizontal range
    const double sigma_g = h * sigma_theta / (sin_delta * sin_delta);
    const double rho_s = D * cos_delta;                   // size cue, horizontal range
    const double sigma_s = sigma_D * cos_delta;
    out->ground_cue = origin + (h / sin_delta) * axis;
    const double disagreement = std::abs(rho_s / rho_g - 1.0);
    out->size_mismatch = disagreement > o.range_agreement;
    if (disagreement <= 2.0 * o.range_agreement) {
      // On the ground: both cues fused, or the ground cue alone when the size is off but
      // not so far off as a ball in the air.
      out->airborne = false;
      const double wg = 1.0 / (sigma_g * sigma_g), ws = out->size_mismatch ? 0.0 : 1.0 / (sigma_s * sigma_s);
      const double rho = (wg * rho_g + ws * rho_s) / (wg + ws);
      const double sigma_rho = 1.0 / std::sqrt(wg + ws);
      const Eigen::Vector3d lateral(-u.y(), u.x(), 0.0);
      const double slant = std::hypot(rho, h);
      const double sigma_lat = slant * sigma_theta;
      out->position = Eigen::Vector3d(origin.x(), origin.y(), R) + rho * u;
      out->covariance = sigma_rho * sigma_rho * u * u.transpose() +
                        sigma_lat * sigma_lat * lateral * lateral.transpose() +
                        Eigen::Vector3d(0, 0, 1e-6).asDiagonal().toDenseMatrix();
      return;
    }
  }
  out->position = out->size_cue;
  const double sigma_lat = D * sigma_theta;
  out->covariance = sigma_D * sigma_D * axis * axis.transpose() +
                    sigma_lat * sigma_lat * (Eigen::Matrix3d::Identity() - axis * axis.transpose());
}

namespace {

// The sector (of 36 around a circle's centre) that a boundary pixel at offset d lies in.
std::size_t sector_of(const Eigen::Vector2d& d) {
  const double a = std::atan2(d.y(), d.x()) + std::numbers::pi;
  return std::min<std::size_t>(35, static_cast<std::size_t>(a / (2.0 * std::numbers::pi) * 36.0));
}

// The pixel of the ray along a cone's (optical-frame) axis.
Eigen::Vector2d pixel_of_axis(const PinholeCamera& camera, double f, const Eigen::Vector3d& axis) {
  return Eigen::Vector2d(camera.principal_point().x() + f * axis.x() / axis.z(),
                         camera.principal_point().y() + f * axis.y() / axis.z());
}

// The RANSAC's winner: its cone and the score it won by (sectors covered, then inliers).
struct Hypothesis {
  Cone cone;
  std::size_t count = 0;
  int sectors = 0;
};

// A fitted circle's fill (candidate pixels on the ball) and share (how little of the ring
// around it is candidate pixels, scaled to [0, 1]).
struct FillShare {
  double fill = 0.0;
  double share = 0.0;
};

// One detect() call: its inputs, the constants derived from them, the RANSAC's random
// stream (one stream over all regions, in the order they are examined) and the best ball.
struct DetectPass {
  DetectBuffers& s;
  const BallDetectorOptions& o;
  const ImageView& image;
  const PinholeCamera& camera;
  BallDetection* out;
  const int W, H;
  const double f;
  const Eigen::Matrix3d world_from_optical;
  const double min_area;
  const double tol;
  std::uint64_t lcg = 0x2545f4914f6cdd1dULL;

  DetectPass(DetectBuffers& scratch, const BallDetectorOptions& options, const ImageView& img,
             const PinholeCamera& cam, BallDetection* result)
      : s(scratch), o(options), image(img), camera(cam), out(result), W(img.width), H(img.height),
        f(cam.focal()), world_from_optical(cam.world_from_optical()),
        min_area(0.3 * std::numbers::pi * options.min_radius_px * options.min_radius_px),
        tol(options.inlier_px / f) {}

  // The next draw in [0, n) of the LCG.
  std::size_t next(std::size_t n) {
    lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<std::size_t>((lcg >> 33) % n);
  }

  // Records a rejected (reason non-empty) or accepted candidate when candidates are kept.
  void drop(BallCandidate& cand, const char* reason) {
    if (!s.keep) return;
    cand.rejected = reason;
    s.kept.push_back(cand);
  }

  // The candidate mask and the stricter white mask of the image.
  void build_masks() {
    s.mask.create(H, W, CV_8U);
    s.white.create(H, W, CV_8U);
    // Low saturation, bright enough: white ball panels (and posts, lines), not grass. The
    // stricter white mask (three quarters of the saturation) keeps the opaque posts, shaded
    // ones too, and drops the translucent net, for the goal detector.
    const int sat_num = static_cast<int>(std::lround(o.max_saturation * 1024.0));
    const int white_value = o.white_min_value;  // and three quarters of the saturation
    for (int y = 0; y < H; ++y) {
      const std::uint8_t* p = image.rgb + static_cast<std::size_t>(y) * W * 3;
      std::uint8_t* m = s.mask.ptr<std::uint8_t>(y);
      std::uint8_t* w = s.white.ptr<std::uint8_t>(y);
      for (int x = 0; x < W; ++x, p += 3) {
        const int hi = std::max({p[0], p[1], p[2]});
        const int lo = std::min({p[0], p[1], p[2]});
        m[x] = (hi >= o.min_value && (hi - lo) * 1024 <= sat_num * hi) ? 255 : 0;
        w[x] = (hi >= white_value && (hi - lo) * 4096 <= 3 * sat_num * hi) ? 255 : 0;
      }
    }
    s.white_bytes.assign(s.white.data, s.white.data + static_cast<std::size_t>(W) * H);
  }

  // Closes the candidate mask (kept for the goal detector), opens it and finds its regions.
  void clean_mask() {
    if (s.kernel.empty() || s.kernel.rows != o.close_px) {
      s.kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(o.close_px, o.close_px));
    }
    cv::morphologyEx(s.mask, s.closed, cv::MORPH_CLOSE, s.kernel);
    s.mask_bytes.assign(s.closed.data, s.closed.data + static_cast<std::size_t>(W) * H);
    if (o.open_px > 1) {
      if (s.open_kernel.empty() || s.open_kernel.rows != o.open_px) {
        s.open_kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(o.open_px, o.open_px));
      }
      cv::morphologyEx(s.closed, s.opened, cv::MORPH_OPEN, s.open_kernel);
    } else {
      s.closed.copyTo(s.opened);
    }
    s.contours.clear();
    s.kept.clear();
    s.failed.clear();
    cv::findContours(s.opened, s.contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  }

  // Boundary rays and pixels of `contour`, half a pixel outwards (contour points are the
  // inner boundary pixels). False when a point lies on the image border: it belongs to the
  // frame, not the ball.
  bool boundary_rays(const std::vector<cv::Point>& contour, const cv::Point2f& enc_centre) {
    s.rays.clear();
    s.pixels.clear();
    // At most ~400 boundary points per region (a stride along long contours) bounds the
    // RANSAC's cost; a ball's arc keeps enough of them.
    const std::size_t stride = (contour.size() + 399) / 400;
    for (std::size_t k = 0; k < contour.size(); k += stride) {
      const cv::Point& q = contour[k];
      if (q.x <= 0 || q.y <= 0 || q.x >= W - 1 || q.y >= H - 1) return false;
      Eigen::Vector2d d(q.x - enc_centre.x, q.y - enc_centre.y);
      const double n = d.norm();
      const Eigen::Vector2d px = n > 1e-9 ? Eigen::Vector2d(q.x + 0.5 * d.x() / n, q.y + 0.5 * d.y() / n)
                                          : Eigen::Vector2d(q.x, q.y);
      s.pixels.push_back(px);
      s.rays.push_back(camera.optical_ray(px.x(), px.y()).normalized());
    }
    return true;
  }

  // RANSAC over three of the n boundary rays: spread around the contour, or close together
  // (a ball merged with a line or a post is a short arc of a long contour). A hypothesis
  // scores by the sectors of its circle its inliers cover (a big circle fitted to a straight
  // edge covers few), then by its inlier count.
  Hypothesis ransac(std::size_t n) {
    Hypothesis best;
    std::array<char, 36> hit{};
    // Long contours (a ball merged with something) get more draws: their arc of ball is short.
    const int iterations = std::max(o.ransac_iterations, std::min<int>(400, static_cast<int>(n / 3)));
    for (int it = 0; it < iterations; ++it) {
      const std::size_t i0 = next(n);
      std::size_t step = 0;
      if (it % 2 == 0) {
        step = n / 4 + next(std::max<std::size_t>(1, n / 8));
      } else {
        step = 3 + next(std::max<std::size_t>(1, std::min<std::size_t>(n / 6, 24)));
      }
      const std::size_t i1 = (i0 + step) % n;
      const std::size_t i2 = (i1 + step) % n;
      Eigen::Matrix3d A;
      A.row(0) = s.rays[i0].transpose();
      A.row(1) = s.rays[i1].transpose();
      A.row(2) = s.rays[i2].transpose();
      const Eigen::FullPivLU<Eigen::Matrix3d> lu(A);
      if (!lu.isInvertible()) continue;
      const Cone c = cone_from_w(lu.solve(Eigen::Vector3d::Ones()));
      if (!c.ok) continue;
      const double r_px = f * std::tan(std::acos(c.cos_alpha));
      if (r_px < o.min_radius_px || r_px > o.max_radius_px) continue;
      const Eigen::Vector2d cc = pixel_of_axis(camera, f, c.axis);
      hit.fill(0);
      std::size_t count = 0;
      const Band band(c, tol);
      for (std::size_t i = 0; i < n; ++i) {
        if (!band.inside(s.rays[i], c.axis)) continue;
        ++count;
        hit[sector_of(s.pixels[i] - cc)] = 1;
      }
      int sectors = 0;
      for (const char h : hit) sectors += h;
      if (sectors > best.sectors || (sectors == best.sectors && count > best.count)) {
        best.sectors = sectors;
        best.count = count;
        best.cone = c;
      }
    }
    return best;
  }

  // Three least-squares refits on the inliers of `best`; marks the final inliers in s.use
  // and counts them into *inliers.
  Cone refine(const Cone& best, std::size_t n, int* inliers) {
    s.use.assign(n, 0);
    Cone cone = best;
    for (int refine = 0; refine < 3; ++refine) {
      for (std::size_t i = 0; i < n; ++i) s.use[i] = std::abs(residual(s.rays[i], cone)) < tol;
      const Cone fitted = fit_cone(s.rays, s.use);
      if (!fitted.ok) break;
      cone = fitted;
    }
    *inliers = 0;
    for (std::size_t i = 0; i < n; ++i) {
      s.use[i] = std::abs(residual(s.rays[i], cone)) < tol;
      *inliers += s.use[i];
    }
    return cone;
  }

  // Coverage: the share of 36 sectors around `centre` holding an inlier.
  double coverage(const Eigen::Vector2d& centre, std::size_t n) const {
    std::array<char, 36> sectors{};
    for (std::size_t i = 0; i < n; ++i) {
      if (!s.use[i]) continue;
      sectors[sector_of(s.pixels[i] - centre)] = 1;
    }
    double coverage = 0.0;
    for (const char c : sectors) coverage += c;
    return coverage / 36.0;
  }

  // Fill and ring, tested in ray space: a pixel is on the ball when its ray lies within
  // alpha of the axis (the exact perspective ellipse; an off-axis ball's image is
  // stretched by up to 1 / cos^2 of its angle off the optical axis, which an image-space
  // circle of radius f tan(alpha) would cut). Fill: candidate pixels on the ball. Ring:
  // candidate pixels between 1.2 and 1.5 alpha (at least 2 and 4 pixels out): a ball has
  // background there; a patch of a larger white region (the net, a post's side) does not.
  FillShare fill_and_ring(const cv::Mat& check, const Eigen::Vector3d& axis, double alpha) const {
    const double alpha_in = std::max(1.2 * alpha, alpha + 2.0 / f);
    const double alpha_out = std::max(1.5 * alpha, alpha + 4.0 / f);
    const RegionCounts counts = count_region(check, camera, axis, alpha, alpha_in, alpha_out);
    FillShare r;
    r.fill = counts.inside > 0 ? static_cast<double>(counts.inside_filled) / counts.inside : 0.0;
    const double ring_fill = counts.ring > 0 ? static_cast<double>(counts.ring_filled) / counts.ring : 1.0;
    r.share = std::clamp((0.6 - ring_fill) / 0.4, 0.0, 1.0);
    return r;
  }

  // Thickness over the radius: a ball's pixels hold a disc of about its radius (half of it
  // when a leg hides half the ball); a piece of the goal's frame (a post-bar corner, a post's
  // foot) that passes the other checks is only a post's width thick. The deepest pixel of
  // `solid` within the radius of the centre, by its distance to the nearest empty pixel.
  double thickness(const cv::Mat& solid, const Eigen::Vector2d& centre, double r_px) {
    const int reach = static_cast<int>(std::ceil(r_px)) + 2;
    const cv::Rect roi = cv::Rect(static_cast<int>(std::lround(centre.x())) - reach,
                                  static_cast<int>(std::lround(centre.y())) - reach, 2 * reach + 1,
                                  2 * reach + 1) &
                         cv::Rect(0, 0, W, H);
    cv::copyMakeBorder(solid(roi), s.thick, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::distanceTransform(s.thick, s.thick_dist, cv::DIST_L2, cv::DIST_MASK_5);
    double deepest = 0.0;
    const double r2 = r_px * r_px + 1.0;
    for (int y = 0; y < s.thick_dist.rows; ++y) {
      const float* dy = s.thick_dist.ptr<float>(y);
      const double py = roi.y + y - 1 - centre.y();
      for (int x = 0; x < s.thick_dist.cols; ++x) {
        const double px = roi.x + x - 1 - centre.x();
        if (px * px + py * py <= r2) deepest = std::max(deepest, static_cast<double>(dy[x]));
      }
    }
    return deepest / r_px;
  }

  // Keeps `d` as the result when it beats the best so far (confidence, then radius); the
  // candidate count stays the call's.
  void offer(const BallDetection& d) {
    if (!out->found || d.confidence > out->confidence ||
        (d.confidence == out->confidence && d.radius_px > out->radius_px)) {
      const int candidates = out->candidates;
      *out = d;
      out->candidates = candidates;
    }
  }

  // The confidence a candidate of `source` needs: a whole region min_confidence; a part
  // min_part_confidence, or less when its outline is seen and its size agrees with its range.
  double min_confidence_of(int source, const BallDetection& d) const {
    if (source == 0) return o.min_confidence;
    const bool outlined = !d.airborne && !d.size_mismatch && d.coverage >= o.outlined_part_coverage;
    return outlined ? std::min(o.min_part_confidence, o.min_outlined_part_confidence) : o.min_part_confidence;
  }

  // One region's boundary `contour`: the cone fit and its checks against `check` (the
  // mask the region came from, closed). True when it made an accepted candidate.
  bool examine(const std::vector<cv::Point>& contour, const cv::Mat& check, int source) {
    if (contour.size() < 8) return false;
    const double area = cv::contourArea(contour);
    if (area < min_area) return false;
    // The bounding box's centre and half its longer side stand in for the enclosing circle
    // (cv::minEnclosingCircle takes hundreds of milliseconds on a long line's contour).
    const cv::Rect box = cv::boundingRect(contour);
    const cv::Point2f enc_centre(box.x + 0.5F * (box.width - 1), box.y + 0.5F * (box.height - 1));
    const float enc_radius = 0.5F * static_cast<float>(std::max(box.width, box.height));
    if (enc_radius < o.min_radius_px * 0.8 || enc_radius > o.max_radius_px * 1.5) return false;
    ++out->candidates;
    BallCandidate cand;
    cand.source = source;
    cand.box_min = Eigen::Vector2d(box.x, box.y);
    cand.box_max = Eigen::Vector2d(box.x + box.width - 1, box.y + box.height - 1);
    if (!boundary_rays(contour, enc_centre)) return false;
    const std::size_t n = s.rays.size();
    if (n < 8) {
      drop(cand, "fewer than 8 boundary points off the border");
      return false;
    }
    const Hypothesis best = ransac(n);
    if (!best.cone.ok || best.count < 6) {
      drop(cand, "no circle hypothesis with 6 inliers");
      return false;
    }
    int inliers = 0;
    const Cone cone = refine(best.cone, n, &inliers);
    const double alpha = std::acos(cone.cos_alpha);
    const double r_px = f * std::tan(alpha);
    cand.radius_px = r_px;
    if (r_px < o.min_radius_px || r_px > o.max_radius_px || inliers < 6) {
      drop(cand, "refined circle out of the radius range or under 6 inliers");
      return false;
    }
    const Eigen::Vector2d centre = pixel_of_axis(camera, f, cone.axis);
    const double cov = coverage(centre, n);
    const FillShare fs = fill_and_ring(check, cone.axis, alpha);
    cand.centre = centre;
    cand.coverage = cov;
    cand.fill = fs.fill;
    cand.share = fs.share;
    BallDetection d;
    d.found = true;
    d.centre = centre;
    d.radius_px = r_px;
    d.coverage = cov;
    d.inliers = inliers;
    localize_ball(camera, o, world_from_optical * cone.axis, alpha, &d);
    if (!d.position.allFinite() || d.position.z() < -o.ball_radius || d.position.z() > 5.0) {
      drop(cand, "localized below the ground or above 5 m");
      return false;
    }
    if ((d.position - camera.position()).head<2>().norm() > o.max_range) {
      drop(cand, "beyond max_range");
      return false;
    }
    // The opaque-white mask (no net) for the regions of the first pass; the strict pass's
    // own mask (the net dropped already) for its regions.
    cand.thickness = thickness(source >= 2 ? check : s.white, centre, r_px);
    if (cand.thickness < (source == 0 ? o.min_thickness : o.min_part_thickness)) {
      drop(cand, "thinner than min_thickness (a piece of a post or bar)");
      return false;
    }
    const double agree = d.airborne ? 0.4 : d.size_mismatch ? 0.8 : 1.0;
    d.confidence = std::min(1.0, cov / 0.6) * fs.share * std::min(1.0, fs.fill / 0.45) * agree;
    cand.agree = agree;
    cand.confidence = d.confidence;
    // Parts left by the opening and regions of the strict pass are pieces of something
    // larger (a goal's corner, a line's end can pass for a ball): they need more.
    if (d.confidence < min_confidence_of(source, d)) {
      drop(cand, "confidence under min_confidence");
      return false;
    }
    drop(cand, "");
    offer(d);
    return true;
  }

  // A region whose thickest part is much thicker than the rest (a ball with a field line
  // through it, a ball against a post) is opened by a disc of a bit over half its inscribed
  // radius: a disc survives an opening by a smaller disc unchanged, the thin parts do not.
  // True when the opened parts (left in s.sub) replace region i: they lose more than a
  // tenth of its area.
  bool open_region(const std::vector<std::vector<cv::Point>>& contours, std::size_t i) {
    const std::vector<cv::Point>& contour = contours[i];
    const cv::Rect box = cv::boundingRect(contour);
    const double enc = 0.5 * std::max(box.width, box.height);
    const double area = cv::contourArea(contour);
    if (enc < o.min_radius_px * 0.8 || area < min_area || area > 0.75 * std::numbers::pi * enc * enc) {
      return false;
    }
    const cv::Point pad(2, 2);
    s.region.create(box.height + 4, box.width + 4, CV_8U);
    s.region.setTo(0);
    cv::drawContours(s.region, contours, static_cast<int>(i), cv::Scalar(255), cv::FILLED, cv::LINE_8,
                     cv::noArray(), 0, pad - box.tl());
    cv::distanceTransform(s.region, s.dist, cv::DIST_L2, cv::DIST_MASK_5);
    double dmax = 0.0;
    cv::minMaxLoc(s.dist, nullptr, &dmax);
    const double t = 0.55 * dmax;
    if (t < 1.5) return false;
    // Erosion: the pixels deeper than t; dilation: within t of one of them (and in the region).
    cv::compare(s.dist, t, s.core, cv::CMP_LE);  // 0 on the eroded set, for its distance map
    cv::distanceTransform(s.core, s.dist2, cv::DIST_L2, cv::DIST_MASK_5);
    cv::compare(s.dist2, t + 0.5, s.core, cv::CMP_LE);
    cv::bitwise_and(s.core, s.region, s.core);
    const int kept_area = cv::countNonZero(s.core);
    if (kept_area >= 0.9 * cv::countNonZero(s.region)) return false;
    s.sub.clear();
    cv::findContours(s.core, s.sub, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE, box.tl() - pad);
    return true;
  }

  // Region i of `contours`, whole or by its opened parts (source + 1). True when it made an
  // accepted candidate.
  bool examine_region(const std::vector<std::vector<cv::Point>>& contours, std::size_t i,
                      const cv::Mat& check, int source) {
    if (contours[i].size() < 8) return false;
    if (!open_region(contours, i)) return examine(contours[i], check, source);
    bool any = false;
    for (const std::vector<cv::Point>& part : s.sub) any = examine(part, check, source + 1) || any;
    return any;
  }

  // The regions of the candidate mask; the big ones with no ball are kept in s.failed.
  void first_pass() {
    for (std::size_t i = 0; i < s.contours.size(); ++i) {
      if (examine_region(s.contours, i, s.closed, 0)) continue;
      // A region with no ball in it may hold one seen through the goal's translucent net (the
      // net over the grass passes max_saturation): the region again at the strict saturation
      // of a noise-smoothed image, which keeps the ball and drops the net.
      const cv::Rect box = cv::boundingRect(s.contours[i]);
      if (std::max(box.width, box.height) < 4.0 * o.min_radius_px) continue;
      s.failed.push_back(box);
    }
  }

  // The strict mask (and its closing) over a failed region's box and a margin around it.
  void strict_mask(const cv::Mat& rgb, const cv::Rect& box, int strict_num) {
    const cv::Rect roi = cv::Rect(box.x - 3, box.y - 3, box.width + 6, box.height + 6) & cv::Rect(0, 0, W, H);
    cv::blur(rgb(roi), s.smooth, cv::Size(3, 3));
    cv::Mat strict = s.strict(roi);
    for (int y = 0; y < roi.height; ++y) {
      const std::uint8_t* p = s.smooth.ptr<std::uint8_t>(y);
      const std::uint8_t* m = s.closed.ptr<std::uint8_t>(roi.y + y) + roi.x;
      std::uint8_t* q = strict.ptr<std::uint8_t>(y);
      for (int x = 0; x < roi.width; ++x, p += 3) {
        const int hi = std::max({p[0], p[1], p[2]});
        const int lo = std::min({p[0], p[1], p[2]});
        q[x] = (m[x] && hi >= o.min_value && (hi - lo) * 1024 <= strict_num * hi) ? 255 : 0;
      }
    }
    cv::Mat closed = s.strict_closed(roi);
    cv::morphologyEx(strict, closed, cv::MORPH_CLOSE, s.kernel);
  }

  // The failed regions again, at the strict saturation (source 2).
  void strict_pass() {
    s.strict.create(H, W, CV_8U);
    s.strict.setTo(0);
    s.strict_closed.create(H, W, CV_8U);
    s.strict_closed.setTo(0);
    const cv::Mat rgb(H, W, CV_8UC3, const_cast<std::uint8_t*>(image.rgb));
    const int strict_num = static_cast<int>(std::lround(o.strict_saturation * 1024.0));
    for (const cv::Rect& box : s.failed) strict_mask(rgb, box, strict_num);
    if (o.open_px > 1) {
      cv::morphologyEx(s.strict_closed, s.strict, cv::MORPH_OPEN, s.open_kernel);
    } else {
      s.strict_closed.copyTo(s.strict);
    }
    s.strict_contours.clear();
    cv::findContours(s.strict, s.strict_contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    for (std::size_t i = 0; i < s.strict_contours.size(); ++i) {
      examine_region(s.strict_contours, i, s.strict_closed, 2);
    }
  }
};

}  // namespace

bool BallDetector::detect(const ImageView& image, const PinholeCamera& camera, BallDetection* out,
                          std::string* why) {
  *out = BallDetection{};
  if (!check_image(image, why)) return false;
  if (image.width != camera.width() || image.height != camera.height()) {
    return fail(why, "image: " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                         " does not match the camera's " + std::to_string(camera.width()) + "x" +
                         std::to_string(camera.height()));
  }
  DetectPass pass(*scratch_, options_, image, camera, out);
  pass.build_masks();
  pass.clean_mask();
  pass.first_pass();
  if (!scratch_->failed.empty()) pass.strict_pass();
  return true;
}

}  // namespace stoft::perception
