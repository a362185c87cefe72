#include "stoft/reports/frame_io.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "stoft/reports/number_text.h"
#include "stoft/reports/problem_io.h"

namespace stoft::reports {
namespace {

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

const char* const kColumns[] = {
    "file", "index", "ball_in_view", "visible_fraction", "ball_x", "ball_y", "ball_z", "distance",
    "cam_x", "cam_y", "cam_z", "cam_qw", "cam_qx", "cam_qy", "cam_qz", "goal_in_scene", "goal_x",
    "goal_y", "goal_nx", "goal_ny", "occluder", "lines", "noise_sigma", "blur_sigma",
    "motion_blur_px", "motion_blur_angle", "effects_seed"};
constexpr std::size_t kColumnCount = sizeof(kColumns) / sizeof(kColumns[0]);

}  // namespace

const std::string& frame_csv_header() {
  static const std::string header = [] {
    std::string h;
    for (const char* c : kColumns) {
      if (!h.empty()) h.push_back(',');
      h.append(c);
    }
    return h;
  }();
  return header;
}

std::string frame_csv_row(const FrameRow& row) {
  const sim::FrameTruth& t = row.truth;
  const Eigen::Quaterniond q(t.camera.linear());
  const double numbers[] = {t.visible_fraction, t.ball.x(), t.ball.y(), t.ball.z(), t.distance,
                            t.camera.translation().x(), t.camera.translation().y(),
                            t.camera.translation().z(), q.w(), q.x(), q.y(), q.z()};
  std::string s = row.file;
  auto field = [&s](const std::string& text) {
    s.push_back(',');
    s.append(text);
  };
  field(std::to_string(t.index));
  field(t.ball_in_view ? "1" : "0");
  for (const double x : numbers) field(format_number(x));
  field(t.goal_in_scene ? "1" : "0");
  for (const double x : {t.goal.centre.x(), t.goal.centre.y(), t.goal.normal.x(), t.goal.normal.y()}) {
    field(format_number(x));
  }
  field(t.occluder);
  field(t.lines ? "1" : "0");
  for (const double x : {t.effects.noise_sigma, t.effects.blur_sigma, t.effects.motion_blur_px,
                         t.effects.motion_blur_angle}) {
    field(format_number(x));
  }
  field(std::to_string(t.effects_seed));
  return s;
}

bool read_frame_csv(const std::string& path, std::vector<FrameRow>* rows, std::string* why) {
  std::ifstream in(path);
  if (!in) {
    *why = "'" + path + "': cannot read";
    return false;
  }
  std::string line;
  if (!std::getline(in, line) || line != frame_csv_header()) {
    *why = path + ":1: header: expected '" + frame_csv_header() + "'";
    return false;
  }
  rows->clear();
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    const auto f = split_csv(line);
    auto bad = [&](std::size_t column, const std::string& what) {
      std::string message = path;
      message.append(":").append(std::to_string(number)).append(": ");
      message.append(column < kColumnCount ? kColumns[column] : "row").append(": ").append(what);
      *why = message;
      return false;
    };
    if (f.size() != kColumnCount) return bad(kColumnCount, "expected " + std::to_string(kColumnCount) + " fields");
    std::vector<double> v(kColumnCount, 0.0);
    for (std::size_t c = 1; c < kColumnCount; ++c) {
      if (c == 20 || c == 26) continue;  // occluder (text), effects_seed (integer)
      if (!parse_finite(f[c], &v[c])) return bad(c, "expected a finite number, got '" + f[c] + "'");
    }
    FrameRow row;
    row.file = f[0];
    if (row.file.empty() || row.file.find("..") != std::string::npos || row.file.front() == '/') {
      return bad(0, "expected a file name inside the set's directory");
    }
    sim::FrameTruth& t = row.truth;
    t.index = static_cast<int>(v[1]);
    t.ball_in_view = v[2] != 0.0;
    t.visible_fraction = v[3];
    if (t.visible_fraction < 0.0 || t.visible_fraction > 1.0) return bad(3, "must be in [0, 1]");
    t.ball = Eigen::Vector3d(v[4], v[5], v[6]);
    t.distance = v[7];
    const Eigen::Quaterniond q(v[11], v[12], v[13], v[14]);
    if (std::abs(q.norm() - 1.0) > 1e-6) return bad(11, "the camera quaternion must have unit norm");
    t.camera = Eigen::Isometry3d::Identity();
    t.camera.linear() = q.toRotationMatrix();
    t.camera.translation() = Eigen::Vector3d(v[8], v[9], v[10]);
    t.goal_in_scene = v[15] != 0.0;
    t.goal.centre = Eigen::Vector3d(v[16], v[17], 0.0);
    t.goal.normal = Eigen::Vector3d(v[18], v[19], 0.0);
    t.occluder = f[20];
    t.lines = v[21] != 0.0;
    t.effects.noise_sigma = v[22];
    t.effects.blur_sigma = v[23];
    t.effects.motion_blur_px = v[24];
    t.effects.motion_blur_angle = v[25];
    std::string ewhy;
    if (!t.effects.validate(&ewhy)) return bad(22, ewhy);
    if (!parse_seed(f[26], &t.effects_seed)) return bad(26, "expected a non-negative integer");
    rows->push_back(row);
  }
  return true;
}

}  // namespace stoft::reports
