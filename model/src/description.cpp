#include "stoft/model/description.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <mutex>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include "stoft/model/assets.h"

namespace stoft::model {
namespace {

// urdfdom reports what it rejects through console_bridge, whose output handler is process-wide.
// While one parse runs, its messages are collected here instead of going to stderr, so the
// caller gets them in *why; the mutex keeps two parses from swapping each other's handler.
class CaptureHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level < console_bridge::CONSOLE_BRIDGE_LOG_ERROR) return;
    if (!messages.empty()) messages += "; ";
    messages += text;
  }
  std::string messages;
};

std::mutex& parse_mutex() {
  static std::mutex m;
  return m;
}

urdf::ModelInterfaceSharedPtr parse_capturing(const std::string& xml, std::string* messages) {
  const std::lock_guard<std::mutex> lock(parse_mutex());
  CaptureHandler handler;
  console_bridge::OutputHandler* previous = console_bridge::getOutputHandler();
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    handler.log(e.what(), console_bridge::CONSOLE_BRIDGE_LOG_ERROR, nullptr, 0);
  }
  console_bridge::useOutputHandler(previous);
  *messages = handler.messages;
  return model;
}

Eigen::Isometry3d to_isometry(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const Eigen::Quaterniond q(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
  t.linear() = q.normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return t;
}

bool finite(const Eigen::Isometry3d& t) { return t.matrix().allFinite(); }

struct Builder {
  const urdf::ModelInterface& urdf;
  std::vector<Link>* links;
  std::vector<Joint>* joints;
  std::string error;

  bool fail(const std::string& message) {
    error = message;
    return false;
  }

  bool add_inertial(const urdf::Link& in, Link* out) {
    if (!in.inertial) return true;
    const urdf::Inertial& i = *in.inertial;
    Eigen::Matrix3d local;
    local << i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz;
    const Eigen::Isometry3d frame = to_isometry(i.origin);
    const std::string where = "link '" + in.name + "' <inertial>: ";
    if (!std::isfinite(i.mass) || i.mass < 0.0) return fail(where + "mass must be >= 0");
    if (!local.allFinite() || !finite(frame)) return fail(where + "non-finite value");
    out->inertial.mass = i.mass;
    out->inertial.com = frame.translation();
    out->inertial.inertia = frame.linear() * local * frame.linear().transpose();
    if (i.mass > 0.0) {
      // A physical body's principal moments are positive and obey the triangle inequality;
      // MuJoCo refuses anything else, so refuse it here with the link's name.
      const Eigen::Vector3d d =
          Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(out->inertial.inertia).eigenvalues();
      if (d.minCoeff() <= 0.0) return fail(where + "inertia must be positive definite");
      if (d(0) + d(1) < d(2) * (1.0 - 1e-9)) {
        return fail(where + "principal moments break the triangle inequality");
      }
    }
    return true;
  }

  bool add_collisions(const urdf::Link& in, Link* out) {
    for (const urdf::CollisionSharedPtr& c : in.collision_array) {
      const std::string where = "link '" + in.name + "' <collision>: ";
      if (!c || !c->geometry) return fail(where + "no <geometry>");
      CollisionShape s;
      s.origin = to_isometry(c->origin);
      switch (c->geometry->type) {
        case urdf::Geometry::BOX: {
          const auto& b = static_cast<const urdf::Box&>(*c->geometry);
          s.type = ShapeType::box;
          s.size = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& y = static_cast<const urdf::Cylinder&>(*c->geometry);
          s.type = ShapeType::cylinder;
          s.size = Eigen::Vector3d(y.radius, y.length, 0.0);
          break;
        }
        case urdf::Geometry::SPHERE: {
          const auto& p = static_cast<const urdf::Sphere&>(*c->geometry);
          s.type = ShapeType::sphere;
          s.size = Eigen::Vector3d(p.radius, 0.0, 0.0);
          break;
        }
        default:
          return fail(where + "only box, cylinder and sphere geometry are supported");
      }
      const bool sphere = s.type == ShapeType::sphere;
      const bool cylinder = s.type == ShapeType::cylinder;
      if (!finite(s.origin) || !s.size.allFinite() || s.size(0) <= 0.0 ||
          (!sphere && s.size(1) <= 0.0) || (!sphere && !cylinder && s.size(2) <= 0.0)) {
        return fail(where + "sizes must be finite and positive");
      }
      out->collisions.push_back(s);
    }
    return true;
  }

  bool add_joint(const urdf::Joint& in, int parent_link, int child_link, Joint* out) {
    const std::string where = "joint '" + in.name + "': ";
    out->name = in.name;
    out->parent_link = parent_link;
    out->child_link = child_link;
    out->origin = to_isometry(in.parent_to_joint_origin_transform);
    if (!finite(out->origin)) return fail(where + "<origin> is not finite");
    if (in.type == urdf::Joint::FIXED) {
      out->type = JointType::fixed;
      return true;
    }
    if (in.type != urdf::Joint::REVOLUTE) {
      return fail(where + "only revolute and fixed joints are supported");
    }
    out->type = JointType::revolute;
    const Eigen::Vector3d axis(in.axis.x, in.axis.y, in.axis.z);
    if (!axis.allFinite() || axis.norm() < 1e-9) return fail(where + "<axis> must be nonzero");
    out->axis = axis.normalized();
    if (!in.limits) return fail(where + "<limit> is required");
    const urdf::JointLimits& l = *in.limits;
    out->limits = JointLimits{l.lower, l.upper, l.effort, l.velocity};
    if (!(l.lower < l.upper)) return fail(where + "<limit> needs lower < upper");
    if (!(l.effort > 0.0) || !std::isfinite(l.effort)) {
      return fail(where + "<limit> effort must be > 0");
    }
    if (!(l.velocity > 0.0) || !std::isfinite(l.velocity)) {
      return fail(where + "<limit> velocity must be > 0");
    }
    if (in.dynamics) {
      out->damping = in.dynamics->damping;
      out->friction = in.dynamics->friction;
      if (!(out->damping >= 0.0) || !(out->friction >= 0.0)) {
        return fail(where + "<dynamics> damping and friction must be >= 0");
      }
    }
    return true;
  }

  // Depth-first from `link`, children in joint-name order (deterministic, and the left leg
  // before the right one for this robot's names).
  bool visit(const urdf::Link& in, int parent_joint) {
    const int index = static_cast<int>(links->size());
    links->push_back(Link{});
    (*links)[index].name = in.name;
    (*links)[index].parent_joint = parent_joint;
    if (!add_inertial(in, &(*links)[index]) || !add_collisions(in, &(*links)[index])) {
      return false;
    }
    if (parent_joint >= 0 && (*joints)[parent_joint].type == JointType::revolute &&
        (*links)[index].inertial.mass <= 0.0) {
      return fail("link '" + in.name + "': a link that moves on a joint needs a mass > 0");
    }
    std::vector<urdf::JointSharedPtr> children = in.child_joints;
    std::sort(children.begin(), children.end(),
              [](const auto& a, const auto& b) { return a->name < b->name; });
    for (const urdf::JointSharedPtr& j : children) {
      const urdf::LinkConstSharedPtr child = urdf.getLink(j->child_link_name);
      if (!child) return fail("joint '" + j->name + "': child link not found");
      const int joint_index = static_cast<int>(joints->size());
      joints->push_back(Joint{});
      if (!add_joint(*j, index, static_cast<int>(links->size()), &(*joints)[joint_index])) {
        return false;
      }
      (*links)[index].child_joints.push_back(joint_index);
      if (!visit(*child, joint_index)) return false;
    }
    return true;
  }
};

}  // namespace

std::optional<RobotDescription> RobotDescription::load_file(const std::string& path,
                                                            std::string* why) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (why) *why = path + ": cannot open the robot description (URDF)";
    return std::nullopt;
  }
  std::ostringstream text;
  text << in.rdbuf();
  return load_string(text.str(), path, why);
}

std::optional<RobotDescription> RobotDescription::load_string(const std::string& xml,
                                                              const std::string& source,
                                                              std::string* why) {
  auto fail = [&](const std::string& message) {
    if (why) *why = source + ": " + message;
    return std::optional<RobotDescription>();
  };
  std::string messages;
  const urdf::ModelInterfaceSharedPtr urdf = parse_capturing(xml, &messages);
  if (!urdf) return fail("malformed URDF: " + (messages.empty() ? "urdfdom refused it" : messages));
  if (!urdf->getRoot()) return fail("URDF has no root link");

  RobotDescription d;
  d.name_ = urdf->getName();
  d.source_ = source;
  Builder builder{*urdf, &d.links_, &d.joints_, {}};
  if (!builder.visit(*urdf->getRoot(), -1)) return fail(builder.error);
  if (d.links_[0].inertial.mass <= 0.0) {
    return fail("link '" + d.links_[0].name + "': the root (floating base) needs a mass > 0");
  }
  return d;
}

int RobotDescription::link_index(std::string_view name) const {
  for (std::size_t i = 0; i < links_.size(); ++i) {
    if (links_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

int RobotDescription::joint_index(std::string_view name) const {
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    if (joints_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

double RobotDescription::total_mass() const {
  double m = 0.0;
  for (const Link& l : links_) m += l.inertial.mass;
  return m;
}

std::vector<Eigen::Isometry3d> RobotDescription::link_poses(
    const Eigen::VectorXd& joint_positions) const {
  std::vector<Eigen::Isometry3d> poses(links_.size(), Eigen::Isometry3d::Identity());
  // Depth-first order: every joint's parent link pose is known when the joint is reached.
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const Joint& joint = joints_[j];
    Eigen::Isometry3d t = poses[joint.parent_link] * joint.origin;
    if (joint.type == JointType::revolute) {
      t.rotate(Eigen::AngleAxisd(joint_positions(static_cast<Eigen::Index>(j)), joint.axis));
    }
    poses[joint.child_link] = t;
  }
  return poses;
}

std::string default_urdf_path() { return asset_path("model/assets/pearl.urdf"); }

}  // namespace stoft::model
