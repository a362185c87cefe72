// The head camera against MuJoCo's: our pinhole projection of a known point against MuJoCo's
// own camera frame and field of view, and against a rendered frame (one small marker sphere);
// the biped scene's head camera on the URDF's mount; the detector on committed frames of the
// frame set (datasets/frames-small, made by `stoft frames generate`); and the
// Perception::camera seam refusing what it cannot see.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include <nlohmann/json.hpp>

#include "stoft/reports/frame_io.h"
#include "run_stoft.h"
#include "stoft/model/camera.h"
#include "stoft/perception/ball_detector.h"
#include "stoft/perception/camera.h"
#include "stoft/sim/biped.h"
#include "stoft/sim/frame_set.h"
#include "stoft/sim/lab_camera.h"
#include "stoft/sim/render.h"
#include "stoft/sim/scene.h"

namespace stoft::sim {
namespace {

// MuJoCo's camera: its frame from mjData (x right, y up, looking along -z) and its fovy, a
// pixel at (W/2 + f x / -z - 1/2, H/2 - f y / -z - 1/2) with f = (H/2) / tan(fovy/2).
Eigen::Vector2d mujoco_pixel(const mjModel& m, const mjData& d, int cam, const Eigen::Vector3d& p) {
  const Eigen::Vector3d pos(d.cam_xpos[3 * cam], d.cam_xpos[3 * cam + 1], d.cam_xpos[3 * cam + 2]);
  Eigen::Matrix3d R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R(i, j) = d.cam_xmat[9 * cam + 3 * i + j];
  const Eigen::Vector3d c = R.transpose() * (p - pos);
  const double f = 0.5 * m.vis.global.offheight / std::tan(0.5 * m.cam_fovy[cam] * std::numbers::pi / 180.0);
  return Eigen::Vector2d(0.5 * m.vis.global.offwidth + f * c.x() / -c.z() - 0.5,
                         0.5 * m.vis.global.offheight - f * c.y() / -c.z() - 0.5);
}

struct LabCamera {
  ModelPtr model;
  DataPtr data;
  perception::PinholeCamera camera;
};

LabCamera lab_with_marker(const Eigen::Vector3d& marker) {
  const model::CameraConfig head = *model::find_camera("head");
  SceneSpec scene;
  const Eigen::Isometry3d pose = perception::look_pose(Eigen::Vector3d(0.09, 0.05, 1.40), 0.3, 0.785398);
  scene.cameras.push_back(SceneCamera{head.name, pose, head.intrinsics.fovy_deg});
  scene.ball_centre = Eigen::Vector3d(-5.0, 0.0, 0.1125);  // out of view
  scene.goal.centre = Eigen::Vector3d(-8.0, 0.0, 0.0);
  scene.hip = Eigen::Vector3d(-3.0, 0.0, 0.74);
  scene.extra_worldbody = "    <geom type=\"sphere\" size=\"0.008\" pos=\"" + std::to_string(marker.x()) + " " +
                          std::to_string(marker.y()) + " " + std::to_string(marker.z()) +
                          "\" rgba=\"1 0 0 1\" contype=\"0\" conaffinity=\"0\"/>\n";
  std::string why;
  EXPECT_TRUE(scene.validate(&why)) << why;
  LabCamera lab;
  lab.model = compile_mjcf(foot_kick_mjcf(scene), &why);
  EXPECT_TRUE(lab.model) << why;
  lab.data = make_data(*lab.model);
  mj_forward(lab.model.get(), lab.data.get());
  lab.camera = perception::PinholeCamera(head.intrinsics, pose);
  return lab;
}

TEST(HeadCamera, ProjectionMatchesMujocosCamera) {
  const LabCamera lab = lab_with_marker(Eigen::Vector3d(1.3, 0.4, 0.1));
  ASSERT_TRUE(lab.model);
  const int cam = mj_name2id(lab.model.get(), mjOBJ_CAMERA, "head");
  ASSERT_GE(cam, 0);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(1.3, 0.4, 0.1), Eigen::Vector3d(0.5, -0.3, 0.0),
                                  Eigen::Vector3d(3.0, 1.5, 0.6), Eigen::Vector3d(0.8, 0.9, 0.1125)}) {
    const auto ours = lab.camera.project(p);
    ASSERT_TRUE(ours);
    EXPECT_LT((*ours - mujoco_pixel(*lab.model, *lab.data, cam, p)).norm(), 1e-6) << p.transpose();
  }
}

TEST(HeadCamera, ProjectionMatchesARenderedMarkerWithinHalfAPixel) {
  const Eigen::Vector3d marker(1.3, 0.4, 0.1);
  const LabCamera lab = lab_with_marker(marker);
  ASSERT_TRUE(lab.model);
  std::string why;
  auto renderer = OffscreenRenderer::create(*lab.model, &why);
  if (!renderer) GTEST_SKIP() << "no EGL here: " << why;
  Image frame;
  ASSERT_TRUE(renderer->render_camera(*lab.model, *lab.data, mj_name2id(lab.model.get(), mjOBJ_CAMERA, "head"),
                                      &frame, &why))
      << why;
  // Centroid of the marker's red pixels, weighted by redness.
  double sw = 0, su = 0, sv = 0;
  for (int v = 0; v < frame.height; ++v) {
    for (int u = 0; u < frame.width; ++u) {
      const std::uint8_t* p = &frame.rgb[(static_cast<std::size_t>(v) * frame.width + u) * 3];
      const double red = std::max(0, p[0] - std::max(p[1], p[2]) - 40);
      sw += red;
      su += red * u;
      sv += red * v;
    }
  }
  ASSERT_GT(sw, 0.0);
  const Eigen::Vector2d centroid(su / sw, sv / sw);
  const Eigen::Vector2d projected = *lab.camera.project(marker);
  EXPECT_LT((centroid - projected).norm(), 0.5) << centroid.transpose() << " vs " << projected.transpose();
}

TEST(HeadCamera, BipedSceneCarriesTheHeadCameraOnItsMount) {
  std::string why;
  const auto robot = model::RobotDescription::load_file(model::default_urdf_path(), &why);
  ASSERT_TRUE(robot) << why;
  const auto xml = biped_mjcf(*robot, BipedSceneSpec{}, &why);
  ASSERT_TRUE(xml) << why;
  ModelPtr m = compile_mjcf(*xml, &why);
  ASSERT_TRUE(m) << why;
  DataPtr d = make_data(*m);
  mj_forward(m.get(), d.get());
  const int cam = mj_name2id(m.get(), mjOBJ_CAMERA, "head");
  ASSERT_GE(cam, 0);
  EXPECT_NEAR(m->cam_fovy[cam], model::find_camera("head")->intrinsics.fovy_deg, 1e-9);
  // The camera's optical axis (-z of MuJoCo's frame) points 45 deg down, forward.
  const Eigen::Vector3d forward(-d->cam_xmat[9 * cam + 2], -d->cam_xmat[9 * cam + 5], -d->cam_xmat[9 * cam + 8]);
  EXPECT_NEAR(forward.z(), -std::sqrt(0.5), 1e-6);
  EXPECT_GT(forward.x(), 0.7);
  // And it sits on the site of the URDF's camera link.
  const int site = mj_name2id(m.get(), mjOBJ_SITE, "head_camera");
  ASSERT_GE(site, 0);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(d->cam_xpos[3 * cam + i], d->site_xpos[3 * site + i], 1e-9);
}

TEST(HeadCamera, DetectorOnCommittedFrames) {
  const std::string dir = std::string(STOFT_SOURCE_DIR) + "/datasets/frames-small";
  std::vector<reports::FrameRow> rows;
  std::string why;
  ASSERT_TRUE(reports::read_frame_csv(dir + "/frames.csv", &rows, &why)) << why;
  ASSERT_GE(rows.size(), 6U);
  perception::BallDetector detector;
  int with_ball = 0, without = 0;
  for (const reports::FrameRow& row : rows) {
    perception::RgbImage image;
    ASSERT_TRUE(perception::read_png(dir + "/" + row.file, &image, &why)) << why;
    perception::apply_effects(row.truth.effects, row.truth.effects_seed, &image);
    const perception::PinholeCamera camera(model::find_camera("head")->intrinsics, row.truth.camera);
    perception::BallDetection ball;
    ASSERT_TRUE(detector.detect(image.view(), camera, &ball, &why)) << why;
    if (!row.truth.ball_in_view) {
      ++without;
      EXPECT_FALSE(ball.found) << row.file;
    } else if (row.truth.visible_fraction >= 0.5) {
      ++with_ball;
      ASSERT_TRUE(ball.found) << row.file;
      const double error = (ball.position - row.truth.ball).head<2>().norm();
      // The acceptance medians: 1 cm at 1 m, 3 cm at 3 m; one frame each, partly hidden ones
      // included, so a looser bound that grows with the distance squared.
      EXPECT_LT(error, 0.02 + 0.01 * row.truth.distance * row.truth.distance) << row.file;
    }
  }
  EXPECT_GE(with_ball, 4);
  EXPECT_GE(without, 1);
}

// The committed frame set is what `stoft frames generate` renders: a few frames rendered again
// here have the committed truth (to rounding: the camera's quaternion goes through a matrix)
// and (almost) the committed pixels (the renderer is Mesa's llvmpipe; another Mesa may differ
// in a few edge pixels). The frames are rendered in a fresh process, as the command does: the
// generator's renderer is made for the first frame a thread renders.
TEST(HeadCamera, CommittedFrameSetIsWhatTheGeneratorRenders) {
  const std::string dir = std::string(STOFT_SOURCE_DIR) + "/datasets/frames-400";
  std::vector<reports::FrameRow> rows;
  std::string why;
  ASSERT_TRUE(reports::read_frame_csv(dir + "/frames.csv", &rows, &why)) << why;
  ASSERT_EQ(rows.size(), 400U);
  auto fields = [](const std::string& line) {
    std::vector<std::string> out;
    std::string field;
    std::istringstream in(line);
    while (std::getline(in, field, ',')) out.push_back(field);
    return out;
  };
  for (const int i : {0, 8, 257}) {
    FrameSetOptions options;
    options.seed = 1;
    reports::FrameRow row;
    row.file = rows[i].file;
    perception::RgbImage rendered, committed;
    ASSERT_TRUE(render_frame(options, i, &rendered, &row.truth, &why)) << why;
    const auto a = fields(reports::frame_csv_row(row)), b = fields(reports::frame_csv_row(rows[i]));
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      char* end_a = nullptr;
      char* end_b = nullptr;
      const double x = std::strtod(a[k].c_str(), &end_a), y = std::strtod(b[k].c_str(), &end_b);
      if (*end_a == '\0' && *end_b == '\0' && !a[k].empty() && k + 1 < a.size()) {
        EXPECT_NEAR(x, y, 1e-12 * (1.0 + std::abs(x))) << row.file << " field " << k;
      } else {
        EXPECT_EQ(a[k], b[k]) << row.file << " field " << k;
      }
    }
    ASSERT_TRUE(perception::read_png(dir + "/" + row.file, &committed, &why)) << why;
    ASSERT_EQ(rendered.rgb.size(), committed.rgb.size());
    std::size_t off = 0;
    for (std::size_t k = 0; k < rendered.rgb.size(); ++k) off += std::abs(rendered.rgb[k] - committed.rgb[k]) > 2;
    EXPECT_LT(static_cast<double>(off) / rendered.rgb.size(), 1e-3) << row.file;
  }
}

// `stoft perceive` refuses bad input for both scenarios with exit code 2 and one line naming
// the flag, before any episode runs.
TEST(HeadCamera, PerceiveRefusesBadInputNamingTheFlag) {
  struct Case {
    std::vector<std::string> args;
    std::string field;
  };
  const std::string out = stoft::testing::test_dir();
  for (const Case& c : {Case{{"--scenario", "kick", "--angle", "120"}, "--angle"},
                        Case{{"--scenario", "kick", "--angle", "30", "--camera", "tail"}, "--camera"},
                        Case{{"--scenario", "walk", "--angle", "0"}, "--scenario"},
                        Case{{"--scenario", "foot-kick", "--angle", "0", "--distance", "-1"}, "--distance"},
                        Case{{"--scenario", "foot-kick", "--angle", "0", "--frames", "many"}, "--frames"},
                        Case{{"--scenario", "foot-kick", "--angle", "0", "--set", "perception.ball_detector.min_value=dim"},
                             "perception.ball_detector.min_value"},
                        Case{{"--scenario", "kick", "--angle", "0", "--set", "robot.no_such_key=1"}, "robot.no_such_key"}}) {
    std::vector<std::string> args = {"perceive", "--out", out};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const stoft::testing::RunResult r = stoft::testing::run_stoft(args);
    EXPECT_EQ(r.exit_code, 2) << c.field << ": " << r.err;
    EXPECT_EQ(r.err_lines(), 1) << r.err;
    EXPECT_NE(r.err.find(c.field), std::string::npos) << r.err;
  }
}

// `stoft perceive` runs both scenarios end to end (a few frames watched): the kick request's
// looks see the ball within 1 cm and the goal, the kick scores, and the files are written.
TEST(HeadCamera, PerceiveRunsBothScenarios) {
  for (const std::string scenario : {"foot-kick", "kick"}) {
    const std::string out = stoft::testing::test_dir() + "/" + scenario;
    const stoft::testing::RunResult r = stoft::testing::run_stoft(
        {"perceive", "--scenario", scenario, "--angle", "30", "--frames", "3", "--out", out});
    if (r.exit_code != 0 && r.err.find("EGL") != std::string::npos) GTEST_SKIP() << "no EGL here: " << r.err;
    ASSERT_EQ(r.exit_code, 0) << scenario << ": " << r.err;
    std::ifstream in(out + "/summary.json");
    ASSERT_TRUE(in) << scenario;
    const nlohmann::json summary = nlohmann::json::parse(in);
    EXPECT_TRUE(summary.at("aim_goal_found").get<bool>()) << scenario;
    EXPECT_LT(summary.at("aim_ball_error_m").get<double>(), 0.01) << scenario;
    EXPECT_LT(summary.at("aim_goal_centre_error_m").get<double>(), 0.1) << scenario;
    EXPECT_EQ(summary.at("outcome").get<std::string>(), "scored") << scenario;
    EXPECT_EQ(summary.at("frames").get<int>(), 3) << scenario;
    EXPECT_EQ(summary.at("frames_detected").get<int>(), 3) << scenario;
    for (const char* file : {"aim.png", "goal_look.png", "frames.csv", "frame-000.png"}) {
      EXPECT_TRUE(std::filesystem::exists(out + "/" + file)) << scenario << ": " << file;
    }
  }
}

// --set reaches the episode, summary.json records the effective tree, and --config with that
// summary reruns the same episode (the same summary but for the command line it quotes).
TEST(HeadCamera, PerceiveRecordsItsConfigurationAndRerunsFromIt) {
  const std::string dir = stoft::testing::test_dir();
  const stoft::testing::RunResult first = stoft::testing::run_stoft(
      {"perceive", "--scenario", "foot-kick", "--angle", "30", "--frames", "2", "--set", "scenario.distance=4",
       "--out", dir + "/first"});
  if (first.exit_code != 0 && first.err.find("EGL") != std::string::npos) GTEST_SKIP() << "no EGL here: " << first.err;
  ASSERT_EQ(first.exit_code, 0) << first.err;
  auto read = [](const std::string& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in, nullptr, false);
  };
  nlohmann::json a = read(dir + "/first/summary.json");
  ASSERT_TRUE(a.is_object());
  EXPECT_DOUBLE_EQ(a.at("config").at("scenario").at("distance").get<double>(), 4.0);
  EXPECT_NE(a.at("command").get<std::string>().find("--distance 4 "), std::string::npos) << a.at("command");
  const stoft::testing::RunResult again = stoft::testing::run_stoft(
      {"perceive", "--scenario", "foot-kick", "--angle", "30", "--frames", "2", "--config", dir + "/first/summary.json",
       "--out", dir + "/again"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  nlohmann::json b = read(dir + "/again/summary.json");
  ASSERT_TRUE(b.is_object());
  a.erase("command");
  b.erase("command");
  EXPECT_EQ(a, b);
}

// `stoft frames generate` takes its settings from --set (frames.*), writes them as DIR/config.json,
// and --config with that record renders the same set; a bad value is refused by its key before
// anything is written.
TEST(HeadCamera, FrameGenerationRecordsItsSettingsAndRerunsFromThem) {
  const std::string dir = stoft::testing::test_dir();
  const stoft::testing::RunResult first = stoft::testing::run_stoft(
      {"frames", "generate", "--count", "3", "--seed", "7", "--set", "frames.goal_fraction=1", "--out", dir + "/a"});
  if (first.exit_code != 0 && first.err.find("EGL") != std::string::npos) GTEST_SKIP() << "no EGL here: " << first.err;
  ASSERT_EQ(first.exit_code, 0) << first.err;
  std::ifstream in(dir + "/a/config.json");
  const nlohmann::json record = nlohmann::json::parse(in, nullptr, false);
  ASSERT_TRUE(record.is_object());
  EXPECT_EQ(record.at("frames").at("count").get<int>(), 3);
  EXPECT_EQ(record.at("frames").at("seed").get<int>(), 7);
  EXPECT_DOUBLE_EQ(record.at("frames").at("goal_fraction").get<double>(), 1.0);
  std::vector<reports::FrameRow> rows;
  std::string why;
  ASSERT_TRUE(reports::read_frame_csv(dir + "/a/frames.csv", &rows, &why)) << why;
  ASSERT_EQ(rows.size(), 3U);
  for (const auto& row : rows) EXPECT_TRUE(row.truth.goal_in_scene) << row.file;

  const stoft::testing::RunResult again =
      stoft::testing::run_stoft({"frames", "generate", "--config", dir + "/a/config.json", "--out", dir + "/b"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(stoft::testing::read_file(dir + "/a/frames.csv"), stoft::testing::read_file(dir + "/b/frames.csv"));
  EXPECT_EQ(stoft::testing::read_file(dir + "/a/config.json"), stoft::testing::read_file(dir + "/b/config.json"));

  const stoft::testing::RunResult bad = stoft::testing::run_stoft(
      {"frames", "generate", "--set", "frames.no_ball_fraction=2", "--out", dir + "/c"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.err_lines(), 1) << bad.err;
  EXPECT_NE(bad.err.find("frames.no_ball_fraction"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/c"));
}

TEST(HeadCamera, CameraPerceptionRefusesAnUnknownCamera) {
  FootKickConfig config;
  config.perception.mode = Perception::camera;
  config.perception.camera = "tail";
  std::string why;
  EXPECT_FALSE(config.validate(&why));
  EXPECT_NE(why.find("perception.camera"), std::string::npos) << why;
}

}  // namespace
}  // namespace stoft::sim
