// Loading the robot description: the committed URDF's content, and errors that name the file
// and the element for a missing or malformed description.

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "stoft/model/biped.h"
#include "stoft/model/description.h"

namespace stoft::model {
namespace {

std::string committed_urdf() {
  std::ifstream in(default_urdf_path());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The committed URDF with the first occurrence of `from` replaced by `to` (which must exist).
std::string edited(const std::string& from, const std::string& to) {
  std::string xml = committed_urdf();
  const std::size_t at = xml.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) xml.replace(at, from.size(), to);
  return xml;
}

TEST(Description, LoadsTheCommittedBiped) {
  std::string why;
  const auto d = RobotDescription::load_file(default_urdf_path(), &why);
  ASSERT_TRUE(d) << why;
  EXPECT_EQ(d->source(), default_urdf_path());
  EXPECT_EQ(d->links()[0].name, kBaseLink);
  EXPECT_NEAR(d->total_mass(), 40.0, 1e-12);
  // Legs light, so the single-rigid-body model holds: each leg 2.5 kg.
  for (const char* prefix : {"left_", "right_"}) {
    double leg = 0.0;
    for (const Link& l : d->links()) {
      if (l.name.rfind(prefix, 0) == 0) leg += l.inertial.mass;
    }
    EXPECT_NEAR(leg, 2.5, 1e-12) << prefix;
  }
  for (int s = 0; s < kBipedDofs; ++s) {
    const int j = d->joint_index(joint_name(s));
    ASSERT_GE(j, 0) << joint_name(s);
    const Joint& joint = d->joints()[j];
    EXPECT_EQ(joint.type, JointType::revolute);
    EXPECT_LT(joint.limits.lower, joint.limits.upper);
    EXPECT_GE(joint.limits.effort, 40.0);
    EXPECT_LE(joint.limits.effort, 120.0);
    // Depth-first order: a joint's parent link was reached through an earlier joint.
    const int parent_joint = d->links()[joint.parent_link].parent_joint;
    EXPECT_LT(parent_joint, j);
  }
  // 1.5 m tall: head top above the standing hip height.
  const Link& trunk = d->links()[0];
  double top = 0.0;
  for (const CollisionShape& s : trunk.collisions) {
    const double extent = s.type == ShapeType::sphere ? s.size(0) : 0.5 * s.size(2);
    top = std::max(top, s.origin.translation().z() + extent);
  }
  EXPECT_NEAR(top + LegGeometry{}.nominal_hip_height, 1.5, 1e-9);
}

TEST(Description, MissingFileNamesIt) {
  std::string why;
  EXPECT_FALSE(RobotDescription::load_file("/nonexistent/robot.urdf", &why));
  EXPECT_NE(why.find("/nonexistent/robot.urdf"), std::string::npos) << why;
}

TEST(Description, MalformedXmlNamesTheSource) {
  std::string why;
  const std::string xml = committed_urdf();
  EXPECT_FALSE(RobotDescription::load_string(xml.substr(0, xml.size() / 2), "half.urdf", &why));
  EXPECT_EQ(why.rfind("half.urdf: malformed URDF", 0), 0u) << why;
}

TEST(Description, UrdfdomErrorsNameTheElement) {
  std::string why;
  // urdfdom's own check (a joint whose child link does not exist).
  EXPECT_FALSE(RobotDescription::load_string(
      edited("<child link=\"left_shank\"/>", "<child link=\"no_such_link\"/>"), "x.urdf", &why));
  EXPECT_NE(why.find("x.urdf"), std::string::npos) << why;
  EXPECT_NE(why.find("no_such_link"), std::string::npos) << why;
}

TEST(Description, BadValuesNameTheElement) {
  struct Case {
    std::string from, to, expect;
  };
  const Case cases[] = {
      {"effort=\"120\"", "effort=\"0\"", "joint 'left_knee': <limit> effort"},
      {"effort=\"120\"", "effort=\"-5\"", "joint 'left_knee': <limit> effort"},
      {"lower=\"0\" upper=\"2.4\"", "lower=\"2.4\" upper=\"0\"", "joint 'left_knee': <limit>"},
      {"velocity=\"25\"", "velocity=\"0\"", "joint 'left_ankle_pitch': <limit> velocity"},
      {"<mass value=\"0.9\"/>", "<mass value=\"0\"/>", "link 'left_thigh'"},
      {"ixx=\"0.00021\"", "ixx=\"-1\"", "link 'left_hip_yaw_link' <inertial>"},
      {"<sphere radius=\"0.03\"/>", "<mesh filename=\"foot.stl\"/>", "link 'left_foot' <collision>"},
      {"type=\"revolute\"", "type=\"prismatic\"", "joint 'left_hip_yaw'"},
  };
  for (const Case& c : cases) {
    std::string why;
    EXPECT_FALSE(RobotDescription::load_string(edited(c.from, c.to), "bad.urdf", &why)) << c.to;
    EXPECT_EQ(why.rfind("bad.urdf: ", 0), 0u) << why;
    EXPECT_NE(why.find(c.expect), std::string::npos) << c.to << " -> " << why;
  }
}

TEST(Description, BipedStructureErrorsNameTheElement) {
  struct Case {
    std::string from, to, expect;
  };
  const Case cases[] = {
      {"<link name=\"right_sole\"/>", "<link name=\"right_toe\"/>", "right_sole"},
      {"<axis xyz=\"1 0 0\"/>", "<axis xyz=\"0 1 0\"/>", "joint 'left_hip_roll': axis"},
      {"<origin xyz=\"0 0 -0.38\" rpy=\"0 0 0\"/>", "<origin xyz=\"0.01 0 -0.38\" rpy=\"0 0 0\"/>",
       "left_knee"},
      {"name=\"left_knee\"", "name=\"left_knee_joint\"", "left_knee_joint"},
  };
  for (const Case& c : cases) {
    std::string xml = edited(c.from, c.to);
    if (c.to.find("right_toe") != std::string::npos) {
      const std::string child = "<child link=\"right_sole\"/>";
      xml.replace(xml.find(child), child.size(), "<child link=\"right_toe\"/>");
    }
    std::string why;
    const auto d = RobotDescription::load_string(xml, "bad.urdf", &why);
    ASSERT_TRUE(d) << why;
    EXPECT_FALSE(BipedKinematics::create(*d, &why)) << c.to;
    EXPECT_EQ(why.rfind("bad.urdf: ", 0), 0u) << why;
    EXPECT_NE(why.find(c.expect), std::string::npos) << c.to << " -> " << why;
  }
}

}  // namespace
}  // namespace stoft::model
