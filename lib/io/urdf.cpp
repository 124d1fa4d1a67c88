#include "graspmap/io/urdf.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <numbers>

#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"

namespace graspmap::io {

namespace {

/// urdfdom reports through console_bridge (on stderr by default): the messages are collected and
/// put into the InputError instead, so that an error stays one line.
class Collector : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN && first_.empty()) first_ = text;
  }
  [[nodiscard]] const std::string& first() const { return first_; }

 private:
  std::string first_;
};

Eigen::Isometry3d toIsometry(const urdf::Pose& p) {
  double x = 0, y = 0, z = 0, w = 1;
  p.rotation.getQuaternion(x, y, z, w);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return t;
}

/// No robot description nests elements more than a few levels (robot > link > visual > geometry >
/// mesh); XML parsers recurse per level, so a crafted file of some 10^4 levels, far below the size
/// cap, exhausts the stack or takes tens of seconds. Refused before urdfdom sees it.
constexpr int kMaxXmlDepth = 64;

/// Skips from `i` past the first occurrence of `end` (to the text's end when there is none).
std::size_t skipPast(const std::string& text, std::size_t i, const char* end) {
  const std::size_t at = text.find(end, i);
  return at == std::string::npos ? text.size() : at + std::strlen(end);
}

/// The deepest element nesting of XML `text`, scanning stops as soon as it exceeds `limit`.
/// Comments, CDATA, processing instructions, declarations and quoted attribute values are skipped;
/// malformed XML is left to the parser.
int xmlDepth(const std::string& text, int limit) {
  int depth = 0, deepest = 0;
  for (std::size_t i = text.find('<'); i < text.size(); i = text.find('<', i)) {
    if (text.compare(i, 4, "<!--") == 0) {
      i = skipPast(text, i + 4, "-->");
    } else if (text.compare(i, 9, "<![CDATA[") == 0) {
      i = skipPast(text, i + 9, "]]>");
    } else if (text.compare(i, 2, "<?") == 0) {
      i = skipPast(text, i + 2, "?>");
    } else if (text.compare(i, 2, "<!") == 0) {
      i = skipPast(text, i + 2, ">");
    } else if (text.compare(i, 2, "</") == 0) {
      --depth;
      i = skipPast(text, i + 2, ">");
    } else {  // a start tag: to its '>' outside quotes; "/>" closes it at once
      char quote = 0;
      std::size_t j = i + 1;
      for (; j < text.size(); ++j) {
        const char c = text[j];
        if (quote != 0) {
          if (c == quote) quote = 0;
        } else if (c == '"' || c == '\'') {
          quote = c;
        } else if (c == '>') {
          break;
        }
      }
      const bool empty = j < text.size() && text[j - 1] == '/';
      if (!empty && ++depth > deepest) deepest = depth;
      if (deepest > limit) return deepest;
      i = j;
    }
  }
  return deepest;
}

/// A URDF is a tree: each link the child of at most one joint. urdfdom keeps the last parent of a
/// link named twice, so a joint from the last link back to an earlier one makes a cycle that its
/// model does not report; any walk along it would never end.
void refuseSecondParents(const urdf::ModelInterface& model, const std::string& source) {
  std::map<std::string, std::string> parent_joint;
  for (const auto& [name, joint] : model.joints_) {
    if (!joint) continue;
    const auto [it, inserted] = parent_joint.emplace(joint->child_link_name, name);
    if (!inserted)
      throw InputError(source + ": link '" + joint->child_link_name + "' is the child of two joints ('" + it->second +
                       "', '" + name + "'): the links must form a tree, not a loop");
  }
}

}  // namespace

arm::Arm parseArmUrdf(const std::string& text, const std::string& source, const UrdfChainOptions& options) {
  if (xmlDepth(text, kMaxXmlDepth) > kMaxXmlDepth)
    throw InputError(source + ": not a valid URDF: elements nested deeper than " + std::to_string(kMaxXmlDepth) +
                     " levels");
  Collector collector;
  console_bridge::useOutputHandler(&collector);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(text);
  } catch (const std::exception& e) {
    console_bridge::restorePreviousOutputHandler();
    throw InputError(source + ": not a valid URDF: " + e.what());
  }
  console_bridge::restorePreviousOutputHandler();
  if (!model)
    throw InputError(source + ": not a valid URDF" + (collector.first().empty() ? "" : ": " + collector.first()));

  refuseSecondParents(*model, source);
  const std::string base = options.base_link.empty() ? model->getRoot()->name : options.base_link;
  if (!model->getLink(base)) throw InputError(source + ": no link '" + base + "' (base_link)");
  std::string flange = options.flange_link;
  if (flange.empty()) {  // follow the only child while there is exactly one
    urdf::LinkConstSharedPtr l = model->getLink(base);
    // Each step goes one link down: more steps than links is a loop (links that are each other's
    // parents, apart from the root, pass refuseSecondParents).
    for (std::size_t steps = 0; l->child_joints.size() == 1; ++steps) {
      if (steps > model->links_.size())
        throw InputError(source + ": the joints below link '" + base + "' form a loop (at link '" + l->name + "')");
      l = model->getLink(l->child_joints[0]->child_link_name);
    }
    if (!l->child_joints.empty()) {
      std::string names;
      for (const auto& j : l->child_joints) names += (names.empty() ? "" : ", ") + j->child_link_name;
      throw InputError(source + ": the tree branches at link '" + l->name + "' (" + names +
                       "): give the flange link (--flange)");
    }
    flange = l->name;
  }
  if (!model->getLink(flange)) throw InputError(source + ": no link '" + flange + "' (flange_link)");

  // Walk up from the flange to the base.
  std::vector<urdf::JointConstSharedPtr> chain;
  for (urdf::LinkConstSharedPtr l = model->getLink(flange); l->name != base;) {
    if (chain.size() > model->joints_.size())
      throw InputError(source + ": the joints above link '" + flange + "' form a loop (at link '" + l->name + "')");
    if (!l->parent_joint)
      throw InputError(source + ": link '" + flange + "' is not below link '" + base + "' (no chain between them)");
    chain.push_back(l->parent_joint);
    l = model->getLink(l->parent_joint->parent_link_name);
  }
  std::reverse(chain.begin(), chain.end());

  arm::Arm a;
  a.name = model->getName();
  a.base_link = base;
  a.flange_link = flange;
  a.source = source;
  for (const auto& j : chain) {
    if (j->mimic && j->type != urdf::Joint::FIXED)  // its value follows another joint's: not a free DOF
      throw InputError(source + ": joint '" + j->name + "' mimics joint '" + j->mimic->joint_name +
                       "': mimic joints are not supported in an arm");
    arm::ArmJoint aj;
    aj.name = j->name;
    aj.origin = toIsometry(j->parent_to_joint_origin_transform);
    aj.axis = Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z);
    switch (j->type) {
      case urdf::Joint::REVOLUTE:
        aj.type = arm::JointType::Revolute;
        break;
      case urdf::Joint::CONTINUOUS:
        aj.type = arm::JointType::Continuous;
        break;
      case urdf::Joint::PRISMATIC:
        aj.type = arm::JointType::Prismatic;
        break;
      case urdf::Joint::FIXED:
        aj.type = arm::JointType::Fixed;
        break;
      default:
        throw InputError(source + ": joint '" + j->name + "': floating and planar joints are not supported in an arm");
    }
    if (aj.type == arm::JointType::Continuous) {
      aj.lower = -std::numbers::pi;
      aj.upper = std::numbers::pi;
    } else if (aj.moves()) {
      if (!j->limits)
        throw InputError(source + ": joint '" + j->name + "': a " + arm::toString(aj.type) +
                         " joint needs <limit lower upper>");
      aj.lower = j->limits->lower;
      aj.upper = j->limits->upper;
    }
    if (aj.moves()) {  // URDF axes need not be unit
      if (!(aj.axis.norm() > 1e-12)) throw InputError(source + ": joint '" + j->name + "': zero axis");
      aj.axis.normalize();
    }
    a.joints.push_back(aj);
  }
  a.validate(source);
  return a;
}

arm::Arm loadArmUrdf(const std::string& path, const UrdfChainOptions& options) {
  return parseArmUrdf(readFile(path, std::size_t{16} << 20), path, options);
}

}  // namespace graspmap::io
