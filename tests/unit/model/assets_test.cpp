// The asset root (stoft/model/assets.h): share/stoft beside the executable's bin/ folder unless
// a root is set, and the robot description found under it from any working directory.

#include "stoft/model/assets.h"

#include <unistd.h>

#include <filesystem>

#include <gtest/gtest.h>

#include "stoft/model/description.h"

namespace stoft::model {
namespace {

namespace fs = std::filesystem;

TEST(Assets, DefaultRootIsShareStoftBesideTheExecutablesBinFolder) {
  const fs::path exe = fs::read_symlink("/proc/self/exe");
  const fs::path expected = (exe.parent_path().parent_path() / "share" / "stoft").lexically_normal();
  EXPECT_EQ(asset_root(), expected.string());
  EXPECT_EQ(asset_path("datasets/kicks-200.json"), (expected / "datasets/kicks-200.json").string());
}

TEST(Assets, TheBuildTreeFindsTheRobotFromAnyWorkingDirectory) {
  const fs::path before = fs::current_path();
  fs::current_path("/");
  std::string why;
  const auto robot = RobotDescription::load_file(default_urdf_path(), &why);
  fs::current_path(before);
  ASSERT_TRUE(robot.has_value()) << why;
  EXPECT_EQ(robot->name(), "pearl_like_biped");
}

TEST(Assets, ASetRootOverridesTheDefaultUntilCleared) {
  const std::string default_root = asset_root();
  set_asset_root("/opt/robot/assets");
  EXPECT_EQ(asset_root(), "/opt/robot/assets");
  EXPECT_EQ(default_urdf_path(), "/opt/robot/assets/model/assets/pearl.urdf");
  std::string why;
  EXPECT_FALSE(RobotDescription::load_file(default_urdf_path(), &why).has_value());
  EXPECT_NE(why.find("/opt/robot/assets/model/assets/pearl.urdf"), std::string::npos) << why;
  set_asset_root("");
  EXPECT_EQ(asset_root(), default_root);
}

}  // namespace
}  // namespace stoft::model
