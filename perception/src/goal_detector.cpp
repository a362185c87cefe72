#include "stoft/perception/goal_detector.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "stoft/model/fail.h"

namespace stoft::perception {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A scan line: the image of the vertical half-plane at one azimuth, p(k) = origin + k * up for
// the steps k (up: unit, towards higher elevation; the ground's end first).
struct Scan {
  double azimuth = 0.0;
  Eigen::Vector2d origin, up;
  int steps = 0;  // pixels sampled, s = 0 .. steps - 1
};

// A foot on a scan line whose post (of the known height) would be mostly white in the image.
struct PostHit {
  int line = 0;
  double front = 0.0;  // horizontal distance of the post's near side (m)
  Eigen::Vector2d foot_px;  // seen, or (below the image) projected from the post's top
};

// A post: neighbouring scan lines' hits at one distance.
struct Post {
  double azimuth = 0.0;
  Eigen::Vector3d axis;  // on the ground
  Eigen::Vector2d foot_px;
  int first = 0, last = 0;
  double quality = 0.0;  // share of the spanned lines with a hit
};

Eigen::Vector3d horizontal(double azimuth) { return Eigen::Vector3d(std::cos(azimuth), std::sin(azimuth), 0.0); }

// One frame's search: the mask, the scan lines' post feet, the posts, then the goal.
class GoalFinder {
 public:
  GoalFinder(const ImageView& image, const PinholeCamera& camera, const GoalDetectorOptions& o)
      : image_(image), camera_(camera), o_(o), W_(camera.width()), H_(camera.height()),
        eye_(camera.position()), R_(camera.world_from_optical()) {}

  void find(GoalDetection* out) {
    build_mask();
    std::vector<PostHit> hits;
    const std::vector<Scan> scans = scan_lines();
    for (int i = 0; i < static_cast<int>(scans.size()); ++i) line_hits(scans[static_cast<std::size_t>(i)], i, &hits);
    const std::vector<Post> posts = group_posts(hits, scans);
    if (pick_pair(posts, out)) return;
    if (o_.single_post) pick_single(posts, out);
  }

 private:
  bool white(int x, int y) const {
    return x >= 0 && y >= 0 && x < W_ && y < H_ && mask_[static_cast<std::size_t>(y) * W_ + x];
  }
  bool white_near(const Eigen::Vector2d& p) const {
    const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (white(x + dx, y + dy)) return true;
      }
    }
    return false;
  }

  // Opaque white: bright and unsaturated, on the image smoothed over 3x3 pixels (the sensor's
  // noise would break a far post's few pixels of width apart).
  void build_mask() {
    const cv::Mat rgb(H_, W_, CV_8UC3, const_cast<std::uint8_t*>(image_.rgb));
    cv::blur(rgb, smooth_, cv::Size(3, 3));
    mask_.assign(static_cast<std::size_t>(W_) * H_, 0);
    const int sat_num = static_cast<int>(std::lround(o_.max_saturation * 1024.0));
    const std::uint8_t* p = smooth_.ptr<std::uint8_t>(0);
    for (std::size_t i = 0; i < mask_.size(); ++i, p += 3) {
      const int hi = std::max({p[0], p[1], p[2]}), lo = std::min({p[0], p[1], p[2]});
      mask_[i] = hi >= o_.min_value && (hi - lo) * 1024 <= sat_num * hi;
    }
  }

  // The pixel of a world direction from the camera (nothing when it points behind).
  std::optional<Eigen::Vector2d> direction_px(const Eigen::Vector3d& d) const {
    const Eigen::Vector3d c = R_.transpose() * d;
    if (!(c.z() > 1e-6)) return std::nullopt;
    return Eigen::Vector2d(camera_.principal_point().x() + camera_.focal() * c.x() / c.z(),
                           camera_.principal_point().y() + camera_.focal() * c.y() / c.z());
  }

  // The azimuths the image spans (its border's rays), relative to the optical axis's bearing,
  // and one scan line per step.
  std::vector<Scan> scan_lines() const {
    const Eigen::Vector3d axis = R_.col(2);
    const double yaw = std::atan2(axis.y(), axis.x());
    double lo = 0.0, hi = 0.0;
    auto extend = [&](double u, double v) {
      const Eigen::Vector3d d = R_ * camera_.optical_ray(u, v);
      const double a = std::remainder(std::atan2(d.y(), d.x()) - yaw, 2.0 * kPi);
      lo = std::min(lo, a);
      hi = std::max(hi, a);
    };
    for (int u = 0; u < W_; u += 8) extend(u, 0), extend(u, H_ - 1);
    for (int v = 0; v < H_; v += 8) extend(0, v), extend(W_ - 1, v);
    lo = std::max(lo, -1.5);
    hi = std::min(hi, 1.5);
    const double step = o_.scan_step_px / camera_.focal();
    const double elevation = std::asin(std::clamp(axis.z(), -1.0, 1.0));
    std::vector<Scan> scans;
    for (double a = lo; a <= hi; a += step) {
      Scan s;
      if (make_scan(yaw + a, elevation, &s)) scans.push_back(s);
    }
    return scans;
  }

  // The scan line at `azimuth`, clipped to the image and cut at the vertical's vanishing
  // points; false when it misses the image.
  bool make_scan(double azimuth, double elevation, Scan* s) const {
    const Eigen::Vector3d h = horizontal(azimuth), z = Eigen::Vector3d::UnitZ();
    const double e1 = std::clamp(elevation - 0.3, -1.5, 1.5), e2 = std::clamp(elevation + 0.3, -1.5, 1.5);
    const auto p1 = direction_px(std::cos(e1) * h + std::sin(e1) * z);
    const auto p2 = direction_px(std::cos(e2) * h + std::sin(e2) * z);
    if (!p1 || !p2 || (*p2 - *p1).norm() < 1e-6) return false;
    const Eigen::Vector2d up = (*p2 - *p1).normalized();
    // Slab clipping of p1 + t up to the image.
    double t0 = -1e9, t1 = 1e9;
    const double lo[2] = {0.0, 0.0}, hi[2] = {W_ - 1.0, H_ - 1.0};
    for (int k = 0; k < 2; ++k) {
      if (std::abs(up[k]) < 1e-12) {
        if ((*p1)[k] < lo[k] || (*p1)[k] > hi[k]) return false;
        continue;
      }
      const double a = (lo[k] - (*p1)[k]) / up[k], b = (hi[k] - (*p1)[k]) / up[k];
      t0 = std::max(t0, std::min(a, b));
      t1 = std::min(t1, std::max(a, b));
    }
    // Beyond the nadir's and the zenith's images the line belongs to the opposite azimuth.
    if (const auto nadir = direction_px(-z)) t0 = std::max(t0, (*nadir - *p1).dot(up) + 1.0);
    if (const auto zenith = direction_px(z)) t1 = std::min(t1, (*zenith - *p1).dot(up) - 1.0);
    if (t1 - t0 < 2.0) return false;
    s->azimuth = azimuth;
    s->origin = *p1 + t0 * up;
    s->up = up;
    s->steps = static_cast<int>(std::floor(t1 - t0)) + 1;
    return true;
  }

  // The white runs of one scan line that a post standing at their feet fills.
  void line_hits(const Scan& s, int line, std::vector<PostHit>* hits) const {
    // on[k]: white at step k; count[k]: white steps before k.
    std::vector<std::uint8_t>& on = line_on_;
    std::vector<int>& count = line_count_;
    on.assign(static_cast<std::size_t>(s.steps), 0);
    count.assign(static_cast<std::size_t>(s.steps) + 1, 0);
    // The line lies inside the image (clipped), so rounding is a truncation of x + 0.5.
    double x = s.origin.x() + 0.5, y = s.origin.y() + 0.5;
    for (int k = 0; k < s.steps; ++k, x += s.up.x(), y += s.up.y()) {
      on[static_cast<std::size_t>(k)] = white(static_cast<int>(x), static_cast<int>(y));
      count[static_cast<std::size_t>(k) + 1] = count[static_cast<std::size_t>(k)] + on[static_cast<std::size_t>(k)];
    }
    // A foot: white above at least two steps of non-white (or the image's edge).
    for (int k = 0; k < s.steps; ++k) {
      if (!on[static_cast<std::size_t>(k)]) continue;
      if (k == 0) {
        top_placed(s, line, hits);
      } else if (k >= 2 && !on[static_cast<std::size_t>(k) - 1] && !on[static_cast<std::size_t>(k) - 2]) {
        foot_placed(s, line, k, hits);
      }
    }
  }

  // A post standing at step k0's foot: its projected length from the foot to its top mostly
  // white (white may go on above: the bar's end, the net's top panel behind it).
  void foot_placed(const Scan& s, int line, int k0, std::vector<PostHit>* hits) const {
    PostHit hit;
    hit.line = line;
    hit.foot_px = s.origin + (k0 - 0.5) * s.up;
    const auto g = camera_.ground_point(hit.foot_px, 0.0);
    if (!g) return;
    const auto top = camera_.project(*g + Eigen::Vector3d(0.0, 0.0, o_.goal_height + 2.0 * o_.post_radius));
    if (!top) return;
    const double expected = (*top - hit.foot_px).dot(s.up);
    if (expected < o_.min_height_px) return;
    const int k1 = std::min(s.steps - 1, k0 + static_cast<int>(std::lround(expected)) - 1);
    if (k1 - k0 + 1 < o_.min_height_px) return;
    const double covered = line_count_[static_cast<std::size_t>(k1) + 1] - line_count_[static_cast<std::size_t>(k0)];
    if (covered < o_.min_post_coverage * (k1 - k0 + 1)) return;
    hit.foot_px = s.origin + foot_edge(s, k0) * s.up;
    const auto refined = camera_.ground_point(hit.foot_px, 0.0);
    if (!refined) return;
    hit.front = (*refined - eye_).head<2>().norm();
    if (hit.front > o_.max_range || hit.front < 0.05) return;
    hits->push_back(hit);
  }

  // The foot's edge along the scan line (in steps), below the first white step k0: where the
  // smoothed image's least channel (grass dark, white bright) crosses halfway between the grass
  // below and the post above. The mask's edge itself lies up to a pixel low (the smoothing).
  double foot_edge(const Scan& s, int k0) const {
    auto least = [&](double k) {
      const Eigen::Vector2d p = s.origin + k * s.up;
      const int x = std::clamp(static_cast<int>(std::lround(p.x())), 0, W_ - 1);
      const int y = std::clamp(static_cast<int>(std::lround(p.y())), 0, H_ - 1);
      const std::uint8_t* c = smooth_.ptr<std::uint8_t>(y) + 3 * x;
      return static_cast<double>(std::min({c[0], c[1], c[2]}));
    };
    if (k0 < 3 || k0 + 3 >= s.steps) return k0 - 0.5;
    const double below = 0.5 * (least(k0 - 3) + least(k0 - 2)), above = 0.5 * (least(k0 + 2) + least(k0 + 3));
    if (!(above > below + 8.0)) return k0 - 0.5;
    const double half = 0.5 * (below + above);
    for (int k = k0 - 2; k <= k0 + 2; ++k) {
      const double a = least(k), b = least(k + 1);
      if (a < half && b >= half) return k + (half - a) / (b - a);
    }
    return k0 - 0.5;
  }

  // A post whose foot is below the image: placed by the top of the white run from the edge.
  void top_placed(const Scan& s, int line, std::vector<PostHit>* hits) const {
    int k1 = 0;
    for (int k = 1; k < s.steps && k - k1 <= o_.max_gap_px + 1; ++k) {
      if (line_on_[static_cast<std::size_t>(k)]) k1 = k;
    }
    if (k1 + 1 < o_.min_height_px || k1 >= s.steps - 1 - o_.max_gap_px) return;
    const double top_z = o_.goal_height + 2.0 * o_.post_radius;
    PostHit hit;
    hit.line = line;
    const Eigen::Vector2d top_px = s.origin + (k1 + 0.5) * s.up;
    const auto t = camera_.ground_point(top_px, top_z);
    if (!t) return;
    const Eigen::Vector3d ground = *t - Eigen::Vector3d(0.0, 0.0, top_z);
    const auto foot = camera_.project(ground);
    if (foot && camera_.in_image(*foot, -1.0)) return;  // the foot would be in view
    hit.foot_px = foot ? *foot : top_px;
    hit.front = (ground - eye_).head<2>().norm();
    if (hit.front > o_.max_range || hit.front < 0.05) return;
    hits->push_back(hit);
  }

  // Hits on neighbouring lines (a missed line allowed) at one distance are one post; a post
  // is as wide as a post at that distance.
  std::vector<Post> group_posts(const std::vector<PostHit>& hits, const std::vector<Scan>& scans) const {
    std::vector<std::vector<const PostHit*>> groups;
    for (const PostHit& h : hits) {
      std::vector<const PostHit*>* best = nullptr;
      double best_gap = 1e9;
      for (auto& g : groups) {
        const PostHit& tail = *g.back();
        const double gap = std::abs(tail.front - h.front);
        if (h.line - tail.line >= 1 && h.line - tail.line <= 2 && gap < std::max(0.05, 0.06 * h.front) &&
            gap < best_gap) {
          best = &g;
          best_gap = gap;
        }
      }
      if (best) {
        best->push_back(&h);
      } else {
        groups.push_back({&h});
      }
    }
    std::vector<Post> posts;
    const double step = o_.scan_step_px / camera_.focal();
    for (const auto& g : groups) {
      Post p;
      if (make_post(g, scans, step, &p)) posts.push_back(p);
    }
    return posts;
  }

  bool make_post(const std::vector<const PostHit*>& g, const std::vector<Scan>& scans, double step, Post* p) const {
    p->first = g.front()->line;
    p->last = g.back()->line;
    const int n = p->last - p->first + 1;
    if (n < 2) return false;
    // The middle third's feet see the post's near side; its axis is a radius behind.
    std::vector<double> fronts;
    const int m0 = p->first + n / 3, m1 = p->last - n / 3;
    for (const PostHit* h : g) {
      if (h->line >= m0 && h->line <= m1) fronts.push_back(h->front);
    }
    if (fronts.empty()) fronts.push_back(g[g.size() / 2]->front);
    std::nth_element(fronts.begin(), fronts.begin() + static_cast<long>(fronts.size() / 2), fronts.end());
    const double front = fronts[fronts.size() / 2];
    const double distance = front + o_.post_radius;
    const double expected = 2.0 * std::asin(std::min(1.0, o_.post_radius / distance));
    const double width = n * step;
    // Far posts are a few pixels wide and their edges blend with the grass: a third of the
    // width does.
    if (width < 0.35 * expected || width > 2.0 * expected + 3.0 * step / o_.scan_step_px) return false;
    p->azimuth = 0.5 * (scans[static_cast<std::size_t>(p->first)].azimuth + scans[static_cast<std::size_t>(p->last)].azimuth);
    p->axis = eye_ + distance * horizontal(p->azimuth);
    p->axis.z() = 0.0;
    p->foot_px = g[g.size() / 2]->foot_px;
    p->quality = static_cast<double>(g.size()) / n;
    return stands_alone(*p);
  }

  // A post stands free: beside it (2.5 radii either side of its axis, across the view) its
  // height is mostly not white. Parts of a large white thing (a ball at the feet) are not.
  bool stands_alone(const Post& p) const {
    const Eigen::Vector3d view = (p.axis - eye_).normalized();
    const Eigen::Vector3d side(-view.y(), view.x(), 0.0);
    const double height = o_.goal_height + 2.0 * o_.post_radius;
    for (const double s : {-2.5, 2.5}) {
      const Eigen::Vector3d base = p.axis + s * o_.post_radius * side;
      int inside = 0, on = 0;
      for (int i = 1; i < 10; ++i) {
        const auto px = camera_.project(base + Eigen::Vector3d(0.0, 0.0, 0.1 * i * 0.9 * height));
        if (!px || !camera_.in_image(*px)) continue;
        ++inside;
        on += white(static_cast<int>(std::lround(px->x())), static_cast<int>(std::lround(px->y())));
      }
      if (inside > 0 && 2 * on > inside) return false;
    }
    return true;
  }

  // The share of the bar between two posts' axes (world, ground level) on white and its
  // length in the image (px).
  // `exact`: the sample's own pixel only (no 3x3 neighbourhood), to refine the bar's direction.
  double bar_coverage(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double* in_image_px, bool exact = false) const {
    const Eigen::Vector3d lift(0.0, 0.0, o_.goal_height + o_.post_radius);
    const Eigen::Vector3d u = (b - a).normalized();
    const Eigen::Vector3d from = a + lift + 2.0 * o_.post_radius * u, to = b + lift - 2.0 * o_.post_radius * u;
    constexpr int kSamples = 64;
    int inside = 0, on = 0;
    Eigen::Vector2d previous = Eigen::Vector2d::Zero();
    bool has_previous = false;
    double length = 0.0;
    for (int i = 0; i <= kSamples; ++i) {
      const auto px = camera_.project(from + (to - from) * (static_cast<double>(i) / kSamples));
      if (!px || !camera_.in_image(*px, 1.0)) {
        has_previous = false;
        continue;
      }
      if (has_previous) length += (*px - previous).norm();
      previous = *px;
      has_previous = true;
      ++inside;
      on += exact ? white(static_cast<int>(std::lround(px->x())), static_cast<int>(std::lround(px->y())))
                  : white_near(*px);
    }
    *in_image_px = length;
    return inside ? static_cast<double>(on) / inside : 0.0;
  }

  void fill(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector2d& p_px, const Eigen::Vector2d& q_px,
            int seen, double confidence, GoalDetection* out) const {
    // Left as seen from the camera: the larger bearing.
    const Eigen::Vector2d dp = (p - eye_).head<2>(), dq = (q - eye_).head<2>();
    const bool p_left = dq.x() * dp.y() - dq.y() * dp.x() > 0.0;
    out->found = true;
    out->posts = seen;
    out->left_post = p_left ? p : q;
    out->right_post = p_left ? q : p;
    out->left_foot_px = p_left ? p_px : q_px;
    out->right_foot_px = p_left ? q_px : p_px;
    out->centre = 0.5 * (p + q);
    const Eigen::Vector3d along = (out->left_post - out->right_post).normalized();
    Eigen::Vector3d normal(-along.y(), along.x(), 0.0);
    if (normal.head<2>().dot((eye_ - out->centre).head<2>()) < 0.0) normal = -normal;
    out->normal = normal;
    out->width = (p - q).norm() - 2.0 * o_.post_radius;
    out->confidence = std::clamp(confidence, 0.0, 1.0);
  }

  // Two posts the mouth's width apart with the bar between them: the best bar wins.
  bool pick_pair(const std::vector<Post>& posts, GoalDetection* out) const {
    double best = 0.0;
    const Post *bp = nullptr, *bq = nullptr;
    for (std::size_t i = 0; i < posts.size(); ++i) {
      for (std::size_t j = i + 1; j < posts.size(); ++j) {
        const double spacing = (posts[i].axis - posts[j].axis).norm() - 2.0 * o_.post_radius;
        const double error = std::abs(spacing / o_.expected_width - 1.0);
        if (error > o_.width_tolerance) continue;
        double px = 0.0;
        const double coverage = bar_coverage(posts[i].axis, posts[j].axis, &px);
        if (coverage < o_.min_bar_coverage || px < o_.min_bar_px) continue;
        const double score = coverage * (1.0 - 0.5 * error / o_.width_tolerance) *
                             std::min(posts[i].quality, posts[j].quality);
        if (score > best) {
          best = score;
          bp = &posts[i];
          bq = &posts[j];
        }
      }
    }
    if (!bp) return false;
    fill(bp->axis, bq->axis, bp->foot_px, bq->foot_px, 2, best, out);
    return true;
  }

  // One post and a bar leaving its top towards where the other post stands out of view.
  bool pick_single(const std::vector<Post>& posts, GoalDetection* out) const {
    const double spacing = o_.expected_width + 2.0 * o_.post_radius;
    const double top_z = o_.goal_height + 2.0 * o_.post_radius;
    double best = 0.0, best_phi = 0.0;
    const Post* best_post = nullptr;
    for (const Post& post : posts) {
      for (int deg = 0; deg < 360; deg += 2) {
        const double phi = deg * kPi / 180.0;
        const Eigen::Vector3d other = post.axis + spacing * horizontal(phi);
        const auto foot = camera_.project(other);
        const auto top = camera_.project(other + Eigen::Vector3d(0.0, 0.0, top_z));
        if (foot && top && camera_.in_image(*foot, 2.0) && camera_.in_image(*top, 2.0)) continue;
        double px = 0.0;
        const double coverage = bar_coverage(post.axis, other, &px);
        if (coverage < o_.min_bar_coverage || px < 2.0 * o_.min_bar_px) continue;
        const double score = coverage * post.quality * std::min(1.0, px / (4.0 * o_.min_bar_px));
        if (score > best) {
          best = score;
          best_phi = phi;
          best_post = &post;
        }
      }
    }
    if (!best_post) return false;
    // The bar's direction to a quarter degree: the middle of the directions whose samples'
    // own pixels are most often white.
    double top = -1.0, lo = best_phi, hi = best_phi;
    for (int k = -12; k <= 12; ++k) {
      const double phi = best_phi + k * 0.25 * kPi / 180.0;
      double px = 0.0;
      const double c = bar_coverage(best_post->axis, best_post->axis + spacing * horizontal(phi), &px, true);
      if (c > top + 1e-9) {
        top = c;
        lo = hi = phi;
      } else if (c > top - 1e-9) {
        hi = phi;
      }
    }
    const Eigen::Vector3d other = best_post->axis + spacing * horizontal(0.5 * (lo + hi));
    const auto q_px = camera_.project(other);
    fill(best_post->axis, other, best_post->foot_px, q_px ? *q_px : Eigen::Vector2d::Zero(), 1, best, out);
    out->width = o_.expected_width;
    return true;
  }

  const ImageView& image_;
  const PinholeCamera& camera_;
  const GoalDetectorOptions& o_;
  const int W_, H_;
  const Eigen::Vector3d eye_;
  const Eigen::Matrix3d R_;
  cv::Mat smooth_;
  std::vector<std::uint8_t> mask_;
  mutable std::vector<std::uint8_t> line_on_;  // the scan line being searched
  mutable std::vector<int> line_count_;
};

}  // namespace

bool GoalDetectorOptions::validate(std::string* why) const {
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  if (!positive(post_radius)) return fail(why, "post_radius: must be > 0");
  if (!positive(expected_width)) return fail(why, "expected_width: must be > 0");
  if (!positive(goal_height)) return fail(why, "goal_height: must be > 0");
  if (!(width_tolerance > 0.0 && width_tolerance < 1.0)) return fail(why, "width_tolerance: must be in (0, 1)");
  if (min_value < 0 || min_value > 255) return fail(why, "min_value: must be in [0, 255]");
  if (!(max_saturation > 0.0 && max_saturation <= 1.0)) return fail(why, "max_saturation: must be in (0, 1]");
  if (min_height_px < 2) return fail(why, "min_height_px: must be >= 2");
  if (!(min_post_coverage > 0.0 && min_post_coverage <= 1.0)) return fail(why, "min_post_coverage: must be in (0, 1]");
  if (!(scan_step_px >= 0.1 && scan_step_px <= 4.0)) return fail(why, "scan_step_px: must be in [0.1, 4]");
  if (max_gap_px < 0 || max_gap_px > 50) return fail(why, "max_gap_px: must be in [0, 50]");
  if (!(min_bar_coverage > 0.0 && min_bar_coverage <= 1.0)) return fail(why, "min_bar_coverage: must be in (0, 1]");
  if (!(min_bar_px >= 0.0) || !std::isfinite(min_bar_px)) return fail(why, "min_bar_px: must be >= 0");
  if (!positive(max_range)) return fail(why, "max_range: must be > 0");
  return true;
}

bool detect_goal(const ImageView& image, const PinholeCamera& camera, const GoalDetectorOptions& o, GoalDetection* out,
                 std::string* why) {
  *out = GoalDetection{};
  if (!o.validate(why)) return false;
  if (!check_image(image, why)) return false;
  if (image.width != camera.width() || image.height != camera.height()) {
    return fail(why, "image: size " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                         " does not match the camera's " + std::to_string(camera.width()) + "x" +
                         std::to_string(camera.height()));
  }
  GoalFinder(image, camera, o).find(out);
  return true;
}

double goal_frame_in_view(const PinholeCamera& camera, const Eigen::Vector3d& centre, const Eigen::Vector3d& normal,
                          const GoalDetectorOptions& o) {
  const Eigen::Vector3d along(-normal.y(), normal.x(), 0.0);
  const double half = 0.5 * o.expected_width + o.post_radius;
  const Eigen::Vector3d base(centre.x(), centre.y(), 0.0);
  const Eigen::Vector3d left = base + half * along, right = base - half * along;
  const Eigen::Vector3d top(0.0, 0.0, o.goal_height + 2.0 * o.post_radius), bar(0.0, 0.0, o.goal_height + o.post_radius);
  const std::pair<Eigen::Vector3d, Eigen::Vector3d> pieces[] = {
      {left, left + top}, {right, right + top}, {left + bar, right + bar}};
  constexpr int kSamples = 100;  // per piece
  double inside = 0.0, front = 0.0, behind_m = 0.0, front_m = 0.0;
  for (const auto& [a, b] : pieces) {
    const double step_m = (b - a).norm() / kSamples;
    for (int i = 0; i < kSamples; ++i) {
      const auto p = camera.project(a + (b - a) * (static_cast<double>(i) / kSamples));
      const auto q = camera.project(a + (b - a) * (static_cast<double>(i + 1) / kSamples));
      if (!p || !q) {
        behind_m += step_m;
        continue;
      }
      const double length = (*q - *p).norm();
      front += length;
      front_m += step_m;
      if (camera.in_image(*p) && camera.in_image(*q)) inside += length;
    }
  }
  if (!(front > 0.0)) return 0.0;
  return inside / (front + behind_m * front / front_m);
}

}  // namespace stoft::perception
