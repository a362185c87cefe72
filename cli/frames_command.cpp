#include "frames_command.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "stoft/reports/command_config.h"
#include "stoft/reports/config_record.h"
#include "stoft/reports/number_text.h"
#include "stoft/reports/frame_io.h"
#include "stoft/reports/goal_evaluation.h"
#include "command_support.h"
#include "config_command.h"
#include "stoft/model/camera.h"
#include "stoft/perception/annotate.h"
#include "stoft/perception/ball_detector.h"
#include "stoft/perception/camera.h"
#include "stoft/perception/goal_detector.h"
#include "stoft/perception/image.h"

namespace stoft::cli {

using namespace stoft::reports;
namespace {

constexpr int kExitFailed = 1;
constexpr int kExitBadInput = 2;

bool parse_count(const std::string& text, int lo, int hi, int* value) {
  std::uint64_t v = 0;
  if (!parse_seed(text, &v) || v < static_cast<std::uint64_t>(lo) || v > static_cast<std::uint64_t>(hi)) return false;
  *value = static_cast<int>(v);
  return true;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double k = p * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(k));
  const std::size_t j = std::min(v.size() - 1, i + 1);
  return v[i] + (k - static_cast<double>(i)) * (v[j] - v[i]);
}

// A frame as the camera delivered it: the stored render with its effects applied.
bool load_frame(const std::string& dir, const FrameRow& row, perception::RgbImage* image, std::string* why) {
  if (!perception::read_png((std::filesystem::path(dir) / row.file).string(), image, why)) return false;
  if (row.truth.effects.any()) perception::apply_effects(row.truth.effects, row.truth.effects_seed, image);
  return true;
}

perception::PinholeCamera frame_camera(const FrameRow& row) {
  return perception::PinholeCamera(model::find_camera("head")->intrinsics, row.truth.camera);
}

// A 4x nearest-neighbour zoom of the 80x60 crop of `src` (3 bytes per pixel, or 1 when
// `grey`) around `centre`, pasted into `dst` at (x0, y0).
void paste_zoom(const std::uint8_t* src, bool grey, int W, int H, const Eigen::Vector2d& centre,
                perception::RgbImage* dst, int x0, int y0) {
  constexpr int kScale = 4, kW = 80, kH = 60;
  const int cx = std::clamp(static_cast<int>(std::lround(centre.x())) - kW / 2, 0, W - kW);
  const int cy = std::clamp(static_cast<int>(std::lround(centre.y())) - kH / 2, 0, H - kH);
  for (int y = 0; y < kH * kScale; ++y) {
    for (int x = 0; x < kW * kScale; ++x) {
      const std::size_t p = static_cast<std::size_t>(cy + y / kScale) * W + (cx + x / kScale);
      std::uint8_t* q = &dst->rgb[(static_cast<std::size_t>(y0 + y) * dst->width + (x0 + x)) * 3];
      for (int c = 0; c < 3; ++c) q[c] = grey ? src[p] : src[3 * p + c];
    }
  }
}

// The panel of a miss or a false detection: the frame (truth, candidates) and two zooms.
perception::RgbImage miss_panel(const perception::RgbImage& image, const perception::PinholeCamera& camera,
                                const perception::BallDetector& detector, const perception::BallDetection& ball,
                                const sim::FrameTruth& t, const std::string& label) {
  perception::RgbImage frame = image;
  for (const perception::BallCandidate& c : detector.last_candidates()) {
    if (c.radius_px <= 0.0) continue;
    perception::BallDetection circle;
    circle.found = true;
    circle.centre = c.centre;
    circle.radius_px = c.radius_px;
    perception::draw_ball(circle, &frame);
  }
  perception::draw_ball(ball, &frame);
  if (t.ball_in_view) perception::draw_marker(t.ball, camera, {0, 255, 255}, &frame);
  perception::draw_text(label, 8, 18, {255, 255, 255}, &frame);
  int line = 36;
  for (const perception::BallCandidate& c : detector.last_candidates()) {
    if (line > 470) break;
    const std::string text = "s" + std::to_string(c.source) + " (" + std::to_string(static_cast<int>(c.centre.x())) + "," +
                             std::to_string(static_cast<int>(c.centre.y())) + ") r " +
                             format_number(std::round(c.radius_px * 10) / 10) + " cov " +
                             format_number(std::round(c.coverage * 100) / 100) + " ring " +
                             format_number(std::round(c.share * 100) / 100) + " fill " +
                             format_number(std::round(c.fill * 100) / 100) + " agr " +
                             format_number(c.agree) + " thk " +
                             format_number(std::round(c.thickness * 100) / 100) + " conf " +
                             format_number(std::round(c.confidence * 100) / 100) +
                             (c.rejected.empty() ? "" : " : " + c.rejected);
    perception::draw_text(text, 8, line, {255, 255, 160}, &frame);
    line += 16;
  }
  Eigen::Vector2d focus(image.width / 2.0, image.height / 2.0);
  if (t.ball_in_view) {
    if (const auto px = camera.project(t.ball)) focus = *px;
  } else if (ball.found) {
    focus = ball.centre;
  }
  perception::RgbImage panel;
  panel.width = image.width + 320;
  panel.height = std::max(image.height, 480);
  panel.rgb.assign(static_cast<std::size_t>(panel.width) * panel.height * 3, 0);
  for (int y = 0; y < image.height; ++y) {
    std::copy_n(&frame.rgb[static_cast<std::size_t>(y) * image.width * 3], image.width * 3,
                &panel.rgb[static_cast<std::size_t>(y) * panel.width * 3]);
  }
  paste_zoom(image.rgb.data(), false, image.width, image.height, focus, &panel, image.width, 0);
  paste_zoom(detector.last_mask().data(), true, image.width, image.height, focus, &panel, image.width, 240);
  return panel;
}

// A detection counts as the ball when it lies within this of the truth (horizontal).
double match_radius(double distance) { return std::max(0.15, 0.1 * distance); }

}  // namespace

FramesCommand::FramesCommand(CLI::App& app) {
  CLI::App* frames = app.add_subcommand(
      "frames", "The head camera's frame set: generate it, measure perception on it");
  frames->require_subcommand(1);
  generate_ = frames->add_subcommand(
      "generate",
      "Render --count frames of the lab's head camera (640x480, EGL) with their truth: "
      "DIR/frame-NNNN.png (clean renders) and DIR/frames.csv (ball, visibility, camera pose, "
      "goal, occluder, lighting and the blur/noise applied when the frame is read)");
  generate_->add_option("--out", out_, "Output directory")->required();
  generate_->add_option("--count", count_, "Number of frames (default 400)");
  generate_->add_option("--seed", seed_, "Seed (default 1)");
  evaluate_ = frames->add_subcommand(
      "evaluate",
      "Detection recall (frames with at least half the ball visible), false detections "
      "(frames without a ball), localization error by distance; goal recall (frames with at "
      "least half the goal's frame in view), false goals (frames without one), the goal's "
      "centre, heading and aim-point errors");
  evaluate_->add_option("--dir", dir_, "A frame set's directory (with frames.csv)")->required();
  evaluate_->add_option("--json", json_, "Also write the figures to this JSON file");
  evaluate_->add_option("--annotate", annotate_,
                        "Also write every frame with its detections drawn (and the candidate "
                        "mask beside it) into this directory");
  evaluate_->add_option("--misses", misses_,
                        "Also write each miss, wrong place and false detection into this "
                        "directory: the frame with the truth (cyan) and every candidate region's "
                        "fitted circle and confidence factors, beside a 4x zoom of the frame and "
                        "of the candidate mask around the ball (or the false detection)");
  evaluate_->add_option("--files", files_,
                        "Only these frames (comma-separated file names from frames.csv)");
  bench_ = frames->add_subcommand(
      "bench",
      "Time detection + localization (ball and goal) per frame on one thread: median and p99 "
      "over every frame x --repeats, and the ratio against a reference pass (one RGB->HSV "
      "conversion of the frame) timed in the same run");
  bench_->add_option("--dir", dir_, "A frame set's directory (with frames.csv)")->required();
  bench_->add_option("--repeats", repeats_, "Passes over the set (default 5)");
  add_config_flags(generate_, &generate_config_, "frames-generate");
  add_config_flags(evaluate_, &config_);
  add_config_flags(bench_, &bench_config_);
}

bool FramesCommand::parsed() const { return generate_->parsed() || evaluate_->parsed() || bench_->parsed(); }

int FramesCommand::run() const {
  if (generate_->parsed()) return generate();
  if (evaluate_->parsed()) return evaluate();
  return bench();
}

int FramesCommand::generate() const {
  reports::FrameGenerateConfig settings;
  std::string why;
  if (!load_config(generate_config_, reports::frame_generate_schema(), &settings, &why)) {
    std::cerr << "stoft: " << why << '\n';
    return kExitBadInput;
  }
  int& count = settings.frames.count;
  sim::FrameSetOptions& options = settings.frames.scenes;
  if (generate_->count("--count") > 0 && !parse_count(count_, 1, 100000, &count)) {
    return refuse_field("--count", "expected an integer in [1, 100000], got '" + count_ + "'");
  }
  if (generate_->count("--seed") > 0 && !parse_seed(seed_, &options.seed)) {
    return refuse_field("--seed", "expected a non-negative integer, got '" + seed_ + "'");
  }
  if (!options.validate(&why)) return refuse_field("frames generate", why);
  std::error_code ec;
  std::filesystem::create_directories(out_, ec);
  if (ec || !std::filesystem::is_directory(out_)) return refuse_field("--out", "cannot create directory '" + out_ + "'");
  std::string csv = frame_csv_header() + "\n";
  for (int i = 0; i < count; ++i) {
    FrameRow row;
    char name[32];
    std::snprintf(name, sizeof name, "frame-%04d.png", i);
    row.file = name;
    perception::RgbImage image;
    if (!sim::render_frame(options, i, &image, &row.truth, &why)) {
      std::cerr << "stoft: frames generate: frame " << i << ": " << why << '\n';
      return kExitFailed;
    }
    if (!perception::write_png((std::filesystem::path(out_) / name).string(), image.view(), &why)) {
      return refuse_field("--out", why);
    }
    csv += frame_csv_row(row) + "\n";
    if ((i + 1) % 50 == 0) std::cerr << "frames: " << i + 1 << "/" << count << '\n';
  }
  std::ofstream file(std::filesystem::path(out_) / "frames.csv");
  file << csv;
  if (!file) return refuse_field("--out", "cannot write frames.csv");
  // The set's record: `stoft frames generate --config DIR/config.json` renders it again.
  std::ofstream record(std::filesystem::path(out_) / reports::kConfigFile);
  record << reports::config_text(reports::frame_generate_schema().to_tree(settings));
  if (!record) return refuse_field("--out", std::string("cannot write ") + reports::kConfigFile);
  std::cout << "frames: " << count << " frames in " << out_ << " (stoft frames generate --count "
            << count << " --seed " << options.seed << ")\n";
  return 0;
}

namespace {

// Writes the frame annotated with the detections, the true ball and the candidate mask into dir
// (the write's failure is not fatal: the annotation is for debugging).
void write_annotated_frame(const std::string& dir, const perception::RgbImage& image,
                           const perception::PinholeCamera& camera, const perception::BallDetector& detector,
                           const perception::BallDetection& ball, const sim::FrameTruth& t, const FrameRow& row,
                           const perception::GoalDetectorOptions& goal_options, std::string* why) {
    std::filesystem::create_directories(dir);
    perception::RgbImage out = image;
    perception::GoalDetection goal;
    perception::detect_goal(image.view(), camera, goal_options, &goal);
    // The ball's candidate mask in the red channel, for debugging the thresholds; the
    // detections and the truth over it.
    const auto& mask = detector.last_mask();
    for (std::size_t p = 0; p < mask.size(); ++p) {
      if (mask[p]) out.rgb[3 * p] = 255;
    }
    perception::draw_ball(ball, &out);
    perception::draw_goal(goal, camera, &out);
    if (t.goal_in_scene) {
      // The true goal's frame, thin cyan.
      const Eigen::Vector3d along(-t.goal.normal.y(), t.goal.normal.x(), 0.0), bar(0.0, 0.0, 0.63);
      const Eigen::Vector3d l = t.goal.centre + 0.48 * along, r = t.goal.centre - 0.48 * along;
      perception::draw_path({l, l + bar, r + bar, r}, camera, {0, 255, 255}, 1, &out);
    }
    perception::draw_marker(t.ball, camera, {0, 255, 255}, &out);
    perception::draw_text("conf " + format_number(std::round(ball.confidence * 100) / 100) + " cands " +
                              std::to_string(ball.candidates),
                          8, 18, {255, 255, 255}, &out);
    perception::write_png((std::filesystem::path(dir) / row.file).string(), out.view(), why);
  }

  // The evaluation's tallies over the frames: ball recall, false and wrong detections, the
  // localization errors by distance, the goal's, and the misses' descriptions.
  struct EvaluationTally {
    // Counts one frame's ball detection against its truth (a miss is appended to misses).
    void count_ball(const FrameRow& row, const perception::BallDetection& ball) {
      const sim::FrameTruth& t = row.truth;
      const bool has_ball = t.ball_in_view && t.visible_fraction > 0.0;
      if (!has_ball) {
        ++empty;
        if (ball.found) {
          ++false_on_empty;
          misses.push_back(row.file + ": false detection");
        }
      } else {
        const double error = (ball.position - t.ball).head<2>().norm();
        const bool match = ball.found && error < match_radius(t.distance);
        if (ball.found && !match) ++wrong;
        if (t.visible_fraction >= 0.5) {
          ++half_visible;
          if (match) {
            ++recalled;
          } else {
            misses.push_back(row.file + (ball.found ? ": wrong place" : ": missed") + " (visible " +
                             format_number(std::round(t.visible_fraction * 100.0) / 100.0) + ", " + t.occluder + ")");
          }
        } else {
          ++partly;
          partly_found += match;
        }
        // Localization figures over unoccluded balls.
        if (match && t.visible_fraction >= 0.9) {
          bins[std::min<std::size_t>(7, static_cast<std::size_t>(t.distance / 0.5))].push_back(error);
          if (std::abs(t.distance - 1.0) <= 0.25) at1.push_back(error);
          if (std::abs(t.distance - 3.0) <= 0.5) at3.push_back(error);
        }
      }
    }

  // The figures as the --json report.
  nlohmann::ordered_json json(std::size_t frames) const {
    nlohmann::ordered_json j;
    j["frames"] = frames;
    j["half_visible_frames"] = half_visible;
    j["recall_half_visible"] = half_visible ? static_cast<double>(recalled) / half_visible : 0.0;
    j["partly_visible_frames"] = partly;
    j["partly_visible_found"] = partly_found;
    j["frames_without_ball"] = empty;
    j["false_detections_without_ball"] = false_on_empty;
    j["wrong_place_detections"] = wrong;
    j["localization_median_m_at_1m"] = percentile(at1, 0.5);
    j["localization_frames_at_1m"] = at1.size();
    j["localization_median_m_at_3m"] = percentile(at3, 0.5);
    j["localization_frames_at_3m"] = at3.size();
    nlohmann::ordered_json b = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < bins.size(); ++i) {
      if (bins[i].empty()) continue;
      b.push_back({{"distance_m", format_number(0.5 * i) + "-" + format_number(0.5 * (i + 1))},
                   {"frames", bins[i].size()},
                   {"median_m", percentile(bins[i], 0.5)},
                   {"p90_m", percentile(bins[i], 0.9)}});
    }
    j["localization_by_distance"] = b;
    j["goal"] = goal.json();
    j["misses"] = misses;
    return j;
  }

  // The figures and the misses on stdout.
  void print(std::size_t frames) const {
    std::cout << "frames: " << frames << " (" << half_visible << " with >= half the ball visible, "
              << empty << " without a ball)\n"
              << "recall (>= half visible): " << recalled << "/" << half_visible << "\n"
              << "false detections without a ball: " << false_on_empty << "/" << empty << "\n"
              << "detections in the wrong place (ball frames): " << wrong << "\n"
              << "localization median at 1 m: " << format_number(percentile(at1, 0.5)) << " m over "
              << at1.size() << " frames; at 3 m: " << format_number(percentile(at3, 0.5)) << " m over "
              << at3.size() << "\n"
              << goal.text();
    for (const auto& m : misses) std::cout << "  " << m << '\n';
  }

  int half_visible = 0, recalled = 0, empty = 0, false_on_empty = 0, wrong = 0, partly = 0, partly_found = 0;
  GoalTally goal;
  // Localization errors (horizontal, m) in 0.5 m bins of camera distance, and around 1 m and
  // 3 m (+-0.25 m and +-0.5 m).
  std::vector<std::vector<double>> bins = std::vector<std::vector<double>>(8);
  std::vector<double> at1, at3;
  std::vector<std::string> misses;
};

}  // namespace

int FramesCommand::evaluate() const {
  std::vector<FrameRow> rows;
  std::string why;
  if (!read_frame_csv((std::filesystem::path(dir_) / "frames.csv").string(), &rows, &why)) {
    return refuse_field("--dir", why);
  }
  if (!files_.empty()) {
    std::vector<FrameRow> picked;
    const std::string list = "," + files_ + ",";
    for (const FrameRow& row : rows) {
      if (list.find("," + row.file + ",") != std::string::npos) picked.push_back(row);
    }
    if (picked.empty()) return refuse_field("--files", "none of '" + files_ + "' is in " + dir_ + "/frames.csv");
    rows = std::move(picked);
  }
  if (!misses_.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(misses_, ec);
    if (ec || !std::filesystem::is_directory(misses_)) return refuse_field("--misses", "cannot create directory '" + misses_ + "'");
  }
  config::RunConfig rc;
  if (config_.given() && !load_config(config_, &rc, &why)) return refuse_field("--set", why);
  perception::BallDetector detector(rc.robot.kick.perception.ball);
  detector.keep_candidates(!misses_.empty());
  const perception::GoalDetectorOptions goal_options = rc.robot.kick.perception.goal;
  EvaluationTally tally;
  for (const FrameRow& row : rows) {
    perception::RgbImage image;
    if (!load_frame(dir_, row, &image, &why)) return refuse_field("--dir", why);
    const perception::PinholeCamera camera = frame_camera(row);
    perception::BallDetection ball;
    if (!detector.detect(image.view(), camera, &ball, &why)) return refuse_field("--dir", row.file + ": " + why);
    const sim::FrameTruth& t = row.truth;
    if (!annotate_.empty()) {
      write_annotated_frame(annotate_, image, camera, detector, ball, t, row, goal_options, &why);
    }
    const std::size_t misses_before = tally.misses.size();
    tally.count_ball(row, ball);
    if (!misses_.empty() && tally.misses.size() > misses_before) {
      const perception::RgbImage panel = miss_panel(image, camera, detector, ball, t, tally.misses.back());
      if (!perception::write_png((std::filesystem::path(misses_) / row.file).string(), panel.view(), &why)) {
        return refuse_field("--misses", why);
      }
    }
    perception::GoalDetection goal;
    if (!perception::detect_goal(image.view(), camera, goal_options, &goal, &why)) return refuse_field("--set", why);
    tally.goal.count(row.file, t, camera, goal, goal_options);
  }
  nlohmann::ordered_json j = tally.json(rows.size());
  reports::record_config(&j, config::run_schema().to_tree(rc));  // reruns with --config
  tally.print(rows.size());
  if (!json_.empty()) {
    std::ofstream out(json_);
    out << j.dump(2) << '\n';
    if (!out) return refuse_field("--json", "cannot write '" + json_ + "'");
  }
  return 0;
}

int FramesCommand::bench() const {
  int repeats = 0;
  if (!parse_count(repeats_, 1, 1000, &repeats)) {
    return refuse_field("--repeats", "expected an integer in [1, 1000], got '" + repeats_ + "'");
  }
  std::vector<FrameRow> rows;
  std::string why;
  if (!read_frame_csv((std::filesystem::path(dir_) / "frames.csv").string(), &rows, &why)) {
    return refuse_field("--dir", why);
  }
  std::vector<perception::RgbImage> images(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (!load_frame(dir_, rows[i], &images[i], &why)) return refuse_field("--dir", why);
  }
  config::RunConfig rc;
  if (bench_config_.given() && !load_config(bench_config_, &rc, &why)) return refuse_field("--set", why);
  perception::BallDetector detector(rc.robot.kick.perception.ball);
  const perception::GoalDetectorOptions goal_options = rc.robot.kick.perception.goal;
  std::vector<double> times, reference;
  using Clock = std::chrono::steady_clock;
  int found = 0;
  std::vector<std::uint8_t> hsv;
  for (int r = 0; r < repeats; ++r) {
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const perception::PinholeCamera camera = frame_camera(rows[i]);
      // The reference: one full-frame colour conversion (what any detector pays at least).
      const auto t0 = Clock::now();
      perception::rgb_to_hsv(images[i].view(), &hsv);
      const auto t1 = Clock::now();
      perception::BallDetection ball;
      perception::GoalDetection goal;
      detector.detect(images[i].view(), camera, &ball);
      perception::detect_goal(images[i].view(), camera, goal_options, &goal);
      const auto t2 = Clock::now();
      found += ball.found;
      reference.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      times.push_back(std::chrono::duration<double, std::micro>(t2 - t1).count());
    }
  }
  const double median = percentile(times, 0.5), p99 = percentile(times, 0.99);
  const double ref = percentile(reference, 0.5);
  std::cout << "perception bench: " << rows.size() << " frames x " << repeats << " repeats, one thread\n"
            << "detection + localization (ball and goal) per frame: median "
            << format_number(std::round(median) / 1000.0) << " ms, p99 "
            << format_number(std::round(p99) / 1000.0) << " ms, max "
            << format_number(std::round(percentile(times, 1.0)) / 1000.0) << " ms -> "
            << format_number(std::round(1e6 / p99)) << " frames/s at the p99\n"
            << "reference (RGB->HSV of the frame): median " << format_number(std::round(ref) / 1000.0)
            << " ms; ratio " << format_number(std::round(median / ref * 100.0) / 100.0) << "x\n"
            << "(balls found in " << found << " of " << times.size() << " frame runs)\n";
  return 0;
}

}  // namespace stoft::cli
