#include "kick_dataset.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "problem_io.h"
#include "stoft/planners/stoft.h"

namespace stoft::cli {
namespace {

// Uniform draws from the raw engine output: the top 53 bits give every double in [0, 1) on a
// 2^-53 grid, identically on every platform.
class Uniform {
 public:
  explicit Uniform(std::uint64_t seed) : engine_(seed) {}
  double operator()(double lo, double hi) {
    const double u = static_cast<double>(engine_() >> 11) * 0x1.0p-53;
    return lo + (hi - lo) * u;
  }

 private:
  std::mt19937_64 engine_;
};

double round_to(double x, double step) { return std::round(x / step) * step; }

double radians(double deg) { return deg * std::numbers::pi / 180.0; }

// Sampling ranges (hip frame of the right, kicking leg; x forward, y left, z up).
struct Ranges {
  double speed_min = 0.5;  // m/s
  double speed_max = 4.5;
  double yaw_max_deg = 90.0;        // horizontal direction, 0 = straight ahead, + = left
  double elevation_max_deg = 15.0;  // lofted kicks
  double x_min = 0.15;              // kick point ahead of the hip (m)
  double x_max = 0.40;
  double y_min = -0.10;  // lateral offset of the kick point (m)
  double y_max = 0.10;
  double height_max = 0.10;  // kick point above floor_height (m)
};

struct Draw {
  double speed;
  double yaw;
  double elevation;
  Eigen::Vector3d point;
};

Draw draw(Uniform& uniform, const Ranges& r, const planners::SwingSpec& base) {
  Draw d;
  d.speed = round_to(uniform(r.speed_min, r.speed_max), 1e-3);
  d.yaw = round_to(uniform(-r.yaw_max_deg, r.yaw_max_deg), 0.1);
  d.elevation = round_to(uniform(0.0, r.elevation_max_deg), 0.1);
  d.point = Eigen::Vector3d(uniform(r.x_min, r.x_max), uniform(r.y_min, r.y_max),
                            base.floor_height + uniform(0.0, r.height_max));
  for (int i = 0; i < 3; ++i) d.point[i] = round_to(d.point[i], 1e-4);
  return d;
}

Eigen::Vector3d velocity(const Draw& d) {
  const double yaw = radians(d.yaw);
  const double elevation = radians(d.elevation);
  Eigen::Vector3d v(std::cos(elevation) * std::cos(yaw), std::cos(elevation) * std::sin(yaw),
                    std::sin(elevation));
  v *= d.speed;
  for (int i = 0; i < 3; ++i) v[i] = round_to(v[i], 1e-4);
  return v;
}

// Physics and geometry rules a kick must satisfy to be asked of this leg at all. They are
// stated on the problem alone (never on what a solver achieves).
bool reasonable(const Draw& d, const planners::SwingSpec& spec) {
  std::string why;
  return spec.validate(&why) && d.speed > 0.0;
}

}  // namespace

nlohmann::json generate_kick_dataset(int count, std::uint64_t seed) {
  Uniform uniform(seed);
  const Ranges ranges;
  const planners::SwingSpec base = planners::default_kick_spec();
  nlohmann::json problems = nlohmann::json::array();
  for (int i = 0; i < count; ++i) {
    // Rejection sampling: redraw until the rules hold. Each problem consumes a variable
    // number of draws, but the sequence is still a pure function of the seed.
    for (;;) {
      const Draw d = draw(uniform, ranges, base);
      planners::SwingSpec spec = base;
      spec.via = d.point;
      spec.via_velocity = velocity(d);
      if (!reasonable(d, spec)) continue;
      nlohmann::json problem = problem_to_json(spec);
      char name[96];
      std::snprintf(name, sizeof name, "kick %.3f m/s yaw %+.1f deg elevation %.1f deg", d.speed,
                    d.yaw, d.elevation);
      problem["id"] = i;
      problem["name"] = name;
      problems.push_back(std::move(problem));
      break;
    }
  }
  return nlohmann::json{{"generator", "stoft dataset kicks"},
                        {"seed", seed},
                        {"count", count},
                        {"problems", std::move(problems)}};
}

std::string kick_dataset_text(const nlohmann::json& dataset) {
  std::string text = "{\n";
  for (const char* key : {"generator", "seed", "count"}) {
    text += "  \"" + std::string(key) + "\": " + dataset.at(key).dump() + ",\n";
  }
  text += "  \"problems\": [\n";
  const auto& problems = dataset.at("problems");
  for (std::size_t i = 0; i < problems.size(); ++i) {
    text += "    " + problems[i].dump() + (i + 1 < problems.size() ? ",\n" : "\n");
  }
  text += "  ]\n}\n";
  return text;
}

}  // namespace stoft::cli
