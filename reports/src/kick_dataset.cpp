#include "stoft/reports/kick_dataset.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>

#include "stoft/reports/problem_io.h"
#include "stoft/planners/stoft.h"

namespace stoft::reports {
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

// Dividing the rounded integer by the exact power of ten gives the double nearest the decimal,
// so the file prints 0.2891, not 0.28910000000000002.
double round_decimals(double x, double scale) { return std::round(x * scale) / scale; }

double radians(double deg) { return deg * std::numbers::pi / 180.0; }

// Sampling ranges (hip frame of the right, kicking leg; x forward, y left, z up). The draws
// are uniform in these ranges; kick_room() then removes what no leg of this workspace and
// acceleration limit can do (see datasets/README.md).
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
  double yaw;        // degrees
  double elevation;  // degrees
  Eigen::Vector3d point;
};

double draw_speed(Uniform& uniform, const Ranges& r) {
  return round_decimals(uniform(r.speed_min, r.speed_max), 1e3);
}

void draw_geometry(Uniform& uniform, const Ranges& r, const planners::SwingSpec& base, Draw* d) {
  d->yaw = round_decimals(uniform(-r.yaw_max_deg, r.yaw_max_deg), 10);
  d->elevation = round_decimals(uniform(0.0, r.elevation_max_deg), 10);
  // One statement per draw: the order of evaluation of function arguments is unspecified,
  // and the draws must come off the engine in the same order with every compiler.
  const double x = uniform(r.x_min, r.x_max);
  const double y = uniform(r.y_min, r.y_max);
  const double height = uniform(0.0, r.height_max);
  d->point = Eigen::Vector3d(x, y, base.floor_height + height);
  for (int i = 0; i < 3; ++i) d->point[i] = round_decimals(d->point[i], 1e4);
}

Eigen::Vector3d velocity(const Draw& d) {
  const double yaw = radians(d.yaw);
  const double elevation = radians(d.elevation);
  Eigen::Vector3d v(std::cos(elevation) * std::cos(yaw), std::cos(elevation) * std::sin(yaw),
                    std::sin(elevation));
  v *= d.speed;
  for (int i = 0; i < 3; ++i) v[i] = round_decimals(v[i], 1e4);
  return v;
}

// Physics and geometry rules a kick must satisfy to be asked of this leg at all. They are
// stated on the problem alone (never on what a solver achieves): the room bounds of
// kick_room() with kRoomAccelerationShare of a_max, and SwingSpec::validate.
bool reasonable(const planners::SwingSpec& spec) {
  std::string why;
  if (!spec.validate(&why)) return false;
  return kick_room(spec, kRoomAccelerationShare * spec.limits.a_max).min() >= 0.0;
}

}  // namespace

double KickRoom::min() const { return std::min({workspace, floor, other_leg}); }

KickRoom kick_room(const planners::SwingSpec& spec, double acceleration) {
  const Eigen::Vector3d& v = spec.via_velocity;
  const double speed = v.norm();
  const Eigen::Vector3d d = speed > 0.0 ? Eigen::Vector3d(v / speed) : Eigen::Vector3d::UnitX();
  const double k = speed * speed / (2.0 * acceleration);
  const Eigen::Vector3d b = spec.via - spec.hip_center;

  // In the plane of d and b's part normal to d, u = cos(phi) d + sin(phi) e turns the bound
  // into f(phi) = b_d cos(phi) + b_e sin(phi) + k cos(phi)^2; components of u off that plane
  // only lower it. A fine grid and a golden-section polish find its maximum.
  const double b_d = b.dot(d);
  const double b_e = (b - b_d * d).norm();
  auto f = [&](double phi) {
    const double c = std::cos(phi);
    return b_d * c + b_e * std::sin(phi) + k * c * c;
  };
  constexpr int kGrid = 720;
  int best = 0;
  for (int i = 1; i < kGrid; ++i) {
    if (f(2 * std::numbers::pi * i / kGrid) > f(2 * std::numbers::pi * best / kGrid)) best = i;
  }
  double lo = 2 * std::numbers::pi * (best - 1) / kGrid;
  double hi = 2 * std::numbers::pi * (best + 1) / kGrid;
  const double ratio = (std::sqrt(5.0) - 1.0) / 2.0;
  for (int it = 0; it < 40; ++it) {
    const double m1 = hi - ratio * (hi - lo);
    const double m2 = lo + ratio * (hi - lo);
    if (f(m1) < f(m2)) {
      lo = m1;
    } else {
      hi = m2;
    }
  }
  const double reach = std::max(f(0.5 * (lo + hi)), f(2 * std::numbers::pi * best / kGrid));
  KickRoom room;
  room.workspace = spec.workspace_radius - reach;
  room.floor = (spec.via.z() - spec.floor_height) - k * d.z() * d.z();
  double plane = std::numeric_limits<double>::infinity();
  for (const auto& c : spec.other_leg) {
    plane = std::min(plane, std::min(c.a.y(), c.b.y()) - c.radius);
  }
  room.other_leg = plane - spec.foot_radius - (spec.via.y() + k * d.y() * d.y());
  return room;
}

bool generate_kick_dataset(int count, std::uint64_t seed, nlohmann::json* dataset,
                           std::string* why) {
  Uniform uniform(seed);
  const Ranges ranges;
  const planners::SwingSpec base = planners::default_kick_spec();
  // Speed first, uniform over its range, then the geometry drawn until the rules hold: fast
  // kicks keep their share of the set instead of being thinned out by the room they need. A
  // speed for which no geometry is found in kGeometryDraws is redrawn; speeds beyond what the
  // leg can do at all are redrawn every time, so the set spans the feasible part of the range.
  constexpr int kGeometryDraws = 500;
  // Only a base spec that admits no kick at all (e.g. a_max tiny) runs out of these.
  constexpr int kSpeedDraws = 10'000;
  nlohmann::json problems = nlohmann::json::array();
  for (int i = 0; i < count; ++i) {
    bool accepted = false;
    for (int speed_draw = 0; speed_draw < kSpeedDraws && !accepted; ++speed_draw) {
      Draw d;
      d.speed = draw_speed(uniform, ranges);
      for (int attempt = 0; attempt < kGeometryDraws && !accepted; ++attempt) {
        draw_geometry(uniform, ranges, base, &d);
        planners::SwingSpec spec = base;
        spec.via = d.point;
        spec.via_velocity = velocity(d);
        if (!reasonable(spec)) continue;
        nlohmann::json problem = problem_to_json(spec);
        char name[96];
        std::snprintf(name, sizeof name, "kick %.3f m/s yaw %+.1f deg elevation %.1f deg",
                      d.speed, d.yaw, d.elevation);
        problem["id"] = i;
        problem["name"] = name;
        problems.push_back(std::move(problem));
        accepted = true;
      }
    }
    if (!accepted) {
      *why = "no kick of the sampling ranges has the room it needs in default_kick_spec()";
      return false;
    }
  }
  *dataset = nlohmann::json{{"generator", "stoft dataset kicks"},
                            {"seed", seed},
                            {"count", count},
                            {"problems", std::move(problems)}};
  return true;
}

std::string kick_dataset_text(const nlohmann::json& dataset) {
  std::string text = "{\n";
  for (const char* key : {"generator", "seed", "count"}) {
    text += "  \"" + std::string(key) + "\": " + dataset.at(key).dump() + ",\n";
  }
  // The effective configuration the command records (reports/config_record.h).
  if (dataset.contains("config")) text += "  \"config\": " + dataset.at("config").dump() + ",\n";
  text += "  \"problems\": [\n";
  const auto& problems = dataset.at("problems");
  for (std::size_t i = 0; i < problems.size(); ++i) {
    text += "    " + problems[i].dump() + (i + 1 < problems.size() ? ",\n" : "\n");
  }
  text += "  ]\n}\n";
  return text;
}

}  // namespace stoft::reports
