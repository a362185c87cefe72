// Grid sweeps: axes parsed and checked against the schema, the Cartesian product in order, and
// seeds derived from the cell and the trial (the angle-only grid's equal to sim/'s sweep's).

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "stoft/config/grid.h"
#include "stoft/sim/random.h"
#include "stoft/sim/sweep.h"

namespace {

using stoft::config::GridAxis;
using stoft::config::Json;

GridAxis axis(const std::string& text) {
  GridAxis a;
  std::string why;
  EXPECT_TRUE(stoft::config::parse_axis(text, &a, &why)) << text << ": " << why;
  return a;
}

std::string refusal(const std::string& text) {
  GridAxis a;
  std::string why;
  EXPECT_FALSE(stoft::config::parse_axis(text, &a, &why)) << text;
  return why;
}

TEST(Grid, ParsesListsAndRanges) {
  const auto a = axis("angle=-60:60:30");
  EXPECT_EQ(a.key, "angle");
  EXPECT_EQ(a.values, (std::vector<Json>{-60.0, -30.0, 0.0, 30.0, 60.0}));
  const auto d = axis("scenario.distance=0.1:1:0.1");
  ASSERT_EQ(d.values.size(), 10u);
  EXPECT_EQ(d.values[2].get<double>(), 0.3);  // rounded, not 0.30000000000000004
  EXPECT_EQ(d.values.back().get<double>(), 1.0);
  EXPECT_EQ(axis("planner.rho=500,2000,8000").values, (std::vector<Json>{500.0, 2000.0, 8000.0}));
  EXPECT_EQ(axis("planner.samples_per_piece=4:16:4").values, (std::vector<Json>{4, 8, 12, 16}));
  EXPECT_EQ(axis("noise.enabled=true,false").values, (std::vector<Json>{true, false}));
  EXPECT_EQ(axis("solver.backend=lbfgs,nlopt").values, (std::vector<Json>{"lbfgs", "nlopt"}));
  EXPECT_EQ(axis("controller.swing_gains.kp=1,2,3;4,5,6").values,
            (std::vector<Json>{Json::array({1.0, 2.0, 3.0}), Json::array({4.0, 5.0, 6.0})}));
}

TEST(Grid, RefusesBadAxesByKey) {
  EXPECT_EQ(refusal("planner.rhoo=1,2").rfind("--grid planner.rhoo: not a key", 0), 0u);
  EXPECT_EQ(refusal("sweep.trials=1,2").rfind("--grid sweep.trials: not a key", 0), 0u);
  EXPECT_EQ(refusal("angle=-120,0").rfind("--grid angle: must be in [-90, 90]", 0), 0u);
  EXPECT_EQ(refusal("limits.v_max=4,x").rfind("--grid limits.v_max: expected a finite number", 0), 0u);
  EXPECT_EQ(refusal("limits.v_max=4,4").rfind("--grid limits.v_max: value 4 listed twice", 0), 0u);
  EXPECT_EQ(refusal("limits.v_max=8:4:1").rfind("--grid limits.v_max: STEP must be > 0", 0), 0u);
  EXPECT_EQ(refusal("planner.samples_per_piece=2:5:1.5").rfind("--grid planner.samples_per_piece: expected integers", 0), 0u);
  EXPECT_EQ(refusal("limits.v_max").rfind("--grid: expected KEY=", 0), 0u);
  std::vector<GridAxis> axes;
  std::string why;
  EXPECT_FALSE(stoft::config::parse_grid({"angle=0", "angle=30"}, &axes, &why));
  EXPECT_EQ(why, "--grid angle: swept twice");
  EXPECT_FALSE(stoft::config::parse_grid({"angle=-90:90:0.1", "limits.v_max=1:20:1"}, &axes, &why));
  EXPECT_EQ(why.rfind("--grid: more than", 0), 0u);
}

TEST(Grid, CellsAreTheCartesianProductFirstAxisSlowest) {
  const std::vector<GridAxis> axes = {axis("angle=0,30"), axis("planner.rho=1,2,3"), axis("scenario.distance=2,4")};
  ASSERT_EQ(stoft::config::cell_count(axes), 12);
  std::set<std::vector<int>> seen;
  for (int c = 0; c < 12; ++c) {
    const auto at = stoft::config::cell_at(axes, c);
    EXPECT_EQ(at[0] * 6 + at[1] * 2 + at[2], c);
    EXPECT_TRUE(seen.insert(at).second);
  }
  stoft::config::RunConfig base, cell;
  std::string why;
  ASSERT_TRUE(stoft::config::cell_config(base, axes, 11, &cell, &why)) << why;
  EXPECT_EQ(cell.robot.kick.swing.rho, 3.0);
  EXPECT_EQ(cell.robot.kick.distance, 4.0);
  EXPECT_NEAR(cell.robot.kick.angle, 30.0 * M_PI / 180.0, 1e-15);
  // A cell the structs' checks refuse names the cell and the key.
  const std::vector<GridAxis> bad = {axis("noise.sliding_friction_lo=0.5,0.95"), axis("noise.sliding_friction_hi=0.9")};
  ASSERT_TRUE(stoft::config::cell_config(base, bad, 0, &cell, &why)) << why;
  ASSERT_FALSE(stoft::config::cell_config(base, bad, 1, &cell, &why));
  EXPECT_EQ(why.rfind("--grid cell noise.sliding_friction_lo=0.95, noise.sliding_friction_hi=0.9: noise.", 0), 0u) << why;
}

TEST(Grid, AngleOnlySeedsAreTheAngleSweepsOwn) {
  stoft::sim::SweepSpec spec;
  spec.angles_deg = {-60, 0, 45};
  spec.trials = 3;
  spec.seed = 17;
  const auto legacy = stoft::sim::sweep_episodes(spec);
  const auto grid = stoft::config::grid_episodes({axis("angle=-60,0,45")}, 3, {0, 1}, 17);
  ASSERT_EQ(grid.size(), legacy.size());
  for (std::size_t i = 0; i < grid.size(); ++i) {
    EXPECT_EQ(grid[i].index, legacy[i].index);
    EXPECT_EQ(grid[i].cell, legacy[i].angle_index);
    EXPECT_EQ(grid[i].trial, legacy[i].trial);
    EXPECT_EQ(grid[i].seed, legacy[i].seed);
  }
}

TEST(Grid, SeedsComeFromTheCellAndTheTrial) {
  const std::vector<GridAxis> axes = {axis("planner.rho=500,2000"), axis("scenario.distance=2,4,6")};
  const auto episodes = stoft::config::grid_episodes(axes, 4, {0, 1}, 9);
  ASSERT_EQ(episodes.size(), 6u * 4u * 2u);
  std::set<std::uint64_t> seeds;
  for (const auto& e : episodes) {
    const auto at = stoft::config::cell_at(axes, e.cell);
    EXPECT_EQ(e.seed, stoft::sim::derive_seed(9, {std::uint64_t(at[0]), std::uint64_t(at[1]),
                                                  std::uint64_t(e.trial), std::uint64_t(e.planner)}));
    seeds.insert(e.seed);
  }
  EXPECT_EQ(seeds.size(), episodes.size());
  // Order: cell-major, then trial, then planner.
  EXPECT_EQ(episodes[9].cell, 1);
  EXPECT_EQ(episodes[9].trial, 0);
  EXPECT_EQ(episodes[9].planner, 1);
}

}  // namespace
