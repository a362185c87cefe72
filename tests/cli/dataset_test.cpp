// The committed kick problem set: a golden test against its seeded generator, and the
// sampling rules it promises (datasets/README.md).

#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include "stoft/reports/kick_dataset.h"
#include "stoft/reports/problem_io.h"
#include "run_stoft.h"

namespace stoft::testing {
namespace {

using nlohmann::json;

const std::string kCommitted = std::string(STOFT_SOURCE_DIR) + "/datasets/kicks-200.json";

TEST(KickDataset, CommittedFileIsWhatTheGeneratorWrites) {
  const std::string out = test_dir() + "/kicks-200.json";
  const RunResult r =
      run_stoft({"dataset", "kicks", "--count", "200", "--seed", "1", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string generated = read_file(out);
  const std::string committed = read_file(kCommitted);
  ASSERT_FALSE(committed.empty()) << kCommitted << " is missing";
  // A mismatch means the generator or the planner defaults changed: regenerate with
  //   stoft dataset kicks --count 200 --seed 1 --out datasets/kicks-200.json
  // and say why in the commit.
  EXPECT_TRUE(generated == committed) << "regenerated set differs from " << kCommitted;
}

json generate(int count, std::uint64_t seed) {
  json dataset;
  std::string why;
  EXPECT_TRUE(reports::generate_kick_dataset(count, seed, &dataset, &why)) << why;
  return dataset;
}

TEST(KickDataset, SameSeedSameSetOtherSeedOtherSet) {
  const json a = generate(20, 7);
  EXPECT_EQ(a, generate(20, 7));
  EXPECT_NE(a["problems"], generate(20, 8)["problems"]);
  // A longer set starts with the shorter one: each problem depends only on the draws before.
  const json longer = generate(30, 7);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(a["problems"][i], longer["problems"][i]);
}

TEST(KickRoom, TheBoundSeesTheStoppingDistance) {
  planners::SwingSpec s = planners::default_kick_spec();
  s.hip_center = Eigen::Vector3d::Zero();
  s.workspace_radius = 10.0;
  s.other_leg.clear();
  s.floor_height = -1.0;
  s.via = Eigen::Vector3d(0.0, 0.0, -0.5);
  s.via_velocity = Eigen::Vector3d(0.0, 0.0, 3.0);  // straight up, k = 9 / 30 = 0.3 m
  const reports::KickRoom up = reports::kick_room(s, 15.0);
  // Along u = -z the foot came from 0.5 + 0.3 m below the hip; along +z it rises to 0.3 - 0.5.
  EXPECT_NEAR(up.workspace, 10.0 - 0.8, 1e-9);
  EXPECT_NEAR(up.floor, 0.5 - 0.3, 1e-12);
  EXPECT_EQ(up.other_leg, std::numeric_limits<double>::infinity());

  s.via_velocity = Eigen::Vector3d(0.0, 3.0, 0.0);  // sideways through b normal to d
  s.other_leg = {{{0.0, 0.2, 0.0}, {0.0, 0.2, -0.7}, 0.05}};
  s.foot_radius = 0.05;
  const reports::KickRoom side = reports::kick_room(s, 15.0);
  // b_e = 0.5 < 2k = 0.6: the worst direction tilts, reach = k + b_e^2 / (4k).
  EXPECT_NEAR(side.workspace, 10.0 - (0.3 + 0.25 / 1.2), 1e-9);
  EXPECT_NEAR(side.other_leg, 0.2 - 0.05 - 0.05 - 0.3, 1e-12);
  EXPECT_NEAR(side.floor, 0.5, 1e-12);
}

TEST(KickDataset, ProblemsAreVariedValidKicks) {
  std::vector<reports::NamedProblem> problems;
  std::string why;
  ASSERT_TRUE(reports::load_problem_set(kCommitted, &problems, &why)) << why;
  ASSERT_EQ(problems.size(), 200u);

  const planners::SwingSpec base = planners::default_kick_spec();
  double min_speed = 1e9, max_speed = 0, min_yaw = 1e9, max_yaw = -1e9;
  double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9, min_h = 1e9, max_h = -1e9;
  int elevated = 0;
  for (const auto& p : problems) {
    const auto& s = p.spec;
    ASSERT_TRUE(s.validate(&why)) << p.id << ": " << why;
    EXPECT_GE(reports::kick_room(s, reports::kRoomAccelerationShare * s.limits.a_max).min(), 0.0)
        << p.id;
    EXPECT_EQ(s.mode, planners::SwingMode::kick);
    EXPECT_EQ(s.other_leg.size(), base.other_leg.size()) << p.id;
    EXPECT_EQ(s.floor_height, base.floor_height) << p.id;
    EXPECT_EQ(s.workspace_radius, base.workspace_radius) << p.id;
    const Eigen::Vector3d& v = s.via_velocity;
    const double speed = v.norm();
    const double yaw = std::atan2(v.y(), v.x()) * 180 / std::numbers::pi;
    const double elevation = std::asin(v.z() / speed) * 180 / std::numbers::pi;
    EXPECT_GE(speed, 0.5 - 1e-3) << p.id;
    EXPECT_LE(speed, 4.5 + 1e-3) << p.id;
    EXPECT_LE(std::abs(yaw), 90.0 + 1e-2) << p.id;
    EXPECT_GE(elevation, -1e-2) << p.id;
    EXPECT_LE(elevation, 15.0 + 1e-2) << p.id;
    const double height = s.via.z() - s.floor_height;
    EXPECT_GE(height, -1e-9) << p.id;
    EXPECT_LE(height, 0.1 + 1e-9) << p.id;
    min_speed = std::min(min_speed, speed);
    max_speed = std::max(max_speed, speed);
    min_yaw = std::min(min_yaw, yaw);
    max_yaw = std::max(max_yaw, yaw);
    min_x = std::min(min_x, s.via.x());
    max_x = std::max(max_x, s.via.x());
    min_y = std::min(min_y, s.via.y());
    max_y = std::max(max_y, s.via.y());
    min_h = std::min(min_h, height);
    max_h = std::max(max_h, height);
    elevated += elevation > 1.0 ? 1 : 0;
  }
  // Varied: the set spans most of each range rather than clustering.
  // The top of the 0.5-4.5 m/s draw range is beyond what the default leg can do (README.md);
  // the set still reaches the fastest kicks that have room.
  EXPECT_LT(min_speed, 1.0);
  EXPECT_GT(max_speed, 3.5);
  EXPECT_LT(min_yaw, -60.0);
  EXPECT_GT(max_yaw, 60.0);
  EXPECT_GT(max_x - min_x, 0.1);
  EXPECT_GT(max_y - min_y, 0.1);
  EXPECT_GT(max_h - min_h, 0.05);
  EXPECT_GT(elevated, 20);
}

}  // namespace
}  // namespace stoft::testing
