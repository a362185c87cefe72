#include "stoft/planners/kick_log.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <random>

#include "field_checks.h"
#include "rolling.h"
#include "stoft/planners/ball.h"
#include "stoft/model/fail.h"

namespace stoft::planners {
namespace {

constexpr std::size_t kColumns = kKickLogColumns.size();

// Indices into kKickLogColumns (each vector's x; y and z follow).
constexpr std::size_t kKickId = 0, kT = 1, kFootX = 2, kInX = 5, kOutX = 8, kOutZ = 10, kBallX = 11,
                      kBallY = 12;
// The columns that describe the impact and so repeat on every row of a kick.
constexpr std::size_t kFirstImpactColumn = kFootX;
constexpr std::size_t kLastImpactColumn = kOutZ;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> fields;
  for (;;) {
    const std::size_t comma = line.find(',');
    fields.push_back(trim(line.substr(0, comma)));
    if (comma == std::string_view::npos) return fields;
    line.remove_prefix(comma + 1);
  }
}

std::string joined_columns() {
  std::string out;
  for (std::string_view c : kKickLogColumns) {
    if (!out.empty()) out += ',';
    out += c;
  }
  return out;
}

std::string at_line(std::size_t line, std::string_view field, const std::string& message) {
  return "line " + std::to_string(line) + ": " + std::string(field) + ": " + message;
}

// A field echoed in a message: control characters (a stray CR or NUL) shown as '?' and long
// text cut, so the message stays one short line.
std::string printable(std::string_view text) {
  constexpr std::size_t kLongest = 40;
  std::string out(text.substr(0, kLongest));
  for (char& c : out) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  }
  if (text.size() > kLongest) out += "...";
  return out;
}

template <typename Number>
bool parse_whole(std::string_view text, Number* value) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, *value);
  return ec == std::errc() && ptr == end && !text.empty();
}

// One row's values in kKickLogColumns order.
struct Row {
  long long kick_id = 0;
  std::array<double, kColumns> value{};
};

bool parse_row(const std::vector<std::string_view>& fields,
               const std::array<std::size_t, kColumns>& where, std::size_t line, Row* row,
               std::string* why) {
  for (std::size_t c = 0; c < kColumns; ++c) {
    const std::string_view text = fields[where[c]];
    if (c == kKickId) {
      if (!parse_whole(text, &row->kick_id)) {
        return fail(why, at_line(line, kKickLogColumns[c],
                                 "expected an integer, got '" + printable(text) + "'"));
      }
      continue;
    }
    double x = 0.0;
    if (!parse_whole(text, &x) || !std::isfinite(x)) {
      return fail(why, at_line(line, kKickLogColumns[c],
                               "expected a finite number, got '" + printable(text) + "'"));
    }
    row->value[c] = x;
  }
  return true;
}

Eigen::Vector3d vector_at(const Row& row, std::size_t first) {
  return Eigen::Vector3d(row.value[first], row.value[first + 1], row.value[first + 2]);
}

// Deterministic draws from raw engine output (see kick_log.h).
class Draws {
 public:
  explicit Draws(std::uint64_t seed) : engine_(seed) {}
  // [0, 1) from the top 53 bits.
  double unit() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * unit(); }
  // Box-Muller; 1 - unit() is in (0, 1], so the log is finite.
  double normal(double sigma) {
    const double u1 = 1.0 - unit();
    const double u2 = unit();
    return sigma * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
  Eigen::Vector3d normal3(double sigma) {
    const double x = normal(sigma);
    const double y = normal(sigma);
    return Eigen::Vector3d(x, y, normal(sigma));
  }

 private:
  std::mt19937_64 engine_;
};

// To the CSV's resolution; + 0.0 turns -0 into 0 so no "-0.000000" appears.
double rounded(double x, double scale) { return std::round(x * scale) / scale + 0.0; }
Eigen::Vector3d rounded(const Eigen::Vector3d& v) {
  return Eigen::Vector3d(rounded(v.x(), 1e6), rounded(v.y(), 1e6), rounded(v.z(), 1e6));
}

// The header line: every column once, in any order; `where` maps each column to its field.
bool parse_header(const std::vector<std::string_view>& fields, std::size_t line_number,
                  std::array<std::size_t, kColumns>* where, std::string* why) {
  std::array<bool, kColumns> found{};
  for (std::size_t i = 0; i < fields.size(); ++i) {
    std::size_t c = 0;
    while (c < kColumns && kKickLogColumns[c] != fields[i]) ++c;
    if (c == kColumns) {
      return fail(why, "line " + std::to_string(line_number) + ": unknown column '" +
                           printable(fields[i]) + "' (expected " + joined_columns() + ")");
    }
    if (found[c]) {
      return fail(why, "line " + std::to_string(line_number) + ": column '" +
                           printable(fields[i]) + "' appears twice");
    }
    found[c] = true;
    (*where)[c] = i;
  }
  for (std::size_t c = 0; c < kColumns; ++c) {
    if (!found[c]) {
      return fail(why, "line " + std::to_string(line_number) + ": missing column '" +
                           std::string(kKickLogColumns[c]) + "' (expected " + joined_columns() +
                           ")");
    }
  }
  return true;
}

// A data line has exactly the header's number of fields; a short one names the column of
// the first position it leaves empty.
bool check_field_count(const std::vector<std::string_view>& fields,
                       const std::array<std::size_t, kColumns>& where, std::size_t header_fields,
                       std::size_t line_number, std::string* why) {
  if (fields.size() < header_fields) {
    std::size_t missing = 0;
    while (where[missing] != fields.size()) ++missing;
    return fail(why, at_line(line_number, kKickLogColumns[missing],
                             "missing (" + std::to_string(fields.size()) + " of " +
                                 std::to_string(header_fields) + " fields)"));
  }
  if (fields.size() > header_fields) {
    return fail(why, "line " + std::to_string(line_number) + ": " +
                         std::to_string(fields.size()) + " fields, the header has " +
                         std::to_string(header_fields));
  }
  return true;
}

}  // namespace

bool parse_kick_logs(std::string_view csv, std::vector<KickLog>* logs, std::string* why) {
  std::vector<KickLog> out;
  std::array<std::size_t, kColumns> where{};
  bool have_header = false;
  std::size_t header_fields = 0;
  // Per kick: the line of its first row (for the impact-column check) and of its last sample.
  Row first_row;
  std::size_t first_line = 0, last_line = 0;
  std::vector<std::pair<long long, std::size_t>> seen;  // kick ids and the line they began

  std::size_t line_number = 0;
  while (!csv.empty()) {
    const std::size_t newline = csv.find('\n');
    const std::string_view line = trim(csv.substr(0, newline));
    csv.remove_prefix(newline == std::string_view::npos ? csv.size() : newline + 1);
    ++line_number;
    if (line.empty()) continue;
    const std::vector<std::string_view> fields = split(line);

    if (!have_header) {
      if (!parse_header(fields, line_number, &where, why)) return false;
      have_header = true;
      header_fields = fields.size();
      continue;
    }
    if (!check_field_count(fields, where, header_fields, line_number, why)) return false;
    Row row;
    if (!parse_row(fields, where, line_number, &row, why)) return false;

    const double t = row.value[kT];
    if (t < 0.0) {
      return fail(
          why, at_line(line_number, "t",
                       "must be >= 0 (s since the impact), got " + std::string(fields[where[kT]])));
    }
    const bool new_kick = out.empty() || out.back().kick_id != row.kick_id;
    if (new_kick) {
      for (const auto& [id, began] : seen) {
        if (id == row.kick_id) {
          return fail(why, at_line(line_number, "kick_id",
                                   "kick " + std::to_string(id) + " (begun on line " +
                                       std::to_string(began) +
                                       ") appears again after another kick; a kick's rows must "
                                       "be contiguous"));
        }
      }
      seen.emplace_back(row.kick_id, line_number);
      KickLog kick;
      kick.kick_id = row.kick_id;
      kick.foot_velocity = vector_at(row, kFootX);
      kick.ball_velocity_in = vector_at(row, kInX);
      kick.ball_velocity_out = vector_at(row, kOutX);
      out.push_back(std::move(kick));
      first_row = row;
      first_line = line_number;
    } else {
      for (std::size_t c = kFirstImpactColumn; c <= kLastImpactColumn; ++c) {
        if (row.value[c] != first_row.value[c]) {
          return fail(
              why, at_line(line_number, kKickLogColumns[c],
                           "differs from the kick's first row (line " + std::to_string(first_line) +
                               "); the impact columns repeat unchanged on every row"));
        }
      }
      const double previous = out.back().track.back().t;
      if (!(t > previous)) {
        return fail(why, at_line(line_number, "t",
                                 std::string(fields[where[kT]]) +
                                     " is not after the kick's previous sample (line " +
                                     std::to_string(last_line) + ")"));
      }
    }
    out.back().track.push_back(
        TrackSample{t, Eigen::Vector2d(row.value[kBallX], row.value[kBallY])});
    last_line = line_number;
  }
  if (!have_header) {
    return fail(why, "line 1: missing header (expected " + joined_columns() + ")");
  }
  *logs = std::move(out);
  return true;
}

std::string kick_logs_csv(const std::vector<KickLog>& logs) {
  std::string out = joined_columns() + "\n";
  char buffer[512];
  for (const KickLog& k : logs) {
    const Eigen::Vector3d& f = k.foot_velocity;
    const Eigen::Vector3d& i = k.ball_velocity_in;
    const Eigen::Vector3d& o = k.ball_velocity_out;
    for (const TrackSample& s : k.track) {
      std::snprintf(buffer, sizeof buffer,
                    "%lld,%.3f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", k.kick_id,
                    s.t, f.x(), f.y(), f.z(), i.x(), i.y(), i.z(), o.x(), o.y(), o.z(), s.p.x(),
                    s.p.y());
      out += buffer;
    }
  }
  return out;
}

bool SyntheticKickOptions::validate(std::string* why) const {
  if (kicks < 1 || kicks > 1'000'000) {
    return fail(why, "kicks: must be in [1, 1000000] (got " + std::to_string(kicks) + ")");
  }
  if (!detail::check_signs({{"rolling_deceleration", rolling_deceleration, true},
                            {"noise", noise, true},
                            {"foot_speed_min", foot_speed_min, false},
                            {"foot_speed_max", foot_speed_max, false},
                            {"foot_yaw_max", foot_yaw_max, true},
                            {"ball_speed_in_max", ball_speed_in_max, true},
                            {"sample_period", sample_period, false},
                            {"track_duration", track_duration, true}},
                           why) ||
      !detail::check_range("restitution", restitution, 0.0, 1.0, why)) {
    return false;
  }
  if (foot_speed_max < foot_speed_min)
    return fail(why, "foot_speed_max: must be >= foot_speed_min");
  // Rounded to 1 ms in the CSV: a shorter period would repeat timestamps.
  if (sample_period < 1e-3) return fail(why, "sample_period: must be >= 0.001 s");
  if (track_duration / sample_period > 1e5) {
    return fail(why, "track_duration: more than 100000 samples per kick");
  }
  if (restitution * ball_speed_in_max >= (1.0 + restitution) * foot_speed_min) {
    // |v_out| >= (1 + alpha) |v_foot| - alpha |v_in| > 0: every ball leaves the impact rolling.
    return fail(why, "ball_speed_in_max: must be below foot_speed_min (1 + alpha) / alpha");
  }
  return true;
}

bool synthetic_kick_logs(const SyntheticKickOptions& o, std::vector<KickLog>* logs,
                         std::string* why) {
  if (!o.validate(why)) return false;
  BallParams ball;
  ball.restitution = o.restitution;
  ball.rolling_deceleration = o.rolling_deceleration;
  const long long samples =
      static_cast<long long>(std::floor(o.track_duration / o.sample_period + 1e-9)) + 1;

  Draws draw(o.seed);
  std::vector<KickLog> out;
  out.reserve(static_cast<std::size_t>(o.kicks));
  for (int k = 0; k < o.kicks; ++k) {
    // The true kick, in the order the draws are made.
    const double foot_speed = draw.uniform(o.foot_speed_min, o.foot_speed_max);
    const double foot_yaw = draw.uniform(-o.foot_yaw_max, o.foot_yaw_max);
    const double in_speed = draw.uniform(0.0, o.ball_speed_in_max);
    const double in_yaw = draw.uniform(-std::numbers::pi, std::numbers::pi);
    const Eigen::Vector2d start(draw.uniform(0.2, 0.4), draw.uniform(-0.1, 0.1));
    const Eigen::Vector3d v_foot(foot_speed * std::cos(foot_yaw), foot_speed * std::sin(foot_yaw),
                                 0.0);
    const Eigen::Vector3d v_in(in_speed * std::cos(in_yaw), in_speed * std::sin(in_yaw), 0.0);
    const Eigen::Vector3d v_out = ball_velocity_after(ball, v_in, v_foot);

    KickLog log;
    log.kick_id = k + 1;
    log.foot_velocity = rounded(v_foot + draw.normal3(o.noise));
    log.ball_velocity_in = rounded(v_in + draw.normal3(o.noise));
    log.ball_velocity_out = rounded(v_out + draw.normal3(o.noise));
    const Eigen::Vector2d launch = v_out.head<2>();
    const double launch_speed = launch.norm();
    const Eigen::Vector2d direction = launch / launch_speed;
    for (long long j = 0; j < samples; ++j) {
      TrackSample s;
      s.t = rounded(static_cast<double>(j) * o.sample_period, 1e3);
      const Eigen::Vector2d p =
          start + direction * detail::rolled_distance(launch_speed, o.rolling_deceleration, s.t);
      const double nx = draw.normal(o.noise);
      const double ny = draw.normal(o.noise);
      s.p = Eigen::Vector2d(rounded(p.x() + nx, 1e6), rounded(p.y() + ny, 1e6));
      log.track.push_back(s);
    }
    out.push_back(std::move(log));
  }
  *logs = std::move(out);
  return true;
}

}  // namespace stoft::planners
